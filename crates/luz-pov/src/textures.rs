//! Textures: `texture pigment finish normal interior material`, colour maps,
//! the pattern mechanism (checker, hexagon, brick and gradient are evaluated;
//! every other POV-Ray pattern is parsed and kept as `Pattern::Unsupported`),
//! and `#default`.

use std::rc::Rc;
use std::sync::Arc;

use luz_math::{Transform, Vec3};
use luz_scene::{
    Blend, Color, Finish, Interior, Normal, NormalKind, NormalMap, Pattern, PatternPigment,
    Pigment, Reflection, Texture, Warp, WaveForm,
};

pub use luz_scene::{transform_normal, transform_pigment, transform_texture};

use crate::lexer::TokenKind;
use crate::parser::{describe, PResult, Parser};
use crate::source::Span;
use crate::value::Value;

/// An entry of a patterned texture read after some of its pattern's
/// transforms: POV-Ray evaluates the entries at the pattern's transformed
/// point, so those transforms reach the entry too (the ones read after the
/// entries reach them through [`transform_texture`]).
fn pattern_reaches_entry(pattern: &Pigment, entry: &mut Texture) {
    if let Pigment::Pattern(pp) = pattern {
        if !pp.transform.is_identity() {
            transform_texture(entry, &pp.transform);
        }
    }
}

/// Give the patterns of `p` (and of its maps) that name no noise generator
/// (0) the generator `g`.
pub(crate) fn resolve_pigment_noise(p: &mut Pigment, g: u8) {
    if let Pigment::Pattern(pp) = p {
        let needs = pp.noise_generator == 0
            || matches!(pp.pattern, Pattern::PigmentPattern(_))
            || match &pp.blend {
                Blend::PigmentMap(_) | Blend::List(_) => true,
                Blend::ColorMap(_) => false,
            };
        if !needs {
            return;
        }
        let pp = Arc::make_mut(pp);
        if pp.noise_generator == 0 {
            pp.noise_generator = g;
        }
        if let Pattern::PigmentPattern(inner) = &mut pp.pattern {
            resolve_pigment_noise(Arc::make_mut(&mut inner.0), g);
        }
        match &mut pp.blend {
            Blend::PigmentMap(m) => m.iter_mut().for_each(|(_, p)| resolve_pigment_noise(p, g)),
            Blend::List(l) => l.iter_mut().for_each(|p| resolve_pigment_noise(p, g)),
            Blend::ColorMap(_) => {}
        }
    }
}

/// Give every pattern of the scene that names no noise generator (0) the scene's.
/// A walk over all textures, done only when the scene's is not the default that
/// evaluation assumes (2), so that shared meshes are not copied for nothing.
pub fn resolve_noise_generator(scene: &mut luz_scene::Scene, generator: u8) {
    use resolve_pigment_noise as pigment;
    /// Maps shared by declared normals are resolved once and stay shared
    /// (`memo`: each map as read, and as resolved).
    type Memo = Vec<(Arc<Vec<(f64, Normal)>>, Arc<Vec<(f64, Normal)>>)>;
    fn normal(n: &mut Normal, g: u8, memo: &mut Memo) {
        if n.pattern.noise_generator == 0 {
            n.pattern.noise_generator = g;
        }
        if let Pattern::PigmentPattern(inner) = &mut n.pattern.pattern {
            pigment(Arc::make_mut(&mut inner.0), g);
        }
        if let NormalMap::Normals(m) = &mut n.map {
            if let Some((_, done)) = memo.iter().find(|(read, _)| Arc::ptr_eq(read, m)) {
                *m = done.clone();
                return;
            }
            let mut entries = (**m).clone();
            entries.iter_mut().for_each(|(_, e)| normal(e, g, memo));
            let done = Arc::new(entries);
            memo.push((m.clone(), done.clone()));
            *m = done;
        }
    }
    fn texture(t: &mut Texture, g: u8) {
        if let Some(tp) = &mut t.pattern {
            let tp = Arc::make_mut(tp);
            if tp.pattern.noise_generator == 0 {
                tp.pattern.noise_generator = g;
            }
            tp.entries.iter_mut().for_each(|(_, e)| texture(e, g));
        }
        pigment(&mut t.pigment, g);
        if let Some(n) = &mut t.normal {
            normal(Arc::make_mut(n), g, &mut Vec::new());
        }
        t.layers.iter_mut().for_each(|l| texture(l, g));
    }
    fn object(o: &mut luz_scene::Object, g: u8) {
        for t in [&mut o.texture, &mut o.interior_texture]
            .into_iter()
            .flatten()
        {
            texture(Arc::make_mut(t), g);
        }
        match &mut o.shape {
            luz_scene::Shape::Csg { children, .. } => children
                .iter_mut()
                .for_each(|c| object(Arc::make_mut(c), g)),
            luz_scene::Shape::Mesh(m) if !m.textures.is_empty() => {
                Arc::make_mut(m)
                    .textures
                    .iter_mut()
                    .for_each(|t| texture(t, g));
            }
            luz_scene::Shape::Blob(b) if !b.textures.is_empty() => {
                Arc::make_mut(b)
                    .textures
                    .iter_mut()
                    .for_each(|t| texture(t, g));
            }
            _ => {}
        }
        o.clipped_by.iter_mut().for_each(|c| object(c, g));
    }
    if generator == 2 {
        return;
    }
    scene.objects.iter_mut().for_each(|o| object(o, generator));
    if let Some(n) = &mut scene.camera.normal {
        if n.pattern.noise_generator == 0 {
            Arc::make_mut(n).pattern.noise_generator = generator;
        }
    }
    if let Some(sky) = &mut scene.sky {
        sky.pigments.iter_mut().for_each(|p| pigment(p, generator));
    }
}

/// POV-Ray's `uv_mapping` in a pigment: the pigment and every pigment of its
/// maps are evaluated at the surface's `(u, v, 0)`, through the transforms
/// they have now only.
pub(crate) fn uv_map_pigment(p: &mut Pigment) {
    if let Pigment::Pattern(pp) = p {
        let pp = Arc::make_mut(pp);
        pp.uv_mapping = true;
        match &mut pp.blend {
            Blend::PigmentMap(m) => m.iter_mut().for_each(|(_, p)| uv_map_pigment(p)),
            Blend::List(l) => l.iter_mut().for_each(uv_map_pigment),
            Blend::ColorMap(_) => {}
        }
    }
}

/// POV-Ray's `uv_mapping` in a normal: its pattern is evaluated at the
/// surface's `(u, v, 0)` (its map's entries at the point that gives them, as
/// without uv mapping).
pub(crate) fn uv_map_normal(n: &mut Option<Arc<Normal>>) {
    if let Some(n) = n {
        Arc::make_mut(n).pattern.uv_mapping = true;
    }
}

/// POV-Ray's `uv_mapping` in a texture: every pigment and normal of it, its
/// layers and its pattern's textures, mapped by the surface's `(u, v)`.
pub(crate) fn uv_map_texture(tex: &mut Texture) {
    if let Some(tp) = &mut tex.pattern {
        let tp = Arc::make_mut(tp);
        tp.pattern.uv_mapping = true;
        for (_, e) in &mut tp.entries {
            uv_map_texture(e);
        }
    }
    uv_map_pigment(&mut tex.pigment);
    uv_map_normal(&mut tex.normal);
    tex.layers.iter_mut().for_each(uv_map_texture);
}

/// `w` added to a pattern's warps as POV-Ray adds it: before everything given
/// so far, the transforms given so far kept after it.
fn add_warp(pp: &mut PatternPigment, w: Warp) {
    let mut list = vec![w];
    if pp.transform != Transform::IDENTITY {
        list.push(Warp::Transform(pp.transform));
    }
    list.append(&mut pp.warps);
    pp.warps = list;
    pp.transform = Transform::IDENTITY;
}

/// Patterns POV-Ray knows, with how many comma-less arguments follow the keyword
/// (`Some(n)`: n numeric expressions; `None`: none).
fn pattern_args(k: &str) -> Option<usize> {
    Some(match k {
        "agate" | "aoi" | "boxed" | "bozo" | "bumps" | "cells" | "cylindrical" | "dents"
        | "granite" | "leopard" | "marble" | "onion" | "planar" | "radial" | "ripples"
        | "spherical" | "spotted" | "waves" | "wood" | "wrinkles" | "crackle" | "facets"
        | "quilted" | "average" | "pavement" | "noise_generator" => 0,
        "tiling" => 1,
        "spiral1" | "spiral2" => 1,
        "gradient" => 1,
        "mandel" | "julia" | "magnet" => 1,
        "slope" => 1,
        _ => return None,
    })
}

/// How a normal of pattern `k` perturbs (none: not a normal pattern luz renders).
fn normal_kind(k: &str) -> Option<NormalKind> {
    Some(match k {
        "bumps" => NormalKind::Bumps,
        "ripples" => NormalKind::Ripples,
        "waves" => NormalKind::Waves,
        "dents" => NormalKind::Dents,
        "wrinkles" => NormalKind::Wrinkles,
        "quilted" => NormalKind::Quilted,
        "average" => NormalKind::Average,
        "bozo" | "spotted" | "granite" | "marble" | "wood" | "agate" | "leopard" | "onion"
        | "radial" | "spherical" | "cylindrical" | "planar" | "boxed" | "gradient" | "spiral1"
        | "spiral2" | "crackle" | "cells" | "function" | "pigment_pattern" | "mandel" | "julia"
        | "magnet" | "tiling" | "pavement" | "slope" | "aoi" | "object" | "checker" | "hexagon"
        | "brick" | "image_pattern" => NormalKind::Slope,
        "bump_map" => NormalKind::BumpMap,
        "facets" => NormalKind::Facets,
        _ => return None,
    })
}

fn is_pattern_keyword(k: &str) -> bool {
    pattern_args(k).is_some()
        || matches!(
            k,
            "checker"
                | "hexagon"
                | "brick"
                | "object"
                | "image_map"
                | "image_pattern"
                | "density_file"
                | "function"
                | "pigment_pattern"
                | "square"
                | "triangular"
                | "cubic"
        )
}

impl Parser {
    /// The texture new objects get (`#default`, or POV-Ray's own).
    pub(crate) fn default_texture(&self) -> Texture {
        match self.lookup("\u{0}default_texture") {
            Some(Value::Texture(t)) => (*t).clone(),
            _ => Texture::default(),
        }
    }

