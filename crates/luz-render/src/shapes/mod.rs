//! Ray-shape intersection in object space, following POV-Ray's contract: every
//! intersection along a ray (for CSG), an `inside` test, and the surface normal.
//!
//! Rays are not normalised, so `t` is the same in object and world space.
//!
//! Each shape lives in its own file (`sphere.rs`, `plane.rs`, `box_shape.rs`,
//! `cone.rs`, `disc.rs`, `torus.rs`, `polygon.rs`, `mesh.rs`, `poly.rs`, `superellipsoid.rs`, `sweep.rs`, `lathe.rs`, `sor.rs`, `ovus.rs`,
//! `lemon.rs`, `blob.rs`) and implements
//! `cone.rs`, `disc.rs`, `torus.rs`, `polygon.rs`, `mesh.rs`, `poly.rs`, `superellipsoid.rs`, `sweep.rs`, `lathe.rs`, `blob.rs`, `bicubic.rs`, `sphere_sweep.rs`) and implements
//! the private `Surface` contract; [`Geometry`] is the enum the world stores,
//! and its methods only dispatch to the shape's implementation.

use std::sync::Arc;

use luz_math::{Bounds3, Ray, Vec3};

mod bicubic;
mod blob;
mod box_shape;
mod cone;
mod disc;
mod height_field;
mod isosurface;
mod julia;
mod lathe;
mod lemon;
mod mesh;
mod ovus;
mod parametric;
mod plane;
mod poly;
mod polygon;
mod sor;
mod sphere;
mod sphere_sweep;
mod superellipsoid;
mod sweep;
mod torus;

pub use bicubic::BicubicGeometry;
pub use blob::BlobGeometry;
pub use height_field::HeightFieldGeometry;
pub use isosurface::IsosurfaceGeometry;
pub use julia::JuliaGeometry;
pub use lathe::LatheGeometry;
pub use lemon::LemonGeometry;
pub use mesh::MeshGeometry;
pub use ovus::OvusGeometry;
pub use parametric::ParametricGeometry;
pub use poly::PolyGeometry;
pub use polygon::{polygon_contains, polygon_triangles, PolygonGeometry};
pub use sor::SorGeometry;
pub use sphere_sweep::SphereSweepGeometry;
pub use sweep::SweepGeometry;

use box_shape::Cuboid;
use cone::Cone;
use disc::Disc;
use plane::Plane;
use sphere::Sphere;
use superellipsoid::Superellipsoid;
use torus::Torus;

/// Relative tolerance for self-intersection on leaving a surface.
pub const EPSILON: f64 = 1e-6;

/// An intersection with a shape, in object space.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShapeHit {
    /// Ray parameter.
    pub t: f64,
    /// Shape-specific data: a face number for boxes and cones, a triangle index for meshes.
    pub index: u32,
    /// Barycentric coordinates for triangles.
    pub uv: (f64, f64),
}

