//! The runtime scene: the description's object tree flattened into leaves
//! (one shape, one world_from_object transform, one material) and CSG nodes,
//! with an accelerator ([`SceneAccel`]: BVH, grid, kd-tree or none) over the
//! bounded top-level nodes and a list of unbounded ones (planes, inverted
//! objects).
//!
//! Invariants: every leaf's transform takes object space to world space; a
//! hit's normal points out of the surface as the shape defines it, flipped for
//! `inverse`; materials carry the space their texture is evaluated in.

use std::cell::RefCell;
use std::sync::Arc;

use luz_math::{Bounds3, Ray, TimedTransform, Vec3};
use luz_scene::{CsgOperation, Interior, MeshData, Object, Scene, Shape, Texture};

use crate::object_accel::SceneAccel;
use crate::shapes::{Geometry, HitSink, MeshGeometry, PolygonGeometry, ShapeHit};

/// What a surface is made of, and the space its texture lives in.
#[derive(Debug)]
pub struct Material {
    /// The texture.
    pub texture: Arc<Texture>,
    /// world_from_texture (it moves with the object it was given to).
    pub texture_space: TimedTransform,
    /// The interior.
    pub interior: Interior,
    /// Identity of the interior (objects that share an interior share the id).
    pub interior_id: u32,
    /// No layer of the texture lets light through anywhere (shadow rays stop here).
    pub opaque: bool,
    /// Some pattern of the textures reads the surface hit (`slope`, `aoi`,
    /// uv mapping): shadow rays then find the hit's normal for them.
    pub reads_surface: bool,
    /// Some pattern of the textures is uv-mapped: hits find the surface's
    /// `(u, v)` for them.
    pub reads_uv: bool,
    /// The texture seen from inside (`interior_texture`) and its world_from_texture.
    pub interior_texture: Option<(Arc<Texture>, TimedTransform)>,
    /// world_from_media: the transform of the object the interior was given
    /// to (media densities move with it).
    pub media_space: TimedTransform,
    /// `hollow`: media inside it are rendered (POV-Ray renders none in solid
    /// objects).
    pub hollow: bool,
    /// The object's `photons { }` (POV-Ray's photon map).
    pub photons: luz_scene::ObjectPhotons,
    /// The `light_group`s the object is in (theirs light it).
    pub light_groups: Vec<u32>,
    /// Whether the global lights (those of no group) light it.
    pub global_lights: bool,
    /// `double_illuminate`: lit from behind too.
    pub double_illuminate: bool,
}

impl Material {
    /// Whether the light of `group` (`None`: a global light) lights this
    /// material, by POV-Ray's light groups.
    pub fn lit_by(&self, group: Option<u32>) -> bool {
        match group {
            None => self.global_lights,
            Some(g) => self.light_groups.contains(&g),
        }
    }

    /// The texture seen from outside (or from inside, where `interior_texture` is
    /// given) and the texture-space point of world point `p` at `time`.
    ///
    /// A patterned texture gives the plain texture with the largest share there
    /// (the classic method blends them all: [`Material::textures_at`]).
    pub fn texture_at(&self, p: Vec3, time: f64, from_inside: bool) -> (&Texture, Vec3) {
        self.texture_at_hit(p, time, from_inside, None)
    }

    /// [`Material::texture_at`] on the surface hit `hit` (for the patterns
    /// that read the normal or the ray: `slope`, `aoi`).
    pub fn texture_at_hit(
        &self,
        p: Vec3,
        time: f64,
        from_inside: bool,
        hit: Option<&crate::texture::SurfaceHit>,
    ) -> (&Texture, Vec3) {
        let (texture, space) = match &self.interior_texture {
            Some((t, s)) if from_inside => (t, s),
            _ => (&self.texture, &self.texture_space),
        };
        let tp = space.at(time).inverse_point(p);
        (crate::texture::main_texture(texture, tp, hit), tp)
    }

    /// The plain textures a hit shows, with their weights (summing to 1), and
    /// the texture-space point: one for a plain texture, the blend of a
    /// patterned one as POV-Ray weighs it (`hit` for the patterns that read
    /// the surface).
    pub fn textures_at(
        &self,
        p: Vec3,
        time: f64,
        from_inside: bool,
        hit: Option<&crate::texture::SurfaceHit>,
    ) -> (crate::texture::Blended<'_>, Vec3) {
        let (texture, space) = match &self.interior_texture {
            Some((t, s)) if from_inside => (t, s),
            _ => (&self.texture, &self.texture_space),
        };
        let tp = space.at(time).inverse_point(p);
        let mut out = crate::texture::Blended::new();
        crate::texture::blend_textures(texture, tp, hit, 1.0, &mut out);
        (out, tp)
    }

    /// world_from_texture of the texture [`Material::texture_at`] picks.
    pub fn texture_space(&self, from_inside: bool) -> &TimedTransform {
        match &self.interior_texture {
            Some((_, s)) if from_inside => s,
            _ => &self.texture_space,
        }
    }
}

/// True when no pigment of the texture has filter or transmit anywhere.
fn texture_is_opaque(t: &Texture) -> bool {
    fn pigment_opaque(p: &luz_scene::Pigment) -> bool {
        use luz_scene::{Blend, Pigment};
        let c_opaque = |c: &luz_scene::Color| c.filter == 0.0 && c.transmit == 0.0;
        match p {
            Pigment::Solid(c) => c_opaque(c),
            Pigment::Pattern(pp) => match (&pp.pattern, &pp.blend) {
                // An image lets light through where its pixels do, everywhere
                // with `filter all`/`transmit all`, and outside itself with `once`.
                (luz_scene::Pattern::ImageMap(m), _) => {
                    m.filter_all == 0.0
                        && m.transmit_all == 0.0
                        && !m.once
                        && m.image.pixels.iter().all(|px| px[3] == 0.0)
                }
                (_, blend) => match blend {
                    Blend::ColorMap(m) => m.iter().all(|(_, c)| c_opaque(c)),
                    Blend::PigmentMap(m) => m.iter().all(|(_, p)| pigment_opaque(p)),
                    Blend::List(l) => l.iter().all(pigment_opaque),
                },
            },
        }
    }
    if let Some(tp) = &t.pattern {
        return tp.entries.iter().all(|(_, e)| texture_is_opaque(e));
    }
    pigment_opaque(&t.pigment) && t.layers.iter().all(texture_is_opaque)
}

/// True when some pattern of `t` (its pigments, normals, layers, patterned
/// textures and their entries) reads the surface hit: `slope`, `aoi`, and
/// the uv-mapped ones.
pub fn texture_reads_surface(t: &Texture) -> bool {
    texture_has_pattern(t, &|pp| pp.pattern.needs_hit() || pp.uv_mapping)
}

/// True when some pattern of `t` is uv-mapped.
pub fn texture_reads_uv(t: &Texture) -> bool {
    texture_has_pattern(t, &|pp| pp.uv_mapping)
}

/// True when `test` holds for some pattern of `t`: its pigments (and their
/// maps, and `pigment_pattern`s), normals (and their maps), layers,
/// patterned textures and their entries.
fn texture_has_pattern(t: &Texture, test: &dyn Fn(&luz_scene::PatternPigment) -> bool) -> bool {
    fn pattern_has(
        pp: &luz_scene::PatternPigment,
        test: &dyn Fn(&luz_scene::PatternPigment) -> bool,
    ) -> bool {
        use luz_scene::{Blend, Pattern};
        test(pp)
            || matches!(&pp.pattern, Pattern::PigmentPattern(p) if pigment_has(&p.0, test))
            || match &pp.blend {
                Blend::ColorMap(_) => false,
                Blend::PigmentMap(m) => m.iter().any(|(_, p)| pigment_has(p, test)),
                Blend::List(l) => l.iter().any(|p| pigment_has(p, test)),
            }
    }
    /// `seen`: the maps looked at already (declared normals share theirs).
    fn normal_has(
        n: &luz_scene::Normal,
        test: &dyn Fn(&luz_scene::PatternPigment) -> bool,
        seen: &mut Vec<*const ()>,
    ) -> bool {
        pattern_has(&n.pattern, test)
            || match &n.map {
                luz_scene::NormalMap::Normals(m) => {
                    let key = std::sync::Arc::as_ptr(m).cast::<()>();
                    if seen.contains(&key) {
                        return false;
                    }
                    seen.push(key);
                    m.iter().any(|(_, e)| normal_has(e, test, seen))
                }
                _ => false,
            }
    }
    fn pigment_has(
        p: &luz_scene::Pigment,
        test: &dyn Fn(&luz_scene::PatternPigment) -> bool,
    ) -> bool {
        match p {
            luz_scene::Pigment::Solid(_) => false,
            luz_scene::Pigment::Pattern(pp) => pattern_has(pp, test),
        }
    }
    if let Some(tp) = &t.pattern {
        return pattern_has(&tp.pattern, test)
            || tp.entries.iter().any(|(_, e)| texture_has_pattern(e, test));
    }
    pigment_has(&t.pigment, test)
        || t.normal
            .as_deref()
            .is_some_and(|n| normal_has(n, test, &mut Vec::new()))
        || t.layers.iter().any(|l| texture_has_pattern(l, test))
}

/// Visibility flags, inherited from the top-level object.
#[derive(Clone, Copy, Debug, Default)]
pub struct Flags {
    /// Invisible to shadow rays.
    pub no_shadow: bool,
    /// Invisible to camera rays.
    pub no_image: bool,
    /// Invisible to reflected rays.
    pub no_reflection: bool,
    /// `hollow`: fog is seen inside it (POV-Ray shows no fog to a camera
    /// inside a solid that is not hollow).
    pub hollow: bool,
    /// `photons { }` (a target of POV-Ray's photons).
    pub photons: luz_scene::ObjectPhotons,
}

/// One shape with its transform and material.
#[derive(Debug)]
pub struct Leaf {
    /// The geometry, object space.
    pub geometry: Geometry,
    /// world_from_object (changing over time for moving objects); `None` for identity.
    pub transform: Option<TimedTransform>,
    /// Material index.
    pub material: u32,
    /// Per-triangle materials of a mesh (index into the scene's materials).
    pub triangle_materials: Vec<u32>,
    /// `inverse`.
    pub inverse: bool,
    /// Clipping volumes (world space).
    pub clip: Vec<Node>,
}

impl Leaf {
    /// Its placement when it does not move (the identity when it has none).
    pub(crate) fn still_transform(&self) -> Option<luz_math::Transform> {
        match &self.transform {
            None => Some(luz_math::Transform::IDENTITY),
            Some(TimedTransform::Fixed(t)) => Some(*t),
            Some(_) => None,
        }
    }
}

/// A node of the runtime tree.
#[derive(Debug)]
pub enum Node {
    /// A shape (index into the leaves).
    Leaf(u32),
    /// CSG: union, merge or intersection (differences are intersections with inverted children).
    Csg {
        /// Union, Merge or Intersection.
        operation: CsgOperation,
        /// Operands.
        children: Vec<Node>,
        /// Inside and outside swapped.
        inverse: bool,
        /// Clipping volumes.
        clip: Vec<Node>,
        /// Per child, a box holding its surface and its inside (infinite for
        /// an inverse or unbounded child), a little padded: rays that miss it
        /// and points outside it skip the child.
        bounds: Vec<Bounds3>,
    },
}

/// `b` grown by a hair (a millionth of its size and place, on every side that
/// is finite), so that rounding never puts a surface point outside its own box.
fn padded(b: Bounds3) -> Bounds3 {
    if b.is_empty() {
        return b;
    }
    let mut m = 0.0f64;
    for a in 0..3 {
        for v in [b.min[a], b.max[a], b.max[a] - b.min[a]] {
            if v.is_finite() {
                m = m.max(v.abs());
            }
        }
    }
    let e = Vec3::splat(1e-6 * m + 1e-12);
    Bounds3 {
        min: b.min - e,
        max: b.max + e,
    }
}

/// True unless the segment `(t_min, t_max)` of `ray` certainly misses `b`.
#[inline]
fn segment_meets(b: &Bounds3, ray: &Ray, t_min: f64, t_max: f64) -> bool {
    if !b.is_finite() {
        return true;
    }
    let (mut t0, mut t1) = (t_min, t_max);
    for a in 0..3 {
        let (o, d) = (ray.origin[a], ray.direction[a]);
        if d == 0.0 {
            if o < b.min[a] || o > b.max[a] {
                return false;
            }
            continue;
        }
        let inv = 1.0 / d;
        let (mut n, mut f) = ((b.min[a] - o) * inv, (b.max[a] - o) * inv);
        if n > f {
            std::mem::swap(&mut n, &mut f);
        }
        t0 = t0.max(n);
        t1 = t1.min(f);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// A hit on the scene.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Ray parameter.
    pub t: f64,
    /// The leaf hit.
    pub leaf: u32,
    /// The shape's hit record.
    pub shape_hit: ShapeHit,
    /// The ray's time (where a moving object was when it was hit).
    pub time: f64,
}

/// A top-level entry: a node with its flags and world bounds.
#[derive(Debug)]
pub struct TopLevel {
    /// The node.
    pub node: Node,
    /// Flags.
    pub flags: Flags,
}

/// The scene prepared for tracing.
#[derive(Debug)]
pub struct World {
    /// All leaves.
    pub leaves: Vec<Leaf>,
    /// All materials.
    pub materials: Vec<Material>,
    /// Bounded top-level nodes (in `accel`).
    pub bounded: Vec<TopLevel>,
    /// Unbounded top-level nodes.
    pub unbounded: Vec<TopLevel>,
    /// Accelerator over `bounded` (item `i` is `bounded[i]`).
    pub accel: SceneAccel,
    /// World bounds of `bounded[i]` (covering all of a moving object's movement).
    pub bounds: Vec<Bounds3>,
    /// Interior ids of objects that contain the camera.
    pub camera_interiors: Vec<u32>,
    /// Whether the camera stands inside a top-level object that is not
    /// `hollow` (POV-Ray then shows no fog).
    pub camera_in_solid: bool,
}

/// Sizes of a world's acceleration structures (`--stats`).
#[derive(Clone, Copy, Debug, Default)]
pub struct AccelStats {
    /// The accelerator over scene objects (`bvh`, `grid`, `kdtree`, `none`).
    pub scene_accel: &'static str,
    /// Its nodes (cells for the grid).
    pub scene_nodes: usize,
    /// Its bytes.
    pub scene_bytes: usize,
    /// Objects in it.
    pub bounded: usize,
    /// Objects outside it (planes, inverses).
    pub unbounded: usize,
    /// Distinct meshes (each stored and accelerated once).
    pub meshes: usize,
    /// Objects that use them (instances with their own transform and texture).
    pub mesh_instances: usize,
    /// Triangles in them.
    pub triangles: usize,
    /// Bytes of their accelerators.
    pub mesh_bytes: usize,
}

/// No shadow-cache entry (see [`World::occluded_by`]).
pub const NO_HINT: u32 = u32::MAX;
/// Marks a shadow-cache entry as an index into `World::unbounded`.
const UNBOUNDED_BIT: u32 = 1 << 31;

/// Which rays a query is for (the visibility flags differ).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// From the camera.
    Camera,
    /// Reflected.
    Reflected,
    /// Refracted or passing through.
    Transmitted,
    /// Towards a light.
    Shadow,
    /// POV-Ray's photons (which meet neither `no_shadow` nor `no_image` objects).
    Photon,
}

