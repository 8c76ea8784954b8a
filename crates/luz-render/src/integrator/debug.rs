//! Debug methods, for finding faults (yocto-gl keeps the same set): `normals`
//! shows the shading normal at the first hit as `(n + 1) / 2`, `albedo` the
//! reflectance of the first surface's material, unlit. (`furnace` is the path
//! tracer with white materials, in [`super::path`].)

use luz_math::{Ray, Vec3};
use luz_scene::Scene;

use crate::color::Rgb;
use crate::integrator::path::first_surface;
use crate::integrator::{Integrator, MethodOptions, PathInfo, RayStats, SurfaceAux};
use crate::world::World;

/// What the debug method shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Show {
    Normals,
    Albedo,
}

/// A debug method.
struct Debug<'a> {
    world: &'a World,
    show: Show,
}

/// The registry's constructor for `normals`.
pub fn build_normals<'a>(
    world: &'a World,
    _: &'a Scene,
    _: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(Debug {
        world,
        show: Show::Normals,
    })
}

/// The registry's constructor for `albedo`.
pub fn build_albedo<'a>(
    world: &'a World,
    _: &'a Scene,
    _: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(Debug {
        world,
        show: Show::Albedo,
    })
}

impl Integrator for Debug<'_> {
    fn li(&self, ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Rgb {
        info.time = ray.time;
        let Some(s) = first_surface(self.world, ray, stats) else {
            return Rgb::BLACK;
        };
        info.max_level = 1;
        match self.show {
            Show::Normals => Rgb::from((s.normal + Vec3::ONE) * 0.5),
            Show::Albedo => s.albedo,
        }
    }

    fn first_surface(&self, ray: &Ray, stats: &mut RayStats) -> Option<SurfaceAux> {
        first_surface(self.world, ray, stats)
    }
}