    /// `#default { texture | pigment | finish | normal }`.
    pub(crate) fn parse_default(&mut self) -> PResult<()> {
        self.expect("{", "after #default")?;
        let mut tex = self.default_texture();
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Ident(k) if &**k == "texture" => {
                    tex = self.parse_texture_block(t.span)?
                }
                TokenKind::Ident(k) if matches!(&**k, "pigment" | "finish" | "normal") => {
                    self.parse_texture_item(&mut tex, k, t.span)?
                }
                TokenKind::Ident(k)
                    if matches!(&**k, "interior" | "media" | "camera" | "light_source") =>
                {
                    self.skip_braced(k)?
                }
                _ => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected texture, pigment, finish or normal in #default, found {}",
                            describe(&t.kind)
                        ),
                    ))
                }
            }
        }
        self.scopes[0].insert(
            "\u{0}default_texture".into(),
            crate::parser::Binding::Value(Value::Texture(std::rc::Rc::new(tex))),
        );
        Ok(())
    }

    /// `texture { ... }` or `texture { Identifier ... }` (keyword taken).
    pub(crate) fn parse_texture_block(&mut self, span: Span) -> PResult<Texture> {
        self.nested(|p| p.parse_texture_block_inner(span))
    }

    fn parse_texture_block_inner(&mut self, span: Span) -> PResult<Texture> {
        self.expect("{", "after texture")?;
        let mut tex = self.default_texture();
        let mut first = true;
        // `uv_mapping`: everything the block gives is mapped by the surface's uv.
        let mut uv = false;
        while let Some((t, k)) =
            self.next_block_word("expected pigment, finish, normal or `}` in texture")?
        {
            let k = &k;
            if first {
                if let Some(Value::Texture(x)) = self.lookup_at(k)? {
                    tex = (*x).clone();
                    first = false;
                    continue;
                }
            }
            first = false;
            if let Some(tr) = self.try_parse_transform(k, t.span)? {
                transform_texture(&mut tex, &tr);
                continue;
            }
            match &**k {
                "pigment" | "finish" | "normal" => self.parse_texture_item(&mut tex, k, t.span)?,
                "uv_mapping" => uv = true,
                _ if (is_pattern_keyword(k) && &**k != "image_map")
                    || matches!(&**k, "tiles" | "texture_map") =>
                {
                    let mut tex = self.parse_patterned_texture(k, t.span)?;
                    if uv {
                        uv_map_texture(&mut tex);
                    }
                    return Ok(tex);
                }
                "material_map" => match self.parse_material_map()? {
                    Some((m, textures)) if !textures.is_empty() => {
                        tex = Texture {
                            pattern: Some(Arc::new(luz_scene::TexturePattern {
                                pattern: PatternPigment::new(
                                    Pattern::MaterialMap(Arc::new(m)),
                                    Blend::List(Vec::new()),
                                ),
                                entries: textures.into_iter().map(|t| (0.0, t)).collect(),
                                blob: None,
                            })),
                            ..self.default_texture()
                        };
                    }
                    Some(_) => {
                        return Err(
                            self.error_at(t.span, "a material_map needs at least one texture")
                        )
                    }
                    None => {}
                },
                "image_map" => {
                    // Image-mapped textures: parsed, the first texture stands for all.
                    self.warn_once(t.span, format!("patterned textures (`texture {{ {k} ... }}`) are not rendered yet: luz uses the first texture"));
                    self.skip_texture_pattern(&mut tex)?;
                    break;
                }
                _ => return Err(self.unknown_in(t.span, k, "texture")),
            }
        }
        if uv {
            uv_map_texture(&mut tex);
        }
        let _ = span;
        Ok(tex)
    }

    /// A patterned texture after `texture {` and its first word `k` (a pattern,
    /// `texture_map` or `tiles`), up to and including the texture's `}`: the
    /// pattern with its modifiers, and a `texture_map` or, for list patterns,
    /// one `texture { }` per entry.
    fn parse_patterned_texture(&mut self, k: &str, span: Span) -> PResult<Texture> {
        let mut pig = Pigment::Pattern(Arc::new(PatternPigment {
            noise_generator: 0,
            ..PatternPigment::new(
                Pattern::Unsupported("texture_map".into()),
                Blend::ColorMap(Vec::new()),
            )
        }));
        let mut entries: Vec<(f64, Texture)> = Vec::new();
        let mut word = Some((span, Rc::<str>::from(k)));
        loop {
            let (sp, k) = match word.take() {
                Some(w) => w,
                // List entries may be separated by commas (`texture { A }, texture { B }`).
                None if self.eat(",")? => continue,
                None => match self.next_block_word("expected a texture_map, a texture or a pattern modifier in a patterned texture")? {
                    Some((t, k)) => (t.span, k),
                    None => break,
                },
            };
            match &*k {
                "texture_map" => {
                    self.expect("{", "after texture_map")?;
                    let average =
                        matches!(&pig, Pigment::Pattern(p) if p.pattern == Pattern::Average);
                    entries = self.parse_texture_map_entries(average)?;
                    for (_, e) in &mut entries {
                        pattern_reaches_entry(&pig, e);
                    }
                }
                "texture" => {
                    let mut e = self.parse_texture_block(sp)?;
                    pattern_reaches_entry(&pig, &mut e);
                    entries.push((entries.len() as f64, e));
                }
                "tiles" => {
                    // `tiles { texture { } tile2 texture { } }`: a checker of textures.
                    self.expect("{", "after tiles")?;
                    pig = self.parse_pattern_pigment("checker", sp)?;
                    let mut a = Vec::new();
                    let mut b = Vec::new();
                    let mut second = false;
                    while let Some((t, w)) =
                        self.next_block_word("expected texture or tile2 in tiles")?
                    {
                        match &*w {
                            "tile2" => second = true,
                            "texture" => {
                                let e = self.parse_texture_block(t.span)?;
                                if second {
                                    b.push(e)
                                } else {
                                    a.push(e)
                                }
                            }
                            _ => return Err(self.unknown_in(t.span, &w, "tiles")),
                        }
                    }
                    let layered = |mut v: Vec<Texture>| {
                        if v.is_empty() {
                            return self.default_texture();
                        }
                        let mut base = v.remove(0);
                        base.layers.extend(v);
                        base
                    };
                    // POV-Ray keeps the first tile as the checker's second entry.
                    let (a, b) = (layered(a), layered(b));
                    entries = vec![(0.0, b), (1.0, a)];
                }
                _ => {
                    if let Some(tr) = self.try_parse_transform(&k, sp)? {
                        transform_pigment(&mut pig, &tr);
                        for (_, e) in &mut entries {
                            transform_texture(e, &tr);
                        }
                        continue;
                    }
                    if self.pattern_modifier(&mut pig, &k, sp)? {
                        continue;
                    }
                    if &*k == "object" {
                        // `object { OBJECT texture { } texture { } }`: its
                        // textures inside its braces.
                        let mut textures = Vec::new();
                        let (object, _) =
                            self.parse_object_pattern(sp, Some(&mut textures), None)?;
                        let old = std::mem::take(&mut pig);
                        let mut pp = PatternPigment {
                            frequency: 0.0,
                            noise_generator: 0,
                            ..PatternPigment::new(Pattern::Object(object), Blend::List(Vec::new()))
                        };
                        if let Pigment::Pattern(o) = &old {
                            pp.transform = o.transform;
                        }
                        pig = Pigment::Pattern(Arc::new(pp));
                        while textures.len() < 2 {
                            textures.push(self.default_texture());
                        }
                        for e in &mut textures {
                            pattern_reaches_entry(&pig, e);
                        }
                        entries = textures
                            .into_iter()
                            .enumerate()
                            .map(|(i, t)| (i as f64, t))
                            .collect();
                        continue;
                    }
                    if is_pattern_keyword(&k) {
                        let old = std::mem::take(&mut pig);
                        pig = self.parse_pattern_pigment(&k, sp)?;
                        if let (Pigment::Pattern(o), Pigment::Pattern(n)) = (&old, &mut pig) {
                            Arc::make_mut(n).transform = o.transform;
                        }
                        if matches!(&pig, Pigment::Pattern(n) if matches!(n.pattern, Pattern::Unsupported(_)))
                        {
                            // A pattern luz does not evaluate (its own block may
                            // follow): the first texture stands for all.
                            self.warn_once(sp, format!("patterned textures (`texture {{ {k} ... }}`) are not rendered yet: luz uses the first texture"));
                            let mut tex = entries
                                .first()
                                .map_or_else(|| self.default_texture(), |e| e.1.clone());
                            self.skip_texture_pattern(&mut tex)?;
                            return Ok(tex);
                        }
                        continue;
                    }
                    return Err(self.unknown_in(sp, &k, "patterned texture"));
                }
            }
        }
        self.check_pavement(&mut pig, span)?;
        let Pigment::Pattern(pp) = pig else {
            return Err(self.error_at(span, "a patterned texture needs a pattern"));
        };
        if let Pattern::Unsupported(name) = &pp.pattern {
            self.warn_once(
                span,
                format!("the `{name}` pattern is not evaluated yet: the patterned texture shows its first texture"),
            );
        }
        if entries.is_empty() {
            return Err(self.error_at(
                span,
                "a patterned texture needs its textures: a texture_map, or one texture { } per entry of a list pattern",
            ));
        }
        Ok(Texture {
            pattern: Some(Arc::new(luz_scene::TexturePattern {
                pattern: (*pp).clone(),
                entries,
                blob: None,
            })),
            ..self.default_texture()
        })
    }

    /// The entries of `texture_map { ... }` after its `{`: `[value texture]`, the
    /// texture a `texture { }`, an identifier or texture items.
    /// An `average`'s entries may leave out their weight (1).
    fn parse_texture_map_entries(&mut self, average: bool) -> PResult<Vec<(f64, Texture)>> {
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Punct("[") => {
                    let v = self.map_entry_value(average)?;
                    let mut tex = self.default_texture();
                    let mut first = true;
                    loop {
                        let w = self.next()?;
                        match &w.kind {
                            TokenKind::Punct("]") => break,
                            TokenKind::Ident(k) => {
                                let k = k.clone();
                                if first {
                                    if let Some(Value::Texture(x)) = self.lookup_at(&k)? {
                                        tex = (*x).clone();
                                        first = false;
                                        continue;
                                    }
                                }
                                if &*k == "texture" {
                                    let e = self.parse_texture_block(w.span)?;
                                    if first {
                                        tex = e;
                                    } else {
                                        tex.layers.push(e);
                                    }
                                } else if matches!(&*k, "pigment" | "finish" | "normal") {
                                    self.parse_texture_item(&mut tex, &k, w.span)?;
                                } else if let Some(tr) = self.try_parse_transform(&k, w.span)? {
                                    transform_texture(&mut tex, &tr);
                                } else if let Some(Value::Texture(x)) = self.lookup_at(&k)? {
                                    tex.layers.push((*x).clone());
                                } else {
                                    return Err(self.unknown_in(w.span, &k, "texture_map entry"));
                                }
                                first = false;
                            }
                            other => {
                                return Err(self.error_at(
                                    w.span,
                                    format!(
                                    "expected a texture or `]` in a texture_map entry, found {}",
                                    describe(other)
                                ),
                                ))
                            }
                        }
                    }
                    out.push((v, tex));
                }
                _ => return Err(self.error_at(t.span, "expected `[` or `}` in a texture_map")),
            }
        }
        Ok(out)
    }

    /// The rest of a patterned texture up to its closing brace.
    fn skip_texture_pattern(&mut self, tex: &mut Texture) -> PResult<()> {
        // The first texture anywhere inside (a list entry, or a `texture_map` entry).
        let mut depth = 1;
        let mut taken = false;
        while depth > 0 {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("{") => depth += 1,
                TokenKind::Punct("}") => depth -= 1,
                TokenKind::Eof => {
                    return Err(
                        self.error_at(t.span, "end of file inside a texture: a `}` is missing")
                    )
                }
                TokenKind::Ident(k) if &**k == "texture" && !taken => {
                    *tex = self.parse_texture_block(t.span)?;
                    taken = true;
                }
                TokenKind::Ident(k) if !taken => {
                    if let Some(Value::Texture(x)) = self.lookup_at(k)? {
                        *tex = (*x).clone();
                        taken = true;
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// One `pigment`, `finish` or `normal` block (keyword taken) into `tex`.
    pub(crate) fn parse_texture_item(
        &mut self,
        tex: &mut Texture,
        k: &str,
        span: Span,
    ) -> PResult<()> {
        // A layered texture's head in POV-Ray is its top layer: that is the
        // one `texture { LAYERED pigment { ... } }` changes.
        let tex = match tex.layers.last_mut() {
            Some(top) => top,
            None => tex,
        };
        match k {
            // POV-Ray reads a texture's pigment block into the pigment it has:
            // modifiers alone (`texture { T pigment { scale 2 } }`) change it.
            "pigment" => {
                self.expect("{", "after pigment")?;
                let base = std::mem::take(&mut tex.pigment);
                tex.pigment = self.nested(|p| p.parse_pigment_body_from(span, "}", base))?;
            }
            "finish" => tex.finish = self.parse_finish_block(tex.finish, span)?,
            _ => {
                // Read into the normal the texture has, as POV-Ray does.
                let base = tex.normal.as_deref().cloned();
                tex.normal = Some(Arc::new(self.parse_normal_block(span, base)?));
            }
        }
        Ok(())
    }

    /// `normal { [NORMAL_IDENTIFIER] [PATTERN [amount]] modifiers }` (keyword
    /// taken), read as POV-Ray reads it into the normal the texture has
    /// (`base`; none: the `#default` one, or POV-Ray's own): an identifier
    /// replaces it, a pattern changes its pattern and keeps its transforms,
    /// turbulence, amount and map, modifiers change it. Patterns luz does not
    /// render yet leave the normal unperturbed, with a warning.
    pub(crate) fn parse_normal_block(
        &mut self,
        span: Span,
        base: Option<Normal>,
    ) -> PResult<Normal> {
        self.expect("{", "after normal")?;
        self.nested(|p| p.parse_normal_body(span, base, "}"))
    }

    /// The normal new normals start from: the `#default` one, or POV-Ray's own
    /// (no pattern, amount 0.5, accuracy 0.02).
    pub(crate) fn default_normal(&self) -> Normal {
        match self.default_texture().normal {
            Some(n) => (*n).clone(),
            None => Normal {
                kind: NormalKind::None,
                pattern: PatternPigment {
                    noise_generator: 0,
                    ..PatternPigment::new(
                        Pattern::Unsupported("no pattern".into()),
                        Blend::ColorMap(Vec::new()),
                    )
                },
                amount: 0.5,
                accuracy: 0.02,
                map: NormalMap::None,
            },
        }
    }

    /// A normal's items up to and including `close` (`}` of a block, `]` of a
    /// `normal_map` entry), into `base` (none: [`Parser::default_normal`]).
    fn parse_normal_body(
        &mut self,
        span: Span,
        base: Option<Normal>,
        close: &str,
    ) -> PResult<Normal> {
        // `uv_mapping` first (`normal { uv_mapping bumps 0.5 }`): the normal
        // is mapped by the surface's uv.
        let mut uv = false;
        while matches!(&self.peek_token()?.kind, TokenKind::Ident(k) if &**k == "uv_mapping") {
            self.next()?;
            uv = true;
        }
        let t = self.peek_token()?.clone();
        let mut normal = match &t.kind {
            TokenKind::Ident(k) if matches!(self.lookup_through(k), Some(Value::Normal(_))) => {
                self.next()?;
                match self.lookup_at(k)? {
                    Some(Value::Normal(n)) => (*n).clone(),
                    Some(v) => {
                        return Err(
                            self.error_at(t.span, format!("`{k}` is a {}, not a normal", v.kind()))
                        )
                    }
                    None => unreachable!("looked up above"),
                }
            }
            _ => base.unwrap_or_else(|| self.default_normal()),
        };
        let t = self.peek_token()?.clone();
        if let TokenKind::Ident(k) = &t.kind {
            if let Some(kind) = normal_kind(k) {
                let k = k.clone();
                self.next()?;
                let mut list_normals: Option<Vec<Normal>> = None;
                let list = match &*k {
                    "checker" => Some(Pattern::Checker),
                    "hexagon" => Some(Pattern::Hexagon),
                    "brick" => Some(Pattern::Brick {
                        size: Vec3::new(8.0, 3.0, 4.5),
                        mortar: 0.5,
                    }),
                    _ => None,
                };
                let mut pp = match list {
                    // Their entries are normals, read below (and their
                    // value is the entry's index: no frequency).
                    Some(pattern) => {
                        normal.accuracy = 0.02;
                        list_normals = Some(Vec::new());
                        PatternPigment {
                            noise_generator: 0,
                            frequency: 0.0,
                            ..PatternPigment::new(pattern, Blend::List(Vec::new()))
                        }
                    }
                    None if &*k == "facets" => PatternPigment {
                        frequency: 0.0,
                        ..PatternPigment::new(
                            Pattern::Facets {
                                size: 0.1,
                                coords: 0.0,
                                metric: 2.0,
                            },
                            Blend::ColorMap(Vec::new()),
                        )
                    },
                    None if &*k == "bump_map" => {
                        // The height image's normal, its size in the block or after it.
                        let mut size = normal.amount;
                        let image = self.parse_image_data("bump_map", Some(&mut size))?;
                        normal.amount = size;
                        match image {
                            Some(m) => PatternPigment {
                                frequency: 0.0,
                                ..PatternPigment::new(
                                    Pattern::ImagePattern(Arc::new(m)),
                                    Blend::ColorMap(Vec::new()),
                                )
                            },
                            // Unreadable (warned): the normal is left as it is.
                            None => {
                                normal.kind = NormalKind::None;
                                self.skip_normal_rest(close)?;
                                return Ok(normal);
                            }
                        }
                    }
                    None if &*k == "object" => {
                        // Its entries are normals too (an inside and an outside one).
                        let mut entries = Vec::new();
                        let (object, _) =
                            self.parse_object_pattern(t.span, None, Some(&mut entries))?;
                        list_normals = Some(entries);
                        PatternPigment {
                            noise_generator: 0,
                            frequency: 0.0,
                            ..PatternPigment::new(Pattern::Object(object), Blend::List(Vec::new()))
                        }
                    }
                    None => {
                        let Pigment::Pattern(pp) = self.parse_pattern_pigment(&k, t.span)? else {
                            unreachable!("a pattern keyword gives a pattern")
                        };
                        (*pp).clone()
                    }
                };
                // POV-Ray changes the pattern of the normal it has: its
                // transforms and turbulence stay.
                let old = &normal.pattern;
                pp.transform = old.transform;
                pp.warps = old.warps.clone();
                if old.turbulence != Vec3::ZERO {
                    pp.turbulence = old.turbulence;
                    pp.octaves = old.octaves;
                    pp.omega = old.omega;
                    pp.lambda = old.lambda;
                }
                if old.noise_generator != 0 {
                    pp.noise_generator = old.noise_generator;
                }
                normal.kind = kind;
                normal.pattern = pp;
                if let Some(mut list) = list_normals {
                    // A list pattern's normals (`checker normal { } normal { }`).
                    let count = match &normal.pattern.pattern {
                        Pattern::Hexagon => 3,
                        Pattern::Object(_) => 0,
                        _ => 2,
                    };
                    while list.len() < count && self.eat_keyword("normal")? {
                        let sp = self.last_span;
                        let base = self.default_normal();
                        list.push(self.parse_normal_block(sp, Some(base))?);
                        self.eat(",")?;
                    }
                    normal.map = if list.is_empty() {
                        NormalMap::None
                    } else {
                        NormalMap::Normals(Arc::new(
                            list.into_iter()
                                .enumerate()
                                .map(|(i, n)| (i as f64, n))
                                .collect(),
                        ))
                    };
                }
            }
        }
        // `bumps 0.5`, `gradient x, 0.5`.
        let comma = self.eat(",")?;
        if comma || self.starts_float()? {
            normal.amount = self.parse_float()?;
        }
        let mut pig = Pigment::Pattern(Arc::new(std::mem::replace(
            &mut normal.pattern,
            PatternPigment::new(Pattern::Average, Blend::ColorMap(Vec::new())),
        )));
        loop {
            let t = self.next()?;
            let k = match &t.kind {
                TokenKind::Punct(p) if *p == close => {
                    self.check_pavement(&mut pig, t.span)?;
                    break;
                }
                TokenKind::Ident(k) => k.clone(),
                TokenKind::Eof => {
                    return Err(self.error_at(
                        t.span,
                        if close == "}" {
                            "end of file inside normal { }: a `}` is missing".to_string()
                        } else {
                            format!("end of file inside a normal_map entry: a `{close}` is missing")
                        },
                    ))
                }
                other => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected a normal modifier or `{close}` in a normal, found {}",
                            describe(other)
                        ),
                    ))
                }
            };
            if let Some(tr) = self.try_parse_transform(&k, t.span)? {
                transform_pigment(&mut pig, &tr);
                continue;
            }
            match &*k {
                "bump_size" => normal.amount = self.parse_float()?,
                "accuracy" => normal.accuracy = self.parse_float()?,
                "uv_mapping" => uv = true,
                "no_bump_scale" => self.warn_once(
                    t.span,
                    format!(
                        "`{k}` in a normal is not rendered yet: the normal is perturbed without it"
                    ),
                ),
                "normal_map" => {
                    if matches!(&pig, Pigment::Pattern(pp) if pp.pattern.is_list()) {
                        return Err(self.error_at(
                            t.span,
                            "a normal_map cannot go with a checker, hexagon, brick or object normal (they take `normal { }` entries)",
                        ));
                    }
                    let average = normal.kind == NormalKind::Average;
                    normal.map = NormalMap::Normals(self.parse_normal_map(t.span, average)?);
                }
                "slope_map" => {
                    if matches!(normal.kind, NormalKind::Average)
                        || matches!(&pig, Pigment::Pattern(pp) if pp.pattern.is_list())
                    {
                        return Err(
                            self.error_at(t.span, "a slope_map cannot go with this normal pattern")
                        );
                    }
                    normal.map = NormalMap::Slope(self.parse_slope_map(t.span)?);
                }
                "turbulence" | "octaves" | "omega" | "lambda" | "noise_generator" | "frequency"
                | "phase" | "ramp_wave" | "triangle_wave" | "sine_wave" | "scallop_wave"
                | "cubic_wave" | "poly_wave" | "agate_turb" | "metric" | "offset" | "form"
                | "solid" | "control0" | "control1" | "exponent" | "interior" | "exterior"
                | "number_of_sides" | "number_of_tiles" | "pattern" | "warp" | "brick_size"
                | "mortar" | "coords" | "size" => {
                    self.pattern_modifier(&mut pig, &k, t.span)?;
                }
                _ => {
                    self.warn_once(
                        t.span,
                        format!(
                            "`{k}` in a normal is not rendered yet: the normal is left unperturbed"
                        ),
                    );
                    self.skip_normal_rest(close)?;
                    normal.kind = NormalKind::None;
                    normal.map = NormalMap::None;
                    break;
                }
            }
        }
        let _ = span;
        if let Pigment::Pattern(pp) = pig {
            normal.pattern = (*pp).clone();
        }
        if uv {
            normal.pattern.uv_mapping = true;
        }
        Ok(normal)
    }

    /// Skip a normal's items up to and including `close`, at this depth.
    fn skip_normal_rest(&mut self, close: &str) -> PResult<()> {
        let mut depth = 0usize;
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct(p) if *p == close && depth == 0 => return Ok(()),
                TokenKind::Punct("{") | TokenKind::Punct("[") => depth += 1,
                TokenKind::Punct("}") | TokenKind::Punct("]") => {
                    if depth == 0 {
                        return Err(
                            self.error_at(t.span, format!("expected `{close}` to close a normal"))
                        );
                    }
                    depth -= 1;
                }
                TokenKind::Eof => {
                    return Err(self.error_at(
                        t.span,
                        if close == "}" {
                            "end of file inside normal { }: a `}` is missing".to_string()
                        } else {
                            format!("end of file inside a normal_map entry: a `{close}` is missing")
                        },
                    ))
                }
                _ => {}
            }
        }
    }

    /// `normal_map { [v NORMAL] ... }` or `normal_map { IDENTIFIER }` (keyword
    /// taken): each entry a normal's body (or `normal { }`) read from the
    /// `#default` normal; an `average`'s weights may be left out (1). Values
    /// in single precision, as POV-Ray keeps them.
    pub(crate) fn parse_normal_map(
        &mut self,
        _span: Span,
        average: bool,
    ) -> PResult<Arc<Vec<(f64, Normal)>>> {
        self.expect("{", "after normal_map")?;
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Punct("[") => {
                    let v = f64::from(self.map_entry_value(average)? as f32);
                    let base = self.default_normal();
                    let n = if self.eat_keyword("normal")? {
                        let sp = self.last_span;
                        let n = self.parse_normal_block(sp, Some(base))?;
                        self.expect("]", "to close a normal_map entry")?;
                        n
                    } else {
                        self.nested(|p| p.parse_normal_body(t.span, Some(base), "]"))?
                    };
                    out.push((v, n));
                }
                TokenKind::Ident(k) => match self.lookup(k) {
                    // A declared map alone is shared, not copied.
                    Some(Value::NormalMap(m)) if out.is_empty() && self.peek_is("}")? => {
                        self.next()?;
                        return Ok(m);
                    }
                    Some(Value::NormalMap(m)) => out = (*m).clone(),
                    _ => return Err(self.unknown_in(t.span, k, "normal_map")),
                },
                _ => return Err(self.error_at(t.span, "expected `[` or `}` in a normal_map")),
            }
        }
        if out.is_empty() {
            return Err(self.error_at(self.last_span, "a normal_map needs at least one entry"));
        }
        Ok(Arc::new(out))
    }

    /// `slope_map { [v <height, slope>] ... }` or `slope_map { IDENTIFIER }`
    /// (keyword taken). Values in single precision, as POV-Ray keeps them.
    pub(crate) fn parse_slope_map(&mut self, _span: Span) -> PResult<Vec<(f64, [f64; 2])>> {
        self.expect("{", "after slope_map")?;
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Punct("[") => {
                    let v = f64::from(self.parse_float()? as f32);
                    self.eat(",")?;
                    let (h, sl) = self.parse_uv()?;
                    self.expect("]", "to close a slope_map entry")?;
                    out.push((v, [h, sl]));
                }
                TokenKind::Ident(k) => match self.lookup(k) {
                    Some(Value::SlopeMap(m)) => out = (*m).clone(),
                    _ => return Err(self.unknown_in(t.span, k, "slope_map")),
                },
                _ => return Err(self.error_at(t.span, "expected `[` or `}` in a slope_map")),
            }
        }
        if out.is_empty() {
            return Err(self.error_at(self.last_span, "a slope_map needs at least one entry"));
        }
        Ok(out)
    }

    /// `pattern { ... }` of a pattern function, after its `{`: a pigment's
    /// pattern and modifiers without a colour map.
    pub(crate) fn parse_pattern_block(&mut self, span: Span) -> PResult<Pigment> {
        self.parse_pigment_body(span, "}")
    }

    /// `pigment { ... }` (keyword taken).
    pub(crate) fn parse_pigment_block(&mut self, span: Span) -> PResult<Pigment> {
        self.expect("{", "after pigment")?;
        let p = self.parse_pigment_body(span, "}")?;
        Ok(p)
    }

    /// A pigment's items up to and including `close` (`}` of a block, `]` of a map entry).
    fn parse_pigment_body(&mut self, span: Span, close: &str) -> PResult<Pigment> {
        self.nested(|p| p.parse_pigment_body_inner(span, close))
    }

    fn parse_pigment_body_inner(&mut self, span: Span, close: &str) -> PResult<Pigment> {
        self.parse_pigment_body_from(span, close, Pigment::default())
    }

    /// [`Parser::parse_pigment_body`] starting from `base` (which a pattern,
    /// colour or pigment identifier first in the block replaces).
    fn parse_pigment_body_from(
        &mut self,
        span: Span,
        close: &str,
        base: Pigment,
    ) -> PResult<Pigment> {
        let mut pig = base;
        let mut first = true;
        // `uv_mapping`: the pigment is mapped by the surface's uv.
        let mut uv = false;
        loop {
            let t = self.peek_token()?.clone();
            match &t.kind {
                TokenKind::Punct(p) if *p == close => {
                    self.next()?;
                    self.check_pavement(&mut pig, t.span)?;
                    break;
                }
                TokenKind::Ident(k) if &**k == "uv_mapping" => {
                    self.next()?;
                    uv = true;
                }
                TokenKind::Ident(k) => {
                    let k = k.clone();
                    if first {
                        first = false;
                        match self.lookup_through(&k) {
                            Some(Value::Pigment(_)) => {
                                self.next()?;
                                if let Some(Value::Pigment(p)) = self.lookup_at(&k)? {
                                    pig = (*p).clone();
                                }
                                continue;
                            }
                            Some(Value::Num(_)) => {
                                pig = Pigment::Solid(self.parse_color()?);
                                continue;
                            }
                            _ => {}
                        }
                        if crate::expr::is_color_keyword(&k)
                            || matches!(&*k, "red" | "green" | "blue" | "filter" | "transmit")
                        {
                            pig = Pigment::Solid(self.parse_color()?);
                            continue;
                        }
                        if is_pattern_keyword(&k)
                            || matches!(
                                &*k,
                                "color_map" | "colour_map" | "pigment_map" | "density_map"
                            )
                        {
                            self.next()?;
                            pig = self.parse_pattern_pigment(&k, t.span)?;
                            continue;
                        }
                    }
                    self.next()?;
                    if let Some(tr) = self.try_parse_transform(&k, t.span)? {
                        transform_pigment(&mut pig, &tr);
                        continue;
                    }
                    if self.pattern_modifier(&mut pig, &k, t.span)? {
                        continue;
                    }
                    if is_pattern_keyword(&k) {
                        // A pattern after other items (`uv_mapping spiral2 8`).
                        let old = std::mem::take(&mut pig);
                        pig = self.parse_pattern_pigment(&k, t.span)?;
                        if let (Pigment::Pattern(o), Pigment::Pattern(n)) = (&old, &mut pig) {
                            let n = Arc::make_mut(n);
                            n.transform = o.transform;
                            if let (Blend::ColorMap(m), false) = (&o.blend, n.pattern.is_list()) {
                                n.blend = Blend::ColorMap(m.clone());
                            }
                        }
                        continue;
                    }
                    if crate::expr::is_color_keyword(&k) {
                        // A colour after a pattern: POV-Ray replaces the pigment.
                        self.unget(t.clone());
                        pig = Pigment::Solid(self.parse_color()?);
                        continue;
                    }
                    return Err(self.unknown_in(t.span, &k, "pigment"));
                }
                _ if first => {
                    first = false;
                    pig = Pigment::Solid(self.parse_color()?);
                }
                _ => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected a pigment modifier or `}}`, found {}",
                            describe(&t.kind)
                        ),
                    ));
                }
            }
        }
        if uv {
            uv_map_pigment(&mut pig);
        }
        let _ = span;
        Ok(pig)
    }

    fn parse_pattern_pigment(&mut self, k: &str, span: Span) -> PResult<Pigment> {
        let mut pp = PatternPigment {
            // 0: the scene's, filled in when the whole file has been read.
            noise_generator: 0,
            ..PatternPigment::new(
                Pattern::Unsupported(k.to_string()),
                Blend::ColorMap(Vec::new()),
            )
        };
        match k {
            "checker" | "hexagon" | "brick" => {
                pp.pattern = match k {
                    "checker" => Pattern::Checker,
                    "hexagon" => Pattern::Hexagon,
                    _ => Pattern::Brick {
                        size: Vec3::new(8.0, 3.0, 4.5),
                        mortar: 0.5,
                    },
                };
                let n = if k == "hexagon" { 3 } else { 2 };
                let mut list = Vec::new();
                for i in 0..n {
                    if i > 0 {
                        self.eat(",")?;
                    }
                    let t = self.peek_token()?.clone();
                    let entry = match &t.kind {
                        TokenKind::Ident(n) if &**n == "pigment" => {
                            self.next()?;
                            self.parse_pigment_block(t.span)?
                        }
                        TokenKind::Ident(n)
                            if crate::expr::is_color_keyword(n)
                                || matches!(self.lookup(n), Some(Value::Num(_))) =>
                        {
                            Pigment::Solid(self.parse_color()?)
                        }
                        TokenKind::Ident(n)
                            if matches!(self.lookup(n), Some(Value::Pigment(_))) =>
                        {
                            self.next()?;
                            match self.lookup(n) {
                                Some(Value::Pigment(p)) => (*p).clone(),
                                _ => unreachable!(),
                            }
                        }
                        TokenKind::Punct("<") | TokenKind::Number(_) => {
                            Pigment::Solid(self.parse_color()?)
                        }
                        _ => break,
                    };
                    list.push(entry);
                }
                // POV-Ray's defaults for missing entries.
                let defaults = match k {
                    "checker" => vec![Color::rgb(Vec3::new(0.0, 0.0, 1.0)), Color::rgb(Vec3::ONE)],
                    "hexagon" => vec![
                        Color::rgb(Vec3::new(0.0, 0.0, 1.0)),
                        Color::rgb(Vec3::new(0.0, 1.0, 0.0)),
                        Color::rgb(Vec3::new(1.0, 0.0, 0.0)),
                    ],
                    _ => vec![Color::rgb(Vec3::ONE), Color::rgb(Vec3::new(1.0, 0.0, 0.0))],
                };
                while list.len() < n {
                    list.push(Pigment::Solid(defaults[list.len()]));
                }
                pp.blend = Blend::List(list);
            }
            "gradient" => {
                let v = self.parse_vector()?;
                pp.pattern = Pattern::Gradient(v);
            }
            "crackle" => pp.pattern = Pattern::Crackle(luz_scene::Crackle::default()),
            "cells" => pp.pattern = Pattern::Cells,
            "quilted" => pp.pattern = Pattern::Quilted(1.0, 1.0),
            "average" => pp.pattern = Pattern::Average,
            "bozo" | "spotted" | "bumps" => pp.pattern = Pattern::Bozo,
            "dents" => pp.pattern = Pattern::Dents,
            "granite" => pp.pattern = Pattern::Granite,
            "marble" => {
                pp.pattern = Pattern::Marble;
                pp.wave = WaveForm::Triangle;
            }
            "wood" => {
                pp.pattern = Pattern::Wood;
                pp.wave = WaveForm::Triangle;
            }
            "agate" => pp.pattern = Pattern::Agate(1.0),
            "wrinkles" => pp.pattern = Pattern::Wrinkles,
            "leopard" => pp.pattern = Pattern::Leopard,
            "onion" => pp.pattern = Pattern::Onion,
            "radial" => pp.pattern = Pattern::Radial,
            "spherical" => pp.pattern = Pattern::Spherical,
            "cylindrical" => pp.pattern = Pattern::Cylindrical,
            "planar" => pp.pattern = Pattern::Planar,
            "boxed" => pp.pattern = Pattern::Boxed,
            "ripples" | "waves" => {
                pp.pattern = if k == "ripples" {
                    Pattern::Ripples
                } else {
                    Pattern::Waves
                };
                pp.number_of_waves = self.number_of_waves;
                self.waves_read = true;
            }
            "spiral1" | "spiral2" => {
                let arms = self.parse_float()?;
                pp.pattern = if k == "spiral1" {
                    Pattern::Spiral1(arms.trunc())
                } else {
                    Pattern::Spiral2(arms.trunc())
                };
                pp.wave = WaveForm::Triangle;
            }
            "color_map" | "colour_map" | "pigment_map" | "density_map" => {
                // A map with no pattern: POV-Ray's default pattern is... none; keep as unsupported.
                self.unget_keyword(k, span);
                pp.pattern = Pattern::Unsupported("map without pattern".into());
            }
            "image_map" => {
                if let Some(m) = self.parse_image_map()? {
                    pp.pattern = Pattern::ImageMap(Arc::new(m));
                }
            }
            "density_file" => {
                let df3 = self.peek_token()?.span;
                if !self.eat_keyword("df3")? {
                    return Err(self.error_at(df3, "density_file takes `df3 \"FILE\"`"));
                }
                let name_span = self.peek_token()?.span;
                let name = self.parse_string()?;
                let mut interpolate = 0u8;
                if self.eat_keyword("interpolate")? {
                    interpolate = self.parse_float()?.clamp(0.0, 255.0) as u8;
                }
                let Some(path) = self.find_file(&name, name_span)? else {
                    return Err(
                        self.error_at(name_span, format!("cannot find density file \"{name}\""))
                    );
                };
                let left = luz_scene::budget::limit().saturating_sub(luz_scene::budget::in_use());
                let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
                // Each byte of the file becomes at most one 4-byte value.
                if len.saturating_mul(4) > left as u64 {
                    return Err(self.error_at(
                        name_span,
                        format!("density file \"{name}\" is too large for the memory left ({len} bytes)"),
                    ));
                }
                let bytes = std::fs::read(&path).map_err(|e| {
                    self.error_at(
                        name_span,
                        format!("cannot read density file \"{name}\": {e}"),
                    )
                })?;
                let df =
                    luz_scene::DensityFile::parse(&path.display().to_string(), &bytes, interpolate)
                        .map_err(|e| self.error_at(name_span, format!("\"{name}\": {e}")))?;
                pp.pattern = Pattern::DensityFile(Arc::new(df));
            }
            "function" => {
                self.expect("{", "after function")?;
                let f = self.parse_function_body()?;
                match f.program() {
                    Some(p) => pp.pattern = Pattern::Function(p.clone()),
                    None => {
                        return Err(self.error_at(
                            span,
                            "a pattern's function must give a number: a pigment, transform or spline function needs a member (`.red`, `.x` ...) inside a float function",
                        ))
                    }
                }
            }
            "pigment_pattern" => {
                self.expect("{", "after pigment_pattern")?;
                let pig = self.parse_pigment_body(span, "}")?;
                pp.pattern = Pattern::PigmentPattern(luz_scene::SharedPigment(Arc::new(pig)));
            }
            "slope" => pp.pattern = Pattern::Slope(self.parse_slope(span)?),
            "aoi" => pp.pattern = Pattern::Aoi,
            "object" => {
                let (object, list) = self.parse_object_pattern(span, None, None)?;
                pp.pattern = Pattern::Object(object);
                pp.frequency = 0.0;
                pp.blend = Blend::List(list);
            }
            "facets" => {
                return Err(self.error_at(span, "facets is a normal pattern only (as in POV-Ray)"));
            }
            "image_pattern" => {
                // The image's grey (or alpha) as the value; POV-Ray takes no
                // frequency for it.
                if let Some(m) = self.parse_image_data("image_pattern", None)? {
                    pp.pattern = Pattern::ImagePattern(Arc::new(m));
                }
                pp.frequency = 0.0;
            }
            "magnet" | "mandel" | "julia" => {
                use luz_scene::FractalKind as F;
                let kind = if k == "magnet" {
                    let sp = self.peek_token()?.span;
                    let formula = self.parse_float()? as i64;
                    let t = self.peek_token()?.clone();
                    let julia = if self.eat_keyword("mandel")? {
                        false
                    } else if self.eat_keyword("julia")? {
                        true
                    } else {
                        return Err(self.error_at(
                            t.span,
                            "a magnet pattern is `magnet 1|2 mandel ITERATIONS` or `magnet 1|2 julia <c>, ITERATIONS`",
                        ));
                    };
                    if formula != 1 && formula != 2 {
                        return Err(self.error_at(
                            sp,
                            format!("magnet pattern type {formula}: the types are 1 and 2"),
                        ));
                    }
                    if julia {
                        let c = self.parse_uv()?;
                        self.comma()?;
                        if formula == 1 {
                            F::Magnet1Julia(c.0, c.1)
                        } else {
                            F::Magnet2Julia(c.0, c.1)
                        }
                    } else if formula == 1 {
                        F::Magnet1Mandel
                    } else {
                        F::Magnet2Mandel
                    }
                } else if k == "julia" {
                    let c = self.parse_uv()?;
                    self.comma()?;
                    F::Julia(c.0, c.1)
                } else {
                    F::Mandel
                };
                // POV-Ray keeps the count as an unsigned int cast from an int.
                let iterations = self.parse_float()? as i32 as u32;
                pp.pattern = Pattern::Fractal(luz_scene::Fractal::new(kind, iterations));
            }
            "tiling" => {
                let sp = self.peek_token()?.span;
                let n = self.parse_float()?;
                // POV-Ray keeps the number in an unsigned char.
                let n = (n as i64).rem_euclid(256) as u8;
                if !(1..=27).contains(&n) {
                    return Err(self.error_at(
                        sp,
                        format!("tiling {n}: POV-Ray's tilings are numbered 1 to 27"),
                    ));
                }
                pp.pattern = Pattern::Tiling(n);
            }
            "pavement" => {
                pp.pattern = Pattern::Pavement(luz_scene::Pavement::default());
                self.warn_once(span, format!("the `{k}` pattern is not evaluated yet"));
            }
            _ => {
                if let Some(nargs) = pattern_args(k) {
                    for i in 0..nargs {
                        if i > 0 {
                            self.eat(",")?;
                        }
                        if self.starts_expression()? {
                            self.parse_expression()?;
                        }
                    }
                }
                self.warn_once(span, format!("the `{k}` pattern is not evaluated yet"));
            }
        }
        if !pp.pattern.is_list() {
            pp.blend = Blend::ColorMap(default_color_map(k, &pp.pattern));
        }
        Ok(Pigment::Pattern(Arc::new(pp)))
    }

    /// A fractal pattern's `exponent N`, `interior TYPE, FACTOR` or
    /// `exterior TYPE, FACTOR` (keyword taken), checked as POV-Ray checks them.
    fn fractal_modifier(&mut self, pp: &mut PatternPigment, k: &str) -> PResult<()> {
        let sp = self.peek_token()?.span;
        let Pattern::Fractal(f) = &mut pp.pattern else {
            return Ok(());
        };
        if k == "exponent" {
            use luz_scene::FractalKind as F;
            if !matches!(f.kind, F::Mandel | F::Julia(..)) {
                return Err(
                    self.error_at(sp, "`exponent` is only for the mandel and julia patterns")
                );
            }
            let n = self.parse_float()? as i64;
            let exponent = if (2..=33).contains(&n) {
                n as u32
            } else {
                self.warn_scene(
                    sp,
                    format!("fractal exponent {n}: the exponents are 2 to 33; 2 is used, as POV-Ray does"),
                );
                2
            };
            // A default colour map follows the pattern: POV-Ray's `mandel`
            // map is for exponent 2 only.
            let before = default_color_map("", &pp.pattern);
            if let Pattern::Fractal(f) = &mut pp.pattern {
                f.exponent = exponent;
            }
            if let Blend::ColorMap(m) = &mut pp.blend {
                if *m == before {
                    *m = default_color_map("", &pp.pattern);
                }
            }
            return Ok(());
        }
        let (most, what) = if k == "interior" {
            (6, "interior")
        } else {
            (8, "exterior")
        };
        let t = self.parse_float()? as i64;
        if !(0..=most).contains(&t) {
            return Err(self.error_at(
                sp,
                format!("fractal {what} type {t}: the types are 0 to {most}"),
            ));
        }
        self.comma()?;
        let factor = self.parse_float()?;
        if k == "interior" {
            f.interior = (t as u8, factor);
        } else {
            f.exterior = (t as u8, factor);
        }
        Ok(())
    }

    /// POV-Ray's checks of a `pavement` once its modifiers are read: the sides,
    /// the tiles for those sides and the pattern number for that many tiles;
    /// the corners and form reduced as POV-Ray reduces them. `end` locates the
    /// error when the offending value was never given.
    pub(crate) fn check_pavement(&mut self, pig: &mut Pigment, end: Span) -> PResult<()> {
        let Pigment::Pattern(pp) = pig else {
            return Ok(());
        };
        let Pattern::Pavement(pv) = pp.pattern else {
            return Ok(());
        };
        let spans = std::mem::take(&mut self.pavement_spans);
        let at = |k: &str| spans.get(k).copied().unwrap_or(end);
        let (most_tiles, patterns): (u8, &[u8]) = match pv.sides {
            3 => (6, &[1, 1, 1, 3, 4, 12]),
            4 => (6, &[1, 1, 2, 5, 12, 35]),
            6 => (5, &[1, 1, 3, 7, 22]),
            n => {
                return Err(self.error_at(
                    at("number_of_sides"),
                    format!("pavement number_of_sides {n}: it must be 3, 4 or 6"),
                ))
            }
        };
        if !(1..=most_tiles).contains(&pv.tiles) {
            return Err(self.error_at(
                at("number_of_tiles"),
                format!(
                    "pavement number_of_tiles {}: with {} sides it must be 1 to {most_tiles}",
                    pv.tiles, pv.sides
                ),
            ));
        }
        let most = patterns[pv.tiles as usize - 1];
        if !(1..=most).contains(&pv.pattern) {
            return Err(self.error_at(
                at("pattern"),
                format!(
                    "pavement pattern {}: {} tiles of {} sides have patterns 1 to {most}",
                    pv.pattern, pv.tiles, pv.sides
                ),
            ));
        }
        let pv = luz_scene::Pavement {
            interior: pv.interior % 3,
            exterior: pv.exterior % 3,
            form: pv.form % if pv.sides == 4 { 4 } else { 3 },
            ..pv
        };
        Arc::make_mut(pp).pattern = Pattern::Pavement(pv);
        Ok(())
    }

    /// `slope VECTOR` or `slope { [point_at] VECTOR [, LOW, HIGH] [altitude
    /// VECTOR [, LOW, HIGH]] }` (keyword taken at `span`), with POV-Ray 3.7's
    /// defaults: no ranges, no altitude; the two vectors' lengths share the
    /// value between slope and altitude.
    fn parse_slope(&mut self, span: Span) -> PResult<luz_scene::Slope> {
        let mut point_at = false;
        let mut slope_range = (0.0, 0.0);
        let mut altitude = Vec3::ZERO;
        let mut altitude_range = (0.0, 0.0);
        let mut direction: Vec3;
        if self.peek_is("{")? {
            self.next()?;
            point_at = self.eat_keyword("point_at")?;
            if self.peek_is("}")? {
                let t = self.peek_token()?.span;
                return Err(self.error_at(
                    t,
                    "a slope block needs its direction: `slope { VECTOR [, LOW, HIGH] [altitude VECTOR [, LOW, HIGH]] }`",
                ));
            }
            direction = self.parse_vector()?;
            slope_range = self.parse_slope_range("slope")?;
            loop {
                let t = self.peek_token()?.clone();
                if !self.eat_keyword("altitude")? {
                    break;
                }
                if point_at {
                    return Err(self.error_at(
                        t.span,
                        "`altitude` cannot be used with `point_at` in a slope pattern",
                    ));
                }
                altitude = self.parse_vector()?;
                altitude_range = self.parse_slope_range("altitude")?;
            }
            self.expect("}", "to close the slope block")?;
        } else {
            direction = self.parse_vector()?;
        }
        if point_at {
            return Ok(luz_scene::Slope {
                direction,
                slope_share: 1.0,
                slope_range,
                altitude: Vec3::ZERO,
                altitude_share: 0.0,
                altitude_range: (0.0, 0.0),
                point_at,
            });
        }
        let (ls, la) = (direction.length(), altitude.length());
        if ls + la == 0.0 {
            return Err(self.error_at(
                span,
                "the slope pattern needs a slope or altitude vector of non-zero length",
            ));
        }
        if ls != 0.0 {
            direction = direction / ls;
        }
        if la != 0.0 {
            altitude = altitude / la;
        }
        let slope_share = ls / (ls + la);
        Ok(luz_scene::Slope {
            direction,
            slope_share,
            slope_range,
            altitude,
            altitude_share: 1.0 - slope_share,
            altitude_range,
            point_at,
        })
    }

    /// A slope block's optional `, LOW, HIGH` (0 where left out), kept as
    /// `(LOW, HIGH - LOW)`; equal non-zero bounds are ignored, with a warning.
    fn parse_slope_range(&mut self, what: &str) -> PResult<(f64, f64)> {
        let at = self.peek_token()?.span;
        self.eat(",")?;
        let lo = if self.starts_float()? {
            self.parse_float()?
        } else {
            0.0
        };
        self.eat(",")?;
        let hi = if self.starts_float()? {
            self.parse_float()?
        } else {
            0.0
        };
        if hi != 0.0 && hi == lo {
            self.warn_once(at, format!("zero {what} range in a slope pattern: ignored"));
            return Ok((0.0, 0.0));
        }
        Ok((lo, hi - lo))
    }

    /// `object { OBJECT [ENTRY [,] ENTRY] }` of the object pattern (keyword
    /// taken at `span`): the object, and its two entries (outside, inside) as
    /// pigments (colours, `pigment { }`s or pigment identifiers, POV-Ray's
    /// blue and green where left out), or, where `textures` is given (a
    /// patterned texture), as `texture { }`s pushed there.
    fn parse_object_pattern(
        &mut self,
        span: Span,
        mut textures: Option<&mut Vec<Texture>>,
        mut normals: Option<&mut Vec<Normal>>,
    ) -> PResult<(luz_scene::ObjectPattern, Vec<Pigment>)> {
        self.expect("{", "after object")?;
        if self.peek_is("}")? {
            let t = self.peek_token()?.span;
            return Err(self.error_at(
                t,
                "the object pattern needs an object: `object { OBJECT [ENTRY, ENTRY] }`",
            ));
        }
        let t = self.peek_token()?.clone();
        let is_object = match &t.kind {
            TokenKind::Ident(n) => {
                crate::objects::is_object_keyword(n)
                    || matches!(self.lookup(n), Some(Value::Object(_)))
            }
            _ => false,
        };
        if !is_object {
            return Err(self.error_at(
                t.span,
                format!(
                    "the object pattern needs an object first, found {}",
                    describe(&t.kind)
                ),
            ));
        }
        let object = self.parse_object()?.object;
        let mut list = Vec::new();
        let mut count = 0;
        loop {
            if count > 0 {
                self.eat(",")?;
            }
            let t = self.peek_token()?.clone();
            let entry = match &t.kind {
                TokenKind::Punct("}") => {
                    self.next()?;
                    break;
                }
                _ if count == 2 => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected `}}` after the object pattern's two entries, found {}",
                            describe(&t.kind)
                        ),
                    ))
                }
                TokenKind::Ident(n) if &**n == "texture" => {
                    self.next()?;
                    let tex = self.parse_texture_block(t.span)?;
                    match textures.as_deref_mut() {
                        Some(v) => v.push(tex),
                        None => {
                            return Err(self.error_at(
                                t.span,
                                "texture entries of an object pattern belong in a texture (`texture { object { OBJECT texture { } texture { } } }`)",
                            ))
                        }
                    }
                    count += 1;
                    continue;
                }
                TokenKind::Ident(n) if &**n == "normal" => {
                    self.next()?;
                    let base = self.default_normal();
                    let n = self.parse_normal_block(t.span, Some(base))?;
                    match normals.as_deref_mut() {
                        Some(v) => v.push(n),
                        None => {
                            return Err(self.error_at(
                                t.span,
                                "normal entries of an object pattern belong in a normal (`normal { object { OBJECT normal { } normal { } } }`)",
                            ))
                        }
                    }
                    count += 1;
                    continue;
                }
                TokenKind::Ident(n) if &**n == "pigment" => {
                    self.next()?;
                    self.parse_pigment_block(t.span)?
                }
                TokenKind::Ident(n) if matches!(self.lookup(n), Some(Value::Pigment(_))) => {
                    self.next()?;
                    match self.lookup(n) {
                        Some(Value::Pigment(p)) => (*p).clone(),
                        _ => unreachable!(),
                    }
                }
                TokenKind::Ident(n) if matches!(self.lookup(n), Some(Value::Texture(_))) => {
                    self.next()?;
                    let Some(v) = textures.as_deref_mut() else {
                        return Err(self.error_at(
                            t.span,
                            "texture entries of an object pattern belong in a texture",
                        ));
                    };
                    if let Some(Value::Texture(x)) = self.lookup(n) {
                        v.push((*x).clone());
                    }
                    count += 1;
                    continue;
                }
                _ => Pigment::Solid(self.parse_color()?),
            };
            list.push(entry);
            count += 1;
        }
        let _ = span;
        // POV-Ray's defaults for entries left out: the first two of its
        // hexagon's (blue, green), as its checker map is.
        let defaults = [
            Color::rgb(Vec3::new(0.0, 0.0, 1.0)),
            Color::rgb(Vec3::new(0.0, 1.0, 0.0)),
        ];
        while list.len() < 2 {
            list.push(Pigment::Solid(defaults[list.len()]));
        }
        Ok((luz_scene::ObjectPattern::new(object), list))
    }

    fn unget_keyword(&mut self, k: &str, span: Span) {
        self.unget(crate::lexer::Token {
            kind: TokenKind::Ident(k.into()),
            span,
        });
    }

    /// Pattern modifiers; returns false when `k` is not one.
    fn pattern_modifier(&mut self, pig: &mut Pigment, k: &str, span: Span) -> PResult<bool> {
        if k == "warp" {
            let w = self.parse_warp()?;
            if let Pigment::Pattern(pp) = pig {
                add_warp(Arc::make_mut(pp), w);
            }
            return Ok(true);
        }
        let pp = match pig {
            Pigment::Pattern(pp) => Some(Arc::make_mut(pp)),
            Pigment::Solid(_) => None,
        };
        match k {
            "color_map" | "colour_map" => {
                let m = self.parse_color_map(span)?;
                if let Some(pp) = pp {
                    if !pp.pattern.is_list() {
                        pp.blend = Blend::ColorMap(m);
                    }
                }
            }
            // A density_map's entries are densities (a colour, or a density's
            // body or identifier), as a pigment_map's are pigments.
            "pigment_map" | "density_map" => {
                let average = matches!(&pp, Some(p) if p.pattern == Pattern::Average);
                let m = self.parse_pigment_map(span, average)?;
                if let Some(pp) = pp {
                    if !pp.pattern.is_list() {
                        pp.blend = Blend::PigmentMap(m);
                    }
                }
            }
            "brick_size" | "mortar" => {
                let sp = self.peek_token()?.span;
                let v = self.parse_num()?;
                if let Some(PatternPigment {
                    pattern: Pattern::Brick { size, mortar },
                    ..
                }) = pp
                {
                    if k == "mortar" {
                        *mortar = v.c[0];
                    } else {
                        *size = v.to_vec3();
                    }
                } else {
                    self.warn_at(sp, format!("{k} outside a brick pattern is ignored"));
                }
            }
            "frequency" => {
                let v = self.parse_float()?;
                if let Some(pp) = pp {
                    // POV-Ray keeps frequency and phase in single precision.
                    pp.frequency = f64::from(v as f32);
                }
            }
            "phase" => {
                let v = self.parse_float()?;
                if let Some(pp) = pp {
                    pp.phase = f64::from(v as f32);
                }
            }
            "ramp_wave" | "triangle_wave" | "sine_wave" | "scallop_wave" | "cubic_wave" => {
                if let Some(pp) = pp {
                    pp.wave = match k {
                        "ramp_wave" => WaveForm::Ramp,
                        "triangle_wave" => WaveForm::Triangle,
                        "sine_wave" => WaveForm::Sine,
                        "scallop_wave" => WaveForm::Scallop,
                        _ => WaveForm::Cubic,
                    };
                }
            }
            "poly_wave" => {
                let e = if self.starts_float()? {
                    self.parse_float()?
                } else {
                    1.0
                };
                if let Some(pp) = pp {
                    pp.wave = WaveForm::Poly(e);
                }
            }
            "turbulence" => {
                let v = self.parse_vector()?;
                if let Some(pp) = pp {
                    pp.turbulence = v;
                }
            }
            "octaves" | "omega" | "lambda" | "noise_generator" | "agate_turb" => {
                let v = self.parse_float()?;
                if let Some(pp) = pp {
                    match k {
                        "octaves" => pp.octaves = v.trunc().clamp(1.0, 10.0) as u32,
                        "omega" => pp.omega = v,
                        "lambda" => pp.lambda = v,
                        "noise_generator" => pp.noise_generator = v.trunc().clamp(1.0, 3.0) as u8,
                        _ => {
                            if let Pattern::Agate(t) = &mut pp.pattern {
                                *t = v;
                            }
                        }
                    }
                }
            }
            "metric" | "offset" | "form" | "solid"
                if pp
                    .as_ref()
                    .is_some_and(|pp| matches!(pp.pattern, Pattern::Crackle(_))) =>
            {
                if let Some(Pattern::Crackle(c)) = pp.map(|pp| &mut pp.pattern) {
                    match k {
                        "form" => c.form = self.parse_vector()?,
                        "metric" => c.metric = self.parse_float()?,
                        "offset" => c.offset = self.parse_float()?,
                        _ => c.solid = true,
                    }
                }
            }
            "metric" | "coords" | "size"
                if pp
                    .as_ref()
                    .is_some_and(|pp| matches!(pp.pattern, Pattern::Facets { .. })) =>
            {
                // POV-Ray reads the metric as a vector and keeps its x.
                let v = if k == "metric" {
                    self.parse_vector()?.x
                } else {
                    self.parse_float()?
                };
                if let Some(Pattern::Facets {
                    size,
                    coords,
                    metric,
                }) = pp.map(|pp| &mut pp.pattern)
                {
                    match k {
                        "metric" => *metric = v,
                        "coords" => *coords = v,
                        _ => *size = v,
                    }
                }
            }
            "coords" | "size" => {
                return Err(self.error_at(span, format!("`{k}` goes only with facets")));
            }
            "control0" | "control1"
                if pp
                    .as_ref()
                    .is_some_and(|pp| matches!(pp.pattern, Pattern::Quilted(..))) =>
            {
                let v = self.parse_float()?;
                if let Some(Pattern::Quilted(c0, c1)) = pp.map(|pp| &mut pp.pattern) {
                    if k == "control0" {
                        *c0 = v;
                    } else {
                        *c1 = v;
                    }
                }
            }
            "exponent" | "interior" | "exterior"
                if pp
                    .as_ref()
                    .is_some_and(|pp| matches!(pp.pattern, Pattern::Fractal(_))) =>
            {
                if let Some(pp) = pp {
                    self.fractal_modifier(pp, k)?;
                }
            }
            "number_of_sides" | "number_of_tiles" | "pattern" | "form" | "interior"
            | "exterior"
                if pp
                    .as_ref()
                    .is_some_and(|pp| matches!(pp.pattern, Pattern::Pavement(_))) =>
            {
                let sp = self.peek_token()?.span;
                // POV-Ray keeps each in an unsigned char.
                let v = (self.parse_float()? as i64).rem_euclid(256) as u8;
                if let Some(Pattern::Pavement(pv)) = pp.map(|pp| &mut pp.pattern) {
                    match k {
                        "number_of_sides" => pv.sides = v,
                        "number_of_tiles" => pv.tiles = v,
                        "pattern" => pv.pattern = v,
                        "form" => pv.form = v,
                        "interior" => pv.interior = v,
                        _ => pv.exterior = v,
                    }
                    self.pavement_spans.insert(k.to_string(), sp);
                }
            }
            "control0" | "control1" | "metric" | "offset" | "form" | "orientation" | "dist_exp"
            | "exponent" | "interpolate" | "max_iteration" | "number_of_sides"
            | "number_of_tiles" | "pattern" | "falloff" | "strength" | "threshold"
            | "fractal_exponent" => {
                if self.starts_expression()? {
                    self.parse_expression()?;
                }
            }
            "uv_mapping" => {}
            "exterior" | "interior" => {
                return Err(self.error_at(
                    span,
                    format!("`{k}` is only for the mandel, julia, magnet and pavement patterns"),
                ));
            }
            "solid" | "once" | "use_color" | "use_colour" | "use_index" | "use_alpha"
            | "repeat" | "mirror" => {
                if self.starts_float()? {
                    self.parse_float()?;
                }
            }
            "quick_color" | "quick_colour" => {
                self.parse_color()?;
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// `warp { ... }` (keyword taken).
    fn parse_warp(&mut self) -> PResult<Warp> {
        self.expect("{", "after warp")?;
        let t = self.next()?;
        let TokenKind::Ident(k) = &t.kind else {
            return Err(self.error_at(
                t.span,
                format!("expected a warp type, found {}", describe(&t.kind)),
            ));
        };
        let mut orientation = Vec3::Z;
        let mut dist_exp = 0.0;
        let w = match &**k {
            "turbulence" => {
                let amount = self.parse_vector()?;
                let (mut octaves, mut omega, mut lambda) = (6u32, 0.5, 2.0);
                loop {
                    if self.eat_keyword("octaves")? {
                        octaves = self.parse_float()?.clamp(1.0, 10.0) as u32;
                    } else if self.eat_keyword("omega")? {
                        omega = self.parse_float()?;
                    } else if self.eat_keyword("lambda")? {
                        lambda = self.parse_float()?;
                    } else {
                        break;
                    }
                }
                Warp::Turbulence {
                    amount,
                    octaves,
                    omega,
                    lambda,
                }
            }
            "repeat" => {
                let sp = self.peek_token()?.span;
                let v = self.parse_vector()?;
                let axes: Vec<usize> = (0..3).filter(|&a| v[a] != 0.0).collect();
                if axes.len() != 1 {
                    return Err(self.error_at(
                        sp,
                        if axes.is_empty() {
                            "a repeat warp needs an axis: one non-zero component"
                        } else {
                            "a repeat warp repeats along one axis only"
                        },
                    ));
                }
                let (mut offset, mut flip) = (Vec3::ZERO, Vec3::splat(1.0));
                loop {
                    if self.eat_keyword("offset")? {
                        offset = self.parse_vector()?;
                    } else if self.eat_keyword("flip")? {
                        let f = self.parse_vector()?;
                        flip = f.map(|c| if c != 0.0 { -1.0 } else { 1.0 });
                    } else {
                        break;
                    }
                }
                Warp::Repeat {
                    axis: axes[0],
                    width: v[axes[0]],
                    offset,
                    flip,
                }
            }
            "black_hole" => {
                let mut center = self.parse_vector()?;
                self.comma()?;
                let radius = self.parse_float()?;
                let (mut strength, mut falloff, mut inverse, mut kind) = (1.0, 2.0, false, 0);
                let (mut repeat, mut uncertainty): (Option<Vec3>, Option<Vec3>) = (None, None);
                loop {
                    let sp = self.peek_token()?.span;
                    if self.eat_keyword("strength")? {
                        strength = self.parse_float()?;
                    } else if self.eat_keyword("falloff")? {
                        falloff = self.parse_float()?;
                    } else if self.eat_keyword("inverse")? {
                        inverse = true;
                    } else if self.eat_keyword("type")? {
                        kind = self.parse_float()? as i32;
                    } else if self.eat_keyword("repeat")? {
                        repeat = Some(self.parse_vector()?);
                    } else if self.eat_keyword("turbulence")? {
                        uncertainty = Some(self.parse_vector()?);
                    } else {
                        break;
                    }
                    // POV-Ray keeps a repeated hole inside its cell: the centre
                    // at least a radius from the cell's corner, the cell at
                    // least the centre plus the radius and the uncertainty.
                    if let Some(r) = &mut repeat {
                        let u = uncertainty.unwrap_or(Vec3::ZERO);
                        for a in 0..3 {
                            if r[a] > 0.0 {
                                if center[a] < radius {
                                    center[a] = radius;
                                }
                                if r[a] < center[a] + radius + u[a] {
                                    r[a] = center[a] + radius + u[a];
                                    self.warn_scene(
                                        sp,
                                        format!(
                                            "black hole repeat vector {} too small; increased to {}",
                                            ["x", "y", "z"][a],
                                            r[a]
                                        ),
                                    );
                                }
                            }
                        }
                    }
                }
                if uncertainty.is_some() && repeat.is_none() {
                    // POV-Ray moves the centre at random per repeated cell only.
                    uncertainty = None;
                }
                Warp::BlackHole {
                    center,
                    radius,
                    strength,
                    falloff,
                    inverse,
                    kind,
                    repeat,
                    uncertainty,
                }
            }
            "cylindrical" | "spherical" | "toroidal" => {
                let mut major_radius = 1.0;
                loop {
                    if self.eat_keyword("orientation")? {
                        orientation = self.parse_vector()?.normalize();
                    } else if self.eat_keyword("dist_exp")? {
                        dist_exp = self.parse_float()?;
                    } else if &**k == "toroidal" && self.eat_keyword("major_radius")? {
                        major_radius = self.parse_float()?;
                    } else {
                        break;
                    }
                }
                match &**k {
                    "cylindrical" => Warp::Cylindrical {
                        orientation,
                        dist_exp,
                    },
                    "spherical" => Warp::Spherical {
                        orientation,
                        dist_exp,
                    },
                    _ => Warp::Toroidal {
                        orientation,
                        dist_exp,
                        major_radius,
                    },
                }
            }
            "planar" => {
                let mut offset = 0.0;
                if self.starts_expression()? {
                    orientation = self.parse_vector()?.normalize();
                    self.comma()?;
                    offset = self.parse_float()?;
                }
                Warp::Planar {
                    orientation,
                    offset,
                }
            }
            "cubic" => Warp::Cubic,
            _ => {
                return Err(self.error_at(
                    t.span,
                    format!("`{k}` is not a warp: turbulence, repeat, black_hole, cylindrical, spherical, toroidal, planar or cubic"),
                ))
            }
        };
        self.expect("}", "to close the warp")?;
        Ok(w)
    }

    /// `color_map { ... }` (keyword taken).
    pub(crate) fn parse_color_map(&mut self, span: Span) -> PResult<Vec<(f64, Color)>> {
        self.expect("{", "after color_map")?;
        let mut out: Vec<(f64, Color)> = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Punct("[") => {
                    let a = self.parse_float()?;
                    let comma = self.eat(",")?;
                    let _ = comma;
                    if self.starts_float()? {
                        // Old form: [a, b color c1 color c2].
                        let b = self.parse_float()?;
                        let c1 = self.parse_color()?;
                        let c2 = self.parse_color()?;
                        out.push((a, c1));
                        out.push((b, c2));
                    } else {
                        let c = self.parse_color()?;
                        out.push((a, c));
                    }
                    self.expect("]", "to close a colour map entry")?;
                }
                TokenKind::Ident(k) => match self.lookup(k) {
                    Some(Value::ColorMap(m)) => out = (*m).clone(),
                    _ => return Err(self.unknown_in(t.span, k, "color_map")),
                },
                _ => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected `[` or `}}` in a colour map, found {}",
                            describe(&t.kind)
                        ),
                    ))
                }
            }
        }
        if out.len() > 256 {
            self.warn_at(span, "colour map has more than 256 entries");
        }
        Ok(out)
    }

    /// A map entry's value after its `[` and the comma after it: for an
    /// `average`, a weight that may be left out (1) where the entry does not
    /// start with a number, as POV-Ray allows.
    fn map_entry_value(&mut self, average: bool) -> PResult<f64> {
        let v = if average && !self.starts_float()? {
            1.0
        } else {
            self.parse_float()?
        };
        self.eat(",")?;
        Ok(v)
    }

    /// `pigment_map { ... }` (keyword taken); an `average` pattern's entries may
    /// leave out their weight (1).
    fn parse_pigment_map(&mut self, _span: Span, average: bool) -> PResult<Vec<(f64, Pigment)>> {
        self.expect("{", "after pigment_map")?;
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Punct("[") => {
                    let a = self.map_entry_value(average)?;
                    // An entry holds a `pigment { }` or a pigment's body (POV-Ray's
                    // `[value PIGMENT_BODY]`).
                    let p = if self.eat_keyword("pigment")? {
                        let p = self.parse_pigment_block(t.span)?;
                        self.expect("]", "to close a pigment map entry")?;
                        p
                    } else {
                        self.parse_pigment_body(t.span, "]")?
                    };
                    out.push((a, p));
                }
                TokenKind::Ident(k) => match self.lookup(k) {
                    Some(Value::PigmentMap(m)) => out = (*m).clone(),
                    _ => return Err(self.unknown_in(t.span, k, "pigment_map")),
                },
                _ => return Err(self.error_at(t.span, "expected `[` or `}` in a pigment map")),
            }
        }
        Ok(out)
    }

    /// `finish { ... }` (keyword taken), starting from `base`.
    pub(crate) fn parse_finish_block(&mut self, base: Finish, span: Span) -> PResult<Finish> {
        self.expect("{", "after finish")?;
        let mut f = base;
        let _ = span;
        let mut first = true;
        while let Some((t, k)) = self.next_block_word("expected a finish item or `}`")? {
            let k = &k;
            if first {
                first = false;
                if let Some(Value::Finish(x)) = self.lookup_at(k)? {
                    f = *x;
                    continue;
                }
            }
            match &**k {
                "ambient" => f.ambient = self.parse_color()?.rgb,
                "emission" => f.emission = self.parse_color()?.rgb,
                "diffuse" => {
                    self.eat_keyword("albedo")?;
                    f.diffuse = self.parse_float()?;
                    if self.eat(",")? {
                        self.parse_float()?; // back-side diffuse
                    }
                }
                "brilliance" => f.brilliance = self.parse_float()?,
                "phong" => {
                    self.eat_keyword("albedo")?;
                    f.phong = self.parse_float()?;
                }
                "phong_size" => f.phong_size = self.parse_float()?,
                "specular" => {
                    self.eat_keyword("albedo")?;
                    f.specular = self.parse_float()?;
                }
                "roughness" => {
                    let sp = self.peek_token()?.span;
                    let r = self.parse_float()?;
                    if r <= 0.0 {
                        return Err(self.error_at(sp, "roughness must be greater than 0"));
                    }
                    f.roughness = r;
                }
                "metallic" => {
                    f.metallic = if self.starts_float()? {
                        self.parse_float()?
                    } else {
                        1.0
                    }
                }
                "crand" => f.crand = self.parse_float()?,
                "conserve_energy" => f.conserve_energy = self.parse_optional_bool()?,
                "reflection" => self.parse_reflection(&mut f)?,
                "reflection_exponent" => f.reflection.exponent = self.parse_float()?,
                "irid" | "subsurface" => self.skip_braced(k)?,
                "refraction" | "ior" | "caustics" | "fade_distance" | "fade_power" => {
                    self.parse_float()?;
                    self.warn_once(
                        t.span,
                        format!("`{k}` in a finish is obsolete: put it in interior {{ }}"),
                    );
                }
                _ => return Err(self.unknown_in(t.span, k, "finish")),
            }
        }
        Ok(f)
    }

    fn parse_reflection(&mut self, f: &mut Finish) -> PResult<()> {
        if !self.peek_is("{")? {
            let c = self.parse_color()?.rgb;
            f.reflection = Reflection {
                min: c,
                max: c,
                ..f.reflection
            };
            return Ok(());
        }
        self.next()?;
        let mut r = Reflection::default();
        let mut n = 0;
        loop {
            let t = self.peek_token()?.clone();
            match &t.kind {
                TokenKind::Punct("}") => {
                    self.next()?;
                    break;
                }
                TokenKind::Punct(",") => {
                    self.next()?;
                }
                TokenKind::Ident(k)
                    if matches!(&**k, "fresnel" | "falloff" | "exponent" | "metallic") =>
                {
                    self.next()?;
                    match &**k {
                        "fresnel" => r.fresnel = self.parse_optional_bool()?,
                        "falloff" => r.falloff = self.parse_float()?,
                        "exponent" => r.exponent = self.parse_float()?,
                        _ => {
                            r.metallic = if self.starts_float()? {
                                self.parse_float()?
                            } else {
                                1.0
                            }
                        }
                    }
                }
                _ => {
                    let c = self.parse_color()?.rgb;
                    if n == 0 {
                        r.min = c;
                        r.max = c;
                    } else {
                        r.max = c;
                    }
                    n += 1;
                }
            }
        }
        f.reflection = r;
        Ok(())
    }

    /// `media { ... }` (keyword taken), as POV-Ray 3.7 reads it.
    pub(crate) fn parse_media(&mut self) -> PResult<luz_scene::Media> {
        self.expect("{", "after media")?;
        let mut m = luz_scene::Media::default();
        let mut first = true;
        while let Some((t, k)) = self.next_block_word("expected a media item or `}`")? {
            let sp = t.span;
            if first {
                first = false;
                if let Some(Value::Media(x)) = self.lookup_at(&k)? {
                    m = (*x).clone();
                    continue;
                }
            }
            if let Some(tf) = self.try_parse_transform(&k, sp)? {
                m.transform = m.transform.then(&tf);
                continue;
            }
            match &*k {
                "absorption" => m.absorption = self.parse_color()?.rgb,
                "emission" => m.emission = self.parse_color()?.rgb,
                "scattering" => {
                    self.expect("{", "after scattering")?;
                    let ty = self.parse_float()?;
                    if !(1.0..=5.0).contains(&ty.round()) {
                        return Err(self.error_at(sp, "scattering type must be 1 to 5"));
                    }
                    m.scattering_type = ty.round() as u32;
                    self.eat(",")?;
                    m.scattering = self.parse_color()?.rgb;
                    while let Some((t2, k2)) =
                        self.next_block_word("expected eccentricity, extinction or `}`")?
                    {
                        match &*k2 {
                            "eccentricity" => m.eccentricity = self.parse_float()?,
                            "extinction" => m.extinction = self.parse_float()?,
                            _ => return Err(self.unknown_in(t2.span, &k2, "scattering")),
                        }
                    }
                }
                "density" => {
                    let d = self.parse_pigment_block(sp)?;
                    m.density.push(d);
                }
                "method" => {
                    let v = self.parse_float()?.round();
                    if !(1.0..=3.0).contains(&v) {
                        return Err(self.error_at(sp, "media method must be 1, 2 or 3"));
                    }
                    m.method = v as u32;
                }
                "intervals" => {
                    let v = self.parse_float()?;
                    if v < 1.0 {
                        return Err(self.error_at(sp, "media intervals must be at least 1"));
                    }
                    m.intervals = v.min(1e4) as u32;
                }
                "samples" => {
                    let a = self.parse_float()?;
                    if a < 1.0 {
                        return Err(self.error_at(sp, "media samples must be at least 1"));
                    }
                    m.samples_min = a.min(1e5) as u32;
                    m.samples_max = m.samples_min;
                    if self.eat(",")? {
                        let b = self.parse_float()?;
                        m.samples_max = b.clamp(a, 1e5) as u32;
                    }
                }
                "confidence" => m.confidence = self.parse_float()?,
                "variance" => m.variance = self.parse_float()?,
                "ratio" => m.ratio = self.parse_float()?,
                "jitter" => m.jitter = self.parse_float()?,
                "aa_level" => m.aa_level = self.parse_float()?.clamp(0.0, 16.0) as u32,
                "aa_threshold" => m.aa_threshold = self.parse_float()?,
                _ => return Err(self.unknown_in(sp, &k, "media")),
            }
        }
        Ok(m)
    }

    /// `interior { ... }` (keyword taken).
    pub(crate) fn parse_interior(&mut self, span: Span) -> PResult<Interior> {
        self.expect("{", "after interior")?;
        let mut i = Interior::default();
        let mut first = true;
        while let Some((t, k)) = self.next_block_word("expected an interior item or `}`")? {
            let k = &k;
            if first {
                first = false;
                if let Some(Value::Interior(x)) = self.lookup_at(k)? {
                    i = (*x).clone();
                    continue;
                }
            }
            match &**k {
                "ior" => i.ior = self.parse_float()?,
                "fade_distance" => i.fade_distance = self.parse_float()?,
                "fade_power" => i.fade_power = self.parse_float()?,
                "fade_color" | "fade_colour" => i.fade_color = self.parse_color()?.rgb,
                "dispersion" => i.dispersion = self.parse_float()?,
                "dispersion_samples" => {
                    self.parse_float()?;
                }
                "caustics" => i.caustics = self.parse_float()?,
                "media" => {
                    let m = self.parse_media()?;
                    std::sync::Arc::make_mut(&mut i.media).push(m);
                }
                _ => return Err(self.unknown_in(t.span, k, "interior")),
            }
        }
        let _ = span;
        Ok(i)
    }
}

