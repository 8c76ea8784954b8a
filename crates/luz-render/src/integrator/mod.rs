//! Integrators: what a camera ray brings back, one file per method behind one
//! trait, and the registry that `--method NAME` looks names up in.
//!
//! Adding a method is a file in this folder and one line in [`METHODS`]. The
//! driver ([`crate::render`]) owns the film, the samples, statistics and
//! progress; an integrator only answers [`Integrator::li`] for one camera ray,
//! after [`Integrator::prepare`] has run once between building the world and
//! rendering (where photon maps and radiosity solutions will be computed).

use std::sync::atomic::AtomicBool;

use luz_math::Ray;
use luz_scene::Scene;

use crate::color::Rgb;
use crate::sampling::SampleRng;
use crate::sobol::Dimension2;
use crate::world::World;

pub mod debug;
pub mod hierarchical;
pub mod hybrid;
pub(crate) mod media;
pub mod path;
pub mod photon;
pub mod pov_photons;
pub mod radiosity;
pub mod sppm;
pub(crate) mod volume;
pub mod whitted;

pub use whitted::TracerOptions;

/// How the driver samples the film for a method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// POV-Ray's way: one ray through each pixel centre, its adaptive
    /// antialiasing (`--antialias`), or `--spp` samples weighted by `--filter`.
    Classic,
    /// Progressive passes of `--spp` samples per pixel splatted through the
    /// reconstruction filter, with adaptive stopping (`--noise`), checkpoints
    /// and `--resume`.
    Progressive,
}

/// Settings every method may read (each reads the ones it needs).
#[derive(Clone, Copy, Debug)]
pub struct MethodOptions {
    /// The classic tracer's options.
    pub tracer: TracerOptions,
    /// Longest path (Mitsuba's convention: depth 1 sees emitters only, depth 8 is
    /// at most 7 bounces between the camera and a light).
    pub max_depth: u32,
    /// Russian roulette starts after this many bounces.
    pub rr_depth: u32,
    /// Clamp each sample's radiance to this luminance (`None`: no clamping).
    pub clamp: Option<f64>,
    /// The radiosity method's settings.
    pub radiosity: radiosity::RadiosityOptions,
    /// The photon method's settings.
    pub photon: photon::PhotonSettings,
}

impl Default for MethodOptions {
    fn default() -> Self {
        MethodOptions {
            tracer: TracerOptions::default(),
            max_depth: 8,
            rr_depth: 5,
            clamp: None,
            radiosity: radiosity::RadiosityOptions::default(),
            photon: photon::PhotonSettings::default(),
        }
    }
}

/// One rendering method.
pub trait Integrator: Send + Sync {
    /// Work done once between building the world and rendering. `cancel` asks
    /// it to stop early (then it returns an error).
    fn prepare(&mut self, _cancel: &AtomicBool) -> Result<(), String> {
        Ok(())
    }

    /// Radiance (W·m⁻²·sr⁻¹ per channel, or for the classic tracer POV-Ray's
    /// colour units) arriving along the camera ray `ray` (unit direction, world
    /// space). `info` carries the sample's random numbers and time in, and what
    /// the path did out; `stats` counts rays.
    fn li(&self, ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Rgb;

    /// Auxiliary values at the first surface the camera ray meets (for a
    /// denoiser): albedo, shading normal (world space) and distance. `None` on a
    /// miss.
    fn first_surface(&self, _ray: &Ray, _stats: &mut RayStats) -> Option<SurfaceAux> {
        None
    }

    /// The solved patch mesh, for methods that make one (radiosity).
    fn radiosity_solution(&self) -> Option<&radiosity::Solution> {
        None
    }

    /// A line about what `prepare` made (the driver prints it), if it made anything.
    fn prepare_summary(&self) -> Option<String> {
        None
    }

    /// What `prepare` made, as bytes to save (POV-Ray's radiosity cache), if anything.
    fn saved_state(&self) -> Option<Vec<u8>> {
        None
    }

    /// Start `prepare` from saved bytes (a radiosity cache file); `Err` says why
    /// they do not fit.
    fn load_state(&mut self, _bytes: &[u8]) -> Result<(), String> {
        Err("this method keeps no cache".into())
    }

    /// POV-Ray's photon map that `prepare` made, as bytes (`save_file`), if any.
    fn saved_photons(&self) -> Option<Vec<u8>> {
        None
    }

    /// Use a photon map read from a file (`load_file`) instead of shooting;
    /// `Err` says why the bytes do not fit.
    fn load_photons(&mut self, _bytes: &[u8]) -> Result<(), String> {
        Err("this method uses no POV-Ray photon map".into())
    }
}

/// What [`Integrator::first_surface`] reports.
#[derive(Clone, Copy, Debug, Default)]
pub struct SurfaceAux {
    /// Reflectance of the surface's lobes (dimensionless).
    pub albedo: Rgb,
    /// Unit shading normal, facing the ray, world space.
    pub normal: luz_math::Vec3,
    /// Distance along the ray (world units).
    pub depth: f64,
}

/// An entry of the registry.
pub struct Method {
    /// The name `--method` takes.
    pub name: &'static str,
    /// Other names accepted.
    pub aliases: &'static [&'static str],
    /// One line for `luz help` and error messages.
    pub summary: &'static str,
    /// How the driver samples the film.
    pub sampling: Sampling,
    /// Build the integrator for a prepared world.
    pub build: for<'a> fn(&'a World, &'a Scene, &MethodOptions) -> Box<dyn Integrator + 'a>,
}

