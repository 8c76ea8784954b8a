//! `image_map { [TYPE] "file" ... }`: the image read (found like an include
//! file) and its colours taken to the scene's working space as POV-Ray 3.7 does:
//! the file's values decoded by its gamma (sRGB for 8-bit formats unless `gamma`
//! says otherwise; HDR and OpenEXR are linear), then encoded by the scene's
//! `assumed_gamma`. A scene of POV-Ray 3.6 without `assumed_gamma` takes the
//! values as stored, as POV-Ray does.

use std::collections::hash_map::Entry;
use std::sync::Arc;

use luz_image::{read_texture_image_within, TextureFormat};
use luz_scene::{Image, ImageMap, ImageUse, MapType, Texture};

use crate::expr::srgb_to_linear;
use crate::lexer::TokenKind;
use crate::parser::{describe, PResult, Parser};

/// How a file's values become linear.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FileGamma {
    /// `gamma srgb`, and the default for 8-bit formats.
    Srgb,
    /// `gamma G`: linear = value^G.
    Power(f64),
}

impl Parser {
    /// The body of `image_map { ... }` (after the keyword); `None`, with a
    /// warning, for an image luz cannot read yet (its pattern evaluates to 0).
    pub(crate) fn parse_image_map(&mut self) -> PResult<Option<ImageMap>> {
        self.parse_image_map_of("image_map", None, None)
    }

    /// The body of `image_pattern { ... }` or `bump_map { ... }` (`what`,
    /// keyword taken): an image read as data, as POV-Ray 3.7 reads them,
    /// without gamma unless the block gives one; a bump map's `bump_size`
    /// into `bump_size`. `None`, warned, for an image luz does not read.
    pub(crate) fn parse_image_data(
        &mut self,
        what: &str,
        bump_size: Option<&mut f64>,
    ) -> PResult<Option<ImageMap>> {
        let Some(mut m) = self.parse_image_map_of(what, None, bump_size)? else {
            return Ok(None);
        };
        if m.usage == ImageUse::Index {
            Self::read_palette_indices(&mut m);
        }
        if m.usage == ImageUse::Alpha && m.image.pixels.iter().all(|p| p[3] == 0.0) {
            // POV-Ray reads the red of an image without transparency.
            m.usage = ImageUse::Red;
        }
        Ok(Some(m))
    }

    /// The palette indices of `m`'s image, where it is a PNG with a palette
    /// or a GIF (always one).
    fn read_palette_indices(m: &mut ImageMap) {
        let path = std::path::PathBuf::from(&m.image.path);
        let indices = match TextureFormat::from_path(&path) {
            Some(TextureFormat::Png) => luz_image::read_png_palette_indices(&path).ok().flatten(),
            Some(TextureFormat::Gif) => luz_image::read_gif_palette_indices(&path)
                .ok()
                .map(|(_, _, i)| i),
            _ => None,
        };
        if let Some(i) = indices.filter(|i| i.len() == m.image.pixels.len()) {
            m.indices = Some(Arc::new(i));
        }
    }

    /// `material_map { FILE modifiers texture { } ... }` (keyword taken): the
    /// map, with its image's palette indices, and its textures; `None` for
    /// an image luz does not read (warned, the block skipped).
    pub(crate) fn parse_material_map(&mut self) -> PResult<Option<(ImageMap, Vec<Texture>)>> {
        let mut textures = Vec::new();
        let Some(mut m) = self.parse_image_map_of("material_map", Some(&mut textures), None)?
        else {
            return Ok(None);
        };
        Self::read_palette_indices(&mut m);
        Ok(Some((m, textures)))
    }

