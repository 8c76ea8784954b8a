//! PNG reading and writing through the `png` crate.
//!
//! Written files are 8-bit, non-interlaced and tagged as sRGB. Reading
//! accepts every colour type and bit depth PNG allows and converts it to
//! 8-bit RGB or RGBA.

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::Path;

use crate::buffer::{check_buffer_length, Rgb8Image, Rgba8Image};
use crate::error::ImageError;

/// The most memory the PNG decoder may allocate (1 GiB): enough for a
/// 16-bit RGBA 8K image, small enough to refuse absurd headers.
const DECODER_MEMORY_LIMIT: usize = 1 << 30;

/// Checks that a size is nonzero and fits in PNG's 32-bit header fields.
fn png_dimensions(width: usize, height: usize) -> Result<(u32, u32), ImageError> {
    if width == 0 || height == 0 {
        return Err(ImageError::InvalidDimensions {
            width,
            height,
            reason: "PNG images must be at least 1x1",
        });
    }
    match (u32::try_from(width), u32::try_from(height)) {
        (Ok(png_width), Ok(png_height)) if png_width < (1 << 31) && png_height < (1 << 31) => {
            Ok((png_width, png_height))
        }
        _ => Err(ImageError::InvalidDimensions {
            width,
            height,
            reason: "PNG dimensions must be below 2^31",
        }),
    }
}

/// Encodes `bytes` as an 8-bit PNG of the given colour type.
fn write_png(
    path: &Path,
    width: usize,
    height: usize,
    color: png::ColorType,
    bytes: &[u8],
) -> Result<(), ImageError> {
    let channels = match color {
        png::ColorType::Rgba => 4,
        _ => 3,
    };
    check_buffer_length(width, height, channels, bytes.len())?;
    encode_png(path, width, height, color, png::BitDepth::Eight, bytes)
}

/// Encode `bytes` (already in PNG's sample order) to `path`.
fn encode_png(
    path: &Path,
    width: usize,
    height: usize,
    color: png::ColorType,
    depth: png::BitDepth,
    bytes: &[u8],
) -> Result<(), ImageError> {
    let (png_width, png_height) = png_dimensions(width, height)?;
    let file = File::create(path).map_err(|source| ImageError::io(path, source))?;
    let encoding_error = |source| ImageError::PngEncoding {
        path: path.to_path_buf(),
        source,
    };
    let mut stream = BufWriter::new(file);
    let mut encoder = png::Encoder::new(&mut stream, png_width, png_height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = encoder.write_header().map_err(encoding_error)?;
    writer.write_image_data(bytes).map_err(encoding_error)?;
    writer.finish().map_err(encoding_error)?;
    stream
        .flush()
        .map_err(|source| ImageError::io(path, source))
}

/// Writes an 8-bit RGB PNG from an interleaved `R, G, B, ...` buffer of
/// exactly `width * height * 3` bytes (top row first), tagged as sRGB.
pub fn write_png_rgb8(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), ImageError> {
    write_png(path.as_ref(), width, height, png::ColorType::Rgb, bytes)
}

/// Writes an 8-bit RGBA PNG (straight alpha) from an interleaved
/// `R, G, B, A, ...` buffer of exactly `width * height * 4` bytes.
pub fn write_png_rgba8(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), ImageError> {
    write_png(path.as_ref(), width, height, png::ColorType::Rgba, bytes)
}

/// Rounds a 16-bit sample to the nearest 8-bit one.
fn sixteen_to_eight(high: u8, low: u8) -> u8 {
    let value = u32::from(u16::from_be_bytes([high, low]));
    // (value * 255 + 32767) / 65535 is at most 255.
    ((value * 255 + 32_767) / 65_535) as u8
}

/// The first frame of the PNG file at `path` decoded with `transformations`,
/// and its bytes; `None` when `wanted` refuses the file's header.
pub(crate) fn decode_first_frame(
    path: &Path,
    transformations: png::Transformations,
    wanted: impl Fn(&png::Info) -> bool,
) -> Result<Option<(png::OutputInfo, Vec<u8>)>, ImageError> {
    let file = File::open(path).map_err(|source| ImageError::io(path, source))?;
    let decoding_error = |source| ImageError::PngDecoding {
        path: path.to_path_buf(),
        source,
    };
    let mut decoder = png::Decoder::new_with_limits(
        BufReader::new(file),
        png::Limits {
            bytes: DECODER_MEMORY_LIMIT,
        },
    );
    decoder.set_transformations(transformations);
    let mut reader = decoder.read_info().map_err(decoding_error)?;
    if !wanted(reader.info()) {
        return Ok(None);
    }
    let (w, h) = reader.info().size();
    crate::texture_io::check_decode_size(u64::from(w), u64::from(h))?;
    let mut buffer = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buffer).map_err(decoding_error)?;
    Ok(Some((frame, buffer)))
}

