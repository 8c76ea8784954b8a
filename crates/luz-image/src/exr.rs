//! A minimal hand-written OpenEXR writer and reader for RGB images.
//!
//! The writer produces the simplest file every OpenEXR reader accepts: a
//! single-part scanline image, no compression, three 32-bit `FLOAT` channels
//! named `B`, `G` and `R` (the channel list must be sorted by name), one
//! scanline per chunk, increasing-Y line order. The layout is:
//!
//! 1. magic number `76 2f 31 01` and version field `2` (single-part
//!    scanline, short names);
//! 2. the header, a list of `name\0 type\0 size value` attributes closed by
//!    an empty name: `channels`, `compression`, `dataWindow`,
//!    `displayWindow`, `lineOrder`, `pixelAspectRatio`,
//!    `screenWindowCenter`, `screenWindowWidth`;
//! 3. the offset table: one little-endian `u64` file offset per chunk;
//! 4. the chunks: `i32` y coordinate, `i32` byte count, then for that
//!    scanline all `B` samples, all `G` samples, all `R` samples.
//!
//! The reader accepts single-part scanline files whose channels are `HALF`,
//! `FLOAT` or `UINT` with no subsampling, compressed with `NONE`, `RLE`,
//! `ZIPS` or `ZIP` (zlib, through the same `miniz_oxide` crate the `png`
//! crate uses). It returns the `R`, `G` and `B` channels, or replicates `Y`
//! for luminance-only files. PIZ, PXR24, B44 and DWA compression, tiled,
//! deep and multi-part files are reported as [`ImageError::Unsupported`].

use std::path::Path;

use crate::buffer::Rgb32Image;
use crate::error::ImageError;

/// The four bytes every OpenEXR file starts with.
const MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];
/// Version-field bit: the file is tiled.
const TILED_FLAG: u32 = 0x200;
/// Version-field bit: the file contains deep data.
const DEEP_FLAG: u32 = 0x800;
/// Version-field bit: the file has several parts.
const MULTIPART_FLAG: u32 = 0x1000;
/// Channel pixel type codes.
const PIXEL_TYPE_UINT: i32 = 0;
const PIXEL_TYPE_HALF: i32 = 1;
const PIXEL_TYPE_FLOAT: i32 = 2;
/// The name of the format in error messages.
const FORMAT: &str = "OpenEXR";

/// Appends one header attribute.
fn push_attribute(header: &mut Vec<u8>, name: &str, kind: &str, value: &[u8]) {
    header.extend_from_slice(name.as_bytes());
    header.push(0);
    header.extend_from_slice(kind.as_bytes());
    header.push(0);
    // Every attribute written here is a few dozen bytes long.
    header.extend_from_slice(&(value.len() as i32).to_le_bytes());
    header.extend_from_slice(value);
}

