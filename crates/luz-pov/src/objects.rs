//! Objects: `sphere plane box cylinder cone disc torus polygon triangle
//! smooth_triangle mesh mesh2 union merge intersection difference object
//! light_source`, their modifiers (`translate rotate scale matrix transform
//! inverse hollow no_shadow no_image no_reflection clipped_by bounded_by`,
//! textures and interiors), in POV-Ray's order: a transform applies to all that
//! came before it in the object, a texture given after a transform is not moved
//! by it.

use std::sync::Arc;

use luz_math::{Bounds3, Matrix4, Transform, Vec3};
use luz_scene::{
    AreaLight, BicubicPatchData, BlobData, BlobElement, CsgOperation, Curve2, Interior, Light,
    LightKind, MeshData, Object, PolyData, PolyTerm, Region2, Shape, SorData, SphereSweepData,
    SweepData, SweepSpline, Texture, MAX_PATCH_STEPS,
};

use crate::lexer::TokenKind;
use crate::parser::{describe, PResult, Parser};
use crate::source::Span;
use crate::textures::{transform_texture, uv_map_texture};
use crate::value::Value;

/// An object as the parser holds it: the scene object plus the light sources
/// inside it (already in the object's parent space).
#[derive(Clone, Debug)]
pub struct PovObject {
    /// The object.
    pub object: Object,
    /// Lights carried by the object (`light_source` in CSG), parent space.
    pub lights: Vec<Light>,
}

impl PovObject {
    /// Apply a transform after everything so far (after a `motion`, after the motion).
    pub fn transform(&mut self, t: &Transform) {
        self.object.apply(t);
        for l in &mut self.lights {
            transform_light(l, t);
        }
    }
    /// Bounds in parent space (a conservative box; infinite for planes).
    pub fn bounds(&self) -> Bounds3 {
        object_bounds(&self.object)
    }
}

/// Transform a light's position and targets.
pub fn transform_light(l: &mut Light, t: &Transform) {
    l.position = t.point(l.position);
    match &mut l.kind {
        LightKind::Spot { point_at, .. } | LightKind::Parallel { point_at } => {
            *point_at = t.point(*point_at)
        }
        LightKind::Point => {}
    }
    if let Some(a) = &mut l.area {
        a.axis1 = t.vector(a.axis1);
        a.axis2 = t.vector(a.axis2);
    }
    if let Some(o) = &mut l.projected_through {
        Arc::make_mut(o).apply(t);
    }
}

