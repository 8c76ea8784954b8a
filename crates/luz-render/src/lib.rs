//! The renderer of luz. It knows nothing of POV-Ray's syntax: it takes a
//! [`luz_scene::Scene`], prepares it for tracing ([`world::World`]: flattened
//! objects, CSG, an accelerator over the objects), and renders it with an integrator
//! ([`integrator::whitted`]) through the driver in [`render`].
#![deny(missing_docs)]

pub mod accel;
pub mod alpha;
pub mod bsdf;
pub mod bvh;
pub mod color;
pub mod flat;
pub mod focal;
pub mod fractal;
pub mod func_internal;
pub mod functions;
pub mod image_map;
pub mod integrator;
pub mod irradiance;
pub mod lights;
pub mod material;
pub mod noise;
pub mod object_accel;
pub mod phase;
pub mod photon_map;
pub mod photons;
pub mod progressive;
pub mod render;
pub mod sampling;
pub mod shapes;
pub mod sobol;
pub mod texture;
pub mod tiles;
pub mod tiling;
pub mod warp;
pub mod world;

pub use functions::Functions;
pub use integrator::{
    find_method, Integrator, MethodOptions, RayStats, Sampling, TracerOptions, METHODS,
};
pub use render::{render, Antialias, Film, RenderSettings, View};
pub use world::World;

/// The renderer's answers to `trace()` and `inside()` for the scene language.
#[derive(Debug, Default, Clone, Copy)]
pub struct Geometry;

impl luz_scene::GeometryQueries for Geometry {
    fn prepare(&self, object: &luz_scene::Object) -> Box<dyn luz_scene::PreparedGeometry> {
        Box::new(Prepared(World::single(object)))
    }
}

/// One object's world, built once for many `trace()` and `inside()` calls.
struct Prepared(World);

impl luz_scene::PreparedGeometry for Prepared {
    fn trace(
        &self,
        origin: luz_math::Vec3,
        direction: luz_math::Vec3,
    ) -> Option<(luz_math::Vec3, luz_math::Vec3)> {
        if direction.length() == 0.0 || !direction.is_finite() || !origin.is_finite() {
            return None;
        }
        let world = &self.0;
        let ray = luz_math::Ray::new(origin, direction.normalize());
        let hit = world.intersect(&ray, 1e-9, f64::INFINITY, world::RayKind::Transmitted)?;
        let p = ray.at(hit.t);
        Some((p, world.normal(&hit, p)))
    }

    fn inside(&self, point: luz_math::Vec3) -> bool {
        self.0.inside(point)
    }
}
