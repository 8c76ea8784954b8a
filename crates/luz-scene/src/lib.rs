//! The scene description: plain data, no behaviour beyond small helpers.
//!
//! This crate is the only contract between a scene language (the POV-Ray
//! front end in `luz-pov`) and the renderer (`luz-render`). It knows nothing
//! of syntax and nothing of accelerators or integrators. Every transform is
//! `world_from_object`: it takes object-space points to world space.
#![deny(missing_docs)]

pub mod budget;
pub mod func;
pub mod interrupt;
pub mod julia;
pub mod mesh_camera;
mod texture;

pub use julia::JuliaData;
pub use luz_math::{Bounds3, Matrix4, Motion, TimedTransform, Transform, Vec3};
pub use mesh_camera::{CameraMesh, FaceDistribution, MeshCamera};
pub use texture::*;

use std::sync::Arc;

/// A whole scene, ready to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Light sources, world space.
    pub lights: Vec<Light>,
    /// Top-level objects.
    pub objects: Vec<Object>,
    /// Colour of rays that hit nothing (filter/transmit ignored except for alpha).
    pub background: Color,
    /// `sky_sphere`: pigments seen in the direction of rays that hit nothing, bottom first,
    /// over the background.
    pub sky: Option<SkySphere>,
    /// Constant fogs (`fog { distance D color C }`), applied to every ray.
    pub fogs: Vec<Fog>,
    /// `rainbow { }`s, over every ray that is not a shadow ray.
    pub rainbows: Vec<Rainbow>,
    /// The atmosphere's `media { }` (outside every object).
    pub media: Vec<Media>,
    /// `global_settings`.
    pub settings: GlobalSettings,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            camera: Camera::default(),
            lights: Vec::new(),
            objects: Vec::new(),
            // POV-Ray's default: black and fully transmitting, so that it is
            // transparent in an image with alpha (+UA) and black otherwise.
            background: Color {
                rgb: Vec3::ZERO,
                filter: 0.0,
                transmit: 1.0,
            },
            sky: None,
            fogs: Vec::new(),
            rainbows: Vec::new(),
            media: Vec::new(),
            settings: GlobalSettings::default(),
        }
    }
}

/// `fog { fog_type 1 distance D color C }`: light along a ray of length `t` keeps
/// `exp(-t / D)`, the rest becomes the fog's colour; its `transmit` lets that part through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// Distance at which `1/e` of the light remains.
    pub distance: f64,
    /// Fog colour: its filter and transmit let the light behind through.
    pub color: Color,
    /// `fog_type 2`: ground fog, thinning with height (`None`: constant fog).
    pub ground: Option<GroundFog>,
    /// `turbulence`: the fog thinned by noise along each ray (POV-Ray's way).
    pub turbulence: Option<FogTurbulence>,
}

/// POV-Ray's `rainbow { }`: a fog seen only in a ring of directions around
/// `direction` (the antisolar point), coloured across the ring by its
/// `colour_map`. Angles in radians, as POV-Ray keeps them.
#[derive(Clone, Debug, PartialEq)]
pub struct Rainbow {
    /// The ring's inner angle from the antisolar vector (`angle - width / 2`).
    pub angle: f64,
    /// The ring's width (`width`).
    pub width: f64,
    /// `distance`: the fog's distance (at `1/e`).
    pub distance: f64,
    /// `jitter`: added to the map index at random, ±.
    pub jitter: f64,
    /// Unit antisolar vector (`direction`).
    pub antisolar: Vec3,
    /// Unit up and right vectors about it (`up`, made perpendicular).
    pub up: Vec3,
    /// See `up`.
    pub right: Vec3,
    /// `arc_angle`: half the arc drawn, about `up` (POV-Ray's default of 180
    /// is kept as it keeps it: unconverted, so the whole ring).
    pub arc_angle: f64,
    /// `falloff_angle`: where the arc starts to fade towards its ends.
    pub falloff_angle: f64,
    /// `colour_map` across the ring (index 0 inside to 1 outside).
    pub color_map: Vec<(f64, Color)>,
}

/// A fog's turbulence: at the middle of the ray's span, scaled by `vector`,
/// the turbulence `T` thins the span's width by `1 - e^(-w/distance) min(1, T depth)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FogTurbulence {
    /// `turbulence <v>`: scales the point where the noise is taken.
    pub vector: Vec3,
    /// `octaves` (6).
    pub octaves: u32,
    /// `omega` (0.5).
    pub omega: f64,
    /// `lambda` (2).
    pub lambda: f64,
    /// `turb_depth` (0.5).
    pub depth: f64,
    /// The noise generator (the scene's).
    pub generator: u8,
}

/// POV-Ray's ground fog: at height `y = (p·up − offset) / alt` the density is
/// 1 below `y = 0` and `1 / (1 + y²)` above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundFog {
    /// `fog_offset`: the height up to which the fog is dense.
    pub offset: f64,
    /// `fog_alt`: how fast it thins above (world units).
    pub alt: f64,
    /// `up`: the direction of height (unit).
    pub up: luz_math::Vec3,
}

/// `sky_sphere { pigment {..} ... }`.
#[derive(Clone, Debug, Default)]
pub struct SkySphere {
    /// Pigment layers, bottom first, evaluated at the unit ray direction.
    pub pigments: Vec<Pigment>,
    /// world_from_sky: the directions are taken to sky space by its inverse.
    pub transform: Transform,
}

/// `global_settings { ... }` and the language version that affects rendering.
#[derive(Clone, Debug)]
pub struct GlobalSettings {
    /// `assumed_gamma`; `None` when the scene gave none.
    pub assumed_gamma: Option<f64>,
    /// `max_trace_level` (default 5).
    pub max_trace_level: u32,
    /// `adc_bailout` (default 1/255).
    pub adc_bailout: f64,
    /// `ambient_light` (default white).
    pub ambient_light: Vec3,
    /// `#version` in force at the end of parsing (3.7 when none was given).
    pub language_version: f64,
    /// True when the scene never used `#version`.
    pub version_given: bool,
    /// `radiosity { }`: POV-Ray's irradiance cache in the classic method.
    pub radiosity: Option<PovRadiosity>,
    /// `photons { }`: POV-Ray's photon map in the classic method.
    pub photons: Option<PovPhotons>,
}

