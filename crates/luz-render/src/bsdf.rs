//! Scattering functions for the physically based methods: a [`Bsdf`] is a
//! small per-hit value (a closure of at most four lobes) that
//! [`crate::material::closure`] builds from a hit's POV-Ray texture. Every
//! lobe is energy conserving: its directional albedo is at most its colour.
//!
//! Lobes: Lambertian diffuse; a glossy GGX (Trowbridge–Reitz) microfacet
//! reflection with visible-normal sampling (Heitz 2018, "Sampling the GGX
//! distribution of visible normals"), the height-correlated Smith masking
//! term (Heitz 2014), and the energy lost by single scattering given back as
//! Kulla and Conty's multiple-scattering term (2017, "Revisiting Physically
//! Based Shading at Imageworks"), so that its directional albedo is its colour; a perfect mirror whose reflectance varies with the angle as
//! POV-Ray's `reflection` does (Fresnel or `falloff`); a smooth dielectric
//! (Fresnel reflection and Snell refraction, total internal reflection); and a
//! pass-through for filtering surfaces of index 1.
//!
//! Conventions: `wo` and `wi` point away from the surface; `eval` returns the
//! BSDF value f (sr⁻¹) without the cosine; densities are per steradian.

use std::f64::consts::{FRAC_1_PI, PI};

use luz_math::Vec3;

use crate::color::Rgb;
use crate::warp::{cosine_hemisphere, cosine_hemisphere_pdf, Frame};

/// Most lobes a closure holds.
pub const MAX_LOBES: usize = 4;

/// One scattering lobe, in the local frame of its [`Bsdf`].
#[derive(Clone, Copy, Debug)]
pub enum Lobe {
    /// Lambertian reflection: f = albedo / π.
    Diffuse {
        /// Reflectance (≤ 1).
        albedo: Rgb,
    },
    /// GGX microfacet reflection with a constant Fresnel colour.
    Glossy {
        /// Reflectance of the microfacets (≤ 1).
        color: Rgb,
        /// GGX roughness α (the slope's standard deviation / √2).
        alpha: f64,
    },
    /// A perfect mirror: reflectance `min + (max − min)·w(cos θ)`, `w` by the
    /// Fresnel equations of index `fresnel_eta` when given, else
    /// `(1 − cos θ)^falloff` (POV-Ray's `reflection`, its metallic tint and layer
    /// weight already multiplied into `min` and `max`).
    Mirror {
        /// Reflectance at normal incidence.
        min: Rgb,
        /// Reflectance at grazing incidence.
        max: Rgb,
        /// Angular falloff exponent (without Fresnel).
        falloff: f64,
        /// Relative index for the Fresnel weight (0: no Fresnel).
        fresnel_eta: f64,
    },
    /// A smooth dielectric interface.
    Dielectric {
        /// Relative index of refraction: index beyond the surface over the index on
        /// `wo`'s side.
        eta: f64,
        /// Weight of the Fresnel reflection (the share of the surface that is glass).
        reflect: Rgb,
        /// Transmittance colour (POV-Ray's `rgb·filter + transmit`).
        tint: Rgb,
    },
    /// A rough dielectric interface: GGX microfacets that reflect by Fresnel and
    /// refract by Snell (Walter et al. 2007, "Microfacet Models for Refraction
    /// through Rough Surfaces"), sampled through the visible normals.
    RoughDielectric {
        /// Relative index of refraction (beyond the surface over `wo`'s side).
        eta: f64,
        /// GGX roughness α.
        alpha: f64,
        /// Weight of the reflection (the share of the surface that is glass).
        reflect: Rgb,
        /// Transmittance colour.
        tint: Rgb,
    },
    /// Light passes straight through, multiplied by `tint` (a filtering surface
    /// of index 1: it bends nothing).
    Passthrough {
        /// Transmittance colour.
        tint: Rgb,
    },
}

impl Lobe {
    /// True for lobes that scatter into single directions.
    pub fn is_delta(&self) -> bool {
        !matches!(
            self,
            Lobe::Diffuse { .. } | Lobe::Glossy { .. } | Lobe::RoughDielectric { .. }
        )
    }

    /// Roughly how much the lobe reflects or transmits (its selection weight and
    /// its share of the albedo view).
    pub fn albedo(&self) -> Rgb {
        match *self {
            Lobe::Diffuse { albedo } => albedo,
            Lobe::Glossy { color, .. } => color,
            Lobe::Mirror { min, max, .. } => {
                Rgb::new(min.r.max(max.r), min.g.max(max.g), min.b.max(max.b))
            }
            Lobe::Dielectric { reflect, tint, .. }
            | Lobe::RoughDielectric { reflect, tint, .. } => Rgb::new(
                reflect.r.max(tint.r),
                reflect.g.max(tint.g),
                reflect.b.max(tint.b),
            ),
            Lobe::Passthrough { tint } => tint,
        }
    }

    /// The same lobe with its colour replaced by the grey `g` (the furnace).
    pub fn whitened(&self, g: f64) -> Lobe {
        let w = Rgb::splat(g);
        match *self {
            Lobe::Diffuse { .. } => Lobe::Diffuse { albedo: w },
            Lobe::Glossy { alpha, .. } => Lobe::Glossy { color: w, alpha },
            Lobe::Mirror { .. } => Lobe::Mirror {
                min: w,
                max: w,
                falloff: 1.0,
                fresnel_eta: 0.0,
            },
            Lobe::Dielectric { eta, .. } => Lobe::Dielectric {
                eta,
                reflect: w,
                tint: w,
            },
            Lobe::RoughDielectric { eta, alpha, .. } => Lobe::RoughDielectric {
                eta,
                alpha,
                reflect: w,
                tint: w,
            },
            Lobe::Passthrough { .. } => Lobe::Passthrough { tint: w },
        }
    }
}

