//! Binary PPM (Netpbm `P6`) reading and writing.
//!
//! The format is a short ASCII header, `P6 <width> <height> <maxval>`,
//! followed by raw RGB samples, one byte each when `maxval` < 256 and two
//! big-endian bytes otherwise.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::buffer::{check_buffer_length, checked_pixel_count, Rgb8Image};
use crate::error::ImageError;

/// Writes 8-bit grey samples (`width * height`, top row first) as a binary PGM (P5).
pub fn write_pgm(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), ImageError> {
    write_pnm(path.as_ref(), width, height, bytes, 1)
}

/// Writes a binary (`P6`) PPM with `maxval` 255 from an interleaved
/// `R, G, B, ...` buffer of exactly `width * height * 3` bytes.
pub fn write_ppm(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), ImageError> {
    write_pnm(path.as_ref(), width, height, bytes, 3)
}

/// A binary PGM (`channels` 1, `P5`) or PPM (3, `P6`) with `maxval` 255.
fn write_pnm(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
    channels: usize,
) -> Result<(), ImageError> {
    let (magic, reason) = if channels == 1 {
        ("P5", "PGM images must be at least 1x1")
    } else {
        ("P6", "PPM images must be at least 1x1")
    };
    check_buffer_length(width, height, channels, bytes.len())?;
    if width == 0 || height == 0 {
        return Err(ImageError::InvalidDimensions {
            width,
            height,
            reason,
        });
    }
    let file = File::create(path).map_err(|source| ImageError::io(path, source))?;
    let mut stream = BufWriter::new(file);
    let write = |stream: &mut BufWriter<File>| -> std::io::Result<()> {
        write!(stream, "{magic}\n{width} {height}\n255\n")?;
        stream.write_all(bytes)?;
        stream.flush()
    };
    write(&mut stream).map_err(|source| ImageError::io(path, source))
}

/// Parses one whitespace-separated unsigned integer of the PPM header,
/// skipping `#` comments. Returns the value and the position after it.
fn header_number(
    data: &[u8],
    mut position: usize,
    what: &str,
) -> Result<(usize, usize), ImageError> {
    loop {
        match data.get(position) {
            Some(byte) if byte.is_ascii_whitespace() => position += 1,
            Some(b'#') => {
                while let Some(&byte) = data.get(position) {
                    position += 1;
                    if byte == b'\n' || byte == b'\r' {
                        break;
                    }
                }
            }
            _ => break,
        }
    }
    let start = position;
    let mut value: usize = 0;
    while let Some(&byte) = data.get(position) {
        if !byte.is_ascii_digit() {
            break;
        }
        value = value
            .checked_mul(10)
            .and_then(|value| value.checked_add(usize::from(byte - b'0')))
            .ok_or_else(|| ImageError::malformed("PPM", format!("{what} is too large")))?;
        position += 1;
    }
    if position == start {
        return Err(ImageError::malformed(
            "PPM",
            format!("expected the {what} in the header"),
        ));
    }
    Ok((value, position))
}

