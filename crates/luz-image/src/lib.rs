//! Image buffers, file formats and image comparison for the luz renderer.
//!
//! * [`Rgb32Image`] holds the renderer's linear-light floating-point output;
//!   [`Rgb8Image`] and [`Rgba8Image`] hold 8-bit (normally sRGB-encoded)
//!   images. All are row-major with the top row first. The sRGB transfer
//!   functions ([`srgb_to_linear`], [`linear_to_srgb`], ...) convert between
//!   them.
//! * PNG: [`write_png_rgb8`], [`write_png_rgba8`], [`read_png`] and
//!   [`read_png_rgba8`] (through the `png` crate).
//! * PPM: [`write_ppm`], [`read_ppm`] and [`decode_ppm`] (binary `P6`).
//! * OpenEXR: [`write_exr_rgb32`] and [`encode_exr_rgb32`] write a minimal
//!   hand-made uncompressed 32-bit float scanline file;
//!   [`read_exr_rgb32`] and [`decode_exr_rgb32`] read uncompressed, RLE,
//!   ZIPS and ZIP scanline files with half, float or uint channels.
//! * FLIP: [`compute_flip`] and [`compute_flip_linear`] evaluate NVIDIA's
//!   LDR-FLIP perceptual difference (Andersson et al., HPG 2020), and
//!   [`flip_to_heatmap`] renders its error map with the magma colour map.
//!   [`compute_hdr_flip`] and [`mean_hdr_flip`] evaluate HDR-FLIP
//!   (Andersson et al., Eurographics 2021) on linear-light HDR images: the
//!   largest LDR-FLIP error over a range of ACES tone-mapped exposures
//!   ([`HdrExposures`]) chosen from the reference image.
//!
//! Nothing in this crate panics on bad input: every fallible function
//! returns [`ImageError`], which names the file and the problem.
//!
//! ```
//! use luz_image::{compute_flip, Rgb32Image, DEFAULT_PIXELS_PER_DEGREE};
//!
//! let mut rendered = Rgb32Image::new(16, 16);
//! rendered.pixels.iter_mut().for_each(|pixel| *pixel = [0.5, 0.25, 0.125]);
//! let reference = rendered.to_srgb8();
//! let result = compute_flip(&reference, &reference, DEFAULT_PIXELS_PER_DEGREE)?;
//! assert_eq!(result.mean, 0.0);
//! # Ok::<(), luz_image::ImageError>(())
//! ```

#![warn(missing_docs)]

mod buffer;
mod error;
mod exr;
mod flip;
mod hdr_flip;
mod heights;
mod png_io;
mod ppm;
#[cfg(test)]
mod test_support;
mod texture_io;

pub use buffer::{
    linear_to_srgb, linear_to_srgb8, srgb8_to_linear, srgb_to_linear, Rgb32Image, Rgb8Image,
    Rgba8Image,
};
pub use error::ImageError;
pub use exr::{
    decode_exr_rgb32, encode_exr_rgb32, read_exr_rgb32, write_exr_rgb32, write_exr_with,
    ExrEncoding,
};
pub use flip::{
    compute_flip, compute_flip_linear, flip_to_heatmap, magma_color, pixels_per_degree,
    FlipErrorMap, FlipResult, DEFAULT_PIXELS_PER_DEGREE, MAXIMUM_PIXELS_PER_DEGREE,
};
pub use hdr_flip::{
    compute_hdr_flip, compute_hdr_flip_with_exposures, mean_hdr_flip, HdrExposures, HdrFlipResult,
};
pub use heights::{
    grey_height, read_gif_palette_indices, read_height_image, read_pot_heights, HeightImage,
};
pub use png_io::{
    read_png, read_png_palette_indices, read_png_rgba8, write_png_gray16, write_png_gray_alpha16,
    write_png_rgb16, write_png_rgb8, write_png_rgba16, write_png_rgba8,
};
pub use ppm::{decode_ppm, read_ppm, write_pgm, write_ppm};
pub use texture_io::{
    read_texture_image, read_texture_image_within, write_bmp8, write_hdr_rgb32, write_jpeg_rgb8,
    write_tga_rgb8, TextureFormat, TextureImage, MAX_TEXTURE_PIXELS,
};