/// A sampled direction.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// The incident direction (world space, unit).
    pub wi: Vec3,
    /// `f · |cos θi| / pdf`: what the path throughput is multiplied by.
    pub weight: Rgb,
    /// Density of `wi` per steradian over all non-delta lobes (`∞` for a delta lobe).
    pub pdf: f64,
    /// It came from a delta lobe (no light sampling could have found it).
    pub delta: bool,
    /// It passes through the surface without bending (pass-through lobe).
    pub passthrough: bool,
    /// The relative index crossed (1 for reflections and pass-throughs): the
    /// weight of a refraction carries 1/η² (radiance compression).
    pub eta: f64,
}

/// A hit's scattering: lobes in a shading frame.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    /// Shading frame; its normal faces the outgoing direction.
    pub frame: Frame,
    /// Geometric normal facing the outgoing direction (world space).
    pub ng: Vec3,
    lobes: [Lobe; MAX_LOBES],
    /// Probability of picking each lobe when sampling.
    select: [f64; MAX_LOBES],
    count: usize,
}

impl Bsdf {
    /// A closure without lobes (a black surface) around shading normal `ns` and
    /// geometric normal `ng`, both already turned to face the outgoing direction.
    pub fn new(ns: Vec3, ng: Vec3) -> Bsdf {
        Bsdf {
            frame: Frame::new(ns),
            ng,
            lobes: [Lobe::Passthrough { tint: Rgb::BLACK }; MAX_LOBES],
            select: [0.0; MAX_LOBES],
            count: 0,
        }
    }

    /// This closure's lobes around new normals `ns` and `ng` (facing `wo`).
    pub fn set_from(&mut self, template: &Bsdf, ns: Vec3, ng: Vec3) {
        self.frame = Frame::new(ns);
        self.ng = ng;
        self.count = template.count;
        self.lobes[..template.count].copy_from_slice(&template.lobes[..template.count]);
        self.select = template.select;
    }

    /// Empty the closure for reuse around new normals (no copy of the lobes).
    pub fn reset(&mut self, ns: Vec3, ng: Vec3) {
        self.frame = Frame::new(ns);
        self.ng = ng;
        self.count = 0;
    }

    /// Add a lobe (ignored once [`MAX_LOBES`] are there, or when it is black).
    /// Call [`Bsdf::finish`] after the last.
    pub fn add(&mut self, lobe: Lobe) {
        if self.count < MAX_LOBES && lobe.albedo().max_channel() > 0.0 {
            self.lobes[self.count] = lobe;
            self.count += 1;
        }
    }

    /// Settle the lobes' selection probabilities (in proportion to their albedo).
    pub fn finish(&mut self) {
        let total: f64 = self.lobes().iter().map(|l| l.albedo().average()).sum();
        for i in 0..self.count {
            self.select[i] = if total > 0.0 {
                self.lobes[i].albedo().average() / total
            } else {
                1.0 / self.count as f64
            };
        }
    }

    /// The lobes.
    pub fn lobes(&self) -> &[Lobe] {
        &self.lobes[..self.count]
    }

    /// Replace every lobe's colour by a grey equal to its share of the
    /// selection weights (they sum to 1): the furnace's white material.
    pub fn whiten(&mut self) {
        for i in 0..self.count {
            self.lobes[i] = self.lobes[i].whitened(self.select[i]);
        }
        self.finish();
    }

    /// Scale every lobe (layer weights, energy normalisation).
    pub fn scale(&mut self, k: f64) {
        for l in &mut self.lobes[..self.count] {
            *l = match *l {
                Lobe::Diffuse { albedo } => Lobe::Diffuse { albedo: albedo * k },
                Lobe::Glossy { color, alpha } => Lobe::Glossy {
                    color: color * k,
                    alpha,
                },
                Lobe::Mirror {
                    min,
                    max,
                    falloff,
                    fresnel_eta,
                } => Lobe::Mirror {
                    min: min * k,
                    max: max * k,
                    falloff,
                    fresnel_eta,
                },
                Lobe::Dielectric { eta, reflect, tint } => Lobe::Dielectric {
                    eta,
                    reflect: reflect * k,
                    tint: tint * k,
                },
                Lobe::RoughDielectric {
                    eta,
                    alpha,
                    reflect,
                    tint,
                } => Lobe::RoughDielectric {
                    eta,
                    alpha,
                    reflect: reflect * k,
                    tint: tint * k,
                },
                Lobe::Passthrough { tint } => Lobe::Passthrough { tint: tint * k },
            };
        }
    }

    /// True when some lobe can be evaluated for a given pair of directions (light
    /// sampling is worth it).
    pub fn has_smooth(&self) -> bool {
        self.lobes().iter().any(|l| !l.is_delta())
    }

    /// Every lobe only lets light through unbent (a filtering surface of
    /// index 1): crossing it is no bounce.
    pub fn only_passthrough(&self) -> bool {
        self.lobes()
            .iter()
            .all(|l| matches!(l, Lobe::Passthrough { .. }))
    }