/// Reads any PNG and returns it as 8-bit RGBA (opaque where the file has no
/// alpha or transparency chunk).
///
/// Palettes are expanded, grey is replicated to R, G and B, low bit depths
/// are scaled up and 16-bit samples are rounded to 8 bits. Colour-space
/// chunks (gAMA, iCCP, ...) are ignored: the code values are returned as
/// stored. For animated PNGs only the first frame is read.
pub fn read_png_rgba8(path: impl AsRef<Path>) -> Result<Rgba8Image, ImageError> {
    let path = path.as_ref();
    let (frame, buffer) = decode_first_frame(path, png::Transformations::EXPAND, |_| true)?
        .ok_or_else(|| ImageError::malformed("PNG", "no frame"))?;
    let width = frame.width as usize;
    let height = frame.height as usize;
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => {
            return Err(ImageError::malformed(
                "PNG",
                "palette was not expanded (missing PLTE chunk?)",
            ))
        }
    };
    let bytes_per_sample = match frame.bit_depth {
        png::BitDepth::Eight => 1,
        png::BitDepth::Sixteen => 2,
        other => {
            return Err(ImageError::unsupported(
                "PNG",
                format!("unexpected bit depth {other:?} after expansion"),
            ))
        }
    };
    let bytes_per_pixel = channels * bytes_per_sample;
    let row_bytes = width * bytes_per_pixel;
    if frame.line_size < row_bytes || buffer.len() < frame.line_size * height {
        return Err(ImageError::malformed("PNG", "decoded frame is too small"));
    }
    let mut pixels = Vec::with_capacity(width * height);
    for row in buffer.chunks(frame.line_size).take(height) {
        for pixel in row[..row_bytes].chunks_exact(bytes_per_pixel) {
            let sample = |index: usize| -> u8 {
                if bytes_per_sample == 2 {
                    sixteen_to_eight(pixel[2 * index], pixel[2 * index + 1])
                } else {
                    pixel[index]
                }
            };
            pixels.push(match channels {
                1 => {
                    let grey = sample(0);
                    [grey, grey, grey, u8::MAX]
                }
                2 => {
                    let grey = sample(0);
                    [grey, grey, grey, sample(1)]
                }
                3 => [sample(0), sample(1), sample(2), u8::MAX],
                _ => [sample(0), sample(1), sample(2), sample(3)],
            });
        }
    }
    Rgba8Image::from_pixels(width, height, pixels)
}

/// The palette index of every pixel of an indexed (palette) PNG file, row
/// by row from the top; `None` for other PNG files.
pub fn read_png_palette_indices(path: impl AsRef<Path>) -> Result<Option<Vec<u8>>, ImageError> {
    let Some((frame, buffer)) =
        decode_first_frame(path.as_ref(), png::Transformations::IDENTITY, |info| {
            info.color_type == png::ColorType::Indexed
        })?
    else {
        return Ok(None);
    };
    let bits = frame.bit_depth as usize;
    let (width, height) = (frame.width as usize, frame.height as usize);
    let per_byte = 8 / bits.clamp(1, 8);
    let mask = ((1u16 << bits.min(8)) - 1) as u8;
    let mut out = Vec::with_capacity(width * height);
    for row in buffer.chunks(frame.line_size).take(height) {
        for x in 0..width {
            let byte = row[x / per_byte];
            let shift = 8 - bits * (x % per_byte + 1);
            out.push((byte >> shift) & mask);
        }
    }
    Ok(Some(out))
}