/// POV-Ray 3.7's `global_settings { photons { ... } }`, with the defaults its
/// parser gives once the block is there.
#[derive(Clone, Debug, PartialEq)]
pub struct PovPhotons {
    /// `spacing`: the photons' spacing at the targets (world units).
    pub spacing: f64,
    /// `count`: photons wanted; the spacing is worked out from it (`None`: use
    /// `spacing`).
    pub count: Option<f64>,
    /// `gather min, max`: photons an estimate wants at least and uses at most.
    pub gather_min: u32,
    /// See `gather_min`.
    pub gather_max: u32,
    /// `jitter`: the shooting grid's jitter, a fraction of its step.
    pub jitter: f64,
    /// `autostop`: the fraction of a target's cone after which a ring that misses
    /// the target ends the shooting.
    pub autostop: f64,
    /// `expand_thresholds`: the density change accepted when an estimate is
    /// widened, and the photons that are always enough.
    pub expand_tolerance: f64,
    /// See `expand_tolerance`.
    pub expand_min: u32,
    /// `max_trace_level` of the photons (`None`: the scene's).
    pub max_trace_level: Option<u32>,
    /// `adc_bailout` of the photons (`None`: the scene's).
    pub adc_bailout: Option<f64>,
    /// `radius`: the gather radius (`None`: worked out from the photons).
    pub radius: Option<f64>,
    /// `radius`'s multiplier of the gather radius.
    pub radius_multiplier: f64,
    /// `radius`'s third value: the media photons' gather radius (`None`:
    /// worked out from them).
    pub media_radius: Option<f64>,
    /// `radius`'s fourth value: its multiplier.
    pub media_radius_multiplier: f64,
    /// `media max_steps, factor` (0: no media photons).
    pub media_max_steps: u32,
    /// See `media_max_steps`.
    pub media_factor: f64,
    /// `save_file`: where to write the photon map.
    pub save_file: Option<String>,
    /// `load_file`: where to read it from instead of shooting.
    pub load_file: Option<String>,
}

impl Default for PovPhotons {
    fn default() -> Self {
        PovPhotons {
            spacing: 1.0,
            count: None,
            gather_min: 20,
            gather_max: 100,
            jitter: 0.4,
            autostop: 0.5,
            expand_tolerance: 0.2,
            expand_min: 35,
            max_trace_level: None,
            adc_bailout: None,
            radius: None,
            radius_multiplier: 1.0,
            media_radius: None,
            media_radius_multiplier: 1.0,
            media_max_steps: 0,
            media_factor: 1.0,
            save_file: None,
            load_file: None,
        }
    }
}

/// An object's `photons { }`: how POV-Ray's photons treat it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjectPhotons {
    /// `target [multiplier]`: photons are shot at it, at the global spacing
    /// times the multiplier.
    pub target: Option<f64>,
    /// `refraction on|off` (`None`: not said).
    pub refraction: Option<bool>,
    /// `reflection on|off` (`None`: not said).
    pub reflection: Option<bool>,
    /// `collect off`: it gathers and stores no photons.
    pub no_collect: bool,
    /// `pass_through`: photons cross it unbent.
    pub pass_through: bool,
}

impl ObjectPhotons {
    /// Nothing was said.
    pub fn is_unset(&self) -> bool {
        *self == ObjectPhotons::default()
    }
}

/// A light's `photons { }`, and how it meets media.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LightPhotons {
    /// `media_interaction off`: media do not scatter this light.
    pub media_interaction_off: bool,
    /// `media_attenuation on`: light through media is dimmed by them.
    pub media_attenuation: bool,
    /// `refraction on|off` (`None`: not said).
    pub refraction: Option<bool>,
    /// `reflection on|off` (`None`: not said).
    pub reflection: Option<bool>,
    /// `area_light`: photons leave every point of its grid.
    pub area_light: bool,
}

/// POV-Ray 3.7's `global_settings { radiosity { ... } }`, with its defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct PovRadiosity {
    /// First pretrace pass's cell size, a fraction of the image's larger side.
    pub pretrace_start: f64,
    /// Last pretrace pass's cell size.
    pub pretrace_end: f64,
    /// Rays a new sample takes at the first bounce (`count N`).
    pub count: u32,
    /// The direction pool (`count N, M`; at least 1600).
    pub pool: u32,
    /// Weight of cached samples needed to reuse them (`nearest_count n`).
    pub nearest_count: u32,
    /// The adaptive pretrace's threshold (`nearest_count`'s second value; 0: off).
    pub nearest_count_pretrace: u32,
    /// Largest error of a reused sample.
    pub error_bound: f64,
    /// `error_bound`'s factor during the pretrace.
    pub low_error_factor: f64,
    /// Bounces of radiosity.
    pub recursion_limit: u32,
    /// Smallest reuse radius, a fraction of the distance to the camera (`None`: not given).
    pub minimum_reuse: Option<f64>,
    /// Largest reuse radius (`None`: not given).
    pub maximum_reuse: Option<f64>,
    /// How far gathered light is turned grey (0: not at all).
    pub gray_threshold: f64,
    /// Factor of the gathered light.
    pub brightness: f64,
    /// Sample rays' `adc_bailout`.
    pub adc_bailout: f64,
    /// Take new samples in the final render wherever the cache is thin.
    pub always_sample: bool,
    /// Directions and lookups about the perturbed normal.
    pub normal: bool,
    /// Media in sample rays.
    pub media: bool,
    /// Subsurface light in sample rays.
    pub subsurface: bool,
    /// Largest channel a sample ray may bring (`None`: no clamp).
    pub max_sample: Option<f64>,
    /// POV-Ray 3.6's `save_file "NAME"`: write the cache there after the
    /// pretrace (as 3.7's `+RFO` does).
    pub save_file: Option<String>,
    /// POV-Ray 3.6's `load_file "NAME"`: start from the cache there (`+RFI`).
    pub load_file: Option<String>,
}

impl Default for PovRadiosity {
    fn default() -> Self {
        PovRadiosity {
            pretrace_start: 0.08,
            pretrace_end: 0.04,
            count: 35,
            pool: 1600,
            nearest_count: 5,
            nearest_count_pretrace: 0,
            error_bound: 1.8,
            low_error_factor: 0.5,
            recursion_limit: 2,
            minimum_reuse: None,
            maximum_reuse: None,
            gray_threshold: 0.0,
            brightness: 1.0,
            adc_bailout: 0.01,
            always_sample: false,
            normal: false,
            media: false,
            subsurface: false,
            max_sample: None,
            save_file: None,
            load_file: None,
        }
    }
}

impl PovRadiosity {
    /// The reuse radii as POV-Ray settles them (`Parse_Frame`): an unset minimum
    /// becomes half the maximum where the default would exceed it, and so on.
    pub fn reuse(&self) -> (f64, f64) {
        let (dmin, dmax) = (0.015, 0.2);
        match (self.minimum_reuse, self.maximum_reuse) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, if a > dmax / 2.0 { 2.0 * a } else { dmax }),
            (None, Some(b)) => (if dmin > b / 2.0 { b / 2.0 } else { dmin }, b),
            (None, None) => (dmin, dmax),
        }
    }
}

impl Default for GlobalSettings {
    fn default() -> Self {
        GlobalSettings {
            assumed_gamma: None,
            max_trace_level: 5,
            adc_bailout: 1.0 / 255.0,
            ambient_light: Vec3::ONE,
            language_version: 3.7,
            version_given: false,
            radiosity: None,
            photons: None,
        }
    }
}

