//! Radiosity as the course notes teach it (Goral et al. 1984; Cohen & Wallace,
//! *Radiosity and Realistic Image Synthesis*, 1993): every surface is cut into
//! patches, the form factors between them are estimated, and the system
//!
//! `B_i = E_i + ρ_i Σ_j F_ij B_j`
//!
//! is solved by gathering (Gauss-Seidel) or by progressive shooting
//! (Southwell). The image shows the solution interpolated from the vertices
//! (Gouraud), as radiance `B/π`.
//!
//! Units: `B` and `E` are radiant exitance (W·m⁻²) per channel, `ρ` the
//! Lambertian albedo (dimensionless), `F_ij` the fraction of the energy leaving
//! patch `i` that arrives at patch `j` (dimensionless), areas in m².
//!
//! - **Patches.** Every leaf of the world is tessellated
//!   ([`crate::shapes::Geometry::tessellate`]) into triangles no larger than
//!   the patch size; a triangle is kept where the world's own intersection
//!   (CSG, clipping) finds that leaf's surface at its centre. Closed shapes get
//!   patches on their outer side, open ones (polygons, discs, open meshes) on
//!   both sides. A patch's albedo is the diffuse part of the path tracer's
//!   material at its centre, its emission `π · Le`.
//! - **Form factors by ray casting.** From each patch, `rays` rays leave from
//!   points uniform over it in cosine-distributed directions (Owen-scrambled
//!   Sobol points); the fraction that first meets patch `j` estimates `F_ij`
//!   (Malley's method: it is an unbiased estimate, reciprocity holding in
//!   expectation). Rays are traced against the patches themselves, through a
//!   triangle BVH.
//! - **Form factors by hemicube** (`--form-factors hemicube`): the hemisphere
//!   above each patch's centre through the cells of a hemicube ([`Hemicube`]),
//!   about `rays` cells a patch; each cell's delta form factor goes to the patch
//!   its centre sees. It estimates the point-to-patch factor at the centre, so
//!   it needs patches small against their distances (the classic hemicube
//!   error), and it aliases where a cell is large against a far patch.
//! - **Solvers.** Gauss-Seidel sweeps until the largest change of a sweep is
//!   below `tolerance` × the largest radiosity; Southwell shoots the patch with
//!   the most unshot power until the unshot power is below `tolerance` × the
//!   emitted power, then adds the ambient term (Cohen et al. 1988) for the
//!   energy still unshot. Southwell relaxes the same system (each patch's
//!   share of a shot is its own estimated `F_ji`), so the two solvers agree to
//!   their residuals. Each reports its residual per iteration.

use std::sync::atomic::AtomicBool;

use luz_math::{Ray, Vec3};
use luz_scene::Scene;
use rayon::prelude::*;

use crate::accel::bvh::TriangleBvh;
use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};
use crate::bsdf::Lobe;
use crate::color::Rgb;
use crate::integrator::{Integrator, MethodOptions, PathInfo, RayStats, SurfaceAux};
use crate::lights::{emission_sign, Light, Lights};
use crate::material::closure;
use crate::shapes::Geometry;
use crate::sobol::SobolSampler;
use crate::warp::{cosine_hemisphere, uniform_triangle, Frame};
use crate::world::{RayKind, World};

/// How the radiosity system is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// Gathering, sweep after sweep.
    GaussSeidel,
    /// Progressive refinement: shooting the most unshot power first.
    Southwell,
    /// Hierarchical radiosity: links between clusters of patches instead of
    /// every pair ([`super::hierarchical`]).
    Hierarchical,
}

impl Solver {
    /// The solver `--solver NAME` names.
    pub fn from_name(name: &str) -> Option<Solver> {
        match name {
            "gauss-seidel" | "gs" => Some(Solver::GaussSeidel),
            "southwell" | "shooting" | "progressive" => Some(Solver::Southwell),
            "hierarchical" | "hr" => Some(Solver::Hierarchical),
            _ => None,
        }
    }
}

/// How form factors are estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormFactors {
    /// Rays from points uniform over the patch, cosine-distributed (Malley).
    RayCast,
    /// A hemicube at the patch's centre (Cohen & Greenberg 1985).
    Hemicube,
}

impl FormFactors {
    /// The method `--form-factors NAME` names.
    pub fn from_name(name: &str) -> Option<FormFactors> {
        match name {
            "raycast" | "ray-cast" | "rays" => Some(FormFactors::RayCast),
            "hemicube" => Some(FormFactors::Hemicube),
            _ => None,
        }
    }
}

/// Settings of the radiosity method.
#[derive(Clone, Copy, Debug)]
pub struct RadiosityOptions {
    /// Longest patch edge (world units); 0: a fiftieth of the scene's diagonal.
    pub patch_size: f64,
    /// Form-factor rays per patch (for the hemicube: about its number of cells).
    pub rays: u32,
    /// Ray casting or the hemicube.
    pub form_factors: FormFactors,
    /// The solver.
    pub solver: Solver,
    /// Relative residual at which the solver stops.
    pub tolerance: f64,
    /// Show the patches in false colour (`--view patches`) instead of `B/π`.
    pub show_patches: bool,
    /// `--view progressive --steps N`: keep the solution after N Southwell
    /// steps (0: none).
    pub steps: u32,
    /// `--link-error E`: hierarchical radiosity's refinement threshold, a
    /// fraction of the scene's mean radiosity.
    pub link_error: f64,
    /// `--refine N`: rounds of adaptive subdivision of the patches where the
    /// solution changes fast (0: none).
    pub refine: u32,
    /// `--refine-contrast C`: a patch is cut in four where its radiosity and a
    /// corner's differ by more than C of the larger.
    pub refine_contrast: f64,
}

impl Default for RadiosityOptions {
    fn default() -> Self {
        RadiosityOptions {
            patch_size: 0.0,
            rays: 1024,
            form_factors: FormFactors::RayCast,
            solver: Solver::GaussSeidel,
            tolerance: 1e-3,
            show_patches: false,
            steps: 0,
            link_error: 0.005,
            refine: 0,
            refine_contrast: 0.2,
        }
    }
}

/// One patch: a triangle of the patch mesh seen from one side.
#[derive(Clone, Debug)]
pub struct Patch {
    /// Its corners, indices into [`Solution::positions`] (counter-clockwise
    /// seen from the side the patch faces).
    pub corners: [u32; 3],
    /// The triangle of the geometry it lies on (two patches share one when a
    /// surface is seen from both sides).
    pub triangle: u32,
    /// Area, m².
    pub area: f64,
    /// Unit normal of the side it faces.
    pub normal: Vec3,
    /// Lambertian albedo.
    pub albedo: Rgb,
    /// Emitted exitance, W·m⁻², with the direct light of POV-Ray's light
    /// sources that the patch reflects (the solution's first shot).
    pub emission: Rgb,
    /// Its own emitted exitance, W·m⁻² (without POV-Ray's lights).
    pub own_emission: Rgb,
    /// The world leaf it belongs to.
    pub leaf: u32,
}

/// A solved radiosity system.
pub struct Solution {
    /// Vertex positions (welded per leaf and side).
    pub positions: Vec<Vec3>,
    /// The patches.
    pub patches: Vec<Patch>,
    /// Radiosity of each patch, W·m⁻².
    pub radiosity: Vec<Rgb>,
    /// Radiosity at each vertex: the area-weighted mean of its patches'.
    pub vertex_radiosity: Vec<Rgb>,
    /// Form factors, row by row: `(j, F_ij)` for the patches `i`'s rays met.
    pub form_factors: Vec<Vec<(u32, f32)>>,
    /// The solver's residual after each iteration (sweep or shot).
    pub residuals: Vec<f64>,
    /// The largest luminance of a patch's radiosity (for the patches view).
    pub brightest: f64,
    /// The patch size the surfaces were cut at (world units).
    pub patch_size: f64,
    /// `--view progressive`: after how many Southwell shots, and the vertex
    /// radiosities then (the ambient term included).
    pub steps: Vec<(usize, Vec<Rgb>)>,
    /// Hierarchical radiosity's links (0 for the other solvers).
    pub links: usize,
    /// The nodes of hierarchical radiosity's cluster tree.
    pub hierarchy_nodes: usize,
    /// Per geometric triangle: its front patch and its back patch, if any.
    sides: Vec<[Option<u32>; 2]>,
    /// The vertex at the middle of each edge that adaptive refinement cut,
    /// keyed by the edge's ends (lower index first): where a neighbour was not
    /// cut, a T-vertex.
    midpoints: std::collections::HashMap<(u32, u32), u32>,
    /// The geometric triangles (for rays).
    mesh: TriangleMesh,
    bvh: TriangleBvh,
}