/// Every method luz has, in the order `luz help` lists them.
pub const METHODS: &[Method] = &[
    Method {
        name: "whitted",
        aliases: &["classic", "raytrace"],
        summary: "the classic recursive ray tracer, with POV-Ray 3.7's shading",
        sampling: Sampling::Classic,
        build: whitted::build,
    },
    Method {
        name: "path",
        aliases: &["pt", "pathtrace"],
        summary: "Monte Carlo path tracing of the rendering equation (MIS, Russian roulette)",
        sampling: Sampling::Progressive,
        build: path::build,
    },
    Method {
        name: "radiosity",
        aliases: &["rad"],
        summary: "classic radiosity: patches, ray-cast form factors, Gauss-Seidel or Southwell, Gouraud display of B/π",
        sampling: Sampling::Classic,
        build: radiosity::build,
    },
    Method {
        name: "hybrid",
        aliases: &["radiosity+whitted", "two-pass"],
        summary: "the two-pass method: a radiosity solution for the diffuse terms, ray tracing for highlights, reflection and refraction",
        sampling: Sampling::Classic,
        build: hybrid::build,
    },
    Method {
        name: "photon",
        aliases: &["photons", "photon-map"],
        summary: "Jensen's photon mapping: caustic and global maps, direct light by rays, final gathering",
        sampling: Sampling::Progressive,
        build: photon::build,
    },
    Method {
        name: "sppm",
        aliases: &["progressive-photon"],
        summary: "stochastic progressive photon mapping: per-pixel radii that shrink over --passes P passes of --photons N (consistent)",
        sampling: Sampling::Classic,
        build: sppm::build,
    },
    Method {
        name: "normals",
        aliases: &["normal"],
        summary: "debug: the shading normal at the first hit, (n + 1) / 2",
        sampling: Sampling::Progressive,
        build: debug::build_normals,
    },
    Method {
        name: "albedo",
        aliases: &[],
        summary: "debug: the reflectance of the first surface's material, unlit",
        sampling: Sampling::Progressive,
        build: debug::build_albedo,
    },
    Method {
        name: "furnace",
        aliases: &[],
        summary: "debug: every material white and non-emitting under a uniform white sky (renders 1 where energy is conserved)",
        sampling: Sampling::Progressive,
        build: path::build_furnace,
    },
];

/// The method called `name` (or one of its aliases); an unknown name gives an
/// error that lists the methods there are.
pub fn find_method(name: &str) -> Result<&'static Method, String> {
    METHODS
        .iter()
        .find(|m| m.name == name || m.aliases.contains(&name))
        .ok_or_else(|| {
            let names: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
            format!("unknown method `{name}`: luz has {}", names.join(", "))
        })
}

/// Why a ray path stopped, for the ray-depth view and statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum StopReason {
    /// Nothing was hit: the background.
    #[default]
    Miss,
    /// A matte surface: no secondary rays.
    Matte,
    /// `max_trace_level` reached.
    DepthLimit,
    /// The ray's contribution fell below `adc_bailout`.
    Negligible,
}

/// Counters per thread, summed at the end.
#[derive(Clone, Copy, Debug, Default)]
pub struct RayStats {
    /// Camera rays.
    pub camera: u64,
    /// Reflected rays.
    pub reflected: u64,
    /// Refracted or continued rays.
    pub transmitted: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Paths stopped by each rule: miss, matte, depth limit, negligible.
    pub stops: [u64; 4],
    /// Acceleration-structure nodes visited (scene BVH and mesh accelerators).
    pub nodes: u64,
    /// Objects and triangles tested.
    pub primitives: u64,
    /// Camera samples whose ray tree grew past [`RAY_TREE_LIMIT`] rays and was cut there.
    pub trees_cut: u64,
    /// Camera samples whose radiance was not finite (NaN or infinite), dropped
    /// to black (as pbrt does) so that no output holds them.
    pub dropped: u64,
}

