//! The top level of a scene file: `camera`, `light_source`, objects,
//! `background`, `global_settings`, atmospheric items (parsed, not rendered
//! yet), and the builder that turns them into a [`luz_scene::Scene`].

use std::rc::Rc;
use std::sync::Arc;

use luz_math::{Transform, Vec3};
use luz_scene::{Camera, CameraMesh, FaceDistribution, MeshCamera, Normal, Projection, Scene};

use crate::lexer::TokenKind;
use crate::objects::{is_object_keyword, PovObject};
use crate::parser::{describe, PResult, Parser};
use crate::source::Span;
use crate::value::Value;

/// A camera being parsed, in POV-Ray's terms.
#[derive(Clone, Debug)]
pub struct CameraBuilder {
    /// Projection.
    pub projection: Projection,
    /// `location`.
    pub location: Vec3,
    /// `direction`.
    pub direction: Vec3,
    /// `up`.
    pub up: Vec3,
    /// `right`.
    pub right: Vec3,
    /// `sky`.
    pub sky: Vec3,
    /// `aperture` (0: no focal blur).
    pub aperture: f64,
    /// `blur_samples [MIN,] MAX`.
    pub blur_samples: (u32, u32),
    /// `focal_point`.
    pub focal_point: Vec3,
    /// `confidence`.
    pub confidence: f64,
    /// `variance`.
    pub variance: f64,
    /// `shutter OPEN, CLOSE`.
    pub shutter: Option<(f64, f64)>,
    /// `shutter_samples N`.
    pub shutter_samples: u32,
    /// `mesh_camera { }`.
    pub mesh: Option<Arc<MeshCamera>>,
    /// `normal { }`.
    pub normal: Option<Arc<Normal>>,
}

impl Default for CameraBuilder {
    fn default() -> Self {
        CameraBuilder {
            projection: Projection::Perspective,
            location: Vec3::ZERO,
            direction: Vec3::Z,
            up: Vec3::Y,
            right: Vec3::new(1.33, 0.0, 0.0),
            sky: Vec3::Y,
            aperture: 0.0,
            blur_samples: (0, 0),
            focal_point: Vec3::ZERO,
            confidence: 0.9,
            variance: 1.0 / 128.0,
            shutter: None,
            shutter_samples: 16,
            mesh: None,
            normal: None,
        }
    }
}

impl CameraBuilder {
    /// The resolved camera.
    pub fn build(&self) -> Camera {
        Camera {
            projection: self.projection,
            location: self.location,
            direction: self.direction,
            right: self.right,
            up: self.up,
            focal_blur: (self.aperture != 0.0 && self.blur_samples.1 > 0).then(|| {
                luz_scene::FocalBlur {
                    aperture: self.aperture,
                    min_samples: self.blur_samples.0.min(self.blur_samples.1),
                    max_samples: self.blur_samples.1,
                    focal_distance: (self.focal_point - self.location).length(),
                    confidence: self.confidence,
                    variance: self.variance,
                }
            }),
            shutter: self.shutter,
            shutter_samples: self.shutter_samples,
            mesh: self.mesh.clone(),
            normal: self.normal.clone(),
        }
    }
    /// Aim at `at`; `Ok(false)` when the view runs along the sky vector (the old
    /// right vector is kept, as POV-Ray keeps it).
    fn look_at(&mut self, at: Vec3) -> Result<bool, &'static str> {
        let dl = self.direction.length();
        let ul = self.up.length();
        let rl = self.right.length();
        let handed = self.up.cross(self.direction).dot(self.right);
        let d = (at - self.location).normalize();
        if d.length() == 0.0 {
            return Err("look_at is the camera's location");
        }
        let r = self.sky.cross(d);
        // Straight along the sky vector: POV-Ray keeps the old right vector.
        let along_sky = r.length() < 1e-12;
        let r = if along_sky {
            self.right.normalize()
        } else {
            r.normalize()
        };
        let u = d.cross(r);
        self.direction = d * dl;
        self.right = r * if handed > 0.0 { rl } else { -rl };
        self.up = u * ul;
        Ok(!along_sky)
    }
    fn transform(&mut self, t: &Transform) {
        self.location = t.point(self.location);
        self.direction = t.vector(self.direction);
        self.up = t.vector(self.up);
        self.right = t.vector(self.right);
        self.sky = t.vector(self.sky);
    }
}

/// A whole parse: the scene and everything said about it.
pub struct ParsedScene {
    /// The scene, when parsing succeeded.
    pub scene: Option<Scene>,
    /// Errors (at most one, the one that stopped parsing), warnings, `#debug` notes.
    pub diagnostics: Vec<crate::source::Diagnostic>,
    /// The files read, to render the diagnostics.
    pub sources: crate::source::SourceMap,
}

impl ParsedScene {
    /// True when parsing stopped at an error.
    pub fn has_error(&self) -> bool {
        self.diagnostics
            .iter()
            .any(|d| d.severity == crate::source::Severity::Error)
    }
}

/// Most rays a radiosity sample takes (POV-Ray's sample scenes use at most 1000).
const MAX_RADIOSITY_COUNT: u32 = 10_000;