/// Encodes an image as an uncompressed, 32-bit float, scanline OpenEXR file
/// held in memory (see the module documentation for the layout).
///
/// Fails with [`ImageError::InvalidDimensions`] for an empty image or one
/// too large for the format's 32-bit coordinates, and with
/// [`ImageError::BufferSizeMismatch`] if `pixels` does not hold
/// `width * height` entries.
pub fn encode_exr_rgb32(image: &Rgb32Image) -> Result<Vec<u8>, ImageError> {
    let (width, height) = (image.width, image.height);
    crate::buffer::check_buffer_length(width, height, 1, image.pixels.len())?;
    let invalid = |reason| ImageError::InvalidDimensions {
        width,
        height,
        reason,
    };
    if width == 0 || height == 0 {
        return Err(invalid("OpenEXR images must be at least 1x1"));
    }
    let max_x = i32::try_from(width - 1).map_err(|_| invalid("width exceeds 2^31"))?;
    let max_y = i32::try_from(height - 1).map_err(|_| invalid("height exceeds 2^31"))?;
    let line_bytes = width
        .checked_mul(3 * 4)
        .filter(|&bytes| i32::try_from(bytes).is_ok())
        .ok_or_else(|| invalid("a scanline exceeds 2 GiB"))?;
    let chunk_bytes = line_bytes + 8;

    let mut header = Vec::with_capacity(400);
    header.extend_from_slice(&MAGIC);
    header.extend_from_slice(&2u32.to_le_bytes());

    let mut channels = Vec::new();
    for name in ["B", "G", "R"] {
        channels.extend_from_slice(name.as_bytes());
        channels.push(0);
        channels.extend_from_slice(&PIXEL_TYPE_FLOAT.to_le_bytes());
        // pLinear (0) and three reserved bytes.
        channels.extend_from_slice(&[0, 0, 0, 0]);
        // x and y sampling.
        channels.extend_from_slice(&1i32.to_le_bytes());
        channels.extend_from_slice(&1i32.to_le_bytes());
    }
    channels.push(0);
    push_attribute(&mut header, "channels", "chlist", &channels);
    push_attribute(&mut header, "compression", "compression", &[0]);
    let mut window = Vec::with_capacity(16);
    for coordinate in [0, 0, max_x, max_y] {
        window.extend_from_slice(&coordinate.to_le_bytes());
    }
    push_attribute(&mut header, "dataWindow", "box2i", &window);
    push_attribute(&mut header, "displayWindow", "box2i", &window);
    push_attribute(&mut header, "lineOrder", "lineOrder", &[0]);
    push_attribute(
        &mut header,
        "pixelAspectRatio",
        "float",
        &1.0f32.to_le_bytes(),
    );
    let mut center = Vec::with_capacity(8);
    center.extend_from_slice(&0.0f32.to_le_bytes());
    center.extend_from_slice(&0.0f32.to_le_bytes());
    push_attribute(&mut header, "screenWindowCenter", "v2f", &center);
    push_attribute(
        &mut header,
        "screenWindowWidth",
        "float",
        &1.0f32.to_le_bytes(),
    );
    header.push(0);

    let table_end = header.len() + 8 * height;
    let total = height
        .checked_mul(chunk_bytes)
        .and_then(|bytes| bytes.checked_add(table_end))
        .ok_or_else(|| invalid("the file size overflows usize"))?;
    let mut file = header;
    file.reserve_exact(total - file.len());
    for line in 0..height {
        let offset = (table_end + line * chunk_bytes) as u64;
        file.extend_from_slice(&offset.to_le_bytes());
    }
    for (line, row) in image.pixels.chunks_exact(width).enumerate() {
        // line <= max_y, which fits in i32.
        file.extend_from_slice(&(line as i32).to_le_bytes());
        file.extend_from_slice(&(line_bytes as i32).to_le_bytes());
        for channel in [2, 1, 0] {
            for pixel in row {
                file.extend_from_slice(&pixel[channel].to_le_bytes());
            }
        }
    }
    Ok(file)
}

/// Writes `image` as an uncompressed 32-bit float OpenEXR file; see
/// [`encode_exr_rgb32`].
pub fn write_exr_rgb32(path: impl AsRef<Path>, image: &Rgb32Image) -> Result<(), ImageError> {
    let path = path.as_ref();
    let bytes = encode_exr_rgb32(image)?;
    std::fs::write(path, bytes).map_err(|source| ImageError::io(path, source))
}

/// Reads an OpenEXR file into a linear RGB image; see [`decode_exr_rgb32`].
pub fn read_exr_rgb32(path: impl AsRef<Path>) -> Result<Rgb32Image, ImageError> {
    let path = path.as_ref();
    let data = std::fs::read(path).map_err(|source| ImageError::io(path, source))?;
    decode_exr_rgb32(&data)
}

/// A bounds-checked little-endian reader over a byte slice.
struct Cursor<'a> {
    data: &'a [u8],
    position: usize,
}

impl<'a> Cursor<'a> {
    fn new(data: &'a [u8], position: usize) -> Self {
        Self { data, position }
    }

    fn bytes(&mut self, count: usize, what: &str) -> Result<&'a [u8], ImageError> {
        let end = self
            .position
            .checked_add(count)
            .filter(|&end| end <= self.data.len())
            .ok_or_else(|| {
                ImageError::malformed(FORMAT, format!("truncated while reading {what}"))
            })?;
        let slice = &self.data[self.position..end];
        self.position = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], ImageError> {
        let mut array = [0; N];
        array.copy_from_slice(self.bytes(N, what)?);
        Ok(array)
    }

    fn i32(&mut self, what: &str) -> Result<i32, ImageError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    fn u32(&mut self, what: &str) -> Result<u32, ImageError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    fn u64(&mut self, what: &str) -> Result<u64, ImageError> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    /// Reads a NUL-terminated string of at most 255 bytes.
    fn name(&mut self, what: &str) -> Result<&'a str, ImageError> {
        let rest = &self.data[self.position.min(self.data.len())..];
        let length = rest
            .iter()
            .take(256)
            .position(|&byte| byte == 0)
            .ok_or_else(|| {
                ImageError::malformed(FORMAT, format!("unterminated or over-long {what}"))
            })?;
        let name = std::str::from_utf8(&rest[..length])
            .map_err(|_| ImageError::malformed(FORMAT, format!("{what} is not UTF-8")))?;
        self.position += length + 1;
        Ok(name)
    }
}