    /// The probability that [`Bsdf::sample`] picks a non-delta lobe.
    pub fn smooth_share(&self) -> f64 {
        (0..self.count)
            .filter(|&i| !self.lobes[i].is_delta())
            .map(|i| self.select[i])
            .sum()
    }

    /// A sample of the delta lobes alone, one picked among them by its share
    /// with `u_lobe`: its weight is `f·|cos| / pdf` given that a delta lobe is
    /// taken, i.e. what [`Bsdf::sample`]'s weight is times `1 − smooth_share`.
    /// `None` without delta lobes (or where the sample leaves no direction).
    pub fn sample_delta_lobe(&self, wo_world: Vec3, u_lobe: f64, u: f64) -> Option<BsdfSample> {
        let total: f64 = (0..self.count)
            .filter(|&i| self.lobes[i].is_delta())
            .map(|i| self.select[i])
            .sum();
        if total <= 0.0 {
            return None;
        }
        let wo = self.frame.to_local(wo_world);
        if wo.z <= 0.0 {
            return None;
        }
        let mut acc = 0.0;
        let mut pick = None;
        for i in (0..self.count).filter(|&i| self.lobes[i].is_delta()) {
            pick = Some(i);
            acc += self.select[i] / total;
            if u_lobe < acc {
                break;
            }
        }
        let i = pick?;
        let lobe = &self.lobes[i];
        let (wi, value, passthrough) = sample_delta(lobe, wo, u)?;
        let wi_world = self.frame.to_world(wi);
        let crosses = wi.z < 0.0;
        if (wi_world.dot(self.ng) < 0.0) != crosses {
            return None;
        }
        Some(BsdfSample {
            wi: wi_world,
            weight: value * (total / self.select[i]),
            pdf: f64::INFINITY,
            delta: true,
            passthrough,
            eta: lobe_eta(lobe, crosses),
        })
    }

    /// The albedo view: the lobes' reflectances summed.
    pub fn albedo(&self) -> Rgb {
        self.lobes().iter().fold(Rgb::BLACK, |a, l| a + l.albedo())
    }

    /// f(wo, wi) of the non-delta lobes (sr⁻¹) and the density of
    /// [`Bsdf::sample`] for `wi`, world-space directions, in one go.
    pub fn eval_pdf(&self, wo_world: Vec3, wi_world: Vec3) -> (Rgb, f64) {
        let (wo, wi) = (self.frame.to_local(wo_world), self.frame.to_local(wi_world));
        if !self.sides_agree(wo, wi, wi_world) {
            return (Rgb::BLACK, 0.0);
        }
        self.eval_pdf_local(wo, wi)
    }

    /// `wo` is above the shading surface, and `wi` is on the same side of the
    /// shading and of the geometric surface (no light leaks through either).
    #[inline]
    fn sides_agree(&self, wo: Vec3, wi: Vec3, wi_world: Vec3) -> bool {
        let g = wi_world.dot(self.ng);
        wo.z > 0.0 && wi.z != 0.0 && g != 0.0 && (g > 0.0) == (wi.z > 0.0)
    }

    #[inline]
    fn eval_pdf_local(&self, wo: Vec3, wi: Vec3) -> (Rgb, f64) {
        // The common case: one Lambertian lobe.
        if let (1, Lobe::Diffuse { albedo }) = (self.count, &self.lobes[0]) {
            return if wi.z > 0.0 {
                (*albedo * FRAC_1_PI, wi.z * FRAC_1_PI)
            } else {
                (Rgb::BLACK, 0.0)
            };
        }
        let mut f = Rgb::BLACK;
        let mut pdf = 0.0;
        let above = wi.z > 0.0;
        for (l, p) in self.lobes().iter().zip(&self.select) {
            match *l {
                Lobe::Diffuse { albedo } if above => {
                    f += albedo * FRAC_1_PI;
                    pdf += p * wi.z * FRAC_1_PI;
                }
                Lobe::Glossy { .. } if above => {
                    f += eval_lobe(l, wo, wi);
                    pdf += p * pdf_lobe(l, wo, wi);
                }
                Lobe::RoughDielectric {
                    eta,
                    alpha,
                    reflect,
                    tint,
                } => {
                    let (lf, lp) = rough_dielectric(wo, wi, eta, alpha, reflect, tint);
                    f += lf;
                    pdf += p * lp;
                }
                _ => {}
            }
        }
        (f, pdf)
    }

    /// f(wo, wi) of the non-delta lobes (sr⁻¹), world-space directions.
    pub fn eval(&self, wo_world: Vec3, wi_world: Vec3) -> Rgb {
        self.eval_pdf(wo_world, wi_world).0
    }

    /// Density per steradian with which [`Bsdf::sample`] picks `wi` through its
    /// non-delta lobes.
    pub fn pdf(&self, wo_world: Vec3, wi_world: Vec3) -> f64 {
        self.eval_pdf(wo_world, wi_world).1
    }

