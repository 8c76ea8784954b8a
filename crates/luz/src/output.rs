//! Writing the film: the format from the file extension, and POV-Ray 3.7's
//! gamma rules for 8-bit files.

use std::path::Path;

use luz_render::Film;
use luz_scene::GlobalSettings;

/// Output file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PNG, 8 bits per channel (16 with `+FN16`).
    Png,
    /// Linear float OpenEXR.
    Exr,
    /// 8-bit binary PPM.
    Ppm,
    /// 8-bit TGA; run-length encoded when `true` (POV-Ray's `+FC`).
    Tga(bool),
    /// Linear Radiance HDR (RGBE).
    Hdr,
    /// JPEG (quality 95).
    Jpeg,
    /// 24-bit BMP (32-bit with alpha).
    Bmp,
}

impl Format {
    /// From the extension.
    pub fn from_path(p: &Path) -> Result<Format, String> {
        match p
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            Some("ppm") => Ok(Format::Ppm),
            Some("tga") => Ok(Format::Tga(false)),
            Some("hdr") => Ok(Format::Hdr),
            Some("jpg") | Some("jpeg") => Ok(Format::Jpeg),
            Some("bmp") => Ok(Format::Bmp),
            // A grey image (+FPg) is a PGM.
            Some("pgm") => Ok(Format::Ppm),
            _ => Err(format!(
                "{}: unknown output format (use .png, .exr, .ppm, .pgm, .tga, .hdr, .jpg or .bmp, or POV-Ray's +Fx)",
                p.display()
            )),
        }
    }

    /// POV-Ray's `+Fx` letter (N, E, P, T, C, H, J, B).
    pub fn from_letter(c: char) -> Option<Format> {
        Some(match c {
            'N' => Format::Png,
            'E' => Format::Exr,
            'P' => Format::Ppm,
            'T' => Format::Tga(false),
            'C' => Format::Tga(true),
            'H' => Format::Hdr,
            'J' => Format::Jpeg,
            'B' => Format::Bmp,
            _ => return None,
        })
    }

    /// POV-Ray's default extension for the format.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Exr => "exr",
            Format::Ppm => "ppm",
            Format::Tga(_) => "tga",
            Format::Hdr => "hdr",
            Format::Jpeg => "jpg",
            Format::Bmp => "bmp",
        }
    }
}

/// The output file and its format: `+Fx` picks the format (and the extension when
/// the name has none, as POV-Ray adds it), else the name's extension does (PNG
/// when it has none).
pub fn resolve(
    output: &Path,
    letter: Option<char>,
) -> Result<(std::path::PathBuf, Format), String> {
    let has_ext = output.extension().is_some();
    match letter.and_then(Format::from_letter) {
        Some(f) => {
            let p = if has_ext {
                output.to_path_buf()
            } else {
                output.with_extension(f.extension())
            };
            Ok((p, f))
        }
        None if !has_ext => Ok((output.with_extension("png"), Format::Png)),
        None => Ok((output.to_path_buf(), Format::from_path(output)?)),
    }
}

/// How values become 8-bit codes (POV-Ray 3.7, `Parser::Run`):
/// with `assumed_gamma G`, `sRGB(v^G)`; without it, sRGB when the scene's
/// effective version is 3.7 or later (a `#version` was seen, perhaps in an
/// include), else no gamma at all (POV-Ray 3.6 behaviour).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GammaRule {
    /// `sRGB(v^G)`.
    Assumed(f64),
    /// `sRGB(v)`.
    Srgb,
    /// `v` as it is.
    Off,
}

impl GammaRule {
    /// The rule for a scene's settings.
    pub fn for_scene(s: &GlobalSettings) -> GammaRule {
        match s.assumed_gamma {
            Some(g) => GammaRule::Assumed(g),
            None if s.version_given && s.language_version >= 3.7 - 1e-9 => GammaRule::Srgb,
            None => GammaRule::Off,
        }
    }

    /// The 255 linear values at which the 8-bit code steps up: code = how many lie below.
    fn thresholds(&self) -> Option<Vec<f32>> {
        let decode = |e: f64| -> f64 {
            let lin = if e <= 0.04045 {
                e / 12.92
            } else {
                ((e + 0.055) / 1.055).powf(2.4)
            };
            match self {
                GammaRule::Assumed(g) => lin.powf(1.0 / g),
                GammaRule::Srgb => lin,
                GammaRule::Off => e,
            }
        };
        if matches!(self, GammaRule::Off) {
            return None;
        }
        Some(
            (0..255)
                .map(|k| decode((k as f64 + 0.5) / 255.0) as f32)
                .collect(),
        )
    }