/// The radiosity method.
pub struct RadiosityMethod<'a> {
    world: &'a World,
    scene: &'a Scene,
    options: RadiosityOptions,
    solution: Option<Solution>,
}

/// The registry's constructor for `radiosity`.
pub fn build<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(RadiosityMethod {
        world,
        scene,
        options: options.radiosity,
        solution: None,
    })
}

/// How far off patch `p` rays leave it near the point `at`: more than f32
/// rounding there, so that no ray meets its own triangle (from behind, as the
/// patch on its other side).
pub(crate) fn lift(p: &Patch, at: Vec3) -> f64 {
    1e-4 * p.area.sqrt() + 1e-6 * at.abs().max_component()
}

/// Whether a leaf's surface is closed (seen from outside only).
fn closed(g: &Geometry) -> bool {
    match g {
        Geometry::Sphere { .. } | Geometry::Box { .. } | Geometry::Torus { .. } => true,
        Geometry::Cone { open, .. } => !open,
        Geometry::Mesh(m) => m.inside_vector.is_some(),
        _ => false,
    }
}

/// Cut `world` into patches no larger than `size`.
/// Most patches a solution may have (form factors and memory grow with them).
const MAX_PATCHES: usize = 2_000_000;

/// The error of a stop while `doing`.
pub(crate) fn stopped(doing: &str) -> String {
    format!("{} while {doing}", luz_scene::interrupt::what_stopped())
}

/// The error of a mesh past [`MAX_PATCHES`] at patch size `size`.
fn too_many(size: f64) -> String {
    format!(
        "radiosity: more than {MAX_PATCHES} patches at a patch size of {size:.4}: give a larger --patch-size"
    )
}

/// The patch mesh: positions, patches and each geometric triangle's sides.
type PatchMesh = (Vec<Vec3>, Vec<Patch>, Vec<[Option<u32>; 2]>);

fn mesh_world(world: &World, size: f64, cancel: &AtomicBool) -> Result<PatchMesh, String> {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut patches = Vec::new();
    let mut sides = Vec::new();
    let diag = world_diagonal(world);
    let probe = 1e-6 * diag.max(1e-9);
    for (li, leaf) in world.leaves.iter().enumerate() {
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(stopped("cutting the scene into patches"));
        }
        if patches.len() > MAX_PATCHES {
            return Err(too_many(size));
        }
        let tf = match &leaf.transform {
            None => luz_math::Transform::IDENTITY,
            Some(t) => *t.at(0.0),
        };
        // Object-space size: the transform's largest stretch.
        let stretch = [Vec3::X, Vec3::Y, Vec3::Z]
            .iter()
            .map(|a| tf.vector(*a).length())
            .fold(0.0f64, f64::max)
            .max(1e-12);
        let tris = leaf.geometry.tessellate(size / stretch);
        let two_sided = !closed(&leaf.geometry);
        let curved = !matches!(
            leaf.geometry,
            Geometry::Polygon(_) | Geometry::Box { .. } | Geometry::Disc { .. } | Geometry::Mesh(_)
        );
        // Vertices welded per leaf and side, by position.
        let mut weld: [std::collections::HashMap<[i64; 4], u32>; 2] = Default::default();
        let quantum = 1e-9 * diag.max(1e-9);
        for (k, t) in tris.into_iter().enumerate() {
            if k % 4096 == 4095 {
                if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                    return Err(stopped("cutting the scene into patches"));
                }
                if patches.len() > MAX_PATCHES {
                    return Err(too_many(size));
                }
            }
            let w = t.map(|v| tf.point(v));
            let cross = (w[1] - w[0]).cross(w[2] - w[0]);
            let area = 0.5 * cross.length();
            if area <= 1e-18 * diag * diag || !area.is_finite() {
                continue;
            }
            // The outward (cross-product) normal, flipped for `inverse`.
            let mut n = cross.normalize();
            if leaf.inverse {
                n = -n;
            }
            let c = (w[0] + w[1] + w[2]) / 3.0;
            // A chord of a curved surface lies inside it: look for the surface
            // from as far out as the triangle is wide.
            let reach = if curved {
                probe + (w[1] - w[0]).length().max((w[2] - w[0]).length())
            } else {
                probe
            };
            let mut pair = [None, None];
            for (side, sign) in [(0usize, 1.0f64), (1, -1.0)] {
                if side == 1 && !two_sided {
                    break;
                }
                let ns = n * sign;
                // The world's own surface at the centre, as seen from this side.
                let ray = Ray::new(c + ns * reach, -ns);
                let Some(hit) = world.intersect(&ray, 0.0, 2.0 * reach, RayKind::Camera) else {
                    continue;
                };
                if hit.leaf as usize != li {
                    continue;
                }
                let p = ray.at(hit.t);
                let n_out = world.normal(&hit, p);
                let front =
                    world.face_normal(&hit).unwrap_or(n_out) * emission_sign(world, hit.leaf);
                let c_at = closure(world, &hit, p, n_out, ns, front.dot(ns) > 0.0);
                let mut albedo = Rgb::BLACK;
                for l in c_at.bsdf.lobes() {
                    if let Lobe::Diffuse { albedo: a } = l {
                        albedo += *a;
                    }
                }
                // Faces of a box or a cone's caps meet at creases: their vertices
                // are not shared, so that one face's light does not bleed into
                // the next by the interpolation.
                let group = match leaf.geometry {
                    Geometry::Box { .. } | Geometry::Cone { .. } => i64::from(hit.shape_hit.index),
                    _ => 0,
                };
                let mut corners = [0u32; 3];
                let order: [usize; 3] = if side == 0 { [0, 1, 2] } else { [0, 2, 1] };
                for (k, &o) in order.iter().enumerate() {
                    let v = w[o];
                    let key = [
                        (v.x / quantum).round() as i64,
                        (v.y / quantum).round() as i64,
                        (v.z / quantum).round() as i64,
                        group,
                    ];
                    let next = positions.len() as u32;
                    let idx = *weld[side].entry(key).or_insert(next);
                    if idx == next {
                        positions.push(v);
                    }
                    corners[k] = idx;
                }
                pair[side] = Some(patches.len() as u32);
                patches.push(Patch {
                    corners,
                    triangle: sides.len() as u32,
                    area,
                    normal: ns,
                    albedo: Rgb::new(
                        albedo.r.clamp(0.0, 1.0),
                        albedo.g.clamp(0.0, 1.0),
                        albedo.b.clamp(0.0, 1.0),
                    ),
                    emission: c_at.emission * std::f64::consts::PI,
                    own_emission: c_at.emission * std::f64::consts::PI,
                    leaf: li as u32,
                });
            }
            if pair[0].is_some() || pair[1].is_some() {
                sides.push(pair);
            }
        }
    }
    Ok((positions, patches, sides))
}

