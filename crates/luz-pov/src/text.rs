//! `text { ttf "FONT" "STRING" THICKNESS, OFFSET }`: TrueType glyph outlines
//! laid out as POV-Ray 3.7 lays them out, as a sweep along z from 0 to the
//! thickness (one region per glyph, even-odd filled).
//!
//! Layout: font units are scaled by `1 / unitsPerEm`; the first glyph's left
//! edge (its box's xMin) is put at x = 0 and the pen moves on by its advance
//! less its left side bearing; each later glyph is placed at the pen plus its
//! side bearing less its xMin plus the horizontal kerning of the pair, and the
//! pen moves by its advance plus that kerning; `OFFSET` is added to the pen
//! after every glyph.

use std::sync::Arc;

use luz_scene::{Curve2, Region2, Shape, SweepData};

use crate::parser::{PResult, Parser};

/// Collects a glyph's outline as curves in font units.
struct Outline {
    contours: Vec<Vec<Curve2>>,
    current: Vec<Curve2>,
    start: (f64, f64),
    pen: (f64, f64),
}

impl Outline {
    fn finish(&mut self) {
        if self.pen != self.start && !self.current.is_empty() {
            self.current.push(Curve2::line(self.pen, self.start));
        }
        if !self.current.is_empty() {
            self.contours.push(std::mem::take(&mut self.current));
        }
        self.pen = self.start;
    }
}

impl ttf_parser::OutlineBuilder for Outline {
    fn move_to(&mut self, x: f32, y: f32) {
        self.finish();
        self.start = (x as f64, y as f64);
        self.pen = self.start;
    }
    fn line_to(&mut self, x: f32, y: f32) {
        let p = (x as f64, y as f64);
        if p != self.pen {
            self.current.push(Curve2::line(self.pen, p));
        }
        self.pen = p;
    }
    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        let p = (x as f64, y as f64);
        self.current
            .push(Curve2::quad(self.pen, (x1 as f64, y1 as f64), p));
        self.pen = p;
    }
    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        let p = (x as f64, y as f64);
        self.current.push(Curve2::cubic(
            self.pen,
            (x1 as f64, y1 as f64),
            (x2 as f64, y2 as f64),
            p,
        ));
        self.pen = p;
    }
    fn close(&mut self) {
        self.finish();
    }
}

/// The horizontal kerning of the pair in font units (0 without a `kern` table).
fn kerning(
    face: &ttf_parser::Face<'_>,
    left: ttf_parser::GlyphId,
    right: ttf_parser::GlyphId,
) -> f64 {
    let Some(kern) = face.tables().kern else {
        return 0.0;
    };
    let mut k = 0.0;
    for sub in kern.subtables {
        if sub.horizontal && !sub.variable && !sub.has_cross_stream {
            if let Some(v) = sub.glyphs_kerning(left, right) {
                k += v as f64;
            }
        }
    }
    k.max(-(face.units_per_em() as f64))
}

impl Parser {
    /// The body of `text` after `{`, up to its modifiers.
    pub(crate) fn parse_text(&mut self) -> PResult<Shape> {
        let t = self.peek_token()?.clone();
        let internal = if self.eat_keyword("internal")? {
            // POV-Ray 3.7 compiles four fonts in; they are the files of
            // `fonts-povray` (and of POV-Ray's include folder), read from there.
            let id = self.parse_float()?;
            Some(match id as i64 {
                1 => "timrom.ttf",
                2 => "cyrvetic.ttf",
                3 => "crystal.ttf",
                _ => "povlogo.ttf",
            })
        } else if self.eat_keyword("ttf")? {
            None
        } else {
            return Err(self.error_at(t.span, "a text object starts with `ttf \"FONT.ttf\"`"));
        };
        let name_span = match internal {
            Some(_) => t.span,
            None => self.peek_token()?.span,
        };
        let name = match internal {
            Some(file) => file.to_string(),
            None => self.parse_string()?.to_string(),
        };
        self.comma()?;
        let string = self.parse_string()?;
        self.comma()?;
        let thickness = self.parse_float()?;
        self.comma()?;
        let offset = self.parse_vector()?;
        // POV-Ray adds `.ttf` to a name without one that it cannot find.
        let found = match self.find_font(&name, name_span)? {
            None if !name.contains('.') => self.find_font(&format!("{name}.ttf"), name_span)?,
            f => f,
        };
        let Some(path) = found else {
            return Err(self.error_at(
                name_span,
                match internal {
                    Some(file) => format!(
                        "POV-Ray's internal font is the file {file}, which is not on the include path (Debian's fonts-povray has it; add its folder with --include-path)"
                    ),
                    None => format!("cannot find font file \"{name}\""),
                },
            ));
        };
        let data = match self.fonts.get(&path) {
            Some(d) => d.clone(),
            None => {
                let bytes = std::fs::read(&path).map_err(|e| {
                    self.error_at(name_span, format!("cannot read font file \"{name}\": {e}"))
                })?;
                let d = Arc::new(bytes);
                self.fonts.insert(path.clone(), d.clone());
                d
            }
        };
        let face = ttf_parser::Face::parse(&data, 0).map_err(|e| {
            self.error_at(name_span, format!("\"{name}\" is not a TrueType font: {e}"))
        })?;
        let upm = face.units_per_em() as f64;
        if upm <= 0.0 {
            return Err(self.error_at(name_span, format!("\"{name}\" has no units per em")));
        }
        let f = 1.0 / upm;
        let mut regions = Vec::new();
        let mut pen = (0.0f64, 0.0f64);
        let mut last: Option<ttf_parser::GlyphId> = None;
        for ch in string.chars() {
            let id = face.glyph_index(ch).unwrap_or(ttf_parser::GlyphId(0));
            let advance = face.glyph_hor_advance(id).unwrap_or(0) as f64;
            let lsb = face.glyph_hor_side_bearing(id).unwrap_or(0) as f64;
            let mut outline = Outline {
                contours: Vec::new(),
                current: Vec::new(),
                start: (0.0, 0.0),
                pen: (0.0, 0.0),
            };
            let bbox = face.outline_glyph(id, &mut outline);
            outline.finish();
            let xmin = bbox.map_or(lsb, |b| b.x_min as f64);
            let (place, next) = match last {
                None => ((-xmin * f, 0.0), (advance - lsb) * f),
                Some(prev) => {
                    let k = kerning(&face, prev, id);
                    (
                        (pen.0 + (lsb - xmin + k) * f, pen.1),
                        pen.0 + (advance + k) * f,
                    )
                }
            };
            pen.0 = next;
            pen.0 += offset.x;
            pen.1 += offset.y;
            last = Some(id);
            if outline.contours.is_empty() {
                continue;
            }
            let tr = |c: &[f64; 4], o: f64| [c[0] * f + o, c[1] * f, c[2] * f, c[3] * f];
            regions.push(Region2 {
                contours: outline
                    .contours
                    .iter()
                    .map(|cs| {
                        cs.iter()
                            .map(|c| Curve2 {
                                x: tr(&c.x, place.0),
                                y: tr(&c.y, place.1),
                            })
                            .collect()
                    })
                    .collect(),
            });
        }
        if regions.is_empty() || !(thickness != 0.0 && thickness.is_finite()) {
            return Ok(Shape::Empty);
        }
        let heights = if thickness > 0.0 {
            (0.0, thickness)
        } else {
            (thickness, 0.0)
        };
        Ok(Shape::Sweep(Arc::new(SweepData {
            regions,
            axis: 2,
            heights,
            conic: false,
            open: false,
        })))
    }
}