thread_local! {
    static HIT_POOL: RefCell<Vec<Vec<Hit>>> = const { RefCell::new(Vec::new()) };
}

fn with_hits<R>(f: impl FnOnce(&mut Vec<Hit>) -> R) -> R {
    let mut v = HIT_POOL.with(|p| p.borrow_mut().pop()).unwrap_or_default();
    v.clear();
    let r = f(&mut v);
    HIT_POOL.with(|p| p.borrow_mut().push(v));
    r
}

struct Builder {
    accel: String,
    leaves: Vec<Leaf>,
    materials: Vec<Material>,
    next_interior: u32,
    default_texture: Arc<Texture>,
    meshes: MeshCache,
}

#[derive(Clone)]
struct Inherited {
    texture: Option<(Arc<Texture>, TimedTransform)>,
    interior_texture: Option<(Arc<Texture>, TimedTransform)>,
    interior: Option<(Interior, u32)>,
    /// world_from_interior: where the interior was given (its media move with it).
    interior_space: TimedTransform,
    /// `hollow` (an object's or an enclosing CSG's).
    hollow: bool,
    photons: luz_scene::ObjectPhotons,
    /// The light groups of the object and of the CSGs around it.
    light_groups: Vec<u32>,
    /// `global_lights` of the nearest that says it (true when none does).
    global_lights: bool,
    /// `double_illuminate` (an object's or an enclosing CSG's).
    double_illuminate: bool,
}

impl World {
    /// Prepare `scene` for tracing, with BVHs over its objects and inside meshes.
    pub fn build(scene: &Scene) -> World {
        World::build_with(scene, "bvh")
    }

    /// Prepare `scene` for tracing; the scene's objects and the triangles of
    /// meshes use the accelerator named `accel` (`bvh`, `grid`, `kdtree` or
    /// `none`; unknown names give the BVH).
    pub fn build_with(scene: &Scene, accel: &str) -> World {
        let mut b = Builder {
            accel: accel.to_string(),
            leaves: Vec::new(),
            materials: Vec::new(),
            next_interior: 0,
            default_texture: Arc::new(Texture::default()),
            meshes: Vec::new(),
        };
        let mut tops = Vec::new();
        for o in &scene.objects {
            let flags = Flags {
                no_shadow: o.no_shadow,
                no_image: o.no_image,
                no_reflection: o.no_reflection,
                hollow: o.hollow,
                photons: o.photons,
            };
            b.flatten_top(
                o,
                &TimedTransform::default(),
                &Inherited {
                    texture: None,
                    interior_texture: None,
                    interior: None,
                    interior_space: TimedTransform::default(),
                    hollow: false,
                    photons: o.photons,
                    light_groups: Vec::new(),
                    global_lights: true,
                    double_illuminate: false,
                },
                flags,
                &mut tops,
            );
        }
        let mut bounded = Vec::new();
        let mut unbounded = Vec::new();
        let mut boxes = Vec::new();
        for t in tops {
            let bb = node_bounds(&b.leaves, &t.node);
            if bb.is_finite() && !bb.is_empty() {
                boxes.push(bb);
                bounded.push(t);
            } else if !bb.is_empty() {
                unbounded.push(t);
            }
        }
        let mut w = World {
            leaves: b.leaves,
            materials: b.materials,
            bounded,
            unbounded,
            accel: SceneAccel::build(accel, &boxes),
            bounds: boxes,
            camera_interiors: Vec::new(),
            camera_in_solid: false,
        };
        // Where the camera stands when the shutter opens.
        let eye = scene.camera.location;
        let time = scene.camera.shutter.map_or(0.0, |s| s.0);
        w.camera_interiors = w.interiors_at(eye, time);
        w.camera_in_solid = w
            .bounded
            .iter()
            .chain(&w.unbounded)
            .any(|t| !t.flags.hollow && w.node_inside(&t.node, eye, time));
        w
    }

    /// The interiors that contain point `p` at `time` (the ids of the objects
    /// around it), outermost first as far as the scene's order tells.
    pub fn interiors_at(&self, p: Vec3, time: f64) -> Vec<u32> {
        let mut ids = Vec::new();
        for t in self.bounded.iter().chain(&self.unbounded) {
            self.collect_containing(&t.node, p, time, &mut ids);
        }
        ids.dedup();
        ids
    }

    fn collect_containing(&self, node: &Node, p: Vec3, time: f64, ids: &mut Vec<u32>) {
        if let Node::Leaf(i) = node {
            let leaf = &self.leaves[*i as usize];
            let m = &self.materials[leaf.material as usize];
            // Interiors that bend light or hold media (a camera inside a
            // medium sees it from its first step).
            if (m.interior.ior != 1.0 || !m.interior.media.is_empty())
                && self.node_inside(node, p, time)
                && !ids.contains(&m.interior_id)
            {
                ids.push(m.interior_id);
            }
        } else if let Node::Csg { children, .. } = node {
            if self.node_inside(node, p, time) {
                for c in children {
                    self.collect_containing(c, p, time, ids);
                }
            }
        }
    }

    /// A world of one object (for parse-time queries).
    pub fn single(object: &Object) -> World {
        let scene = Scene {
            objects: vec![object.clone()],
            ..Scene::default()
        };
        World::build(&scene)
    }

    /// True when `p` is inside any top-level object (at time 0); a bounded
    /// object is tested only where its bounds hold `p`.
    pub fn inside(&self, p: Vec3) -> bool {
        self.bounded
            .iter()
            .zip(&self.bounds)
            .any(|(t, b)| b.contains(p) && self.node_inside(&t.node, p, 0.0))
            || self
                .unbounded
                .iter()
                .any(|t| self.node_inside(&t.node, p, 0.0))
    }

    /// Sizes of the acceleration structures.
    pub fn accel_stats(&self) -> AccelStats {
        let mut s = AccelStats {
            scene_accel: self.accel.name(),
            scene_nodes: self.accel.node_count(),
            scene_bytes: self.accel.memory_bytes(),
            bounded: self.bounded.len(),
            unbounded: self.unbounded.len(),
            ..AccelStats::default()
        };
        let mut seen: Vec<*const MeshGeometry> = Vec::new();
        for l in &self.leaves {
            if let Geometry::Mesh(m) = &l.geometry {
                s.mesh_instances += 1;
                if !seen.contains(&Arc::as_ptr(m)) {
                    seen.push(Arc::as_ptr(m));
                    s.meshes += 1;
                    s.triangles += m.triangles.len();
                    s.mesh_bytes += m.accel.memory_bytes();
                }
            }
        }
        s
    }

    /// Number of top-level objects.
    pub fn object_count(&self) -> usize {
        self.bounded.len() + self.unbounded.len()
    }