/// Patches about as many as [`DEFAULT_PATCHES`] over the world's surfaces
/// (areas scaled by their transforms' largest stretch; a fiftieth of the
/// scene's diagonal when they have none).
fn default_patch_size(world: &World) -> f64 {
    let mut area = 0.0;
    for leaf in &world.leaves {
        let stretch = match &leaf.transform {
            None => 1.0,
            Some(t) => {
                let tf = t.at(0.0);
                [Vec3::X, Vec3::Y, Vec3::Z]
                    .iter()
                    .map(|a| tf.vector(*a).length())
                    .fold(0.0f64, f64::max)
            }
        };
        area += leaf.geometry.area().unwrap_or(0.0) * stretch * stretch;
    }
    // Cutting by halves until every edge (diagonals too) is at most the size
    // makes triangles of about size²/8, and open surfaces have two sides: about
    // size²/16 of area a patch.
    let by_count = (16.0 * area / DEFAULT_PATCHES as f64).sqrt();
    if by_count.is_finite() && by_count > 0.0 {
        by_count
    } else {
        world_diagonal(world) / 50.0
    }
}

/// Patches the default patch size aims at.
const DEFAULT_PATCHES: usize = 20_000;

/// The diagonal of the world's bounded objects (1 when there are none).
fn world_diagonal(world: &World) -> f64 {
    let mut b = luz_math::Bounds3::EMPTY;
    for bb in &world.bounds {
        b = b.union(bb);
    }
    let d = (b.max - b.min).length();
    if d.is_finite() && d > 0.0 {
        d
    } else {
        1.0
    }
}

pub(crate) fn tri_ray(o: Vec3, d: Vec3) -> TriRay {
    TriRay {
        origin: [o.x as f32, o.y as f32, o.z as f32],
        direction: [d.x as f32, d.y as f32, d.z as f32],
        t_min: 0.0,
        t_max: f32::INFINITY,
    }
}

impl Solution {
    /// A solution yet to be solved: the patches, their geometric triangles and
    /// the BVH over them.
    fn new(
        positions: Vec<Vec3>,
        patches: Vec<Patch>,
        sides: Vec<[Option<u32>; 2]>,
        patch_size: f64,
        midpoints: std::collections::HashMap<(u32, u32), u32>,
    ) -> Solution {
        let mut mesh = TriangleMesh::default();
        for pair in &sides {
            let p = &patches[pair[0].or(pair[1]).expect("one side") as usize];
            let base = mesh.positions.len() as u32;
            for &k in &p.corners {
                let v = positions[k as usize];
                mesh.positions.push([v.x as f32, v.y as f32, v.z as f32]);
            }
            mesh.indices.push([base, base + 1, base + 2]);
        }
        let bvh = TriangleBvh::build(&mesh);
        Solution {
            positions,
            patches,
            radiosity: Vec::new(),
            vertex_radiosity: Vec::new(),
            form_factors: Vec::new(),
            residuals: Vec::new(),
            brightest: 0.0,
            patch_size,
            steps: Vec::new(),
            links: 0,
            hierarchy_nodes: 0,
            sides,
            midpoints,
            mesh,
            bvh,
        }
    }