/// Camera projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole perspective.
    Perspective,
    /// Parallel projection; `right` and `up` give the film's size in world units.
    Orthographic,
    /// `fisheye`: a disc of `angle` degrees across (pixels outside it are black).
    Fisheye(f64),
    /// `ultra_wide_angle`: `angle` degrees across, by angles in x and y.
    UltraWideAngle(f64),
    /// `omnimax`: POV-Ray's 180° dome projection.
    Omnimax,
    /// `panoramic`: 180° across, tangent up the sides.
    Panoramic,
    /// `cylinder 1..4`: kind and `angle` degrees around the cylinder's axis
    /// (1: vertical axis, viewpoint fixed; 2: horizontal; 3, 4: moving viewpoint).
    Cylinder(u8, f64),
    /// `spherical`: `angle H, V` degrees of longitude and latitude.
    Spherical(f64, f64),
    /// `mesh_camera`: rays leave the faces of meshes ([`Camera::mesh`]).
    Mesh,
}

/// A camera, already resolved to world-space vectors: the ray through the normalised
/// film position `(u, v)` (u right, v up, both in [-0.5, 0.5]) is
/// `location + direction + u * right + v * up` for perspective.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Projection type.
    pub projection: Projection,
    /// Eye point.
    pub location: Vec3,
    /// From the eye to the film centre.
    pub direction: Vec3,
    /// Full film width vector.
    pub right: Vec3,
    /// Full film height vector.
    pub up: Vec3,
    /// Focal blur (`aperture` and `blur_samples` given).
    pub focal_blur: Option<FocalBlur>,
    /// `shutter OPEN, CLOSE`: the interval of time the image integrates over
    /// (motion blur); `None`: every ray at time 0.
    pub shutter: Option<(f64, f64)>,
    /// `shutter_samples N`: moments each camera sample averages over while the
    /// shutter is open (with `--spp`, each of those samples has a moment of its own).
    pub shutter_samples: u32,
    /// `mesh_camera { }` (the projection is then [`Projection::Mesh`]).
    pub mesh: Option<Arc<MeshCamera>>,
    /// `normal { }`: the pattern that perturbs every camera ray's direction,
    /// taken at the ray's film position.
    pub normal: Option<Arc<Normal>>,
}

/// POV-Ray's focal blur settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FocalBlur {
    /// Lens diameter.
    pub aperture: f64,
    /// Fewest camera rays per pixel (`blur_samples MIN, MAX`).
    pub min_samples: u32,
    /// Most camera rays per pixel.
    pub max_samples: u32,
    /// Distance from the eye to `focal_point`.
    pub focal_distance: f64,
    /// `confidence` of the stopping rule (0..1, default 0.9).
    pub confidence: f64,
    /// `variance` of the stopping rule (default 1/128).
    pub variance: f64,
}

impl Default for Camera {
    /// POV-Ray's default camera: at the origin looking along +z, `right 1.33*x`, `up y`.
    fn default() -> Self {
        Camera {
            projection: Projection::Perspective,
            location: Vec3::ZERO,
            direction: Vec3::Z,
            right: Vec3::new(1.33, 0.0, 0.0),
            up: Vec3::Y,
            focal_blur: None,
            shutter: None,
            shutter_samples: 16,
            mesh: None,
            normal: None,
        }
    }
}

/// The kind of a light source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Radiates equally in all directions.
    Point,
    /// A cone of light towards `point_at`. Angles in degrees, as in the scene.
    Spot {
        /// Target point, world space.
        point_at: Vec3,
        /// Full-intensity half angle (degrees).
        radius: f64,
        /// Zero-intensity half angle (degrees).
        falloff: f64,
        /// Exponent of the fall-off inside the cone.
        tightness: f64,
    },
    /// Parallel rays along `point_at - location`.
    Parallel {
        /// Target point, world space.
        point_at: Vec3,
    },
}

/// The rectangle (or disc) of an area light: POV-Ray's `area_light <axis1>,
/// <axis2>, size1, size2` with its modifiers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    /// Full extent along the first axis, world space (centred on the light's position).
    pub axis1: Vec3,
    /// Full extent along the second axis.
    pub axis2: Vec3,
    /// Sample points along `axis1` (at least 1).
    pub size1: u32,
    /// Sample points along `axis2` (at least 1).
    pub size2: u32,
    /// `adaptive N`: test the corners first and subdivide where they differ, at least
    /// `N` levels deep; `None` tests every point.
    pub adaptive: Option<u32>,
    /// `jitter`: each point moves at random within its cell.
    pub jitter: bool,
    /// `circular`: the grid is mapped onto the disc inscribed in the rectangle.
    pub circular: bool,
    /// `orient`: the axes turn to face each shaded point (lengths kept).
    pub orient: bool,
}

/// A light source.
#[derive(Clone, Debug)]
pub struct Light {
    /// Position, world space.
    pub position: Vec3,
    /// Colour (linear, times intensity).
    pub color: Vec3,
    /// Kind and its parameters.
    pub kind: LightKind,
    /// Casts no shadows.
    pub shadowless: bool,
    /// `fade_distance` (0: no fading).
    pub fade_distance: f64,
    /// `fade_power` (0: no fading).
    pub fade_power: f64,
    /// `area_light`: soft shadows from a grid of points.
    pub area: Option<AreaLight>,
    /// `area_illumination`: diffuse and highlights computed from every point of the
    /// area light, not from its centre only.
    pub area_illumination: bool,
    /// `photons { }`.
    pub photons: LightPhotons,
    /// The `light_group` the light belongs to (`None`: a global light, which
    /// lights every object but those of groups without `global_lights`).
    pub group: Option<u32>,
    /// `projected_through { object }`: the light reaches only the points
    /// whose shadow ray passes through the object (only what lies between
    /// the point and the object shadows them). World space.
    pub projected_through: Option<Arc<Object>>,
}

impl Light {
    /// A plain point light at `position` of colour `color` (POV-Ray's
    /// `light_source { position, color }` before any modifier).
    pub fn point(position: Vec3, color: Vec3) -> Light {
        Light {
            position,
            color,
            kind: LightKind::Point,
            shadowless: false,
            fade_distance: 0.0,
            fade_power: 0.0,
            area: None,
            area_illumination: false,
            photons: LightPhotons::default(),
            group: None,
            projected_through: None,
        }
    }
}

/// Boolean operations of constructive solid geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsgOperation {
    /// All surfaces of all children.
    Union,
    /// Union without the inner surfaces.
    Merge,
    /// The common volume.
    Intersection,
    /// The first child minus the others.
    Difference,
}

/// Geometric questions a scene language asks while it is read (POV-Ray's
/// `trace()` and `inside()`), answered by whoever can intersect shapes: the
/// renderer supplies an implementation, so the language front end needs no
/// geometry of its own.
pub trait GeometryQueries: Send + Sync {
    /// The object made ready for many questions (its acceleration structures and
    /// any height field or mesh built once): a scene that calls `trace()` on one
    /// object hundreds of times pays for building it once.
    fn prepare(&self, object: &Object) -> Box<dyn PreparedGeometry>;
    /// The first intersection of the ray `origin + t direction` (t > 0) with the object,
    /// as (point, unit outward normal), world space.
    fn trace(&self, object: &Object, origin: Vec3, direction: Vec3) -> Option<(Vec3, Vec3)> {
        self.prepare(object).trace(origin, direction)
    }
    /// True when `point` is inside the object.
    fn inside(&self, object: &Object, point: Vec3) -> bool {
        self.prepare(object).inside(point)
    }
}

