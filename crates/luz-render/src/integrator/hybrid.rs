//! The course notes' two-pass method: a radiosity solution first, then ray
//! tracing in which the diffuse terms (POV-Ray's ambient and diffuse, and
//! emission) at a hit come from the solution, while the specular highlights,
//! reflections and refractions come from the lights and from recursive rays.
//!
//! So view-independent diffuse interreflection (colour bleeding, the soft light of
//! large emitters) is computed once for the scene, and the view-dependent
//! specular part per pixel. What the first pass cannot carry, light reflected
//! or refracted onto diffuse surfaces (caustics), is missing here as in the
//! classic method; that is photon mapping's part.
//!
//! Units: the classic tracer's (POV-Ray's colour scale, in which a diffuse
//! surface lit straight on by a light of colour 1 shows `pigment × diffuse`);
//! the solution's `B/π` is in the same scale (see [`super::radiosity`]).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use luz_math::Ray;
use luz_scene::Scene;

use crate::color::Rgb;
use crate::integrator::radiosity::{self, RadiosityOptions, Solution};
use crate::integrator::whitted::{TracerOptions, Whitted};
use crate::integrator::{Integrator, MethodOptions, PathInfo, RayStats};
use crate::world::World;

/// `--method hybrid`.
pub struct Hybrid<'a> {
    world: &'a World,
    scene: &'a Scene,
    tracer: TracerOptions,
    options: RadiosityOptions,
    /// The tracer, once the solution is there.
    whitted: Option<Whitted<'a>>,
    solution: Option<Arc<Solution>>,
}

/// The registry's constructor for `hybrid`.
pub fn build<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(Hybrid {
        world,
        scene,
        tracer: options.tracer,
        options: options.radiosity,
        whitted: None,
        solution: None,
    })
}

impl Integrator for Hybrid<'_> {
    fn prepare(&mut self, cancel: &AtomicBool) -> Result<(), String> {
        let s = Arc::new(radiosity::solve(
            self.world,
            self.scene,
            self.options,
            cancel,
        )?);
        self.whitted =
            Some(Whitted::new(self.world, self.scene, self.tracer).with_radiosity(s.clone()));
        self.solution = Some(s);
        Ok(())
    }

    fn li(&self, ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Rgb {
        match &self.whitted {
            Some(w) => w.trace_camera(ray, stats, info).into(),
            None => Rgb::BLACK,
        }
    }

    fn radiosity_solution(&self) -> Option<&Solution> {
        self.solution.as_deref()
    }
}