    /// Adaptive refinement: the patch mesh with every geometric triangle cut
    /// in four where one of its patches' radiosity `b` and the radiosity at one
    /// of its corners differ by more than `contrast` of the larger (a shadow's
    /// edge, a bright spot), down to an eighth of `size`. Both sides of a
    /// triangle are cut together; edges' midpoints are shared by the cut
    /// neighbours on either side. `None` where nothing is to be cut; else
    /// the positions, patches, sides and midpoints of the new mesh.
    #[allow(clippy::type_complexity)]
    fn refined(
        &self,
        b: &[Rgb],
        contrast: f64,
        size: f64,
    ) -> Option<(
        Vec<Vec3>,
        Vec<Patch>,
        Vec<[Option<u32>; 2]>,
        std::collections::HashMap<(u32, u32), u32>,
    )> {
        let vb = vertex_radiosity_of(self, b);
        let total: f64 = self.patches.iter().map(|p| p.area).sum();
        let mean: f64 = self
            .patches
            .iter()
            .zip(b)
            .map(|(p, c)| c.luminance().max(0.0) * p.area)
            .sum::<f64>()
            / total.max(1e-300);
        let smallest = (size / 8.0) * (size / 8.0) / 8.0;
        let cut: Vec<bool> = self
            .sides
            .iter()
            .map(|pair| {
                pair.iter().flatten().any(|&i| {
                    let p = &self.patches[i as usize];
                    let bi = b[i as usize].luminance().max(0.0);
                    p.area > smallest
                        && p.corners.iter().any(|&k| {
                            let bv = vb[k as usize].luminance().max(0.0);
                            (bv - bi).abs() > contrast * bv.max(bi).max(0.05 * mean)
                        })
                })
            })
            .collect();
        let cuts = cut.iter().filter(|&&c| c).count();
        if cuts == 0 || self.patches.len() + 6 * cuts > MAX_PATCHES {
            return None;
        }
        let mut midpoints = self.midpoints.clone();
        let mut positions = self.positions.clone();
        let mut patches = Vec::with_capacity(self.patches.len() * 2);
        let mut sides = Vec::with_capacity(self.sides.len() * 2);
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            let key = (a.min(b), a.max(b));
            *midpoints.entry(key).or_insert_with(|| {
                positions.push((positions[a as usize] + positions[b as usize]) * 0.5);
                (positions.len() - 1) as u32
            })
        };
        for (g, pair) in self.sides.iter().enumerate() {
            if !cut[g] {
                let mut new_pair = [None, None];
                for (side, p) in pair.iter().enumerate() {
                    if let Some(i) = p {
                        let mut q = self.patches[*i as usize].clone();
                        q.triangle = sides.len() as u32;
                        new_pair[side] = Some(patches.len() as u32);
                        patches.push(q);
                    }
                }
                sides.push(new_pair);
                continue;
            }
            // Each side's four children; the back side lists its corners 1 and
            // 2 the other way round, so its children 1 and 2 are the front's 2
            // and 1.
            let mut children: [[Option<Patch>; 2]; 4] = Default::default();
            for (side, p) in pair.iter().enumerate() {
                let Some(i) = p else { continue };
                let parent = &self.patches[*i as usize];
                let [c0, c1, c2] = parent.corners;
                let (m01, m12, m20) = (
                    mid(c0, c1, &mut positions),
                    mid(c1, c2, &mut positions),
                    mid(c2, c0, &mut positions),
                );
                // The back side's centre child starts where the front's does,
                // so that it stays the front's with corners 1 and 2 swapped.
                let centre = if side == 0 {
                    [m01, m12, m20]
                } else {
                    [m20, m01, m12]
                };
                let quads = [[c0, m01, m20], [m01, c1, m12], [m20, m12, c2], centre];
                let order = if side == 0 {
                    [0, 1, 2, 3]
                } else {
                    [0, 2, 1, 3]
                };
                for (k, corners) in quads.into_iter().enumerate() {
                    let mut q = parent.clone();
                    q.corners = corners;
                    q.area = parent.area / 4.0;
                    q.emission = parent.own_emission;
                    children[order[k]][side] = Some(q);
                }
            }
            for child in children {
                let mut new_pair = [None, None];
                for (side, q) in child.into_iter().enumerate() {
                    if let Some(mut q) = q {
                        q.triangle = sides.len() as u32;
                        new_pair[side] = Some(patches.len() as u32);
                        patches.push(q);
                    }
                }
                sides.push(new_pair);
            }
        }
        // What stays reflects POV-Ray's lights anew too.
        for p in &mut patches {
            p.emission = p.own_emission;
        }
        Some((positions, patches, sides, midpoints))
    }

    /// Whether anything of the patch mesh lies on `ray` (within its interval).
    pub(crate) fn occluded(&self, ray: &TriRay, stats: &mut TraversalStats) -> bool {
        self.bvh.occluded(&self.mesh, ray, stats)
    }

    /// The patch a ray from outside meets first, with the barycentrics of its
    /// corners 1 and 2 and the distance.
    fn first_patch(&self, ray: &TriRay) -> Option<(u32, f64, f64, f64)> {
        let mut st = TraversalStats::default();
        let h = self.bvh.intersect(&self.mesh, ray, &mut st)?;
        let pair = self.sides[h.triangle as usize];
        let d = Vec3::new(
            f64::from(ray.direction[0]),
            f64::from(ray.direction[1]),
            f64::from(ray.direction[2]),
        );
        // The patch that faces the ray: its normal points back along it.
        let faces = |i: u32| self.patches[i as usize].normal.dot(d) < 0.0;
        let (p, swapped) = match pair {
            [Some(f), _] if faces(f) => (f, false),
            // The back patch lists corners 1 and 2 the other way round from the
            // front one, whose order the triangle has.
            [front, Some(b)] if faces(b) => (b, front.is_some()),
            _ => return None,
        };
        let (u, v) = (f64::from(h.u), f64::from(h.v));
        let (u, v) = if swapped { (v, u) } else { (u, v) };
        Some((p, u, v, f64::from(h.t)))
    }

    /// The solution as an ASCII PLY mesh: vertices `x y z red green blue` (the
    /// colours the linear radiosity at the vertex, W·m⁻²), faces as vertex
    /// index lists counter-clockwise seen from the side the patch faces.
    pub fn to_ply(&self) -> Vec<u8> {
        self.ply(false)
    }

    /// The same mesh as a binary little-endian PLY: 4-byte floats and ints, a
    /// one-byte count before each face's indices.
    pub fn to_binary_ply(&self) -> Vec<u8> {
        self.ply(true)
    }

    fn ply(&self, binary: bool) -> Vec<u8> {
        use std::fmt::Write as _;
        let mut out = String::new();
        let _ = write!(
            out,
            "ply\nformat {} 1.0\ncomment luz radiosity solution: colours are radiant exitance (W/m^2), linear\n\
             element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
             property float red\nproperty float green\nproperty float blue\n\
             element face {}\nproperty list uchar int vertex_indices\nend_header\n",
            if binary { "binary_little_endian" } else { "ascii" },
            self.positions.len(),
            self.patches.len()
        );
        if binary {
            let mut bytes = out.into_bytes();
            for (p, b) in self.positions.iter().zip(&self.vertex_radiosity) {
                for x in [p.x, p.y, p.z, b.r, b.g, b.b] {
                    bytes.extend_from_slice(&(x as f32).to_le_bytes());
                }
            }
            for p in &self.patches {
                bytes.push(3);
                for k in p.corners {
                    bytes.extend_from_slice(&(k as i32).to_le_bytes());
                }
            }
            return bytes;
        }
        for (p, b) in self.positions.iter().zip(&self.vertex_radiosity) {
            let _ = writeln!(
                out,
                "{} {} {} {} {} {}",
                p.x as f32, p.y as f32, p.z as f32, b.r as f32, b.g as f32, b.b as f32
            );
        }
        for p in &self.patches {
            let _ = writeln!(out, "3 {} {} {}", p.corners[0], p.corners[1], p.corners[2]);
        }
        out.into_bytes()
    }

    /// How far the estimated form factors are from reciprocity, object by
    /// object: with `G_ab = Σ_{i∈a, j∈b} F_ij A_i` (the energy exchange between
    /// objects `a` and `b`), `Σ |G_ab − G_ba| / Σ (G_ab + G_ba)`. One pair of
    /// patches gets too few rays to say; whole objects converge as rays grow.
    pub fn reciprocity_error(&self) -> f64 {
        let mut g: std::collections::BTreeMap<(u32, u32), f64> = Default::default();
        for (i, row) in self.form_factors.iter().enumerate() {
            let a = self.patches[i].leaf;
            for &(j, f) in row {
                let b = self.patches[j as usize].leaf;
                *g.entry((a, b)).or_insert(0.0) += f64::from(f) * self.patches[i].area;
            }
        }
        let (mut diff, mut sum) = (0.0, 0.0);
        for (&(a, b), &x) in &g {
            let y = g.get(&(b, a)).copied().unwrap_or(0.0);
            diff += (x - y).abs();
            sum += x + y;
        }
        if sum > 0.0 {
            diff / sum
        } else {
            0.0
        }
    }

    /// The diffuse radiance `B/π` (W·m⁻²·sr⁻¹) of the solution where a ray
    /// tracer's hit `p` with unit normal `n` (facing the viewer) lies: the patch
    /// found by a short probe back along `-n` from just off the surface (the
    /// patches are chords of curved surfaces, so they lie a little below it),
    /// interpolated from its vertices. `None` where no patch of that side is near.
    pub fn diffuse_radiance(&self, p: Vec3, n: Vec3) -> Option<Rgb> {
        let size = self.patch_size.max(1e-9);
        for lift in [1e-4 * size, 1e-2 * size, 0.25 * size] {
            let mut ray = tri_ray(p + n * lift, -n);
            ray.t_max = (2.0 * lift + 0.5 * size) as f32;
            if let Some((j, u, v, _)) = self.first_patch(&ray) {
                if self.patches[j as usize].normal.dot(n) > 0.5 {
                    return Some(self.radiosity_at(j, u, v) * std::f64::consts::FRAC_1_PI);
                }
            }
        }
        None
    }

    /// Pictures of the solution as it was after each kept Southwell step
    /// (`--view progressive`): `B/π` interpolated from that step's vertex
    /// radiosities, 2 × 2 camera rays a pixel (box filter), rows top first.
    pub fn step_pictures(&self, scene: &Scene, w: u32, h: u32) -> Vec<(usize, Vec<[f32; 3]>)> {
        self.steps
            .iter()
            .map(|(k, vb)| {
                let pixels = self.picture(scene, w, h, |p, u, v| {
                    let c = self.patches[p as usize].corners;
                    let b = |i: usize| vb[c[i] as usize];
                    (b(0) * (1.0 - u - v) + b(1) * u + b(2) * v) * std::f64::consts::FRAC_1_PI
                });
                (*k, pixels)
            })
            .collect()
    }

    /// `--view form-factors`: the patch seen through the centre of pixel
    /// `(x, y)` in white, every patch it sends energy to coloured by its form
    /// factor `F_ij` (a heat scale over log10 F from −6 to the row's largest),
    /// the others dark grey; and a line about the row.
    pub fn form_factor_picture(
        &self,
        scene: &Scene,
        w: u32,
        h: u32,
        (x, y): (u32, u32),
    ) -> Result<(Vec<[f32; 3]>, String), String> {
        let (o, d) =
            crate::render::camera_direction(scene, w, h, f64::from(x) + 0.5, f64::from(y) + 0.5);
        if self.links > 0 {
            return Err("--view form-factors shows a patch's row of form factors: give --solver gauss-seidel or southwell (hierarchical radiosity links clusters instead)".into());
        }
        let Some((i, _, _, _)) = self.first_patch(&tri_ray(o, d.normalize())) else {
            return Err(format!("--pixel {x},{y}: no patch is seen there"));
        };
        let row = &self.form_factors[i as usize];
        let most = row.iter().map(|e| f64::from(e.1)).fold(1e-6, f64::max);
        let sum: f64 = row.iter().map(|e| f64::from(e.1)).sum();
        let p = &self.patches[i as usize];
        let note = format!(
            "patch {i} (area {:.4}, normal <{:.3}, {:.3}, {:.3}>): {} form factors summing to {sum:.4} (the rest of its hemisphere sees nothing), largest {most:.4}",
            p.area,
            p.normal.x,
            p.normal.y,
            p.normal.z,
            row.len()
        );
        let pixels = self.picture(scene, w, h, |j, _, _| {
            if j == i {
                return Rgb::new(1.0, 1.0, 1.0);
            }
            match row.binary_search_by_key(&j, |e| e.0) {
                Ok(k) => {
                    let f = f64::from(row[k].1).max(1e-6);
                    let t = ((f.log10() + 6.0) / (most.log10() + 6.0)).clamp(0.0, 1.0);
                    heat(t)
                }
                Err(_) => Rgb::new(0.05, 0.05, 0.05),
            }
        });
        Ok((pixels, note))
    }

    /// A picture of the patches: `colour(patch, u, v)` where a camera ray meets
    /// one, black elsewhere; 2 × 2 rays a pixel.
    fn picture(
        &self,
        scene: &Scene,
        w: u32,
        h: u32,
        colour: impl Fn(u32, f64, f64) -> Rgb + Sync,
    ) -> Vec<[f32; 3]> {
        (0..h)
            .into_par_iter()
            .flat_map_iter(|y| {
                let colour = &colour;
                (0..w).map(move |x| {
                    let mut sum = Rgb::BLACK;
                    for (dx, dy) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
                        let (o, d) = crate::render::camera_direction(
                            scene,
                            w,
                            h,
                            f64::from(x) + dx,
                            f64::from(y) + dy,
                        );
                        if let Some((p, u, v, _)) = self.first_patch(&tri_ray(o, d.normalize())) {
                            sum += colour(p, u, v);
                        }
                    }
                    let c = sum * 0.25;
                    [c.r as f32, c.g as f32, c.b as f32]
                })
            })
            .collect()
    }

    /// The radiosity interpolated over patch `p` at barycentrics `(u, v)`.
    fn radiosity_at(&self, p: u32, u: f64, v: f64) -> Rgb {
        let c = self.patches[p as usize].corners;
        let b = |k: usize| self.vertex_radiosity[c[k] as usize];
        b(0) * (1.0 - u - v) + b(1) * u + b(2) * v
    }
}