/// One object, ready for [`GeometryQueries`]' questions.
pub trait PreparedGeometry {
    /// As [`GeometryQueries::trace`].
    fn trace(&self, origin: Vec3, direction: Vec3) -> Option<(Vec3, Vec3)>;
    /// As [`GeometryQueries::inside`].
    fn inside(&self, point: Vec3) -> bool;
}

/// One term `c x^i y^j z^k` of an algebraic surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolyTerm {
    /// Powers of x, y and z.
    pub powers: [u8; 3],
    /// Coefficient.
    pub c: f64,
}

/// An algebraic surface `Σ c x^i y^j z^k = 0` of degree `order`: POV-Ray's
/// `quadric`, `cubic`, `quartic`, `poly` and `polynomial`. Its inside is where
/// the sum is negative.
#[derive(Clone, Debug, PartialEq)]
pub struct PolyData {
    /// The highest total degree allowed (2 for quadrics, up to 35).
    pub order: u32,
    /// The non-zero terms.
    pub terms: Vec<PolyTerm>,
    /// `sturm`: POV-Ray's flag for its slower, surer root solver (luz always
    /// isolates roots by Sturm sequences; kept for the record).
    pub sturm: bool,
}

impl PolyData {
    /// The terms of POV-Ray's coefficient order for `order`: `x^n`, `x^(n-1) y`,
    /// … down to the constant (the powers of x descending, then of y, then of z).
    pub fn pov_order(order: u32) -> Vec<[u8; 3]> {
        let n = order as i32;
        let mut v = Vec::new();
        for i in (0..=n).rev() {
            for j in (0..=n - i).rev() {
                for k in (0..=n - i - j).rev() {
                    v.push([i as u8, j as u8, k as u8]);
                }
            }
        }
        v
    }

    /// The sum at `p`.
    pub fn eval(&self, p: Vec3) -> f64 {
        self.terms
            .iter()
            .map(|t| {
                t.c * p.x.powi(t.powers[0] as i32)
                    * p.y.powi(t.powers[1] as i32)
                    * p.z.powi(t.powers[2] as i32)
            })
            .sum()
    }

    /// Bounds of the inside when it is an ellipsoid (a quadric whose square
    /// part is positive definite around a negative inside); infinite otherwise.
    pub fn bounds(&self) -> Bounds3 {
        if self.terms.iter().any(|t| t.powers.iter().sum::<u8>() > 2) {
            return Bounds3::INFINITE;
        }
        // P(p) = pᵀ A p + b·p + c with A symmetric.
        let mut a = [[0.0f64; 3]; 3];
        let mut b = [0.0f64; 3];
        let mut c = 0.0;
        for t in &self.terms {
            let p = t.powers;
            let nz: Vec<usize> = (0..3).filter(|&i| p[i] > 0).collect();
            match (p.iter().sum::<u8>(), nz.as_slice()) {
                (0, _) => c += t.c,
                (1, [i]) => b[*i] += t.c,
                (2, [i]) => a[*i][*i] += t.c,
                (2, [i, j]) => {
                    a[*i][*j] += 0.5 * t.c;
                    a[*j][*i] += 0.5 * t.c;
                }
                _ => return Bounds3::INFINITE,
            }
        }
        let m = Matrix4 {
            m: [
                [a[0][0], a[0][1], a[0][2], 0.0],
                [a[1][0], a[1][1], a[1][2], 0.0],
                [a[2][0], a[2][1], a[2][2], 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ],
        };
        // Positive definite: all leading minors positive.
        let m1 = a[0][0];
        let m2 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
        if !(m1 > 0.0 && m2 > 0.0 && det > 0.0) {
            return Bounds3::INFINITE;
        }
        let Some(inv) = m.inverse() else {
            return Bounds3::INFINITE;
        };
        let inv = inv.m;
        // Centre -A⁻¹b/2; there P = c - bᵀA⁻¹b/4 = -k.
        let center = Vec3::new(
            -0.5 * (inv[0][0] * b[0] + inv[0][1] * b[1] + inv[0][2] * b[2]),
            -0.5 * (inv[1][0] * b[0] + inv[1][1] * b[1] + inv[1][2] * b[2]),
            -0.5 * (inv[2][0] * b[0] + inv[2][1] * b[1] + inv[2][2] * b[2]),
        );
        let k = -(c + 0.5 * (b[0] * center.x + b[1] * center.y + b[2] * center.z));
        if k.is_nan() || k <= 0.0 {
            return Bounds3::EMPTY;
        }
        // Half-extent along axis i: sqrt(k (A⁻¹)ᵢᵢ), with a little slack for rounding.
        let h = Vec3::new(
            (k * inv[0][0]).sqrt(),
            (k * inv[1][1]).sqrt(),
            (k * inv[2][2]).sqrt(),
        ) * (1.0 + 1e-9);
        Bounds3::new(center - h, center + h)
    }
}

/// A plane curve `(x(s), y(s))`, `s` in [0, 1], each coordinate a polynomial
/// of degree at most 3 with its coefficients lowest power first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curve2 {
    /// x(s) = x[0] + x[1] s + x[2] s² + x[3] s³.
    pub x: [f64; 4],
    /// y(s), likewise.
    pub y: [f64; 4],
}

impl Curve2 {
    /// The segment from `a` to `b`.
    pub fn line(a: (f64, f64), b: (f64, f64)) -> Curve2 {
        Curve2 {
            x: [a.0, b.0 - a.0, 0.0, 0.0],
            y: [a.1, b.1 - a.1, 0.0, 0.0],
        }
    }
    /// The quadratic Bézier curve with control points `a`, `c`, `b`.
    pub fn quad(a: (f64, f64), c: (f64, f64), b: (f64, f64)) -> Curve2 {
        let q = |a: f64, c: f64, b: f64| [a, 2.0 * (c - a), a - 2.0 * c + b, 0.0];
        Curve2 {
            x: q(a.0, c.0, b.0),
            y: q(a.1, c.1, b.1),
        }
    }
    /// The cubic Bézier curve with control points `a`, `c1`, `c2`, `b`.
    pub fn cubic(a: (f64, f64), c1: (f64, f64), c2: (f64, f64), b: (f64, f64)) -> Curve2 {
        let q = |a: f64, c: f64, d: f64, b: f64| {
            [
                a,
                3.0 * (c - a),
                3.0 * (a - 2.0 * c + d),
                b - a + 3.0 * (c - d),
            ]
        };
        Curve2 {
            x: q(a.0, c1.0, c2.0, b.0),
            y: q(a.1, c1.1, c2.1, b.1),
        }
    }
    /// The point at `s`.
    pub fn at(&self, s: f64) -> (f64, f64) {
        let e = |c: &[f64; 4]| ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
        (e(&self.x), e(&self.y))
    }
}

/// The least and greatest of `c(s)` over [0, 1] (a cubic, lowest power first):
/// at the ends and where the derivative vanishes.
pub fn extent(c: &[f64; 4]) -> (f64, f64) {
    let e = |s: f64| ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
    let (mut lo, mut hi) = (e(0.0).min(e(1.0)), e(0.0).max(e(1.0)));
    if let Some((a, b)) = luz_math::solve_quadratic(3.0 * c[3], 2.0 * c[2], c[1]) {
        for s in [a, b] {
            if s > 0.0 && s < 1.0 {
                lo = lo.min(e(s));
                hi = hi.max(e(s));
            }
        }
    }
    (lo, hi)
}

