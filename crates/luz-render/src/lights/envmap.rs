//! Importance sampling of the environment (pbrt-v4's `ImageInfiniteLight`,
//! Mitsuba 3's `envmap`): the sky's radiance is tabulated over a
//! latitude-longitude grid of world directions, each cell weighted by its
//! luminance times sin θ, and directions are drawn from that piecewise-constant
//! density (a marginal distribution over rows, a conditional one within the row).
//!
//! The grid is of world directions, so whatever the sky is (an HDR `image_map`
//! with `map_type 1`, gradients, several layers, any transform) the density
//! follows it; only its resolution adapts to an image's.
//!
//! Parametrisation: `u = φ / 2π` with φ from +x towards +z, `v = θ / π` with θ
//! from +y (POV-Ray's up). A density `p(u, v)` over the unit square is
//! `p(u, v) / (2π² sin θ)` per steradian.

use std::f64::consts::PI;

use luz_math::Vec3;
use luz_scene::{Pattern, Pigment, Scene};
use rayon::prelude::*;

use crate::color::Rgb;

/// A tabulated environment: its sampling density and its mean radiance.
pub struct EnvMap {
    nu: usize,
    nv: usize,
    /// Per cell (row-major, row = θ band): the sampling weight.
    weight: Vec<f64>,
    /// Per row: the cumulative weights of its cells, `nu + 1` each, from 0.
    row_cdf: Vec<f64>,
    /// Cumulative row totals, `nv + 1`, from 0.
    marginal: Vec<f64>,
    /// Integral of the weight over the unit square.
    integral: f64,
    /// Mean radiance over the sphere (W·m⁻²·sr⁻¹).
    pub mean: Rgb,
}

impl std::fmt::Debug for EnvMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "EnvMap({}x{})", self.nu, self.nv)
    }
}

/// The unit direction of grid coordinates (u, v).
#[inline]
pub fn direction(u: f64, v: f64) -> Vec3 {
    let (sp, cp) = (2.0 * PI * u).sin_cos();
    let (st, ct) = (PI * v).sin_cos();
    Vec3::new(st * cp, ct, st * sp)
}

/// The grid coordinates (u, v) of a unit direction.
#[inline]
pub fn coordinates(d: Vec3) -> (f64, f64) {
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    let u = d.z.atan2(d.x).rem_euclid(2.0 * PI) / (2.0 * PI);
    (u.min(1.0 - f64::EPSILON), v)
}

/// The widest image of the sky's layers (`image_map` pigments), if any.
fn sky_image_width(scene: &Scene) -> Option<u32> {
    fn widest(p: &Pigment) -> Option<u32> {
        let Pigment::Pattern(pp) = p else { return None };
        let own = match &pp.pattern {
            Pattern::ImageMap(m) => Some(m.image.width),
            _ => None,
        };
        let nested = match &pp.blend {
            luz_scene::Blend::PigmentMap(m) => m.iter().filter_map(|(_, p)| widest(p)).max(),
            luz_scene::Blend::List(l) => l.iter().filter_map(widest).max(),
            luz_scene::Blend::ColorMap(_) => None,
        };
        own.max(nested)
    }
    scene.sky.as_ref()?.pigments.iter().filter_map(widest).max()
}