    /// The encoded value in [0, 1] of linear `v` (NaN as 0, infinities clamped).
    fn encoded(&self, v: f32) -> f32 {
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        let e = match self {
            GammaRule::Assumed(g) => luz_image::linear_to_srgb(v.powf(*g as f32)),
            GammaRule::Srgb => luz_image::linear_to_srgb(v),
            GammaRule::Off => v,
        };
        e.clamp(0.0, 1.0)
    }

    /// A 16-bit code by the same rule.
    pub fn encode16(&self, v: f32) -> u16 {
        (self.encoded(v) * 65535.0 + 0.5).floor() as u16
    }

    pub fn encode(&self, v: f32) -> u8 {
        (self.encoded(v) * 255.0 + 0.5).floor() as u8
    }
}

/// How the film becomes a file's values.
#[derive(Clone, Copy, Debug)]
pub struct Encoding<'a> {
    /// The gamma rule of 8- and 16-bit codes.
    pub gamma: GammaRule,
    /// Bits per channel: above 8 a 16-bit PNG, 16 a half-float EXR.
    pub bits: u32,
    /// Coverage per pixel (POV-Ray's `+UA`), for PNG and BMP: the colour is written
    /// un-premultiplied, as POV-Ray writes it.
    pub alpha: Option<&'a [f32]>,
    /// POV-Ray's `Compression`: ZIP for EXR from 1 on, the JPEG quality above 1.
    pub compression: u32,
    /// POV-Ray's `Grayscale_Output`: PNG as 16-bit grey (and alpha), PPM as PGM;
    /// grey is `0.297 R + 0.589 G + 0.114 B` of the linear colour, as POV-Ray's.
    pub grayscale: bool,
}

impl Encoding<'_> {
    /// Linear colour, 8 bits, no alpha or grey.
    pub fn plain(gamma: GammaRule) -> Encoding<'static> {
        Encoding {
            gamma,
            bits: 8,
            alpha: None,
            compression: 0,
            grayscale: false,
        }
    }
}

/// POV-Ray's weights of grey (`RGB2Gray`), on linear values.
pub fn grey(p: [f32; 3]) -> f32 {
    0.297 * p[0] + 0.589 * p[1] + 0.114 * p[2]
}

/// Write the film in `format` as `enc` says.
pub fn write(path: &Path, format: Format, film: &Film, enc: &Encoding) -> Result<(), String> {
    replace_whole(path, |temp| write_to(temp, format, film, enc))
}

/// Write `path` through `write` into a file beside it, renamed over it once
/// whole: a write that fails half way leaves the previous file as it was, and
/// the temporary is removed. Errors name `path`, not the temporary.
pub fn replace_whole(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = path.with_file_name(format!(".{name}.luz-{}.tmp", std::process::id()));
    let result = write(&temp)
        .map_err(|e| e.replace(&temp.display().to_string(), &path.display().to_string()))
        .and_then(|()| {
            std::fs::rename(&temp, path)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))
        });
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result.map_err(|e| {
        if path.exists() {
            format!("{e} ({} is as it was)", path.display())
        } else {
            e
        }
    })
}

