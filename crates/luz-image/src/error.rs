//! The error type shared by every fallible function of this crate.

use std::error::Error;
use std::fmt;
use std::io;
use std::path::PathBuf;

/// Everything that can go wrong while building, reading, writing or comparing
/// images.
///
/// Every public function of the crate that can fail returns this type rather
/// than panicking on bad input.
#[derive(Debug)]
#[non_exhaustive]
pub enum ImageError {
    /// Opening, creating, reading or writing a file failed.
    Io {
        /// The file that was being accessed.
        path: PathBuf,
        /// The operating-system error.
        source: io::Error,
    },
    /// The `png` crate could not decode a file.
    PngDecoding {
        /// The file that was being decoded.
        path: PathBuf,
        /// The decoder's error.
        source: png::DecodingError,
    },
    /// The `png` crate could not encode an image.
    PngEncoding {
        /// The file that was being written.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// A width or height is zero, too large for the file format, or makes the
    /// pixel count overflow.
    InvalidDimensions {
        /// The requested width in pixels.
        width: usize,
        /// The requested height in pixels.
        height: usize,
        /// Why the dimensions were rejected.
        reason: &'static str,
    },
    /// A pixel buffer does not hold exactly `width * height * channels`
    /// elements.
    BufferSizeMismatch {
        /// The number of elements the dimensions call for.
        expected: usize,
        /// The number of elements supplied.
        actual: usize,
    },
    /// Two images that must have the same size do not.
    SizeMismatch {
        /// Width and height of the first (reference) image.
        reference: (usize, usize),
        /// Width and height of the second (test) image.
        test: (usize, usize),
    },
    /// A numeric parameter is out of its valid range (for example a
    /// non-positive pixels-per-degree value).
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A file is well formed as far as it was read, but uses a feature this
    /// crate does not implement (for example PIZ-compressed or tiled OpenEXR).
    Unsupported {
        /// The file format ("OpenEXR", "PNG", "PPM").
        format: &'static str,
        /// Which feature is missing.
        message: String,
    },
    /// A file is truncated or violates its format's specification.
    Malformed {
        /// The file format ("OpenEXR", "PNG", "PPM").
        format: &'static str,
        /// What is wrong with the data.
        message: String,
    },
}

impl ImageError {
    /// Builds an [`ImageError::Io`] for `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: io::Error) -> Self {
        ImageError::Io {
            path: path.into(),
            source,
        }
    }

    /// Builds an [`ImageError::Malformed`].
    pub(crate) fn malformed(format: &'static str, message: impl Into<String>) -> Self {
        ImageError::Malformed {
            format,
            message: message.into(),
        }
    }

    /// Builds an [`ImageError::Unsupported`].
    pub(crate) fn unsupported(format: &'static str, message: impl Into<String>) -> Self {
        ImageError::Unsupported {
            format,
            message: message.into(),
        }
    }
}

impl fmt::Display for ImageError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImageError::Io { path, source } => {
                write!(formatter, "I/O error on {}: {source}", path.display())
            }
            ImageError::PngDecoding { path, source } => {
                write!(formatter, "cannot decode PNG {}: {source}", path.display())
            }
            ImageError::PngEncoding { path, source } => {
                write!(formatter, "cannot encode PNG {}: {source}", path.display())
            }
            ImageError::InvalidDimensions {
                width,
                height,
                reason,
            } => write!(formatter, "invalid image size {width}x{height}: {reason}"),
            ImageError::BufferSizeMismatch { expected, actual } => write!(
                formatter,
                "pixel buffer holds {actual} elements but the image size needs {expected}"
            ),
            ImageError::SizeMismatch { reference, test } => write!(
                formatter,
                "images differ in size: reference is {}x{}, test is {}x{}",
                reference.0, reference.1, test.0, test.1
            ),
            ImageError::InvalidParameter { name, message } => {
                write!(formatter, "invalid parameter `{name}`: {message}")
            }
            ImageError::Unsupported { format, message } => {
                write!(formatter, "unsupported {format} feature: {message}")
            }
            ImageError::Malformed { format, message } => {
                write!(formatter, "malformed {format} data: {message}")
            }
        }
    }
}

impl Error for ImageError {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        match self {
            ImageError::Io { source, .. } => Some(source),
            ImageError::PngDecoding { source, .. } => Some(source),
            ImageError::PngEncoding { source, .. } => Some(source),
            _ => None,
        }
    }
}
