//! The alpha channel of the classic method's image (POV-Ray's `+UA`): how much of
//! each pixel is covered, as one minus the share of its camera ray that reaches a
//! transparent background straight through filtering and transmitting surfaces.
//! The background is transparent unless the scene gives an opaque `background`
//! colour or a `sky_sphere` (POV-Ray's default background is `rgbt <0,0,0,1>`).
//! One ray through each pixel's centre, at the shutter's opening; refraction does
//! not bend it.

use luz_math::{Ray, Vec3};
use luz_scene::Scene;
use rayon::prelude::*;

use crate::texture::eval_pigment;
use crate::world::{RayKind, World};

/// Most surfaces one ray passes through.
const MAX_CROSSINGS: usize = 64;

/// Coverage (0 transparent to 1 opaque) of every pixel, row-major, top row first.
pub fn alpha_image(world: &World, scene: &Scene, width: u32, height: u32) -> Vec<f32> {
    let behind = if scene.sky.is_some() {
        0.0
    } else {
        scene.background.transmit.clamp(0.0, 1.0)
    };
    let time = scene.camera.shutter.map_or(0.0, |s| s.0);
    (0..height)
        .into_par_iter()
        .flat_map_iter(|y| {
            (0..width).map(move |x| {
                let (fx, fy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                if let Some(m) = &scene.camera.mesh {
                    // A mesh camera: the mean over the rays it casts; a pixel it
                    // casts none through is transparent (POV-Ray's transmit 1).
                    let (mut sum, mut n) = (0.0, 0u32);
                    for k in 0..m.traced_rays() {
                        if let Some((o, d)) =
                            crate::render::camera_ray_number(scene, width, height, fx, fy, k)
                        {
                            sum += coverage(world, Ray::at_time(o, d.normalize(), time), behind);
                            n += 1;
                        }
                    }
                    return if n == 0 {
                        0.0
                    } else {
                        (sum / f64::from(n)) as f32
                    };
                }
                let (origin, d) = crate::render::camera_direction(
                    scene,
                    width,
                    height,
                    f64::from(x) + 0.5,
                    f64::from(y) + 0.5,
                );
                coverage(world, Ray::at_time(origin, d.normalize(), time), behind) as f32
            })
        })
        .collect()
}

/// One minus the light that reaches the background (of transmittance `behind`)
/// along `ray`.
fn coverage(world: &World, ray: Ray, behind: f64) -> f64 {
    let mut through = 1.0;
    let mut ray = ray;
    let mut t_min = 1e-6;
    for _ in 0..MAX_CROSSINGS {
        let Some(hit) = world.intersect(&ray, t_min, f64::INFINITY, RayKind::Camera) else {
            return 1.0 - through * behind;
        };
        let p = ray.at(hit.t);
        let material = world.material(&hit);
        let (texture, tp) = material.texture_at(p, ray.time, false);
        let mut t = 1.0;
        for layer in crate::integrator::whitted::texture_layers(texture) {
            let c = eval_pigment(&layer.pigment, tp);
            let filtered = c.rgb * c.filter + Vec3::splat(c.transmit);
            t *= ((filtered.x + filtered.y + filtered.z) / 3.0).clamp(0.0, 1.0);
        }
        through *= t;
        if through <= 1e-6 {
            return 1.0;
        }
        ray = Ray::at_time(p, ray.direction, ray.time);
        t_min = 1e-4;
    }
    1.0
}