    /// The nearest hit in `(t_min, t_max)` visible to rays of `kind`.
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64, kind: RayKind) -> Option<Hit> {
        self.intersect_in(ray, t_min, t_max, kind, &self.accel, |i| i)
    }

    /// [`World::intersect`] over a subset of the bounded top-level entries: those
    /// `accel` was built over, its item `k` being entry `subset[k]` (the others are
    /// answered by another structure, such as [`crate::flat::FlatSet`]).
    pub fn intersect_subset(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        kind: RayKind,
        accel: &SceneAccel,
        subset: &[u32],
    ) -> Option<Hit> {
        self.intersect_in(ray, t_min, t_max, kind, accel, |k| subset[k as usize])
    }

    #[inline(always)]
    fn intersect_in(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        kind: RayKind,
        accel: &SceneAccel,
        entry: impl Fn(u32) -> u32,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let visible = |f: &Flags| match kind {
            RayKind::Camera => !f.no_image,
            RayKind::Reflected => !f.no_reflection,
            RayKind::Transmitted => true,
            RayKind::Shadow => !f.no_shadow,
            RayKind::Photon => !f.no_shadow && !f.no_image,
        };
        for t in &self.unbounded {
            if !visible(&t.flags) {
                continue;
            }
            let tm = best.map_or(t_max, |b| b.t);
            if let Some(h) = self.node_first_hit(&t.node, ray, t_min, tm) {
                best = Some(h);
            }
        }
        let inv = Vec3::ONE.div_elem(ray.direction);
        let start = best.map_or(t_max, |b| b.t);
        let mut tested = self.unbounded.len() as u64;
        accel.for_each_candidate(ray, inv, t_min, start, |k| {
            tested += 1;
            let t = &self.bounded[entry(k) as usize];
            let tm = best.map_or(t_max, |b| b.t);
            if visible(&t.flags) {
                if let Some(h) = self.node_first_hit(&t.node, ray, t_min, tm) {
                    best = Some(h);
                    return h.t;
                }
            }
            tm
        });
        crate::accel::count_work(0, tested);
        best
    }

    /// Shadow query: `Some(true)` when an opaque surface lies in `(t_min, t_max)`,
    /// `Some(false)` when nothing does, `None` when only surfaces that may let light
    /// through were found (the caller then walks them in order).
    pub fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<bool> {
        let mut hint = NO_HINT;
        self.occluded_by(ray, t_min, t_max, &mut hint)
    }

    /// [`World::occluded`] with a shadow cache (POV-Ray's): `hint` names the object
    /// that blocked the last shadow ray of a series (or is [`NO_HINT`]); it is tested
    /// first, and updated to this ray's blocker.
    pub fn occluded_by(&self, ray: &Ray, t_min: f64, t_max: f64, hint: &mut u32) -> Option<bool> {
        let opaque_hit = |node: &Node| self.shadow_hit(node, ray, t_min, t_max);
        if let Some(t) = self.top(*hint) {
            if !t.flags.no_shadow && opaque_hit(&t.node) == Some(true) {
                return Some(true);
            }
        }
        let mut transparent = false;
        let mut blocker = NO_HINT;
        for (i, t) in self.unbounded.iter().enumerate() {
            if !t.flags.no_shadow {
                match opaque_hit(&t.node) {
                    Some(true) => {
                        *hint = i as u32 | UNBOUNDED_BIT;
                        return Some(true);
                    }
                    Some(false) => transparent = true,
                    None => {}
                }
            }
        }
        let inv = Vec3::ONE.div_elem(ray.direction);
        self.accel.for_each_candidate(ray, inv, t_min, t_max, |i| {
            if blocker != NO_HINT {
                return f64::NEG_INFINITY;
            }
            let t = &self.bounded[i as usize];
            if !t.flags.no_shadow {
                match opaque_hit(&t.node) {
                    Some(true) => {
                        blocker = i;
                        return f64::NEG_INFINITY;
                    }
                    Some(false) => transparent = true,
                    None => {}
                }
            }
            t_max
        });
        if blocker != NO_HINT {
            *hint = blocker;
            Some(true)
        } else if transparent {
            None
        } else {
            Some(false)
        }
    }

    /// Like [`World::occluded_by`] (without the cache hint) over the unbounded
    /// entries and the subset of bounded ones of [`World::intersect_subset`]:
    /// `Some(true)` when an opaque surface blocks the ray, `Some(false)` when
    /// nothing does, `None` when only surfaces that let light through were met.
    pub fn occluded_subset(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        accel: &SceneAccel,
        subset: &[u32],
    ) -> Option<bool> {
        let mut transparent = false;
        for t in &self.unbounded {
            if !t.flags.no_shadow {
                match self.shadow_hit(&t.node, ray, t_min, t_max) {
                    Some(true) => return Some(true),
                    Some(false) => transparent = true,
                    None => {}
                }
            }
        }
        let mut blocked = false;
        let inv = Vec3::ONE.div_elem(ray.direction);
        accel.for_each_candidate(ray, inv, t_min, t_max, |k| {
            let t = &self.bounded[subset[k as usize] as usize];
            if !t.flags.no_shadow {
                match self.shadow_hit(&t.node, ray, t_min, t_max) {
                    Some(true) => {
                        blocked = true;
                        return f64::NEG_INFINITY;
                    }
                    Some(false) => transparent = true,
                    None => {}
                }
            }
            t_max
        });
        if blocked {
            Some(true)
        } else if transparent {
            None
        } else {
            Some(false)
        }
    }

    /// The top-level objects that may block a segment from `apex` to a point of the
    /// convex quadrilateral `base` (corners in order), ignoring hits closer than
    /// `tolerance` to the apex: every other object misses all such segments. Ids as
    /// [`World::occluded_among`] takes them. `false` (and no list) when the volume
    /// is degenerate, the scene has too many objects for a scan to pay, or the list
    /// would be long; then trace against the whole world.
    pub fn shadow_candidates(
        &self,
        apex: Vec3,
        base: [Vec3; 4],
        tolerance: f64,
        out: &mut Vec<u32>,
    ) -> bool {
        // Up to this many objects are looked at one by one; more through the
        // scene's BVH.
        const MOST_OBJECTS: usize = 64;
        const MOST_CANDIDATES: usize = 48;
        out.clear();
        if self.bounded.len() > MOST_OBJECTS && !matches!(self.accel, SceneAccel::Bvh(_)) {
            return false;
        }
        let scale = base
            .iter()
            .chain(std::iter::once(&apex))
            .map(|q| q.abs().max_component())
            .fold(1.0f64, f64::max);
        let eps = 1e-9 * scale;
        // The pyramid's faces as (unit normal, point), normals pointing out.
        let centre = (base[0] + base[1] + base[2] + base[3]) * 0.25;
        let inner = (apex + centre) * 0.5;
        let mut planes = [(Vec3::ZERO, Vec3::ZERO); 5];
        for (i, plane) in planes.iter_mut().enumerate() {
            let (q, n) = if i < 4 {
                let (a, b) = (base[i], base[(i + 1) % 4]);
                (apex, (a - apex).cross(b - apex))
            } else {
                (base[0], (base[1] - base[0]).cross(base[2] - base[0]))
            };
            let len = n.length();
            if len.is_nan() || len <= 1e-12 * scale * scale || !len.is_finite() {
                return false;
            }
            let mut n = n / len;
            let side = n.dot(inner - q);
            if side.abs() <= eps {
                return false;
            }
            if side > 0.0 {
                n = -n;
            }
            *plane = (n, q);
        }
        // A box wholly outside one face's plane misses the pyramid.
        let outside = |b: &Bounds3| {
            let (c, h) = (b.centroid(), b.diagonal() * 0.5);
            planes.iter().any(|(n, q)| {
                n.dot(c - *q) - (n.x.abs() * h.x + n.y.abs() * h.y + n.z.abs() * h.z) > eps
            })
        };
        if self.bounded.len() > MOST_OBJECTS {
            // The order does not matter: any opaque candidate blocks. Nodes
            // are first tried against the pyramid's box (most are far off).
            let hull = base
                .iter()
                .fold(Bounds3::new(apex, apex), |b, q| b.include(*q));
            let (hlo, hhi) = (hull.min - Vec3::splat(eps), hull.max + Vec3::splat(eps));
            let mut over = false;
            let walked = self.accel.for_each_overlapping(
                |lo, hi| {
                    if (0..3).any(|a| lo[a] > hhi[a] || hi[a] < hlo[a]) {
                        return false;
                    }
                    let v = |a: &[f64; 3]| Vec3::new(a[0], a[1], a[2]);
                    !outside(&Bounds3::new(v(lo), v(hi)))
                },
                |i| {
                    if !outside(&self.bounds[i as usize])
                        && !self.bounded[i as usize].flags.no_shadow
                    {
                        out.push(i);
                        if out.len() > MOST_CANDIDATES {
                            over = true;
                            return false;
                        }
                    }
                    true
                },
            );
            if !walked || over {
                out.clear();
                return false;
            }
        } else {
            for (i, b) in self.bounds.iter().enumerate() {
                if !outside(b) && !self.bounded[i].flags.no_shadow {
                    out.push(i as u32);
                }
            }
        }
        for (i, t) in self.unbounded.iter().enumerate() {
            if t.flags.no_shadow || self.plane_misses(&t.node, apex, &base, tolerance, eps) {
                continue;
            }
            out.push(i as u32 | UNBOUNDED_BIT);
        }
        out.len() <= MOST_CANDIDATES
    }

    /// True when `node` is a still plane that no segment from `apex` to the convex
    /// hull of `base` crosses farther than `tolerance / 2` from the apex.
    fn plane_misses(
        &self,
        node: &Node,
        apex: Vec3,
        base: &[Vec3; 4],
        tolerance: f64,
        eps: f64,
    ) -> bool {
        let Node::Leaf(i) = node else { return false };
        let leaf = &self.leaves[*i as usize];
        let Geometry::Plane { normal, d } = &leaf.geometry else {
            return false;
        };
        let (n, q) = match &leaf.transform {
            None => (*normal, *normal * *d),
            Some(TimedTransform::Fixed(tf)) => (tf.normal(*normal), tf.point(*normal * *d)),
            Some(_) => return false,
        };
        let len = n.length();
        if len.is_nan() || len <= 0.0 || !len.is_finite() {
            return false;
        }
        let n = n / len;
        let sa = n.dot(apex - q);
        let sb = base.map(|b| n.dot(b - q));
        // The base wholly on one side...
        let sign = if sb.iter().all(|&v| v > eps) {
            1.0
        } else if sb.iter().all(|&v| v < -eps) {
            -1.0
        } else {
            return false;
        };
        if sa * sign > eps {
            // ...and the apex too: no segment crosses.
            return true;
        }
        // The apex on the plane or beyond: every segment crosses, at a point of the
        // polygon cut from the pyramid, whose farthest point from the apex lies on an
        // edge to a corner. Near enough, the shadow ray's tolerance skips it.
        base.iter()
            .zip(sb)
            .all(|(b, v)| sa.abs() / (sa.abs() + v.abs()) * (*b - apex).length() < 0.5 * tolerance)
    }

    /// [`World::occluded_by`] testing only the objects `candidates` (from
    /// [`World::shadow_candidates`]): the same answer for any ray inside the volume
    /// they were chosen for.
    pub fn occluded_among(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        candidates: &[u32],
        hint: &mut u32,
    ) -> Option<bool> {
        let mut transparent = false;
        let mut test = |id: u32| {
            let Some(t) = self.top(id) else { return false };
            match self.shadow_hit(&t.node, ray, t_min, t_max) {
                Some(true) => true,
                Some(false) => {
                    transparent = true;
                    false
                }
                None => false,
            }
        };
        if *hint != NO_HINT && candidates.contains(hint) && test(*hint) {
            return Some(true);
        }
        for &id in candidates {
            if id != *hint && test(id) {
                *hint = id;
                return Some(true);
            }
        }
        if transparent {
            None
        } else {
            Some(false)
        }
    }

    /// The top-level entry with shadow-cache id `id` (bounded index, or unbounded
    /// index with `UNBOUNDED_BIT`).
    fn top(&self, id: u32) -> Option<&TopLevel> {
        if id & UNBOUNDED_BIT != 0 {
            self.unbounded.get((id & !UNBOUNDED_BIT) as usize)
        } else {
            self.bounded.get(id as usize)
        }
    }

    /// What a shadow ray meets in `node`: `None` nothing, else whether the first
    /// surface is opaque.
    fn shadow_hit(&self, node: &Node, ray: &Ray, t_min: f64, t_max: f64) -> Option<bool> {
        self.node_first_hit(node, ray, t_min, t_max)
            .map(|h| self.material(&h).opaque)
    }

    fn node_first_hit(&self, node: &Node, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        match node {
            Node::Leaf(i) => {
                let leaf = &self.leaves[*i as usize];
                if leaf.clip.is_empty() {
                    let sh = match &leaf.transform {
                        None => leaf.geometry.first_hit(ray, t_min, t_max),
                        Some(tf) => {
                            let tf = tf.at(ray.time);
                            let r = Ray::new(
                                tf.inverse_point(ray.origin),
                                tf.inverse_vector(ray.direction),
                            );
                            leaf.geometry.first_hit(&r, t_min, t_max)
                        }
                    }?;
                    return Some(Hit {
                        t: sh.t,
                        leaf: *i,
                        shape_hit: sh,
                        time: ray.time,
                    });
                }
                self.nearest_of_all(node, ray, t_min, t_max)
            }
            // A union's first hit is its children's nearest first hit: no child
            // needs all its hits, and the bound shrinks as hits are found.
            Node::Csg {
                operation: CsgOperation::Union,
                children,
                clip,
                bounds,
                ..
            } if clip.is_empty() => {
                let (mut best, mut t_max) = (None, t_max);
                for (c, b) in children.iter().zip(bounds) {
                    if !segment_meets(b, ray, t_min, t_max) {
                        continue;
                    }
                    if let Some(h) = self.node_first_hit(c, ray, t_min, t_max) {
                        if h.t < t_max {
                            t_max = h.t;
                            best = Some(h);
                        }
                    }
                }
                best
            }
            Node::Csg { .. } => self.nearest_of_all(node, ray, t_min, t_max),
        }
    }

    /// The nearest hit of leaf `leaf` alone along `ray` in `(t_min, t_max)`,
    /// its clips applied.
    pub(crate) fn leaf_hit(&self, leaf: u32, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        self.node_first_hit(&Node::Leaf(leaf), ray, t_min, t_max)
    }

    fn nearest_of_all(&self, node: &Node, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        with_hits(|hits| {
            self.node_all_hits(node, ray, t_min, t_max, hits);
            hits.iter().copied().min_by(|a, b| a.t.total_cmp(&b.t))
        })
    }

    /// Every hit of a node (after CSG and clipping), appended.
    pub fn node_all_hits(
        &self,
        node: &Node,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        out: &mut Vec<Hit>,
    ) {
        let start = out.len();
        let clip = match node {
            Node::Leaf(i) => {
                let leaf = &self.leaves[*i as usize];
                let mut sink = LeafSink {
                    out,
                    leaf: *i,
                    time: ray.time,
                };
                match &leaf.transform {
                    None => leaf.geometry.all_hits(ray, t_min, t_max, &mut sink),
                    Some(tf) => {
                        let tf = tf.at(ray.time);
                        let r = Ray::new(
                            tf.inverse_point(ray.origin),
                            tf.inverse_vector(ray.direction),
                        );
                        leaf.geometry.all_hits(&r, t_min, t_max, &mut sink);
                    }
                }
                &leaf.clip
            }
            Node::Csg {
                operation,
                children,
                clip,
                bounds,
                ..
            } => {
                let meets: u64 = bounds
                    .iter()
                    .take(64)
                    .enumerate()
                    .filter(|(_, b)| segment_meets(b, ray, t_min, t_max))
                    .fold(0, |m, (i, _)| m | 1 << i);
                let all = if children.len() >= 64 {
                    u64::MAX
                } else {
                    (1u64 << children.len()) - 1
                };
                // An intersection's surface lies inside every child: a segment
                // that misses one child's box meets none of it.
                if *operation == CsgOperation::Intersection && children.len() <= 64 && meets != all
                {
                    return;
                }
                for (ci, c) in children.iter().enumerate() {
                    if ci < 64 && meets & (1 << ci) == 0 {
                        continue;
                    }
                    let from = out.len();
                    self.node_all_hits(c, ray, t_min, t_max, out);
                    if matches!(operation, CsgOperation::Union) {
                        continue;
                    }
                    // Keep hits by the insides of the other children.
                    let mut k = from;
                    for j in from..out.len() {
                        let p = ray.at(out[j].t);
                        let keep = match operation {
                            CsgOperation::Intersection => {
                                children.iter().zip(bounds).enumerate().all(|(oi, (o, b))| {
                                    oi == ci || (b.contains(p) && self.node_inside(o, p, ray.time))
                                })
                            }
                            _ => children.iter().zip(bounds).enumerate().all(|(oi, (o, b))| {
                                oi == ci || !b.contains(p) || !self.node_inside(o, p, ray.time)
                            }),
                        };
                        if keep {
                            out[k] = out[j];
                            k += 1;
                        }
                    }
                    out.truncate(k);
                }
                clip
            }
        };
        if !clip.is_empty() {
            let mut k = start;
            for j in start..out.len() {
                let p = ray.at(out[j].t);
                if clip.iter().all(|c| self.node_inside(c, p, ray.time)) {
                    out[k] = out[j];
                    k += 1;
                }
            }
            out.truncate(k);
        }
    }

    /// True when the world-space point is inside the node at `time`.
    pub fn node_inside(&self, node: &Node, p: Vec3, time: f64) -> bool {
        match node {
            Node::Leaf(i) => {
                let leaf = &self.leaves[*i as usize];
                let q = leaf
                    .transform
                    .as_ref()
                    .map_or(p, |t| t.at(time).inverse_point(p));
                let inside = leaf.geometry.inside(q) != leaf.inverse;
                inside && leaf.clip.iter().all(|c| self.node_inside(c, p, time))
            }
            Node::Csg {
                operation,
                children,
                inverse,
                clip,
                bounds,
            } => {
                // Outside a child's box is outside the child.
                let within =
                    |(c, b): (&Node, &Bounds3)| b.contains(p) && self.node_inside(c, p, time);
                let inside = match operation {
                    CsgOperation::Intersection => children.iter().zip(bounds).all(within),
                    _ => children.iter().zip(bounds).any(within),
                };
                (inside != *inverse) && clip.iter().all(|c| self.node_inside(c, p, time))
            }
        }
    }

    /// For a hit on a smooth triangle, the face's own (geometric) unit normal,
    /// world space, on the side of the interpolated one that [`World::normal`]
    /// gives; `None` elsewhere (there the two are the same).
    pub fn face_normal(&self, hit: &Hit) -> Option<Vec3> {
        let leaf = &self.leaves[hit.leaf as usize];
        let Geometry::Mesh(m) = &leaf.geometry else {
            return None;
        };
        if !matches!(
            m.normal_indices.get(hit.shape_hit.index as usize),
            Some(Some(_))
        ) {
            return None;
        }
        let [a, b, c] = m.triangles[hit.shape_hit.index as usize];
        let (a, b, c) = (
            m.vertices[a as usize],
            m.vertices[b as usize],
            m.vertices[c as usize],
        );
        let face = (b - a).cross(c - a);
        let n = match &leaf.transform {
            None => face,
            Some(tf) => tf.at(hit.time).normal(face),
        }
        .normalize();
        Some(if leaf.inverse { -n } else { n })
    }

    /// World-space unit normal at a hit (outward, flipped for `inverse`).
    pub fn normal(&self, hit: &Hit, point: Vec3) -> Vec3 {
        let leaf = &self.leaves[hit.leaf as usize];
        let n = match &leaf.transform {
            None => leaf.geometry.normal(point, &hit.shape_hit),
            Some(tf) => {
                let tf = tf.at(hit.time);
                tf.normal(
                    leaf.geometry
                        .normal(tf.inverse_point(point), &hit.shape_hit),
                )
            }
        };
        let n = n.normalize();
        if leaf.inverse {
            -n
        } else {
            n
        }
    }

    /// The surface's `(u, v)` at `point` (world space) of `hit` for
    /// `uv_mapping`, as POV-Ray gives them ([`Geometry::uv_mapping`]).
    pub fn uv(&self, hit: &Hit, point: Vec3) -> (f64, f64) {
        let leaf = &self.leaves[hit.leaf as usize];
        let p = match &leaf.transform {
            None => point,
            Some(tf) => tf.at(hit.time).inverse_point(point),
        };
        leaf.geometry.uv_mapping(p, point, &hit.shape_hit)
    }

    /// [`World::uv`] where `material` needs it (uv mapping), `None` elsewhere.
    pub fn uv_for(&self, material: &Material, hit: &Hit, point: Vec3) -> Option<(f64, f64)> {
        material.reads_uv.then(|| self.uv(hit, point))
    }

    /// The material at a hit.
    pub fn material(&self, hit: &Hit) -> &Material {
        let leaf = &self.leaves[hit.leaf as usize];
        let m = leaf
            .triangle_materials
            .get(hit.shape_hit.index as usize)
            .copied()
            .filter(|&m| m != u32::MAX)
            .unwrap_or(leaf.material);
        &self.materials[m as usize]
    }
}