/// A region of the plane bounded by closed contours, filled by the even-odd
/// rule (one glyph of a `text`, or a `prism`'s outline).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Region2 {
    /// Closed contours, each a chain of curves end to start.
    pub contours: Vec<Vec<Curve2>>,
}

/// POV-Ray's `bicubic_patch`: a bicubic Bézier surface over (u, v) in [0, 1]²,
/// drawn as POV-Ray draws it, as the flat triangles of its subdivision.
#[derive(Clone, Debug, PartialEq)]
pub struct BicubicPatchData {
    /// The control points, `points[i][j]` the `4 i + j`-th of the scene's 16:
    /// `i` runs along u, `j` along v.
    pub points: [[Vec3; 4]; 4],
    /// `type`: 0 (subdivided for each ray in POV-Ray) or 1 (subdivided once);
    /// the same surface either way.
    pub patch_type: u8,
    /// `u_steps`: at most this many halvings along u (2^u_steps pieces).
    pub u_steps: u32,
    /// `v_steps`, likewise along v.
    pub v_steps: u32,
    /// `flatness`: a piece whose control points all lie nearer than this to
    /// the plane of its corners is not halved further (0: halve to the steps).
    pub flatness: f64,
    /// `uv_vectors`: the texture coordinates of the corners (u, v) = (0, 0),
    /// (1, 0), (1, 1) and (0, 1) of POV-Ray's uv square.
    pub uv_vectors: [(f64, f64); 4],
}

/// The most halvings of a `bicubic_patch` along u or along v that luz makes
/// (4^9 pieces at most).
pub const MAX_PATCH_STEPS: u32 = 9;

/// The spline of a `sphere_sweep`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepSpline {
    /// `linear_spline`: straight segments between consecutive spheres.
    Linear,
    /// `cubic_spline`: Catmull-Rom, through every sphere but the first and last.
    CatmullRom,
    /// `b_spline`: a uniform cubic B-spline, through none of them.
    BSpline,
}

/// POV-Ray's `sphere_sweep`: the union of the spheres whose centres and radii
/// follow the spline through the modelling spheres.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereSweepData {
    /// The spline.
    pub spline: SweepSpline,
    /// The modelling spheres: centre and radius (at least 2, or 4 for the
    /// cubic splines).
    pub spheres: Vec<(Vec3, f64)>,
    /// `tolerance`: hits nearer than this along the ray are dropped (1e-6).
    pub tolerance: f64,
}

/// Plane regions swept straight along an axis between two heights: `text`
/// (glyphs in the xy plane, swept along z) and linear `prism`s (outlines in
/// the xz plane, swept along y).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepData {
    /// The regions (their union is the shape).
    pub regions: Vec<Region2>,
    /// Sweep axis: 2 for z (plane coordinates x, y), 1 for y (plane x, z).
    pub axis: u8,
    /// Lower and upper heights along the axis.
    pub heights: (f64, f64),
    /// `conic_sweep`: the outline is at height 1 and scales with the height
    /// (from the apex at the origin); otherwise it is the same at every height.
    pub conic: bool,
    /// `open`: no caps at the end heights.
    pub open: bool,
}

impl SweepData {
    /// Object-space bounds: the curves' control hulls over the heights.
    pub fn bounds(&self) -> Bounds3 {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for c in self
            .regions
            .iter()
            .flat_map(|r| r.contours.iter().flatten())
        {
            let ((x0, x1), (y0, y1)) = (extent(&c.x), extent(&c.y));
            lo = (lo.0.min(x0), lo.1.min(y0));
            hi = (hi.0.max(x1), hi.1.max(y1));
        }
        if lo.0 > hi.0 {
            return Bounds3::EMPTY;
        }
        let (h0, h1) = self.heights;
        if self.conic {
            // The outline scaled by every height between (from the apex).
            let m = h0.abs().max(h1.abs());
            let ru = lo.0.abs().max(hi.0.abs()) * m;
            let rv = lo.1.abs().max(hi.1.abs()) * m;
            let (a, b, c, d) = (-ru, ru, -rv, rv);
            return if self.axis == 1 {
                Bounds3::new(Vec3::new(a, h0, c), Vec3::new(b, h1, d))
            } else {
                Bounds3::new(Vec3::new(a, c, h0), Vec3::new(b, d, h1))
            };
        }
        if self.axis == 1 {
            Bounds3::new(Vec3::new(lo.0, h0, lo.1), Vec3::new(hi.0, h1, hi.1))
        } else {
            Bounds3::new(Vec3::new(lo.0, lo.1, h0), Vec3::new(hi.0, hi.1, h1))
        }
    }
}

/// One component of a blob: a field `strength (1 - q)²` where `q < 1`, `q`
/// the squared distance over the squared radius in the component's own
/// space (after its transform).
#[derive(Clone, Debug, PartialEq)]
pub struct BlobElement {
    /// `None` for a sphere about the origin; `Some(length)` for a cylinder
    /// from the origin along +z with hemispherical ends.
    pub cylinder: Option<f64>,
    /// Radius.
    pub radius: f64,
    /// Strength (negative ones take away).
    pub strength: f64,
    /// The blob's space from the component's.
    pub transform: Transform,
    /// The component's own texture: an index into [`BlobData::textures`]
    /// (`None`: the blob's texture).
    pub texture: Option<u32>,
}

impl BlobElement {
    /// The component's field `strength (1 - q)²` at the blob-space point
    /// `p` (0 beyond its radius).
    pub fn field(&self, p: Vec3) -> f64 {
        let p = self.transform.inverse_point(p);
        let z = match self.cylinder {
            Some(len) if p.z > len => p.z - len,
            Some(_) if p.z >= 0.0 => 0.0,
            _ => p.z,
        };
        let q = (p.x * p.x + p.y * p.y + z * z) / (self.radius * self.radius);
        if q < 1.0 {
            self.strength * (1.0 - q) * (1.0 - q)
        } else {
            0.0
        }
    }
}

/// `blob { threshold T sphere { } cylinder { } ... }`: where the components'
/// summed field exceeds the threshold.
#[derive(Clone, Debug)]
pub struct BlobData {
    /// Threshold (POV-Ray's default 1).
    pub threshold: f64,
    /// Components.
    pub elements: Vec<BlobElement>,
    /// The components' own textures, in the blob's space (empty when none has
    /// one). POV-Ray shades a point of such a blob with every texture whose
    /// component's field reaches it, weighted by that field's magnitude.
    pub textures: Vec<Texture>,
}

impl BlobData {
    /// Bounds of the positive components (infinite for a threshold ≤ 0).
    pub fn bounds(&self) -> Bounds3 {
        if self.threshold <= 0.0 {
            return Bounds3::INFINITE;
        }
        self.elements
            .iter()
            .filter(|e| e.strength > 0.0)
            .fold(Bounds3::EMPTY, |b, e| {
                let r = e.radius;
                let l = e.cylinder.unwrap_or(0.0);
                let local = Bounds3::new(Vec3::new(-r, -r, -r), Vec3::new(r, r, l + r));
                b.union(&local.transformed(&e.transform))
            })
    }
}

