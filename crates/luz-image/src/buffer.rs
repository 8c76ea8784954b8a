//! In-memory image buffers and the sRGB transfer functions that convert
//! between them.
//!
//! All buffers are row-major with the top row first: the pixel at column `x`
//! and row `y` is `pixels[y * width + x]`.

use crate::error::ImageError;

/// Returns `width * height`, or an [`ImageError::InvalidDimensions`] if the
/// product overflows `usize`.
pub(crate) fn checked_pixel_count(width: usize, height: usize) -> Result<usize, ImageError> {
    width
        .checked_mul(height)
        .ok_or(ImageError::InvalidDimensions {
            width,
            height,
            reason: "the pixel count overflows usize",
        })
}

/// Checks that a buffer of `actual` elements matches `width * height *
/// channels`.
pub(crate) fn check_buffer_length(
    width: usize,
    height: usize,
    channels: usize,
    actual: usize,
) -> Result<(), ImageError> {
    let expected = checked_pixel_count(width, height)?
        .checked_mul(channels)
        .ok_or(ImageError::InvalidDimensions {
            width,
            height,
            reason: "the element count overflows usize",
        })?;
    if expected == actual {
        Ok(())
    } else {
        Err(ImageError::BufferSizeMismatch { expected, actual })
    }
}

/// Converts one sRGB-encoded component in `[0, 1]` to linear light (the IEC
/// 61966-2-1 electro-optical transfer function).
///
/// Values outside `[0, 1]` are extended with the same formula (mirrored for
/// negatives) rather than clamped.
pub fn srgb_to_linear(encoded: f32) -> f32 {
    if encoded.abs() <= 0.040_45 {
        encoded / 12.92
    } else {
        encoded.signum() * ((encoded.abs() + 0.055) / 1.055).powf(2.4)
    }
}

/// Converts one linear-light component to sRGB encoding (the inverse of
/// [`srgb_to_linear`]).
///
/// Values outside `[0, 1]` are extended with the same formula (mirrored for
/// negatives) rather than clamped.
pub fn linear_to_srgb(linear: f32) -> f32 {
    if linear.abs() <= 0.003_130_8 {
        linear * 12.92
    } else {
        linear.signum() * (1.055 * linear.abs().powf(1.0 / 2.4) - 0.055)
    }
}

/// Quantises a linear-light component to an 8-bit sRGB code value: the value
/// is clamped to `[0, 1]`, encoded and rounded to nearest. NaN maps to 0.
pub fn linear_to_srgb8(linear: f32) -> u8 {
    if linear.is_nan() {
        return 0;
    }
    let encoded = linear_to_srgb(linear.clamp(0.0, 1.0));
    // The clamp above keeps the product in [0, 255], so the cast is exact.
    (encoded * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8
}

/// Converts an 8-bit sRGB code value to linear light in `[0, 1]`.
pub fn srgb8_to_linear(code: u8) -> f32 {
    srgb_to_linear(f32::from(code) / 255.0)
}

/// A linear-light floating-point RGB image, the renderer's native output.
///
/// Values are unbounded (HDR): `1.0` is nominal white, but anything
/// non-negative is meaningful. Conversion to 8-bit clamps.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgb32Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` linear RGB triples, row-major, top row first.
    pub pixels: Vec<[f32; 3]>,
}

impl Rgb32Image {
    /// Creates a black image.
    ///
    /// # Panics
    ///
    /// Panics if `width * height` overflows `usize` (like `vec!` does); use
    /// [`Rgb32Image::try_new`] to get an error instead.
    pub fn new(width: usize, height: usize) -> Self {
        Self::try_new(width, height).expect("image dimensions overflow usize")
    }

    /// Creates a black image, failing if `width * height` overflows.
    pub fn try_new(width: usize, height: usize) -> Result<Self, ImageError> {
        let count = checked_pixel_count(width, height)?;
        Ok(Self {
            width,
            height,
            pixels: vec![[0.0; 3]; count],
        })
    }