/// Collects a leaf's shape hits as scene hits, without a temporary list.
struct LeafSink<'a> {
    out: &'a mut Vec<Hit>,
    leaf: u32,
    time: f64,
}

impl HitSink for LeafSink<'_> {
    #[inline]
    fn push(&mut self, hit: ShapeHit) {
        self.out.push(Hit {
            t: hit.t,
            leaf: self.leaf,
            shape_hit: hit,
            time: self.time,
        });
    }
}

/// The box of an intersection, as POV-Ray bounds one: the children's boxes
/// met, where an axis-aligned plane bounds its half-space and a quadric
/// (without mixed terms) is bounded within the box of the others, so that an
/// intersection of planes and infinite quadrics (a capped cylinder, a piece of
/// a hyperboloid) gets a finite box. As POV-Ray keeps such a box through later
/// rotations, the same is done in each quadric's own frame too.
fn intersection_bounds<'a>(leaves: &[Leaf], children: impl Iterator<Item = &'a Node>) -> Bounds3 {
    let mut members = Vec::new();
    for c in children {
        push_member(leaves, c, &mut members);
    }
    meet_bounds(&members)
}

/// What an intersection or a clipped leaf is the meet of, for its box.
enum Member {
    /// A world-space box.
    Box(Bounds3),
    /// The half-space `n·(p − q) < 0`.
    Plane { n: Vec3, q: Vec3 },
    /// The inside of a quadric (world-space matrix) and the frame it was made in.
    Quadric(Box<([[f64; 4]; 4], luz_math::Transform)>),
}

/// `node` as members: an unclipped still plane as its half-space (the other
/// one when inverse), an unclipped still quadric as its inside, anything else
/// as its box.
fn push_member(leaves: &[Leaf], node: &Node, out: &mut Vec<Member>) {
    if let Node::Leaf(i) = node {
        let l = &leaves[*i as usize];
        if let (true, Some(tf)) = (l.clip.is_empty(), l.still_transform()) {
            if let Geometry::Plane { normal, d } = &l.geometry {
                let n = tf.normal(*normal);
                out.push(Member::Plane {
                    n: if l.inverse { -n } else { n },
                    q: tf.point(*normal * *d),
                });
                return;
            }
            if let Some(q) = leaf_quadric(l) {
                out.push(Member::Quadric(Box::new((q, tf))));
            }
        }
    }
    out.push(Member::Box(node_bounds(leaves, node)));
}

/// The box of the meet of `members`: found in world space and in each
/// quadric's own frame (where its planes may be axis-aligned), the smallest.
fn meet_bounds(members: &[Member]) -> Bounds3 {
    let mut b = bounds_in_frame(members, None);
    for m in members {
        if let Member::Quadric(qf) = m {
            if !qf.1.is_identity() {
                b = b.intersect(&bounds_in_frame(members, Some(&qf.1)));
            }
        }
    }
    b
}

/// [`meet_bounds`] worked out in `frame` (world space when `None`), as a
/// world-space box.
fn bounds_in_frame(members: &[Member], frame: Option<&luz_math::Transform>) -> Bounds3 {
    let mut b = Bounds3::INFINITE;
    let mut quadrics = Vec::new();
    for m in members {
        match (m, frame) {
            (Member::Box(bx), None) => b = b.intersect(bx),
            (Member::Box(bx), Some(f)) => {
                if bx.is_finite() {
                    b = b.intersect(&bx.transformed(&f.inverted()));
                }
            }
            (Member::Plane { n, q }, None) => b = b.intersect(&half_space_bounds(*n, *q)),
            (Member::Plane { n, q }, Some(f)) => {
                b = b.intersect(&half_space_bounds(
                    f.transpose_vector(*n),
                    f.inverse_point(*q),
                ));
            }
            (Member::Quadric(qf), None) => quadrics.push(qf.0),
            (Member::Quadric(qf), Some(f)) => quadrics.push(pull_quadric(
                &qf.0,
                [f.vector(Vec3::X), f.vector(Vec3::Y), f.vector(Vec3::Z)],
                f.point(Vec3::ZERO),
            )),
        }
    }
    let b = tighten(&quadrics, b);
    match frame {
        None => b,
        Some(f) if b.is_finite() => padded(b.transformed(f)),
        Some(_) => Bounds3::INFINITE,
    }
}

/// `b` met with each quadric's box within it; twice, as each can tighten the
/// others.
fn tighten(quadrics: &[[[f64; 4]; 4]], mut b: Bounds3) -> Bounds3 {
    for _ in 0..2 {
        for q in quadrics {
            b = b.intersect(&padded(quadric_bounds(q, &b)));
        }
    }
    b
}

/// The world-space matrix of a still leaf that is a quadric (not inverse).
fn leaf_quadric(l: &Leaf) -> Option<[[f64; 4]; 4]> {
    let Geometry::Poly(p) = &l.geometry else {
        return None;
    };
    if l.inverse {
        return None;
    }
    let tf = l.still_transform()?;
    let inv = |e: Vec3| tf.inverse_vector(e);
    Some(pull_quadric(
        &p.quadric_matrix()?,
        [inv(Vec3::X), inv(Vec3::Y), inv(Vec3::Z)],
        tf.inverse_point(Vec3::ZERO),
    ))
}

/// The box of a member of a clip list: what lies inside it and on its surface.
fn member_bounds(leaves: &[Leaf], node: &Node) -> Bounds3 {
    let mut members = Vec::new();
    push_member(leaves, node, &mut members);
    meet_bounds(&members)
}

/// The box of the half-space `n·(p − q) < 0` when `n` lies along an axis
/// (infinite otherwise).
fn half_space_bounds(n: Vec3, q: Vec3) -> Bounds3 {
    let mut b = Bounds3::INFINITE;
    let scale = n.x.abs().max(n.y.abs()).max(n.z.abs());
    let along: Vec<usize> = (0..3).filter(|&a| n[a].abs() > 1e-12 * scale).collect();
    if let [a] = along[..] {
        if n[a] > 0.0 {
            b.max[a] = q[a];
        } else {
            b.min[a] = q[a];
        }
    }
    b
}

/// The quadric `[p 1] q [p 1]ᵀ` seen through the affine map `p ↦ A p + o`
/// (`A` by its columns): `Tᵀ q T`, `T` the map's 4 × 4 matrix.
fn pull_quadric(q: &[[f64; 4]; 4], columns: [Vec3; 3], o: Vec3) -> [[f64; 4]; 4] {
    let mut t = [[0.0f64; 4]; 4];
    for (j, c) in columns.iter().enumerate() {
        for i in 0..3 {
            t[i][j] = c[i];
        }
    }
    for i in 0..3 {
        t[i][3] = o[i];
    }
    t[3][3] = 1.0;
    let mut w = [[0.0f64; 4]; 4];
    for (a, row) in w.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            let mut sum = 0.0;
            for i in 0..4 {
                for j in 0..4 {
                    sum += t[i][a] * q[i][j] * t[j][b];
                }
            }
            *v = sum;
        }
    }
    w
}

/// The box of the part of a quadric's inside `[p 1] q [p 1]ᵀ ≤ 0` within
/// `clip`, when the quadric has no mixed terms: each axis from the extreme of
/// its own term that the other axes allow (POV-Ray's bounding of quadrics in
/// intersections, for every form at once); `clip` itself otherwise.
fn quadric_bounds(q: &[[f64; 4]; 4], clip: &Bounds3) -> Bounds3 {
    let scale = q.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return *clip;
    }
    let small = |v: f64| v.abs() <= 1e-12 * scale;
    if !(small(q[0][1]) && small(q[0][2]) && small(q[1][2])) {
        return *clip;
    }
    // P = Σ a_k (x_k − c_k)² + Σ l_k x_k + j, with l_k only where a_k = 0.
    let mut a = [0.0f64; 3];
    let mut l = [0.0f64; 3];
    let mut c = [0.0f64; 3];
    let mut j = q[3][3];
    for k in 0..3 {
        let (ak, lk) = (q[k][k], 2.0 * q[k][3]);
        if small(ak) {
            l[k] = lk;
        } else {
            a[k] = ak;
            c[k] = -lk / (2.0 * ak);
            j -= ak * c[k] * c[k];
        }
    }
    // The least of a u² + l u over [lo, hi] (−∞ where it has none).
    let least = |a: f64, l: f64, lo: f64, hi: f64| -> f64 {
        if a > 0.0 {
            let u = 0.0f64.clamp(lo, hi);
            a * u * u
        } else if a < 0.0 {
            if lo.is_finite() && hi.is_finite() {
                a * lo.abs().max(hi.abs()).powi(2)
            } else {
                f64::NEG_INFINITY
            }
        } else if l > 0.0 {
            l * lo
        } else if l < 0.0 {
            l * hi
        } else {
            0.0
        }
    };
    let mut out = *clip;
    for k in 0..3 {
        // The most a_k u_k² + l_k u_k may be: −j − the least of the others.
        let mut most = -j;
        for i in (0..3).filter(|&i| i != k) {
            most -= least(a[i], l[i], clip.min[i] - c[i], clip.max[i] - c[i]);
        }
        if most.is_nan() || most == f64::INFINITY {
            continue;
        }
        if a[k] > 0.0 {
            let r = (most.max(0.0) / a[k]).sqrt();
            out.min[k] = out.min[k].max(c[k] - r);
            out.max[k] = out.max[k].min(c[k] + r);
        } else if a[k] == 0.0 && l[k] > 0.0 {
            out.max[k] = out.max[k].min(most / l[k]);
        } else if a[k] == 0.0 && l[k] < 0.0 {
            out.min[k] = out.min[k].max(most / l[k]);
        }
    }
    out
}

fn node_bounds(leaves: &[Leaf], node: &Node) -> Bounds3 {
    let (b, clip) = match node {
        Node::Leaf(i) => {
            let l = &leaves[*i as usize];
            if l.inverse {
                return Bounds3::INFINITE;
            }
            let ob = l.geometry.bounds();
            let mut b = match &l.transform {
                None => ob,
                Some(t) => t.bound(&ob),
            };
            // A clipped quadric is bounded with its clips as an intersection is.
            if !l.clip.is_empty() {
                if let (Some(q), Some(frame)) = (leaf_quadric(l), l.still_transform()) {
                    let mut members = vec![Member::Quadric(Box::new((q, frame))), Member::Box(b)];
                    for c in &l.clip {
                        push_member(leaves, c, &mut members);
                    }
                    b = meet_bounds(&members);
                }
            }
            (b, &l.clip)
        }
        Node::Csg {
            operation,
            children,
            inverse,
            clip,
            ..
        } => {
            if *inverse {
                return Bounds3::INFINITE;
            }
            let b = match operation {
                // Clips are members of the intersection too.
                CsgOperation::Intersection => {
                    intersection_bounds(leaves, children.iter().chain(clip))
                }
                _ => children
                    .iter()
                    .map(|c| node_bounds(leaves, c))
                    .fold(Bounds3::EMPTY, |a, c| a.union(&c)),
            };
            (b, clip)
        }
    };
    let mut b = b;
    for c in clip {
        b = b.intersect(&member_bounds(leaves, c));
    }
    if b.is_empty() && !b.min.is_finite() {
        return Bounds3::EMPTY;
    }
    b
}

impl Builder {
    fn flatten_top(
        &mut self,
        o: &Object,
        parent: &TimedTransform,
        inh: &Inherited,
        flags: Flags,
        out: &mut Vec<TopLevel>,
    ) {
        // A plain union at the top level is just its children.
        if let Shape::Csg {
            operation: CsgOperation::Union,
            children,
        } = &o.shape
        {
            if !o.inverse && o.clipped_by.is_empty() {
                let tf = placement(o, parent);
                let inh = self.inherit(o, &tf, inh);
                for c in children {
                    // A child's own visibility flags add to the union's.
                    let own = Flags {
                        no_shadow: flags.no_shadow || c.no_shadow,
                        no_image: flags.no_image || c.no_image,
                        no_reflection: flags.no_reflection || c.no_reflection,
                        hollow: flags.hollow || c.hollow,
                        // POV-Ray's split_union: the union's photon flags go to
                        // each child that says none of its own.
                        photons: if c.photons.is_unset() {
                            flags.photons
                        } else {
                            c.photons
                        },
                    };
                    self.flatten_top(c, &tf, &inh, own, out);
                }
                return;
            }
        }
        if let Some(node) = self.flatten(o, parent, inh, false) {
            out.push(TopLevel { node, flags });
        }
    }

    fn inherit(&mut self, o: &Object, tf: &TimedTransform, inh: &Inherited) -> Inherited {
        let texture = match &o.texture {
            Some(t) => Some((t.clone(), tf.clone())),
            None => inh.texture.clone(),
        };
        let interior_texture = match &o.interior_texture {
            Some(t) => Some((t.clone(), tf.clone())),
            None => inh.interior_texture.clone(),
        };
        let interior = match &o.interior {
            Some(i) => {
                self.next_interior += 1;
                Some((i.clone(), self.next_interior))
            }
            None => inh.interior.clone(),
        };
        let interior_space = if o.interior.is_some() {
            tf.clone()
        } else {
            inh.interior_space.clone()
        };
        Inherited {
            texture,
            interior_texture,
            interior,
            interior_space,
            hollow: inh.hollow || o.hollow,
            photons: if o.photons.is_unset() {
                inh.photons
            } else {
                o.photons
            },
            light_groups: if o.light_groups.is_empty() {
                inh.light_groups.clone()
            } else {
                let mut g = inh.light_groups.clone();
                g.extend(
                    o.light_groups
                        .iter()
                        .filter(|x| !inh.light_groups.contains(x)),
                );
                g
            },
            global_lights: o.global_lights.unwrap_or(inh.global_lights),
            double_illuminate: inh.double_illuminate || o.double_illuminate,
        }
    }