/// Object-space bounds of a shape.
pub fn shape_bounds(s: &Shape) -> Bounds3 {
    match s {
        Shape::Sphere { center, radius } => Bounds3::new(
            *center - Vec3::splat(*radius),
            *center + Vec3::splat(*radius),
        ),
        Shape::Plane { .. } => Bounds3::INFINITE,
        Shape::Box { min, max } => Bounds3::new(*min, *max),
        Shape::Cone {
            base,
            base_radius,
            cap,
            cap_radius,
            ..
        } => {
            let r = base_radius.abs().max(cap_radius.abs());
            Bounds3::new(*base, *cap)
                .union(&Bounds3::new(
                    *base - Vec3::splat(r),
                    *base + Vec3::splat(r),
                ))
                .union(&Bounds3::new(*cap - Vec3::splat(r), *cap + Vec3::splat(r)))
        }
        Shape::Disc { center, radius, .. } => Bounds3::new(
            *center - Vec3::splat(*radius),
            *center + Vec3::splat(*radius),
        ),
        Shape::Torus { major, minor } => {
            let r = major + minor;
            Bounds3::new(Vec3::new(-r, -minor, -r), Vec3::new(r, *minor, r))
        }
        Shape::Polygon { loops } => loops
            .iter()
            .flatten()
            .fold(Bounds3::EMPTY, |b, p| b.include(*p)),
        Shape::Mesh(m) => m.vertices.iter().fold(Bounds3::EMPTY, |b, p| b.include(*p)),
        Shape::Poly(p) => p.bounds(),
        Shape::Superellipsoid { .. } => Bounds3::new(Vec3::splat(-1.0), Vec3::splat(1.0)),
        Shape::Sweep(d) => d.bounds(),
        Shape::Blob(b) => b.bounds(),
        Shape::Isosurface(d) => d.container.bounds(),
        Shape::Parametric(d) => d.container.bounds(),
        Shape::HeightField(d) => d.bounds(),
        Shape::Julia(d) => d.bounds(),
        Shape::Sor(d) => d.bounds(),
        Shape::Ovus {
            bottom,
            top,
            distance,
            radius,
        } => {
            // POV-Ray's box: the widest of the spheres and the joining piece.
            let joint = luz_scene::ovus_joint(*bottom, *top, *distance, *radius);
            let r = joint
                .map_or(0.0, |(h, _)| radius - h)
                .max(*bottom)
                .max(*top);
            Bounds3::new(Vec3::new(-r, -bottom, -r), Vec3::new(r, distance + top, r))
        }
        Shape::Lemon {
            apex,
            apex_radius,
            base,
            base_radius,
            inner_radius,
            ..
        } => {
            let len = (*apex - *base).length();
            if len.is_nan() || len <= 0.0 {
                return Bounds3::EMPTY;
            }
            let (a, b, r) = (apex_radius / len, base_radius / len, inner_radius / len);
            luz_scene::cylinder_bounds(*base, *apex, luz_scene::lemon_widest(a, b, r) * len)
        }
        Shape::BicubicPatch(d) => d
            .points
            .iter()
            .flatten()
            .fold(Bounds3::EMPTY, |b, p| b.include(*p)),
        Shape::SphereSweep(d) => d.spheres.iter().fold(Bounds3::EMPTY, |b, &(c, r)| {
            // A Catmull-Rom spline overshoots its spheres: POV-Ray's margin of
            // twice the radius, which the renderer's exact bounds refine.
            let r = if d.spline == SweepSpline::CatmullRom {
                2.0 * r.abs()
            } else {
                r.abs()
            };
            b.union(&Bounds3::new(c - Vec3::splat(r), c + Vec3::splat(r)))
        }),
        Shape::Lathe(pieces) => {
            let (mut r, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
            for c in pieces.iter() {
                let ((r0, r1), (y0, y1)) = (luz_scene::extent(&c.x), luz_scene::extent(&c.y));
                r = r.max(r0.abs()).max(r1.abs());
                lo = lo.min(y0);
                hi = hi.max(y1);
            }
            Bounds3::new(Vec3::new(-r, lo, -r), Vec3::new(r, hi, r))
        }
        Shape::Csg {
            operation,
            children,
        } => match operation {
            CsgOperation::Union | CsgOperation::Merge => children
                .iter()
                .fold(Bounds3::EMPTY, |b, c| b.union(&object_bounds(c))),
            CsgOperation::Intersection => children
                .iter()
                .filter(|c| !c.inverse)
                .fold(Bounds3::INFINITE, |b, c| b.intersect(&object_bounds(c))),
            CsgOperation::Difference => children
                .first()
                .map_or(Bounds3::EMPTY, |c| object_bounds(c)),
        },
        Shape::Empty => Bounds3::EMPTY,
    }
}

/// Parent-space bounds of an object.
pub fn object_bounds(o: &Object) -> Bounds3 {
    if o.inverse {
        return Bounds3::INFINITE;
    }
    let mut b = shape_bounds(&o.shape);
    for c in &o.clipped_by {
        if !c.inverse {
            // Clipping objects are kept in the object's space.
            b = b.intersect(&object_bounds(c));
        }
    }
    o.timed_transform().bound(&b)
}

fn shape_keyword(k: &str) -> bool {
    matches!(
        k,
        "sphere"
            | "blob"
            | "isosurface"
            | "parametric"
            | "height_field"
            | "julia_fractal"
            | "lathe"
            | "sor"
            | "ovus"
            | "lemon"
            | "bicubic_patch"
            | "sphere_sweep"
            | "prism"
            | "text"
            | "superellipsoid"
            | "quadric"
            | "cubic"
            | "quartic"
            | "poly"
            | "polynomial"
            | "plane"
            | "box"
            | "cylinder"
            | "cone"
            | "disc"
            | "torus"
            | "polygon"
            | "triangle"
            | "smooth_triangle"
            | "mesh"
            | "mesh2"
            | "union"
            | "merge"
            | "intersection"
            | "difference"
            | "object"
            | "light_source"
            | "light_group"
    )
}

/// An interior given to `object` after some of its transforms: its media's
/// density is not moved by them (as a texture given after a transform is
/// not), so it is taken into the object's space as it stands.
fn place_interior(interior: &mut Interior, object: &Object) {
    let rest = object.rest_transform();
    if rest.is_identity() || interior.media.is_empty() {
        return;
    }
    let to_object = rest.inverted();
    let media = Arc::make_mut(&mut interior.media);
    for m in media {
        m.transform = m.transform.then(&to_object);
    }
}

/// True for keywords that start an object.
pub(crate) fn is_object_keyword(k: &str) -> bool {
    shape_keyword(k)
}

/// The piece of a POV-Ray spline starting at point `i` (its polynomial form,
/// as POV-Ray's prism and lathe compute it): linear from `p[i]` to `p[i+1]`;
/// quadratic from `p[i+1]` to `p[i+2]` with `p[i]` shaping it; cubic
/// (Catmull-Rom) from `p[i+1]` to `p[i+2]`; Bézier over `p[i..i+4]`.
fn spline_piece(spline: &str, p: &[(f64, f64)], i: usize) -> Curve2 {
    match spline {
        "linear_spline" => Curve2::line(p[i], p[i + 1]),
        "quadratic_spline" => {
            let q = |a: f64, b: f64, c: f64| [b, 0.5 * (c - a), 0.5 * a - b + 0.5 * c, 0.0];
            Curve2 {
                x: q(p[i].0, p[i + 1].0, p[i + 2].0),
                y: q(p[i].1, p[i + 1].1, p[i + 2].1),
            }
        }
        "cubic_spline" => {
            let q = |a: f64, b: f64, c: f64, d: f64| {
                [
                    b,
                    0.5 * (c - a),
                    a - 2.5 * b + 2.0 * c - 0.5 * d,
                    -0.5 * a + 1.5 * b - 1.5 * c + 0.5 * d,
                ]
            };
            Curve2 {
                x: q(p[i].0, p[i + 1].0, p[i + 2].0, p[i + 3].0),
                y: q(p[i].1, p[i + 1].1, p[i + 2].1, p[i + 3].1),
            }
        }
        _ => Curve2::cubic(p[i], p[i + 1], p[i + 2], p[i + 3]),
    }
}

/// Words that end a bicubic_patch's points early: the object modifiers.
const PATCH_POINTS_END: &[&str] = &[
    "texture",
    "pigment",
    "finish",
    "normal",
    "material",
    "interior",
    "interior_texture",
    "translate",
    "rotate",
    "scale",
    "matrix",
    "transform",
    "clipped_by",
    "bounded_by",
    "no_shadow",
    "no_image",
    "no_reflection",
    "no_radiosity",
    "hollow",
    "inverse",
    "double_illuminate",
    "photons",
    "radiosity",
    "uv_mapping",
    "motion",
];

/// A poly's order, 2 to 35 as POV-Ray allows.
fn poly_order(p: &Parser, n: f64, span: Span) -> PResult<u32> {
    if !(2.0..=35.0).contains(&n) || n.fract() != 0.0 {
        return Err(p.error_at(
            span,
            format!("a poly's order is a whole number from 2 to 35, found {n}"),
        ));
    }
    Ok(n as u32)
}

impl Parser {
    /// An object starting with keyword `k` (already peeked, not taken).
    pub(crate) fn parse_object(&mut self) -> PResult<PovObject> {
        self.nested(|p| p.parse_object_inner())
    }

    fn parse_object_inner(&mut self) -> PResult<PovObject> {
        let t = self.next()?;
        let TokenKind::Ident(k) = &t.kind else {
            return Err(self.error_at(
                t.span,
                format!("expected an object, found {}", describe(&t.kind)),
            ));
        };
        let k = k.clone();
        let span = t.span;
        if let Some(Value::Object(o)) = self.lookup_at(&k)? {
            // A bare object identifier (as in CSG children).
            return Ok((*o).clone());
        }
        self.expect("{", &format!("after `{k}`"))?;
        let mut declared = if matches!(&*k, "mesh" | "mesh2") {
            self.declared_mesh()?
        } else {
            None
        };
        let mut obj = match &*k {
            "sphere" => {
                let center = self.parse_vector()?;
                self.comma()?;
                let radius = self.parse_float()?;
                new_obj(Shape::Sphere { center, radius })
            }
            "plane" => {
                let sp = self.peek_token()?.span;
                let n = self.parse_vector()?;
                self.comma()?;
                let d = self.parse_float()?;
                let len = n.length();
                if len == 0.0 {
                    return Err(self.error_at(sp, "a plane's normal cannot be zero"));
                }
                // POV-Ray makes the normal unit length and keeps the distance
                // as given: `plane { 2*y, 1 }` is the plane y = 1.
                new_obj(Shape::Plane {
                    normal: n / len,
                    distance: d,
                })
            }
            "box" => {
                let a = self.parse_vector()?;
                self.comma()?;
                let b = self.parse_vector()?;
                new_obj(Shape::Box {
                    min: a.min(b),
                    max: a.max(b),
                })
            }
            "cylinder" | "cone" => {
                let base = self.parse_vector()?;
                self.comma()?;
                let (base_radius, cap, cap_radius) = if &*k == "cylinder" {
                    let cap = self.parse_vector()?;
                    self.comma()?;
                    let r = self.parse_float()?;
                    (r, cap, r)
                } else {
                    let br = self.parse_float()?;
                    self.comma()?;
                    let cap = self.parse_vector()?;
                    self.comma()?;
                    let cr = self.parse_float()?;
                    (br, cap, cr)
                };
                if (cap - base).length() == 0.0 {
                    // POV-Ray warns of a degenerate object and leaves it out.
                    self.warn_once(
                        span,
                        format!("a degenerate {k} (its base and cap are the same point) is left out, as POV-Ray does"),
                    );
                    let mut obj = new_obj(Shape::Empty);
                    self.parse_object_modifiers(&mut obj, &k)?;
                    return Ok(obj);
                }
                new_obj(Shape::Cone {
                    base,
                    base_radius,
                    cap,
                    cap_radius,
                    open: false,
                })
            }
            "disc" => {
                let center = self.parse_vector()?;
                self.comma()?;
                let normal = self.parse_vector()?.normalize();
                self.comma()?;
                let radius = self.parse_float()?;
                let hole_radius = if self.eat(",")? {
                    self.parse_float()?
                } else {
                    0.0
                };
                new_obj(Shape::Disc {
                    center,
                    normal,
                    radius,
                    hole_radius,
                })
            }
            "torus" => {
                let major = self.parse_float()?;
                self.comma()?;
                let minor = self.parse_float()?;
                new_obj(Shape::Torus { major, minor })
            }
            "polygon" => self.parse_polygon(span)?,
            "quadric" | "poly" | "cubic" | "quartic" | "polynomial" => self.parse_poly(&k, span)?,
            "text" => new_obj(self.parse_text()?),
            "prism" => new_obj(self.parse_prism()?),
            "lathe" => new_obj(self.parse_lathe()?),
            "sor" => new_obj(self.parse_sor()?),
            "ovus" => new_obj(self.parse_ovus()?),
            "lemon" => new_obj(self.parse_lemon()?),
            "bicubic_patch" => new_obj(self.parse_bicubic_patch(span)?),
            "sphere_sweep" => new_obj(self.parse_sphere_sweep()?),
            "blob" => new_obj(self.parse_blob()?),
            "isosurface" => new_obj(self.parse_isosurface(span)?),
            "parametric" => new_obj(self.parse_parametric()?),
            "height_field" => new_obj(self.parse_height_field()?),
            "julia_fractal" => new_obj(self.parse_julia()?),
            "superellipsoid" => {
                let sp = self.peek_token()?.span;
                let (e, n) = self.parse_uv()?;
                if !(e > 0.0 && n > 0.0 && e.is_finite() && n.is_finite()) {
                    return Err(self.error_at(
                        sp,
                        format!("a superellipsoid's exponents must be positive, found <{e}, {n}>"),
                    ));
                }
                new_obj(Shape::Superellipsoid { e, n })
            }
            "triangle" | "smooth_triangle" => {
                let mut m = MeshData::default();
                self.parse_triangle_into(&*k == "smooth_triangle", &mut m)?;
                new_obj(Shape::Mesh(Arc::new(m)))
            }
            // POV-Ray's `mesh { MESH_ID modifiers }`: a copy of a declared mesh.
            "mesh" | "mesh2" if declared.is_some() => {
                self.next()?;
                declared.take().expect("a declared mesh")
            }
            "mesh" => self.parse_mesh()?,
            "mesh2" => self.parse_mesh2(span)?,
            "union" | "merge" | "intersection" | "difference" | "light_group" => {
                let operation = match &*k {
                    "union" | "light_group" => CsgOperation::Union,
                    "merge" => CsgOperation::Merge,
                    "intersection" => CsgOperation::Intersection,
                    _ => CsgOperation::Difference,
                };
                let mut children = Vec::new();
                let mut lights = Vec::new();
                // A light group's own lights (its light_source children, not
                // those of its unions) light only the group's objects.
                let group = (&*k == "light_group").then(|| {
                    self.light_groups += 1;
                    self.light_groups - 1
                });
                loop {
                    let t = self.peek_token()?.clone();
                    let TokenKind::Ident(n) = &t.kind else { break };
                    let is_child = is_object_keyword(n)
                        || matches!(self.lookup_through(n), Some(Value::Object(_)));
                    if !is_child {
                        break;
                    }
                    let mut c = self.parse_object()?;
                    if matches!(c.object.shape, Shape::Empty) {
                        for l in &mut c.lights {
                            if l.group.is_none() {
                                l.group = group;
                            }
                        }
                    }
                    lights.extend(c.lights);
                    if !matches!(c.object.shape, Shape::Empty) {
                        children.push(std::sync::Arc::new(c.object));
                    }
                }
                let mut object = Object::new(Shape::Csg {
                    operation,
                    children,
                });
                if let Some(g) = group {
                    // POV-Ray's default: only the group's lights light its objects.
                    object.global_lights = Some(false);
                    if lights.iter().any(|l| l.group == Some(g)) {
                        object.light_groups.push(g);
                    }
                }
                PovObject { object, lights }
            }
            "object" => {
                let t = self.next()?;
                match &t.kind {
                    TokenKind::Ident(n) => match self.lookup_at(n)? {
                        Some(Value::Object(o)) => (*o).clone(),
                        Some(other) => {
                            return Err(self.error_at(
                                t.span,
                                format!(
                                    "object {{ }} needs an object identifier, `{n}` is a {}",
                                    other.kind()
                                ),
                            ))
                        }
                        None if is_object_keyword(n) => {
                            self.unget(t.clone());
                            self.parse_object()?
                        }
                        None => {
                            return Err(self
                                .error_at(t.span, format!("undeclared object identifier `{n}`")))
                        }
                    },
                    _ => {
                        return Err(self.error_at(
                            t.span,
                            format!("expected an object identifier, found {}", describe(&t.kind)),
                        ))
                    }
                }
            }
            "light_source" => {
                let l = self.parse_light_body()?;
                PovObject {
                    object: Object::new(Shape::Empty),
                    lights: vec![l],
                }
            }
            _ => unreachable!("checked by the caller"),
        };
        if &*k == "light_source" {
            self.parse_light_modifiers(&mut obj)?;
        } else {
            self.parse_object_modifiers(&mut obj, &k)?;
        }
        if &*k == "julia_fractal" {
            self.finish_julia(&mut obj, span);
        }
        Ok(obj)
    }

    /// Modifiers until the closing brace.
    fn parse_object_modifiers(&mut self, obj: &mut PovObject, kind: &str) -> PResult<()> {
        loop {
            let Some((t, k)) =
                self.next_block_word(&format!("expected an object modifier or `}}` in `{kind}`"))?
            else {
                return Ok(());
            };
            let k = &k;
            if let Some(tr) = self.try_parse_transform(k, t.span)? {
                obj.transform(&tr);
                continue;
            }
            match &**k {
                "open" => match &mut obj.object.shape {
                    Shape::Cone { open, .. } => *open = true,
                    Shape::Sweep(d) => Arc::make_mut(d).open = true,
                    Shape::Sor(d) => Arc::make_mut(d).open = true,
                    Shape::Lemon { open, .. } => *open = true,
                    _ => {}
                },
                "motion" => {
                    let m = self.parse_motion(t.span)?;
                    obj.object.motions.push((Arc::new(m), Transform::IDENTITY));
                }
                "inverse" => obj.object.inverse = !obj.object.inverse,
                "hollow" => obj.object.hollow = self.parse_optional_bool()?,
                "no_shadow" => obj.object.no_shadow = true,
                "no_image" => obj.object.no_image = self.parse_optional_bool()?,
                "no_reflection" => obj.object.no_reflection = self.parse_optional_bool()?,
                "sturm" => {
                    let on = self.parse_optional_bool()?;
                    if let Shape::Poly(p) = &mut obj.object.shape {
                        Arc::make_mut(p).sturm = on;
                    }
                }
                "global_lights" => {
                    obj.object.global_lights = Some(self.parse_optional_bool()?);
                }
                "double_illuminate" => {
                    obj.object.double_illuminate = self.parse_optional_bool()?;
                }
                "no_radiosity" | "smooth" | "hierarchy" | "split_union" | "cutaway_textures" => {
                    self.parse_optional_bool()?;
                }
                "uv_mapping" => {
                    if obj.object.texture.is_some() {
                        return Err(self.error_at(
                            t.span,
                            "uv_mapping must come before the object's texture (as in POV-Ray)",
                        ));
                    }
                    obj.object.uv_mapping = true;
                    // A mesh's own textures (`texture_list`, triangles') too,
                    // and a blob's components'.
                    match &mut obj.object.shape {
                        Shape::Mesh(m) if !m.textures.is_empty() => Arc::make_mut(m)
                            .textures
                            .iter_mut()
                            .for_each(uv_map_texture),
                        Shape::Blob(b) if !b.textures.is_empty() => Arc::make_mut(b)
                            .textures
                            .iter_mut()
                            .for_each(uv_map_texture),
                        _ => {}
                    }
                }
                "texture" | "pigment" | "finish" | "normal" | "material" | "interior_texture" => {
                    self.unget(t.clone());
                    self.parse_object_texture(obj)?;
                }
                "interior" => {
                    let mut i = self.parse_interior(t.span)?;
                    place_interior(&mut i, &obj.object);
                    obj.object.interior = Some(i);
                }
                "clipped_by" | "bounded_by" => {
                    self.expect("{", &format!("after {k}"))?;
                    let mut parts = Vec::new();
                    if self.eat_keyword("bounded_by")? {
                        // clipped_by { bounded_by }: the bounds clip.
                        if let Some(b) = &obj.object.bounded_by {
                            parts.push((**b).clone());
                        }
                    } else if self.eat_keyword("clipped_by")? {
                        // bounded_by { clipped_by }: the clipping objects bound.
                        parts.extend(obj.object.clipped_by.iter().cloned());
                    } else {
                        while !self.peek_is("}")? {
                            let mut c = self.parse_object()?;
                            // Express in object space.
                            c.transform(&obj.object.rest_transform().inverted());
                            parts.push(c.object);
                        }
                    }
                    self.expect("}", &format!("to close {k}"))?;
                    if &**k == "clipped_by" {
                        obj.object.clipped_by.extend(parts);
                    } else if !parts.is_empty() {
                        let b = if parts.len() == 1 {
                            parts.pop().expect("one")
                        } else {
                            Object::new(Shape::Csg {
                                operation: CsgOperation::Union,
                                children: parts.into_iter().map(std::sync::Arc::new).collect(),
                            })
                        };
                        // An unbounded surface (a poly, a quadric) shows only
                        // where rays meet its bounds in POV-Ray: clip it by them.
                        if !shape_bounds(&obj.object.shape).is_finite()
                            && !matches!(obj.object.shape, Shape::Plane { .. } | Shape::Csg { .. })
                            && obj.object.clipped_by.is_empty()
                        {
                            obj.object.clipped_by.push(b.clone());
                        }
                        obj.object.bounded_by = Some(Box::new(b));
                    }
                }
                "photons" => obj.object.photons = self.parse_object_photons(obj.object.photons)?,
                "radiosity" => self.skip_braced(k)?,
                "inside_vector" => {
                    self.parse_vector()?;
                }
                _ => {
                    if let Some(Value::Object(_)) = self.lookup(k) {
                        return Err(self.error_at(t.span, format!("an object identifier `{k}` inside {kind}: only CSG objects have children")));
                    }
                    return Err(self.unknown_in(t.span, k, kind));
                }
            }
        }
    }

    /// An "unexpected word" error with a suggestion.
    pub(crate) fn unknown_in(
        &self,
        span: Span,
        k: &str,
        context: &str,
    ) -> crate::parser::ParseError {
        if crate::keywords::is_reserved(k) {
            return self.error_at(span, format!("`{k}` is not allowed in {context}"));
        }
        if let Some(v) = self.lookup(k) {
            return self.error_at(
                span,
                format!(
                    "a {} identifier `{k}` is not allowed here in {context}",
                    v.kind()
                ),
            );
        }
        let hint = crate::keywords::suggest(k)
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        self.error_at(
            span,
            format!("unknown keyword or undeclared identifier `{k}` in {context}{hint}"),
        )
    }

    /// An object's `photons { target [m] refraction B reflection B collect B
    /// pass_through [B] split_union B }`, over what it had.
    fn parse_object_photons(
        &mut self,
        mut p: luz_scene::ObjectPhotons,
    ) -> PResult<luz_scene::ObjectPhotons> {
        self.expect("{", "after photons")?;
        while let Some((t, k)) = self.next_block_word("expected a photons setting or `}`")? {
            match &*k {
                "target" => {
                    let m = if self.starts_expression()? {
                        self.parse_float()?
                    } else {
                        1.0
                    };
                    p.target = (m > 0.0).then_some(m);
                }
                "refraction" => p.refraction = Some(self.parse_float()? != 0.0),
                "reflection" => p.reflection = Some(self.parse_float()? != 0.0),
                "collect" => p.no_collect = self.parse_float()? == 0.0,
                "pass_through" => p.pass_through = self.parse_optional_bool()?,
                "split_union" => {
                    self.parse_float()?;
                }
                _ => return Err(self.unknown_in(t.span, &k, "photons")),
            }
        }
        Ok(p)
    }

    /// A light's `photons { refraction B reflection B area_light [B] }`.
    fn parse_light_photons(
        &mut self,
        mut p: luz_scene::LightPhotons,
    ) -> PResult<luz_scene::LightPhotons> {
        self.expect("{", "after photons")?;
        while let Some((t, k)) = self.next_block_word("expected a photons setting or `}`")? {
            match &*k {
                "refraction" => p.refraction = Some(self.parse_float()? != 0.0),
                "reflection" => p.reflection = Some(self.parse_float()? != 0.0),
                "area_light" => p.area_light = self.parse_optional_bool()?,
                _ => return Err(self.unknown_in(t.span, &k, "photons")),
            }
        }
        Ok(p)
    }

    /// `on`/`off`/a float after a flag keyword, if one follows.
    pub(crate) fn parse_optional_bool(&mut self) -> PResult<bool> {
        let t = self.peek_token()?.clone();
        let starts = match &t.kind {
            TokenKind::Number(_) => true,
            TokenKind::Punct("(") | TokenKind::Punct("!") => true,
            TokenKind::Ident(n) => {
                matches!(&**n, "on" | "off" | "true" | "false" | "yes" | "no")
                    || matches!(self.lookup(n), Some(Value::Num(n)) if n.dim == 1)
            }
            _ => false,
        };
        if starts {
            Ok(self.parse_float()? != 0.0)
        } else {
            Ok(true)
        }
    }

    /// `translate rotate scale matrix transform` at keyword `k` (already taken).
    pub(crate) fn try_parse_transform(
        &mut self,
        k: &str,
        span: Span,
    ) -> PResult<Option<Transform>> {
        Ok(Some(match k {
            "translate" => Transform::translate(self.parse_vector()?),
            "rotate" => Transform::rotate_degrees(self.parse_vector()?),
            "scale" => {
                let sp = self.peek_token()?.span;
                let mut v = self.parse_vector()?;
                for a in 0..3 {
                    if v[a] == 0.0 {
                        self.warn_once(sp, "scale by 0 changed to 1, as POV-Ray does");
                        v[a] = 1.0;
                    }
                }
                Transform::scale(v).expect("non-zero scale")
            }
            "matrix" => {
                self.expect("<", "after matrix")?;
                let mut vals = Vec::new();
                loop {
                    vals.push(self.parse_float_no_gt()?);
                    if self.eat(">")? {
                        break;
                    }
                    self.comma()?;
                }
                if vals.len() != 12 {
                    return Err(
                        self.error_at(span, format!("matrix needs 12 values, got {}", vals.len()))
                    );
                }
                // POV-Ray's rows are (a b c), (d e f), (g h i), (tx ty tz) acting on row vectors.
                let mut m = Matrix4::IDENTITY;
                for r in 0..4 {
                    for c in 0..3 {
                        m.m[c][r] = vals[r * 3 + c];
                    }
                }
                match Transform::from_matrix(m) {
                    Some(t) => t,
                    None => return Err(self.error_at(span, "singular matrix")),
                }
            }
            "transform" => self.parse_transform_value(span)?,
            _ => return Ok(None),
        }))
    }

    /// `motion { TIME { TRANSFORMATIONS } ... }`: keyframes at increasing times,
    /// each a transformation applied where `motion` stands in the object.
    fn parse_motion(&mut self, span: Span) -> PResult<luz_math::Motion> {
        self.expect("{", "after motion")?;
        let mut keys: Vec<(f64, Transform)> = Vec::new();
        loop {
            if self.eat("}")? {
                break;
            }
            let sp = self.peek_token()?.span;
            let time = self.parse_float()?;
            if let Some(&(prev, _)) = keys.last() {
                if time <= prev {
                    return Err(self.error_at(
                        sp,
                        format!("motion key times must increase: {time} after {prev}"),
                    ));
                }
            }
            self.expect("{", "after the time of a motion key")?;
            let tr = self.parse_transform_body("a motion key")?;
            keys.push((time, tr));
        }
        if keys.is_empty() {
            return Err(self.error_at(
                span,
                "motion needs at least one key: `TIME { transformations }`",
            ));
        }
        luz_math::Motion::new(&keys).map_err(|e| self.error_at(span, e))
    }

    /// `transform { ... }` or `transform Identifier`.
    pub(crate) fn parse_transform_value(&mut self, span: Span) -> PResult<Transform> {
        if !self.peek_is("{")? {
            let t = self.next()?;
            if let TokenKind::Ident(n) = &t.kind {
                if let Some(Value::Transform(tr)) = self.lookup(n) {
                    return Ok(*tr);
                }
            }
            return Err(self.error_at(
                t.span,
                "expected `{` or a transform identifier after `transform`",
            ));
        }
        self.next()?;
        let tr = self.parse_transform_body("transform {}")?;
        let _ = span;
        Ok(tr)
    }

    /// Transformations up to the closing `}` (the `{` already taken): `inverse`,
    /// transform identifiers and `translate rotate scale matrix transform`.
    fn parse_transform_body(&mut self, context: &str) -> PResult<Transform> {
        let mut tr = Transform::IDENTITY;
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => return Ok(tr),
                TokenKind::Ident(k) if &**k == "inverse" => tr = tr.inverted(),
                TokenKind::Ident(k) => {
                    if let Some(Value::Transform(x)) = self.lookup(k) {
                        tr = tr.then(&x);
                    } else if let Some(x) = self.try_parse_transform(k, t.span)? {
                        tr = tr.then(&x);
                    } else {
                        return Err(self.unknown_in(t.span, k, context));
                    }
                }
                _ => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected a transformation or `}}` in {context}, found {}",
                            describe(&t.kind)
                        ),
                    ))
                }
            }
        }
    }

    fn parse_float_no_gt(&mut self) -> PResult<f64> {
        // Inside `matrix < >`, `>` closes.
        let sp = self.peek_token()?.span;
        match self.parse_expression_no_gt()? {
            Value::Num(n) if n.dim == 1 => Ok(n.c[0]),
            other => Err(self.error_at(sp, format!("expected a float, found a {}", other.kind()))),
        }
    }

    /// The body of `prism` after `{`: sweep and spline kinds, the heights, the
    /// points, as POV-Ray 3.7 reads them, into closed outlines.
    fn parse_prism(&mut self) -> PResult<Shape> {
        let (mut conic, mut spline) = (false, "linear_spline");
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            match &**k {
                "linear_sweep" => conic = false,
                "conic_sweep" => conic = true,
                "linear_spline" | "quadratic_spline" | "cubic_spline" | "bezier_spline" => {
                    spline = match &**k {
                        "linear_spline" => "linear_spline",
                        "quadratic_spline" => "quadratic_spline",
                        "cubic_spline" => "cubic_spline",
                        _ => "bezier_spline",
                    }
                }
                _ => break,
            }
            self.next()?;
        }
        let h0 = self.parse_float()?;
        self.comma()?;
        let h1 = self.parse_float()?;
        self.comma()?;
        let nsp = self.peek_token()?.span;
        let n = self.parse_float()?;
        let min = match spline {
            "linear_spline" => 3.0,
            "quadratic_spline" => 5.0,
            _ => 4.0,
        };
        if !(min..=1e7).contains(&n) || n.fract() != 0.0 {
            return Err(self.error_at(
                nsp,
                format!("a prism with a {spline} needs a whole number of at least {min} points, found {n}"),
            ));
        }
        let mut p = Vec::with_capacity(n as usize);
        for _ in 0..n as usize {
            self.comma()?;
            p.push(self.parse_uv()?);
        }
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-10 && (a.1 - b.1).abs() < 1e-10;
        let too_few = |p: &Self| {
            p.error_at(
                nsp,
                format!("too few points in the prism's {spline} (is each outline closed, with its control points?)"),
            )
        };
        let mut curves = Vec::new();
        let count = p.len();
        let mut first = if spline == "linear_spline" {
            p[0]
        } else {
            p[1]
        };
        let mut i = 0;
        while i + 1 < count {
            let (i1, i2, i3) = (i + 1, i + 2, i + 3);
            match spline {
                "linear_spline" => {
                    curves.push(spline_piece(spline, &p, i));
                    if close(p[i1], first) {
                        i += 1;
                        if i + 1 < count {
                            first = p[i + 1];
                        }
                    }
                }
                "quadratic_spline" => {
                    if i2 >= count {
                        return Err(too_few(self));
                    }
                    curves.push(spline_piece(spline, &p, i));
                    if close(p[i2], first) {
                        i += 2;
                        if i + 2 < count {
                            first = p[i + 2];
                        }
                    }
                }
                "cubic_spline" => {
                    if i3 >= count {
                        return Err(too_few(self));
                    }
                    curves.push(spline_piece(spline, &p, i));
                    if close(p[i2], first) {
                        i += 3;
                        if i + 2 < count {
                            first = p[i + 2];
                        }
                    }
                }
                _ => {
                    if i3 >= count {
                        return Err(too_few(self));
                    }
                    curves.push(spline_piece(spline, &p, i));
                    i += 3;
                }
            }
            i += 1;
        }
        // POV-Ray closes a linear outline left open, with a warning.
        if spline == "linear_spline" {
            let last = p[count - 1];
            if let Some(end) = curves.last().map(|c| c.at(1.0)) {
                if close(end, last) && !close(last, first) {
                    curves.push(Curve2::line(last, first));
                    self.warn_once(
                        nsp,
                        "a linear prism's outline was not closed: closed, as POV-Ray does",
                    );
                }
            }
        }
        // Chain the curves into contours where one ends at the next one's start.
        let mut contours: Vec<Vec<Curve2>> = Vec::new();
        for c in curves {
            let starts_new = contours
                .last()
                .and_then(|k| k.last())
                .is_none_or(|prev| !close(prev.at(1.0), c.at(0.0)));
            if starts_new {
                contours.push(Vec::new());
            }
            contours.last_mut().expect("pushed").push(c);
        }
        let heights = (h0.min(h1), h0.max(h1));
        if heights.0 == heights.1 {
            return Ok(Shape::Empty);
        }
        Ok(Shape::Sweep(Arc::new(SweepData {
            regions: vec![Region2 { contours }],
            axis: 1,
            heights,
            conic,
            open: false,
        })))
    }

    /// The body of `blob` after `{`: the threshold and the components (old
    /// `component S, R, <C>` and new `sphere { }` / `cylinder { }` with their
    /// transforms), up to the blob's own modifiers.
    /// The body of `height_field` after `{`, up to its object modifiers: the
    /// heights from an image file or from a function on a grid, then `smooth`,
    /// `water_level` and `hierarchy`.
    fn parse_height_field(&mut self) -> PResult<Shape> {
        let t = self.peek_token()?.clone();
        let (columns, rows, top_first) = if self.eat_keyword("function")? {
            let sp = self.peek_token()?.span;
            let w = (self.parse_float()? + 0.5).floor();
            self.comma()?;
            let h = (self.parse_float()? + 0.5).floor();
            if !(2.0..=65536.0).contains(&w) || !(2.0..=65536.0).contains(&h) || w * h > 1.0e8 {
                return Err(self.error_at(
                    sp,
                    format!("a height field's function grid is 2 to 65536 points a side (and at most 10^8 in all), found {w} × {h}"),
                ));
            }
            let (w, h) = (w as usize, h as usize);
            self.expect("{", "after the function's grid size")?;
            let f = self.parse_function_body()?;
            let host: std::sync::Arc<dyn luz_scene::func::Host + Send + Sync> =
                match &self.options.functions {
                    Some(h) => h.clone(),
                    None => std::sync::Arc::new(luz_scene::func::NoHost),
                };
            // POV-Ray samples the function into a 16-bit image (x and y over
            // [0, 1], z = 0), then reads heights from it as from a file.
            let q16 = |v: f64| ((v as f32) * 65535.0f32) as i64 as u16;
            let unit = |n: u16| f32::from(n) / 65535.0;
            let mut heights = Vec::with_capacity(w * h);
            for i in 0..h {
                let y = i as f64 / (h - 1) as f64;
                for j in 0..w {
                    let x = j as f64 / (w - 1) as f64;
                    let height = match &f {
                        crate::function::Function::Float { program, .. } => {
                            luz_image::grey_height(unit(q16(program.eval(&[x, y, 0.0], &*host))))
                        }
                        crate::function::Function::Vector(src) => {
                            let v = luz_scene::func::source_value(src, &[x, y, 0.0], &*host);
                            let [r, g, b] = [v[0], v[1], v[2]].map(|c| f64::from(unit(q16(c))));
                            ((0.297 * r + 0.589 * g + 0.114 * b) * 65535.0) as i64 as u16
                        }
                    };
                    heights.push(height);
                }
            }
            (w, h, heights)
        } else {
            let mut format = None;
            let mut pot = false;
            if let TokenKind::Ident(k) = &t.kind {
                if let Some(f) = luz_image::TextureFormat::from_keyword(k) {
                    self.next()?;
                    format = Some(f);
                } else if &**k == "pot" {
                    self.next()?;
                    pot = true;
                } else if matches!(&**k, "iff" | "tiff" | "sys") {
                    return Err(self.error_at(
                        t.span,
                        format!("`{k}` height field images are not read by luz (png, gif, pot, tga, ppm, pgm, jpeg, bmp, hdr and exr are)"),
                    ));
                }
            }
            let name_span = self.peek_token()?.span;
            let name = self.parse_string()?;
            let Some(path) = self.find_file(&name, name_span)? else {
                return Err(self.error_at(name_span, format!("cannot find image file \"{name}\"")));
            };
            let read = if pot {
                luz_image::read_pot_heights(&path)
            } else {
                luz_image::read_height_image(&path, format)
            };
            let img = read.map_err(|e| {
                self.error_at(
                    name_span,
                    format!("cannot read height field image \"{name}\": {e}"),
                )
            })?;
            (img.width, img.height, img.heights)
        };
        // Grid row z = 0 is the image's bottom row.
        let mut heights = Vec::with_capacity(top_first.len());
        for z in 0..rows {
            let row = rows - 1 - z;
            heights.extend_from_slice(&top_first[row * columns..(row + 1) * columns]);
        }
        let mut hf = luz_scene::HeightFieldData {
            columns,
            rows,
            heights,
            water_level: 0.0,
            smooth: false,
            prepared: Default::default(),
        };
        loop {
            if self.eat_keyword("smooth")? {
                hf.smooth = true;
            } else if self.eat_keyword("water_level")? {
                let mut w = self.parse_float()?;
                if self.version_given && self.version < 2.0 {
                    w /= 256.0;
                }
                hf.water_level = w;
            } else if self.eat_keyword("hierarchy")? {
                if self.starts_float()? {
                    self.parse_float()?;
                }
            } else {
                break;
            }
        }
        Ok(Shape::HeightField(Arc::new(hf)))
    }

    /// `function { ... }` that gives a number (an isosurface's, a
    /// parametric's): `expected` says what should come otherwise, `whose`
    /// names the function's owner.
    fn parse_number_function(
        &mut self,
        expected: &str,
        whose: &str,
    ) -> PResult<Arc<luz_scene::func::Program>> {
        let t = self.next()?;
        if !matches!(&t.kind, TokenKind::Ident(k) if &**k == "function") {
            return Err(self.error_at(t.span, format!("{expected}, found {}", describe(&t.kind))));
        }
        self.expect("{", "after function")?;
        let f = self.parse_function_body()?;
        match f.program() {
            Some(p) => Ok(p.clone()),
            None => Err(self.error_at(
                t.span,
                format!("{whose} function must give a number (a pigment, transform or spline function needs a member such as `.x`)"),
            )),
        }
    }

    /// The body of `isosurface` after `{`, up to its object modifiers.
    fn parse_isosurface(&mut self, span: Span) -> PResult<Shape> {
        let function = self.parse_number_function(
            "an isosurface starts with `function { ... }`",
            "an isosurface's",
        )?;
        let mut iso = luz_scene::IsosurfaceData {
            function,
            container: luz_scene::Container::Box {
                min: Vec3::splat(-1.0),
                max: Vec3::splat(1.0),
            },
            threshold: 0.0,
            accuracy: 0.001,
            max_gradient: 1.1,
            max_trace: 1,
            evaluate: None,
            open: false,
        };
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            match &**k {
                "contained_by" => {
                    self.next()?;
                    if let Some(c) = self.parse_contained_by("an isosurface")? {
                        iso.container = c;
                    }
                }
                "threshold" => {
                    self.next()?;
                    iso.threshold = self.parse_float()?;
                }
                "accuracy" => {
                    self.next()?;
                    iso.accuracy = self.parse_float()?;
                    if iso.accuracy.is_nan() || iso.accuracy <= 0.0 {
                        self.warn_scene(
                            t.span,
                            "isosurface `accuracy` is not positive: using 0.001, as POV-Ray does",
                        );
                        iso.accuracy = 0.001;
                    }
                }
                "max_gradient" => {
                    self.next()?;
                    iso.max_gradient = self.parse_float()?;
                    if iso.max_gradient.is_nan() || iso.max_gradient <= 0.0 {
                        self.warn_scene(
                            t.span,
                            "isosurface `max_gradient` is not positive: using 1.1, as POV-Ray does",
                        );
                        iso.max_gradient = 1.1;
                    }
                }
                "max_trace" => {
                    self.next()?;
                    iso.max_trace = self.parse_float()?.clamp(1.0, 10.0) as u32;
                }
                "all_intersections" => {
                    self.next()?;
                    iso.max_trace = 10;
                }
                "evaluate" => {
                    self.next()?;
                    let a = self.parse_float()?;
                    self.comma()?;
                    let b = self.parse_float()?;
                    self.comma()?;
                    let c = self.parse_float()?;
                    iso.evaluate = Some([a, b, c]);
                }
                "open" => {
                    self.next()?;
                    iso.open = true;
                }
                _ => break,
            }
        }
        let _ = span;
        Ok(Shape::Isosurface(Arc::new(iso)))
    }

    /// The block of `contained_by` (after the keyword): a box or a sphere,
    /// or `None` when empty. `what` names the object in errors.
    fn parse_contained_by(&mut self, what: &str) -> PResult<Option<luz_scene::Container>> {
        self.expect("{", "after contained_by")?;
        let c = self.next()?;
        let container = match &c.kind {
            TokenKind::Ident(k) if &**k == "box" => {
                self.expect("{", "after box")?;
                let a = self.parse_vector()?;
                self.comma()?;
                let b = self.parse_vector()?;
                self.expect("}", "to close the box")?;
                Some(luz_scene::Container::Box {
                    min: a.min(b),
                    max: a.max(b),
                })
            }
            TokenKind::Ident(k) if &**k == "sphere" => {
                self.expect("{", "after sphere")?;
                let center = self.parse_vector()?;
                self.comma()?;
                let radius = self.parse_float()?;
                self.expect("}", "to close the sphere")?;
                Some(luz_scene::Container::Sphere { center, radius })
            }
            TokenKind::Punct("}") => {
                self.unget(c.clone());
                None
            }
            other => {
                return Err(self.error_at(
                    c.span,
                    format!(
                        "{what} is contained by a `box` or a `sphere`, found {}",
                        describe(other)
                    ),
                ))
            }
        };
        self.expect("}", "to close contained_by")?;
        Ok(container)
    }

    /// `parametric { function { x(u, v) }, function { y }, function { z }
    /// <u1, v1>, <u2, v2> [contained_by { }] [accuracy] [max_gradient]
    /// [precompute depth, x, y, z] }`, after the opening brace.
    fn parse_parametric(&mut self) -> PResult<Shape> {
        let mut functions = Vec::with_capacity(3);
        for axis in ["x", "y", "z"] {
            if axis != "x" {
                self.comma()?;
            }
            functions.push(self.parse_number_function(
                &format!("a parametric's {axis} is `function {{ ... }}` of u and v"),
                "a parametric's",
            )?);
        }
        let a = self.parse_vector()?;
        self.comma()?;
        let b = self.parse_vector()?;
        let mut data = luz_scene::ParametricData {
            functions: [
                functions[0].clone(),
                functions[1].clone(),
                functions[2].clone(),
            ],
            uv_min: [a.x.min(b.x), a.y.min(b.y)],
            uv_max: [a.x.max(b.x), a.y.max(b.y)],
            container: luz_scene::Container::Box {
                min: Vec3::splat(-1.0),
                max: Vec3::splat(1.0),
            },
            accuracy: 0.001,
            max_gradient: 1.0,
        };
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            match &**k {
                "contained_by" => {
                    self.next()?;
                    if let Some(c) = self.parse_contained_by("a parametric")? {
                        data.container = c;
                    }
                }
                "accuracy" => {
                    self.next()?;
                    let a = self.parse_float()?;
                    if !(a > 0.0 && a.is_finite()) {
                        return Err(
                            self.error_at(t.span, "a parametric's accuracy must be positive")
                        );
                    }
                    data.accuracy = a;
                }
                "max_gradient" => {
                    self.next()?;
                    data.max_gradient = self.parse_float()?;
                }
                "precompute" => {
                    // POV-Ray's table of bounds (a speed-up): read and not needed.
                    self.next()?;
                    self.parse_float()?;
                    for axis in ["x", "y", "z"] {
                        self.comma()?;
                        if matches!(&self.peek_token()?.kind, TokenKind::Ident(n) if &**n == axis) {
                            self.next()?;
                        }
                    }
                }
                _ => break,
            }
        }
        Ok(Shape::Parametric(Arc::new(data)))
    }

    fn parse_blob(&mut self) -> PResult<Shape> {
        let mut threshold = 1.0;
        let mut elements = Vec::new();
        let mut textures = Vec::new();
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            match &**k {
                "threshold" => {
                    self.next()?;
                    threshold = self.parse_float()?;
                }
                "component" => {
                    self.next()?;
                    let strength = self.parse_float()?;
                    self.comma()?;
                    let radius = self.parse_float()?;
                    self.comma()?;
                    let c = self.parse_vector()?;
                    elements.push(BlobElement {
                        cylinder: None,
                        radius,
                        strength,
                        transform: Transform::translate(c),
                        texture: None,
                    });
                }
                "sphere" | "cylinder" => {
                    let k = k.clone();
                    self.next()?;
                    self.expect("{", &format!("after `{k}` in a blob"))?;
                    let a = self.parse_vector()?;
                    self.comma()?;
                    let (cylinder, frame) = if &*k == "cylinder" {
                        let b = self.parse_vector()?;
                        self.comma()?;
                        let axis = b - a;
                        let len = axis.length();
                        if len < 1e-10 {
                            return Err(self.error_at(
                                t.span,
                                "a blob's cylinder has its two ends at the same point",
                            ));
                        }
                        let w = axis / len;
                        let u = if w.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
                        let u = (u - w * u.dot(w)).normalize();
                        let v = w.cross(u);
                        let m = Matrix4 {
                            m: [
                                [u.x, v.x, w.x, a.x],
                                [u.y, v.y, w.y, a.y],
                                [u.z, v.z, w.z, a.z],
                                [0.0, 0.0, 0.0, 1.0],
                            ],
                        };
                        (
                            Some(len),
                            Transform::from_matrix(m).unwrap_or(Transform::translate(a)),
                        )
                    } else {
                        (None, Transform::translate(a))
                    };
                    let radius = self.parse_float()?;
                    self.comma()?;
                    let _ = self.eat_keyword("strength")?;
                    let strength = self.parse_float()?;
                    let mut transform = frame;
                    // The component's own texture, read as an object's (a second
                    // one layers on top; pigment, normal and finish change it),
                    // and moved by the transforms that follow it.
                    let mut own = new_obj(Shape::Empty);
                    while let Some((t2, w)) = self.next_block_word(&format!(
                        "expected a transform, a texture or `}}` in a blob's {k}"
                    ))? {
                        if let Some(tr) = self.try_parse_transform(&w, t2.span)? {
                            transform = transform.then(&tr);
                            if let Some(tex) = &mut own.object.texture {
                                transform_texture(Arc::make_mut(tex), &tr);
                            }
                            continue;
                        }
                        match &*w {
                            "texture" | "pigment" | "normal" | "finish" => {
                                self.unget(t2.clone());
                                self.parse_object_texture(&mut own)?;
                            }
                            _ => {
                                return Err(self.unknown_in(t2.span, &w, &format!("a blob's {k}")))
                            }
                        }
                    }
                    let texture = own.object.texture.map(|tex| {
                        textures.push((*tex).clone());
                        (textures.len() - 1) as u32
                    });
                    elements.push(BlobElement {
                        cylinder,
                        radius,
                        strength,
                        transform,
                        texture,
                    });
                }
                _ => break,
            }
        }
        Ok(Shape::Blob(Arc::new(BlobData {
            threshold,
            elements,
            textures,
        })))
    }

    /// The spline kind keyword, if one comes next.
    fn spline_kind(&mut self) -> PResult<Option<&'static str>> {
        for k in [
            "linear_spline",
            "quadratic_spline",
            "cubic_spline",
            "bezier_spline",
        ] {
            if self.eat_keyword(k)? {
                return Ok(Some(k));
            }
        }
        Ok(None)
    }

    /// The body of `lathe` after `{`: the spline kind and its points, into
    /// POV-Ray's pieces (every consecutive run of points; Bézier by fours).
    fn parse_lathe(&mut self) -> PResult<Shape> {
        let spline = self.spline_kind()?.unwrap_or("linear_spline");
        let nsp = self.peek_token()?.span;
        let n = self.parse_float()?;
        let min = match spline {
            "linear_spline" => 2.0,
            "quadratic_spline" => 3.0,
            _ => 4.0,
        };
        if !(min..=1e7).contains(&n) || n.fract() != 0.0 {
            return Err(self.error_at(
                nsp,
                format!("a lathe with a {spline} needs a whole number of at least {min} points, found {n}"),
            ));
        }
        let mut p = Vec::with_capacity(n as usize);
        for _ in 0..n as usize {
            self.comma()?;
            p.push(self.parse_uv()?);
        }
        let count = p.len();
        let pieces: Vec<Curve2> = match spline {
            "linear_spline" => (0..count - 1)
                .map(|i| spline_piece(spline, &p, i))
                .collect(),
            "quadratic_spline" => (0..count - 2)
                .map(|i| spline_piece(spline, &p, i))
                .collect(),
            "cubic_spline" => (0..count - 3)
                .map(|i| spline_piece(spline, &p, i))
                .collect(),
            _ => {
                if count % 4 != 0 {
                    return Err(self.error_at(
                        nsp,
                        format!("a lathe's bezier_spline takes points in fours, found {count}"),
                    ));
                }
                (0..count / 4)
                    .map(|k| spline_piece(spline, &p, 4 * k))
                    .collect()
            }
        };
        Ok(Shape::Lathe(Arc::new(pieces)))
    }

    /// The body of `sor` after `{`: the number of points and the points
    /// (POV-Ray's rules: at least four, no negative radius, the heights
    /// increasing from the second point to the second last, and the first and
    /// last points not level with the third and third last).
    fn parse_sor(&mut self) -> PResult<Shape> {
        let nsp = self.peek_token()?.span;
        let n = self.parse_float()?;
        if !(4.0..=1e7).contains(&n) || n.fract() != 0.0 {
            return Err(self.error_at(
                nsp,
                format!("a sor needs a whole number of at least 4 points, found {n}"),
            ));
        }
        let n = n as usize;
        let mut points: Vec<(f64, f64)> = Vec::with_capacity(n);
        for i in 0..n {
            self.comma()?;
            let sp = self.peek_token()?.span;
            let (r, y) = self.parse_uv()?;
            if r < 0.0 {
                return Err(self.error_at(
                    sp,
                    format!("a sor's radii must not be negative, found <{r}, {y}>"),
                ));
            }
            if i > 1 && i < n - 1 && y <= points[i - 1].1 {
                return Err(self.error_at(
                    sp,
                    format!(
                        "a sor's heights must increase from its second point to its second last, found {y} after {}",
                        points[i - 1].1
                    ),
                ));
            }
            if (i == 2 && y == points[0].1) || (i == n - 1 && y == points[n - 3].1) {
                let which = if i == 2 { "first" } else { "last" };
                return Err(self.error_at(
                    sp,
                    format!("a sor's {which} point is level with the point two along, which leaves its end no slope"),
                ));
            }
            points.push((r, y));
        }
        let open = self.eat_keyword("open")?;
        Ok(Shape::Sor(Arc::new(SorData { points, open })))
    }

    /// The body of `ovus` after `{`: the bottom and top radii, then POV-Ray
    /// 3.8's `radius` (of the joining circle), `distance` (of the top
    /// sphere's centre) and `precision` (accepted; the roots are found by
    /// Sturm sequences). As POV-Ray 3.7 does, an ovus whose top radius is at
    /// least twice its bottom one is the top sphere.
    fn parse_ovus(&mut self) -> PResult<Shape> {
        let sp = self.peek_token()?.span;
        let bottom = self.parse_float()?;
        self.comma()?;
        let tsp = self.peek_token()?.span;
        let top = self.parse_float()?;
        if !(bottom >= 0.0 && top >= 0.0 && bottom.is_finite() && top.is_finite()) {
            return Err(self.error_at(
                sp,
                format!("an ovus's radii must not be negative, found {bottom}, {top}"),
            ));
        }
        let (mut radius, mut distance) = (None, None);
        loop {
            let at = self.peek_token()?.span;
            if self.eat_keyword("radius")? {
                radius = Some((self.parse_float()?, at));
            } else if self.eat_keyword("distance")? {
                distance = Some((self.parse_float()?, at));
            } else if self.eat_keyword("precision")? {
                self.parse_float()?;
            } else {
                break;
            }
        }
        if radius.is_none() && distance.is_none() {
            if top >= 2.0 * bottom {
                self.warn_scene(
                    tsp,
                    format!("an ovus whose top radius ({top}) is at least twice its bottom one ({bottom}) is a sphere; made one, as POV-Ray does"),
                );
                return Ok(Shape::Sphere {
                    center: Vec3::new(0.0, bottom, 0.0),
                    radius: top,
                });
            }
            let radius = 2.0 * bottom.max(top);
            if luz_scene::ovus_joint(bottom, top, bottom, radius).is_none() {
                // No top sphere (radius 0): the bottom sphere alone.
                return Ok(Shape::Sphere {
                    center: Vec3::ZERO,
                    radius: bottom,
                });
            }
            return Ok(Shape::Ovus {
                bottom,
                top,
                distance: bottom,
                radius,
            });
        }
        if bottom.is_nan() || bottom <= 0.0 {
            return Err(self.error_at(
                sp,
                "an ovus with a `radius` or `distance` needs a bottom radius above 0",
            ));
        }
        let (distance, dsp) = distance.unwrap_or((bottom, sp));
        let (radius, rsp) = radius.unwrap_or((2.0 * bottom.max(top), sp));
        if distance.is_nan() || distance < bottom {
            return Err(self.error_at(
                dsp,
                format!(
                    "an ovus's distance ({distance}) must be at least its bottom radius ({bottom})"
                ),
            ));
        }
        if radius.is_nan() || 2.0 * radius < top + bottom + distance {
            return Err(self.error_at(
                rsp,
                format!(
                    "an ovus's joining radius ({radius}) must be at least half the sum of its radii and distance ({})",
                    0.5 * (top + bottom + distance)
                ),
            ));
        }
        if luz_scene::ovus_joint(bottom, top, distance, radius).is_none() {
            return Err(self.error_at(
                rsp,
                format!("a circle of radius {radius} cannot join this ovus's spheres"),
            ));
        }
        Ok(Shape::Ovus {
            bottom,
            top,
            distance,
            radius,
        })
    }

    /// The body of `lemon` after `{`: apex, its radius, base, its radius and
    /// the inner radius (raised, with a warning, to the least that reaches
    /// both rims), then `open`.
    fn parse_lemon(&mut self) -> PResult<Shape> {
        let asp = self.peek_token()?.span;
        let apex = self.parse_vector()?;
        self.comma()?;
        let radius = |p: &mut Self| -> PResult<f64> {
            let sp = p.peek_token()?.span;
            let r = p.parse_float()?;
            if !(r >= 0.0 && r.is_finite()) {
                return Err(p.error_at(
                    sp,
                    format!("a lemon's radii must not be negative, found {r}"),
                ));
            }
            Ok(r)
        };
        let apex_radius = radius(self)?;
        self.comma()?;
        let base = self.parse_vector()?;
        self.comma()?;
        let base_radius = radius(self)?;
        self.comma()?;
        let isp = self.peek_token()?.span;
        let mut inner_radius = radius(self)?;
        let len = (apex - base).length();
        if !(len > 1e-10 && len.is_finite()) {
            return Err(self.error_at(asp, "a lemon's apex and base must be apart"));
        }
        let least = luz_scene::lemon_least_inner_radius(apex_radius / len, base_radius / len) * len;
        if inner_radius < least {
            self.warn_scene(
                isp,
                format!("a lemon's inner radius {inner_radius} is too small to reach both rims; raised to {least}, as POV-Ray does"),
            );
            inner_radius = least;
        }
        let open = self.eat_keyword("open")?;
        Ok(Shape::Lemon {
            apex,
            apex_radius,
            base,
            base_radius,
            inner_radius,
            open,
        })
    }

    /// The body of `bicubic_patch` after `{`: its keywords (or POV-Ray's old
    /// leading numbers: type, flatness for types 2 and 3, u and v steps), then
    /// exactly 16 control points. `span` is the keyword's, where a missing
    /// type is reported.
    fn parse_bicubic_patch(&mut self, span: Span) -> PResult<Shape> {
        let mut patch_type: Option<(f64, Span)> = None;
        let (mut u_steps, mut v_steps) = (0.0, 0.0);
        let mut flatness = 0.0;
        let mut uv_vectors = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        loop {
            let t = self.peek_token()?.clone();
            let word = match &t.kind {
                TokenKind::Ident(w) => w.clone(),
                TokenKind::Number(_) if patch_type.is_none() => {
                    self.warn_scene(
                        t.span,
                        "a bicubic_patch's parameters should be given by keywords (type, flatness, u_steps, v_steps)",
                    );
                    let ty = self.parse_float()?;
                    patch_type = Some((ty, t.span));
                    self.comma()?;
                    flatness = if ty == 2.0 || ty == 3.0 {
                        let f = self.parse_float()?;
                        self.comma()?;
                        f
                    } else {
                        0.1
                    };
                    u_steps = self.parse_float()?;
                    self.comma()?;
                    v_steps = self.parse_float()?;
                    break;
                }
                _ => break,
            };
            match &*word {
                "type" => {
                    self.next()?;
                    let sp = self.peek_token()?.span;
                    patch_type = Some((self.parse_float()?, sp));
                }
                "flatness" => {
                    self.next()?;
                    flatness = self.parse_float()?;
                }
                "u_steps" => {
                    self.next()?;
                    u_steps = self.parse_float()?;
                }
                "v_steps" => {
                    self.next()?;
                    v_steps = self.parse_float()?;
                }
                "accuracy" => {
                    // POV-Ray reads it and uses it nowhere.
                    self.next()?;
                    self.parse_float()?;
                }
                "uv_vectors" => {
                    self.next()?;
                    for (k, uv) in uv_vectors.iter_mut().enumerate() {
                        if k > 0 {
                            self.comma()?;
                        }
                        *uv = self.parse_uv()?;
                    }
                }
                _ => break,
            }
        }
        let patch_type = match patch_type {
            None => {
                return Err(self.error_at(
                    span,
                    "a bicubic_patch needs its `type` (0 or 1) before its points",
                ))
            }
            Some((ty, sp)) if ty < 0.0 || ty.is_nan() => {
                return Err(
                    self.error_at(sp, format!("a bicubic_patch's type is 0 or 1, found {ty}"))
                )
            }
            Some((ty, sp)) if ty >= 2.0 => {
                self.warn_scene(
                    sp,
                    format!("bicubic_patch type {ty} is no longer supported: type 1 is used, as POV-Ray does"),
                );
                1
            }
            Some((ty, _)) => ty as u8,
        };
        // The points' commas are optional, as everywhere in POV-Ray: the list
        // has ended where the block or a modifier begins.
        let ends_points = |kind: &TokenKind| match kind {
            TokenKind::Punct(p) => *p == "}",
            TokenKind::Ident(w) => PATCH_POINTS_END.contains(&&**w),
            _ => false,
        };
        let mut points = [[Vec3::ZERO; 4]; 4];
        for k in 0..16 {
            self.comma()?;
            let t = self.peek_token()?.clone();
            if ends_points(&t.kind) {
                return Err(self.error_at(
                    t.span,
                    format!("a bicubic_patch takes 16 control points, found {k}"),
                ));
            }
            points[k / 4][k % 4] = self.parse_vector()?;
        }
        self.comma()?;
        if self.peek_is("<")? {
            let t = self.peek_token()?.clone();
            return Err(self.error_at(
                t.span,
                "a bicubic_patch takes 16 control points, found more",
            ));
        }
        // POV-Ray takes the steps as whole numbers; luz halves at most
        // MAX_PATCH_STEPS times (4^steps pieces).
        let steps = |p: &mut Self, s: f64| -> u32 {
            let s = if s.is_nan() { 0.0 } else { s.trunc().max(0.0) };
            if s > MAX_PATCH_STEPS as f64 {
                p.warn_once(
                    span,
                    format!("a bicubic_patch is subdivided at most {MAX_PATCH_STEPS} times along u and v by luz"),
                );
                MAX_PATCH_STEPS
            } else {
                s as u32
            }
        };
        let u_steps = steps(self, u_steps);
        let v_steps = steps(self, v_steps);
        Ok(Shape::BicubicPatch(Arc::new(BicubicPatchData {
            points,
            patch_type,
            u_steps,
            v_steps,
            flatness,
            uv_vectors,
        })))
    }

    /// The body of `sphere_sweep` after `{`: the spline, the number of
    /// spheres, each sphere's centre and radius, and an optional `tolerance`.
    fn parse_sphere_sweep(&mut self) -> PResult<Shape> {
        let t = self.peek_token()?.clone();
        let spline = if self.eat_keyword("linear_spline")? {
            SweepSpline::Linear
        } else if self.eat_keyword("cubic_spline")? {
            SweepSpline::CatmullRom
        } else if self.eat_keyword("b_spline")? {
            SweepSpline::BSpline
        } else {
            return Err(self.error_at(
                t.span,
                format!(
                    "a sphere_sweep starts with its spline: linear_spline, cubic_spline or b_spline, found {}",
                    describe(&t.kind)
                ),
            ));
        };
        self.comma()?;
        let nsp = self.peek_token()?.span;
        let n = self.parse_float()?;
        let (min, name) = match spline {
            SweepSpline::Linear => (2.0, "linear_spline"),
            SweepSpline::CatmullRom => (4.0, "cubic_spline"),
            SweepSpline::BSpline => (4.0, "b_spline"),
        };
        if !(min..=1e7).contains(&n) || n.fract() != 0.0 {
            return Err(self.error_at(
                nsp,
                format!("a sphere_sweep with a {name} needs a whole number of at least {min} spheres, found {n}"),
            ));
        }
        let mut spheres = Vec::with_capacity(n as usize);
        for _ in 0..n as usize {
            self.comma()?;
            let c = self.parse_vector()?;
            self.comma()?;
            let r = self.parse_float()?;
            spheres.push((c, r));
        }
        let tolerance = if self.eat_keyword("tolerance")? {
            self.parse_float()?
        } else {
            1e-6
        };
        Ok(Shape::SphereSweep(Arc::new(SphereSweepData {
            spline,
            spheres,
            tolerance,
        })))
    }

    /// The body of `quadric`, `cubic`, `quartic`, `poly` or `polynomial`.
    fn parse_poly(&mut self, k: &str, span: Span) -> PResult<PovObject> {
        let mut terms = Vec::new();
        let order = match k {
            "quadric" => {
                let sq = self.parse_vector()?;
                self.comma()?;
                let mixed = self.parse_vector()?;
                self.comma()?;
                let lin = self.parse_vector()?;
                self.comma()?;
                let c = self.parse_float()?;
                let powers: [[u8; 3]; 10] = [
                    [2, 0, 0],
                    [0, 2, 0],
                    [0, 0, 2],
                    [1, 1, 0],
                    [1, 0, 1],
                    [0, 1, 1],
                    [1, 0, 0],
                    [0, 1, 0],
                    [0, 0, 1],
                    [0, 0, 0],
                ];
                let cs = [
                    sq.x, sq.y, sq.z, mixed.x, mixed.y, mixed.z, lin.x, lin.y, lin.z, c,
                ];
                for (p, c) in powers.into_iter().zip(cs) {
                    terms.push(PolyTerm { powers: p, c });
                }
                2
            }
            "polynomial" => {
                let sp = self.peek_token()?.span;
                let n = self.parse_float()?;
                let order = poly_order(self, n, sp)?;
                self.comma()?;
                loop {
                    let t = self.peek_token()?.clone();
                    if !matches!(&t.kind, TokenKind::Ident(w) if &**w == "xyz") {
                        break;
                    }
                    self.next()?;
                    self.expect("(", "after `xyz`")?;
                    let mut powers = [0u8; 3];
                    for (i, p) in powers.iter_mut().enumerate() {
                        if i > 0 {
                            self.comma()?;
                        }
                        let sp = self.peek_token()?.span;
                        let v = self.parse_float()?;
                        if !(0.0..=order as f64).contains(&v) || v.fract() != 0.0 {
                            return Err(self.error_at(
                                sp,
                                format!("a power of a polynomial of order {order} is a whole number from 0 to {order}, found {v}"),
                            ));
                        }
                        *p = v as u8;
                    }
                    self.expect(")", "to close `xyz(`")?;
                    if powers.iter().map(|&p| p as u32).sum::<u32>() > order {
                        return Err(self.error_at(
                            t.span,
                            format!("a term of degree above the polynomial's order {order}"),
                        ));
                    }
                    self.expect(":", "after `xyz(...)`")?;
                    let c = self.parse_float()?;
                    terms.retain(|t: &PolyTerm| t.powers != powers);
                    terms.push(PolyTerm { powers, c });
                    if !self.eat(",")? {
                        break;
                    }
                }
                order
            }
            _ => {
                let order = match k {
                    "cubic" => 3,
                    "quartic" => 4,
                    _ => {
                        let sp = self.peek_token()?.span;
                        let n = self.parse_float()?;
                        self.comma()?;
                        poly_order(self, n, sp)?
                    }
                };
                let sp = self.peek_token()?.span;
                self.expect("<", &format!("to open the coefficients of `{k}`"))?;
                let cs = self.vector_components()?;
                let powers = PolyData::pov_order(order);
                if cs.len() != powers.len() {
                    return Err(self.error_at(
                        sp,
                        format!(
                            "a {k} of order {order} has {} coefficients, found {}",
                            powers.len(),
                            cs.len()
                        ),
                    ));
                }
                for (p, c) in powers.into_iter().zip(cs) {
                    terms.push(PolyTerm { powers: p, c });
                }
                order
            }
        };
        terms.retain(|t| t.c != 0.0);
        if terms.iter().any(|t| !t.c.is_finite()) {
            return Err(self.error_at(span, format!("a {k} with a coefficient that is not finite")));
        }
        Ok(new_obj(Shape::Poly(Arc::new(PolyData {
            order,
            terms,
            sturm: false,
        }))))
    }

    fn parse_polygon(&mut self, span: Span) -> PResult<PovObject> {
        let n = self.parse_float()?;
        if !(3.0..=1e7).contains(&n) {
            return Err(self.error_at(span, format!("a polygon needs at least 3 points, got {n}")));
        }
        let mut pts = Vec::with_capacity(n as usize);
        for _ in 0..n as usize {
            self.eat(",")?;
            pts.push(self.parse_num()?.promote(3).to_vec3());
        }
        // Sub-polygons close by repeating their first point (POV-Ray's rule).
        let mut loops: Vec<Vec<Vec3>> = Vec::new();
        let mut cur: Vec<Vec3> = Vec::new();
        for p in pts {
            if let Some(&first) = cur.first() {
                if cur.len() > 1 && (p - first).length() < 1e-10 {
                    loops.push(std::mem::take(&mut cur));
                    continue;
                }
            }
            cur.push(p);
        }
        if cur.len() >= 3 {
            self.warn_at(
                span,
                "polygon's last sub-polygon is not closed: closed automatically",
            );
            loops.push(cur);
        }
        loops.retain(|l| l.len() >= 3);
        if loops.is_empty() {
            return Err(self.error_at(span, "polygon has no sub-polygon of 3 or more points"));
        }
        Ok(new_obj(Shape::Polygon { loops }))
    }

    fn parse_triangle_into(&mut self, smooth: bool, m: &mut MeshData) -> PResult<()> {
        if !self.peek_is("{")? {
            // Called after the keyword with `{` not yet taken, or inside a mesh.
        }
        let mut v = [Vec3::ZERO; 3];
        let mut n = [Vec3::ZERO; 3];
        for i in 0..3 {
            if i > 0 {
                self.comma()?;
            }
            v[i] = self.parse_vector()?;
            if smooth {
                self.comma()?;
                n[i] = self.parse_vector()?;
            }
        }
        let base = m.vertices.len() as u32;
        m.vertices.extend_from_slice(&v);
        m.triangles.push([base, base + 1, base + 2]);
        if smooth {
            let nb = m.normals.len() as u32;
            m.normals.extend_from_slice(&n);
            m.normal_indices.push(Some([nb, nb + 1, nb + 2]));
        } else {
            m.normal_indices.push(None);
        }
        m.triangle_textures.push(None);
        Ok(())
    }

    /// The mesh the next token names (peeked, not taken), if it names one.
    fn declared_mesh(&mut self) -> PResult<Option<PovObject>> {
        let TokenKind::Ident(n) = &self.peek_token()?.kind else {
            return Ok(None);
        };
        let n = n.clone();
        Ok(match self.lookup(&n) {
            Some(Value::Object(o)) if matches!(o.object.shape, Shape::Mesh(_)) => {
                Some((*o).clone())
            }
            _ => None,
        })
    }

    fn parse_mesh(&mut self) -> PResult<PovObject> {
        let mut m = MeshData::default();
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            match &**k {
                // luz's extensions: `mesh { obj_file "model.obj" }` and
                // `mesh { ply_file "model.ply" }` add the triangles of a Wavefront OBJ or a
                // PLY file (found like an include file), with their normals and uvs.
                "obj_file" | "ply_file" => {
                    let ply = &**k == "ply_file";
                    self.next()?;
                    let sp = self.peek_token()?.span;
                    let name = self.parse_string()?;
                    let what = if ply { "PLY" } else { "OBJ" };
                    let Some(path) = self.find_file(&name, sp)? else {
                        return Err(
                            self.error_at(sp, format!("cannot find {what} file \"{name}\""))
                        );
                    };
                    let data = if ply {
                        crate::mesh_files::read_ply(&path)
                    } else {
                        crate::mesh_files::read_obj(&path)
                    }
                    .map_err(|e| self.error_at(sp, e))?;
                    crate::mesh_files::append_mesh(&mut m, data);
                }
                "triangle" | "smooth_triangle" => {
                    self.next()?;
                    self.expect("{", "after triangle")?;
                    self.parse_triangle_into(&**k == "smooth_triangle", &mut m)?;
                    // Per-triangle texture.
                    loop {
                        if self.eat("}")? {
                            break;
                        }
                        let t2 = self.next()?;
                        match &t2.kind {
                            TokenKind::Ident(k2) if &**k2 == "texture" => {
                                let tex = self.parse_texture_block(t2.span)?;
                                m.textures.push(tex);
                                let i = (m.textures.len() - 1) as u32;
                                if let Some(last) = m.triangle_textures.last_mut() {
                                    *last = Some(i);
                                }
                            }
                            TokenKind::Ident(k2) if &**k2 == "uv_vectors" => {
                                let mut uv = [[0.0; 2]; 3];
                                for (i, c) in uv.iter_mut().enumerate() {
                                    if i > 0 {
                                        self.comma()?;
                                    }
                                    let (u, v) = self.parse_uv()?;
                                    *c = [u, v];
                                }
                                // This triangle's uvs (a second `uv_vectors` replaces them).
                                let b = m.uvs.len() as u32;
                                m.uvs.extend_from_slice(&uv);
                                m.uv_indices
                                    .resize(m.triangles.len().saturating_sub(1), None);
                                m.uv_indices.push(Some([b, b + 1, b + 2]));
                            }
                            _ => {
                                return Err(self.error_at(
                                    t2.span,
                                    format!(
                                        "expected `texture` or `}}` in a mesh triangle, found {}",
                                        describe(&t2.kind)
                                    ),
                                ))
                            }
                        }
                    }
                }
                "inside_vector" => {
                    self.next()?;
                    m.inside_vector = Some(self.parse_vector()?);
                }
                _ => break,
            }
        }
        if !m.uv_indices.is_empty() {
            m.uv_indices.resize(m.triangles.len(), None);
        }
        Ok(new_obj(Shape::Mesh(Arc::new(m))))
    }

    fn parse_count_list<T>(
        &mut self,
        what: &str,
        mut item: impl FnMut(&mut Parser) -> PResult<T>,
    ) -> PResult<Vec<T>> {
        self.expect("{", &format!("after {what}"))?;
        let sp = self.peek_token()?.span;
        let n = self.parse_float()?;
        if !(0.0..=1e9).contains(&n) {
            return Err(self.error_at(sp, format!("{what}: bad count {n}")));
        }
        let mut out = Vec::with_capacity((n as usize).min(1 << 24));
        for _ in 0..n as usize {
            self.eat(",")?;
            out.push(item(self)?);
        }
        self.eat(",")?;
        self.expect(
            "}",
            &format!("to close {what} (more entries than its count?)"),
        )?;
        Ok(out)
    }

    fn parse_mesh2(&mut self, span: Span) -> PResult<PovObject> {
        let mut m = MeshData::default();
        let mut normals_given = false;
        let mut normal_idx: Vec<[u32; 3]> = Vec::new();
        let mut uv_idx: Vec<[u32; 3]> = Vec::new();
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            match &**k {
                "vertex_vectors" => {
                    self.next()?;
                    m.vertices = self.parse_count_list("vertex_vectors", |p| {
                        match p.try_literal_vector3() {
                            Some(v) => Ok(Vec3::new(v[0], v[1], v[2])),
                            None => p.parse_vector(),
                        }
                    })?;
                }
                "normal_vectors" => {
                    self.next()?;
                    m.normals = self.parse_count_list("normal_vectors", |p| {
                        match p.try_literal_vector3() {
                            Some(v) => Ok(Vec3::new(v[0], v[1], v[2])),
                            None => p.parse_vector(),
                        }
                    })?;
                    normals_given = true;
                }
                "uv_vectors" => {
                    self.next()?;
                    m.uvs = self.parse_count_list("uv_vectors", |p| {
                        let (u, v) = p.parse_uv()?;
                        Ok([u, v])
                    })?;
                }
                "texture_list" => {
                    self.next()?;
                    m.textures = self.parse_count_list("texture_list", |p| {
                        let t = p.next()?;
                        match &t.kind {
                            TokenKind::Ident(k) if &**k == "texture" => {
                                p.parse_texture_block(t.span)
                            }
                            _ => Err(p.error_at(t.span, "expected `texture` in texture_list")),
                        }
                    })?;
                }
                "face_indices" => {
                    self.next()?;
                    let ntex = m.textures.len();
                    let faces = self.parse_count_list("face_indices", |p| {
                        if let Some(v) = p.try_literal_vector3() {
                            // A plain `<a, b, c>` without texture indices.
                            if !matches!(p.next_raw_kind(), Some(TokenKind::Punct(",")))
                                || !matches!(p.raw_kind_after_comma(), Some(TokenKind::Number(_)))
                            {
                                if let Some(k) = v.iter().position(|&x| x < 0.0 || x.fract() != 0.0)
                                {
                                    let sp =
                                        p.literal_vector3_spans().map_or(p.last_span, |s| s[k]);
                                    return Err(p.error_at(
                                        sp,
                                        "face indices must be non-negative whole numbers",
                                    ));
                                }
                                return Ok(([v[0] as u32, v[1] as u32, v[2] as u32], None));
                            }
                            let spans = p.literal_vector3_spans();
                            let sp = p.last_span;
                            let tex = {
                                p.next()?;
                                let a = p.parse_float()?;
                                if p.peek_is(",")?
                                    && p.raw_kind_after_comma()
                                        .is_some_and(|k| matches!(k, TokenKind::Number(_)))
                                {
                                    p.next()?;
                                    p.parse_float()?;
                                    p.eat(",")?;
                                    p.parse_float()?;
                                }
                                Some(a as u32)
                            };
                            if let Some(k) = v.iter().position(|&x| x < 0.0) {
                                let sp = spans.map_or(sp, |s| s[k]);
                                return Err(p.error_at(sp, "negative face index"));
                            }
                            return Ok(([v[0] as u32, v[1] as u32, v[2] as u32], tex));
                        }
                        let sp = p.peek_token()?.span;
                        let v = p.parse_vector()?;
                        let mut tex = None;
                        if p.peek_is(",")? {
                            // Optional texture indices follow a comma and a float.
                            p.next()?;
                            if p.starts_float()? {
                                let a = p.parse_float()?;
                                tex = Some(a as u32);
                                if p.peek_is(",")? {
                                    p.next()?;
                                    // A comma not followed by a float ended this entry; the
                                    // list reader takes optional commas, so nothing is lost.
                                    if p.starts_float()? {
                                        p.parse_float()?;
                                        p.eat(",")?;
                                        p.parse_float()?;
                                    }
                                }
                            }
                        }
                        if v.x < 0.0 || v.y < 0.0 || v.z < 0.0 {
                            return Err(p.error_at(sp, "negative face index"));
                        }
                        Ok(([v.x as u32, v.y as u32, v.z as u32], tex))
                    })?;
                    for (f, tex) in faces {
                        m.triangles.push(f);
                        m.triangle_textures
                            .push(tex.filter(|&t| (t as usize) < ntex));
                    }
                }
                "normal_indices" => {
                    self.next()?;
                    normal_idx = self.parse_count_list("normal_indices", |p| {
                        let v = p.parse_vector()?;
                        Ok([v.x as u32, v.y as u32, v.z as u32])
                    })?;
                }
                "uv_indices" => {
                    self.next()?;
                    uv_idx = self.parse_count_list("uv_indices", |p| {
                        let v = p.parse_vector()?;
                        Ok([v.x as u32, v.y as u32, v.z as u32])
                    })?;
                }
                "inside_vector" => {
                    self.next()?;
                    m.inside_vector = Some(self.parse_vector()?);
                }
                _ => break,
            }
        }
        let nv = m.vertices.len() as u32;
        if let Some(bad) = m.triangles.iter().find(|f| f.iter().any(|&i| i >= nv)) {
            return Err(self.error_at(
                span,
                format!("mesh2 face {bad:?} refers past the {nv} vertices"),
            ));
        }
        if normals_given {
            let nn = m.normals.len() as u32;
            m.normal_indices = if normal_idx.is_empty() {
                if nn == nv {
                    m.triangles.iter().map(|f| Some(*f)).collect()
                } else {
                    vec![None; m.triangles.len()]
                }
            } else {
                if normal_idx.iter().any(|f| f.iter().any(|&i| i >= nn)) {
                    return Err(self.error_at(span, "mesh2 normal index past the normals"));
                }
                normal_idx.into_iter().map(Some).collect()
            };
            m.normal_indices.resize(m.triangles.len(), None);
        } else {
            m.normal_indices = vec![None; m.triangles.len()];
        }
        if !m.uvs.is_empty() {
            let nuv = m.uvs.len() as u32;
            if uv_idx.is_empty() {
                // Without uv_indices POV-Ray takes the face indices for the uvs too.
                if m.triangles.iter().all(|f| f.iter().all(|&i| i < nuv)) {
                    m.uv_indices = m.triangles.iter().map(|f| Some(*f)).collect();
                } else {
                    self.warn_at(
                        span,
                        format!(
                            "mesh2 has no uv_indices and its face indices refer past the {nuv} uv_vectors: uvs ignored"
                        ),
                    );
                }
            } else {
                if uv_idx.iter().any(|f| f.iter().any(|&i| i >= nuv)) {
                    return Err(self.error_at(span, "mesh2 uv index past the uv_vectors"));
                }
                m.uv_indices = uv_idx.into_iter().map(Some).collect();
                m.uv_indices.resize(m.triangles.len(), None);
            }
        }
        Ok(new_obj(Shape::Mesh(Arc::new(m))))
    }

    /// True when the next token starts a float (not a keyword).
    pub(crate) fn starts_float(&mut self) -> PResult<bool> {
        let t = self.peek_token()?.clone();
        Ok(match &t.kind {
            TokenKind::Number(_)
            | TokenKind::Punct("(")
            | TokenKind::Punct("-")
            | TokenKind::Punct("+") => true,
            TokenKind::Ident(n) => {
                matches!(self.lookup(n), Some(Value::Num(v)) if v.dim == 1 && !v.color)
                    || (crate::expr::is_builtin_value(n)
                        && !matches!(&**n, "x" | "y" | "z" | "t" | "u" | "v"))
            }
            _ => false,
        })
    }

    /// Texture, pigment, finish, normal or material on an object.
    fn parse_object_texture(&mut self, obj: &mut PovObject) -> PResult<()> {
        let t = self.next()?;
        let TokenKind::Ident(k) = &t.kind else {
            unreachable!()
        };
        // Into object space (a moving object as it stands at its first key).
        let to_object = obj.object.rest_transform().inverted();
        // The object's `uv_mapping`: what is read now is mapped by the
        // surface's uv, and the object's transforms, before or after, do not
        // reach it (as POV-Ray renders it).
        let uv = obj.object.uv_mapping;
        let cur = obj.object.texture.as_deref().cloned();
        let tex = match &**k {
            "texture" => {
                let mut tex = self.parse_texture_block(t.span)?;
                if uv {
                    uv_map_texture(&mut tex);
                }
                transform_texture(&mut tex, &to_object);
                // A second `texture` on the same object layers on top.
                if let Some(mut base) = cur {
                    base.layers.push(tex);
                    base
                } else {
                    tex
                }
            }
            "interior_texture" => {
                let mut tex = self.parse_texture_block(t.span)?;
                if uv {
                    uv_map_texture(&mut tex);
                }
                transform_texture(&mut tex, &to_object);
                obj.object.interior_texture = Some(Arc::new(tex));
                return Ok(());
            }
            "material" => {
                let (tx, interior) = self.parse_material(t.span)?;
                if let Some(mut i) = interior {
                    place_interior(&mut i, &obj.object);
                    obj.object.interior = Some(i);
                }
                let Some(mut tx) = tx else { return Ok(()) };
                if uv {
                    uv_map_texture(&mut tx);
                }
                transform_texture(&mut tx, &to_object);
                tx
            }
            _ => {
                // pigment/finish/normal directly on the object modify its texture.
                let in_object_space = cur.is_some();
                let mut tex = cur.unwrap_or_else(|| self.default_texture());
                // A normal block is read into the normal the object's texture
                // has, its top layer's as in POV-Ray (in object space: taken
                // back out for the block).
                let mut normal = None;
                if &**k == "normal" && in_object_space {
                    normal = tex.layers.last().unwrap_or(&tex).normal.clone();
                    crate::textures::transform_normal(&mut normal, &obj.object.rest_transform());
                }
                // As POV-Ray, into the top layer of a layered texture.
                let top = tex.layers.last().unwrap_or(&tex);
                let mut piece = Texture {
                    pigment: top.pigment.clone(),
                    normal,
                    finish: top.finish,
                    layers: Vec::new(),
                    pattern: None,
                };
                self.parse_texture_item(&mut piece, k, t.span)?;
                if uv {
                    match &**k {
                        "pigment" => crate::textures::uv_map_pigment(&mut piece.pigment),
                        "normal" => crate::textures::uv_map_normal(&mut piece.normal),
                        _ => {}
                    }
                }
                // Only the part just read goes into the object's space (the rest is
                // there already).
                let top = match tex.layers.last_mut() {
                    Some(top) => top,
                    None => &mut tex,
                };
                match &**k {
                    "pigment" => {
                        crate::textures::transform_pigment(&mut piece.pigment, &to_object);
                        top.pigment = piece.pigment;
                    }
                    "normal" => {
                        crate::textures::transform_normal(&mut piece.normal, &to_object);
                        top.normal = piece.normal;
                    }
                    "finish" => top.finish = piece.finish,
                    _ => {}
                }
                tex
            }
        };
        obj.object.texture = Some(Arc::new(tex));
        Ok(())
    }

    /// Skip `{ ... }` after keyword `k` (already taken), carrying out directives.
    pub(crate) fn skip_braced(&mut self, k: &str) -> PResult<()> {
        self.expect("{", &format!("after {k}"))?;
        self.skip_rest_of_block(k)
    }

    /// Skip to the `}` that closes the block being read (its `{` already taken).
    pub(crate) fn skip_rest_of_block(&mut self, k: &str) -> PResult<()> {
        let mut depth = 1;
        while depth > 0 {
            let t = self.next()?;
            match t.kind {
                TokenKind::Punct("{") => depth += 1,
                TokenKind::Punct("}") => depth -= 1,
                TokenKind::Eof => {
                    return Err(self.error_at(
                        t.span,
                        format!("end of file inside {k} {{ }}: a `}}` is missing"),
                    ))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The interior of a material block.
    pub(crate) fn parse_material(
        &mut self,
        span: Span,
    ) -> PResult<(Option<Texture>, Option<Interior>)> {
        if !self.peek_is("{")? {
            let t = self.next()?;
            if let TokenKind::Ident(n) = &t.kind {
                if let Some(Value::Material(m)) = self.lookup_at(n)? {
                    return Ok((*m).clone());
                }
            }
            return Err(self.error_at(t.span, "expected `{` after material"));
        }
        self.next()?;
        let mut tex: Option<Texture> = None;
        let mut interior = None;
        loop {
            let t = self.next()?;
            match &t.kind {
                TokenKind::Punct("}") => break,
                TokenKind::Ident(k) => {
                    if let Some(Value::Material(m)) = self.lookup_at(k)? {
                        tex = m.0.clone();
                        interior = m.1.clone();
                        continue;
                    }
                    if let Some(tr) = self.try_parse_transform(k, t.span)? {
                        if let Some(tx) = &mut tex {
                            transform_texture(tx, &tr);
                        }
                        continue;
                    }
                    match &**k {
                        "texture" => {
                            let tx = self.parse_texture_block(t.span)?;
                            tex = Some(match tex {
                                Some(mut base) => {
                                    base.layers.push(tx);
                                    base
                                }
                                None => tx,
                            });
                        }
                        "interior" => interior = Some(self.parse_interior(t.span)?),
                        "interior_texture" => {
                            self.parse_texture_block(t.span)?;
                        }
                        _ => return Err(self.unknown_in(t.span, k, "material")),
                    }
                }
                _ => {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected texture, interior or `}}` in material, found {}",
                            describe(&t.kind)
                        ),
                    ))
                }
            }
        }
        let _ = span;
        Ok((tex, interior))
    }

    /// A light source body after `light_source {`.
    fn parse_light_body(&mut self) -> PResult<Light> {
        // `light_source { DeclaredLight ... }`.
        if let TokenKind::Ident(n) = self.peek_token()?.kind.clone() {
            if let Some(Value::Object(o)) = self.lookup_through(&n) {
                if let Some(l) = o.lights.first() {
                    let l = l.clone();
                    let n = n.clone();
                    self.next()?;
                    self.lookup_at(&n)?;
                    return Ok(l);
                }
            }
        }
        let position = self.parse_vector()?;
        self.eat(",")?;
        let color = self.parse_color()?;
        Ok(Light::point(position, color.rgb))
    }

    fn parse_light_modifiers(&mut self, obj: &mut PovObject) -> PResult<()> {
        // A declared light (`light_source { L translate x }`) keeps its kind and
        // cone unless the modifiers change them.
        let (mut point_at, mut radius, mut falloff, mut tightness, mut kind) =
            match obj.lights.first().map(|l| l.kind) {
                Some(LightKind::Spot {
                    point_at,
                    radius,
                    falloff,
                    tightness,
                }) => (point_at, radius, falloff, tightness, 1),
                Some(LightKind::Parallel { point_at }) => (point_at, 30.0, 45.0, 0.0, 2),
                _ => (Vec3::Z, 30.0, 45.0, 0.0, 0), // 0 point, 1 spot, 2 parallel
            };
        let mut post = Transform::IDENTITY;
        while let Some((t, k)) = self.next_block_word("expected a light modifier or `}`")? {
            let k = &k;
            if let Some(tr) = self.try_parse_transform(k, t.span)? {
                post = post.then(&tr);
                // Transforms apply to what came before; keep point_at in step.
                // The light's kind is set at the end, so point_at is kept here.
                point_at = tr.point(point_at);
                if let Some(l) = obj.lights.first_mut() {
                    transform_light(l, &tr);
                }
                obj.object.apply(&tr);
                continue;
            }
            let l = obj.lights.first_mut().expect("one light");
            match &**k {
                "spotlight" => kind = 1,
                "parallel" => kind = 2,
                "cylinder" => {
                    kind = 1;
                    self.warn_once(t.span, "cylinder lights are rendered as spotlights");
                }
                "point_at" => point_at = self.parse_vector()?,
                "radius" => radius = self.parse_float()?,
                "falloff" => falloff = self.parse_float()?,
                "tightness" => tightness = self.parse_float()?,
                "shadowless" => l.shadowless = true,
                "fade_distance" => l.fade_distance = self.parse_float()?,
                "fade_power" => l.fade_power = self.parse_float()?,
                "color" | "colour" | "rgb" | "rgbf" | "rgbt" | "rgbft" | "srgb" => {
                    self.unget(t.clone());
                    let c = self.parse_color()?;
                    obj.lights[0].color = c.rgb;
                }
                "area_light" => {
                    let axis1 = self.parse_vector()?;
                    self.comma()?;
                    let axis2 = self.parse_vector()?;
                    self.comma()?;
                    let sp = self.peek_token()?.span;
                    let n1 = self.parse_float()?;
                    self.comma()?;
                    let n2 = self.parse_float()?;
                    if n1.is_nan() || n2.is_nan() || n1.max(n2) > f64::from(MAX_AREA_SIDE) {
                        self.warn_scene(
                            sp,
                            format!("area_light sizes {n1} × {n2}: more than {MAX_AREA_SIDE} lights along a side would run for ever; taken as at most {MAX_AREA_SIDE}"),
                        );
                    }
                    let count = |n: f64| {
                        if n.is_nan() {
                            1
                        } else {
                            n.round().clamp(1.0, f64::from(MAX_AREA_SIDE)) as u32
                        }
                    };
                    let a = area_of(obj);
                    (a.axis1, a.axis2, a.size1, a.size2) = (axis1, axis2, count(n1), count(n2));
                }
                "adaptive" => {
                    let n = self.parse_float()?;
                    area_of(obj).adaptive = Some(n.round().clamp(0.0, 30.0) as u32);
                }
                "jitter" => {
                    let on = self.parse_optional_bool()?;
                    area_of(obj).jitter = on;
                }
                "circular" => {
                    let on = self.parse_optional_bool()?;
                    area_of(obj).circular = on;
                }
                "orient" => {
                    let on = self.parse_optional_bool()?;
                    area_of(obj).orient = on;
                }
                "area_illumination" => {
                    let on = self.parse_optional_bool()?;
                    obj.lights[0].area_illumination = on;
                }
                "media_interaction" => {
                    let on = self.parse_optional_bool()?;
                    for l in &mut obj.lights {
                        l.photons.media_interaction_off = !on;
                    }
                }
                "media_attenuation" => {
                    let on = self.parse_optional_bool()?;
                    for l in &mut obj.lights {
                        l.photons.media_attenuation = on;
                    }
                }
                "projected_through" => {
                    // Only intersected: its texture and interior play no part.
                    self.expect("{", "after projected_through")?;
                    let o = self.parse_object()?.object;
                    self.expect("}", "to close projected_through")?;
                    l.projected_through = Some(Arc::new(o));
                }
                "looks_like" => {
                    // The object stands for the light: placed at the light's position,
                    // moved with it, and casting no shadow (POV-Ray keeps it out of its
                    // own light's shadow tests; luz out of every light's).
                    self.expect("{", "after looks_like")?;
                    let mut o = self.parse_object()?.object;
                    self.expect("}", "to close looks_like")?;
                    o.no_shadow = true;
                    let at = Transform::translate(l.position);
                    o.transform = o.transform.then(&at);
                    obj.object = o;
                }
                "photons" => {
                    let p = self.parse_light_photons(obj.lights[0].photons)?;
                    for l in &mut obj.lights {
                        l.photons = p;
                    }
                }
                _ => return Err(self.unknown_in(t.span, k, "light_source")),
            }
        }
        let _ = post;
        let l = &mut obj.lights[0];
        l.kind = match kind {
            1 => LightKind::Spot {
                point_at,
                radius,
                falloff,
                tightness,
            },
            2 => LightKind::Parallel { point_at },
            _ => LightKind::Point,
        };
        Ok(())
    }
}

/// Most lights along one side of an `area_light` (POV-Ray's sample scenes use
/// at most 9; 256 × 256 shadow rays per point is already a very long render).
const MAX_AREA_SIDE: u32 = 256;

/// The area part of a light being parsed (a modifier may come before `area_light`;
/// without it the light stays a point: one sample).
fn area_of(obj: &mut PovObject) -> &mut AreaLight {
    obj.lights[0].area.get_or_insert(AreaLight {
        axis1: Vec3::ZERO,
        axis2: Vec3::ZERO,
        size1: 1,
        size2: 1,
        adaptive: None,
        jitter: false,
        circular: false,
        orient: false,
    })
}

fn new_obj(shape: Shape) -> PovObject {
    PovObject {
        object: Object::new(shape),
        lights: Vec::new(),
    }
}