    /// Wraps an existing pixel vector, checking that it holds exactly
    /// `width * height` pixels.
    pub fn from_pixels(
        width: usize,
        height: usize,
        pixels: Vec<[f32; 3]>,
    ) -> Result<Self, ImageError> {
        check_buffer_length(width, height, 1, pixels.len())?;
        Ok(Self {
            width,
            height,
            pixels,
        })
    }

    /// Returns the pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<[f32; 3]> {
        if x < self.width && y < self.height {
            self.pixels.get(y * self.width + x).copied()
        } else {
            None
        }
    }

    /// Returns a mutable reference to the pixel at column `x`, row `y`, or
    /// `None` outside the image.
    pub fn get_mut(&mut self, x: usize, y: usize) -> Option<&mut [f32; 3]> {
        if x < self.width && y < self.height {
            self.pixels.get_mut(y * self.width + x)
        } else {
            None
        }
    }

    /// Encodes the image as 8-bit sRGB: each component is clamped to
    /// `[0, 1]`, sRGB-encoded and rounded (NaN becomes 0).
    pub fn to_srgb8(&self) -> Rgb8Image {
        Rgb8Image {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|pixel| pixel.map(linear_to_srgb8))
                .collect(),
        }
    }
}

/// An 8-bit-per-component RGB image, normally sRGB-encoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` RGB triples, row-major, top row first.
    pub pixels: Vec<[u8; 3]>,
}

impl Rgb8Image {
    /// Creates a black image.
    ///
    /// # Panics
    ///
    /// Panics if `width * height` overflows `usize`; use
    /// [`Rgb8Image::try_new`] to get an error instead.
    pub fn new(width: usize, height: usize) -> Self {
        Self::try_new(width, height).expect("image dimensions overflow usize")
    }

    /// Creates a black image, failing if `width * height` overflows.
    pub fn try_new(width: usize, height: usize) -> Result<Self, ImageError> {
        let count = checked_pixel_count(width, height)?;
        Ok(Self {
            width,
            height,
            pixels: vec![[0; 3]; count],
        })
    }

    /// Wraps an existing pixel vector, checking that it holds exactly
    /// `width * height` pixels.
    pub fn from_pixels(
        width: usize,
        height: usize,
        pixels: Vec<[u8; 3]>,
    ) -> Result<Self, ImageError> {
        check_buffer_length(width, height, 1, pixels.len())?;
        Ok(Self {
            width,
            height,
            pixels,
        })
    }

    /// Copies an interleaved `R, G, B, R, G, B, ...` byte buffer of exactly
    /// `width * height * 3` bytes.
    pub fn from_bytes(width: usize, height: usize, bytes: &[u8]) -> Result<Self, ImageError> {
        check_buffer_length(width, height, 3, bytes.len())?;
        Ok(Self {
            width,
            height,
            pixels: bytes
                .chunks_exact(3)
                .map(|chunk| [chunk[0], chunk[1], chunk[2]])
                .collect(),
        })
    }

    /// The pixels as one interleaved `R, G, B, ...` byte slice.
    pub fn as_bytes(&self) -> &[u8] {
        self.pixels.as_flattened()
    }

    /// Returns the pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<[u8; 3]> {
        if x < self.width && y < self.height {
            self.pixels.get(y * self.width + x).copied()
        } else {
            None
        }
    }

    /// Returns a mutable reference to the pixel at column `x`, row `y`, or
    /// `None` outside the image.
    pub fn get_mut(&mut self, x: usize, y: usize) -> Option<&mut [u8; 3]> {
        if x < self.width && y < self.height {
            self.pixels.get_mut(y * self.width + x)
        } else {
            None
        }
    }

    /// Decodes the sRGB code values to linear light.
    pub fn to_linear(&self) -> Rgb32Image {
        let table = srgb8_to_linear_table();
        Rgb32Image {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|pixel| pixel.map(|code| table[usize::from(code)]))
                .collect(),
        }
    }

    /// Adds an opaque alpha channel.
    pub fn to_rgba8(&self) -> Rgba8Image {
        Rgba8Image {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|&[red, green, blue]| [red, green, blue, u8::MAX])
                .collect(),
        }
    }
}

/// An 8-bit-per-component RGBA image (straight, not premultiplied, alpha).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgba8Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` RGBA quadruples, row-major, top row first.
    pub pixels: Vec<[u8; 4]>,
}