    /// Sample an incident direction for `wo` from `u_lobe` (which lobe) and `u`.
    pub fn sample(&self, wo_world: Vec3, u_lobe: f64, u: [f64; 2]) -> Option<BsdfSample> {
        if self.count == 0 {
            return None;
        }
        let wo = self.frame.to_local(wo_world);
        if wo.z <= 0.0 {
            return None;
        }
        let mut pick = self.count - 1;
        let mut acc = 0.0;
        for i in 0..self.count {
            acc += self.select[i];
            if u_lobe < acc {
                pick = i;
                break;
            }
        }
        let lobe = &self.lobes[pick];
        let p_pick = self.select[pick];
        if lobe.is_delta() {
            let (wi, value, passthrough) = sample_delta(lobe, wo, u[0])?;
            let wi_world = self.frame.to_world(wi);
            // Reflections stay on wo's side of the geometric surface, the rest cross it.
            let crosses = wi.z < 0.0;
            if (wi_world.dot(self.ng) < 0.0) != crosses {
                return None;
            }
            return Some(BsdfSample {
                wi: wi_world,
                weight: value / p_pick,
                pdf: f64::INFINITY,
                delta: true,
                passthrough,
                eta: lobe_eta(lobe, crosses),
            });
        }
        if let (1, Lobe::Diffuse { albedo }) = (self.count, lobe) {
            // One Lambertian lobe: f·cos/pdf is its albedo.
            let wi = cosine_hemisphere(u);
            let wi_world = self.frame.to_world(wi);
            if wi.z <= 0.0 || wi_world.dot(self.ng) <= 0.0 {
                return None;
            }
            return Some(BsdfSample {
                wi: wi_world,
                weight: *albedo,
                pdf: wi.z * FRAC_1_PI,
                delta: false,
                passthrough: false,
                eta: 1.0,
            });
        }
        let wi = match *lobe {
            Lobe::Diffuse { .. } => cosine_hemisphere(u),
            Lobe::Glossy { alpha, .. } => {
                // Reuse the lobe choice's leftover randomness to pick the part.
                let share = glossy_single_share(wo, alpha);
                let lo: f64 = self.select[..pick].iter().sum();
                let r = ((u_lobe - lo) / p_pick).clamp(0.0, 1.0);
                if r < share {
                    let h = sample_visible_normal(wo, alpha, u);
                    (h * (2.0 * wo.dot(h)) - wo).normalize()
                } else {
                    cosine_hemisphere(u)
                }
            }
            Lobe::RoughDielectric { eta, alpha, .. } => {
                let lo: f64 = self.select[..pick].iter().sum();
                let r = ((u_lobe - lo) / p_pick).clamp(0.0, 1.0);
                let h = sample_visible_normal(wo, alpha, u);
                let c = wo.dot(h);
                if r < fresnel_dielectric(c, eta) {
                    let wi = h * (2.0 * c) - wo;
                    // A reflection must stay above the surface.
                    if wi.z <= 0.0 {
                        return None;
                    }
                    wi
                } else {
                    // Snell's law about the microfacet normal; it must cross.
                    let sin2_t = (1.0 - c * c).max(0.0) / (eta * eta);
                    if sin2_t >= 1.0 {
                        return None;
                    }
                    let wi = (h * (c / eta - (1.0 - sin2_t).sqrt()) - wo / eta).normalize();
                    if wi.z >= 0.0 {
                        return None;
                    }
                    wi
                }
            }
            _ => unreachable!("delta lobes handled above"),
        };
        let wi_world = self.frame.to_world(wi);
        if !self.sides_agree(wo, wi, wi_world) {
            return None;
        }
        let (f, pdf) = self.eval_pdf_local(wo, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi: wi_world,
            weight: f * (wi.z.abs() / pdf),
            pdf,
            delta: false,
            passthrough: false,
            eta: lobe_eta(lobe, wi.z < 0.0),
        })
    }
}

fn eval_lobe(l: &Lobe, wo: Vec3, wi: Vec3) -> Rgb {
    match *l {
        Lobe::Diffuse { albedo } => albedo * FRAC_1_PI,
        Lobe::Glossy { color, alpha } => {
            let h = (wo + wi).normalize();
            let d = ggx_d(h, alpha);
            let g = 1.0 / (1.0 + ggx_lambda(wo, alpha) + ggx_lambda(wi, alpha));
            let table = ggx_albedo();
            let single = d * g / (4.0 * wo.z * wi.z);
            let multiple = (1.0 - table.e(wo.z, alpha)) * (1.0 - table.e(wi.z, alpha))
                / (PI * (1.0 - table.average(alpha)).max(1e-6));
            color * (single + multiple)
        }
        _ => Rgb::BLACK,
    }
}

/// The directional albedo `E(μ, α) = ∫ f cos θi dωi` of the single-scattering
/// GGX lobe with a Fresnel of 1, and its cosine-weighted average
/// `E_avg(α) = 2 ∫ E(μ) μ dμ`, tabulated once (32 × 32, stratified
/// visible-normal samples) for the multiple-scattering term.
struct GgxAlbedo {
    e: Vec<f64>,
    avg: Vec<f64>,
}

const ALBEDO_N: usize = 48;

impl GgxAlbedo {
    fn compute() -> GgxAlbedo {
        let n = ALBEDO_N;
        let m = 32; // strata per dimension
        let mut e = vec![0.0; n * n];
        for ai in 0..n {
            let alpha = Self::alpha_at(ai);
            for mi in 0..n {
                let mu = Self::mu_at(mi);
                let wo = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
                let mut sum = 0.0;
                for a in 0..m {
                    for b in 0..m {
                        let u = [(a as f64 + 0.5) / m as f64, (b as f64 + 0.5) / m as f64];
                        let h = sample_visible_normal(wo, alpha, u);
                        let wi = h * (2.0 * wo.dot(h)) - wo;
                        if wi.z > 0.0 {
                            // f cos / pdf = G2 / G1(wo) for visible-normal sampling.
                            let l = ggx_lambda(wo, alpha);
                            sum += (1.0 + l) / (1.0 + l + ggx_lambda(wi, alpha));
                        }
                    }
                }
                e[ai * n + mi] = (sum / (m * m) as f64).min(1.0);
            }
        }
        let avg = (0..n)
            .map(|ai| {
                // 2 ∫ E μ dμ by the trapezoidal rule over the table's μ.
                let mut acc = 0.0;
                for mi in 0..n - 1 {
                    let (m0, m1) = (Self::mu_at(mi), Self::mu_at(mi + 1));
                    acc += 0.5 * (e[ai * n + mi] * m0 + e[ai * n + mi + 1] * m1) * (m1 - m0);
                }
                (2.0 * acc).min(1.0)
            })
            .collect();
        GgxAlbedo { e, avg }
    }