/// The shapes, in object space.
#[derive(Debug)]
pub enum Geometry {
    /// Sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f64,
    },
    /// Plane `n . p = d`.
    Plane {
        /// Unit normal.
        normal: Vec3,
        /// Offset.
        d: f64,
    },
    /// Axis-aligned box.
    Box {
        /// Lower corner.
        min: Vec3,
        /// Upper corner.
        max: Vec3,
    },
    /// Cone or cylinder.
    Cone {
        /// Base centre.
        base: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// Axis length.
        length: f64,
        /// Radius at the base.
        base_radius: f64,
        /// Radius at the cap.
        cap_radius: f64,
        /// No caps.
        open: bool,
    },
    /// Disc.
    Disc {
        /// Centre.
        center: Vec3,
        /// Unit normal.
        normal: Vec3,
        /// Outer radius squared.
        radius2: f64,
        /// Hole radius squared.
        hole2: f64,
    },
    /// Torus about y.
    Torus {
        /// Major radius.
        major: f64,
        /// Minor radius.
        minor: f64,
    },
    /// Polygon.
    Polygon(Box<PolygonGeometry>),
    /// Mesh, shared by every instance of the same declared mesh.
    Mesh(Arc<MeshGeometry>),
    /// Algebraic surface (quadric, cubic, quartic, poly).
    Poly(Box<PolyGeometry>),
    /// Summed component fields over a threshold.
    Blob(Box<BlobGeometry>),
    /// A function's level set inside a container.
    Isosurface(Box<IsosurfaceGeometry>),
    /// `parametric`: a surface of (u, v) inside its container.
    Parametric(Box<ParametricGeometry>),
    /// A grid of heights, two triangles a cell (shared by the worlds made
    /// of one height field, see `world.rs`).
    HeightField(std::sync::Arc<HeightFieldGeometry>),
    /// A 3D slice of a 4D Julia set (`julia_fractal`).
    Julia(Box<JuliaGeometry>),
    /// A plane curve turned about y.
    Lathe(Box<LatheGeometry>),
    /// POV-Ray's `sor`: a squared radius cubic in the height, turned about y.
    Sor(Box<SorGeometry>),
    /// Two spheres joined by a spindle torus's inner part.
    Ovus(Box<OvusGeometry>),
    /// A spindle torus's inner part between two discs.
    Lemon(Box<LemonGeometry>),
    /// A bicubic Bézier patch, as the triangles of its subdivision.
    BicubicPatch(Box<BicubicGeometry>),
    /// A sphere swept along a spline.
    SphereSweep(Box<SphereSweepGeometry>),
    /// Plane regions swept along an axis (text, linear prisms).
    Sweep(Box<SweepGeometry>),
    /// Superellipsoid in the box [-1, 1]³.
    Superellipsoid {
        /// East-west exponent.
        e: f64,
        /// North-south exponent.
        n: f64,
    },
}

/// Where intersections go: a list (for CSG) or a nearest-hit keeper.
pub trait HitSink {
    /// Record a hit.
    fn push(&mut self, hit: ShapeHit);
}

impl HitSink for Vec<ShapeHit> {
    #[inline]
    fn push(&mut self, hit: ShapeHit) {
        Vec::push(self, hit);
    }
}

/// Keeps only the nearest hit.
#[derive(Default)]
pub struct Nearest(pub Option<ShapeHit>);

impl HitSink for Nearest {
    #[inline]
    fn push(&mut self, hit: ShapeHit) {
        if self.0.is_none_or(|b| hit.t < b.t) {
            self.0 = Some(hit);
        }
    }
}

#[inline]
fn push_if(hits: &mut impl HitSink, t: f64, t_min: f64, t_max: f64, index: u32) {
    if t > t_min && t < t_max {
        hits.push(ShapeHit {
            t,
            index,
            uv: (0.0, 0.0),
        });
    }
}

/// What every shape provides, in object space. [`Geometry`]'s methods of the
/// same names dispatch here; their documentation is the contract.
trait Surface {
    /// See [`Geometry::bounds`].
    fn bounds(&self) -> Bounds3;
    /// See [`Geometry::all_hits`].
    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink);
    /// See [`Geometry::inside`].
    fn inside(&self, p: Vec3) -> bool;
    /// See [`Geometry::normal`].
    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3;
    /// See [`Geometry::area`].
    fn area(&self) -> Option<f64>;
    /// See [`Geometry::flat_triangles`].
    fn flat_triangles(&self) -> Option<Vec<[Vec3; 3]>> {
        None
    }
    /// See [`Geometry::sample_curved`].
    fn sample_curved(&self, _u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        None
    }
    /// See [`Geometry::sampled_normal`].
    fn sampled_normal(&self, _p: Vec3) -> Option<Vec3> {
        None
    }
    /// See [`Geometry::uv`].
    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64);
    /// See [`Geometry::tessellate`].
    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]>;
}