/// Most rays (of every kind but shadow rays) one camera sample's ray tree may
/// take in the classic method: `max_trace_level 256` with `adc_bailout 0` in a
/// scene of glass would otherwise branch for ever.
pub const RAY_TREE_LIMIT: u32 = 1 << 16;

/// Most shadow rays towards area-light points one camera sample's tree may
/// take; past it the tree's area lights count as points (many 256 × 256 area
/// lights would otherwise take hours for one pixel).
pub const AREA_RAY_LIMIT: u32 = 1 << 18;

impl RayStats {
    /// Add another thread's counts.
    pub fn add(&mut self, o: &RayStats) {
        self.camera += o.camera;
        self.reflected += o.reflected;
        self.transmitted += o.transmitted;
        self.shadow += o.shadow;
        for i in 0..4 {
            self.stops[i] += o.stops[i];
        }
        self.nodes += o.nodes;
        self.primitives += o.primitives;
        self.trees_cut += o.trees_cut;
        self.dropped += o.dropped;
    }
    /// All rays.
    pub fn total(&self) -> u64 {
        self.camera + self.reflected + self.transmitted + self.shadow
    }
}

/// Russian roulette on a path's throughput `beta`: it goes on with probability
/// `min(0.95, max(beta)·eta_scale)` and, if it does, `beta` grows by its
/// inverse. The throughput is taken without the radiance compression of
/// refraction (pbrt's `etaScale`), so paths inside glass are not culled for it.
/// False: the path ends.
#[inline]
pub(crate) fn roulette(beta: &mut crate::color::Rgb, eta_scale: f64, info: &mut PathInfo) -> bool {
    let q = (beta.max_channel() * eta_scale).min(0.95);
    if info.rng.next_f64() >= q {
        return false;
    }
    *beta = *beta / q;
    true
}

/// What one traced path reports besides its colour.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathInfo {
    /// Deepest trace level reached (1 for a primary ray that hit something).
    pub max_level: u32,
    /// How the primary ray's own recursion ended.
    pub stop: StopReason,
    /// Random numbers for this camera sample (area-light jitter).
    pub rng: SampleRng,
    /// Shadow rays traced towards area-light points (for `--view samples`).
    pub light_samples: u32,
    /// The moment this camera sample sees (motion blur): every ray of its tree has it.
    pub time: f64,
    /// Low-discrepancy points for the path's first dimensions: the pixel's
    /// sampler's 2D dimensions from [`SOBOL_PATH_START`] on, and this sample's
    /// index in it (`None`: `rng` only).
    pub sobol: Option<([Dimension2; SOBOL_PATH_DIMENSIONS as usize], u32)>,
    /// How many of `sobol`'s dimensions were handed out.
    pub dimension: u32,
    /// Rays this camera sample's tree has taken (see [`RAY_TREE_LIMIT`]).
    pub tree_rays: u32,
    /// The tree was cut at [`RAY_TREE_LIMIT`], or by a stop request.
    pub cut: bool,
    /// POV-Ray's radiosity: the bounce this ray's tree is at (0: a camera ray's).
    pub rad_depth: u32,
    /// A radiosity sample ray's tree (no highlights, area lights as points, no fog).
    pub rad_ray: bool,
    /// The surface being lit collects POV-Ray's photons: photon targets that
    /// refract a light's photons cast full shadows from it.
    pub photon_shadows: bool,
}

/// 2D dimensions of the pixel's sampler that a path draws from before it falls
/// back to independent random numbers (the first two bounces' light and BSDF
/// samples; later bounces gain little from stratification).
pub const SOBOL_PATH_DIMENSIONS: u32 = 4;
/// The first 2D dimension a path draws (0 is the film position, 2 the lens).
pub const SOBOL_PATH_START: u32 = 3;

impl PathInfo {
    /// A 2D point for the path: the pixel sampler's next dimension while there
    /// are any, then independent random numbers.
    #[inline]
    pub fn next_2d(&mut self) -> [f64; 2] {
        if let Some((dims, index)) = &self.sobol {
            if let Some(d) = dims.get(self.dimension as usize) {
                self.dimension += 1;
                return d.get(*index);
            }
        }
        [self.rng.next_f64(), self.rng.next_f64()]
    }
}