/// Solve the radiosity system of a world (what `--method radiosity` and
/// `--method hybrid` prepare).
pub fn solve(
    world: &World,
    scene: &Scene,
    options: RadiosityOptions,
    cancel: &AtomicBool,
) -> Result<Solution, String> {
    RadiosityMethod {
        world,
        scene,
        options,
        solution: None,
    }
    .solve(cancel)
}

impl RadiosityMethod<'_> {
    fn solve(&self, cancel: &AtomicBool) -> Result<Solution, String> {
        let size = if self.options.patch_size > 0.0 {
            self.options.patch_size
        } else {
            default_patch_size(self.world)
        };
        let (mut positions, mut patches, mut sides) = mesh_world(self.world, size, cancel)?;
        if patches.is_empty() {
            return Err("radiosity: the scene has no surface to cut into patches".into());
        }
        let mut midpoints = std::collections::HashMap::new();
        let mut round = 0;
        loop {
            self.add_direct_light(&positions, &mut patches, cancel)?;
            let mut s = Solution::new(positions, patches, sides, size, midpoints);
            let (b, residuals) = self.solve_system(&mut s, cancel)?;
            if round < self.options.refine {
                if let Some((p, q, sd, m)) = s.refined(&b, self.options.refine_contrast, size) {
                    round += 1;
                    (positions, patches, sides, midpoints) = (p, q, sd, m);
                    continue;
                }
            }
            return self.finish(s, b, residuals, cancel);
        }
    }

    /// Form factors and the solver's solution of `s`: patch radiosities and
    /// the residual of each iteration.
    fn solve_system(
        &self,
        s: &mut Solution,
        cancel: &AtomicBool,
    ) -> Result<(Vec<Rgb>, Vec<f64>), String> {
        // The patches that emit themselves (not those POV-Ray's lights light).
        let emitting: Vec<bool> = s
            .patches
            .iter()
            .map(|p| p.own_emission.luminance() > 0.0)
            .collect();
        Ok(if self.options.solver == Solver::Hierarchical {
            if self.options.steps > 0 {
                return Err("--view progressive shows Southwell's shots: give --solver southwell or gauss-seidel, not hierarchical".into());
            }
            let out = super::hierarchical::solve(
                s,
                self.options.link_error,
                self.options.tolerance,
                cancel,
            )?;
            s.links = out.links;
            s.hierarchy_nodes = out.nodes;
            (out.radiosity, out.residuals)
        } else {
            s.form_factors = self.form_factors(s, &emitting, cancel)?;
            match self.options.solver {
                Solver::GaussSeidel if self.options.steps == 0 => {
                    gauss_seidel(s, self.options.tolerance, cancel)
                }
                _ => southwell(s, self.options.tolerance, cancel, &[]).0,
            }
        })
    }

    /// The solution's last steps: the progressive view's pictures, the vertex
    /// radiosities.
    fn finish(
        &self,
        mut s: Solution,
        b: Vec<Rgb>,
        residuals: Vec<f64>,
        cancel: &AtomicBool,
    ) -> Result<Solution, String> {
        if self.options.steps > 0 {
            // Shots spaced geometrically up to the last (the first shots change
            // the picture most), then the same shooting again, kept at each.
            let total = residuals.len().max(1);
            let n = self.options.steps;
            let mut at: Vec<usize> = (1..=n)
                .map(|i| (total as f64).powf(f64::from(i) / f64::from(n)).ceil() as usize)
                .collect();
            at.dedup();
            let (_, kept) = southwell(&s, self.options.tolerance, cancel, &at);
            let steps = kept
                .into_iter()
                .map(|(k, b)| (k, vertex_radiosity_of(&s, &b)))
                .collect();
            s.steps = steps;
        }
        s.brightest = b.iter().map(|r| r.luminance()).fold(0.0, f64::max);
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(stopped("solving the radiosity system"));
        }
        s.radiosity = b;
        s.residuals = residuals;
        s.vertex_radiosity = vertex_radiosity(&s);
        Ok(s)
    }

    /// POV-Ray's light sources (point, spot, parallel and area lights) are not
    /// patches: the light they bring each patch directly (shadow rays through
    /// the world, 16 points of an area light) becomes reflected exitance
    /// `ρ · H` added to its emission, the first shot of the solution.
    fn add_direct_light(
        &self,
        positions: &[Vec3],
        patches: &mut [Patch],
        cancel: &AtomicBool,
    ) -> Result<(), String> {
        let lights = Lights::build(self.world, self.scene, false);
        if !lights.lights.iter().any(|l| matches!(l, Light::Pov(_))) {
            return Ok(());
        }
        let (world, scene) = (self.world, self.scene);
        let direct: Vec<Rgb> = patches
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                    return Rgb::BLACK;
                }
                let [a, b, c] = p.corners.map(|k| positions[k as usize]);
                let centre = (a + b + c) / 3.0;
                // On a curved surface the flat patch's centroid lies off the
                // surface (inside a sphere, by the chord's sagitta), where the
                // surface itself would shadow it: the light is taken at the
                // surface point beneath it.
                let reach = 2.0 * p.area.sqrt() + lift(p, centre);
                let down = Ray::new(centre + p.normal * reach, -p.normal);
                let at = world
                    .leaf_hit(p.leaf, &down, 0.0, 2.0 * reach)
                    .map_or(centre, |hit| down.at(hit.t));
                let origin = at + p.normal * lift(p, at);
                let mut h = Rgb::BLACK;
                let mut rng = crate::sampling::SampleRng::from_seed(0x5EED ^ i as u64);
                for l in &lights.lights {
                    let Light::Pov(pl) = l else { continue };
                    let n = if pl.area.is_some_and(|a| a.size1 * a.size2 > 1) {
                        16
                    } else {
                        1
                    };
                    let mut sum = Rgb::BLACK;
                    for _ in 0..n {
                        let u = [rng.next_f64(), rng.next_f64()];
                        let Some(s) = l.sample_li(world, scene, origin, u) else {
                            continue;
                        };
                        let cos = s.wi.dot(p.normal);
                        if cos <= 0.0 || s.pdf <= 0.0 {
                            continue;
                        }
                        let far = if s.distance.is_finite() {
                            s.distance * (1.0 - 1e-7)
                        } else {
                            f64::INFINITY
                        };
                        let blocked = !pl.shadowless
                            && world
                                .intersect(&Ray::new(origin, s.wi), 1e-6, far, RayKind::Shadow)
                                .is_some();
                        if !blocked {
                            sum += s.li * (cos / s.pdf);
                        }
                    }
                    h += sum / f64::from(n);
                }
                p.albedo * h
            })
            .collect();
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(stopped("lighting the patches"));
        }
        for (p, d) in patches.iter_mut().zip(direct) {
            p.emission += d;
        }
        Ok(())
    }

    /// Form factors of every patch by ray casting.
    fn form_factors(
        &self,
        s: &Solution,
        emitting: &[bool],
        cancel: &AtomicBool,
    ) -> Result<Vec<Vec<(u32, f32)>>, String> {
        let n = self.options.rays.max(1);
        let hemicube = (self.options.form_factors == FormFactors::Hemicube)
            .then(|| Hemicube::new(hemicube_resolution(n)));
        let emitters = Emitters::new(s, emitting, n / 4);
        let positions = &s.positions;
        let over_budget = std::sync::atomic::AtomicBool::new(false);
        let rows: Vec<Option<Vec<(u32, f32)>>> = (0..s.patches.len())
            .into_par_iter()
            .map(|i| {
                if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                    return None;
                }
                // The rows are the solution's bulk: they count against the budget.
                if over_budget.load(std::sync::atomic::Ordering::Relaxed)
                    || luz_scene::budget::exceeded()
                {
                    over_budget.store(true, std::sync::atomic::Ordering::Relaxed);
                    return None;
                }
                let p = &s.patches[i];
                let [a, b, c] = p.corners.map(|k| positions[k as usize]);
                if let Some(h) = &hemicube {
                    return Some(h.row(s, i, [a, b, c]));
                }
                let frame = Frame::new(p.normal);
                let sampler = SobolSampler::for_pixel(i as u32, 0, 0xF0F0, n);
                let (pos, dir) = (sampler.dimension_2d(0), sampler.dimension_2d(1));
                let mut hits: Vec<(u32, f64)> = Vec::with_capacity(n as usize);
                let eps = lift(p, a);
                let (n1, n2) = (f64::from(n), f64::from(emitters.samples));
                for k in 0..n {
                    let (b1, b2) = uniform_triangle(pos.get(k));
                    let o = a * (1.0 - b1 - b2) + b * b1 + c * b2 + p.normal * eps;
                    let d = frame.to_world(cosine_hemisphere(dir.get(k)));
                    let mut ray = tri_ray(o, d);
                    ray.t_min = 0.0;
                    if let Some((j, _, _, t)) = s.first_patch(&ray) {
                        let q = &s.patches[j as usize];
                        if q.triangle == p.triangle {
                            continue;
                        }
                        let w = if emitters.contains(j) {
                            // Also reached by sampling the emitters: the balance
                            // heuristic's share of this ray.
                            let p1 = p.normal.dot(d).max(0.0) * std::f64::consts::FRAC_1_PI;
                            let p2 = t * t / (q.normal.dot(d).abs() * emitters.area).max(1e-300);
                            p1 / (n1 * p1 + n2 * p2)
                        } else {
                            1.0 / n1
                        };
                        hits.push((j, w));
                    }
                }
                // Points on the emitters, chosen by area, seen from points on the
                // patch: the other technique, which small lights need.
                if emitters.samples > 0 {
                    let es = SobolSampler::for_pixel(i as u32, 1, 0xE417, emitters.samples);
                    let (from, pick, on) =
                        (es.dimension_2d(0), es.dimension_2d(1), es.dimension_2d(2));
                    for k in 0..emitters.samples {
                        let (b1, b2) = uniform_triangle(from.get(k));
                        let x = a * (1.0 - b1 - b2) + b * b1 + c * b2 + p.normal * eps;
                        let (j, y) = emitters.sample(s, pick.get(k)[0], on.get(k));
                        let q = &s.patches[j as usize];
                        if q.triangle == p.triangle {
                            continue;
                        }
                        let to = y - x;
                        let r2 = to.dot(to);
                        if r2 <= 0.0 {
                            continue;
                        }
                        let d = to / r2.sqrt();
                        let (cx, cy) = (p.normal.dot(d), -q.normal.dot(d));
                        if cx <= 0.0 || cy <= 0.0 {
                            continue;
                        }
                        let mut ray = tri_ray(x, d);
                        ray.t_min = 0.0;
                        if s.first_patch(&ray).is_some_and(|h| h.0 == j) {
                            let p1 = cx * std::f64::consts::FRAC_1_PI;
                            let p2 = r2 / (cy * emitters.area);
                            hits.push((j, p1 / (n1 * p1 + n2 * p2)));
                        }
                    }
                }
                Some(row_of(hits))
            })
            .collect();
        if over_budget.into_inner() {
            let done: usize = rows.iter().flatten().map(|r| r.len() * 8 + 24).sum();
            let rows_done = rows.iter().flatten().count().max(1);
            let estimate = done / rows_done * s.patches.len();
            return Err(format!(
                "radiosity: {} (fewer rays with --ff-rays, or larger patches with --patch-size)",
                luz_scene::budget::refusal(
                    &format!("the form-factor table of {} patches", s.patches.len()),
                    estimate
                )
            ));
        }
        rows.into_iter()
            .map(|r| r.ok_or_else(|| stopped("computing form factors")))
            .collect()
    }
}

