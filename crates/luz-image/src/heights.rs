//! Height-field images: an image file's pixels as the 16-bit heights POV-Ray
//! 3.7 makes of them (`height_field { png "file" }`), not as colours. The rule
//! depends on how the file stores its pixels, as POV-Ray's does:
//! - palette images (PNG with a palette, GIF): the index × 256;
//! - grey images: the grey value × 65535 (8-bit values as v/255);
//! - colour images of 8 bits a channel: red the high byte, green the low byte,
//!   `(r · 256 + g) · 255` of the channel values in [0, 1];
//! - colour images of more bits (16-bit PNG, HDR, OpenEXR): POV-Ray's grey
//!   (0.297 r + 0.589 g + 0.114 b) × 65535.
//!
//! The values are taken as stored: no gamma is applied, as POV-Ray applies
//! none to height fields. Conversions keep POV-Ray's single-precision steps.

use std::path::Path;

use crate::texture_io::{check_decode_size, TextureFormat};
use crate::ImageError;

/// Heights read from an image.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` heights, row-major, top row first.
    pub heights: Vec<u16>,
}

/// A grey value in [0, 1] as POV-Ray's height: `(HF_VAL)(g * 65535.0f)`.
pub fn grey_height(g: f32) -> u16 {
    (g * 65535.0f32) as i64 as u16
}

/// An 8-bit colour's height: red the high byte, green the low one.
fn rgb8_height(r: u8, g: u8) -> u16 {
    let (r, g) = (f32::from(r) / 255.0, f32::from(g) / 255.0);
    ((f64::from(r) * 256.0 + f64::from(g)) * 255.0) as i64 as u16
}

/// A deep colour's height: POV-Ray's grey of it.
fn deep_height(r: f32, g: f32, b: f32) -> u16 {
    ((0.297 * f64::from(r) + 0.589 * f64::from(g) + 0.114 * f64::from(b)) * f64::from(65535.0f32))
        as i64 as u16
}

/// Read `path` (of `format`, or by its extension) as heights.
pub fn read_height_image(
    path: &Path,
    format: Option<TextureFormat>,
) -> Result<HeightImage, ImageError> {
    let format = TextureFormat::resolve(format, path)?;
    let image = match format {
        TextureFormat::Png => png_heights(path)?,
        TextureFormat::Gif => gif_heights(path)?,
        TextureFormat::Pnm => {
            let data = std::fs::read(path).map_err(|e| ImageError::io(path, e))?;
            let grey = data.starts_with(b"P5") || data.starts_with(b"P2");
            let i = crate::ppm::decode_ppm(&data)?;
            let heights = i
                .pixels
                .iter()
                .map(|p| {
                    if grey {
                        grey_height(f32::from(p[0]) / 255.0)
                    } else {
                        rgb8_height(p[0], p[1])
                    }
                })
                .collect();
            HeightImage {
                width: i.width,
                height: i.height,
                heights,
            }
        }
        TextureFormat::Exr => {
            let i = crate::exr::read_exr_rgb32(path)?;
            HeightImage {
                width: i.width,
                height: i.height,
                heights: i
                    .pixels
                    .iter()
                    .map(|p| deep_height(p[0], p[1], p[2]))
                    .collect(),
            }
        }
        _ => crate_heights(path, format)?,
    };
    if image.width < 2 || image.height < 2 {
        return Err(ImageError::InvalidDimensions {
            width: image.width,
            height: image.height,
            reason: "a height field needs an image of at least 2 × 2 pixels",
        });
    }
    Ok(image)
}