impl EnvMap {
    /// The table of `le` (radiance from a world direction) for `scene`'s sky;
    /// `None` when the sky is black or constant (uniform sampling is exact then).
    pub fn build(scene: &Scene, le: &(dyn Fn(Vec3) -> Rgb + Sync)) -> Option<EnvMap> {
        scene.sky.as_ref()?;
        // As fine as the sky's image (within limits), else a modest grid.
        let nu = sky_image_width(scene).map_or(128, |w| (w as usize).clamp(64, 2048));
        let nv = (nu / 2).max(1);
        let sub = if nu <= 512 { 3 } else { 1 };
        let cells: Vec<(f64, Rgb)> = (0..nv)
            .into_par_iter()
            .flat_map_iter(|j| {
                (0..nu).map(move |i| {
                    let mut sum = Rgb::BLACK;
                    for a in 0..sub {
                        for b in 0..sub {
                            let u = (i as f64 + (a as f64 + 0.5) / sub as f64) / nu as f64;
                            let v = (j as f64 + (b as f64 + 0.5) / sub as f64) / nv as f64;
                            let l = le(direction(u, v));
                            if l.is_finite() {
                                sum += l;
                            }
                        }
                    }
                    let avg = sum / (sub * sub) as f64;
                    (avg.luminance().max(avg.average()).max(0.0), avg)
                })
            })
            .collect();
        // Mean radiance, each cell by its solid angle.
        let mut mean = Rgb::BLACK;
        let mut first = None;
        let mut constant = true;
        for j in 0..nv {
            let (t0, t1) = (PI * j as f64 / nv as f64, PI * (j + 1) as f64 / nv as f64);
            let omega = 2.0 * PI / nu as f64 * (t0.cos() - t1.cos());
            for i in 0..nu {
                let c = cells[j * nu + i].1;
                mean += c * omega;
                match first {
                    None => first = Some(c),
                    Some(f) => constant &= f == c,
                }
            }
        }
        let mean = mean / (4.0 * PI);
        if constant || mean.max_channel() <= 0.0 {
            return None;
        }
        // Weights: luminance × sin θ at the band's centre, with a small floor so
        // that no direction with light has zero density.
        let mut weight: Vec<f64> = (0..nv * nu)
            .map(|k| {
                let j = k / nu;
                cells[k].0 * (PI * (j as f64 + 0.5) / nv as f64).sin()
            })
            .collect();
        let avg = weight.iter().sum::<f64>() / weight.len() as f64;
        for w in &mut weight {
            *w += 1e-3 * avg;
        }
        let mut row_cdf = Vec::with_capacity(nv * (nu + 1));
        let mut marginal = Vec::with_capacity(nv + 1);
        marginal.push(0.0);
        for j in 0..nv {
            let mut acc = 0.0;
            row_cdf.push(0.0);
            for i in 0..nu {
                acc += weight[j * nu + i];
                row_cdf.push(acc);
            }
            let last = *marginal.last().unwrap_or(&0.0);
            marginal.push(last + acc);
        }
        let total = *marginal.last()?;
        (total > 0.0 && total.is_finite()).then_some(EnvMap {
            nu,
            nv,
            weight,
            row_cdf,
            marginal,
            integral: total / (nu * nv) as f64,
            mean,
        })
    }

    /// The index below `x` in a cumulative table (`cdf[0] = 0`, increasing) and
    /// the fraction of the way through that step.
    #[inline]
    fn find(cdf: &[f64], x: f64) -> (usize, f64) {
        let n = cdf.len() - 1;
        let i = cdf.partition_point(|&c| c <= x).clamp(1, n) - 1;
        let step = cdf[i + 1] - cdf[i];
        let f = if step > 0.0 {
            ((x - cdf[i]) / step).clamp(0.0, 1.0 - f64::EPSILON)
        } else {
            0.5
        };
        (i, f)
    }

    /// A direction for `u` in [0,1)², with its density per steradian.
    pub fn sample(&self, u: [f64; 2]) -> Option<(Vec3, f64)> {
        let total = *self.marginal.last()?;
        let (j, fv) = Self::find(&self.marginal, u[0] * total);
        let row = &self.row_cdf[j * (self.nu + 1)..(j + 1) * (self.nu + 1)];
        let (i, fu) = Self::find(row, u[1] * row[self.nu]);
        let (uu, vv) = (
            (i as f64 + fu) / self.nu as f64,
            (j as f64 + fv) / self.nv as f64,
        );
        let d = direction(uu, vv);
        let sin_t = (PI * vv).sin();
        if sin_t <= 0.0 {
            return None;
        }
        let pdf = self.weight[j * self.nu + i] / self.integral / (2.0 * PI * PI * sin_t);
        Some((d, pdf))
    }

    /// The density per steradian with which [`EnvMap::sample`] draws `d`.
    pub fn pdf(&self, d: Vec3) -> f64 {
        let (u, v) = coordinates(d);
        let sin_t = (1.0 - d.y * d.y).max(0.0).sqrt();
        if sin_t <= 0.0 {
            return 0.0;
        }
        let i = ((u * self.nu as f64) as usize).min(self.nu - 1);
        let j = ((v * self.nv as f64) as usize).min(self.nv - 1);
        self.weight[j * self.nu + i] / self.integral / (2.0 * PI * PI * sin_t)
    }
}