    fn flatten(
        &mut self,
        o: &Object,
        parent: &TimedTransform,
        inh: &Inherited,
        invert: bool,
    ) -> Option<Node> {
        let tf = placement(o, parent);
        let mut inh = self.inherit(o, &tf, inh);
        let inverse = o.inverse != invert;
        if inh.interior.is_none() {
            // Every object has an interior; children of one CSG share it.
            self.next_interior += 1;
            inh.interior = Some((Interior::default(), self.next_interior));
        }
        let clip: Vec<Node> = o
            .clipped_by
            .iter()
            .filter_map(|c| self.flatten(c, &tf, &inh, false))
            .collect();
        match &o.shape {
            Shape::Csg {
                operation,
                children,
            } => {
                let (op, mut nodes) = match operation {
                    CsgOperation::Difference => {
                        let mut v = Vec::new();
                        for (i, c) in children.iter().enumerate() {
                            v.extend(self.flatten(c, &tf, &inh, i > 0));
                        }
                        (CsgOperation::Intersection, v)
                    }
                    op => (
                        *op,
                        children
                            .iter()
                            .filter_map(|c| self.flatten(c, &tf, &inh, false))
                            .collect(),
                    ),
                };
                if nodes.is_empty() {
                    return None;
                }
                if nodes.len() == 1 && clip.is_empty() && !inverse {
                    return nodes.pop();
                }
                let bounds = nodes
                    .iter()
                    .map(|c| padded(node_bounds(&self.leaves, c)))
                    .collect();
                Some(Node::Csg {
                    operation: op,
                    children: nodes,
                    inverse,
                    clip,
                    bounds,
                })
            }
            Shape::Empty => None,
            shape => {
                // A patch is flat enough by its size where it is placed.
                let placed = (!tf.is_moving()).then(|| tf.at(0.0).into_owned());
                let (geometry, tri_textures) =
                    build_geometry(shape, &self.accel, &mut self.meshes, placed.as_ref())?;
                let material = match shape {
                    Shape::Blob(b) if !b.textures.is_empty() => {
                        self.blob_material(b, &inh, &tf, o.texture.is_some())
                    }
                    _ => self.material(&inh),
                };
                let triangle_materials = match tri_textures {
                    Some((per_tri, textures)) => {
                        let ids: Vec<u32> = textures
                            .iter()
                            .map(|t| {
                                let m =
                                    Builder::new_material(&inh, Arc::new(t.clone()), tf.clone());
                                self.materials.push(m);
                                (self.materials.len() - 1) as u32
                            })
                            .collect();
                        per_tri
                            .iter()
                            .map(|t| {
                                t.map_or(u32::MAX, |i| {
                                    ids.get(i as usize).copied().unwrap_or(u32::MAX)
                                })
                            })
                            .collect()
                    }
                    None => Vec::new(),
                };
                let transform = (!tf.is_identity()).then_some(tf);
                self.leaves.push(Leaf {
                    geometry,
                    transform,
                    material,
                    triangle_materials,
                    inverse,
                    clip,
                });
                Some(Node::Leaf((self.leaves.len() - 1) as u32))
            }
        }
    }

    fn material(&mut self, inh: &Inherited) -> u32 {
        let (texture, texture_space) = inh
            .texture
            .clone()
            .unwrap_or_else(|| (self.default_texture.clone(), TimedTransform::default()));
        let m = Builder::new_material(inh, texture, texture_space);
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }

    /// The material of a blob whose components have textures of their own:
    /// its texture (`own` when the blob's, else inherited or the default)
    /// and theirs, blended by the components' fields in the blob's space
    /// (placed by `tf`; an inherited texture is moved into it as the blob
    /// stands at its first key).
    fn blob_material(
        &mut self,
        b: &Arc<luz_scene::BlobData>,
        inh: &Inherited,
        tf: &TimedTransform,
        own: bool,
    ) -> u32 {
        let (texture, space) = inh
            .texture
            .clone()
            .unwrap_or_else(|| (self.default_texture.clone(), TimedTransform::default()));
        let mut base = (*texture).clone();
        if !own {
            let blob_from_space = space.at(0.0).then(&tf.at(0.0).inverted());
            luz_scene::transform_texture(&mut base, &blob_from_space);
        }
        let entries = std::iter::once(base)
            .chain(b.textures.iter().cloned())
            .map(|t| (0.0, t))
            .collect();
        let blended = Texture {
            pattern: Some(Arc::new(luz_scene::TexturePattern {
                pattern: luz_scene::PatternPigment::new(
                    luz_scene::Pattern::Average,
                    luz_scene::Blend::List(Vec::new()),
                ),
                entries,
                blob: Some(b.clone()),
            })),
            ..Texture::default()
        };
        let m = Builder::new_material(inh, Arc::new(blended), tf.clone());
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }

    /// The material of `texture` placed by `texture_space`, with what else
    /// the object has or inherits.
    fn new_material(
        inh: &Inherited,
        texture: Arc<Texture>,
        texture_space: TimedTransform,
    ) -> Material {
        let (interior, interior_id) = inh.interior.clone().unwrap_or((Interior::default(), 0));
        let inner = inh.interior_texture.as_ref().map(|(t, _)| &**t);
        Material {
            interior_texture: inh.interior_texture.clone(),
            opaque: texture_is_opaque(&texture),
            reads_surface: texture_reads_surface(&texture)
                || inner.is_some_and(texture_reads_surface),
            reads_uv: texture_reads_uv(&texture) || inner.is_some_and(texture_reads_uv),
            texture,
            texture_space,
            interior,
            interior_id,
            media_space: inh.interior_space.clone(),
            hollow: inh.hollow,
            photons: inh.photons,
            light_groups: inh.light_groups.clone(),
            global_lights: inh.global_lights,
            double_illuminate: inh.double_illuminate,
        }
    }
}

/// world_from_object of `o` inside a parent placed by `parent`: the object's
/// transform, its motions, then the parent's.
fn placement(o: &Object, parent: &TimedTransform) -> TimedTransform {
    o.timed_transform().then_timed(parent)
}

type TriangleTextures = (Vec<Option<u32>>, Vec<Texture>);

/// Meshes built so far, by the scene data they came from: a declared mesh used
/// many times is stored and accelerated once, each use an instance (POV-Ray does
/// the same).
type MeshCache = Vec<(Arc<MeshData>, Arc<MeshGeometry>)>;

fn build_geometry(
    shape: &Shape,
    accel: &str,
    cache: &mut MeshCache,
    placed: Option<&luz_math::Transform>,
) -> Option<(Geometry, Option<TriangleTextures>)> {
    let g = match shape {
        Shape::Sphere { center, radius } => Geometry::Sphere {
            center: *center,
            radius: *radius,
        },
        Shape::Plane { normal, distance } => Geometry::Plane {
            normal: *normal,
            d: *distance,
        },
        Shape::Box { min, max } => Geometry::Box {
            min: *min,
            max: *max,
        },
        Shape::Cone {
            base,
            base_radius,
            cap,
            cap_radius,
            open,
        } => {
            let axis = *cap - *base;
            let length = axis.length();
            if length == 0.0 {
                return None;
            }
            Geometry::Cone {
                base: *base,
                axis: axis / length,
                length,
                base_radius: *base_radius,
                cap_radius: *cap_radius,
                open: *open,
            }
        }
        Shape::Disc {
            center,
            normal,
            radius,
            hole_radius,
        } => Geometry::Disc {
            center: *center,
            normal: normal.normalize(),
            radius2: radius * radius,
            hole2: hole_radius * hole_radius,
        },
        Shape::Torus { major, minor } => Geometry::Torus {
            major: *major,
            minor: *minor,
        },
        Shape::Polygon { loops } => Geometry::Polygon(Box::new(PolygonGeometry::new(loops)?)),
        Shape::Poly(p) => Geometry::Poly(Box::new(crate::shapes::PolyGeometry::new(p)?)),
        Shape::Superellipsoid { e, n } => Geometry::Superellipsoid { e: *e, n: *n },
        Shape::Sweep(d) => Geometry::Sweep(Box::new(crate::shapes::SweepGeometry::new(d)?)),
        Shape::Lathe(p) => Geometry::Lathe(Box::new(crate::shapes::LatheGeometry::new(p)?)),
        Shape::Sor(d) => Geometry::Sor(Box::new(crate::shapes::SorGeometry::new(d)?)),
        Shape::Ovus {
            bottom,
            top,
            distance,
            radius,
        } => Geometry::Ovus(Box::new(crate::shapes::OvusGeometry::new(
            *bottom, *top, *distance, *radius,
        )?)),
        Shape::Lemon {
            apex,
            apex_radius,
            base,
            base_radius,
            inner_radius,
            open,
        } => Geometry::Lemon(Box::new(crate::shapes::LemonGeometry::new(
            *apex,
            *apex_radius,
            *base,
            *base_radius,
            *inner_radius,
            *open,
        )?)),
        Shape::BicubicPatch(d) => {
            Geometry::BicubicPatch(Box::new(crate::shapes::BicubicGeometry::new(d, placed)?))
        }
        Shape::SphereSweep(d) => {
            Geometry::SphereSweep(Box::new(crate::shapes::SphereSweepGeometry::new(d)?))
        }
        Shape::Blob(b) => Geometry::Blob(Box::new(crate::shapes::BlobGeometry::new(b)?)),
        Shape::HeightField(d) => {
            // Built once for the data: trace() on a height field and the scene
            // holding it share one triangle accelerator.
            use crate::shapes::HeightFieldGeometry as G;
            let built = d.prepared.get_or_init(|| {
                Arc::new(G::new(d).map(Arc::new)) as Arc<dyn std::any::Any + Send + Sync>
            });
            Geometry::HeightField(built.downcast_ref::<Option<Arc<G>>>()?.clone()?)
        }
        Shape::Isosurface(d) => {
            Geometry::Isosurface(Box::new(crate::shapes::IsosurfaceGeometry::new(d)?))
        }
        Shape::Parametric(d) => {
            Geometry::Parametric(Box::new(crate::shapes::ParametricGeometry::new(d)?))
        }
        Shape::Julia(d) => Geometry::Julia(Box::new(crate::shapes::JuliaGeometry::new(d)?)),
        Shape::Mesh(m) => {
            if m.triangles.is_empty() {
                return None;
            }
            let has_tex = m.triangle_textures.iter().any(|t| t.is_some());
            let textures = has_tex.then(|| (m.triangle_textures.clone(), m.textures.clone()));
            if let Some((_, g)) = cache.iter().find(|(d, _)| Arc::ptr_eq(d, m)) {
                return Some((Geometry::Mesh(g.clone()), textures));
            }
            let tri_mesh = crate::accel::TriangleMesh {
                positions: m
                    .vertices
                    .iter()
                    .map(|v| [v.x as f32, v.y as f32, v.z as f32])
                    .collect(),
                indices: m.triangles.clone(),
            };
            let accel = crate::accel::build(accel, &tri_mesh)
                .unwrap_or_else(|| Box::new(crate::accel::bvh::TriangleBvh::build(&tri_mesh)));
            let bounds = m
                .triangles
                .iter()
                .flatten()
                .fold(Bounds3::EMPTY, |b, &i| b.include(m.vertices[i as usize]));
            let geom = Arc::new(MeshGeometry {
                vertices: m.vertices.clone(),
                normals: m.normals.clone(),
                triangles: m.triangles.clone(),
                normal_indices: m.normal_indices.clone(),
                uvs: m.uvs.clone(),
                uv_indices: m.uv_indices.clone(),
                tri_mesh,
                accel,
                bounds,
                inside_vector: m.inside_vector,
            });
            cache.push((m.clone(), geom.clone()));
            return Some((Geometry::Mesh(geom), textures));
        }
        Shape::Csg { .. } | Shape::Empty => return None,
    };
    Some((g, None))
}

#[cfg(test)]
mod tests {
    use super::*;
    use luz_math::Transform;
    use luz_scene::{Object, Scene, Shape};

    fn sphere(c: Vec3, r: f64) -> Object {
        Object::new(Shape::Sphere {
            center: c,
            radius: r,
        })
    }

    /// Worlds made of one height field share its triangle accelerator:
    /// built once (trace() on a height field, then the scene holding it,
    /// built it twice before).
    #[test]
    fn worlds_of_one_height_field_share_its_geometry() {
        let data = Arc::new(luz_scene::HeightFieldData {
            columns: 4,
            rows: 3,
            heights: (0..12u16).map(|i| i * 1000).collect(),
            water_level: 0.0,
            smooth: false,
            prepared: Default::default(),
        });
        let hf = Object::new(Shape::HeightField(data.clone()));
        let (a, b) = (World::single(&hf), World::single(&hf));
        let ray = Ray::new(Vec3::new(0.5, 5.0, 0.5), Vec3::new(0.0, -1.0, 0.0));
        let t = |w: &World| {
            w.intersect(&ray, 1e-9, f64::INFINITY, RayKind::Camera)
                .map(|h| h.t)
        };
        assert!(t(&a).is_some());
        assert_eq!(t(&a), t(&b));
        let built = data.prepared.get().expect("built on first use");
        let g = built
            .downcast_ref::<Option<Arc<crate::shapes::HeightFieldGeometry>>>()
            .and_then(|g| g.clone())
            .expect("a height field of 4 x 3 points");
        // The cache's, each world's, and this one.
        assert_eq!(Arc::strong_count(&g), 4);
        // A copy of the data starts without one.
        assert!((*data).clone().prepared.get().is_none());
    }

    fn world_of(objects: Vec<Object>) -> World {
        let scene = Scene {
            objects,
            ..Scene::default()
        };
        World::build(&scene)
    }

    fn first_t(w: &World, o: Vec3, d: Vec3) -> Option<f64> {
        w.intersect(&Ray::new(o, d), 1e-9, f64::INFINITY, RayKind::Camera)
            .map(|h| h.t)
    }

    fn csg(op: CsgOperation, children: Vec<Object>) -> Object {
        Object::new(Shape::Csg {
            operation: op,
            children: children.into_iter().map(Arc::new).collect(),
        })
    }

    /// Every hit of `node` and whether `p` is inside it, by the definitions
    /// alone: no boxes, no shortcuts (what the culled CSG must agree with).
    fn naive_hits(w: &World, node: &Node, ray: &Ray, out: &mut Vec<f64>) {
        match node {
            Node::Leaf(_) => {
                let mut hits = Vec::new();
                w.node_all_hits(node, ray, 1e-9, f64::INFINITY, &mut hits);
                out.extend(hits.iter().map(|h| h.t));
            }
            Node::Csg {
                operation,
                children,
                ..
            } => {
                for (ci, c) in children.iter().enumerate() {
                    let mut mine = Vec::new();
                    naive_hits(w, c, ray, &mut mine);
                    mine.retain(|&t| {
                        let p = ray.at(t);
                        children.iter().enumerate().all(|(oi, o)| {
                            oi == ci
                                || match operation {
                                    CsgOperation::Union => true,
                                    CsgOperation::Intersection => naive_inside(w, o, p),
                                    _ => !naive_inside(w, o, p),
                                }
                        })
                    });
                    out.extend(mine);
                }
            }
        }
    }