/// Triangle mesh data shared between instances.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    /// Vertex positions, object space.
    pub vertices: Vec<Vec3>,
    /// Per-vertex normals (may be empty).
    pub normals: Vec<Vec3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle normal indices (into `normals`) for smooth triangles.
    pub normal_indices: Vec<Option<[u32; 3]>>,
    /// Texture coordinates (`uv_vectors`, OBJ `vt`, PLY per-vertex uvs); empty when absent.
    pub uvs: Vec<[f64; 2]>,
    /// Per-triangle uv indices (into `uvs`), `None` for a triangle without uvs. Empty when the
    /// mesh has no uvs; otherwise one entry per triangle.
    pub uv_indices: Vec<Option<[u32; 3]>>,
    /// Per-triangle texture indices into `textures` (`None`: the object's texture).
    pub triangle_textures: Vec<Option<u32>>,
    /// Textures referenced by triangles.
    pub textures: Vec<Texture>,
    /// `inside_vector` given: the mesh is closed and has an inside.
    pub inside_vector: Option<Vec3>,
}

/// Geometric shapes in object space.
#[derive(Clone, Debug)]
pub enum Shape {
    /// `sphere { center, radius }`.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f64,
    },
    /// `plane { normal, distance }`: points with `p . n = distance` (n normalised).
    Plane {
        /// Unit normal.
        normal: Vec3,
        /// Offset along the normal.
        distance: f64,
    },
    /// `box { corner1, corner2 }`.
    Box {
        /// Lower corner.
        min: Vec3,
        /// Upper corner.
        max: Vec3,
    },
    /// `cone { base, base_radius, cap, cap_radius [open] }`; a cylinder has equal radii.
    Cone {
        /// Centre of the base disc.
        base: Vec3,
        /// Radius at the base.
        base_radius: f64,
        /// Centre of the cap disc.
        cap: Vec3,
        /// Radius at the cap.
        cap_radius: f64,
        /// No end caps.
        open: bool,
    },
    /// `disc { center, normal, radius [, hole_radius] }`.
    Disc {
        /// Centre.
        center: Vec3,
        /// Unit normal.
        normal: Vec3,
        /// Outer radius.
        radius: f64,
        /// Inner radius.
        hole_radius: f64,
    },
    /// `torus { major, minor }`, around the y axis.
    Torus {
        /// Radius of the centre circle.
        major: f64,
        /// Radius of the tube.
        minor: f64,
    },
    /// `polygon { n, points }`: already split into closed loops, all in one plane.
    Polygon {
        /// Closed loops (first point not repeated); holes by the even-odd rule.
        loops: Vec<Vec<Vec3>>,
    },
    /// A triangle mesh (also one `triangle` or `smooth_triangle`).
    Mesh(Arc<MeshData>),
    /// An algebraic surface: `quadric`, `cubic`, `quartic`, `poly`, `polynomial`.
    Poly(Arc<PolyData>),
    /// `blob`: summed component fields over a threshold.
    Blob(Arc<BlobData>),
    /// `isosurface`: where a function crosses its threshold, inside a container.
    Isosurface(Arc<IsosurfaceData>),
    /// `parametric { }`.
    Parametric(Arc<ParametricData>),
    /// `height_field`: a grid of heights over the unit square.
    HeightField(Arc<HeightFieldData>),
    /// julia_fractal: a 3D slice of a 4D quaternion or hypercomplex Julia set.
    Julia(Arc<JuliaData>),
    /// `lathe`: a plane curve (x the radius, y the height) turned about y.
    Lathe(Arc<Vec<Curve2>>),
    /// Plane regions swept along an axis: `text`, linear `prism`.
    Sweep(Arc<SweepData>),
    /// `sor`: a surface of revolution about y whose squared radius is a
    /// cubic in the height between consecutive points.
    Sor(Arc<SorData>),
    /// `ovus`: two spheres on the y axis joined by a piece of a spindle torus
    /// tangent to both.
    Ovus {
        /// Radius of the bottom sphere, centred at the origin.
        bottom: f64,
        /// Radius of the top sphere.
        top: f64,
        /// Height of the top sphere's centre (POV-Ray 3.8's `distance`;
        /// the bottom radius by default).
        distance: f64,
        /// Radius of the joining circle (POV-Ray 3.8's `radius`; twice the
        /// larger sphere's radius by default).
        radius: f64,
    },
    /// `lemon`: the inner part of a spindle torus between two discs.
    Lemon {
        /// Centre of the top disc.
        apex: Vec3,
        /// Radius of the top disc.
        apex_radius: f64,
        /// Centre of the bottom disc.
        base: Vec3,
        /// Radius of the bottom disc.
        base_radius: f64,
        /// Radius of the turned circle joining the discs' rims.
        inner_radius: f64,
        /// No end discs.
        open: bool,
    },
    /// `bicubic_patch`: a Bézier patch of 4 × 4 control points.
    BicubicPatch(Arc<BicubicPatchData>),
    /// `sphere_sweep`: a sphere moved along a spline, its radius along another.
    SphereSweep(Arc<SphereSweepData>),
    /// `superellipsoid { <e, n> }`: `(|x|^(2/e) + |y|^(2/e))^(e/n) + |z|^(2/n) = 1`.
    Superellipsoid {
        /// East-west exponent (the xy cross-section).
        e: f64,
        /// North-south exponent.
        n: f64,
    },
    /// CSG of child objects.
    Csg {
        /// The operation.
        operation: CsgOperation,
        /// The operands, shared: `#declare U = union { object { U } ... }` in a
        /// loop copies a reference to `U`, not all of it (linear parse time).
        /// Change one through `Arc::make_mut`, which copies it when shared.
        children: Vec<Arc<Object>>,
    },
    /// A light source placed in CSG (it has no surface; kept so lights keep their transform).
    Empty,
}

/// POV-Ray's `sor { n, <r0, y0>, ..., <rn-1, yn-1> [open] }`: `n - 3`
/// segments; segment `i` joins points `i + 1` and `i + 2`, its squared radius
/// the cubic in y through theirs, with slopes taken from points `i` and `i + 3`.
#[derive(Clone, Debug, PartialEq)]
pub struct SorData {
    /// The points: x the radius (not negative), y the height (increasing
    /// from the second to the second last).
    pub points: Vec<(f64, f64)>,
    /// `open`: no discs at the bottom and top.
    pub open: bool,
}

/// One segment of a [`SorData`]: the squared radius
/// `f(y) = c[0] + c[1] u + c[2] u² + c[3] u³` with `u = y - y0`, for `y` in
/// `[y0, y1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SorSegment {
    /// Coefficients in `u = y - y0`, lowest power first.
    pub c: [f64; 4],
    /// Lowest height.
    pub y0: f64,
    /// Highest height.
    pub y1: f64,
    /// The largest radius over the segment.
    pub rmax: f64,
}