fn write_to(path: &Path, format: Format, film: &Film, enc: &Encoding) -> Result<(), String> {
    let (w, h) = (film.width as usize, film.height as usize);
    let (gamma, bits, compression) = (enc.gamma, enc.bits, enc.compression);
    let err = |e: luz_image::ImageError| format!("cannot write {}: {e}", path.display());
    // Linear colour over coverage; nothing where nothing covers.
    let straight = |p: &[f32; 3], a: f32| p.map(|c| if a > 0.0 { c / a } else { 0.0 });
    let coverage = |k: usize| enc.alpha.map_or(1.0, |a| a[k]);
    if enc.grayscale {
        let greys = film
            .pixels
            .iter()
            .enumerate()
            .map(|(k, p)| grey(straight(p, coverage(k))));
        return match format {
            Format::Png => {
                let samples: Vec<u16> = if let Some(a) = enc.alpha {
                    greys
                        .zip(a)
                        .flat_map(|(g, &a)| {
                            [gamma.encode16(g), (a.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16]
                        })
                        .collect()
                } else {
                    greys.map(|g| gamma.encode16(g)).collect()
                };
                if enc.alpha.is_some() {
                    luz_image::write_png_gray_alpha16(path, w, h, &samples).map_err(err)
                } else {
                    luz_image::write_png_gray16(path, w, h, &samples).map_err(err)
                }
            }
            Format::Ppm => {
                let bytes: Vec<u8> = greys.map(|g| gamma.encode(g)).collect();
                luz_image::write_pgm(path, w, h, &bytes).map_err(err)
            }
            _ => Err(format!(
                "cannot write {} in grey: Grayscale_Output is for PNG and PPM (PGM) files, as in POV-Ray",
                path.display()
            )),
        };
    }
    if let (Some(a), Format::Png | Format::Bmp) = (enc.alpha, format) {
        return if bits > 8 && format == Format::Png {
            let samples: Vec<u16> = film
                .pixels
                .iter()
                .zip(a)
                .flat_map(|(p, &a)| {
                    let [r, g, b] = straight(p, a).map(|c| gamma.encode16(c));
                    [r, g, b, (a.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16]
                })
                .collect();
            luz_image::write_png_rgba16(path, w, h, &samples).map_err(err)
        } else {
            let bytes: Vec<u8> = film
                .pixels
                .iter()
                .zip(a)
                .flat_map(|(p, &a)| {
                    let [r, g, b] = straight(p, a).map(|c| gamma.encode(c));
                    [r, g, b, (a.clamp(0.0, 1.0) * 255.0 + 0.5) as u8]
                })
                .collect();
            if format == Format::Bmp {
                luz_image::write_bmp8(path, w, h, &bytes, true).map_err(err)
            } else {
                luz_image::write_png_rgba8(path, w, h, &bytes).map_err(err)
            }
        };
    }
    // Half floats end at 65504: beyond it they would be infinite.
    let most = if bits == 16 { 65504.0 } else { f32::MAX };
    let linear = || {
        let pixels = film
            .pixels
            .iter()
            .map(|p| {
                p.map(|c| {
                    if c.is_nan() {
                        0.0
                    } else {
                        c.clamp(-most, most)
                    }
                })
            })
            .collect();
        luz_image::Rgb32Image::from_pixels(w, h, pixels)
    };
    match format {
        Format::Exr if bits == 16 || compression > 0 => luz_image::write_exr_with(
            path,
            &linear().map_err(err)?,
            luz_image::ExrEncoding {
                half: bits == 16,
                zip: compression > 0,
            },
        )
        .map_err(err),
        Format::Exr => luz_image::write_exr_rgb32(path, &linear().map_err(err)?).map_err(err),
        Format::Hdr => luz_image::write_hdr_rgb32(path, &linear().map_err(err)?).map_err(err),
        Format::Png if bits > 8 => {
            let samples: Vec<u16> = film
                .pixels
                .iter()
                .flat_map(|p| p.map(|c| gamma.encode16(c)))
                .collect();
            luz_image::write_png_rgb16(path, w, h, &samples).map_err(err)
        }
        Format::Png | Format::Ppm | Format::Tga(_) | Format::Jpeg | Format::Bmp => {
            let mut bytes = Vec::with_capacity(w * h * 3);
            // Rounding to the nearest code by a table of the steps instead of a power per value.
            let steps = gamma.thresholds();
            for p in &film.pixels {
                for &c in p {
                    bytes.push(match &steps {
                        Some(t) if c.is_finite() => t.partition_point(|&s| s <= c) as u8,
                        _ => gamma.encode(c),
                    });
                }
            }
            match format {
                Format::Png => luz_image::write_png_rgb8(path, w, h, &bytes).map_err(err),
                Format::Ppm => luz_image::write_ppm(path, w, h, &bytes).map_err(err),
                Format::Tga(rle) => luz_image::write_tga_rgb8(path, w, h, &bytes, rle).map_err(err),
                Format::Bmp => luz_image::write_bmp8(path, w, h, &bytes, false).map_err(err),
                _ => luz_image::write_jpeg_rgb8(
                    path,
                    w,
                    h,
                    &bytes,
                    if compression > 1 {
                        compression.min(100) as u8
                    } else {
                        95
                    },
                )
                .map_err(err),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_table_rounds_like_the_formula() {
        for rule in [
            GammaRule::Srgb,
            GammaRule::Assumed(2.2),
            GammaRule::Assumed(1.0),
        ] {
            let steps = rule.thresholds().unwrap();
            let mut differ = 0;
            for i in 0..=200_000 {
                let v = i as f32 / 200_000.0;
                let a = steps.partition_point(|&s| s <= v) as i32;
                let b = rule.encode(v) as i32;
                assert!((a - b).abs() <= 1, "{rule:?} at {v}: {a} vs {b}");
                differ += i32::from(a != b);
            }
            // Only values within rounding of a step may land on the other side.
            assert!(differ <= 20, "{rule:?}: {differ} differ");
        }
    }
}