fn png_heights(path: &Path) -> Result<HeightImage, ImageError> {
    let (frame, buffer) =
        crate::png_io::decode_first_frame(path, png::Transformations::IDENTITY, |_| true)?
            .ok_or_else(|| ImageError::malformed("PNG", "no frame"))?;
    let (w, h) = (frame.width as usize, frame.height as usize);
    let bits = match frame.bit_depth {
        png::BitDepth::One => 1,
        png::BitDepth::Two => 2,
        png::BitDepth::Four => 4,
        png::BitDepth::Eight => 8,
        png::BitDepth::Sixteen => 16,
    };
    let channels = match frame.color_type {
        png::ColorType::Grayscale | png::ColorType::Indexed => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
    };
    if buffer.len() < frame.line_size * h {
        return Err(ImageError::malformed("PNG", "decoded frame is too small"));
    }
    // Sample `c` of pixel `x` in `row`, as its stored integer.
    let sample = |row: &[u8], x: usize, c: usize| -> u32 {
        let i = x * channels + c;
        match bits {
            16 => u32::from(u16::from_be_bytes([row[2 * i], row[2 * i + 1]])),
            8 => u32::from(row[i]),
            b => {
                let per_byte = 8 / b;
                let byte = row[i / per_byte];
                let shift = 8 - b * (i % per_byte + 1);
                u32::from((byte >> shift) & ((1u8 << b) - 1))
            }
        }
    };
    let max = (1u32 << bits) - 1;
    let mut heights = Vec::with_capacity(w * h);
    for row in buffer.chunks(frame.line_size).take(h) {
        for x in 0..w {
            heights.push(match frame.color_type {
                png::ColorType::Indexed => (sample(row, x, 0) * 256) as u16,
                png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha => {
                    if bits == 16 {
                        grey_height(sample(row, x, 0) as f32 / 65535.0)
                    } else {
                        // Low bit depths are widened to 8 bits first.
                        let v8 = sample(row, x, 0) * (255 / max);
                        grey_height(v8 as f32 / 255.0)
                    }
                }
                _ if bits == 16 => {
                    let c = |i| sample(row, x, i) as f32 / 65535.0;
                    deep_height(c(0), c(1), c(2))
                }
                _ => rgb8_height(sample(row, x, 0) as u8, sample(row, x, 1) as u8),
            });
        }
    }
    Ok(HeightImage {
        width: w,
        height: h,
        heights,
    })
}

fn gif_heights(path: &Path) -> Result<HeightImage, ImageError> {
    let (width, height, indices) = read_gif_palette_indices(path)?;
    Ok(HeightImage {
        width,
        height,
        heights: indices.into_iter().map(|i| u16::from(i) * 256).collect(),
    })
}

/// A Fractint continuous-potential file (`height_field { pot "f.pot" }`):
/// a GIF twice as wide as the field, whose left half holds each height's
/// high byte and right half its low byte, as palette indices (the palette
/// itself unused), as POV-Ray reads it.
pub fn read_pot_heights(path: &Path) -> Result<HeightImage, ImageError> {
    let (w, height, indices) = read_gif_palette_indices(path)?;
    if w % 2 != 0 {
        return Err(ImageError::malformed(
            "POT",
            format!(
                "{}: a POT file's width is even ({w} is not)",
                path.display()
            ),
        ));
    }
    let width = w / 2;
    let heights = (0..height)
        .flat_map(|y| {
            let row = &indices[y * w..(y + 1) * w];
            (0..width).map(move |x| u16::from(row[x]) << 8 | u16::from(row[x + width]))
        })
        .collect();
    Ok(HeightImage {
        width,
        height,
        heights,
    })
}

/// A GIF's palette index of every pixel of its canvas (its first frame placed
/// on it, index 0 around), rows top first: (width, height, indices).
pub fn read_gif_palette_indices(path: &Path) -> Result<(usize, usize, Vec<u8>), ImageError> {
    let file = std::fs::File::open(path).map_err(|e| ImageError::io(path, e))?;
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options
        .read_info(std::io::BufReader::new(file))
        .map_err(|e| ImageError::malformed("GIF", format!("{}: {e}", path.display())))?;
    let (w, h) = (decoder.width() as usize, decoder.height() as usize);
    check_decode_size(w as u64, h as u64)?;
    let frame = decoder
        .read_next_frame()
        .map_err(|e| ImageError::malformed("GIF", format!("{}: {e}", path.display())))?
        .ok_or_else(|| ImageError::malformed("GIF", "no frame"))?;
    let mut indices = vec![0u8; w * h];
    let (fl, ft) = (frame.left as usize, frame.top as usize);
    for y in 0..frame.height as usize {
        for x in 0..frame.width as usize {
            let (cx, cy) = (fl + x, ft + y);
            if cx < w && cy < h {
                indices[cy * w + cx] = frame.buffer[y * frame.width as usize + x];
            }
        }
    }
    Ok((w, h, indices))
}