impl SorSegment {
    /// `f` at the height `y`.
    pub fn f(&self, y: f64) -> f64 {
        let u = y - self.y0;
        ((self.c[3] * u + self.c[2]) * u + self.c[1]) * u + self.c[0]
    }

    /// `f'` at the height `y`.
    pub fn slope(&self, y: f64) -> f64 {
        let u = y - self.y0;
        (3.0 * self.c[3] * u + 2.0 * self.c[2]) * u + self.c[1]
    }
}

impl SorData {
    /// The segments (POV-Ray's cubic through the squared radii of points
    /// `i + 1` and `i + 2`, with the slopes of the chords from point `i` to
    /// `i + 2` and from `i + 1` to `i + 3`); `None` with fewer than four
    /// points, a negative radius, or inner heights that do not increase.
    pub fn segments(&self) -> Option<Vec<SorSegment>> {
        let p = &self.points;
        if p.len() < 4
            || p.iter()
                .any(|&(r, y)| !(r >= 0.0 && r.is_finite() && y.is_finite()))
        {
            return None;
        }
        let mut out = Vec::with_capacity(p.len() - 3);
        for i in 0..p.len() - 3 {
            let (a, b, c, d) = (p[i], p[i + 1], p[i + 2], p[i + 3]);
            let h = c.1 - b.1;
            if h.is_nan() || h <= 0.0 || c.1 == a.1 || d.1 == b.1 {
                return None;
            }
            // Hermite data of r² at both ends, in u = y - b.y.
            let (f0, f1) = (b.0 * b.0, c.0 * c.0);
            let m0 = 2.0 * b.0 * (c.0 - a.0) / (c.1 - a.1);
            let m1 = 2.0 * c.0 * (d.0 - b.0) / (d.1 - b.1);
            let q = (f1 - f0) / h;
            let mut seg = SorSegment {
                c: [
                    f0,
                    m0,
                    (3.0 * q - 2.0 * m0 - m1) / h,
                    (m0 + m1 - 2.0 * q) / (h * h),
                ],
                y0: b.1,
                y1: c.1,
                rmax: 0.0,
            };
            // The largest f: at the ends or where f' = 0 between them.
            let mut fmax = f0.max(f1);
            let deriv = [3.0 * seg.c[3], 2.0 * seg.c[2], m0];
            for &u in luz_math::poly::roots_in(&deriv, 0.0, h).iter() {
                fmax = fmax.max(seg.f(b.1 + u));
            }
            seg.rmax = fmax.max(0.0).sqrt();
            out.push(seg);
        }
        Some(out)
    }

    /// Object-space bounds: the cylinder of the largest radius between the
    /// lowest and highest heights (empty for bad points).
    pub fn bounds(&self) -> Bounds3 {
        let Some(s) = self.segments() else {
            return Bounds3::EMPTY;
        };
        let r = s.iter().map(|s| s.rmax).fold(0.0, f64::max);
        Bounds3::new(
            Vec3::new(-r, s[0].y0, -r),
            Vec3::new(r, s[s.len() - 1].y1, r),
        )
    }
}

/// A lemon's least inner radius for discs of radii `b` (at height 0) and `a`
/// (at height 1), in units of the distance between them: the circle through
/// both rims whose centre lies on the axis. POV-Ray raises a smaller one to it.
pub fn lemon_least_inner_radius(a: f64, b: f64) -> f64 {
    (((a * a - b * b).powi(2) + 2.0 * (a * a + b * b) + 1.0).sqrt()) / 2.0
}

/// A lemon's circle in its frame (discs of radii `b` at height 0 and `a` at
/// height 1, lengths in units of the distance between them): its centre's
/// signed distance from the axis (not positive), its height and its radius
/// (`inner`, raised to [`lemon_least_inner_radius`]); the circle passes
/// through both rims, its centre across the axis from the chord between them.
pub fn lemon_circle(a: f64, b: f64, inner: f64) -> (f64, f64, f64) {
    let r = inner.max(lemon_least_inner_radius(a, b));
    let chord2 = (a - b) * (a - b) + 1.0;
    let f = ((4.0 * r * r - chord2) / chord2).max(0.0).sqrt();
    (((a + b - f) / 2.0).min(0.0), ((a - b) * f + 1.0) / 2.0, r)
}

/// The largest radius of a lemon in its frame (as [`lemon_circle`]).
pub fn lemon_widest(a: f64, b: f64, inner: f64) -> f64 {
    let (c, cy, r) = lemon_circle(a, b, inner);
    let m = if cy < 0.0 {
        b
    } else if cy > 1.0 {
        a
    } else {
        r + c
    };
    m.max(a).max(b)
}

/// The bounds of the cylinder of radius `radius` about the segment from `a`
/// to `b`.
pub fn cylinder_bounds(a: Vec3, b: Vec3, radius: f64) -> Bounds3 {
    let w = (b - a).normalize();
    let across = |x: f64| (1.0 - x * x).max(0.0).sqrt() * radius;
    let reach = Vec3::new(across(w.x), across(w.y), across(w.z));
    Bounds3::new(a.min(b) - reach, a.max(b) + reach)
}

/// An ovus's joining circle (bottom radius `b` at the origin, top radius `t`
/// at height `v`, joining radius `r`): its centre's distance from the axis
/// (across it) and its height, where it touches both spheres' circles from
/// outside; `None` where it cannot.
pub fn ovus_joint(b: f64, t: f64, v: f64, r: f64) -> Option<(f64, f64)> {
    if !(b > 0.0 && t >= 0.0 && v > 0.0 && r > b.max(t)) {
        return None;
    }
    let y = ((r - b).powi(2) - (r - t).powi(2) + v * v) / (2.0 * v);
    let h2 = (r - b).powi(2) - y * y;
    (h2 > 0.0 && h2.is_finite()).then(|| (h2.sqrt(), y))
}

/// POV-Ray's `height_field`: heights on a grid of `columns × rows` points over
/// the unit square of x and z (x along columns, z along rows), y the height /
/// 65536; two triangles a cell, the surface below `water_level` cut away.
#[derive(Clone, Debug)]
pub struct HeightFieldData {
    /// Grid points along x (the image's width), at least 2.
    pub columns: usize,
    /// Grid points along z (the image's height), at least 2.
    pub rows: usize,
    /// `columns * rows` heights, row by row from z = 0 (the image's bottom row).
    pub heights: Vec<u16>,
    /// `water_level`, a fraction of the full height (0).
    pub water_level: f64,
    /// `smooth`: normals interpolated from the grid points'.
    pub smooth: bool,
    /// The renderer's form of it, built once and shared by every world made
    /// of it (a scene's and `trace()`'s).
    pub prepared: Prepared,
}

/// The renderer's form of some scene data, built on first use
/// (`get_or_init`) and kept beside it. A copy of the data starts without one,
/// since the copy may then be changed.
#[derive(Default)]
pub struct Prepared(std::sync::OnceLock<Arc<dyn std::any::Any + Send + Sync>>);

impl Clone for Prepared {
    fn clone(&self) -> Self {
        Prepared::default()
    }
}

impl std::fmt::Debug for Prepared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "Prepared(built)"
        } else {
            "Prepared(empty)"
        })
    }
}