/// POV-Ray 3.7's colour map for a pattern (keyword `k`) given none: its own
/// for bozo, wood, radial, agate and marble, a black-to-white ramp for the
/// others (spotted and bumps too, though they share bozo's noise).
pub(crate) fn default_color_map(k: &str, p: &luz_scene::Pattern) -> Vec<(f64, Color)> {
    use luz_scene::Pattern as P;
    let c = |v: f64, r: f64, g: f64, b: f64| (v, Color::rgb(Vec3::new(r, g, b)));
    match p {
        P::Bozo if k == "bozo" => vec![
            c(0.4, 1.0, 1.0, 1.0),
            c(0.4, 0.0, 1.0, 0.0),
            c(0.6, 0.0, 1.0, 0.0),
            c(0.6, 0.0, 0.0, 1.0),
            c(0.8, 0.0, 0.0, 1.0),
            c(0.8, 1.0, 0.0, 0.0),
        ],
        P::Wood => vec![c(0.6, 0.666, 0.312, 0.2), c(0.6, 0.4, 0.1333, 0.066)],
        P::Fractal(f) if f.kind == luz_scene::FractalKind::Mandel && f.exponent == 2 => vec![
            c(0.001, 0.0, 0.0, 0.0),
            c(0.001, 0.0, 1.0, 1.0),
            c(0.012, 1.0, 1.0, 0.0),
            c(0.015, 1.0, 0.0, 1.0),
            c(0.1, 0.0, 1.0, 1.0),
        ],
        P::Radial => vec![
            c(0.0, 0.0, 1.0, 1.0),
            c(0.333, 1.0, 1.0, 0.0),
            c(0.666, 1.0, 0.0, 1.0),
            c(1.0, 0.0, 1.0, 1.0),
        ],
        P::Agate(_) => vec![
            c(0.0, 1.0, 1.0, 1.0),
            c(0.5, 0.95, 0.75, 0.5),
            c(0.5, 0.9, 0.7, 0.5),
            c(0.6, 0.9, 0.7, 0.4),
            c(0.6, 1.0, 0.7, 0.4),
            c(1.0, 0.6, 0.3, 0.0),
        ],
        P::Marble => vec![
            c(0.0, 0.9, 0.8, 0.8),
            c(0.9, 0.9, 0.08, 0.08),
            c(0.9, 0.0, 0.0, 0.0),
        ],
        _ => vec![c(0.0, 0.0, 0.0, 0.0), c(1.0, 1.0, 1.0, 1.0)],
    }
}