/// The emitting patches, to be sampled by area: ray-cast form factors to them
/// combine cosine rays with points on the emitters (multiple importance
/// sampling, balance heuristic), since a small light is met by few cosine rays.
/// Used when the emitters cover less than a quarter of the surfaces.
struct Emitters {
    /// Emitting patches and the running sum of their areas.
    patches: Vec<(u32, f64)>,
    /// Their total area, m².
    area: f64,
    /// Points on them a patch (0: none emits).
    samples: u32,
    /// Which patches emit.
    is: Vec<bool>,
}

impl Emitters {
    fn new(s: &Solution, emitting: &[bool], samples: u32) -> Emitters {
        let mut patches = Vec::new();
        let mut area = 0.0;
        for (i, p) in s.patches.iter().enumerate() {
            if emitting[i] {
                area += p.area;
                patches.push((i as u32, area));
            }
        }
        // Sampling by area pays where lights are small; where emitters are a
        // large share of the surfaces (an enclosure that glows), cosine rays
        // meet them well and stay alone.
        let total: f64 = s.patches.iter().map(|p| p.area).sum();
        let small = area < 0.25 * total;
        Emitters {
            samples: if patches.is_empty() || !small {
                0
            } else {
                samples.max(16)
            },
            patches,
            area,
            is: emitting.to_vec(),
        }
    }

    fn contains(&self, j: u32) -> bool {
        self.samples > 0 && self.is[j as usize]
    }

    /// An emitting patch chosen by area with `u`, and a uniform point on it.
    fn sample(&self, s: &Solution, u: f64, uv: [f64; 2]) -> (u32, Vec3) {
        let target = u * self.area;
        let k = self
            .patches
            .partition_point(|&(_, cum)| cum <= target)
            .min(self.patches.len() - 1);
        let j = self.patches[k].0;
        let [a, b, c] = s.patches[j as usize]
            .corners
            .map(|v| s.positions[v as usize]);
        let (b1, b2) = uniform_triangle(uv);
        (j, a * (1.0 - b1 - b2) + b * b1 + c * b2)
    }
}

/// The hemicube's side for about `cells` cells: a top face of `r × r` and four
/// half faces of `r × r/2` make `3 r²`; `r` even, at least 8.
pub fn hemicube_resolution(cells: u32) -> u32 {
    let r = ((f64::from(cells) / 3.0).sqrt().round() as u32).max(8);
    r + r % 2
}