impl Parser {
    /// Parse the whole file into a scene.
    pub(crate) fn parse_scene(&mut self) -> PResult<Scene> {
        let mut scene = Scene::default();
        let mut camera: Option<CameraBuilder> = None;
        loop {
            let t = self.next()?;
            let k = match &t.kind {
                TokenKind::Eof => break,
                TokenKind::Ident(k) => k.clone(),
                TokenKind::Punct(";") => continue,
                _ => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected a scene item (object, camera, light_source, ...), found {}",
                            describe(&t.kind)
                        ),
                    ))
                }
            };
            match &*k {
                "camera" => camera = Some(self.parse_camera(t.span)?),
                "background" => {
                    self.expect("{", "after background")?;
                    scene.background = self.parse_color()?;
                    self.expect("}", "to close background")?;
                }
                "global_settings" => self.parse_global_settings(&mut scene)?,
                // `default { }` without the `#`: old POV-Ray syntax.
                "default" => self.parse_default()?,
                "sky_sphere" => scene.sky = Some(self.parse_sky_sphere(t.span)?),
                "fog" => {
                    if let Some(f) = self.parse_fog(t.span)? {
                        scene.fogs.push(f);
                    }
                }
                "media" => {
                    let m = self.parse_media()?;
                    scene.media.push(m);
                }
                "rainbow" => {
                    let r = self.parse_rainbow(t.span)?;
                    scene.rainbows.push(r);
                }
                "atmosphere" => {
                    self.skip_braced(&k)?;
                    self.warn_once(t.span, format!("`{k}` is parsed but not rendered yet"));
                }
                _ => {
                    let is_obj = is_object_keyword(&k)
                        || matches!(self.lookup_through(&k), Some(Value::Object(_)));
                    if !is_obj {
                        if let Some(v) = self.lookup(&k) {
                            if let Value::Camera(c) = v {
                                camera = Some((*c).clone());
                                continue;
                            }
                            return Err(self.error_at(
                                t.span,
                                format!(
                                    "a {} identifier `{k}` cannot stand alone in a scene",
                                    v.kind()
                                ),
                            ));
                        }
                        return Err(self.unknown_in(t.span, &k, "the scene"));
                    }
                    self.unget(t.clone());
                    let o = self.parse_object()?;
                    self.add_object(&mut scene, o);
                }
            }
        }
        if scene.objects.is_empty() && scene.lights.is_empty() {
            self.diagnostics.push(crate::source::Diagnostic {
                severity: crate::source::Severity::Warning,
                message: "No objects in scene.".into(),
                span: None,
                chain: Vec::new(),
                about_scene: true,
            });
        }
        scene.camera = camera.unwrap_or_default().build();
        scene.settings.language_version = self.version;
        scene.settings.version_given = self.version_given;
        // Patterns that name no noise generator take the scene's, wherever
        // `global_settings` stands (POV-Ray resolves it at render time).
        let generator = self
            .noise_generator
            .unwrap_or(if self.version < 3.5 { 1 } else { 2 });
        crate::textures::resolve_noise_generator(&mut scene, generator);
        for f in &mut scene.fogs {
            if let Some(t) = &mut f.turbulence {
                t.generator = generator;
            }
        }
        Ok(scene)
    }

    fn add_object(&mut self, scene: &mut Scene, o: PovObject) {
        scene.lights.extend(o.lights);
        if !matches!(o.object.shape, luz_scene::Shape::Empty) {
            let mut object = o.object;
            // Parts without a texture of their own get the `#default` texture in
            // force now, as POV-Ray adds it once the object is whole: in world
            // space, not moved by the object's transforms.
            if object.texture.is_none() {
                let mut t = self.default_texture();
                let rest = object.rest_transform();
                if !rest.is_identity() {
                    crate::textures::transform_texture(&mut t, &rest.inverted());
                }
                object.texture = Some(std::sync::Arc::new(t));
            }
            scene.objects.push(object);
        }
    }

    /// `fog { ... }` (keyword taken); `None` for the fog types luz does not render yet.
    /// `rainbow { ... }` (keyword taken), as POV-Ray 3.7's Parse_Rainbow
    /// reads and checks it.
    fn parse_rainbow(&mut self, span: Span) -> PResult<luz_scene::Rainbow> {
        use luz_math::Vec3;
        self.expect("{", "after rainbow")?;
        let (mut angle, mut width, mut distance, mut jitter) = (0.0, 0.0, 1e7, 0.0);
        let (mut direction, mut up) = (Vec3::ZERO, Vec3::Y);
        let (mut arc, mut falloff) = (None, None);
        let mut color_map = Vec::new();
        let mut last = span;
        while let Some((t, k)) = self.next_block_word("expected a rainbow item or `}`")? {
            last = t.span;
            let degrees = |p: &mut Self, what: &str| -> PResult<f64> {
                let at = p.peek_token()?.span;
                let v = p.parse_float()?;
                if !(0.0..=360.0).contains(&v) {
                    return Err(p.error_at(
                        at,
                        format!("the rainbow's {what} must be from 0 to 360 degrees"),
                    ));
                }
                Ok(v * std::f64::consts::PI / 360.0)
            };
            match &*k {
                "angle" => angle = self.parse_float()?,
                "width" => width = self.parse_float()?,
                "distance" => distance = self.parse_float()?,
                "jitter" => jitter = self.parse_float()?,
                "direction" => direction = self.parse_vector()?,
                "up" => up = self.parse_vector()?,
                "arc_angle" => arc = Some(degrees(self, "arc_angle")?),
                "falloff_angle" => falloff = Some(degrees(self, "falloff_angle")?),
                "color_map" | "colour_map" => color_map = self.parse_color_map(t.span)?,
                _ => return Err(self.unknown_in(t.span, &k, "rainbow")),
            }
        }
        // POV-Ray's defaults, 180 for both angles, stay unconverted.
        let arc_angle = arc.unwrap_or(180.0);
        let falloff_angle = falloff.or(arc).unwrap_or(180.0);
        if arc_angle < falloff_angle {
            return Err(self.error_at(
                last,
                "the rainbow's arc_angle is smaller than its falloff_angle",
            ));
        }
        if direction.length_squared() < 1e-10 {
            return Err(self.error_at(span, "the rainbow's direction vector is zero"));
        }
        if up.length_squared() < 1e-10 {
            return Err(self.error_at(span, "the rainbow's up vector is zero"));
        }
        let antisolar = direction.normalize();
        let up = up.normalize();
        if (1.0 - up.dot(antisolar).abs()).abs() < 1e-10 {
            return Err(self.error_at(span, "the rainbow's up and direction vectors are colinear"));
        }
        let right = up.cross(antisolar).normalize();
        let up = antisolar.cross(right).normalize();
        let rad = std::f64::consts::PI / 180.0;
        Ok(luz_scene::Rainbow {
            angle: (angle - 0.5 * width) * rad,
            width: width * rad,
            distance,
            jitter,
            antisolar,
            up,
            right,
            arc_angle,
            falloff_angle,
            color_map,
        })
    }

    fn parse_fog(&mut self, span: Span) -> PResult<Option<luz_scene::Fog>> {
        self.expect("{", "after fog")?;
        let mut fog = luz_scene::Fog {
            distance: 0.0,
            color: luz_scene::Color::BLACK,
            ground: None,
            turbulence: None,
        };
        let mut turb = luz_scene::FogTurbulence {
            vector: luz_math::Vec3::ZERO,
            octaves: 6,
            omega: 0.5,
            lambda: 2.0,
            depth: 0.5,
            generator: 2,
        };
        let mut fog_type = 1.0;
        let (mut offset, mut alt, mut up) = (0.0, 0.0, luz_math::Vec3::Y);
        let mut turbulent = false;
        while let Some((t, k)) = self.next_block_word("expected a fog item or `}`")? {
            let k = &k;
            if let Some(tf) = self.try_parse_transform(k, t.span)? {
                // POV-Ray turns the fog's up vector with the fog.
                up = tf.vector(up);
                continue;
            }
            match &**k {
                "distance" => fog.distance = self.parse_float()?,
                "fog_type" => fog_type = self.parse_float()?,
                "color" | "colour" | "rgb" | "rgbf" | "rgbt" | "rgbft" | "srgb" => {
                    self.unget(t.clone());
                    fog.color = self.parse_color()?;
                }
                "fog_offset" => offset = self.parse_float()?,
                "fog_alt" => alt = self.parse_float()?,
                "omega" => turb.omega = self.parse_float()?,
                "lambda" => turb.lambda = self.parse_float()?,
                "octaves" => turb.octaves = self.parse_float()?.clamp(1.0, 10.0) as u32,
                "turb_depth" => turb.depth = self.parse_float()?,
                "turbulence" => {
                    turb.vector = self.parse_vector()?;
                    turbulent = true;
                }
                "up" => up = self.parse_vector()?,
                // A bare colour identifier: `fog { distance 10 Wheat }`.
                _ if matches!(self.lookup(k), Some(Value::Num(_))) => {
                    self.unget(t.clone());
                    fog.color = self.parse_color()?;
                }
                _ => return Err(self.unknown_in(t.span, k, "fog")),
            }
        }
        if turbulent {
            fog.turbulence = Some(turb);
        }
        // POV-Ray: type 2 is ground fog, any other a constant fog.
        if fog_type == 2.0 {
            if alt.is_nan() || alt <= 0.0 {
                return Err(self.error_at(
                    span,
                    "a ground fog (fog_type 2) needs a fog_alt greater than 0",
                ));
            }
            if !up.is_finite() || up.length() <= 0.0 {
                return Err(self.error_at(span, "a fog's up vector must not be zero"));
            }
            fog.ground = Some(luz_scene::GroundFog {
                offset,
                alt,
                up: up.normalize(),
            });
        }
        if fog.distance <= 0.0 {
            return Err(self.error_at(span, "a fog needs a distance greater than 0"));
        }
        Ok(Some(fog))
    }

    /// `sky_sphere { [SKY_IDENTIFIER] pigment {..}... transforms }` (keyword taken).
    fn parse_sky_sphere(&mut self, span: Span) -> PResult<luz_scene::SkySphere> {
        self.expect("{", "after sky_sphere")?;
        let mut sky = luz_scene::SkySphere::default();
        while let Some((t, k)) =
            self.next_block_word("expected pigment, a transform or `}` in sky_sphere")?
        {
            let k = &k;
            if let Some(tr) = self.try_parse_transform(k, t.span)? {
                sky.transform = sky.transform.then(&tr);
                continue;
            }
            match &**k {
                "pigment" => {
                    let mut p = self.parse_pigment_block(t.span)?;
                    // Pigments given after transforms are not moved by them.
                    crate::textures::transform_pigment(&mut p, &sky.transform.inverted());
                    sky.pigments.push(p);
                }
                "emission" => {
                    self.parse_color()?;
                }
                _ => match self.lookup_at(k)? {
                    Some(Value::SkySphere(s)) => sky = (*s).clone(),
                    _ => return Err(self.unknown_in(t.span, k, "sky_sphere")),
                },
            }
        }
        let _ = span;
        Ok(sky)
    }

    /// `radiosity { ... }` in `global_settings`, as POV-Ray 3.7 reads it (a
    /// count above [`MAX_RADIOSITY_COUNT`] is clamped with a warning).
    fn parse_radiosity_settings(&mut self) -> PResult<luz_scene::PovRadiosity> {
        self.expect("{", "after radiosity")?;
        let mut r = luz_scene::PovRadiosity::default();
        while let Some((t, k)) = self.next_block_word("expected a radiosity setting or `}`")? {
            let sp = t.span;
            match &*k {
                "pretrace_start" => r.pretrace_start = self.parse_float()?,
                "pretrace_end" => r.pretrace_end = self.parse_float()?,
                "count" => {
                    let n = self.parse_float()?;
                    if n < 1.0 {
                        return Err(self.error_at(sp, "radiosity count must be at least 1"));
                    }
                    if n > f64::from(MAX_RADIOSITY_COUNT) {
                        self.warn_scene(
                            sp,
                            format!("radiosity count {n}: more than {MAX_RADIOSITY_COUNT} rays a sample would run for ever; taken as {MAX_RADIOSITY_COUNT}"),
                        );
                    }
                    r.count = n.min(f64::from(MAX_RADIOSITY_COUNT)) as u32;
                    r.pool = r.pool.max(r.count);
                    if self.eat(",")? {
                        let m = self.parse_float()?;
                        if m < n {
                            return Err(self.error_at(
                                sp,
                                "radiosity count: the second value (the direction pool) must be at least the first",
                            ));
                        }
                        r.pool = m.min(1e6) as u32;
                    }
                }
                "nearest_count" => {
                    let n = self.parse_float()?;
                    if !(1.0..=20.0).contains(&n) {
                        return Err(self.error_at(sp, "radiosity nearest_count must be 1 to 20"));
                    }
                    r.nearest_count = n as u32;
                    if self.eat(",")? {
                        let m = self.parse_float()?;
                        if m >= n || m < 0.0 {
                            return Err(self.error_at(
                                sp,
                                "radiosity nearest_count: the second value must be below the first",
                            ));
                        }
                        r.nearest_count_pretrace = m as u32;
                    }
                }
                "error_bound" => r.error_bound = self.parse_float()?,
                "low_error_factor" => r.low_error_factor = self.parse_float()?,
                "recursion_limit" => {
                    let n = self.parse_float()?;
                    if !(1.0..=20.0).contains(&n) {
                        return Err(self.error_at(sp, "radiosity recursion_limit must be 1 to 20"));
                    }
                    r.recursion_limit = n as u32;
                }
                "minimum_reuse" => r.minimum_reuse = Some(self.parse_float()?),
                "maximum_reuse" => r.maximum_reuse = Some(self.parse_float()?),
                "gray_threshold" => r.gray_threshold = self.parse_float()?.clamp(0.0, 1.0),
                "brightness" => r.brightness = self.parse_float()?,
                "adc_bailout" => r.adc_bailout = self.parse_float()?,
                "always_sample" => r.always_sample = self.parse_optional_bool()?,
                "normal" => r.normal = self.parse_optional_bool()?,
                "media" => r.media = self.parse_optional_bool()?,
                "subsurface" => r.subsurface = self.parse_optional_bool()?,
                "max_sample" => {
                    let m = self.parse_float()?;
                    r.max_sample = (m > 0.0).then_some(m);
                }
                // POV-Ray 3.6's cache files (3.7 takes them on the command line).
                "save_file" => r.save_file = Some(self.parse_string()?.to_string()),
                "load_file" => r.load_file = Some(self.parse_string()?.to_string()),
                // POV-Ray 3.5/3.6 settings that 3.7 still reads and ignores.
                "distance_maximum" | "max_sample_count" => {
                    self.parse_float()?;
                }
                _ => return Err(self.unknown_in(sp, &k, "radiosity")),
            }
        }
        if !(r.pretrace_start > 0.0
            && r.pretrace_start <= 1.0
            && r.pretrace_end > 0.0
            && r.pretrace_end <= r.pretrace_start)
        {
            let sp = self.last_span;
            return Err(self.error_at(
                sp,
                "radiosity: pretrace_start and pretrace_end must lie in (0, 1] with pretrace_end at most pretrace_start",
            ));
        }
        if let (Some(a), Some(b)) = (r.minimum_reuse, r.maximum_reuse) {
            if a >= b {
                let sp = self.last_span;
                return Err(
                    self.error_at(sp, "radiosity: minimum_reuse must be below maximum_reuse")
                );
            }
        }
        Ok(r)
    }

    /// `photons { ... }` in `global_settings`, as POV-Ray 3.7 reads it.
    fn parse_photon_settings(&mut self) -> PResult<luz_scene::PovPhotons> {
        self.expect("{", "after photons")?;
        let mut r = luz_scene::PovPhotons::default();
        while let Some((t, k)) = self.next_block_word("expected a photons setting or `}`")? {
            let sp = t.span;
            match &*k {
                "spacing" => {
                    let v = self.parse_float()?;
                    if v <= 0.0 {
                        return Err(self.error_at(sp, "photons spacing must be above 0"));
                    }
                    r.spacing = v;
                }
                "count" => {
                    let v = self.parse_float()?;
                    if v < 1.0 {
                        return Err(self.error_at(sp, "photons count must be at least 1"));
                    }
                    r.count = Some(v.min(1e8));
                }
                "gather" => {
                    let a = self.parse_float()?;
                    self.expect(",", "between gather's two numbers")?;
                    let b = self.parse_float()?;
                    if a < 0.0 || b < 0.0 {
                        return Err(
                            self.error_at(sp, "photons gather: counts must not be negative")
                        );
                    }
                    r.gather_min = a.min(1e6) as u32;
                    r.gather_max = b.min(1e6) as u32;
                }
                "jitter" => r.jitter = self.parse_float()?,
                "autostop" => r.autostop = self.parse_float()?,
                "expand_thresholds" => {
                    r.expand_tolerance = self.parse_float()?.max(0.0);
                    self.expect(",", "between expand_thresholds' two numbers")?;
                    r.expand_min = self.parse_float()?.clamp(0.0, 1e6) as u32;
                }
                "max_trace_level" => {
                    r.max_trace_level = Some(self.parse_float()?.clamp(1.0, 256.0) as u32)
                }
                "adc_bailout" => r.adc_bailout = Some(self.parse_float()?),
                "radius" => {
                    // radius [surface [, multiplier [, media [, media multiplier]]]];
                    // an empty place keeps the automatic value.
                    let mut place = 0;
                    loop {
                        if self.starts_expression()? {
                            let v = self.parse_float()?;
                            match place {
                                0 => r.radius = (v > 0.0).then_some(v),
                                1 => r.radius_multiplier = v.max(1e-6),
                                2 => r.media_radius = (v > 0.0).then_some(v),
                                _ => r.media_radius_multiplier = v.max(1e-6),
                            }
                        }
                        place += 1;
                        if place >= 4 || !self.eat(",")? {
                            break;
                        }
                    }
                }
                "media" => {
                    r.media_max_steps = self.parse_float()?.clamp(0.0, 1e6) as u32;
                    if self.eat(",")? {
                        let f = self.parse_float()?;
                        if f <= 0.0 {
                            return Err(
                                self.error_at(sp, "photons media: the factor must be above 0")
                            );
                        }
                        r.media_factor = f;
                    }
                }
                "save_file" => r.save_file = Some(self.parse_string()?.to_string()),
                "load_file" => r.load_file = Some(self.parse_string()?.to_string()),
                _ => return Err(self.unknown_in(sp, &k, "photons")),
            }
        }
        Ok(r)
    }

    fn parse_global_settings(&mut self, scene: &mut Scene) -> PResult<()> {
        self.expect("{", "after global_settings")?;
        loop {
            let Some((t, k)) = self.next_block_word("expected a global setting or `}`")? else {
                return Ok(());
            };
            let k = &k;
            let s = &mut scene.settings;
            match &**k {
                "assumed_gamma" => {
                    let g = self.parse_float()?;
                    scene.settings.assumed_gamma = Some(g);
                    self.assumed_gamma = Some(g);
                }
                "max_trace_level" => {
                    let sp = self.peek_token()?.span;
                    let v = self.parse_float()?;
                    if !(1.0..=256.0).contains(&v) {
                        return Err(self.error_at(sp, "max_trace_level must be between 1 and 256"));
                    }
                    scene.settings.max_trace_level = v as u32;
                }
                "adc_bailout" => scene.settings.adc_bailout = self.parse_float()?,
                "ambient_light" => scene.settings.ambient_light = self.parse_color()?.rgb,
                "hf_gray_16" => {
                    let _ = s;
                    self.parse_optional_bool()?;
                }
                "charset" => {
                    self.next()?;
                }
                "noise_generator" => {
                    let v = self.parse_float()?;
                    self.noise_generator = Some(v.round().clamp(1.0, 3.0) as u8);
                }
                "number_of_waves" => {
                    let sp = self.peek_token()?.span;
                    let mut n = self.parse_float()? as i64;
                    if n <= 0 {
                        self.warn_scene(
                            sp,
                            "number_of_waves must be greater than 0: changed to 1, as POV-Ray does",
                        );
                        n = 1;
                    }
                    let n = n.min(i64::from(u32::MAX)) as u32;
                    if self.waves_read && n != self.number_of_waves {
                        self.warn_once(
                            sp,
                            "number_of_waves after a ripples or waves pattern: luz gives it to the patterns read after it only",
                        );
                    }
                    self.number_of_waves = n;
                }
                "max_intersections" | "mm_per_unit" => {
                    self.parse_float()?;
                }
                "irid_wavelength" => {
                    self.parse_color()?;
                }
                "subsurface" => self.skip_braced(k)?,
                "radiosity" => {
                    let r = self.parse_radiosity_settings()?;
                    scene.settings.radiosity = Some(r);
                }
                "photons" => {
                    let r = self.parse_photon_settings()?;
                    scene.settings.photons = Some(r);
                }
                _ => return Err(self.unknown_in(t.span, k, "global_settings")),
            }
        }
    }

    fn parse_camera(&mut self, span: Span) -> PResult<CameraBuilder> {
        self.expect("{", "after camera")?;
        let mut c = CameraBuilder::default();
        let mut first = true;
        // POV-Ray's other projections: their kind, and the second angle of `spherical`.
        let mut kind: Option<Projection> = None;
        let mut v_angle: Option<f64> = None;
        // POV-Ray applies these in a fixed order whatever the text order: up and right,
        // then angle, then look_at, then the orthographic sizing, then the transforms.
        let mut angle: Option<(f64, Span)> = None;
        let mut look_at: Option<(Vec3, Span)> = None;
        let mut transforms: Vec<Transform> = Vec::new();
        let mut up_or_right_given = false;
        while let Some((t, k)) = self.next_block_word("expected a camera item or `}`")? {
            let k = &k;
            if first {
                first = false;
                if let Some(Value::Camera(x)) = self.lookup_at(k)? {
                    c = (*x).clone();
                    continue;
                }
            }
            if let Some(tr) = self.try_parse_transform(k, t.span)? {
                transforms.push(tr);
                continue;
            }
            match &**k {
                "perspective" | "orthographic" | "fisheye" | "ultra_wide_angle" | "omnimax"
                | "panoramic" | "cylinder" | "spherical"
                    if c.mesh.is_some() =>
                {
                    return Err(self.error_at(
                        t.span,
                        format!("a mesh_camera takes no other projection, found `{k}`"),
                    ));
                }
                "perspective" => c.projection = Projection::Perspective,
                "orthographic" => c.projection = Projection::Orthographic,
                "fisheye" | "ultra_wide_angle" | "omnimax" | "panoramic" | "cylinder"
                | "spherical" => {
                    kind = Some(match &**k {
                        "cylinder" => {
                            let sp = self.peek_token()?.span;
                            let n = self.parse_float()?;
                            if ![1.0, 2.0, 3.0, 4.0].contains(&n) {
                                return Err(self.error_at(
                                    sp,
                                    format!("a cylinder camera is of type 1, 2, 3 or 4, found {n}"),
                                ));
                            }
                            Projection::Cylinder(n as u8, 90.0)
                        }
                        "fisheye" => Projection::Fisheye(90.0),
                        "ultra_wide_angle" => Projection::UltraWideAngle(90.0),
                        "omnimax" => Projection::Omnimax,
                        "panoramic" => Projection::Panoramic,
                        _ => Projection::Spherical(360.0, 180.0),
                    });
                }
                "location" => c.location = self.parse_vector()?,
                "direction" => c.direction = self.parse_vector()?,
                "up" => {
                    c.up = self.parse_vector()?;
                    up_or_right_given = true;
                }
                "right" => {
                    c.right = self.parse_vector()?;
                    up_or_right_given = true;
                }
                "sky" => c.sky = self.parse_vector()?,
                "angle" => {
                    let sp = self.peek_token()?.span;
                    let a = self.parse_float()?;
                    if self.eat(",")? {
                        v_angle = Some(self.parse_float()?);
                    }
                    angle = Some((a, sp));
                }
                "look_at" => {
                    let sp = self.peek_token()?.span;
                    look_at = Some((self.parse_vector()?, sp));
                }
                "aperture" => c.aperture = self.parse_float()?,
                "blur_samples" => {
                    let sp = self.peek_token()?.span;
                    let most = 4096.0;
                    let mut large = false;
                    let mut count = |x: f64| {
                        large |= x.is_nan() || x > most;
                        if x.is_nan() {
                            0
                        } else {
                            x.round().clamp(0.0, most) as u32
                        }
                    };
                    let a = count(self.parse_float()?);
                    c.blur_samples = if self.eat(",")? {
                        (a, count(self.parse_float()?))
                    } else {
                        (0, a)
                    };
                    if large {
                        self.warn_scene(
                            sp,
                            format!("blur_samples: more than {most} per pixel would run for ever; taken as at most {most}"),
                        );
                    }
                }
                "focal_point" => c.focal_point = self.parse_vector()?,
                "confidence" => c.confidence = self.parse_float()?.clamp(0.0, 0.999_999),
                "variance" => c.variance = self.parse_float()?.max(0.0),
                "shutter" => {
                    let sp = self.peek_token()?.span;
                    let open = self.parse_float()?;
                    self.expect(",", "between the shutter's opening and closing times")?;
                    let close = self.parse_float()?;
                    if !(open.is_finite() && close.is_finite() && close >= open) {
                        return Err(self.error_at(
                            sp,
                            format!("shutter {open}, {close}: the closing time must not come before the opening time"),
                        ));
                    }
                    c.shutter = Some((open, close));
                }
                "shutter_samples" => {
                    let sp = self.peek_token()?.span;
                    let n = self.parse_float()?;
                    if !(1.0..=4096.0).contains(&n) {
                        return Err(self.error_at(sp, "shutter_samples must be between 1 and 4096"));
                    }
                    c.shutter_samples = n.round() as u32;
                }
                "normal" => {
                    // Read into the camera's normal, as a texture's is.
                    let base = c.normal.as_deref().cloned();
                    let n = self.parse_normal_block(t.span, base)?;
                    c.normal = (n.kind != luz_scene::NormalKind::None).then(|| Arc::new(n));
                }
                "mesh_camera" => {
                    c.mesh = Some(Arc::new(self.parse_mesh_camera()?));
                    c.projection = Projection::Mesh;
                    kind = None;
                }
                _ => return Err(self.unknown_in(t.span, k, "camera")),
            }
        }
        if c.mesh.is_some() {
            // POV-Ray's angle sizes only perspective and orthographic cameras.
            angle = None;
        }
        if let Some(kind) = kind {
            // The angle sets the field of view of these projections (not the
            // direction's length, as for perspective); POV-Ray's default is 90°.
            let a = angle.map(|(a, _)| a);
            c.projection = match kind {
                Projection::Fisheye(d) => Projection::Fisheye(a.unwrap_or(d)),
                Projection::UltraWideAngle(d) => Projection::UltraWideAngle(a.unwrap_or(d)),
                Projection::Cylinder(n, d) => Projection::Cylinder(n, a.unwrap_or(d)),
                Projection::Spherical(h, v) => {
                    let h = a.unwrap_or(h);
                    Projection::Spherical(
                        h,
                        v_angle.unwrap_or(if a.is_some() { 0.5 * h } else { v }),
                    )
                }
                other => other,
            };
            if let Some((a, sp)) = angle {
                if a < 0.0 || !a.is_finite() {
                    return Err(self.error_at(sp, "a camera's angle must not be negative"));
                }
            }
            angle = None;
        }
        if let Some((a, sp)) = angle {
            if !(0.0..180.0).contains(&a) || a == 0.0 {
                return Err(self.error_at(
                    sp,
                    "a perspective camera's angle must be between 0 and 180 degrees",
                ));
            }
            let len = 0.5 * c.right.length() / (a.to_radians() / 2.0).tan();
            c.direction = c.direction.normalize() * len;
        }
        if let Some((at, sp)) = look_at {
            match c.look_at(at) {
                Err(m) => return Err(self.error_at(sp, m)),
                Ok(false) => self.warn_scene(
                    sp,
                    "Camera location to look_at direction and sky direction should be different. Using default/supplied right vector instead.",
                ),
                Ok(true) => {}
            }
            if c.projection == Projection::Orthographic && (!up_or_right_given || angle.is_some()) {
                // The orthographic view as wide as the perspective one at the look_at distance.
                let s = (at - c.location).length() / c.direction.length().max(1e-300);
                c.right *= s;
                c.up *= s;
            }
        }
        for tr in &transforms {
            c.transform(tr);
        }
        // POV-Ray's checks of the finished camera (its EPSILON is 1e-10).
        if c.direction.length() == 0.0 {
            self.warn_scene(
                span,
                "the camera's direction vector is zero: no ray can leave it, and the image is black",
            );
        } else {
            let (r, u, d) = (c.right, c.up, c.direction);
            if r.dot(u).abs() > 1e-10 || r.dot(d).abs() > 1e-10 || u.dot(d).abs() > 1e-10 {
                self.warn_scene(
                    span,
                    "Camera vectors are not perpendicular. Making look_at the last statement may help.",
                );
            }
        }
        Ok(c)
    }

    /// `mesh_camera { RAYS, DISTRIBUTION [, MAX_DISTANCE] MESH... [smooth] }`
    /// (keyword taken).
    fn parse_mesh_camera(&mut self) -> PResult<MeshCamera> {
        self.expect("{", "after mesh_camera")?;
        let sp = self.peek_token()?.span;
        let rays = self.parse_float()?;
        if rays.is_nan() || rays < 1.0 {
            return Err(self.error_at(
                sp,
                format!("mesh_camera: rays per pixel must be at least 1, found {rays}"),
            ));
        }
        // POV-Ray's limit on rays per pixel is the meshes' count (distribution 0) or 1.
        let rays = rays.min(1e6) as u32;
        self.eat(",")?;
        let dsp = self.peek_token()?.span;
        let d = self.parse_float()?;
        let distribution = (d >= 0.0)
            .then(|| FaceDistribution::from_number(d.min(1e9) as u32))
            .flatten()
            .ok_or_else(|| {
                self.error_at(
                    dsp,
                    format!("mesh_camera: the distribution type is 0, 1, 2 or 3, found {d}"),
                )
            })?;
        if matches!(
            distribution,
            FaceDistribution::SideBySide | FaceDistribution::Uv
        ) && rays != 1
        {
            return Err(self.error_at(
                sp,
                "mesh_camera: rays per pixel must be 1 for distribution types 2 and 3",
            ));
        }
        self.eat(",")?;
        let max_distance = if self.starts_float()? {
            self.parse_float()?
        } else {
            0.0
        };
        let mut meshes = Vec::new();
        let mut smooth = false;
        loop {
            let t = self.peek_token()?.clone();
            match &t.kind {
                TokenKind::Ident(k) if &**k == "mesh" || &**k == "mesh2" => {
                    let o = self.parse_object()?;
                    let luz_scene::Shape::Mesh(data) = &o.object.shape else {
                        return Err(
                            self.error_at(t.span, "mesh_camera: this mesh has no triangles")
                        );
                    };
                    meshes.push(CameraMesh::new(data.clone(), o.object.transform));
                }
                TokenKind::Ident(k) if &**k == "smooth" => {
                    self.next()?;
                    if distribution != FaceDistribution::Uv {
                        return Err(self.error_at(
                            t.span,
                            "mesh_camera: smooth can only be used with distribution type 3",
                        ));
                    }
                    smooth = true;
                    self.expect("}", "to close mesh_camera")?;
                    break;
                }
                TokenKind::Punct("}") => {
                    self.next()?;
                    break;
                }
                other => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected a mesh, mesh2, smooth or `}}` in mesh_camera, found {}",
                            describe(other)
                        ),
                    ))
                }
            }
        }
        let end = self.last_span;
        if meshes.is_empty() {
            return Err(self.error_at(end, "mesh_camera: expected a mesh or mesh2"));
        }
        if distribution == FaceDistribution::PerMesh && rays as usize > meshes.len() {
            return Err(self.error_at(
                sp,
                format!(
                    "mesh_camera: {rays} rays per pixel with distribution type 0 need as many meshes, found {}",
                    meshes.len()
                ),
            ));
        }
        if distribution == FaceDistribution::Uv && meshes.len() > 1 {
            self.warn_scene(
                end,
                "mesh_camera: meshes after the first are ignored for distribution type 3",
            );
        }
        Ok(MeshCamera::new(
            rays,
            distribution,
            max_distance,
            meshes,
            smooth,
        ))
    }

    /// Scene items that can be declared, by their keyword (peeked, not taken).
    pub(crate) fn parse_item_by_keyword(&mut self, k: &str, span: Span) -> PResult<Option<Value>> {
        if is_object_keyword(k) {
            let o = self.parse_object()?;
            return Ok(Some(Value::Object(Rc::new(o))));
        }
        let v = match k {
            "texture" => {
                self.next()?;
                let mut tex = self.parse_texture_block(span)?;
                // `texture {..} texture {..}`: layers, the last on top. Looked
                // for without expanding what follows: a macro called next
                // (`Screen_Plane(T, ...)`) must see `T` declared first.
                while match self.next_raw_kind() {
                    Some(TokenKind::Ident(n)) => &**n == "texture",
                    // A directive first (`#if`, an include's end) is carried out
                    // as before, and what follows it looked at.
                    Some(TokenKind::Directive(_)) => {
                        matches!(&self.peek()?.kind, TokenKind::Ident(n) if &**n == "texture")
                    }
                    _ => false,
                } {
                    let t = self.next()?;
                    let layer = self.parse_texture_block(t.span)?;
                    tex.layers.push(layer);
                }
                Value::Texture(Rc::new(tex))
            }
            "pigment" => {
                self.next()?;
                Value::Pigment(Rc::new(self.parse_pigment_block(span)?))
            }
            "finish" => {
                self.next()?;
                let base = self.default_texture().finish;
                Value::Finish(Rc::new(self.parse_finish_block(base, span)?))
            }
            "interior" => {
                self.next()?;
                Value::Interior(Rc::new(self.parse_interior(span)?))
            }
            "material" => {
                self.next()?;
                Value::Material(Rc::new(self.parse_material(span)?))
            }
            "color_map" | "colour_map" => {
                self.next()?;
                Value::ColorMap(Rc::new(self.parse_color_map(span)?))
            }
            "pigment_map" => {
                self.next()?;
                let mut pig = luz_scene::Pigment::default();
                let _ = &mut pig;
                self.skip_braced(k)?;
                Value::Opaque(k.into())
            }
            "camera" => {
                self.next()?;
                Value::Camera(Rc::new(self.parse_camera(span)?))
            }
            "transform" => {
                self.next()?;
                Value::Transform(Box::new(self.parse_transform_value(span)?))
            }
            "function" => {
                self.next()?;
                Value::Function(Rc::new(self.parse_function(span)?))
            }
            "spline" => {
                self.next()?;
                Value::Spline(Rc::new(self.parse_spline(span)?))
            }
            "array" => {
                self.next()?;
                self.parse_array(span)?
            }
            "sky_sphere" => {
                self.next()?;
                Value::SkySphere(Rc::new(self.parse_sky_sphere(span)?))
            }
            "media" => {
                self.next()?;
                Value::Media(Rc::new(self.parse_media()?))
            }
            "density" => {
                self.next()?;
                Value::Pigment(Rc::new(self.parse_pigment_block(span)?))
            }
            "normal" => {
                self.next()?;
                let base = self.default_normal();
                Value::Normal(Rc::new(self.parse_normal_block(span, Some(base))?))
            }
            "normal_map" => {
                self.next()?;
                Value::NormalMap(self.parse_normal_map(span, false)?)
            }
            "slope_map" => {
                self.next()?;
                Value::SlopeMap(Rc::new(self.parse_slope_map(span)?))
            }
            "fog" | "rainbow" | "density_map" | "texture_map" | "material_map" | "photons"
            | "radiosity" | "interior_texture" | "atmosphere" => {
                self.next()?;
                self.skip_braced(k)?;
                Value::Opaque(k.into())
            }
            _ => return Ok(None),
        };
        Ok(Some(v))
    }
}