    fn alpha_at(i: usize) -> f64 {
        (i as f64 / (ALBEDO_N - 1) as f64).max(1e-3)
    }

    /// μ at row `i`: denser at grazing angles, where E changes fastest (μ = x²).
    fn mu_at(i: usize) -> f64 {
        let x = i as f64 / (ALBEDO_N - 1) as f64;
        (x * x).max(1e-4)
    }

    /// Position of `x` in [0, 1] on the table's axis: (cell, weight of the next).
    fn locate(x: f64) -> (usize, f64) {
        let f = x.clamp(0.0, 1.0) * (ALBEDO_N - 1) as f64;
        let i = (f as usize).min(ALBEDO_N - 2);
        (i, f - i as f64)
    }

    /// E(μ, α), bilinearly interpolated (in √μ and α).
    fn e(&self, mu: f64, alpha: f64) -> f64 {
        let (ai, at) = Self::locate(alpha);
        let (mi, mt) = Self::locate(mu.max(0.0).sqrt());
        let g = |a: usize, m: usize| self.e[a * ALBEDO_N + m];
        let lo = g(ai, mi) * (1.0 - mt) + g(ai, mi + 1) * mt;
        let hi = g(ai + 1, mi) * (1.0 - mt) + g(ai + 1, mi + 1) * mt;
        lo * (1.0 - at) + hi * at
    }

    /// E_avg(α).
    fn average(&self, alpha: f64) -> f64 {
        let (ai, at) = Self::locate(alpha);
        self.avg[ai] * (1.0 - at) + self.avg[ai + 1] * at
    }
}

fn ggx_albedo() -> &'static GgxAlbedo {
    static TABLE: std::sync::OnceLock<GgxAlbedo> = std::sync::OnceLock::new();
    TABLE.get_or_init(GgxAlbedo::compute)
}

/// Probability that the glossy lobe samples its single-scattering part (the
/// rest of the time it samples the multiple-scattering part by the cosine).
fn glossy_single_share(wo: Vec3, alpha: f64) -> f64 {
    ggx_albedo().e(wo.z, alpha).clamp(0.05, 1.0)
}

fn pdf_lobe(l: &Lobe, wo: Vec3, wi: Vec3) -> f64 {
    match *l {
        Lobe::Diffuse { .. } => cosine_hemisphere_pdf(wi),
        Lobe::Glossy { alpha, .. } => {
            let h = (wo + wi).normalize();
            if h.dot(wo) <= 0.0 {
                return 0.0;
            }
            // Visible normals: D_wo(h) = G1(wo) (wo·h) D(h) / wo.z, and dwi/dh = 1 / (4 wo·h);
            // the multiple-scattering part by the cosine.
            let g1 = 1.0 / (1.0 + ggx_lambda(wo, alpha));
            let share = glossy_single_share(wo, alpha);
            share * g1 * ggx_d(h, alpha) / (4.0 * wo.z) + (1.0 - share) * cosine_hemisphere_pdf(wi)
        }
        _ => 0.0,
    }
}

/// f and the density per steradian (within the lobe) of a rough dielectric, for
/// `wi` on either side (pbrt-v4's `DielectricBxDF` in its microfacet case).
/// Single scattering only, as in pbrt-v4 and Mitsuba 3: light the microfacets
/// send back below the surface is lost. Measured by the interface's directional
/// energy (weights of transmitted directions times η²): 0.994–1.000 at α = 0.045
/// entering glass, 0.98–1.00 leaving it; 0.96–1.00 and 0.89–0.98 at α = 0.14.
fn rough_dielectric(
    wo: Vec3,
    wi: Vec3,
    eta: f64,
    alpha: f64,
    reflect: Rgb,
    tint: Rgb,
) -> (Rgb, f64) {
    let (co, ci) = (wo.z, wi.z);
    let reflection = ci > 0.0;
    let etap = if reflection { 1.0 } else { eta };
    let mut h = wi * etap + wo;
    if h.length_squared() == 0.0 {
        return (Rgb::BLACK, 0.0);
    }
    h = h.normalize();
    if h.z < 0.0 {
        h = -h;
    }
    let (dh_i, dh_o) = (wi.dot(h), wo.dot(h));
    // Microfacets seen from behind contribute nothing.
    if dh_i * ci < 0.0 || dh_o * co < 0.0 {
        return (Rgb::BLACK, 0.0);
    }
    let f = fresnel_dielectric(dh_o, eta);
    let d = ggx_d(h, alpha);
    let g = 1.0 / (1.0 + ggx_lambda(wo, alpha) + ggx_lambda(wi, alpha));
    // Visible normals from wo: D_wo(h) = G1(wo) |wo·h| D(h) / cos θo.
    let d_wo = d * dh_o.abs() / ((1.0 + ggx_lambda(wo, alpha)) * co);
    if reflection {
        let value = reflect * (d * g * f / (4.0 * ci * co).abs());
        (value, d_wo / (4.0 * dh_o.abs()) * f)
    } else {
        let denom = (dh_i + dh_o / etap).powi(2);
        let value =
            tint * (d * g * (1.0 - f) * (dh_i * dh_o / (denom * ci * co)).abs() / (etap * etap));
        (value, d_wo * dh_i.abs() / denom * (1.0 - f))
    }
}