impl Rgba8Image {
    /// Creates a fully transparent black image.
    ///
    /// # Panics
    ///
    /// Panics if `width * height` overflows `usize`; use
    /// [`Rgba8Image::try_new`] to get an error instead.
    pub fn new(width: usize, height: usize) -> Self {
        Self::try_new(width, height).expect("image dimensions overflow usize")
    }

    /// Creates a fully transparent black image, failing if `width * height`
    /// overflows.
    pub fn try_new(width: usize, height: usize) -> Result<Self, ImageError> {
        let count = checked_pixel_count(width, height)?;
        Ok(Self {
            width,
            height,
            pixels: vec![[0; 4]; count],
        })
    }

    /// Wraps an existing pixel vector, checking that it holds exactly
    /// `width * height` pixels.
    pub fn from_pixels(
        width: usize,
        height: usize,
        pixels: Vec<[u8; 4]>,
    ) -> Result<Self, ImageError> {
        check_buffer_length(width, height, 1, pixels.len())?;
        Ok(Self {
            width,
            height,
            pixels,
        })
    }

    /// Copies an interleaved `R, G, B, A, ...` byte buffer of exactly
    /// `width * height * 4` bytes.
    pub fn from_bytes(width: usize, height: usize, bytes: &[u8]) -> Result<Self, ImageError> {
        check_buffer_length(width, height, 4, bytes.len())?;
        Ok(Self {
            width,
            height,
            pixels: bytes
                .chunks_exact(4)
                .map(|chunk| [chunk[0], chunk[1], chunk[2], chunk[3]])
                .collect(),
        })
    }

    /// The pixels as one interleaved `R, G, B, A, ...` byte slice.
    pub fn as_bytes(&self) -> &[u8] {
        self.pixels.as_flattened()
    }

    /// Returns the pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<[u8; 4]> {
        if x < self.width && y < self.height {
            self.pixels.get(y * self.width + x).copied()
        } else {
            None
        }
    }

    /// Returns a mutable reference to the pixel at column `x`, row `y`, or
    /// `None` outside the image.
    pub fn get_mut(&mut self, x: usize, y: usize) -> Option<&mut [u8; 4]> {
        if x < self.width && y < self.height {
            self.pixels.get_mut(y * self.width + x)
        } else {
            None
        }
    }

    /// Drops the alpha channel (no compositing: the colour is kept as is).
    pub fn to_rgb8(&self) -> Rgb8Image {
        Rgb8Image {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|&[red, green, blue, _]| [red, green, blue])
                .collect(),
        }
    }
}

/// The 256 linear values of the 8-bit sRGB code values.
pub(crate) fn srgb8_to_linear_table() -> [f32; 256] {
    let mut table = [0.0; 256];
    for (code, entry) in table.iter_mut().enumerate() {
        // `code` < 256, so the conversion to u8 is exact.
        *entry = srgb8_to_linear(code as u8);
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_code_value() {
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb8_to_linear(code)), code);
        }
    }

    #[test]
    fn srgb_extremes_and_nan() {
        assert_eq!(linear_to_srgb8(-1.0), 0);
        assert_eq!(linear_to_srgb8(7.0), 255);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        assert!((srgb8_to_linear(255) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-5);
    }

    #[test]
    fn constructors_check_sizes() {
        assert!(Rgb32Image::from_pixels(2, 2, vec![[0.0; 3]; 3]).is_err());
        assert!(Rgb8Image::from_bytes(2, 1, &[0; 5]).is_err());
        assert!(Rgba8Image::from_bytes(1, 1, &[1, 2, 3, 4]).is_ok());
        assert!(Rgb8Image::try_new(usize::MAX, 2).is_err());
        let image = Rgb8Image::from_bytes(2, 1, &[1, 2, 3, 4, 5, 6]).unwrap();
        assert_eq!(image.get(1, 0), Some([4, 5, 6]));
        assert_eq!(image.get(2, 0), None);
        assert_eq!(image.as_bytes(), &[1, 2, 3, 4, 5, 6]);
        assert_eq!(image.to_rgba8().to_rgb8(), image);
    }
}
