//! Reading images that scenes map onto surfaces and skies (POV-Ray's
//! `image_map`): every format POV-Ray 3.7 reads that a well-kept decoder
//! exists for, as floats per channel.
//!
//! PNG, PPM/PGM and OpenEXR go through this crate's own readers; Radiance HDR,
//! JPEG, GIF, TGA and BMP through the `image` crate.

use std::path::Path;

use crate::error::ImageError;

/// Most pixels a texture image may have (as for OpenEXR: 2^28, a 16384² image).
pub const MAX_TEXTURE_PIXELS: u64 = 1 << 28;

/// The file formats of POV-Ray's bitmap keywords that luz reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureFormat {
    /// `png`.
    Png,
    /// `exr` (linear).
    Exr,
    /// `hdr`: Radiance RGBE (linear).
    Hdr,
    /// `jpeg`.
    Jpeg,
    /// `gif`.
    Gif,
    /// `tga`.
    Tga,
    /// `ppm` and `pgm`.
    Pnm,
    /// `bmp`.
    Bmp,
}

impl TextureFormat {
    /// The format of a POV-Ray bitmap keyword (`png`, `hdr`, ...).
    pub fn from_keyword(k: &str) -> Option<TextureFormat> {
        Some(match k {
            "png" => TextureFormat::Png,
            "exr" => TextureFormat::Exr,
            "hdr" => TextureFormat::Hdr,
            "jpeg" => TextureFormat::Jpeg,
            "gif" => TextureFormat::Gif,
            "tga" => TextureFormat::Tga,
            "ppm" | "pgm" => TextureFormat::Pnm,
            "bmp" => TextureFormat::Bmp,
            _ => return None,
        })
    }

    /// The format a file name's extension names.
    pub fn from_path(path: &Path) -> Option<TextureFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "png" => TextureFormat::Png,
            "exr" => TextureFormat::Exr,
            "hdr" | "pic" | "rgbe" => TextureFormat::Hdr,
            "jpg" | "jpeg" => TextureFormat::Jpeg,
            "gif" => TextureFormat::Gif,
            "tga" => TextureFormat::Tga,
            "ppm" | "pgm" | "pnm" => TextureFormat::Pnm,
            "bmp" => TextureFormat::Bmp,
            _ => return None,
        })
    }

    /// `format` when given, else the one `path`'s name says.
    pub fn resolve(
        format: Option<TextureFormat>,
        path: &Path,
    ) -> Result<TextureFormat, ImageError> {
        format.or_else(|| TextureFormat::from_path(path)).ok_or_else(|| {
            ImageError::unsupported(
                "image",
                format!(
                    "cannot tell the format of {} from its name (give png, exr, hdr, jpeg, gif, tga, bmp or ppm)",
                    path.display()
                ),
            )
        })
    }

    /// True for formats that store linear radiance (no gamma to undo).
    pub fn is_linear(self) -> bool {
        matches!(self, TextureFormat::Exr | TextureFormat::Hdr)
    }
}

/// An image read for texturing.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` pixels (red, green, blue, alpha), row-major, top row
    /// first. Low-dynamic-range formats give code / maximum code, still
    /// gamma-encoded; the linear formats give radiance as stored. Alpha is 1
    /// where the file has none.
    pub pixels: Vec<[f32; 4]>,
    /// The values are linear (OpenEXR, Radiance HDR).
    pub linear: bool,
    /// The file has an alpha channel or a transparent palette entry.
    pub has_alpha: bool,
}

thread_local! {
    /// The most pixels the reader on this thread may decode now (see
    /// [`read_texture_image_within`]).
    static PIXEL_LIMIT: std::cell::Cell<u64> = const { std::cell::Cell::new(MAX_TEXTURE_PIXELS) };
}

/// Refuse, from a file's header and before anything is allocated for it, an image of
/// more pixels than the current limit.
pub(crate) fn check_decode_size(width: u64, height: u64) -> Result<(), ImageError> {
    let limit = PIXEL_LIMIT.with(|l| l.get());
    if width.saturating_mul(height) > limit {
        return Err(ImageError::InvalidDimensions {
            width: width as usize,
            height: height as usize,
            reason: if limit < MAX_TEXTURE_PIXELS {
                "decoding it would pass the memory budget (--max-memory)"
            } else {
                "a texture image must have at most 2^28 pixels"
            },
        });
    }
    Ok(())
}

/// [`read_texture_image`] with at most `max_pixels` pixels decoded (a memory budget's
/// share), checked from the file's header before the pixels are allocated.
pub fn read_texture_image_within(
    path: &Path,
    format: Option<TextureFormat>,
    max_pixels: u64,
) -> Result<TextureImage, ImageError> {
    let before = PIXEL_LIMIT.with(|l| l.replace(max_pixels.min(MAX_TEXTURE_PIXELS)));
    let read = read_texture_image(path, format);
    PIXEL_LIMIT.with(|l| l.set(before));
    read
}