/// A hemicube (Cohen & Greenberg 1985): the hemisphere above a patch's centre
/// seen through the five faces of half a cube, cut into cells, each with its
/// delta form factor — on the top face (z = 1) `ΔA / (π (x² + y² + 1)²)`, on a
/// side (x = 1) `z ΔA / (π (y² + z² + 1)²)` — normalised to sum to 1. What a cell
/// sees is found by one ray through its centre into the patches' BVH: the item
/// buffer of a z-buffered hemicube, one sample a cell. Each patch turns its
/// hemicube about its normal by an angle of its own, so that the cells' aliasing
/// does not line up from patch to patch.
pub struct Hemicube {
    /// Cell directions in the patch's frame (z along the normal) and their
    /// delta form factors.
    pub cells: Vec<(Vec3, f64)>,
}

impl Hemicube {
    /// The cells of a hemicube of side `r` (even).
    pub fn new(r: u32) -> Hemicube {
        let r = r.max(2) + r % 2;
        let d = 2.0 / f64::from(r);
        let da = d * d;
        let mut cells = Vec::with_capacity(3 * (r * r) as usize);
        let pi = std::f64::consts::PI;
        for i in 0..r {
            for j in 0..r {
                let (x, y) = (
                    -1.0 + (f64::from(i) + 0.5) * d,
                    -1.0 + (f64::from(j) + 0.5) * d,
                );
                let q = x * x + y * y + 1.0;
                cells.push((Vec3::new(x, y, 1.0), da / (pi * q * q)));
            }
        }
        for i in 0..r {
            for k in 0..r / 2 {
                let (u, z) = (-1.0 + (f64::from(i) + 0.5) * d, (f64::from(k) + 0.5) * d);
                let q = u * u + z * z + 1.0;
                let w = z * da / (pi * q * q);
                for dir in [
                    Vec3::new(1.0, u, z),
                    Vec3::new(-1.0, -u, z),
                    Vec3::new(-u, 1.0, z),
                    Vec3::new(u, -1.0, z),
                ] {
                    cells.push((dir, w));
                }
            }
        }
        let sum: f64 = cells.iter().map(|c| c.1).sum();
        for c in &mut cells {
            c.0 = c.0.normalize();
            c.1 /= sum;
        }
        Hemicube { cells }
    }

    /// Patch `i`'s row of form factors, from its centre.
    fn row(&self, s: &Solution, i: usize, [a, b, c]: [Vec3; 3]) -> Vec<(u32, f32)> {
        let p = &s.patches[i];
        let centre = (a + b + c) / 3.0;
        let origin = centre + p.normal * lift(p, centre);
        let frame = Frame::new(p.normal);
        let turn = std::f64::consts::TAU
            * (crate::sampling::mix64(i as u64 ^ 0x4E_4D1C) >> 11) as f64
            / (1u64 << 53) as f64;
        let (sin, cos) = turn.sin_cos();
        let mut hits: Vec<(u32, f64)> = Vec::new();
        for &(dir, w) in &self.cells {
            let local = Vec3::new(dir.x * cos - dir.y * sin, dir.x * sin + dir.y * cos, dir.z);
            let mut ray = tri_ray(origin, frame.to_world(local));
            ray.t_min = 0.0;
            if let Some((j, _, _, _)) = s.first_patch(&ray) {
                if s.patches[j as usize].triangle != p.triangle {
                    hits.push((j, w));
                }
            }
        }
        row_of(hits)
    }
}

/// A row of form factors from the `(patch, share)` pairs a patch's rays or cells
/// found: sorted by patch, each patch's shares summed.
fn row_of(mut hits: Vec<(u32, f64)>) -> Vec<(u32, f32)> {
    hits.sort_unstable_by_key(|h| h.0);
    let mut row: Vec<(u32, f32)> = Vec::new();
    let mut acc = 0.0;
    for (k, &(j, w)) in hits.iter().enumerate() {
        acc += w;
        if hits.get(k + 1).is_none_or(|n| n.0 != j) {
            row.push((j, acc as f32));
            acc = 0.0;
        }
    }
    row
}

/// A heat scale: dark blue (0) through red and yellow to white (1).
fn heat(t: f64) -> Rgb {
    let stops = [
        (0.0, Rgb::new(0.05, 0.05, 0.3)),
        (0.35, Rgb::new(0.7, 0.05, 0.1)),
        (0.7, Rgb::new(1.0, 0.8, 0.1)),
        (1.0, Rgb::new(1.0, 1.0, 0.9)),
    ];
    for k in 1..stops.len() {
        let (t1, c1) = stops[k];
        let (t0, c0) = stops[k - 1];
        if t <= t1 {
            let f = (t - t0) / (t1 - t0);
            return c0 * (1.0 - f) + c1 * f;
        }
    }
    stops[stops.len() - 1].1
}

/// Gauss-Seidel: sweeps of `B_i = E_i + ρ_i Σ_j F_ij B_j` until the largest
/// change in a sweep is below `tol` × the largest radiosity.
fn gauss_seidel(s: &Solution, tol: f64, cancel: &AtomicBool) -> (Vec<Rgb>, Vec<f64>) {
    let mut b: Vec<Rgb> = s.patches.iter().map(|p| p.emission).collect();
    let mut residuals = Vec::new();
    for _ in 0..1000 {
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            break;
        }
        let mut change = 0.0f64;
        for i in 0..b.len() {
            let p = &s.patches[i];
            let mut gathered = Rgb::BLACK;
            for &(j, f) in &s.form_factors[i] {
                gathered += b[j as usize] * f64::from(f);
            }
            let new = p.emission + p.albedo * gathered;
            change = change.max((new - b[i]).map(f64::abs).max_channel());
            b[i] = new;
        }
        let top = b.iter().map(|c| c.max_channel()).fold(0.0f64, f64::max);
        let r = if top > 0.0 { change / top } else { 0.0 };
        residuals.push(r);
        if r < tol {
            break;
        }
    }
    (b, residuals)
}

/// Southwell's progressive refinement: shoot the patch with the most unshot
/// power (`ΔB_i A_i`) until the unshot power is below `tol` × the emitted
/// power; then the ambient term for what is left.
/// Southwell's shooting; also the radiosities (with the ambient term) after
/// each number of shots in `keep` (ascending).
#[allow(clippy::type_complexity)]
fn southwell(
    s: &Solution,
    tol: f64,
    cancel: &AtomicBool,
    keep: &[usize],
) -> ((Vec<Rgb>, Vec<f64>), Vec<(usize, Vec<Rgb>)>) {
    let mut kept = Vec::new();
    let n = s.patches.len();
    let mut b: Vec<Rgb> = s.patches.iter().map(|p| p.emission).collect();
    let mut unshot = b.clone();
    let power = |c: Rgb, a: f64| c.luminance().abs() * a;
    let emitted: f64 = s.patches.iter().map(|p| power(p.emission, p.area)).sum();
    let mut residuals = Vec::new();
    if emitted <= 0.0 {
        let kept = keep.iter().map(|&k| (k, b.clone())).collect();
        return ((b, vec![0.0]), kept);
    }
    // The form factors by column: who gathers from patch i, and how much.
    let mut columns: Vec<Vec<(u32, f32)>> = vec![Vec::new(); n];
    for (j, row) in s.form_factors.iter().enumerate() {
        for &(i, f) in row {
            columns[i as usize].push((j as u32, f));
        }
    }
    let mut left: f64 = emitted;
    let mut unshot_power: Vec<f64> = unshot
        .iter()
        .zip(&s.patches)
        .map(|(u, p)| power(*u, p.area))
        .collect();
    for shots in 0..(200 * n).max(1000) {
        if shots % 256 == 0 && cancel.load(std::sync::atomic::Ordering::Relaxed) {
            break;
        }
        // The shooter: most unshot power (lowest index on ties).
        let mut best = 0;
        let mut most = -1.0;
        for (i, &w) in unshot_power.iter().enumerate() {
            if w > most {
                most = w;
                best = i;
            }
        }
        let w = most;
        unshot_power[best] = 0.0;
        let shot = unshot[best];
        unshot[best] = Rgb::BLACK;
        left -= w;
        // Every patch j that gathers from the shooter receives ρ_j F_ji ΔB_i:
        // Southwell's relaxation of the same system Gauss-Seidel solves (the
        // estimated F_ji, not F_ij A_i / A_j, which holds only in expectation).
        for &(j, f) in &columns[best] {
            let pj = &s.patches[j as usize];
            let add = pj.albedo * shot * f64::from(f);
            b[j as usize] += add;
            let before = unshot_power[j as usize];
            unshot[j as usize] += add;
            let after = power(unshot[j as usize], pj.area);
            unshot_power[j as usize] = after;
            left += after - before;
        }
        // Against drift, the sum anew now and then.
        if shots % 4096 == 4095 {
            left = unshot_power.iter().sum();
        }
        residuals.push(left.max(0.0) / emitted);
        if keep.get(kept.len()) == Some(&(shots + 1)) {
            kept.push((shots + 1, with_ambient(s, &b, &unshot)));
        }
        if left / emitted < tol {
            break;
        }
    }
    ((with_ambient(s, &b, &unshot), residuals), kept)
}