/// One entry of the `channels` attribute.
struct Channel {
    name: String,
    pixel_type: i32,
}

impl Channel {
    fn bytes_per_sample(&self) -> usize {
        if self.pixel_type == PIXEL_TYPE_HALF {
            2
        } else {
            4
        }
    }
}

/// Parses a `chlist` attribute value.
fn parse_channels(value: &[u8]) -> Result<Vec<Channel>, ImageError> {
    let mut cursor = Cursor::new(value, 0);
    let mut channels = Vec::new();
    loop {
        let name = cursor.name("channel name")?;
        if name.is_empty() {
            return Ok(channels);
        }
        let pixel_type = cursor.i32("channel pixel type")?;
        cursor.bytes(4, "channel flags")?;
        let x_sampling = cursor.i32("channel x sampling")?;
        let y_sampling = cursor.i32("channel y sampling")?;
        if !(PIXEL_TYPE_UINT..=PIXEL_TYPE_FLOAT).contains(&pixel_type) {
            return Err(ImageError::malformed(
                FORMAT,
                format!("channel {name} has unknown pixel type {pixel_type}"),
            ));
        }
        if x_sampling != 1 || y_sampling != 1 {
            return Err(ImageError::unsupported(
                FORMAT,
                format!("channel {name} is subsampled ({x_sampling}x{y_sampling})"),
            ));
        }
        channels.push(Channel {
            name: name.to_owned(),
            pixel_type,
        });
    }
}

/// The compression methods this reader can undo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Compression {
    None,
    RunLength,
    Zip,
}

/// Maps the `compression` attribute to the method and the number of
/// scanlines per chunk.
fn compression_method(code: u8) -> Result<(Compression, usize), ImageError> {
    let unsupported = |name: &str| {
        Err(ImageError::unsupported(
            FORMAT,
            format!("{name} compression (only NONE, RLE, ZIPS and ZIP are implemented)"),
        ))
    };
    match code {
        0 => Ok((Compression::None, 1)),
        1 => Ok((Compression::RunLength, 1)),
        2 => Ok((Compression::Zip, 1)),
        3 => Ok((Compression::Zip, 16)),
        4 => unsupported("PIZ"),
        5 => unsupported("PXR24"),
        6 => unsupported("B44"),
        7 => unsupported("B44A"),
        8 => unsupported("DWAA"),
        9 => unsupported("DWAB"),
        other => Err(ImageError::malformed(
            FORMAT,
            format!("unknown compression code {other}"),
        )),
    }
}

/// Undoes OpenEXR's run-length encoding: a negative count byte `-n` is
/// followed by `n` literal bytes, a non-negative one `n` by one byte to
/// repeat `n + 1` times.
fn decode_run_length(input: &[u8], expected: usize) -> Result<Vec<u8>, ImageError> {
    let overflow = || ImageError::malformed(FORMAT, "RLE data expands past the chunk size");
    let mut output = Vec::with_capacity(expected);
    let mut position = 0;
    while position < input.len() {
        let count = input[position] as i8;
        position += 1;
        if count < 0 {
            let length = usize::from(count.unsigned_abs());
            let literal = input
                .get(position..position + length)
                .ok_or_else(|| ImageError::malformed(FORMAT, "truncated RLE literal run"))?;
            if output.len() + length > expected {
                return Err(overflow());
            }
            output.extend_from_slice(literal);
            position += length;
        } else {
            let length = usize::from(count.unsigned_abs()) + 1;
            let &value = input
                .get(position)
                .ok_or_else(|| ImageError::malformed(FORMAT, "truncated RLE repeat run"))?;
            if output.len() + length > expected {
                return Err(overflow());
            }
            output.resize(output.len() + length, value);
            position += 1;
        }
    }
    Ok(output)
}

/// Undoes the byte predictor and the even/odd byte split that RLE and ZIP
/// compression apply before their entropy stage.
fn undo_predictor_and_interleave(mut bytes: Vec<u8>) -> Vec<u8> {
    for index in 1..bytes.len() {
        bytes[index] = bytes[index - 1]
            .wrapping_add(bytes[index])
            .wrapping_sub(128);
    }
    let half = bytes.len().div_ceil(2);
    let (first, second) = bytes.split_at(half);
    let mut output = Vec::with_capacity(bytes.len());
    for (index, &byte) in first.iter().enumerate() {
        output.push(byte);
        if let Some(&byte) = second.get(index) {
            output.push(byte);
        }
    }
    output
}

