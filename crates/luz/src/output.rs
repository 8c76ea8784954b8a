//! Writing the film: the format from the file extension, and POV-Ray 3.7's
//! gamma rules for 8-bit files.

use std::path::Path;

use luz_render::Film;
use luz_scene::GlobalSettings;

/// Output file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit PNG.
    Png,
    /// Linear float OpenEXR.
    Exr,
    /// 8-bit binary PPM.
    Ppm,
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
            _ => Err(format!(
                "{}: unknown output format (use .png, .exr or .ppm)",
                p.display()
            )),
        }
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

    fn encode(&self, v: f32) -> u8 {
        let v = v.clamp(0.0, 1.0);
        let e = match self {
            GammaRule::Assumed(g) => luz_image::linear_to_srgb(v.powf(*g as f32)),
            GammaRule::Srgb => luz_image::linear_to_srgb(v),
            GammaRule::Off => v,
        };
        (e.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as u8
    }
}

/// Write the film.
pub fn write(path: &Path, format: Format, film: &Film, gamma: GammaRule) -> Result<(), String> {
    let (w, h) = (film.width as usize, film.height as usize);
    let err = |e: luz_image::ImageError| format!("cannot write {}: {e}", path.display());
    match format {
        Format::Exr => {
            let img = luz_image::Rgb32Image::from_pixels(w, h, film.pixels.clone()).map_err(err)?;
            luz_image::write_exr_rgb32(path, &img).map_err(err)
        }
        Format::Png | Format::Ppm => {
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
            if format == Format::Png {
                luz_image::write_png_rgb8(path, w, h, &bytes).map_err(err)
            } else {
                luz_image::write_ppm(path, w, h, &bytes).map_err(err)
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