/// Reads any PNG and returns its colour as 8-bit RGB, discarding alpha (the
/// stored colour is kept; nothing is composited).
///
/// See [`read_png_rgba8`] for the conversions applied.
pub fn read_png(path: impl AsRef<Path>) -> Result<Rgb8Image, ImageError> {
    read_png_rgba8(path).map(|image| image.to_rgb8())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::TemporaryDirectory;

    /// Writes a PNG of arbitrary colour type and depth with the `png` crate.
    fn write_raw_png(
        path: &Path,
        width: u32,
        height: u32,
        color: png::ColorType,
        depth: png::BitDepth,
        palette: Option<Vec<u8>>,
        data: &[u8],
    ) {
        let file = File::create(path).unwrap();
        let mut encoder = png::Encoder::new(BufWriter::new(file), width, height);
        encoder.set_color(color);
        encoder.set_depth(depth);
        if let Some(palette) = palette {
            encoder.set_palette(palette);
        }
        let mut writer = encoder.write_header().unwrap();
        writer.write_image_data(data).unwrap();
    }

    #[test]
    fn rgb8_round_trip() {
        let directory = TemporaryDirectory::new("png_rgb8");
        let path = directory.path().join("image.png");
        let bytes: Vec<u8> = (0..2 * 3 * 3).map(|value| (value * 13) as u8).collect();
        write_png_rgb8(&path, 3, 2, &bytes).unwrap();
        let image = read_png(&path).unwrap();
        assert_eq!((image.width, image.height), (3, 2));
        assert_eq!(image.as_bytes(), &bytes[..]);
    }

    #[test]
    fn rgba8_round_trip() {
        let directory = TemporaryDirectory::new("png_rgba8");
        let path = directory.path().join("image.png");
        let bytes: Vec<u8> = (0..2 * 2 * 4).map(|value| (value * 17) as u8).collect();
        write_png_rgba8(&path, 2, 2, &bytes).unwrap();
        assert_eq!(read_png_rgba8(&path).unwrap().as_bytes(), &bytes[..]);
        let rgb = read_png(&path).unwrap();
        assert_eq!(rgb.pixels[1], [bytes[4], bytes[5], bytes[6]]);
    }

    #[test]
    fn sixteen_bit_grey_palette_and_low_depth() {
        let directory = TemporaryDirectory::new("png_formats");
        let path = directory.path().join("rgb16.png");
        // One pixel: R = 0xFFFF, G = 0x8080, B = 0x0101.
        write_raw_png(
            &path,
            1,
            1,
            png::ColorType::Rgb,
            png::BitDepth::Sixteen,
            None,
            &[0xFF, 0xFF, 0x80, 0x80, 0x01, 0x01],
        );
        assert_eq!(read_png(&path).unwrap().pixels, vec![[255, 128, 1]]);

        let path = directory.path().join("grey_alpha16.png");
        write_raw_png(
            &path,
            1,
            1,
            png::ColorType::GrayscaleAlpha,
            png::BitDepth::Sixteen,
            None,
            &[0x40, 0x00, 0x00, 0x00],
        );
        // 0x4000 = 16384 -> 16384 * 255 / 65535 = 63.75 -> 64.
        assert_eq!(read_png_rgba8(&path).unwrap().pixels, vec![[64, 64, 64, 0]]);

        let path = directory.path().join("palette.png");
        write_raw_png(
            &path,
            2,
            1,
            png::ColorType::Indexed,
            png::BitDepth::Eight,
            Some(vec![10, 20, 30, 40, 50, 60]),
            &[1, 0],
        );
        assert_eq!(
            read_png(&path).unwrap().pixels,
            vec![[40, 50, 60], [10, 20, 30]]
        );

        let path = directory.path().join("grey1.png");
        // 1-bit grey, 3 pixels: 1, 0, 1 packed into one byte.
        write_raw_png(
            &path,
            3,
            1,
            png::ColorType::Grayscale,
            png::BitDepth::One,
            None,
            &[0b1010_0000],
        );
        assert_eq!(
            read_png(&path).unwrap().pixels,
            vec![[255; 3], [0; 3], [255; 3]]
        );
    }

    #[test]
    fn bad_input_gives_errors() {
        let directory = TemporaryDirectory::new("png_errors");
        let path = directory.path().join("bad.png");
        assert!(matches!(
            write_png_rgb8(&path, 2, 2, &[0; 11]),
            Err(ImageError::BufferSizeMismatch {
                expected: 12,
                actual: 11
            })
        ));
        assert!(matches!(
            write_png_rgb8(&path, 0, 2, &[]),
            Err(ImageError::InvalidDimensions { .. })
        ));
        std::fs::write(&path, b"not a png at all").unwrap();
        let error = read_png(&path).unwrap_err();
        assert!(matches!(error, ImageError::PngDecoding { .. }));
        assert!(error.to_string().contains("bad.png"));
        assert!(matches!(
            read_png(directory.path().join("missing.png")),
            Err(ImageError::Io { .. })
        ));
    }
}