/// A [`Geometry`] seen as its shape's own type, borrowing the variant's fields.
enum View<'a> {
    Sphere(Sphere<'a>),
    Plane(Plane<'a>),
    Box(Cuboid<'a>),
    Cone(Cone<'a>),
    Disc(Disc<'a>),
    Torus(Torus<'a>),
    Polygon(&'a PolygonGeometry),
    Mesh(&'a MeshGeometry),
    Poly(&'a PolyGeometry),
    Superellipsoid(Superellipsoid<'a>),
    Sweep(&'a SweepGeometry),
    Lathe(&'a LatheGeometry),
    Sor(&'a SorGeometry),
    Ovus(&'a OvusGeometry),
    Lemon(&'a LemonGeometry),
    BicubicPatch(&'a BicubicGeometry),
    SphereSweep(&'a SphereSweepGeometry),
    Blob(&'a BlobGeometry),
    Isosurface(&'a IsosurfaceGeometry),
    Parametric(&'a ParametricGeometry),
    HeightField(&'a HeightFieldGeometry),
    Julia(&'a JuliaGeometry),
}

impl Geometry {
    /// The variant as its shape's type, for dispatch.
    #[inline(always)]
    fn view(&self) -> View<'_> {
        match self {
            Geometry::Sphere { center, radius } => View::Sphere(Sphere { center, radius }),
            Geometry::Plane { normal, d } => View::Plane(Plane { normal, d }),
            Geometry::Box { min, max } => View::Box(Cuboid { min, max }),
            Geometry::Cone {
                base,
                axis,
                length,
                base_radius,
                cap_radius,
                open,
            } => View::Cone(Cone {
                base,
                axis,
                length,
                base_radius,
                cap_radius,
                open,
            }),
            Geometry::Disc {
                center,
                normal,
                radius2,
                hole2,
            } => View::Disc(Disc {
                center,
                normal,
                radius2,
                hole2,
            }),
            Geometry::Torus { major, minor } => View::Torus(Torus { major, minor }),
            Geometry::Polygon(p) => View::Polygon(p),
            Geometry::Mesh(m) => View::Mesh(m),
            Geometry::Poly(p) => View::Poly(p),
            Geometry::Sweep(p) => View::Sweep(p),
            Geometry::Lathe(p) => View::Lathe(p),
            Geometry::Sor(p) => View::Sor(p),
            Geometry::Ovus(p) => View::Ovus(p),
            Geometry::Lemon(p) => View::Lemon(p),
            Geometry::BicubicPatch(p) => View::BicubicPatch(p),
            Geometry::SphereSweep(p) => View::SphereSweep(p),
            Geometry::Blob(p) => View::Blob(p),
            Geometry::Isosurface(p) => View::Isosurface(p),
            Geometry::Parametric(p) => View::Parametric(p),
            Geometry::HeightField(p) => View::HeightField(p),
            Geometry::Julia(p) => View::Julia(p),
            Geometry::Superellipsoid { e, n } => View::Superellipsoid(Superellipsoid { e, n }),
        }
    }

    /// Object-space bounds (infinite for planes).
    pub fn bounds(&self) -> Bounds3 {
        match self.view() {
            View::Sphere(s) => s.bounds(),
            View::Plane(s) => s.bounds(),
            View::Box(s) => s.bounds(),
            View::Cone(s) => s.bounds(),
            View::Disc(s) => s.bounds(),
            View::Torus(s) => s.bounds(),
            View::Polygon(s) => s.bounds(),
            View::Mesh(s) => s.bounds(),
            View::Poly(s) => s.bounds(),
            View::Blob(s) => s.bounds(),
            View::Isosurface(s) => s.bounds(),
            View::Parametric(s) => s.bounds(),
            View::HeightField(s) => s.bounds(),
            View::Julia(s) => s.bounds(),
            View::Lathe(s) => s.bounds(),
            View::Sor(s) => s.bounds(),
            View::Ovus(s) => s.bounds(),
            View::Lemon(s) => s.bounds(),
            View::BicubicPatch(s) => s.bounds(),
            View::SphereSweep(s) => s.bounds(),
            View::Sweep(s) => s.bounds(),
            View::Superellipsoid(s) => s.bounds(),
        }
    }

    /// Every intersection in `(t_min, t_max)`, appended to `hits` (unsorted).
    pub fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        match self.view() {
            View::Sphere(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Plane(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Box(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Cone(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Disc(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Torus(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Polygon(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Mesh(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Poly(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Blob(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Isosurface(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Parametric(s) => s.all_hits(ray, t_min, t_max, hits),
            View::HeightField(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Julia(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Lathe(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Sor(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Ovus(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Lemon(s) => s.all_hits(ray, t_min, t_max, hits),
            View::BicubicPatch(s) => s.all_hits(ray, t_min, t_max, hits),
            View::SphereSweep(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Sweep(s) => s.all_hits(ray, t_min, t_max, hits),
            View::Superellipsoid(s) => s.all_hits(ray, t_min, t_max, hits),
        }
    }

    /// The nearest intersection in `(t_min, t_max)`.
    pub fn first_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        match self {
            Geometry::Mesh(m) => m.nearest(ray, t_min, t_max),
            Geometry::HeightField(h) => h.nearest(ray, t_min, t_max),
            Geometry::Julia(j) => j.first_hit(ray, t_min, t_max),
            _ => {
                let mut n = Nearest::default();
                self.all_hits(ray, t_min, t_max, &mut n);
                n.0
            }
        }
    }

    /// True when `p` (object space) is inside the shape.
    pub fn inside(&self, p: Vec3) -> bool {
        match self.view() {
            View::Sphere(s) => s.inside(p),
            View::Plane(s) => s.inside(p),
            View::Box(s) => s.inside(p),
            View::Cone(s) => s.inside(p),
            View::Disc(s) => s.inside(p),
            View::Torus(s) => s.inside(p),
            View::Polygon(s) => s.inside(p),
            View::Mesh(s) => s.inside(p),
            View::Poly(s) => s.inside(p),
            View::Blob(s) => s.inside(p),
            View::Isosurface(s) => s.inside(p),
            View::Parametric(s) => s.inside(p),
            View::HeightField(s) => s.inside(p),
            View::Julia(s) => s.inside(p),
            View::Lathe(s) => s.inside(p),
            View::Sor(s) => s.inside(p),
            View::Ovus(s) => s.inside(p),
            View::Lemon(s) => s.inside(p),
            View::BicubicPatch(s) => s.inside(p),
            View::SphereSweep(s) => s.inside(p),
            View::Sweep(s) => s.inside(p),
            View::Superellipsoid(s) => s.inside(p),
        }
    }

    /// Object-space normal (not normalised, pointing out) at `p` for `hit`.
    pub fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        match self.view() {
            View::Sphere(s) => s.normal(p, hit),
            View::Plane(s) => s.normal(p, hit),
            View::Box(s) => s.normal(p, hit),
            View::Cone(s) => s.normal(p, hit),
            View::Disc(s) => s.normal(p, hit),
            View::Torus(s) => s.normal(p, hit),
            View::Polygon(s) => Surface::normal(s, p, hit),
            View::Mesh(s) => Surface::normal(s, p, hit),
            View::Poly(s) => Surface::normal(s, p, hit),
            View::Blob(s) => Surface::normal(s, p, hit),
            View::Isosurface(s) => Surface::normal(s, p, hit),
            View::Parametric(s) => Surface::normal(s, p, hit),
            View::HeightField(s) => Surface::normal(s, p, hit),
            View::Julia(s) => Surface::normal(s, p, hit),
            View::Lathe(s) => Surface::normal(s, p, hit),
            View::Sor(s) => Surface::normal(s, p, hit),
            View::Ovus(s) => Surface::normal(s, p, hit),
            View::Lemon(s) => Surface::normal(s, p, hit),
            View::BicubicPatch(s) => Surface::normal(s, p, hit),
            View::SphereSweep(s) => Surface::normal(s, p, hit),
            View::Sweep(s) => Surface::normal(s, p, hit),
            View::Superellipsoid(s) => s.normal(p, hit),
        }
    }
}

/// Surface measures of the shapes: area, sampling a point by area, and flat
/// tessellation (the part of the shape contract that emitters, and later
/// radiosity patches, need). Object space.
impl Geometry {
    /// Surface area in object units²; `None` for unbounded planes.
    pub fn area(&self) -> Option<f64> {
        match self.view() {
            View::Sphere(s) => s.area(),
            View::Plane(s) => s.area(),
            View::Box(s) => s.area(),
            View::Cone(s) => s.area(),
            View::Disc(s) => s.area(),
            View::Torus(s) => s.area(),
            View::Polygon(s) => s.area(),
            View::Mesh(s) => s.area(),
            View::Poly(s) => s.area(),
            View::Blob(s) => s.area(),
            View::Isosurface(s) => s.area(),
            View::Parametric(s) => s.area(),
            View::HeightField(s) => s.area(),
            View::Julia(s) => s.area(),
            View::Lathe(s) => s.area(),
            View::Sor(s) => s.area(),
            View::Ovus(s) => s.area(),
            View::Lemon(s) => s.area(),
            View::BicubicPatch(s) => s.area(),
            View::SphereSweep(s) => s.area(),
            View::Sweep(s) => s.area(),
            View::Superellipsoid(s) => s.area(),
        }
    }

    /// The shape as triangles when it is made of flat faces (polygons, boxes,
    /// meshes), exactly; `None` for curved shapes. The triangles keep the
    /// shape's orientation: for boxes their normal `(b - a) × (c - a)` points
    /// outwards, for polygons and meshes it follows the vertex order as given.
    pub fn flat_triangles(&self) -> Option<Vec<[Vec3; 3]>> {
        match self.view() {
            View::Sphere(s) => s.flat_triangles(),
            View::Plane(s) => s.flat_triangles(),
            View::Box(s) => s.flat_triangles(),
            View::Cone(s) => s.flat_triangles(),
            View::Disc(s) => s.flat_triangles(),
            View::Torus(s) => s.flat_triangles(),
            View::Polygon(s) => s.flat_triangles(),
            View::Mesh(s) => s.flat_triangles(),
            View::Poly(s) => s.flat_triangles(),
            View::Blob(s) => s.flat_triangles(),
            View::Isosurface(s) => s.flat_triangles(),
            View::Parametric(s) => s.flat_triangles(),
            View::HeightField(s) => s.flat_triangles(),
            View::Julia(s) => s.flat_triangles(),
            View::Lathe(s) => s.flat_triangles(),
            View::Sor(s) => s.flat_triangles(),
            View::Ovus(s) => s.flat_triangles(),
            View::Lemon(s) => s.flat_triangles(),
            View::BicubicPatch(s) => s.flat_triangles(),
            View::SphereSweep(s) => s.flat_triangles(),
            View::Sweep(s) => s.flat_triangles(),
            View::Superellipsoid(s) => s.flat_triangles(),
        }
    }

    /// A point uniformly distributed by area on a curved shape, with its unit
    /// outward normal, from `u` in [0,1)²: spheres, discs, cones and cylinders
    /// (their caps too unless open), ring tori (`major > minor`). Its density
    /// is `1 / area()` per unit area (object space). `None` for the flat shapes
    /// (sample their [`Geometry::flat_triangles`]), the plane, and degenerate
    /// shapes of no area.
    pub fn sample_curved(&self, u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        match self.view() {
            View::Sphere(s) => s.sample_curved(u),
            View::Plane(s) => s.sample_curved(u),
            View::Box(s) => s.sample_curved(u),
            View::Cone(s) => s.sample_curved(u),
            View::Disc(s) => s.sample_curved(u),
            View::Torus(s) => s.sample_curved(u),
            View::Polygon(s) => s.sample_curved(u),
            View::Mesh(s) => s.sample_curved(u),
            View::Poly(s) => s.sample_curved(u),
            View::Blob(s) => s.sample_curved(u),
            View::Isosurface(s) => s.sample_curved(u),
            View::Parametric(s) => s.sample_curved(u),
            View::HeightField(s) => s.sample_curved(u),
            View::Julia(s) => s.sample_curved(u),
            View::Lathe(s) => s.sample_curved(u),
            View::Sor(s) => s.sample_curved(u),
            View::Ovus(s) => s.sample_curved(u),
            View::Lemon(s) => s.sample_curved(u),
            View::BicubicPatch(s) => s.sample_curved(u),
            View::SphereSweep(s) => s.sample_curved(u),
            View::Sweep(s) => s.sample_curved(u),
            View::Superellipsoid(s) => s.sample_curved(u),
        }
    }

    /// The unit outward normal that [`Geometry::sample_curved`] gives at the
    /// point `p` of the surface (object space), from the point alone (for the
    /// density of a point a ray found); `None` where there is no sampler.
    pub fn sampled_normal(&self, p: Vec3) -> Option<Vec3> {
        match self.view() {
            View::Sphere(s) => s.sampled_normal(p),
            View::Plane(s) => s.sampled_normal(p),
            View::Box(s) => s.sampled_normal(p),
            View::Cone(s) => s.sampled_normal(p),
            View::Disc(s) => s.sampled_normal(p),
            View::Torus(s) => s.sampled_normal(p),
            View::Polygon(s) => s.sampled_normal(p),
            View::Mesh(s) => s.sampled_normal(p),
            View::Poly(s) => s.sampled_normal(p),
            View::Blob(s) => s.sampled_normal(p),
            View::Isosurface(s) => s.sampled_normal(p),
            View::Parametric(s) => s.sampled_normal(p),
            View::HeightField(s) => s.sampled_normal(p),
            View::Julia(s) => s.sampled_normal(p),
            View::Lathe(s) => s.sampled_normal(p),
            View::Sor(s) => s.sampled_normal(p),
            View::Ovus(s) => s.sampled_normal(p),
            View::Lemon(s) => s.sampled_normal(p),
            View::BicubicPatch(s) => s.sampled_normal(p),
            View::SphereSweep(s) => s.sampled_normal(p),
            View::Sweep(s) => s.sampled_normal(p),
            View::Superellipsoid(s) => s.sampled_normal(p),
        }
    }
}

/// Surface parameterisation and tessellation, for texture mapping and for
/// radiosity patches or previews. Object space.
impl Geometry {
    /// Coordinates in `[0, 1]²` of the point `p` of the surface (object space)
    /// found as `hit`: spheres and tori by their angles, boxes, polygons and
    /// planes by the face's own coordinates, cones and discs by angle and
    /// height or radius, meshes by their uv vectors (or the barycentric
    /// coordinates where they have none). Each shape's file says which.
    pub fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        match self.view() {
            View::Sphere(s) => s.uv(p, hit),
            View::Plane(s) => s.uv(p, hit),
            View::Box(s) => s.uv(p, hit),
            View::Cone(s) => s.uv(p, hit),
            View::Disc(s) => s.uv(p, hit),
            View::Torus(s) => s.uv(p, hit),
            View::Polygon(s) => s.uv(p, hit),
            View::Mesh(s) => s.uv(p, hit),
            View::Poly(s) => s.uv(p, hit),
            View::Blob(s) => s.uv(p, hit),
            View::Isosurface(s) => s.uv(p, hit),
            View::Parametric(s) => s.uv(p, hit),
            View::HeightField(s) => s.uv(p, hit),
            View::Julia(s) => s.uv(p, hit),
            View::Lathe(s) => s.uv(p, hit),
            View::Sor(s) => s.uv(p, hit),
            View::Ovus(s) => s.uv(p, hit),
            View::Lemon(s) => s.uv(p, hit),
            View::BicubicPatch(s) => s.uv(p, hit),
            View::SphereSweep(s) => s.uv(p, hit),
            View::Sweep(s) => s.uv(p, hit),
            View::Superellipsoid(s) => s.uv(p, hit),
        }
    }

    /// POV-Ray's `uv_mapping` coordinates (its UVCoord) at the point `p` of the
    /// surface (object space; `world`: the same point in world space) found
    /// as `hit`: spheres, lathes, sors, ovus, bicubic patches and meshes by
    /// their own [`Geometry::uv`] (a mesh's triangles without uv vectors at
    /// `(0, 0)`), boxes by POV-Ray's cross of six faces, tori
    /// by POV-Ray's angles; every other shape by the world point's x and y,
    /// as POV-Ray's default.
    pub fn uv_mapping(&self, p: Vec3, world: Vec3, hit: &ShapeHit) -> (f64, f64) {
        match self.view() {
            View::Sphere(_)
            | View::Lathe(_)
            | View::Sor(_)
            | View::Ovus(_)
            | View::BicubicPatch(_) => self.uv(p, hit),
            // POV-Ray's triangles without uv vectors all sit at <0, 0>.
            View::Mesh(m) => match m.uv_indices.get(hit.index as usize) {
                Some(Some(_)) => self.uv(p, hit),
                _ => (0.0, 0.0),
            },
            View::Box(b) => b.pov_uv(p, hit),
            View::Torus(t) => t.pov_uv(p),
            View::Parametric(s) => s.pov_uv(hit),
            _ => (world.x, world.y),
        }
    }

    /// Triangles approximating the surface whose edges are no longer than
    /// about `size` (object units; the diagonals of parametric grids reach
    /// `√2 size`), with their vertices on the surface: exactly the faces for
    /// flat shapes, split into smaller triangles; chords of curved ones. The
    /// triangles' normals `(b - a) × (c - a)` point outwards for closed shapes
    /// and along the normal for discs, polygons and meshes (as
    /// [`Geometry::flat_triangles`]). Empty for the unbounded plane. A grid
    /// has at most [`MAX_SEGMENTS`] segments along each parameter.
    pub fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        match self.view() {
            View::Sphere(s) => s.tessellate(size),
            View::Plane(s) => s.tessellate(size),
            View::Box(s) => s.tessellate(size),
            View::Cone(s) => s.tessellate(size),
            View::Disc(s) => s.tessellate(size),
            View::Torus(s) => s.tessellate(size),
            View::Polygon(s) => s.tessellate(size),
            View::Mesh(s) => s.tessellate(size),
            View::Poly(s) => s.tessellate(size),
            View::Blob(s) => s.tessellate(size),
            View::Isosurface(s) => s.tessellate(size),
            View::Parametric(s) => s.tessellate(size),
            View::HeightField(s) => s.tessellate(size),
            View::Julia(s) => s.tessellate(size),
            View::Lathe(s) => s.tessellate(size),
            View::Sor(s) => s.tessellate(size),
            View::Ovus(s) => s.tessellate(size),
            View::Lemon(s) => s.tessellate(size),
            View::BicubicPatch(s) => s.tessellate(size),
            View::SphereSweep(s) => s.tessellate(size),
            View::Sweep(s) => s.tessellate(size),
            View::Superellipsoid(s) => s.tessellate(size),
        }
    }
}

/// The most segments [`Geometry::tessellate`] puts along one parameter of a
/// shape (so a tiny or zero `size` cannot exhaust memory).
pub const MAX_SEGMENTS: usize = 4096;

/// How many segments of at most `size` cover `length`: at least `min`, at
/// most [`MAX_SEGMENTS`].
fn segments(length: f64, size: f64, min: usize) -> usize {
    let n = (length / size).ceil();
    if n.is_nan() || n < min as f64 {
        min
    } else if n > MAX_SEGMENTS as f64 {
        MAX_SEGMENTS
    } else {
        n as usize
    }
}

/// `i / n` as a fraction in [0, 1], exactly 1 at `i = n`.
#[inline]
fn fraction(i: usize, n: usize) -> f64 {
    i as f64 / n as f64
}

/// `a` to `b` by `t` in [0, 1], exactly `a` at 0 and `b` at 1.
#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}

/// The angle of `(x, y)` from the x axis towards y, in turns: [0, 1).
#[inline]
/// The uv of a direction `v` from a shape's centre, by its angles: the turn
/// about y (from +x towards +z) and the angle from +y over π; `(0, 0.5)` at
/// the centre itself.
fn direction_uv(v: Vec3) -> (f64, f64) {
    let r = v.length();
    if r == 0.0 {
        return (0.0, 0.5);
    }
    (
        turns(v.z, v.x),
        (v.y / r).clamp(-1.0, 1.0).acos() / std::f64::consts::PI,
    )
}

fn turns(y: f64, x: f64) -> f64 {
    let t = (y.atan2(x) / std::f64::consts::TAU).rem_euclid(1.0);
    if t < 1.0 {
        t
    } else {
        0.0
    }
}

/// Triangles over an `nu × nv` grid of points `at(i, j)` (`0 ≤ i ≤ nu`,
/// `0 ≤ j ≤ nv`), each cell split along its diagonal, appended to `out`; a
/// triangle that collapsed (at a pole or an apex) is left out. The triangles'
/// normals follow `∂u × ∂v`, or the opposite when `flip`.
fn grid(
    nu: usize,
    nv: usize,
    flip: bool,
    at: impl Fn(usize, usize) -> Vec3,
    out: &mut Vec<[Vec3; 3]>,
) {
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            let pair = if flip {
                [[a, c, b], [a, d, c]]
            } else {
                [[a, b, c], [a, c, d]]
            };
            for t in pair {
                if triangle_area(&t) > 0.0 {
                    out.push(t);
                }
            }
        }
    }
}

/// `t` split into four by its edges' midpoints, recursively, until no edge is
/// longer than `size`, appended to `out` (the orientation is kept; at most
/// 4^12 pieces per triangle; slivers no thicker than rounding are left out).
fn subdivide(t: [Vec3; 3], size: f64, out: &mut Vec<[Vec3; 3]>) {
    fn go(t: [Vec3; 3], size: f64, depth: u32, out: &mut Vec<[Vec3; 3]>) {
        let [a, b, c] = t;
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        // A sliver as thin as rounding (polygon_triangles leaves some at
        // sharp corners) has no direction of its own.
        if triangle_area(&t) <= f64::EPSILON * longest * longest {
            return;
        }
        if longest <= size || depth >= 12 {
            out.push(t);
            return;
        }
        let (ab, bc, ca) = ((a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5);
        for s in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
            go(s, size, depth + 1, out);
        }
    }
    go(t, size, 0, out);
}

/// `c(s)` for a cubic (coefficients lowest power first): the curves of
/// lathes, prisms and glyphs.
#[inline]
fn cubic(c: &[f64; 4], s: f64) -> f64 {
    ((c[3] * s + c[2]) * s + c[1]) * s + c[0]
}

/// `c'(s)` for a cubic (coefficients lowest power first).
#[inline]
fn cubic_slope(c: &[f64; 4], s: f64) -> f64 {
    (3.0 * c[3] * s + 2.0 * c[2]) * s + c[1]
}

/// Area of a triangle.
pub fn triangle_area(t: &[Vec3; 3]) -> f64 {
    0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()
}

#[cfg(test)]
mod tests;