/// The relative index a sample of `lobe` crosses (1 unless it refracts).
fn lobe_eta(lobe: &Lobe, crosses: bool) -> f64 {
    match *lobe {
        Lobe::Dielectric { eta, .. } | Lobe::RoughDielectric { eta, .. } if crosses => eta,
        _ => 1.0,
    }
}

/// A delta lobe's direction, `f·|cos|/pdf` within the lobe, and whether it passes
/// straight through.
fn sample_delta(l: &Lobe, wo: Vec3, u: f64) -> Option<(Vec3, Rgb, bool)> {
    let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
    match *l {
        Lobe::Mirror {
            min,
            max,
            falloff,
            fresnel_eta,
        } => {
            let c = wo.z;
            let w = if fresnel_eta > 0.0 {
                fresnel_dielectric(c, fresnel_eta)
            } else {
                (1.0 - c).max(0.0).powf(falloff)
            };
            Some((mirror, min + (max - min) * w, false))
        }
        Lobe::Dielectric { eta, reflect, tint } => {
            let f = fresnel_dielectric(wo.z, eta);
            if u < f {
                return Some((mirror, reflect, false));
            }
            let wt = refract(wo, eta)?;
            // Radiance is compressed by η² as it enters a denser medium.
            Some((wt, tint / (eta * eta), false))
        }
        Lobe::Passthrough { tint } => Some((-wo, tint, true)),
        _ => None,
    }
}

/// Unpolarised Fresnel reflectance of a dielectric interface for light arriving
/// at `cos_i` (> 0) on the side of index 1 towards index `eta`; 1 under total
/// internal reflection.
pub fn fresnel_dielectric(cos_i: f64, eta: f64) -> f64 {
    let ci = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - ci * ci) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - sin2_t).sqrt();
    let rs = (ci - eta * ct) / (ci + eta * ct);
    let rp = (eta * ci - ct) / (eta * ci + ct);
    0.5 * (rs * rs + rp * rp)
}

/// Snell's law in the local frame: `wo` (z > 0) refracted into the other side of
/// relative index `eta`; `None` under total internal reflection.
pub fn refract(wo: Vec3, eta: f64) -> Option<Vec3> {
    let sin2_t = (1.0 - wo.z * wo.z).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let ct = (1.0 - sin2_t).sqrt();
    Some(Vec3::new(-wo.x / eta, -wo.y / eta, -ct))
}

/// GGX normal distribution D(h) (per steradian of h, projected: ∫ D cos θh = 1).
fn ggx_d(h: Vec3, alpha: f64) -> f64 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let c2 = h.z * h.z;
    let k = c2 * (a2 - 1.0) + 1.0;
    a2 / (PI * k * k)
}

/// Smith's Λ for GGX.
fn ggx_lambda(w: Vec3, alpha: f64) -> f64 {
    let c2 = w.z * w.z;
    if c2 <= 0.0 {
        return f64::INFINITY;
    }
    let tan2 = (1.0 - c2).max(0.0) / c2;
    0.5 * ((1.0 + alpha * alpha * tan2).sqrt() - 1.0)
}

/// A microfacet normal from the distribution of normals visible from `wo`.
fn sample_visible_normal(wo: Vec3, alpha: f64, u: [f64; 2]) -> Vec3 {
    let vh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    let p1 = r * phi.cos();
    let mut p2 = r * phi.sin();
    let s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(1e-9)).normalize()
}

/// GGX α for POV-Ray's Blinn highlight exponent `e` (`specular` with
/// `roughness r`: e = 1/r; `phong_size p`: e ≈ 4p), by matching the lobes'
/// widths: α = √(2 / (e + 2)).
pub fn alpha_from_exponent(e: f64) -> f64 {
    (2.0 / (e.max(0.0) + 2.0)).sqrt().clamp(1e-3, 1.0)
}