    fn naive_inside(w: &World, node: &Node, p: Vec3) -> bool {
        match node {
            Node::Leaf(_) => w.node_inside(node, p, 0.0),
            Node::Csg {
                operation,
                children,
                inverse,
                ..
            } => {
                let inside = match operation {
                    CsgOperation::Intersection => children.iter().all(|c| naive_inside(w, c, p)),
                    _ => children.iter().any(|c| naive_inside(w, c, p)),
                };
                inside != *inverse
            }
        }
    }

    /// CSG with its children's boxes (rays and points outside a child's box
    /// skip it, an intersection stops at a box missed, a union takes its
    /// children's first hits) finds exactly the hits, first hits and insides of
    /// the definitions, on random rays through nested unions, intersections,
    /// differences and merges of spheres and boxes.
    #[test]
    fn csg_box_culling_changes_no_hit() {
        let mut rng = crate::sampling::SampleRng::from_seed(5);
        let mut r = move |a: f64, b: f64| a + (b - a) * rng.next_f64();
        let leaf = |r: &mut dyn FnMut(f64, f64) -> f64, k: usize| -> Object {
            let c = Vec3::new(r(-2.0, 2.0), r(-2.0, 2.0), r(-2.0, 2.0));
            if k.is_multiple_of(2) {
                sphere(c, r(0.3, 1.2))
            } else {
                let h = Vec3::new(r(0.2, 1.0), r(0.2, 1.0), r(0.2, 1.0));
                Object::new(Shape::Box {
                    min: c - h,
                    max: c + h,
                })
            }
        };
        let ops = [
            CsgOperation::Union,
            CsgOperation::Intersection,
            CsgOperation::Difference,
            CsgOperation::Merge,
        ];
        let mut checked = 0;
        for case in 0..40 {
            let inner: Vec<Object> = (0..3)
                .map(|i| {
                    let kids = (0..3).map(|j| leaf(&mut r, case + i + j)).collect();
                    csg(ops[(case + i) % 4], kids)
                })
                .collect();
            let mut kids = inner;
            kids.push(leaf(&mut r, case));
            // Under an intersection or difference, so that the top is not flattened.
            let top = csg(ops[1 + case % 3], kids);
            let w = world_of(vec![top]);
            // An intersection whose children's boxes do not meet is dropped whole.
            let Some(t) = w.bounded.first().or(w.unbounded.first()) else {
                continue;
            };
            let node = &t.node;
            for _ in 0..200 {
                let o = Vec3::new(r(-6.0, 6.0), r(-6.0, 6.0), -8.0);
                let d = (Vec3::new(r(-2.5, 2.5), r(-2.5, 2.5), 0.0) - o).normalize();
                let ray = Ray::new(o, d);
                let mut want = Vec::new();
                naive_hits(&w, node, &ray, &mut want);
                want.sort_by(f64::total_cmp);
                let mut got: Vec<f64> = Vec::new();
                let mut hits = Vec::new();
                w.node_all_hits(node, &ray, 1e-9, f64::INFINITY, &mut hits);
                got.extend(hits.iter().map(|h| h.t));
                got.sort_by(f64::total_cmp);
                assert_eq!(got, want, "case {case}");
                let first = w
                    .node_first_hit(node, &ray, 1e-9, f64::INFINITY)
                    .map(|h| h.t);
                assert_eq!(first, want.first().copied(), "case {case}");
                checked += usize::from(!want.is_empty());
                let p = Vec3::new(r(-3.0, 3.0), r(-3.0, 3.0), r(-3.0, 3.0));
                assert_eq!(w.node_inside(node, p, 0.0), naive_inside(&w, node, p));
            }
        }
        assert!(checked > 1000, "only {checked} rays hit");
    }

    /// POV-Ray's bounding of intersections: axis-aligned planes bound their
    /// half-space and quadrics without mixed terms (after their transforms) are
    /// bounded within the others' box; the box holds every hit and inside
    /// point of the intersection, and is the analytic one.
    #[test]
    fn intersections_of_planes_and_quadrics_get_finite_boxes() {
        use luz_scene::{PolyData, PolyTerm};
        let quadric = |terms: &[([u8; 3], f64)]| {
            Object::new(Shape::Poly(Arc::new(PolyData {
                order: 2,
                terms: terms
                    .iter()
                    .map(|&(powers, c)| PolyTerm { powers, c })
                    .collect(),
                sturm: false,
            })))
        };
        let plane = |n: Vec3, d: f64| {
            Object::new(Shape::Plane {
                normal: n,
                distance: d,
            })
        };
        // x² + z² − y² − 1 < 0 (a hyperboloid of one sheet), −1 < y < 2.
        let hyper = quadric(&[
            ([2, 0, 0], 1.0),
            ([0, 0, 2], 1.0),
            ([0, 2, 0], -1.0),
            ([0, 0, 0], -1.0),
        ]);
        let caps = [plane(Vec3::Y, 2.0), plane(-Vec3::Y, 1.0)];
        let mut cases = vec![(
            csg(
                CsgOperation::Intersection,
                vec![hyper.clone(), caps[0].clone(), caps[1].clone()],
            ),
            Some(Bounds3::new(
                Vec3::new(-5f64.sqrt(), -1.0, -5f64.sqrt()),
                Vec3::new(5f64.sqrt(), 2.0, 5f64.sqrt()),
            )),
        )];
        // A cylinder along y, scaled and moved, between two planes moved with it.
        let mut cyl = quadric(&[([2, 0, 0], 1.0), ([0, 0, 2], 1.0), ([0, 0, 0], -1.0)]);
        let tf = Transform::scale(Vec3::new(2.0, 1.0, 0.5))
            .unwrap()
            .then(&Transform::translate(Vec3::new(3.0, 1.0, -2.0)));
        cyl.transform = tf;
        let mut cut = caps.clone();
        for c in &mut cut {
            c.transform = tf;
        }
        cases.push((
            csg(
                CsgOperation::Intersection,
                vec![cyl, cut[0].clone(), cut[1].clone()],
            ),
            Some(Bounds3::new(
                Vec3::new(1.0, 0.0, -2.5),
                Vec3::new(5.0, 3.0, -1.5),
            )),
        ));
        // Turned about z: mixed terms, so no finite box in x (POV-Ray's rule).
        let mut turned = hyper.clone();
        turned.transform = Transform::rotate_degrees(Vec3::new(0.0, 0.0, 30.0));
        cases.push((
            csg(
                CsgOperation::Intersection,
                vec![turned, caps[0].clone(), caps[1].clone()],
            ),
            None,
        ));
        // The capped cylinder turned whole: bounded in its own frame (as POV-Ray
        // keeps a box through a rotation), the box of the turned box.
        let turn = Transform::rotate_degrees(Vec3::new(0.0, 0.0, 30.0));
        let mut whole = cases[1].0.clone();
        whole.transform = turn;
        let (lo, hi) = (Vec3::new(1.0, 0.0, -2.5), Vec3::new(5.0, 3.0, -1.5));
        let corners = (0..8).map(|c| {
            turn.point(Vec3::new(
                if c & 1 == 0 { lo.x } else { hi.x },
                if c & 2 == 0 { lo.y } else { hi.y },
                if c & 4 == 0 { lo.z } else { hi.z },
            ))
        });
        let turned_box = corners.fold(Bounds3::EMPTY, |b, p| b.include(p));
        cases.push((whole, Some(turned_box)));
        let mut rng = crate::sampling::SampleRng::from_seed(9);
        for (k, (object, want)) in cases.into_iter().enumerate() {
            let w = world_of(vec![object]);
            let t = w.bounded.first().or(w.unbounded.first()).unwrap();
            let b = node_bounds(&w.leaves, &t.node);
            match want {
                Some(want) => {
                    for a in 0..3 {
                        assert!((b.min[a] - want.min[a]).abs() < 1e-4, "case {k}: {b:?}");
                        assert!((b.max[a] - want.max[a]).abs() < 1e-4, "case {k}: {b:?}");
                    }
                }
                None => assert!(
                    !b.min.x.is_finite() && b.min.y > -1.0 - 1e-4,
                    "case {k}: {b:?}"
                ),
            }
            let mut r = |lo: f64, hi: f64| lo + (hi - lo) * rng.next_f64();
            for _ in 0..20_000 {
                let p = Vec3::new(r(-8.0, 8.0), r(-4.0, 5.0), r(-8.0, 8.0));
                if w.node_inside(&t.node, p, 0.0) {
                    assert!(b.contains(p), "case {k}: {p:?} inside, out of {b:?}");
                }
                let o = Vec3::new(r(-8.0, 8.0), r(-4.0, 5.0), -20.0);
                let ray = Ray::new(o, (p - o).normalize());
                let mut hits = Vec::new();
                w.node_all_hits(&t.node, &ray, 1e-9, f64::INFINITY, &mut hits);
                for h in hits {
                    let q = ray.at(h.t);
                    // Within rounding (the accelerators grow every box by a margin).
                    assert!(padded(b).contains(q), "case {k}: hit {q:?} out of {b:?}");
                }
            }
        }
    }

    #[test]
    fn csg_difference_intersection_merge() {
        // Two unit spheres at x = -0.5 and x = 0.5.
        let a = sphere(Vec3::new(-0.5, 0.0, 0.0), 1.0);
        let b = sphere(Vec3::new(0.5, 0.0, 0.0), 1.0);
        let from_left = Vec3::new(-5.0, 0.0, 0.0);
        // Intersection: the lens from x = -0.5 to 0.5.
        let w = world_of(vec![csg(
            CsgOperation::Intersection,
            vec![a.clone(), b.clone()],
        )]);
        assert!((first_t(&w, from_left, Vec3::X).unwrap() - 4.5).abs() < 1e-9);
        let Node::Csg { .. } = &w.bounded[0].node else {
            panic!("not csg")
        };
        assert!(w.node_inside(&w.bounded[0].node, Vec3::ZERO, 0.0));
        assert!(!w.node_inside(&w.bounded[0].node, Vec3::new(-1.0, 0.0, 0.0), 0.0));
        // Difference a - b: from the left we hit a at -1.5; from the right, the cavity wall at -0.5.
        let w = world_of(vec![csg(
            CsgOperation::Difference,
            vec![a.clone(), b.clone()],
        )]);
        assert!((first_t(&w, from_left, Vec3::X).unwrap() - 3.5).abs() < 1e-9);
        assert!((first_t(&w, Vec3::new(5.0, 0.0, 0.0), -Vec3::X).unwrap() - 5.5).abs() < 1e-9);
        assert!(w.node_inside(&w.bounded[0].node, Vec3::new(-1.0, 0.0, 0.0), 0.0));
        assert!(!w.node_inside(&w.bounded[0].node, Vec3::ZERO, 0.0));
        // Merge: no inner surfaces; a ray from the centre exits at x = 1.5 only.
        let w = world_of(vec![csg(CsgOperation::Merge, vec![a.clone(), b.clone()])]);
        assert!((first_t(&w, Vec3::ZERO, Vec3::X).unwrap() - 1.5).abs() < 1e-9);
        // Union keeps the inner surface at x = 0.5 (the left sphere's wall).
        let w = world_of(vec![csg(CsgOperation::Union, vec![a, b])]);
        assert!((first_t(&w, Vec3::ZERO, Vec3::X).unwrap() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn inverse_and_clipping() {
        let mut s = sphere(Vec3::ZERO, 1.0);
        s.inverse = true;
        let w = world_of(vec![s]);
        assert!(w.node_inside(&w.unbounded[0].node, Vec3::new(2.0, 0.0, 0.0), 0.0));
        // A sphere clipped by the plane y < 0 keeps only its lower half.
        let mut s = sphere(Vec3::ZERO, 1.0);
        s.clipped_by.push(Object::new(Shape::Plane {
            normal: Vec3::Y,
            distance: 0.0,
        }));
        let w = world_of(vec![s]);
        assert!(
            first_t(&w, Vec3::new(0.0, 0.5, -5.0), Vec3::Z).is_none(),
            "upper half is clipped"
        );
        assert!(first_t(&w, Vec3::new(0.0, -0.5, -5.0), Vec3::Z).is_some());
    }

    #[test]
    fn patches_and_sweeps_clip_transform_and_combine() {
        use luz_scene::{BicubicPatchData, SphereSweepData, SweepSpline};
        // A flat patch over [0, 3]² in z = 0, moved to z = 2 and doubled.
        let points =
            std::array::from_fn(|i| std::array::from_fn(|j| Vec3::new(i as f64, j as f64, 0.0)));
        let mut patch = Object::new(Shape::BicubicPatch(Arc::new(BicubicPatchData {
            points,
            patch_type: 1,
            u_steps: 2,
            v_steps: 2,
            flatness: 0.0,
            uv_vectors: [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)],
        })));
        patch.transform = Transform::scale(Vec3::splat(2.0))
            .unwrap()
            .then(&Transform::translate(Vec3::new(0.0, 0.0, 2.0)));
        let w = world_of(vec![patch.clone()]);
        let t = first_t(&w, Vec3::new(5.0, 5.0, -3.0), Vec3::Z).unwrap();
        assert!((t - 5.0).abs() < 1e-9, "{t}");
        assert!(first_t(&w, Vec3::new(6.5, 1.0, -3.0), Vec3::Z).is_none());
        // Clipped by x < 3 (object space x < 1.5): the part beyond is gone.
        patch.clipped_by.push(Object::new(Shape::Plane {
            normal: Vec3::X,
            distance: 1.5,
        }));
        let w = world_of(vec![patch.clone()]);
        assert!(first_t(&w, Vec3::new(2.0, 1.0, -3.0), Vec3::Z).is_some());
        assert!(first_t(&w, Vec3::new(4.0, 1.0, -3.0), Vec3::Z).is_none());
        // A capsule along x, less a box over x > 0: the cut face is at x = 0.
        let sweep = Object::new(Shape::SphereSweep(Arc::new(SphereSweepData {
            spline: SweepSpline::Linear,
            spheres: vec![
                (Vec3::new(-2.0, 0.0, 0.0), 0.5),
                (Vec3::new(2.0, 0.0, 0.0), 0.5),
            ],
            tolerance: 1e-6,
        })));
        let w = world_of(vec![csg(
            CsgOperation::Difference,
            vec![
                sweep.clone(),
                Object::new(Shape::Box {
                    min: Vec3::new(0.0, -2.0, -2.0),
                    max: Vec3::new(4.0, 2.0, 2.0),
                }),
            ],
        )]);
        let t = first_t(&w, Vec3::new(5.0, 0.1, 0.0), -Vec3::X).unwrap();
        assert!((t - 5.0).abs() < 1e-9, "{t}");
        let t = first_t(&w, Vec3::new(-5.0, 0.1, 0.0), Vec3::X).unwrap();
        assert!((t - (3.0 - (0.25f64 - 0.01).sqrt())).abs() < 1e-9, "{t}");
        assert!(w.inside(Vec3::new(-1.0, 0.2, 0.0)) && !w.inside(Vec3::new(1.0, 0.2, 0.0)));
        // Scaled along y: the tube's radius there doubles.
        let mut tall = sweep;
        tall.transform = Transform::scale(Vec3::new(1.0, 2.0, 1.0)).unwrap();
        let w = world_of(vec![tall]);
        let t = first_t(&w, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).unwrap();
        assert!((t - 4.0).abs() < 1e-9, "{t}");
    }

    #[test]
    fn transformed_objects_and_normals() {
        let mut s = sphere(Vec3::ZERO, 1.0);
        s.transform = Transform::scale(Vec3::new(2.0, 1.0, 1.0))
            .unwrap()
            .then(&Transform::translate(Vec3::new(0.0, 0.0, 3.0)));
        let w = world_of(vec![s]);
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 3.0), Vec3::X);
        let h = w
            .intersect(&ray, 1e-9, f64::INFINITY, RayKind::Camera)
            .unwrap();
        assert!((h.t - 3.0).abs() < 1e-9);
        let n = w.normal(&h, ray.at(h.t));
        assert!((n - (-Vec3::X)).length() < 1e-9);
    }