/// Decodes a binary PPM (`P6`) or PGM (`P5`, grey given as equal red, green and
/// blue) held in memory. Samples with `maxval` other than 255 are rescaled to 8
/// bits with rounding.
pub fn decode_ppm(data: &[u8]) -> Result<Rgb8Image, ImageError> {
    let channels = if data.starts_with(b"P6") {
        3
    } else if data.starts_with(b"P5") {
        1
    } else {
        return Err(ImageError::unsupported(
            "PPM",
            "only binary RGB (P6) and grey (P5) files are supported",
        ));
    };
    let (width, position) = header_number(data, 2, "width")?;
    let (height, position) = header_number(data, position, "height")?;
    let (maximum, position) = header_number(data, position, "maximum value")?;
    if !(1..=65_535).contains(&maximum) {
        return Err(ImageError::malformed(
            "PPM",
            format!("maximum value {maximum} is outside 1..=65535"),
        ));
    }
    // Exactly one whitespace byte separates the header from the samples.
    if !data.get(position).is_some_and(u8::is_ascii_whitespace) {
        return Err(ImageError::malformed(
            "PPM",
            "missing whitespace after the header",
        ));
    }
    let samples = &data[position + 1..];
    let bytes_per_sample = if maximum < 256 { 1 } else { 2 };
    let sample_count = checked_pixel_count(width, height)?
        .checked_mul(channels)
        .ok_or(ImageError::InvalidDimensions {
            width,
            height,
            reason: "the sample count overflows usize",
        })?;
    let needed =
        sample_count
            .checked_mul(bytes_per_sample)
            .ok_or(ImageError::InvalidDimensions {
                width,
                height,
                reason: "the byte count overflows usize",
            })?;
    if samples.len() < needed {
        return Err(ImageError::malformed(
            "PPM",
            format!(
                "{width}x{height} needs {needed} bytes of samples, file has {}",
                samples.len()
            ),
        ));
    }
    let rescale = |value: usize| -> u8 {
        // value <= maximum, so the result is at most 255.
        ((value.min(maximum) * 255 + maximum / 2) / maximum) as u8
    };
    let bytes: Vec<u8> = if bytes_per_sample == 1 {
        if maximum == 255 {
            samples[..needed].to_vec()
        } else {
            samples[..needed]
                .iter()
                .map(|&sample| rescale(usize::from(sample)))
                .collect()
        }
    } else {
        samples[..needed]
            .chunks_exact(2)
            .map(|pair| rescale(usize::from(u16::from_be_bytes([pair[0], pair[1]]))))
            .collect()
    };
    if channels == 1 {
        let rgb: Vec<u8> = bytes.iter().flat_map(|&g| [g, g, g]).collect();
        return Rgb8Image::from_bytes(width, height, &rgb);
    }
    Rgb8Image::from_bytes(width, height, &bytes)
}

/// Reads a binary (`P6`) PPM file; see [`decode_ppm`].
pub fn read_ppm(path: impl AsRef<Path>) -> Result<Rgb8Image, ImageError> {
    let path = path.as_ref();
    let data = std::fs::read(path).map_err(|source| ImageError::io(path, source))?;
    decode_ppm(&data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::TemporaryDirectory;

    #[test]
    fn round_trip_and_exact_bytes() {
        let directory = TemporaryDirectory::new("ppm");
        let path = directory.path().join("image.ppm");
        let bytes = [255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30];
        write_ppm(&path, 2, 2, &bytes).unwrap();
        let written = std::fs::read(&path).unwrap();
        assert_eq!(&written[..11], b"P6\n2 2\n255\n");
        assert_eq!(&written[11..], &bytes);
        let image = read_ppm(&path).unwrap();
        assert_eq!((image.width, image.height), (2, 2));
        assert_eq!(image.as_bytes(), &bytes);
    }

    #[test]
    fn comments_and_other_maximum_values() {
        let mut data = b"P6 # comment\n1 1\n# another\n15\n".to_vec();
        data.extend_from_slice(&[15, 0, 8]);
        assert_eq!(decode_ppm(&data).unwrap().pixels, vec![[255, 0, 136]]);
        let grey = [b"P5\n2 1\n255\n".as_slice(), &[7, 200]].concat();
        assert_eq!(
            decode_ppm(&grey).unwrap().pixels,
            vec![[7, 7, 7], [200, 200, 200]]
        );
        let mut data = b"P6 1 1 65535\n".to_vec();
        data.extend_from_slice(&[0xFF, 0xFF, 0x00, 0x00, 0x80, 0x00]);
        assert_eq!(decode_ppm(&data).unwrap().pixels, vec![[255, 0, 128]]);
    }

    #[test]
    fn bad_input_gives_errors() {
        assert!(decode_ppm(b"P3 1 1 255\n0 0 0").is_err());
        assert!(decode_ppm(b"P6 2 2 255\n\0\0\0").is_err());
        assert!(decode_ppm(b"P6 99999999999999999999999 1 255\n").is_err());
        assert!(decode_ppm(b"P6 1 1 0\n\0\0\0").is_err());
        assert!(decode_ppm(b"P6").is_err());
        assert!(write_ppm("/nonexistent-directory/x.ppm", 1, 1, &[0, 0, 0]).is_err());
        assert!(write_ppm("unused.ppm", 1, 1, &[0, 0]).is_err());
    }
}