#[cfg(test)]
mod tests {
    /// The delta lobes' own sample of a diffuse + mirror closure: the mirror
    /// direction with the mirror's reflectance as its weight, and the smooth
    /// share the diffuse lobe's selection probability.
    #[test]
    fn delta_lobe_sample_of_a_coated_surface() {
        let n = Vec3::new(0.0, 0.0, 1.0);
        let mut b = Bsdf::new(n, n);
        b.add(Lobe::Diffuse {
            albedo: Rgb::new(0.5, 0.5, 0.5),
        });
        b.add(Lobe::Mirror {
            min: Rgb::new(0.3, 0.3, 0.3),
            max: Rgb::new(0.3, 0.3, 0.3),
            falloff: 1.0,
            fresnel_eta: 0.0,
        });
        b.finish();
        assert!((b.smooth_share() - 0.625).abs() < 1e-12);
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample_delta_lobe(wo, 0.37, 0.5).expect("a mirror sample");
        assert!(s.delta && !s.passthrough);
        assert!((s.wi - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-12);
        assert!((s.weight.r - 0.3).abs() < 1e-12, "{:?}", s.weight);
        // Without delta lobes there is none.
        let mut d = Bsdf::new(n, n);
        d.add(Lobe::Diffuse {
            albedo: Rgb::new(0.5, 0.5, 0.5),
        });
        d.finish();
        assert!(d.sample_delta_lobe(wo, 0.5, 0.5).is_none());
        assert_eq!(d.smooth_share(), 1.0);
    }

    use super::*;
    use crate::sampling::{chi_square, SampleRng};
    use crate::warp::uniform_sphere;

    fn lobes() -> Vec<(&'static str, Lobe)> {
        vec![
            (
                "diffuse",
                Lobe::Diffuse {
                    albedo: Rgb::new(0.8, 0.5, 0.2),
                },
            ),
            (
                "glossy 0.1",
                Lobe::Glossy {
                    color: Rgb::splat(0.9),
                    alpha: 0.1,
                },
            ),
            (
                "glossy 0.5",
                Lobe::Glossy {
                    color: Rgb::splat(0.9),
                    alpha: 0.5,
                },
            ),
            (
                "rough glass 0.3, entering",
                Lobe::RoughDielectric {
                    eta: 1.5,
                    alpha: 0.3,
                    reflect: Rgb::WHITE,
                    tint: Rgb::splat(0.9),
                },
            ),
            (
                "rough glass 0.15, leaving (total internal reflection)",
                Lobe::RoughDielectric {
                    eta: 1.0 / 1.5,
                    alpha: 0.15,
                    reflect: Rgb::WHITE,
                    tint: Rgb::WHITE,
                },
            ),
        ]
    }

    fn closure(l: Lobe) -> Bsdf {
        let mut b = Bsdf::new(Vec3::Z, Vec3::Z);
        b.add(l);
        b.finish();
        b
    }

    /// Sample directions binned in (cos θ, φ) against the pdf integrated over each bin.
    fn chi_square_lobe(b: &Bsdf, wo: Vec3, seed: u64) -> (f64, f64) {
        let (nz, nphi) = (20, 20);
        let n = 200_000;
        let mut rng = SampleRng::from_seed(seed);
        let mut counts = vec![0u64; nz * nphi];
        let bin = |w: Vec3| {
            let zi = (((w.z + 1.0) / 2.0 * nz as f64) as usize).min(nz - 1);
            let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
            zi * nphi + ((phi / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1)
        };
        let mut failed = 0usize;
        for _ in 0..n {
            match b.sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()]) {
                Some(s) => counts[bin(s.wi)] += 1,
                None => failed += 1,
            }
        }
        // Expected: integrate the pdf over each bin by the midpoint rule in θ (not
        // in cos θ: lobes peaked at a pole are a few degrees wide there).
        let mut expected = vec![0.0; nz * nphi];
        let (sz, sp) = (32, 8);
        for zi in 0..nz {
            let z0 = -1.0 + 2.0 * zi as f64 / nz as f64;
            let z1 = -1.0 + 2.0 * (zi + 1) as f64 / nz as f64;
            let (t0, t1) = (z1.clamp(-1.0, 1.0).acos(), z0.clamp(-1.0, 1.0).acos());
            let dt = (t1 - t0) / sz as f64;
            for pi in 0..nphi {
                let mut acc = 0.0;
                for a in 0..sz {
                    let theta = t0 + (a as f64 + 0.5) * dt;
                    for c in 0..sp {
                        let phi =
                            2.0 * PI * (pi as f64 + (c as f64 + 0.5) / sp as f64) / nphi as f64;
                        let w = Vec3::new(
                            theta.sin() * phi.cos(),
                            theta.sin() * phi.sin(),
                            theta.cos(),
                        );
                        acc +=
                            b.pdf(wo, w) * theta.sin() * dt * (2.0 * PI / nphi as f64 / sp as f64);
                    }
                }
                expected[zi * nphi + pi] = acc * n as f64;
            }
        }
        let total: f64 = expected.iter().sum();
        (
            chi_square::statistic_against(&counts, &expected),
            (n - failed) as f64 / total,
        )
    }

    #[test]
    fn every_smooth_lobe_samples_its_pdf_by_chi_square() {
        for (name, l) in lobes() {
            let b = closure(l);
            for (k, wo) in [
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::new(0.6, 0.0, 0.8).normalize(),
                Vec3::new(-0.9, 0.3, 0.3).normalize(),
            ]
            .into_iter()
            .enumerate()
            {
                let (s, ratio) = chi_square_lobe(&b, wo, 100 + k as u64);
                assert!(s < chi_square::critical(399), "{name} wo {wo:?}: chi2 {s}");
                // Samples that fall below the horizon are lost: the pdf must lose them too.
                assert!(
                    (ratio - 1.0).abs() < 0.02,
                    "{name} wo {wo:?}: pdf mass {ratio}"
                );
            }
        }
    }