/// The radiosities `b` with the ambient term for the `unshot` energy: spread as
/// if it went on reflecting uniformly (Cohen, Chen, Wallace & Greenberg 1988).
fn with_ambient(s: &Solution, b: &[Rgb], unshot: &[Rgb]) -> Vec<Rgb> {
    let mut b = b.to_vec();
    let total_area: f64 = s.patches.iter().map(|p| p.area).sum();
    let mut mean_unshot = Rgb::BLACK;
    let mut mean_albedo = Rgb::BLACK;
    for (u, p) in unshot.iter().zip(&s.patches) {
        mean_unshot += *u * p.area;
        mean_albedo += p.albedo * p.area;
    }
    let mean_unshot = mean_unshot / total_area;
    let mean_albedo = mean_albedo / total_area;
    let reflect = Rgb::new(
        1.0 / (1.0 - mean_albedo.r.min(0.999)),
        1.0 / (1.0 - mean_albedo.g.min(0.999)),
        1.0 / (1.0 - mean_albedo.b.min(0.999)),
    );
    let ambient = mean_unshot * reflect;
    for (bi, p) in b.iter_mut().zip(&s.patches) {
        *bi += p.albedo * ambient;
    }
    b
}

/// Each vertex's radiosity: the area-weighted mean of its patches'.
fn vertex_radiosity(s: &Solution) -> Vec<Rgb> {
    vertex_radiosity_of(s, &s.radiosity)
}

/// Each vertex's radiosity from patch radiosities `b`: the area-weighted mean
/// of its patches'; a T-vertex (the middle of an edge that adaptive refinement
/// cut on one side only) takes the value the uncut side interpolates there,
/// so that the shading has no seam.
fn vertex_radiosity_of(s: &Solution, b: &[Rgb]) -> Vec<Rgb> {
    let mut v = vertex_means(s, b);
    if s.midpoints.is_empty() {
        return v;
    }
    // The uncut patches' edges that have a middle, longest first (a cut
    // neighbour's own T-vertices then follow from corrected ends).
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for p in &s.patches {
        for k in 0..3 {
            let (a, c) = (p.corners[k], p.corners[(k + 1) % 3]);
            if s.midpoints.contains_key(&(a.min(c), a.max(c))) {
                edges.push((a, c));
            }
        }
    }
    let len = |&(a, c): &(u32, u32)| (s.positions[a as usize] - s.positions[c as usize]).length();
    edges.sort_by(|x, y| len(y).total_cmp(&len(x)).then(x.cmp(y)));
    let mut stack = Vec::new();
    for e in edges {
        stack.push(e);
        while let Some((a, c)) = stack.pop() {
            if let Some(&m) = s.midpoints.get(&(a.min(c), a.max(c))) {
                v[m as usize] = (v[a as usize] + v[c as usize]) * 0.5;
                stack.push((a, m));
                stack.push((m, c));
            }
        }
    }
    v
}

/// Each vertex's area-weighted mean of its patches' radiosities `b`.
fn vertex_means(s: &Solution, b: &[Rgb]) -> Vec<Rgb> {
    let mut sum = vec![Rgb::BLACK; s.positions.len()];
    let mut weight = vec![0.0f64; s.positions.len()];
    for (p, b) in s.patches.iter().zip(b) {
        for &k in &p.corners {
            sum[k as usize] += *b * p.area;
            weight[k as usize] += p.area;
        }
    }
    sum.iter()
        .zip(&weight)
        .map(|(s, &w)| if w > 0.0 { *s / w } else { Rgb::BLACK })
        .collect()
}

impl Integrator for RadiosityMethod<'_> {
    fn prepare(&mut self, cancel: &AtomicBool) -> Result<(), String> {
        self.solution = Some(self.solve(cancel)?);
        Ok(())
    }

    fn li(&self, ray: &Ray, stats: &mut RayStats, _info: &mut PathInfo) -> Rgb {
        stats.camera += 1;
        let Some(s) = &self.solution else {
            return Rgb::BLACK;
        };
        match s.first_patch(&tri_ray(ray.origin, ray.direction)) {
            Some((p, _, _, _)) if self.options.show_patches => {
                // A colour per patch from its index, dimmed with its radiosity so
                // that the shapes stay readable.
                let h = crate::sampling::mix64(u64::from(p) ^ 0x9E37_79B9);
                let c = |k: u32| 0.25 + 0.75 * ((h >> k) & 0xFF) as f64 / 255.0;
                let b = s.radiosity[p as usize].luminance();
                let shade = 0.35 + 0.65 * (b / s.brightest.max(1e-12)).sqrt().min(1.0);
                Rgb::new(c(0), c(8), c(16)) * shade
            }
            Some((p, u, v, _)) => s.radiosity_at(p, u, v) * std::f64::consts::FRAC_1_PI,
            None => Rgb::BLACK,
        }
    }

    fn first_surface(&self, ray: &Ray, stats: &mut RayStats) -> Option<SurfaceAux> {
        stats.camera += 1;
        let s = self.solution.as_ref()?;
        let (p, _, _, t) = s.first_patch(&tri_ray(ray.origin, ray.direction))?;
        let patch = &s.patches[p as usize];
        Some(SurfaceAux {
            albedo: patch.albedo,
            normal: patch.normal,
            depth: t,
        })
    }

    fn radiosity_solution(&self) -> Option<&Solution> {
        self.solution.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hemicube's delta form factors sum to 1 and weigh directions by
    /// cos θ / π: the cells within θ < α of the normal carry sin² α, the form
    /// factor from a point to a cap of the hemisphere.
    #[test]
    fn hemicube_cells_weigh_the_hemisphere_by_the_cosine() {
        assert_eq!(hemicube_resolution(1024), 18);
        assert_eq!(hemicube_resolution(3), 8);
        let h = Hemicube::new(64);
        assert_eq!(h.cells.len(), 3 * 64 * 64);
        let sum: f64 = h.cells.iter().map(|c| c.1).sum();
        assert!((sum - 1.0).abs() < 1e-12);
        for deg in [20.0f64, 45.0, 60.0, 80.0] {
            let a = deg.to_radians();
            let cap: f64 = h
                .cells
                .iter()
                .filter(|c| c.0.z > a.cos())
                .map(|c| c.1)
                .sum();
            let want = a.sin().powi(2);
            assert!(
                (cap - want).abs() < 0.01 * want + 2e-3,
                "cap of {deg}°: {cap} against {want}"
            );
        }
        assert!(h.cells.iter().all(|c| c.0.z > 0.0 && c.1 > 0.0));
    }
}