/// Read `path` as `format` (or by its extension when `None`).
pub fn read_texture_image(
    path: &Path,
    format: Option<TextureFormat>,
) -> Result<TextureImage, ImageError> {
    let format = TextureFormat::resolve(format, path)?;
    let image = match format {
        TextureFormat::Png => {
            let i = crate::png_io::read_png_rgba8(path)?;
            let has_alpha = i.pixels.iter().any(|p| p[3] != 255);
            let pixels = i
                .pixels
                .iter()
                .map(|p| p.map(|c| f32::from(c) / 255.0))
                .collect();
            TextureImage {
                width: i.width,
                height: i.height,
                pixels,
                linear: false,
                has_alpha,
            }
        }
        TextureFormat::Pnm => {
            let i = crate::ppm::read_ppm(path)?;
            TextureImage {
                width: i.width,
                height: i.height,
                pixels: i
                    .pixels
                    .iter()
                    .map(|p| [p[0], p[1], p[2], 255].map(|c| f32::from(c) / 255.0))
                    .collect(),
                linear: false,
                has_alpha: false,
            }
        }
        TextureFormat::Exr => {
            let i = crate::exr::read_exr_rgb32(path)?;
            TextureImage {
                width: i.width,
                height: i.height,
                pixels: i.pixels.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect(),
                linear: true,
                has_alpha: false,
            }
        }
        TextureFormat::Hdr
        | TextureFormat::Jpeg
        | TextureFormat::Gif
        | TextureFormat::Tga
        | TextureFormat::Bmp => read_with_image_crate(path, format)?,
    };
    if image.width == 0
        || image.height == 0
        || image.width as u64 * image.height as u64 > MAX_TEXTURE_PIXELS
    {
        return Err(ImageError::InvalidDimensions {
            width: image.width,
            height: image.height,
            reason: "a texture image must have between 1 and 2^28 pixels",
        });
    }
    Ok(image)
}

fn read_with_image_crate(path: &Path, format: TextureFormat) -> Result<TextureImage, ImageError> {
    let decoded = decode_with_image_crate(path, format)?;
    let has_alpha = decoded.color().has_alpha();
    let rgba = decoded.into_rgba32f();
    let (width, height) = (rgba.width() as usize, rgba.height() as usize);
    let pixels = rgba.pixels().map(|p| p.0).collect();
    Ok(TextureImage {
        width,
        height,
        pixels,
        linear: format.is_linear(),
        has_alpha,
    })
}

/// `path` decoded by the `image` crate as `format` (HDR, JPEG, GIF, BMP, TGA),
/// within the pixel limit of this thread's reader.
pub(crate) fn decode_with_image_crate(
    path: &Path,
    format: TextureFormat,
) -> Result<image::DynamicImage, ImageError> {
    let (f, name) = match format {
        TextureFormat::Hdr => (image::ImageFormat::Hdr, "Radiance HDR"),
        TextureFormat::Jpeg => (image::ImageFormat::Jpeg, "JPEG"),
        TextureFormat::Gif => (image::ImageFormat::Gif, "GIF"),
        TextureFormat::Bmp => (image::ImageFormat::Bmp, "BMP"),
        _ => (image::ImageFormat::Tga, "TGA"),
    };
    let file = std::fs::File::open(path).map_err(|e| ImageError::io(path, e))?;
    let mut reader = image::ImageReader::with_format(std::io::BufReader::new(file), f);
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(PIXEL_LIMIT.with(|l| l.get()) * 16);
    reader.limits(limits);
    reader.decode().map_err(|e| match e {
        image::ImageError::IoError(source) => ImageError::io(path, source),
        image::ImageError::Unsupported(u) => ImageError::unsupported(name, u.to_string()),
        other => ImageError::malformed(name, format!("{}: {other}", path.display())),
    })
}