/// Converts an IEEE 754 binary16 value to `f32`.
fn half_to_f32(bits: u16) -> f32 {
    let negative = bits & 0x8000 != 0;
    let exponent = u32::from((bits >> 10) & 0x1f);
    let mantissa = u32::from(bits & 0x3ff);
    let magnitude = match exponent {
        // Zero and subnormals: mantissa * 2^-24, exact in f32.
        0 => mantissa as f32 * (1.0 / 16_777_216.0),
        31 if mantissa == 0 => f32::INFINITY,
        31 => f32::NAN,
        _ => f32::from_bits(((exponent + 112) << 23) | (mantissa << 13)),
    };
    if negative {
        -magnitude
    } else {
        magnitude
    }
}

/// Decodes an OpenEXR file held in memory (see the module documentation for
/// what is supported). The data window becomes the image; its origin is
/// dropped.
pub fn decode_exr_rgb32(data: &[u8]) -> Result<Rgb32Image, ImageError> {
    match decode_own(data) {
        Err(ImageError::Unsupported { .. }) => decode_with_exr_crate(data),
        other => other,
    }
}

/// Files luz's decoder does not read (other compressions, tiled files) go
/// through the `exr` crate: the first RGB(A) layer, its largest level.
fn decode_with_exr_crate(data: &[u8]) -> Result<Rgb32Image, ImageError> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    // Refuse absurd sizes from the header before anything is allocated for them.
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(data), false)
        .map_err(|e| ImageError::malformed(FORMAT, e.to_string()))?;
    for h in meta.headers.iter() {
        let (w, hgt) = (h.layer_size.width(), h.layer_size.height());
        crate::texture_io::check_decode_size(w as u64, hgt as u64)?;
        if w.checked_mul(hgt).is_none_or(|n| n > MAX_CRATE_PIXELS) {
            return Err(ImageError::malformed(
                FORMAT,
                format!("a layer of {w} x {hgt} pixels is larger than luz reads"),
            ));
        }
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |size, _| {
                (
                    size.width(),
                    vec![[0.0f32; 3]; size.width() * size.height()],
                )
            },
            |(w, px): &mut (usize, Vec<[f32; 3]>), at, (r, g, b, _a): (f32, f32, f32, f32)| {
                px[at.y() * *w + at.x()] = [r, g, b];
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(data))
        .map_err(|e| ImageError::malformed(FORMAT, e.to_string()))?;
    let size = image.layer_data.size;
    Rgb32Image::from_pixels(
        size.width(),
        size.height(),
        image.layer_data.channel_data.pixels.1,
    )
}

/// Most pixels of a layer read through the `exr` crate (the size of a 16k × 16k image).
const MAX_CRATE_PIXELS: usize = 1 << 28;