    /// [`Parser::parse_image_map`], taking `texture { }` entries into
    /// `textures` where it is given (a `material_map`).
    /// `what` names the block; `image_pattern` and `bump_map` are data: read
    /// without gamma unless given one, and with their own modifiers.
    fn parse_image_map_of(
        &mut self,
        what: &str,
        mut textures: Option<&mut Vec<Texture>>,
        mut bump_size: Option<&mut f64>,
    ) -> PResult<Option<ImageMap>> {
        let data = matches!(what, "image_pattern" | "bump_map");
        self.expect("{", &format!("after {what}"))?;
        let mut format = None;
        let t = self.peek_token()?.clone();
        if let TokenKind::Ident(k) = &t.kind {
            match TextureFormat::from_keyword(k) {
                Some(f) => {
                    self.next()?;
                    format = Some(f);
                }
                None if matches!(&**k, "iff" | "tiff" | "bmp" | "sys" | "function") => {
                    self.warn_once(
                        t.span,
                        if &**k == "function" {
                            "image maps made from a function are not computed by luz yet".to_string()
                        } else {
                            format!("`{k}` images are not read by luz yet (png, exr, hdr, jpeg, gif, tga, bmp, ppm and pgm are)")
                        },
                    );
                    self.skip_rest_of_block(what)?;
                    return Ok(None);
                }
                None => {}
            }
        }
        let name_span = self.peek_token()?.span;
        let name = self.parse_string()?;
        let mut m = ImageMap {
            image: Arc::new(Image {
                path: String::new(),
                width: 0,
                height: 0,
                pixels: Vec::new(),
                high_dynamic_range: false,
            }),
            map_type: MapType::Planar,
            interpolate: 0,
            once: false,
            filter_all: 0.0,
            transmit_all: 0.0,
            indices: None,
            // POV-Ray 3.7 reads the colour's grey unless told otherwise.
            usage: if data {
                ImageUse::Color
            } else {
                ImageUse::Index
            },
        };
        let mut gamma = None;
        let mut palette_transmit: Vec<(f64, f64, crate::source::Span)> = Vec::new();
        loop {
            let t = self.next()?;
            let k = match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Ident(k) => k.clone(),
                TokenKind::Eof => {
                    return Err(self.error_at(
                        t.span,
                        format!("end of file inside {what} {{ }}: a `}}` is missing"),
                    ))
                }
                other => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected an image_map modifier or `}}`, found {}",
                            describe(other)
                        ),
                    ))
                }
            };
            match &*k {
                "map_type" => {
                    let sp = self.peek_token()?.span;
                    let v = self.parse_float()?;
                    m.map_type = match v as i64 {
                        0 => MapType::Planar,
                        1 => MapType::Spherical,
                        2 => MapType::Cylindrical,
                        5 => MapType::Torus(1.0),
                        7 => MapType::Angular,
                        _ => {
                            return Err(self.error_at(
                                sp,
                                format!("map_type {v} is not one of 0 (planar), 1 (spherical), 2 (cylindrical), 5 (torus) or 7 (angular)"),
                            ))
                        }
                    };
                }
                "interpolate" => {
                    let v = self.parse_float()?;
                    m.interpolate = v.clamp(0.0, 4.0) as u8;
                }
                "once" => m.once = true,
                "gamma" => {
                    gamma = Some(if self.eat_keyword("srgb")? {
                        FileGamma::Srgb
                    } else {
                        let sp = self.peek_token()?.span;
                        let g = self.parse_float()?;
                        if !(g > 0.0 && g.is_finite()) {
                            return Err(self.error_at(sp, "an image's gamma must be positive"));
                        }
                        FileGamma::Power(g)
                    });
                }
                "premultiplied" => {
                    // Non-premultiplied alpha is what luz reads; the flag itself is
                    // accepted (POV-Ray's files are rarely premultiplied).
                    self.parse_float()?;
                    self.warn_once(t.span, "`premultiplied` in image_map is ignored");
                }
                "filter" | "transmit" if !data => {
                    if self.eat_keyword("all")? {
                        let v = self.parse_float()?;
                        if &*k == "filter" {
                            m.filter_all = v;
                        } else {
                            m.transmit_all = v;
                        }
                    } else {
                        // A palette entry's transmit (PNG palettes; other files
                        // and `filter` by entry are not done).
                        let index = self.parse_float()?;
                        self.comma()?;
                        let amount = self.parse_float()?;
                        if &*k == "transmit" {
                            palette_transmit.push((index, amount, t.span));
                        } else {
                            self.warn_once(
                                t.span,
                                "`filter INDEX, AMOUNT` in image_map is ignored (only `transmit` by palette entry is done)",
                            );
                        }
                    }
                }
                "use_color" | "use_colour" => m.usage = ImageUse::Color,
                "use_index" => m.usage = ImageUse::Index,
                "use_alpha" if what == "image_pattern" => m.usage = ImageUse::Alpha,
                "bump_size" if bump_size.is_some() => {
                    let v = self.parse_float()?;
                    if let Some(b) = bump_size.as_deref_mut() {
                        *b = v;
                    }
                }
                "texture" if textures.is_some() => {
                    let tx = self.parse_texture_block(t.span)?;
                    if let Some(list) = textures.as_deref_mut() {
                        list.push(tx);
                    }
                }
                _ => {
                    return Err(self.error_at(
                        t.span,
                        match what {
                            "image_pattern" => format!("`{k}` is not an image_pattern modifier (map_type, interpolate, once, gamma, use_color, use_index, use_alpha)"),
                            "bump_map" => format!("`{k}` is not a bump_map modifier (map_type, interpolate, once, gamma, bump_size, use_color, use_index)"),
                            _ => format!("`{k}` is not an image_map modifier (map_type, interpolate, once, gamma, filter, transmit)"),
                        },
                    ))
                }
            }
        }
        let Some(path) = self.find_file(&name, name_span)? else {
            return Err(self.error_at(name_span, format!("cannot find image file \"{name}\"")));
        };
        let format = format.or_else(|| TextureFormat::from_path(&path));
        let linear = format.is_some_and(TextureFormat::is_linear);
        // POV-Ray's gamma modes: a scene before 3.7 that sets `assumed_gamma`
        // decodes files by that gamma (so their values stay as stored); from
        // 3.7 on, by the file's own (sRGB for 8-bit formats).
        let before_37 = self.version_given && self.version < 3.7 - 1e-9;
        let file_gamma = gamma.unwrap_or(match self.assumed_gamma {
            _ if linear || data => FileGamma::Power(1.0),
            Some(g) if before_37 && g > 0.0 => FileGamma::Power(g),
            _ => FileGamma::Srgb,
        });
        // The working space: `assumed_gamma`, else linear from 3.7 on, else none.
        let working = match self.assumed_gamma {
            // Data is read as stored, or decoded to linear by a gamma given.
            _ if data => gamma.map(|_| 1.0),
            Some(g) if g > 0.0 => Some(g),
            Some(_) => Some(1.0),
            None if self.version_given && self.version >= 3.7 - 1e-9 => Some(1.0),
            None => None,
        };
        let key = (
            path.clone(),
            match (file_gamma, working) {
                (FileGamma::Srgb, w) => w.map_or(1, |w| w.to_bits() ^ 0x5),
                (FileGamma::Power(g), w) => g.to_bits() ^ w.map_or(3, f64::to_bits).rotate_left(17),
            },
        );
        if let Entry::Occupied(e) = self.images.entry(key.clone()) {
            m.image = e.get().clone();
            self.palette_transmit(&mut m, &path, &palette_transmit)?;
            return Ok(Some(m));
        }
        // What the budget leaves, at 20 bytes a pixel while decoding (the file's 8-bit
        // samples and their floats).
        let left = luz_scene::budget::limit().saturating_sub(luz_scene::budget::in_use());
        let read = read_texture_image_within(&path, format, (left / 20) as u64)
            .map_err(|e| self.error_at(name_span, format!("cannot read image \"{name}\": {e}")))?;
        let to_working = |v: f32| -> f32 {
            let Some(w) = working else { return v };
            let lin = match file_gamma {
                FileGamma::Srgb => srgb_to_linear(f64::from(v.clamp(0.0, 1.0))),
                FileGamma::Power(g) => f64::from(v.max(0.0)).powf(g),
            };
            if w == 1.0 {
                lin as f32
            } else {
                lin.powf(1.0 / w) as f32
            }
        };
        let pixels = read
            .pixels
            .iter()
            .map(|p| {
                [
                    to_working(p[0]),
                    to_working(p[1]),
                    to_working(p[2]),
                    1.0 - p[3],
                ]
            })
            .collect();
        let image = Arc::new(Image {
            path: path.display().to_string(),
            width: read.width as u32,
            height: read.height as u32,
            pixels,
            high_dynamic_range: read.linear,
        });
        self.images.insert(key, image.clone());
        m.image = image;
        self.palette_transmit(&mut m, &path, &palette_transmit)?;
        Ok(Some(m))
    }

    /// `transmit INDEX, AMOUNT` entries of `m`'s image (read from `path`): the
    /// pixels of that palette entry take that transmit, in a copy of the
    /// image (others may share it). Files without a palette warn.
    fn palette_transmit(
        &mut self,
        m: &mut ImageMap,
        path: &std::path::Path,
        entries: &[(f64, f64, crate::source::Span)],
    ) -> PResult<()> {
        let Some(&(_, _, span)) = entries.first() else {
            return Ok(());
        };
        let indices = if TextureFormat::from_path(path) == Some(TextureFormat::Png) {
            luz_image::read_png_palette_indices(path)
                .map_err(|e| self.error_at(span, format!("cannot read the image's palette: {e}")))?
        } else {
            None
        };
        let Some(indices) = indices.filter(|i| i.len() == m.image.pixels.len()) else {
            self.warn_once(
                span,
                "`transmit INDEX, AMOUNT` in image_map is ignored: luz keeps palette entries of PNG files only",
            );
            return Ok(());
        };
        let mut image = (*m.image).clone();
        for (px, &i) in image.pixels.iter_mut().zip(&indices) {
            for &(index, amount, _) in entries {
                if f64::from(i) == index.trunc() {
                    px[3] = amount as f32;
                }
            }
        }
        m.image = Arc::new(image);
        Ok(())
    }
}