fn crate_heights(path: &Path, format: TextureFormat) -> Result<HeightImage, ImageError> {
    let decoded = crate::texture_io::decode_with_image_crate(path, format)?;
    let (w, h) = (decoded.width() as usize, decoded.height() as usize);
    use image::DynamicImage as D;
    let heights: Vec<u16> = match &decoded {
        D::ImageLuma8(i) => i
            .pixels()
            .map(|p| grey_height(f32::from(p.0[0]) / 255.0))
            .collect(),
        D::ImageLumaA8(i) => i
            .pixels()
            .map(|p| grey_height(f32::from(p.0[0]) / 255.0))
            .collect(),
        D::ImageLuma16(i) => i
            .pixels()
            .map(|p| grey_height(f32::from(p.0[0]) / 65535.0))
            .collect(),
        D::ImageLumaA16(i) => i
            .pixels()
            .map(|p| grey_height(f32::from(p.0[0]) / 65535.0))
            .collect(),
        D::ImageRgb8(i) => i.pixels().map(|p| rgb8_height(p.0[0], p.0[1])).collect(),
        D::ImageRgba8(i) => i.pixels().map(|p| rgb8_height(p.0[0], p.0[1])).collect(),
        other => other
            .to_rgb32f()
            .pixels()
            .map(|p| deep_height(p.0[0], p.0[1], p.0[2]))
            .collect(),
    };
    Ok(HeightImage {
        width: w,
        height: h,
        heights,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pot_file_pairs_its_halves_into_16_bit_heights() {
        // 4 × 2 indices: the left two columns high bytes, the right two low.
        let dir = std::env::temp_dir().join(format!("luz-pot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.pot");
        let palette: Vec<u8> = (0..=255u8).flat_map(|i| [i, i, i]).collect();
        let mut e =
            gif::Encoder::new(std::fs::File::create(&path).unwrap(), 4, 2, &palette).unwrap();
        let frame = gif::Frame {
            width: 4,
            height: 2,
            buffer: std::borrow::Cow::Owned(vec![1, 2, 30, 40, 255, 0, 7, 9]),
            ..gif::Frame::default()
        };
        e.write_frame(&frame).unwrap();
        drop(e);
        let h = read_pot_heights(&path).unwrap();
        assert_eq!((h.width, h.height), (2, 2));
        assert_eq!(h.heights, vec![1 << 8 | 30, 2 << 8 | 40, 255 << 8 | 7, 9]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn povrays_conversions() {
        // 8-bit grey 255 is the top; 128 is 128·257 less float rounding.
        assert_eq!(grey_height(1.0), 65535);
        assert_eq!(grey_height(128.0 / 255.0), 32896);
        // Red high byte, green low byte: (1·256 + 0)·255.
        assert_eq!(rgb8_height(255, 0), 65280);
        assert_eq!(rgb8_height(0, 255), 255);
        assert_eq!(deep_height(1.0, 1.0, 1.0), 65534);
    }

    #[test]
    fn png_grey_palette_and_colour() {
        let dir = crate::test_support::TemporaryDirectory::new("heights");
        let write = |name: &str,
                     ct: png::ColorType,
                     depth: png::BitDepth,
                     palette: Option<Vec<u8>>,
                     data: &[u8]| {
            let path = dir.path().join(name);
            let f = std::fs::File::create(&path).unwrap();
            let mut e = png::Encoder::new(std::io::BufWriter::new(f), 2, 2);
            e.set_color(ct);
            e.set_depth(depth);
            if let Some(p) = palette {
                e.set_palette(p);
            }
            // Two rows alike.
            let both = [data, data].concat();
            e.write_header().unwrap().write_image_data(&both).unwrap();
            path
        };
        let g = write(
            "g.png",
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            None,
            &[0, 255],
        );
        assert_eq!(
            read_height_image(&g, None).unwrap().heights,
            vec![0, 65535, 0, 65535]
        );
        let g16 = write(
            "g16.png",
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            None,
            &[0x80, 0, 0xff, 0xff],
        );
        assert_eq!(
            read_height_image(&g16, None).unwrap().heights,
            vec![32768, 65535, 32768, 65535]
        );
        let p = write(
            "p.png",
            png::ColorType::Indexed,
            png::BitDepth::Eight,
            Some(vec![0; 9]),
            &[1, 2],
        );
        assert_eq!(
            read_height_image(&p, None).unwrap().heights,
            vec![256, 512, 256, 512]
        );
        let p4 = write(
            "p4.png",
            png::ColorType::Indexed,
            png::BitDepth::Four,
            Some(vec![0; 48]),
            &[0x3f],
        );
        assert_eq!(
            read_height_image(&p4, None).unwrap().heights,
            vec![768, 3840, 768, 3840]
        );
        let c = write(
            "c.png",
            png::ColorType::Rgb,
            png::BitDepth::Eight,
            None,
            &[1, 2, 9, 0, 255, 9],
        );
        assert_eq!(
            read_height_image(&c, None).unwrap().heights,
            vec![258, 255, 258, 255]
        );
    }
}