    #[test]
    fn sample_weight_agrees_with_eval_and_pdf() {
        let mut rng = SampleRng::from_seed(5);
        for (name, l) in lobes() {
            let b = closure(l);
            for _ in 0..2000 {
                let mut wo = uniform_sphere([rng.next_f64(), rng.next_f64()]);
                wo.z = wo.z.abs().max(0.05);
                let wo = wo.normalize();
                let Some(s) = b.sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()]) else {
                    continue;
                };
                let f = b.eval(wo, s.wi);
                let pdf = b.pdf(wo, s.wi);
                assert!((pdf - s.pdf).abs() <= 1e-9 * pdf.max(1.0), "{name}");
                let expect = f * (s.wi.z.abs() / pdf);
                assert!((expect - s.weight).max_channel().abs() < 1e-9, "{name}");
                assert!(s.weight.is_finite() && s.weight.r >= 0.0, "{name}");
            }
        }
    }

    #[test]
    fn lobes_are_reciprocal_finite_and_conserve_energy() {
        let mut rng = SampleRng::from_seed(6);
        for (name, l) in lobes() {
            let b = closure(l);
            for _ in 0..2000 {
                let mut a = uniform_sphere([rng.next_f64(), rng.next_f64()]);
                let mut c = uniform_sphere([rng.next_f64(), rng.next_f64()]);
                a.z = a.z.abs();
                c.z = c.z.abs();
                // Both above: reflection, which is reciprocal (transmission is not:
                // radiance scales by η² across the interface).
                let (f1, f2) = (b.eval(a, c), b.eval(c, a));
                assert!(f1.is_finite() && f1.r >= 0.0 && f1.g >= 0.0 && f1.b >= 0.0);
                assert!(
                    (f1 - f2).max_channel().abs() <= 1e-9 * f1.max_channel().max(1.0),
                    "{name}: not reciprocal"
                );
            }
            // Directional albedo ∫ f cos dωi ≤ colour, estimated by importance sampling.
            for cz in [1.0, 0.7, 0.3, 0.1] {
                let wo = Vec3::new((1.0f64 - cz * cz).sqrt(), 0.0, cz);
                let n = 100_000;
                let mut sum = Rgb::BLACK;
                for _ in 0..n {
                    if let Some(s) = b.sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()])
                    {
                        sum += s.weight;
                    }
                }
                let albedo = sum / n as f64;
                // Transmitted radiance is divided by η² on entering: energy is that times η².
                let bound = match l {
                    Lobe::RoughDielectric { eta, .. } => {
                        l.albedo() * (1.0f64).max(1.0 / (eta * eta))
                    }
                    _ => l.albedo(),
                };
                assert!(
                    albedo.r <= bound.r * 1.01 + 1e-3,
                    "{name} cos {cz}: albedo {albedo:?} above {bound:?}"
                );
            }
        }
    }

    #[test]
    fn glossy_directional_albedo_is_its_colour() {
        // Single scattering alone loses up to a third at α = 1; with the
        // multiple-scattering term the lobe reflects its colour at every angle.
        let mut rng = SampleRng::from_seed(9);
        for alpha in [0.05, 0.2, 0.5, 0.8, 1.0] {
            let b = closure(Lobe::Glossy {
                color: Rgb::splat(0.9),
                alpha,
            });
            for cz in [1.0, 0.6, 0.25, 0.08] {
                let wo = Vec3::new((1.0f64 - cz * cz).sqrt(), 0.0, cz);
                let n = 200_000;
                let mut sum = 0.0;
                for _ in 0..n {
                    if let Some(s) = b.sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()])
                    {
                        sum += s.weight.r;
                    }
                }
                let albedo = sum / n as f64;
                assert!(
                    (albedo - 0.9).abs() < 0.009,
                    "α {alpha} cos {cz}: albedo {albedo}"
                );
            }
        }
    }

    #[test]
    fn lambertian_directional_albedo_is_its_colour() {
        let b = closure(Lobe::Diffuse {
            albedo: Rgb::splat(1.0),
        });
        let mut rng = SampleRng::from_seed(7);
        let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
        let n = 50_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let s = b
                .sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()])
                .unwrap();
            sum += s.weight.r;
        }
        assert!((sum / n as f64 - 1.0).abs() < 1e-9, "exactly 1 per sample");
    }

    #[test]
    fn dielectric_conserves_energy_and_bends_by_snell() {
        let b = closure(Lobe::Dielectric {
            eta: 1.5,
            reflect: Rgb::WHITE,
            tint: Rgb::WHITE,
        });
        let mut rng = SampleRng::from_seed(8);
        let theta: f64 = 0.6;
        let wo = Vec3::new(theta.sin(), 0.0, theta.cos());
        let (mut refl, mut trans) = (0.0, 0.0);
        let n = 100_000;
        for _ in 0..n {
            let s = b
                .sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()])
                .unwrap();
            if s.wi.z > 0.0 {
                refl += s.weight.r;
            } else {
                // Snell: sin θt = sin θi / η.
                let sin_t = (1.0 - s.wi.z * s.wi.z).sqrt();
                assert!((sin_t - theta.sin() / 1.5).abs() < 1e-12);
                // Radiance is divided by η²; energy (weight·η²) is what adds to 1.
                trans += s.weight.r * 2.25;
            }
        }
        let f = fresnel_dielectric(theta.cos(), 1.5);
        assert!(
            (refl / n as f64 - f).abs() < 0.01,
            "reflected {} vs Fresnel {f}",
            refl / n as f64
        );
        assert!(((refl + trans) / n as f64 - 1.0).abs() < 1e-9);
        // Total internal reflection past the critical angle from inside.
        assert_eq!(fresnel_dielectric(0.5, 1.0 / 1.5), 1.0);
        assert!(refract(Vec3::new(0.9, 0.0, (1.0f64 - 0.81).sqrt()), 1.0 / 1.5).is_none());
        // Normal incidence: ((η − 1)/(η + 1))² = 0.04.
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-12);
    }
}