    #[test]
    fn a_declared_mesh_is_stored_once_and_instanced() {
        // A closed tetrahedron used 60 times with different transforms.
        let data = Arc::new(MeshData {
            vertices: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            ..MeshData::default()
        });
        let place = |i: usize, m: Arc<MeshData>| {
            let mut o = Object::new(Shape::Mesh(m));
            o.transform =
                Transform::rotate_degrees(Vec3::new(i as f64 * 7.0, i as f64 * 13.0, 0.0)).then(
                    &Transform::translate(Vec3::new(
                        (i % 8) as f64 * 2.0 - 8.0,
                        (i / 8) as f64 * 2.0 - 8.0,
                        0.0,
                    )),
                );
            o
        };
        let shared = world_of((0..60).map(|i| place(i, data.clone())).collect());
        let copies = world_of(
            (0..60)
                .map(|i| place(i, Arc::new((*data).clone())))
                .collect(),
        );
        let s = shared.accel_stats();
        assert_eq!((s.meshes, s.mesh_instances, s.triangles), (1, 60, 4));
        let c = copies.accel_stats();
        assert_eq!((c.meshes, c.mesh_instances, c.triangles), (60, 60, 240));
        // Instances are hit where separate copies are.
        let mut hits = 0;
        for i in 0..4000 {
            let x = (i % 80) as f64 * 0.2 - 8.0;
            let y = (i / 80) as f64 * 0.2 - 8.0;
            let o = Vec3::new(x + 0.013, y + 0.007, -5.0);
            let d = Vec3::new(0.01, -0.02, 1.0).normalize();
            let a = first_t(&shared, o, d);
            assert_eq!(a, first_t(&copies, o, d));
            hits += usize::from(a.is_some());
        }
        assert!(hits > 100, "{hits}");
    }

    #[test]
    fn every_accelerated_hit_equals_brute_force() {
        // Random spheres and boxes; the BVH's nearest hit equals a linear scan.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut objects = Vec::new();
        for i in 0..200 {
            let c = Vec3::new(
                rnd() * 20.0 - 10.0,
                rnd() * 20.0 - 10.0,
                rnd() * 20.0 - 10.0,
            );
            objects.push(if i % 2 == 0 {
                sphere(c, 0.2 + rnd())
            } else {
                Object::new(Shape::Box {
                    min: c,
                    max: c + Vec3::new(rnd(), rnd(), rnd()) + Vec3::splat(0.1),
                })
            });
        }
        let w = world_of(objects);
        for _ in 0..2000 {
            let o = Vec3::new(
                rnd() * 30.0 - 15.0,
                rnd() * 30.0 - 15.0,
                rnd() * 30.0 - 15.0,
            );
            let d = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
            let ray = Ray::new(o, d);
            let fast = w
                .intersect(&ray, 1e-9, f64::INFINITY, RayKind::Camera)
                .map(|h| h.t);
            let slow = w
                .bounded
                .iter()
                .filter_map(|t| w.node_first_hit(&t.node, &ray, 1e-9, f64::INFINITY))
                .map(|h| h.t)
                .min_by(f64::total_cmp);
            assert_eq!(fast, slow);
        }
    }
}

#[cfg(test)]
mod mesh_tests {
    use super::*;
    use luz_scene::{MeshData, Object, Scene, Shape};

    fn mesh_world(m: MeshData) -> World {
        World::build(&Scene {
            objects: vec![Object::new(Shape::Mesh(Arc::new(m)))],
            ..Scene::default()
        })
    }

    fn hit(w: &World, o: Vec3, d: Vec3) -> Option<Hit> {
        w.intersect(&Ray::new(o, d), 1e-9, f64::INFINITY, RayKind::Camera)
    }

    #[test]
    fn no_ray_leaks_through_a_shared_edge() {
        // A unit square of two triangles sharing the diagonal from (0,0) to (1,1).
        let m = MeshData {
            vertices: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            normal_indices: vec![None, None],
            triangle_textures: vec![None, None],
            ..MeshData::default()
        };
        let w = mesh_world(m);
        for i in 0..=1000 {
            let s = i as f64 / 1000.0;
            // Exactly on the diagonal, and on the outer edges and vertices.
            for p in [
                Vec3::new(s, s, -1.0),
                Vec3::new(s, 0.0, -1.0),
                Vec3::new(1.0, s, -1.0),
            ] {
                let h = hit(&w, p, Vec3::Z).unwrap_or_else(|| panic!("leak at {p:?}"));
                assert!((h.t - 1.0).abs() < 1e-12);
            }
        }
        assert!(hit(&w, Vec3::new(1.0 + 1e-9, 0.5, -1.0), Vec3::Z).is_none());
    }

    #[test]
    fn smooth_normals_interpolate_and_closed_meshes_have_an_inside() {
        // A tetrahedron with per-vertex normals pointing away from its centre.
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let c = Vec3::splat(0.25);
        let normals: Vec<Vec3> = v.iter().map(|p| (*p - c).normalize()).collect();
        let tris = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let m = MeshData {
            vertices: v,
            normals,
            normal_indices: tris.iter().map(|t| Some(*t)).collect(),
            triangle_textures: vec![None; 4],
            triangles: tris,
            inside_vector: Some(Vec3::new(0.3, 0.7, 0.2)),
            ..MeshData::default()
        };
        let w = mesh_world(m);
        assert!(w.inside(Vec3::splat(0.2)));
        assert!(!w.inside(Vec3::splat(0.5)));
        // At a vertex the smooth normal is that vertex's normal.
        let ray = Ray::new(
            Vec3::new(1.0, 0.0, -1.0) + Vec3::new(-1e-7, 1e-7, 0.0),
            Vec3::Z,
        );
        let h = w
            .intersect(&ray, 1e-9, f64::INFINITY, RayKind::Camera)
            .unwrap();
        let n = w.normal(&h, ray.at(h.t));
        let want = (Vec3::new(1.0, 0.0, 0.0) - c).normalize();
        assert!((n - want).length() < 1e-5, "{n:?} vs {want:?}");
    }
}

#[cfg(test)]
mod scene_accel_tests {
    use super::*;
    use crate::object_accel::SplitMix;
    use luz_math::Transform;
    use luz_scene::{Color, MeshData, Object, Pigment, Scene, Shape};