/// Writes 8-bit RGB bytes as an uncompressed TGA, or RLE-compressed with `rle`
/// (POV-Ray's `+FT` and `+FC`), through the `image` crate.
pub fn write_tga_rgb8(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
    rle: bool,
) -> Result<(), ImageError> {
    crate::buffer::check_buffer_length(width, height, 3, bytes.len())?;
    let file = std::fs::File::create(path).map_err(|e| ImageError::io(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    let mut enc = image::codecs::tga::TgaEncoder::new(&mut w);
    if !rle {
        enc = enc.disable_rle();
    }
    enc.encode(
        bytes,
        width as u32,
        height as u32,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| ImageError::unsupported("TGA", e.to_string()))?;
    std::io::Write::flush(&mut w).map_err(|e| ImageError::io(path, e))
}

/// Writes 8-bit RGB bytes (or RGBA with `alpha`) as an uncompressed BMP, 24 bits a
/// pixel (32 with alpha), as POV-Ray's `+FB` writes it.
pub fn write_bmp8(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
    alpha: bool,
) -> Result<(), ImageError> {
    let channels = if alpha { 4 } else { 3 };
    crate::buffer::check_buffer_length(width, height, channels, bytes.len())?;
    let file = std::fs::File::create(path).map_err(|e| ImageError::io(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    image::codecs::bmp::BmpEncoder::new(&mut w)
        .encode(
            bytes,
            width as u32,
            height as u32,
            if alpha {
                image::ExtendedColorType::Rgba8
            } else {
                image::ExtendedColorType::Rgb8
            },
        )
        .map_err(|e| ImageError::unsupported("BMP", e.to_string()))?;
    std::io::Write::flush(&mut w).map_err(|e| ImageError::io(path, e))
}

/// Writes 8-bit RGB bytes as a JPEG of quality `quality` (1–100).
pub fn write_jpeg_rgb8(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
    quality: u8,
) -> Result<(), ImageError> {
    crate::buffer::check_buffer_length(width, height, 3, bytes.len())?;
    let file = std::fs::File::create(path).map_err(|e| ImageError::io(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    let mut enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut w, quality.clamp(1, 100));
    enc.encode(
        bytes,
        width as u32,
        height as u32,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| ImageError::unsupported("JPEG", e.to_string()))?;
    std::io::Write::flush(&mut w).map_err(|e| ImageError::io(path, e))
}

/// Writes linear RGB as a Radiance HDR (RGBE) file.
pub fn write_hdr_rgb32(path: &Path, image: &crate::Rgb32Image) -> Result<(), ImageError> {
    let file = std::fs::File::create(path).map_err(|e| ImageError::io(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    let pixels: Vec<image::Rgb<f32>> = image
        .pixels
        .iter()
        .map(|p| image::Rgb(p.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 })))
        .collect();
    image::codecs::hdr::HdrEncoder::new(&mut w)
        .encode(&pixels, image.width, image.height)
        .map_err(|e| ImageError::unsupported("Radiance HDR", e.to_string()))?;
    std::io::Write::flush(&mut w).map_err(|e| ImageError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 1 Radiance file written by hand (flat, uncompressed scanlines).
    fn rgbe_file(dir: &Path) -> std::path::PathBuf {
        let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n".to_vec();
        // 1.0 = 128 × 2^(129−136) · ... : mantissa 128, exponent 129 gives 1.0.
        bytes.extend_from_slice(&[128, 64, 32, 129]);
        // 8.0 in red: mantissa 128 with exponent 132.
        bytes.extend_from_slice(&[128, 0, 0, 132]);
        let p = dir.join("two.hdr");
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn radiance_hdr_reads_linear_values_beyond_one() {
        let dir = std::env::temp_dir().join(format!("luz-texture-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = rgbe_file(&dir);
        let i = read_texture_image(&p, None).unwrap();
        assert_eq!((i.width, i.height), (2, 1));
        assert!(i.linear);
        let close = |a: f32, b: f32| (a - b).abs() < 1e-2 * b.max(1.0);
        let [r, g, b, a] = i.pixels[0];
        assert!(
            close(r, 1.0) && close(g, 0.5) && close(b, 0.25) && a == 1.0,
            "{:?}",
            i.pixels[0]
        );
        assert!(close(i.pixels[1][0], 8.0), "{:?}", i.pixels[1]);
        // A damaged file is an error, not a panic.
        std::fs::write(
            dir.join("bad.hdr"),
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 9 +X 9\n\x01",
        )
        .unwrap();
        assert!(read_texture_image(&dir.join("bad.hdr"), None).is_err());
        assert!(read_texture_image(&dir.join("none.xyz"), None).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn png_codes_are_read_as_fractions_with_alpha() {
        let dir = std::env::temp_dir().join(format!("luz-texture-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.png");
        crate::write_png_rgba8(&p, 2, 1, &[255, 0, 51, 255, 0, 0, 0, 0]).unwrap();
        let i = read_texture_image(&p, Some(TextureFormat::Png)).unwrap();
        assert!(!i.linear && i.has_alpha);
        assert_eq!(i.pixels[0], [1.0, 0.0, 0.2, 1.0]);
        assert_eq!(i.pixels[1][3], 0.0);
        std::fs::remove_dir_all(&dir).ok();
    }
}