/// Writes 16-bit RGB samples (`width * height * 3` values, row-major, top row
/// first) as a 16-bit PNG.
pub fn write_png_rgb16(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    samples: &[u16],
) -> Result<(), ImageError> {
    write_png16(path.as_ref(), width, height, png::ColorType::Rgb, samples)
}

/// Writes 16-bit RGBA samples (`width * height * 4`, alpha not premultiplied) as
/// a 16-bit PNG.
pub fn write_png_rgba16(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    samples: &[u16],
) -> Result<(), ImageError> {
    write_png16(path.as_ref(), width, height, png::ColorType::Rgba, samples)
}

/// Writes 16-bit grey samples (`width * height`) as a 16-bit greyscale PNG.
pub fn write_png_gray16(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    samples: &[u16],
) -> Result<(), ImageError> {
    write_png16(
        path.as_ref(),
        width,
        height,
        png::ColorType::Grayscale,
        samples,
    )
}

/// Writes 16-bit grey and alpha samples (`width * height * 2`) as a 16-bit
/// grey-alpha PNG.
pub fn write_png_gray_alpha16(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    samples: &[u16],
) -> Result<(), ImageError> {
    write_png16(
        path.as_ref(),
        width,
        height,
        png::ColorType::GrayscaleAlpha,
        samples,
    )
}

fn write_png16(
    path: &Path,
    width: usize,
    height: usize,
    color: png::ColorType,
    samples: &[u16],
) -> Result<(), ImageError> {
    let channels = match color {
        png::ColorType::Rgba => 4,
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        _ => 3,
    };
    check_buffer_length(width, height, channels, samples.len())?;
    // PNG stores 16-bit samples big-endian.
    let bytes: Vec<u8> = samples.iter().flat_map(|s| s.to_be_bytes()).collect();
    encode_png(path, width, height, color, png::BitDepth::Sixteen, &bytes)
}

#[cfg(test)]
mod sixteen_bit_tests {
    use super::*;

    #[test]
    fn sixteen_bit_png_keeps_every_sample() {
        let dir = std::env::temp_dir().join(format!("luz-png16-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.png");
        let samples: Vec<u16> = (0..2 * 3 * 3).map(|i| (i as u16) * 3851).collect();
        write_png_rgb16(&p, 3, 2, &samples).unwrap();
        let mut decoder = png::Decoder::new(BufReader::new(File::open(&p).unwrap()));
        decoder.set_transformations(png::Transformations::IDENTITY);
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(
            (info.width, info.height, info.bit_depth),
            (3, 2, png::BitDepth::Sixteen)
        );
        let back: Vec<u16> = buf[..info.buffer_size()]
            .chunks(2)
            .map(|b| u16::from_be_bytes([b[0], b[1]]))
            .collect();
        assert_eq!(back, samples);
        assert!(write_png_rgb16(&p, 3, 2, &samples[1..]).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