    fn v(rng: &mut SplitMix, r: f64) -> Vec3 {
        Vec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r))
    }

    fn csg(op: CsgOperation, children: Vec<Object>) -> Object {
        Object::new(Shape::Csg {
            operation: op,
            children: children.into_iter().map(Arc::new).collect(),
        })
    }

    fn sphere(c: Vec3, r: f64) -> Object {
        Object::new(Shape::Sphere {
            center: c,
            radius: r,
        })
    }

    fn cube(c: Vec3, h: Vec3) -> Object {
        Object::new(Shape::Box {
            min: c - h,
            max: c + h,
        })
    }

    /// A shape of kind `kind % 13` around the origin, about 1 across.
    fn random_shape(rng: &mut SplitMix, kind: usize) -> Object {
        let size = |rng: &mut SplitMix| rng.range(0.2, 1.2);
        match kind % 13 {
            0 => sphere(v(rng, 0.3), size(rng)),
            1 => cube(v(rng, 0.3), Vec3::new(size(rng), size(rng), size(rng))),
            2 | 3 => {
                let base = v(rng, 1.0);
                let r = size(rng) * 0.5;
                Object::new(Shape::Cone {
                    base,
                    base_radius: r,
                    cap: base + v(rng, 1.5),
                    cap_radius: if kind % 13 == 2 { r } else { size(rng) * 0.3 },
                    open: rng.below(2) == 0,
                })
            }
            4 => {
                let radius = size(rng);
                Object::new(Shape::Disc {
                    center: v(rng, 0.3),
                    normal: rng.direction(),
                    radius,
                    hole_radius: if rng.below(2) == 0 { 0.0 } else { radius * 0.4 },
                })
            }
            5 => {
                let major = size(rng);
                Object::new(Shape::Torus {
                    major,
                    minor: major * rng.range(0.1, 0.5),
                })
            }
            6 => {
                // A square with a square hole, in the plane z = 0.
                let (a, b) = (size(rng), size(rng) * 0.4);
                let square = |s: f64| {
                    vec![
                        Vec3::new(-s, -s, 0.0),
                        Vec3::new(s, -s, 0.0),
                        Vec3::new(s, s, 0.0),
                        Vec3::new(-s, s, 0.0),
                    ]
                };
                Object::new(Shape::Polygon {
                    loops: vec![square(a), square(b)],
                })
            }
            7 => {
                // A closed tetrahedron, or an open soup of triangles.
                let vertices: Vec<Vec3> = (0..6).map(|_| v(rng, 1.0)).collect();
                let closed = rng.below(2) == 0;
                let triangles: Vec<[u32; 3]> = if closed {
                    vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
                } else {
                    vec![[0, 1, 2], [3, 4, 5], [1, 3, 5], [0, 4, 2]]
                };
                let n = triangles.len();
                Object::new(Shape::Mesh(Arc::new(MeshData {
                    vertices,
                    triangles,
                    normal_indices: vec![None; n],
                    triangle_textures: vec![None; n],
                    inside_vector: closed.then_some(Vec3::new(0.3, 0.7, 0.2)),
                    ..MeshData::default()
                })))
            }
            8 => {
                // A union kept as a node (clipped), or flattened (plain).
                let mut u = csg(
                    CsgOperation::Union,
                    vec![
                        sphere(v(rng, 0.5), size(rng)),
                        cube(v(rng, 0.5), Vec3::splat(0.5)),
                    ],
                );
                if rng.below(2) == 0 {
                    u.clipped_by.push(sphere(Vec3::ZERO, 1.2));
                }
                u
            }
            9 => csg(
                CsgOperation::Intersection,
                vec![cube(Vec3::ZERO, Vec3::splat(0.8)), sphere(v(rng, 0.3), 1.0)],
            ),
            10 => csg(
                CsgOperation::Difference,
                vec![cube(Vec3::ZERO, Vec3::splat(0.8)), sphere(v(rng, 0.6), 0.7)],
            ),
            11 => csg(
                CsgOperation::Merge,
                vec![sphere(v(rng, 0.4), 0.7), sphere(v(rng, 0.4), 0.7)],
            ),
            _ => {
                let mut s = sphere(Vec3::ZERO, 1.0);
                s.clipped_by.push(if rng.below(2) == 0 {
                    cube(v(rng, 0.5), Vec3::splat(0.7))
                } else {
                    Object::new(Shape::Plane {
                        normal: rng.direction(),
                        distance: rng.range(-0.5, 0.5),
                    })
                });
                s
            }
        }
    }

    /// A few hundred objects of every kind in a 20-unit cube, half of them
    /// rotated and scaled, with random flags and some see-through textures;
    /// also a plane and an inverted sphere. Returns the scene and the world
    /// boxes of the untransformed `box` objects.
    fn random_scene(rng: &mut SplitMix, n: usize) -> (Scene, Vec<Bounds3>) {
        let mut objects = Vec::new();
        let mut boxes = Vec::new();
        for i in 0..n {
            let mut o = random_shape(rng, i);
            let at = Transform::translate(v(rng, 10.0));
            o.transform = if i % 2 == 0 {
                at
            } else {
                Transform::rotate_degrees(v(rng, 180.0))
                    .then(
                        &Transform::scale(Vec3::new(
                            rng.range(0.3, 2.0),
                            rng.range(0.3, 2.0),
                            rng.range(0.3, 2.0),
                        ))
                        .unwrap(),
                    )
                    .then(&at)
            };
            if let (Shape::Box { min, max }, 0) = (&o.shape, i % 2) {
                boxes.push(Bounds3::new(
                    o.transform.point(*min),
                    o.transform.point(*max),
                ));
            }
            o.no_shadow = rng.below(6) == 0;
            o.no_image = rng.below(6) == 0;
            o.no_reflection = rng.below(6) == 0;
            if rng.below(4) == 0 {
                o.texture = Some(Arc::new(Texture {
                    pigment: Pigment::Solid(Color {
                        rgb: Vec3::ONE,
                        filter: 0.6,
                        transmit: 0.0,
                    }),
                    ..Texture::default()
                }));
            }
            objects.push(o);
        }
        objects.push(Object::new(Shape::Plane {
            normal: Vec3::Y,
            distance: -11.0,
        }));
        let mut inv = sphere(Vec3::new(3.0, 2.0, 1.0), 0.5);
        inv.inverse = true;
        objects.push(inv);
        let scene = Scene {
            objects,
            ..Scene::default()
        };
        (scene, boxes)
    }

    /// Rays from anywhere, from inside object bounds, along the axes, in the
    /// planes of box faces and of bounds' faces, along their edges.
    fn random_rays(rng: &mut SplitMix, w: &World, boxes: &[Bounds3], n: usize) -> Vec<Ray> {
        let bounds: Vec<Bounds3> = w
            .bounded
            .iter()
            .map(|t| node_bounds(&w.leaves, &t.node))
            .collect();
        (0..n)
            .map(|i| {
                let b = if i % 2 == 0 {
                    boxes[rng.below(boxes.len())]
                } else {
                    bounds[rng.below(bounds.len())]
                };
                match i % 7 {
                    0 => Ray::new(v(rng, 14.0), rng.direction()),
                    1 => Ray::new(rng.point_in(&b), rng.direction()),
                    2 => Ray::new(rng.point_in(&b), rng.axis_direction()),
                    3 | 4 => {
                        // In a face plane, moving within it.
                        let (o, d) = rng.in_face_plane(&b);
                        Ray::new(o, d)
                    }
                    5 => {
                        // Along an edge.
                        let a = rng.below(3);
                        let mut o = if rng.below(2) == 0 { b.min } else { b.max };
                        o[(a + 1) % 3] = b.max[(a + 1) % 3];
                        o[a] -= 30.0;
                        let mut d = Vec3::new(rng.zero(), rng.zero(), rng.zero());
                        d[a] = 1.0;
                        Ray::new(o, d)
                    }
                    _ => Ray::new(v(rng, 14.0), rng.axis_direction()),
                }
            })
            .collect()
    }

    #[test]
    fn every_scene_accelerator_equals_none_on_every_shape() {
        let mut rng = SplitMix(2024);
        let kinds = [
            RayKind::Camera,
            RayKind::Reflected,
            RayKind::Transmitted,
            RayKind::Shadow,
        ];
        for n in [40, 300] {
            let (scene, boxes) = random_scene(&mut rng, n);
            let reference = World::build_with(&scene, "none");
            assert_eq!(reference.accel_stats().scene_accel, "none");
            assert!(
                reference.bounded.len() > n * 9 / 10,
                "{}",
                reference.bounded.len()
            );
            assert_eq!(reference.unbounded.len(), 2);
            let worlds: Vec<World> = ["bvh", "grid", "kdtree"]
                .iter()
                .map(|a| World::build_with(&scene, a))
                .collect();
            let rays = random_rays(&mut rng, &reference, &boxes, 6000);
            let mut hits = 0;
            for (i, ray) in rays.iter().enumerate() {
                let kind = kinds[i % 4];
                let (t_min, t_max) = match i % 5 {
                    0 => (1e-9, rng.range(0.5, 25.0)),
                    1 => (rng.range(0.0, 10.0), f64::INFINITY),
                    _ => (1e-9, f64::INFINITY),
                };
                let key = |h: Option<Hit>| h.map(|h| (h.t, h.leaf));
                let want = key(reference.intersect(ray, t_min, t_max, kind));
                hits += usize::from(want.is_some());
                let occ = reference.occluded(ray, t_min, t_max);
                for w in &worlds {
                    let name = w.accel.name();
                    assert_eq!(
                        key(w.intersect(ray, t_min, t_max, kind)),
                        want,
                        "{name}: ray {i} {ray:?} ({t_min}, {t_max}) {kind:?}"
                    );
                    assert_eq!(
                        w.occluded(ray, t_min, t_max),
                        occ,
                        "{name}: shadow ray {i} {ray:?} ({t_min}, {t_max})"
                    );
                }
            }
            // The rays see the scene (the test is not vacuous).
            assert!(hits > rays.len() / 4, "{hits}");
        }
    }

    fn random_motion(rng: &mut SplitMix) -> Arc<luz_math::Motion> {
        let keys: Vec<(f64, Transform)> = (0..2 + rng.below(2))
            .map(|k| {
                let tf = Transform::scale(Vec3::new(
                    rng.range(0.7, 1.4),
                    rng.range(0.7, 1.4),
                    rng.range(0.7, 1.4),
                ))
                .unwrap()
                .then(&Transform::rotate_degrees(v(rng, 60.0)))
                .then(&Transform::translate(v(rng, 2.0)));
                (k as f64 * 0.5, tf)
            })
            .collect();
        Arc::new(luz_math::Motion::new(&keys).unwrap())
    }

    /// `scene` with every motion replaced by its transform at `time`.
    fn still_at(objects: &[Object], time: f64) -> Vec<Object> {
        objects
            .iter()
            .map(|o| {
                let mut s = o.clone();
                let moved = s.timed_transform().at(time).into_owned();
                s.motions.clear();
                s.transform = moved;
                if let Shape::Csg { children, .. } = &mut s.shape {
                    let plain: Vec<Object> = children.iter().map(|c| (**c).clone()).collect();
                    *children = still_at(&plain, time).into_iter().map(Arc::new).collect();
                }
                s.clipped_by = still_at(&s.clipped_by, time);
                s
            })
            .collect()
    }

    #[test]
    fn moving_objects_at_a_moment_are_the_still_objects_at_that_moment() {
        // Every shape kind, CSG (with moving children too), clipped and meshes,
        // under keyframed motion: at any time, every query on the moving world
        // answers exactly as on a still world built at that time.
        let mut rng = SplitMix(77);
        let (mut scene, _) = random_scene(&mut rng, 120);
        for (i, o) in scene.objects.iter_mut().enumerate() {
            if i % 4 != 3 {
                o.motions
                    .push((random_motion(&mut rng), Transform::IDENTITY));
            }
            if i % 7 == 0 && !o.motions.is_empty() {
                // Two motions, with transformations after each.
                o.motions[0].1 = Transform::rotate_degrees(v(&mut rng, 90.0));
                let m = random_motion(&mut rng);
                o.motions.push((m, Transform::translate(v(&mut rng, 1.0))));
            }
            if let Shape::Csg { children, .. } = &mut o.shape {
                if i % 3 == 0 {
                    Arc::make_mut(&mut children[0])
                        .motions
                        .push((random_motion(&mut rng), Transform::IDENTITY));
                }
            }
        }
        let moving: Vec<World> = ["bvh", "grid", "none"]
            .iter()
            .map(|a| World::build_with(&scene, a))
            .collect();
        let boxes: Vec<Bounds3> = moving[2]
            .bounded
            .iter()
            .map(|t| node_bounds(&moving[2].leaves, &t.node))
            .collect();
        let (mut hits, mut inside) = (0, 0);
        for step in 0..8 {
            let time = -0.2 + 1.4 * step as f64 / 7.0 + rng.range(0.0, 0.05);
            let still = World::build_with(
                &Scene {
                    objects: still_at(&scene.objects, time),
                    ..Scene::default()
                },
                "none",
            );
            for ray in random_rays(&mut rng, &still, &boxes, 800) {
                let ray = Ray::at_time(ray.origin, ray.direction, time);
                let want = still.intersect(&ray, 1e-9, f64::INFINITY, RayKind::Camera);
                let occ = still.occluded(&ray, 1e-9, 30.0);
                for w in &moving {
                    let got = w.intersect(&ray, 1e-9, f64::INFINITY, RayKind::Camera);
                    // The same up to rounding: the still world multiplies a CSG
                    // child's matrices in another order.
                    let same = match (got, want) {
                        (Some(g), Some(h)) => {
                            g.leaf == h.leaf && (g.t - h.t).abs() <= 1e-9 * (1.0 + h.t)
                        }
                        (None, None) => true,
                        _ => false,
                    };
                    assert!(
                        same,
                        "{} at {time}: {ray:?}: {:?} vs {:?}",
                        w.accel.name(),
                        got.map(|h| (h.t, h.leaf)),
                        want.map(|h| (h.t, h.leaf))
                    );
                    assert_eq!(w.occluded(&ray, 1e-9, 30.0), occ);
                    if let (Some(g), Some(h)) = (got, want) {
                        let p = ray.at(h.t);
                        assert!((w.normal(&g, p) - still.normal(&h, p)).length() < 1e-9);
                        let (_, tg) = w.material(&g).texture_at(p, time, false);
                        let (_, th) = still.material(&h).texture_at(p, time, false);
                        assert!((tg - th).length() < 1e-9 * (1.0 + th.length()));
                    }
                }
                hits += usize::from(want.is_some());
                // Inside tests (CSG and clipping use them): how many objects hold q.
                // (Objects whose still bounds are empty are left out of the still
                // world; they hold no point.)
                let q = ray.at(rng.range(0.0, 5.0));
                let holding = |w: &World, time: f64| {
                    w.bounded
                        .iter()
                        .chain(&w.unbounded)
                        .filter(|t| w.node_inside(&t.node, q, time))
                        .count()
                };
                let n = holding(&still, 0.0);
                inside += n;
                assert_eq!(holding(&moving[0], time), n, "{q:?} at {time}");
            }
        }
        assert!(hits > 8 * 800 / 4 && inside > 100, "{hits} {inside}");
    }

    #[test]
    fn camera_interiors_are_taken_when_the_shutter_opens() {
        // A glass ball that reaches the camera (at the origin) at time 1.
        let mut ball = sphere(Vec3::ZERO, 1.0);
        ball.interior = Some(Interior {
            ior: 1.5,
            ..Interior::default()
        });
        ball.motions.push((
            Arc::new(
                luz_math::Motion::new(&[
                    (0.0, Transform::translate(Vec3::new(10.0, 0.0, 0.0))),
                    (1.0, Transform::IDENTITY),
                ])
                .unwrap(),
            ),
            Transform::IDENTITY,
        ));
        let mut scene = Scene {
            objects: vec![ball],
            ..Scene::default()
        };
        for (shutter, inside) in [
            (None, false),
            (Some((0.0, 0.0)), false),
            (Some((1.0, 1.0)), true),
        ] {
            scene.camera.shutter = shutter;
            let w = World::build(&scene);
            assert_eq!(!w.camera_interiors.is_empty(), inside, "{shutter:?}");
        }
    }

    #[test]
    fn shadow_candidates_lose_no_blocker() {
        // 40 objects are looked at one by one.
        shadow_candidates_lose_no_blocker_among(40, 100);
    }

    #[test]
    fn shadow_candidates_through_the_bvh_lose_no_blocker() {
        // More than 64 are found through the scene's BVH.
        shadow_candidates_lose_no_blocker_among(120, 30);
    }

    fn shadow_candidates_lose_no_blocker_among(objects: usize, least_lists: usize) {
        // Pyramids from random points (some on the floor plane y = -11) to random
        // light rectangles: rays from the apex to any point of the base are blocked
        // (or not) exactly as when tracing against the whole world.
        let mut rng = SplitMix(31);
        let (mut scene, _) = random_scene(&mut rng, objects);
        for o in scene.objects[..objects].iter_mut().step_by(5) {
            o.motions
                .push((random_motion(&mut rng), Transform::IDENTITY));
        }
        let w = World::build(&scene);
        let tol = 1e-3;
        let mut cands = Vec::new();
        let (mut lists, mut culled, mut blocked, mut rays) = (0, 0, 0, 0);
        let (mut floor_cut, mut on_floor) = (0, 0);
        let floor = w
            .unbounded
            .iter()
            .position(|t| {
                matches!(&t.node, Node::Leaf(i)
                    if matches!(w.leaves[*i as usize].geometry, Geometry::Plane { d, .. } if d == -11.0))
            })
            .unwrap() as u32;
        for case in 0..400 {
            let mut apex = v(&mut rng, 12.0);
            if case % 4 == 0 {
                apex.y = -11.0;
            }
            let c = v(&mut rng, 14.0) + Vec3::new(0.0, 6.0, 0.0);
            let a1 = rng.direction() * rng.range(0.1, 4.0);
            let a2 = a1.cross(rng.direction()).normalize() * rng.range(0.1, 4.0);
            let base = [c - a1 - a2, c + a1 - a2, c + a1 + a2, c - a1 + a2];
            if !w.shadow_candidates(apex, base, tol, &mut cands) {
                continue;
            }
            lists += 1;
            culled += w.bounded.len() + w.unbounded.len() - cands.len();
            // The floor plane is left out when the apex lies on it, under the light.
            if case % 4 == 0 && base.iter().all(|b| b.y > -10.0) {
                floor_cut += usize::from(!cands.contains(&(floor | UNBOUNDED_BIT)));
                on_floor += 1;
            }
            for _ in 0..40 {
                let (s, t) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                let target = c + a1 * s + a2 * t;
                let d = target - apex;
                let dist = d.length();
                let ray = Ray::at_time(apex, d / dist, rng.range(0.0, 1.0));
                let (mut h1, mut h2) = (NO_HINT, NO_HINT);
                let want = w.occluded_by(&ray, tol, dist - tol, &mut h1);
                let got = w.occluded_among(&ray, tol, dist - tol, &cands, &mut h2);
                assert_eq!(got, want, "case {case}: {ray:?} to {dist}");
                blocked += usize::from(want != Some(false));
                rays += 1;
            }
        }
        // The test sees lists, culling and blockers (it is not vacuous).
        assert!(
            lists > least_lists && culled > lists && blocked > rays / 20,
            "{lists} {culled} {blocked} {rays}"
        );
        assert!(
            on_floor > least_lists / 10 && floor_cut == on_floor,
            "{floor_cut} of {on_floor}"
        );
        // Degenerate pyramids give no list.
        let p = Vec3::ZERO;
        assert!(!w.shadow_candidates(
            p,
            [Vec3::X, Vec3::X * 2.0, Vec3::X * 3.0, Vec3::X * 4.0],
            tol,
            &mut cands
        ));
    }

    #[test]
    fn stats_name_the_scene_accelerator() {
        let mut rng = SplitMix(5);
        let (scene, _) = random_scene(&mut rng, 30);
        for name in ["bvh", "grid", "kdtree", "none"] {
            let s = World::build_with(&scene, name).accel_stats();
            assert_eq!(s.scene_accel, name);
            assert_eq!(s.unbounded, 2);
            assert_eq!(s.scene_nodes == 0, name == "none");
            assert_eq!(s.scene_bytes == 0, name == "none");
        }
        assert_eq!(
            World::build_with(&scene, "octree")
                .accel_stats()
                .scene_accel,
            "bvh"
        );
    }
}