/// luz's own decoder: scanline files, uncompressed, RLE, ZIPS or ZIP.
fn decode_own(data: &[u8]) -> Result<Rgb32Image, ImageError> {
    let mut cursor = Cursor::new(data, 0);
    if cursor.array::<4>("magic number")? != MAGIC {
        return Err(ImageError::malformed(
            FORMAT,
            "not an OpenEXR file (bad magic number)",
        ));
    }
    let version = cursor.u32("version")?;
    if version & 0xff != 2 {
        return Err(ImageError::unsupported(
            FORMAT,
            format!("file format version {}", version & 0xff),
        ));
    }
    if version & MULTIPART_FLAG != 0 {
        return Err(ImageError::unsupported(FORMAT, "multi-part files"));
    }
    if version & DEEP_FLAG != 0 {
        return Err(ImageError::unsupported(FORMAT, "deep data"));
    }
    if version & TILED_FLAG != 0 {
        return Err(ImageError::unsupported(FORMAT, "tiled images"));
    }

    let mut channels = None;
    let mut compression = None;
    let mut data_window = None;
    loop {
        let name = cursor.name("attribute name")?;
        if name.is_empty() {
            break;
        }
        let kind = cursor.name("attribute type")?;
        let size = cursor.i32("attribute size")?;
        let size = usize::try_from(size).map_err(|_| {
            ImageError::malformed(FORMAT, format!("attribute {name} has negative size"))
        })?;
        let value = cursor.bytes(size, "attribute value")?;
        match (name, kind) {
            ("channels", "chlist") => channels = Some(parse_channels(value)?),
            ("compression", "compression") if size == 1 => {
                compression = Some(compression_method(value[0])?)
            }
            ("dataWindow", "box2i") if size == 16 => {
                let mut window = Cursor::new(value, 0);
                data_window = Some([
                    window.i32("dataWindow")?,
                    window.i32("dataWindow")?,
                    window.i32("dataWindow")?,
                    window.i32("dataWindow")?,
                ]);
            }
            ("tiles", _) => return Err(ImageError::unsupported(FORMAT, "tiled images")),
            _ => {}
        }
    }
    let channels =
        channels.ok_or_else(|| ImageError::malformed(FORMAT, "missing channels attribute"))?;
    let (compression, lines_per_chunk) = compression
        .ok_or_else(|| ImageError::malformed(FORMAT, "missing compression attribute"))?;
    let [min_x, min_y, max_x, max_y] =
        data_window.ok_or_else(|| ImageError::malformed(FORMAT, "missing dataWindow attribute"))?;
    let width = i64::from(max_x) - i64::from(min_x) + 1;
    let height = i64::from(max_y) - i64::from(min_y) + 1;
    if width <= 0 || height <= 0 {
        return Err(ImageError::malformed(
            FORMAT,
            format!("empty data window {min_x},{min_y} .. {max_x},{max_y}"),
        ));
    }
    // Both are below 2^32, so they fit in usize on 64-bit targets; refuse
    // otherwise.
    let width = usize::try_from(width)
        .map_err(|_| ImageError::unsupported(FORMAT, "data window too wide for this platform"))?;
    let height = usize::try_from(height)
        .map_err(|_| ImageError::unsupported(FORMAT, "data window too tall for this platform"))?;
    crate::texture_io::check_decode_size(width as u64, height as u64)?;

    let find = |wanted: &str| channels.iter().position(|channel| channel.name == wanted);
    let sources: [usize; 3] = match (find("R"), find("G"), find("B"), find("Y")) {
        (Some(red), Some(green), Some(blue), _) => [red, green, blue],
        (_, _, _, Some(luminance)) => [luminance; 3],
        _ => {
            let names: Vec<&str> = channels
                .iter()
                .map(|channel| channel.name.as_str())
                .collect();
            return Err(ImageError::unsupported(
                FORMAT,
                format!("no R, G, B or Y channels (found {names:?})"),
            ));
        }
    };
    let mut channel_offsets = Vec::with_capacity(channels.len());
    let mut line_bytes = 0usize;
    for channel in &channels {
        channel_offsets.push(line_bytes);
        line_bytes = width
            .checked_mul(channel.bytes_per_sample())
            .and_then(|bytes| bytes.checked_add(line_bytes))
            .ok_or_else(|| ImageError::malformed(FORMAT, "scanline size overflows"))?;
    }

    // The whole file must be at least as large as the offset table, which
    // also bounds the pixel allocation below by the input size.
    let chunk_count = height.div_ceil(lines_per_chunk);
    if chunk_count > data.len() / 8 {
        return Err(ImageError::malformed(
            FORMAT,
            format!(
                "{chunk_count} chunks do not fit in a {}-byte file",
                data.len()
            ),
        ));
    }
    // Refuse data windows larger than the file could possibly encode, so a
    // corrupt header cannot trigger a huge allocation. zlib expands at most
    // about 1032:1 and RLE 64:1 (a two-byte run of 128 bytes).
    let largest_expansion = match compression {
        Compression::None => 1,
        Compression::RunLength => 64,
        Compression::Zip => 1100,
    };
    let fits = height
        .checked_mul(line_bytes)
        .is_some_and(|bytes| bytes / largest_expansion <= data.len());
    if !fits {
        return Err(ImageError::malformed(
            FORMAT,
            format!(
                "a {width}x{height} data window cannot fit in a {}-byte file",
                data.len()
            ),
        ));
    }
    let mut image = Rgb32Image::try_new(width, height)?;
    let mut offsets = Vec::with_capacity(chunk_count);
    for _ in 0..chunk_count {
        offsets.push(cursor.u64("offset table")?);
    }
    let mut line_done = vec![false; height];
    for offset in offsets {
        let offset = usize::try_from(offset)
            .ok()
            .filter(|&offset| offset < data.len())
            .ok_or_else(|| {
                ImageError::malformed(FORMAT, format!("chunk offset {offset} is out of the file"))
            })?;
        let mut chunk = Cursor::new(data, offset);
        let first_y = i64::from(chunk.i32("chunk y coordinate")?);
        let size = chunk.i32("chunk size")?;
        let size = usize::try_from(size)
            .map_err(|_| ImageError::malformed(FORMAT, "negative chunk size"))?;
        let packed = chunk.bytes(size, "chunk data")?;
        let first_line = first_y - i64::from(min_y);
        if first_line < 0 || first_line >= height as i64 || first_line % lines_per_chunk as i64 != 0
        {
            return Err(ImageError::malformed(
                FORMAT,
                format!("chunk y coordinate {first_y} does not start a chunk"),
            ));
        }
        // first_line is in 0..height.
        let first_line = first_line as usize;
        let line_count = lines_per_chunk.min(height - first_line);
        let expected = line_count * line_bytes;
        let unpacked = if size == expected || compression == Compression::None {
            packed.to_vec()
        } else if compression == Compression::Zip {
            let inflated = miniz_oxide::inflate::decompress_to_vec_zlib_with_limit(
                packed, expected,
            )
            .map_err(|error| {
                ImageError::malformed(FORMAT, format!("cannot inflate ZIP chunk: {error}"))
            })?;
            undo_predictor_and_interleave(inflated)
        } else {
            undo_predictor_and_interleave(decode_run_length(packed, expected)?)
        };
        if unpacked.len() != expected {
            return Err(ImageError::malformed(
                FORMAT,
                format!(
                    "chunk at y = {first_y} holds {} bytes, expected {expected}",
                    unpacked.len()
                ),
            ));
        }
        for (line_index, line) in unpacked.chunks_exact(line_bytes).enumerate() {
            let y = first_line + line_index;
            line_done[y] = true;
            let row = &mut image.pixels[y * width..(y + 1) * width];
            for (component, &source) in sources.iter().enumerate() {
                let channel = &channels[source];
                let start = channel_offsets[source];
                let samples = &line[start..start + width * channel.bytes_per_sample()];
                match channel.pixel_type {
                    PIXEL_TYPE_HALF => {
                        for (pixel, bytes) in row.iter_mut().zip(samples.chunks_exact(2)) {
                            pixel[component] =
                                half_to_f32(u16::from_le_bytes([bytes[0], bytes[1]]));
                        }
                    }
                    PIXEL_TYPE_FLOAT => {
                        for (pixel, bytes) in row.iter_mut().zip(samples.chunks_exact(4)) {
                            pixel[component] =
                                f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
                        }
                    }
                    _ => {
                        for (pixel, bytes) in row.iter_mut().zip(samples.chunks_exact(4)) {
                            pixel[component] =
                                u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32;
                        }
                    }
                }
            }
        }
    }
    if let Some(missing) = line_done.iter().position(|&done| !done) {
        return Err(ImageError::malformed(
            FORMAT,
            format!("no chunk holds scanline {missing}"),
        ));
    }
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::TemporaryDirectory;

    fn sample_image(width: usize, height: usize) -> Rgb32Image {
        let pixels = (0..width * height)
            .map(|index| {
                let value = index as f32;
                [value * 0.25, -value, 1.0e6 / (value + 1.0)]
            })
            .collect();
        Rgb32Image::from_pixels(width, height, pixels).unwrap()
    }

    #[test]
    fn round_trip_through_a_file() {
        let directory = TemporaryDirectory::new("exr");
        let path = directory.path().join("image.exr");
        let image = sample_image(7, 5);
        write_exr_rgb32(&path, &image).unwrap();
        assert_eq!(read_exr_rgb32(&path).unwrap(), image);
    }

    #[test]
    fn header_layout() {
        let bytes = encode_exr_rgb32(&sample_image(3, 2)).unwrap();
        assert_eq!(&bytes[..8], &[0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0]);
        let text = String::from_utf8_lossy(&bytes);
        let order = [
            "channels\0chlist",
            "compression\0compression",
            "dataWindow\0box2i",
            "displayWindow\0box2i",
            "lineOrder\0lineOrder",
            "pixelAspectRatio\0float",
            "screenWindowCenter\0v2f",
            "screenWindowWidth\0float",
        ];
        let positions: Vec<usize> = order.iter().map(|name| text.find(name).unwrap()).collect();
        assert!(positions.windows(2).all(|pair| pair[0] < pair[1]));
        // 3 chunks of 8 + 3 * 3 * 4 bytes follow the 2-entry offset table.
        let header_end = bytes.len() - 2 * (8 + 36) - 16;
        assert_eq!(bytes[header_end - 1], 0);
        let first_offset =
            u64::from_le_bytes(bytes[header_end..header_end + 8].try_into().unwrap());
        assert_eq!(first_offset as usize, header_end + 16);
    }

    #[test]
    fn half_conversion() {
        assert_eq!(half_to_f32(0x3c00), 1.0);
        assert_eq!(half_to_f32(0xc000), -2.0);
        assert_eq!(half_to_f32(0x7bff), 65504.0);
        assert_eq!(half_to_f32(0x0001), 5.960_464_5e-8);
        assert_eq!(half_to_f32(0x7c00), f32::INFINITY);
        assert!(half_to_f32(0x7e00).is_nan());
        assert_eq!(half_to_f32(0x3555), 0.333_251_95);
    }

    #[test]
    fn run_length_and_predictor() {
        // Two literal bytes, then 4 repeats of 7.
        assert_eq!(
            decode_run_length(&[0xfe, 1, 2, 3, 7], 6).unwrap(),
            vec![1, 2, 7, 7, 7, 7]
        );
        assert!(decode_run_length(&[0xfe, 1], 6).is_err());
        assert!(decode_run_length(&[10, 1], 6).is_err());
        // Predictor: 10, +1, +1, +1 (stored as 129) -> 10 11 12 13, then
        // interleave halves [10, 11] and [12, 13] -> 10 12 11 13.
        assert_eq!(
            undo_predictor_and_interleave(vec![10, 129, 129, 129]),
            vec![10, 12, 11, 13]
        );
    }

    /// The pattern written by `tests/data/make_exr_fixtures.py` (with the
    /// official OpenEXR library): 9x37 pixels; `fine` adds sub-half detail
    /// for the float files.
    fn fixture_value(x: usize, y: usize, channel: usize, fine: bool) -> f32 {
        let base = ((x * 7 + y * 13 + channel * 5) % 32) as f64 * 0.125 - 1.0;
        if fine {
            (base + x as f64 / 4096.0 + y as f64 / 65536.0) as f32
        } else {
            base as f32
        }
    }

    fn check_fixture(bytes: &[u8], fine: bool, luminance: bool) {
        let image = decode_exr_rgb32(bytes).unwrap();
        assert_eq!((image.width, image.height), (9, 37));
        for y in 0..37 {
            for x in 0..9 {
                let expected = if luminance {
                    [fixture_value(x, y, 0, fine); 3]
                } else {
                    [0, 1, 2].map(|channel| fixture_value(x, y, channel, fine))
                };
                assert_eq!(image.get(x, y).unwrap(), expected, "pixel {x}, {y}");
            }
        }
    }

    #[test]
    fn reads_files_written_by_openexr() {
        check_fixture(include_bytes!("../tests/data/zip_float.exr"), true, false);
        check_fixture(include_bytes!("../tests/data/zips_half.exr"), false, false);
        check_fixture(
            include_bytes!("../tests/data/rle_float_alpha.exr"),
            true,
            false,
        );
        check_fixture(
            include_bytes!("../tests/data/none_half_window.exr"),
            false,
            false,
        );
        check_fixture(
            include_bytes!("../tests/data/zip_luminance.exr"),
            true,
            true,
        );
        // PIZ is not luz's own: the `exr` crate reads it, with the same values.
        assert!(matches!(
            decode_own(include_bytes!("../tests/data/piz_float.exr")),
            Err(ImageError::Unsupported { .. })
        ));
        check_fixture(include_bytes!("../tests/data/piz_float.exr"), true, false);
    }

    #[test]
    fn a_huge_data_window_is_an_error_not_an_allocation() {
        // The PIZ fixture (read through the `exr` crate) claiming 2^20 × 2^20 pixels.
        let mut bytes = include_bytes!("../tests/data/piz_float.exr").to_vec();
        let key = b"dataWindow\0box2i\0";
        let at = bytes
            .windows(key.len())
            .position(|w| w == key)
            .expect("a dataWindow attribute")
            + key.len()
            + 4;
        for (k, v) in [0i32, 0, 1 << 20, 1 << 20].iter().enumerate() {
            bytes[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
        assert!(decode_exr_rgb32(&bytes).is_err());
    }

    #[test]
    fn corrupt_compressed_files_give_errors() {
        for bytes in [
            &include_bytes!("../tests/data/zip_float.exr")[..],
            &include_bytes!("../tests/data/rle_float_alpha.exr")[..],
        ] {
            for length in (0..bytes.len()).step_by(7) {
                assert!(decode_exr_rgb32(&bytes[..length]).is_err());
            }
            for index in (0..bytes.len()).step_by(3) {
                let mut corrupt = bytes.to_vec();
                corrupt[index] ^= 0x5a;
                let _ = decode_exr_rgb32(&corrupt);
            }
        }
    }

    #[test]
    fn bad_input_gives_errors() {
        assert!(decode_exr_rgb32(b"").is_err());
        assert!(decode_exr_rgb32(b"not an exr file").is_err());
        let good = encode_exr_rgb32(&sample_image(4, 4)).unwrap();
        // Every truncation must fail cleanly.
        for length in 0..good.len() {
            assert!(
                decode_exr_rgb32(&good[..length]).is_err(),
                "length {length}"
            );
        }
        // Corrupt every byte in turn; decoding may succeed or fail but must
        // not panic.
        for index in 0..good.len() {
            let mut corrupt = good.clone();
            corrupt[index] ^= 0xa5;
            let _ = decode_exr_rgb32(&corrupt);
        }
        assert!(matches!(
            encode_exr_rgb32(&Rgb32Image::new(0, 3)),
            Err(ImageError::InvalidDimensions { .. })
        ));
        let inconsistent = Rgb32Image {
            width: 2,
            height: 2,
            pixels: vec![[0.0; 3]],
        };
        assert!(matches!(
            encode_exr_rgb32(&inconsistent),
            Err(ImageError::BufferSizeMismatch { .. })
        ));
    }
}

/// How [`write_exr_with`] stores the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExrEncoding {
    /// 16-bit half floats instead of 32-bit floats.
    pub half: bool,
    /// ZIP compression (lossless) instead of none.
    pub zip: bool,
}

/// Writes linear RGB as OpenEXR through the `exr` crate, in half or full floats,
/// compressed with ZIP or not (the uncompressed float file of
/// [`write_exr_rgb32`] is this crate's own writer).
pub fn write_exr_with(
    path: impl AsRef<Path>,
    image: &Rgb32Image,
    encoding: ExrEncoding,
) -> Result<(), ImageError> {
    use exr::prelude::*;
    let path = path.as_ref();
    let (w, h) = (image.width, image.height);
    if w == 0 || h == 0 {
        return Err(ImageError::InvalidDimensions {
            width: w,
            height: h,
            reason: "OpenEXR images must be at least 1x1",
        });
    }
    let enc = Encoding {
        compression: if encoding.zip {
            exr::compression::Compression::ZIP16
        } else {
            exr::compression::Compression::Uncompressed
        },
        ..Encoding::FAST_LOSSLESS
    };
    let px = |x: usize, y: usize| image.pixels[y * w + x];
    let err = |e: exr::error::Error| ImageError::unsupported("OpenEXR", e.to_string());
    if encoding.half {
        let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
            let [r, g, b] = px(p.x(), p.y());
            (f16::from_f32(r), f16::from_f32(g), f16::from_f32(b))
        });
        let layer = Layer::new((w, h), LayerAttributes::default(), enc, channels);
        Image::from_layer(layer).write().to_file(path).map_err(err)
    } else {
        let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
            let [r, g, b] = px(p.x(), p.y());
            (r, g, b)
        });
        let layer = Layer::new((w, h), LayerAttributes::default(), enc, channels);
        Image::from_layer(layer).write().to_file(path).map_err(err)
    }
}

#[cfg(test)]
mod encoding_tests {
    use super::*;

    #[test]
    fn half_and_zip_files_read_back_within_their_precision() {
        let dir = std::env::temp_dir().join(format!("luz-exr-enc-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = Rgb32Image::new(7, 5);
        for (i, p) in img.pixels.iter_mut().enumerate() {
            *p = [
                i as f32 * 0.37,
                1.0 / (i as f32 + 1.0),
                (i % 3) as f32 * 100.0,
            ];
        }
        for (half, zip) in [(false, true), (true, false), (true, true)] {
            let p = dir.join(format!("e{half}{zip}.exr"));
            write_exr_with(&p, &img, ExrEncoding { half, zip }).unwrap();
            let back = read_exr_rgb32(&p).unwrap();
            assert_eq!((back.width, back.height), (7, 5));
            for (a, b) in img.pixels.iter().zip(&back.pixels) {
                for c in 0..3 {
                    let tol = if half {
                        a[c].abs() / 1024.0 + 1e-4
                    } else {
                        0.0
                    };
                    assert!(
                        (a[c] - b[c]).abs() <= tol,
                        "half {half} zip {zip}: {a:?} vs {b:?}"
                    );
                }
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