impl std::ops::Deref for Prepared {
    type Target = std::sync::OnceLock<Arc<dyn std::any::Any + Send + Sync>>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl HeightFieldData {
    /// The lowest and highest height.
    pub fn height_range(&self) -> (u16, u16) {
        let lo = self.heights.iter().copied().min().unwrap_or(0);
        let hi = self.heights.iter().copied().max().unwrap_or(0);
        (lo, hi)
    }

    /// Object-space bounds: the unit square from the water (or the lowest
    /// point) to the highest, with POV-Ray's margin of 0.001 in height units.
    pub fn bounds(&self) -> Bounds3 {
        let (lo, hi) = self.height_range();
        let bottom = f64::from(lo).max(65536.0 * self.water_level) - 0.001;
        let top = f64::from(hi) + 0.001;
        Bounds3::new(
            Vec3::new(0.0, bottom / 65536.0, 0.0),
            Vec3::new(1.0, top / 65536.0, 1.0),
        )
    }
}

/// The container of an isosurface (`contained_by`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Container {
    /// `box { min, max }` (corners ordered).
    Box {
        /// Low corner.
        min: Vec3,
        /// High corner.
        max: Vec3,
    },
    /// `sphere { centre, radius }`.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f64,
    },
}

impl Container {
    /// The container's bounds.
    pub fn bounds(&self) -> Bounds3 {
        match *self {
            Container::Box { min, max } => Bounds3::new(min, max),
            Container::Sphere { center, radius } => {
                Bounds3::new(center - Vec3::splat(radius), center + Vec3::splat(radius))
            }
        }
    }
}

/// POV-Ray's `isosurface`: the surface `f(x, y, z) = threshold` inside a
/// container, the inside where `f < threshold`.
#[derive(Clone, Debug)]
pub struct IsosurfaceData {
    /// The function of the object-space point.
    pub function: Arc<func::Program>,
    /// `contained_by` (a box from -1 to 1 by default).
    pub container: Container,
    /// `threshold` (0).
    pub threshold: f64,
    /// `accuracy` (0.001): the length the root search stops at.
    pub accuracy: f64,
    /// `max_gradient` (1.1): the bound on how fast `f` changes along a ray.
    pub max_gradient: f64,
    /// `max_trace` (1; 10 with `all_intersections`): the most surface
    /// crossings kept per ray.
    pub max_trace: u32,
    /// `evaluate P0, P1, P2`: the gradient bound adapted along each ray.
    pub evaluate: Option<[f64; 3]>,
    /// `open`: the container's surface is not part of the object.
    pub open: bool,
}

/// POV-Ray's `parametric`: the surface `(x(u, v), y(u, v), z(u, v))` over a
/// rectangle of `(u, v)`, the part of it inside a container. Not solid
/// (nothing is inside it), as in POV-Ray.
#[derive(Clone, Debug)]
pub struct ParametricData {
    /// The functions of `(u, v)` giving x, y and z (object space).
    pub functions: [Arc<func::Program>; 3],
    /// The `(u, v)` rectangle's low and high corners (ordered).
    pub uv_min: [f64; 2],
    /// See `uv_min`.
    pub uv_max: [f64; 2],
    /// `contained_by` (a box from -1 to 1 by default): only the surface inside it is seen.
    pub container: Container,
    /// `accuracy` (0.001): POV-Ray's subdivision limit; here the step of
    /// the normal's differences and the tolerance of the refined hits.
    pub accuracy: f64,
    /// `max_gradient` (1): POV-Ray's bound on the functions' slopes
    /// (accepted; the surface is found without it).
    pub max_gradient: f64,
}

/// An object: a shape with its transform, texture and flags.
#[derive(Clone, Debug)]
pub struct Object {
    /// The geometry.
    pub shape: Shape,
    /// world_from_object.
    pub transform: Transform,
    /// Texture; `None` inherits the parent's or the default.
    pub texture: Option<Arc<Texture>>,
    /// Interior; `None` inherits.
    pub interior: Option<Interior>,
    /// `interior_texture`: the texture seen from inside; `None` inherits.
    pub interior_texture: Option<Arc<Texture>>,
    /// `inverse`: inside and outside swapped.
    pub inverse: bool,
    /// `hollow`.
    pub hollow: bool,
    /// `no_shadow`.
    pub no_shadow: bool,
    /// `no_image`.
    pub no_image: bool,
    /// `no_reflection`.
    pub no_reflection: bool,
    /// `double_illuminate`: lights behind the surface light it too (the
    /// children of a CSG inherit it).
    pub double_illuminate: bool,
    /// `uv_mapping` on the object: the textures given to it from then on (and
    /// its mesh's own) are uv-mapped ([`crate::PatternPigment::uv_mapping`]);
    /// kept so that copies (`object { O texture { } }`) map theirs too.
    pub uv_mapping: bool,
    /// `photons { }`.
    pub photons: ObjectPhotons,
    /// The `light_group`s the object is in (its children inherit them): the
    /// lights of each light it.
    pub light_groups: Vec<u32>,
    /// `global_lights`: whether the global lights light the object (`None`:
    /// as its parent; a light group's default is `Some(false)`).
    pub global_lights: Option<bool>,
    /// `clipped_by { ... }`: only the parts inside all of these remain.
    pub clipped_by: Vec<Object>,
    /// `bounded_by { ... }` (a hint; `None` when absent).
    pub bounded_by: Option<Box<Object>>,
    /// `motion { ... }` blocks in the order given, each with the transformations
    /// written after it: world_from_object at time t is
    /// `after_k · motion_k(t) · … · after_1 · motion_1(t) · transform`.
    pub motions: Vec<(Arc<Motion>, Transform)>,
}

impl Object {
    /// An object with default attributes.
    pub fn new(shape: Shape) -> Object {
        Object {
            shape,
            transform: Transform::IDENTITY,
            texture: None,
            interior: None,
            interior_texture: None,
            inverse: false,
            hollow: false,
            no_shadow: false,
            no_image: false,
            no_reflection: false,
            double_illuminate: false,
            uv_mapping: false,
            photons: ObjectPhotons::default(),
            light_groups: Vec::new(),
            global_lights: None,
            clipped_by: Vec::new(),
            bounded_by: None,
            motions: Vec::new(),
        }
    }

    /// world_from_object over time: `transform`, then each motion and the
    /// transformations after it.
    pub fn timed_transform(&self) -> TimedTransform {
        self.motions
            .iter()
            .fold(TimedTransform::Fixed(self.transform), |tf, (m, after)| {
                tf.then_motion(m).then(after)
            })
    }

    /// world_from_object with every motion at its first key (where textures and
    /// clipping objects given after a `motion` are placed on the object).
    pub fn rest_transform(&self) -> Transform {
        self.motions.iter().fold(self.transform, |tf, (m, after)| {
            tf.then(&m.rest()).then(after)
        })
    }

    /// Apply a transformation after everything so far (after the last motion, if any).
    pub fn apply(&mut self, t: &Transform) {
        match self.motions.last_mut() {
            Some((_, after)) => *after = after.then(t),
            None => self.transform = self.transform.then(t),
        }
    }
}
