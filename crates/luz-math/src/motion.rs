//! Transforms that change over the shutter interval (motion blur).
//!
//! A [`Motion`] is a list of keyframes, each a time and an affine transform. Every
//! key's linear part is split by polar decomposition into a rotation (kept as a unit
//! quaternion) and a stretch (a symmetric matrix), `M = T · R · S`; between two keys
//! the translation and the stretch are interpolated linearly and the rotation by
//! spherical linear interpolation (Shoemake), the way pbrt's animated transforms do
//! it. A segment therefore turns by less than half a turn: a spin needs more keys.
//! Before the first key and after the last one the transform stays put.
//!
//! [`Motion::bound`] gives a box that contains a moving box at every time, without
//! sampling holes: see its documentation for the argument.
//!
//! A [`TimedTransform`] is what a shape carries: a chain of fixed transforms and
//! motions from object space to world space, evaluated at a ray's time.

use std::borrow::Cow;
use std::sync::Arc;

use crate::{Bounds3, Matrix4, Transform, Vec3};

type M3 = [[f64; 3]; 3];

/// A unit quaternion `w + xi + yj + zk`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Quat {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

impl Quat {
    fn dot(&self, o: &Quat) -> f64 {
        self.w * o.w + self.x * o.x + self.y * o.y + self.z * o.z
    }

    fn scaled(&self, s: f64) -> Quat {
        Quat {
            w: self.w * s,
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    fn add(&self, o: &Quat) -> Quat {
        Quat {
            w: self.w + o.w,
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    fn normalized(&self) -> Quat {
        self.scaled(1.0 / self.dot(self).sqrt())
    }

    /// The quaternion of a proper rotation matrix (Shepperd's method: divide by the
    /// largest of the four candidates).
    fn from_rotation(r: &M3) -> Quat {
        let tr = r[0][0] + r[1][1] + r[2][2];
        let q = if tr > 0.0 {
            let s = (tr + 1.0).sqrt() * 2.0;
            Quat {
                w: s / 4.0,
                x: (r[2][1] - r[1][2]) / s,
                y: (r[0][2] - r[2][0]) / s,
                z: (r[1][0] - r[0][1]) / s,
            }
        } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
            let s = (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt() * 2.0;
            Quat {
                w: (r[2][1] - r[1][2]) / s,
                x: s / 4.0,
                y: (r[0][1] + r[1][0]) / s,
                z: (r[0][2] + r[2][0]) / s,
            }
        } else if r[1][1] >= r[2][2] {
            let s = (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt() * 2.0;
            Quat {
                w: (r[0][2] - r[2][0]) / s,
                x: (r[0][1] + r[1][0]) / s,
                y: s / 4.0,
                z: (r[1][2] + r[2][1]) / s,
            }
        } else {
            let s = (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt() * 2.0;
            Quat {
                w: (r[1][0] - r[0][1]) / s,
                x: (r[0][2] + r[2][0]) / s,
                y: (r[1][2] + r[2][1]) / s,
                z: s / 4.0,
            }
        };
        q.normalized()
    }

    /// The rotation matrix (acting on column vectors).
    fn to_rotation(self) -> M3 {
        let Quat { w, x, y, z } = self;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }
}

fn m3_mul(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn m3_transpose(a: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = a[j][i];
        }
    }
    r
}

fn m3_det(a: &M3) -> f64 {
    a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
}

/// The inverse by the adjugate, or `None` when (nearly) singular.
fn m3_inverse(a: &M3) -> Option<M3> {
    let det = m3_det(a);
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if !det.is_finite() || det.abs() <= 1e-14 * scale * scale * scale || scale == 0.0 {
        return None;
    }
    let c =
        |r0: usize, c0: usize, r1: usize, c1: usize| a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0];
    let adj = [
        [c(1, 1, 2, 2), -c(0, 1, 2, 2), c(0, 1, 1, 2)],
        [-c(1, 0, 2, 2), c(0, 0, 2, 2), -c(0, 0, 1, 2)],
        [c(1, 0, 2, 1), -c(0, 0, 2, 1), c(0, 0, 1, 1)],
    ];
    Some(adj.map(|row| row.map(|v| v / det)))
}

fn m3_apply(a: &M3, v: Vec3) -> Vec3 {
    Vec3::new(
        a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z,
        a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
        a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z,
    )
}

/// One keyframe, decomposed.
#[derive(Clone, Copy, Debug)]
struct Key {
    time: f64,
    transform: Transform,
    translation: Vec3,
    rotation: Quat,
    stretch: M3,
}

impl Key {
    fn new(time: f64, transform: Transform) -> Result<Key, String> {
        let m = &transform.matrix.m;
        if m[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err("a motion key must be an affine transform".into());
        }
        let lin: M3 = [
            [m[0][0], m[0][1], m[0][2]],
            [m[1][0], m[1][1], m[1][2]],
            [m[2][0], m[2][1], m[2][2]],
        ];
        // A mirroring key is -R · -S with R proper, so that R is a rotation.
        let sign = if m3_det(&lin) < 0.0 { -1.0 } else { 1.0 };
        let n = lin.map(|row| row.map(|v| v * sign));
        // Polar decomposition by Higham's iteration R <- (R + R^-T) / 2.
        let mut r = n;
        for _ in 0..100 {
            let inv = m3_inverse(&r).ok_or("a motion key must not be singular")?;
            let it = m3_transpose(&inv);
            let mut next = [[0.0; 3]; 3];
            let mut change = 0.0f64;
            for i in 0..3 {
                for j in 0..3 {
                    next[i][j] = 0.5 * (r[i][j] + it[i][j]);
                    change = change.max((next[i][j] - r[i][j]).abs());
                }
            }
            r = next;
            if change < 1e-15 {
                break;
            }
        }
        let s = m3_mul(&m3_transpose(&r), &lin);
        let mut stretch = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                stretch[i][j] = 0.5 * (s[i][j] + s[j][i]);
            }
        }
        Ok(Key {
            time,
            transform,
            translation: Vec3::new(m[0][3], m[1][3], m[2][3]),
            rotation: Quat::from_rotation(&r),
            stretch,
        })
    }
}

/// Between two keys: where the rotation goes and how far it turns.
#[derive(Clone, Copy, Debug)]
struct Segment {
    /// The end rotation, on the same side of the sphere as the start one.
    end: Quat,
    /// Half the angle the rotation turns by over the segment.
    half_angle: f64,
}

/// Keyframed motion of an object.
#[derive(Clone, Debug)]
pub struct Motion {
    keys: Vec<Key>,
    segments: Vec<Segment>,
}

impl Motion {
    /// Keys `(time, world_from_object)` with strictly increasing times. Keys must be
    /// affine and invertible.
    pub fn new(keys: &[(f64, Transform)]) -> Result<Motion, String> {
        if keys.is_empty() {
            return Err("a motion needs at least one key".into());
        }
        if keys
            .windows(2)
            .any(|w| w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater))
        {
            return Err("the times of motion keys must increase".into());
        }
        if keys.iter().any(|k| !k.0.is_finite()) {
            return Err("the time of a motion key must be finite".into());
        }
        let keys = keys
            .iter()
            .map(|&(t, tf)| Key::new(t, tf))
            .collect::<Result<Vec<_>, _>>()?;
        let segments = keys
            .windows(2)
            .map(|w| {
                let a = w[0].rotation;
                let mut b = w[1].rotation;
                if a.dot(&b) < 0.0 {
                    b = b.scaled(-1.0);
                }
                Segment {
                    end: b,
                    half_angle: a.dot(&b).clamp(-1.0, 1.0).acos(),
                }
            })
            .collect();
        Ok(Motion { keys, segments })
    }

    /// The first and last key times.
    pub fn time_range(&self) -> (f64, f64) {
        (self.keys[0].time, self.keys[self.keys.len() - 1].time)
    }

    /// The transform at the first key.
    pub fn rest(&self) -> Transform {
        self.keys[0].transform
    }

    /// Number of keys.
    pub fn key_count(&self) -> usize {
        self.keys.len()
    }

    /// The segment containing `time` and the fraction through it, or the key the
    /// time sits on (before the first key, after the last one, or exactly on one).
    fn locate(&self, time: f64) -> Result<(usize, f64), usize> {
        let last = self.keys.len() - 1;
        if time.is_nan() || time <= self.keys[0].time {
            return Err(0);
        }
        if time >= self.keys[last].time {
            return Err(last);
        }
        let i = self.keys.partition_point(|k| k.time <= time) - 1;
        if self.keys[i].time == time {
            return Err(i);
        }
        let (t0, t1) = (self.keys[i].time, self.keys[i + 1].time);
        Ok((i, (time - t0) / (t1 - t0)))
    }

    /// Rotation, stretch and translation of segment `i` at fraction `u`.
    fn parts(&self, i: usize, u: f64) -> (M3, M3, Vec3) {
        let (a, b) = (&self.keys[i], &self.keys[i + 1]);
        let seg = &self.segments[i];
        let q = if seg.half_angle < 1e-9 {
            a.rotation
                .scaled(1.0 - u)
                .add(&seg.end.scaled(u))
                .normalized()
        } else {
            let s = seg.half_angle.sin();
            let wa = ((1.0 - u) * seg.half_angle).sin() / s;
            let wb = (u * seg.half_angle).sin() / s;
            a.rotation.scaled(wa).add(&seg.end.scaled(wb)).normalized()
        };
        let mut st = [[0.0; 3]; 3];
        for (r, row) in st.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                *cell = a.stretch[r][c] + (b.stretch[r][c] - a.stretch[r][c]) * u;
            }
        }
        let t = a.translation + (b.translation - a.translation) * u;
        (q.to_rotation(), st, t)
    }

    /// world_from_object at `time` (exactly the key's transform on a key).
    pub fn at(&self, time: f64) -> Transform {
        match self.locate(time) {
            Err(k) => self.keys[k].transform,
            Ok((i, u)) => {
                // A mirroring key keeps its sign in the stretch (negative definite);
                // between a mirrored and an unmirrored key the stretch is singular
                // somewhere, and there the nearer key is used.
                let (r, s, t) = self.parts(i, u);
                let lin = m3_mul(&r, &s);
                let inv = match m3_inverse(&s) {
                    Some(si) => m3_mul(&si, &m3_transpose(&r)),
                    None => return self.keys[if u < 0.5 { i } else { i + 1 }].transform,
                };
                let it = m3_apply(&inv, t);
                let m = Matrix4 {
                    m: [
                        [lin[0][0], lin[0][1], lin[0][2], t.x],
                        [lin[1][0], lin[1][1], lin[1][2], t.y],
                        [lin[2][0], lin[2][1], lin[2][2], t.z],
                        [0.0, 0.0, 0.0, 1.0],
                    ],
                };
                let minv = Matrix4 {
                    m: [
                        [inv[0][0], inv[0][1], inv[0][2], -it.x],
                        [inv[1][0], inv[1][1], inv[1][2], -it.y],
                        [inv[2][0], inv[2][1], inv[2][2], -it.z],
                        [0.0, 0.0, 0.0, 1.0],
                    ],
                };
                Transform {
                    matrix: m,
                    inverse: minv,
                }
            }
        }
    }

    /// A box containing `b` moved by this motion at every time.
    ///
    /// Each segment is cut into `n` pieces. Over a piece `[ta, tb]` with middle `tm`,
    /// a point `x` of `b` goes to `T(t) + R(t) S(t) x`. `S` is linear in `t`, so
    /// `S(t) x` stays in the box `Bs` around `S(ta) b` and `S(tb) b`. `R(t)` is `R(tm)`
    /// followed by a turn about a fixed axis by at most `δ = φ (tb - ta) / 2` (`φ`
    /// the segment's angle), which moves a point at distance `r` from the origin by at
    /// most `r δ`; `T(t)` is within `|T(tb) - T(ta)| / 2` of `T(tm)`. So the piece is
    /// inside the box around `T(tm) + R(tm) Bs`, grown by `r_max δ` plus that.
    pub fn bound(&self, b: &Bounds3) -> Bounds3 {
        if b.is_empty() {
            return *b;
        }
        if !b.is_finite() {
            return Bounds3::INFINITE;
        }
        let mut out = self.keys.iter().fold(Bounds3::EMPTY, |acc, k| {
            acc.union(&b.transformed(&k.transform))
        });
        let corners = |bb: Bounds3| {
            (0..8).map(move |c| {
                Vec3::new(
                    if c & 1 == 0 { bb.min.x } else { bb.max.x },
                    if c & 2 == 0 { bb.min.y } else { bb.max.y },
                    if c & 4 == 0 { bb.min.z } else { bb.max.z },
                )
            })
        };
        for (i, seg) in self.segments.iter().enumerate() {
            let angle = 2.0 * seg.half_angle;
            let n = ((angle / (std::f64::consts::PI / 64.0)).ceil() as usize).clamp(8, 256);
            for j in 0..n {
                let (ua, ub) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
                let (_, sa, ta) = self.parts(i, ua);
                let (_, sb, tb) = self.parts(i, ub);
                let (rm, _, tm) = self.parts(i, 0.5 * (ua + ub));
                let bs = corners(*b).fold(Bounds3::EMPTY, |acc, c| {
                    acc.include(m3_apply(&sa, c)).include(m3_apply(&sb, c))
                });
                let r_max = corners(bs).map(|c| c.length()).fold(0.0f64, f64::max);
                let grow = r_max * angle * (ub - ua) * 0.5 + (tb - ta).length() * 0.5;
                let piece =
                    corners(bs).fold(Bounds3::EMPTY, |acc, c| acc.include(m3_apply(&rm, c) + tm));
                // A little more for rounding.
                let g = Vec3::splat(grow + 1e-9 * (1.0 + piece.diagonal().max_component()));
                out = out.union(&Bounds3::new(piece.min - g, piece.max + g));
            }
        }
        out
    }
}

/// One link of a [`TimedTransform`].
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // fixed transforms stay inline: read per ray
pub enum Step {
    /// A fixed transform.
    Fixed(Transform),
    /// A motion over time.
    Motion(Arc<Motion>),
}

/// world_from_object that may depend on time: a fixed transform, or a chain of
/// fixed transforms and motions applied in order from object space.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // the still case stays inline: read per ray
pub enum TimedTransform {
    /// The same at all times.
    Fixed(Transform),
    /// Applied first to last.
    Moving(Arc<[Step]>),
}

impl Default for TimedTransform {
    fn default() -> Self {
        TimedTransform::Fixed(Transform::IDENTITY)
    }
}

impl TimedTransform {
    /// The steps of the chain, first to last.
    fn steps(&self) -> Vec<Step> {
        match self {
            TimedTransform::Fixed(t) if t.is_identity() => Vec::new(),
            TimedTransform::Fixed(t) => vec![Step::Fixed(*t)],
            TimedTransform::Moving(steps) => steps.to_vec(),
        }
    }

    /// `self` followed by `next`.
    pub fn then_timed(&self, next: &TimedTransform) -> TimedTransform {
        match (self, next) {
            (TimedTransform::Fixed(a), TimedTransform::Fixed(b)) => {
                TimedTransform::Fixed(a.then(b))
            }
            _ => {
                let mut v = self.steps();
                for s in next.steps() {
                    match (v.last_mut(), s) {
                        (Some(Step::Fixed(a)), Step::Fixed(b)) => *a = a.then(&b),
                        (_, s) => v.push(s),
                    }
                }
                TimedTransform::Moving(v.into())
            }
        }
    }

    /// `self` followed by a fixed transform.
    pub fn then(&self, next: &Transform) -> TimedTransform {
        self.then_timed(&TimedTransform::Fixed(*next))
    }

    /// `self` followed by a motion.
    pub fn then_motion(&self, motion: &Arc<Motion>) -> TimedTransform {
        self.then_timed(&TimedTransform::Moving(
            vec![Step::Motion(motion.clone())].into(),
        ))
    }

    /// Fixed `first`, then `self`.
    pub fn after(&self, first: &Transform) -> TimedTransform {
        TimedTransform::Fixed(*first).then_timed(self)
    }

    /// True when the transform changes with time.
    pub fn is_moving(&self) -> bool {
        matches!(self, TimedTransform::Moving(_))
    }

    /// True when this is the identity at all times.
    pub fn is_identity(&self) -> bool {
        matches!(self, TimedTransform::Fixed(t) if t.is_identity())
    }

    /// The transform at `time`.
    #[inline]
    pub fn at(&self, time: f64) -> Cow<'_, Transform> {
        match self {
            TimedTransform::Fixed(t) => Cow::Borrowed(t),
            TimedTransform::Moving(steps) => {
                Cow::Owned(steps.iter().fold(Transform::IDENTITY, |acc, s| match s {
                    Step::Fixed(t) => acc.then(t),
                    Step::Motion(m) => acc.then(&m.at(time)),
                }))
            }
        }
    }

    /// A box containing the object-space box `b` at every time.
    pub fn bound(&self, b: &Bounds3) -> Bounds3 {
        match self {
            TimedTransform::Fixed(t) => b.transformed(t),
            TimedTransform::Moving(steps) => steps.iter().fold(*b, |acc, s| match s {
                Step::Fixed(t) => acc.transformed(t),
                Step::Motion(m) => m.bound(&acc),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn v(&mut self, s: f64) -> Vec3 {
            Vec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5) * (2.0 * s)
        }
    }

    fn random_transform(rng: &mut Rng) -> Transform {
        Transform::scale(Vec3::new(0.5 + rng.f(), 0.5 + rng.f(), 0.5 + rng.f()))
            .unwrap()
            .then(&Transform::rotate_degrees(rng.v(180.0)))
            .then(&Transform::translate(rng.v(3.0)))
    }

    fn max_diff(a: &Matrix4, b: &Matrix4) -> f64 {
        (0..16)
            .map(|k| (a.m[k / 4][k % 4] - b.m[k / 4][k % 4]).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn quaternions_round_trip_rotations() {
        let mut rng = Rng(1);
        for _ in 0..200 {
            let r = Transform::rotate_degrees(rng.v(180.0));
            let m: M3 = [0, 1, 2].map(|i| [0, 1, 2].map(|j| r.matrix.m[i][j]));
            let back = Quat::from_rotation(&m).to_rotation();
            for i in 0..3 {
                for j in 0..3 {
                    assert!((back[i][j] - m[i][j]).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn keys_decompose_and_interpolate_back() {
        let mut rng = Rng(2);
        for _ in 0..100 {
            // Shears and mirrors too.
            let shear = Transform::from_matrix(Matrix4 {
                m: [
                    [1.0, rng.f() - 0.5, 0.0, 0.0],
                    [0.0, 1.0, rng.f() - 0.5, 0.0],
                    [0.0, 0.0, if rng.f() < 0.3 { -1.0 } else { 1.0 }, 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                ],
            })
            .unwrap();
            let t = shear.then(&random_transform(&mut rng));
            let k = Key::new(0.0, t).unwrap();
            // Rebuild T R S from the parts.
            let m = Motion::new(&[(0.0, t), (1.0, t)]).unwrap();
            let mid = m.at(0.5);
            assert!(max_diff(&mid.matrix, &t.matrix) < 1e-9, "{:?}", k.stretch);
            assert!(max_diff(&mid.inverse, &t.inverse) < 1e-8);
            // On a key: exactly the key.
            assert_eq!(m.at(0.0), t);
            assert_eq!(m.at(-3.0), t);
            assert_eq!(m.at(7.0), t);
        }
    }

    #[test]
    fn translation_is_linear_and_rotation_turns_evenly() {
        let a = Transform::translate(Vec3::new(-1.0, 0.0, 0.0));
        let b = Transform::rotate_degrees(Vec3::new(0.0, 120.0, 0.0))
            .then(&Transform::translate(Vec3::new(3.0, 2.0, 0.0)));
        let m = Motion::new(&[(0.0, a), (2.0, b)]).unwrap();
        for k in 0..=8 {
            let time = k as f64 / 4.0;
            let u = time / 2.0;
            let t = m.at(time);
            let origin = t.point(Vec3::ZERO);
            let want = Vec3::new(-1.0 + 4.0 * u, 2.0 * u, 0.0);
            assert!((origin - want).length() < 1e-12, "{time}: {origin:?}");
            let want_rot = Transform::rotate_degrees(Vec3::new(0.0, 120.0 * u, 0.0));
            let x = t.vector(Vec3::X);
            assert!((x - want_rot.vector(Vec3::X)).length() < 1e-12, "{time}");
            let p = Vec3::new(0.3, -0.2, 0.9);
            assert!((t.inverse_point(t.point(p)) - p).length() < 1e-12);
        }
    }

    #[test]
    fn bounds_contain_every_moment() {
        let mut rng = Rng(3);
        for case in 0..60 {
            let nkeys = 2 + case % 3;
            let keys: Vec<(f64, Transform)> = (0..nkeys)
                .map(|i| (i as f64 * 0.5 + rng.f() * 0.1, random_transform(&mut rng)))
                .collect();
            let m = Motion::new(&keys).unwrap();
            let b = Bounds3::new(rng.v(1.0) - Vec3::ONE, rng.v(1.0) + Vec3::ONE);
            let bb = m.bound(&b);
            let (t0, t1) = m.time_range();
            let mut worst = f64::INFINITY;
            for _ in 0..3000 {
                let time = t0 - 0.1 + rng.f() * (t1 - t0 + 0.2);
                let p = Vec3::new(
                    b.min.x + rng.f() * (b.max.x - b.min.x),
                    b.min.y + rng.f() * (b.max.y - b.min.y),
                    b.min.z + rng.f() * (b.max.z - b.min.z),
                );
                let q = m.at(time).point(p);
                assert!(
                    bb.contains(q),
                    "case {case}: {q:?} outside {bb:?} at {time}"
                );
                let slack = (q - bb.min)
                    .min_component()
                    .min((bb.max - q).min_component());
                worst = worst.min(slack);
            }
            // And not absurdly loose: some point comes within 15% of the box's size.
            assert!(
                worst < 0.15 * bb.diagonal().max_component(),
                "case {case}: slack {worst}"
            );
        }
    }

    #[test]
    fn chains_compose_in_order() {
        let mv = Arc::new(
            Motion::new(&[
                (0.0, Transform::IDENTITY),
                (1.0, Transform::translate(Vec3::new(2.0, 0.0, 0.0))),
            ])
            .unwrap(),
        );
        let s = Transform::scale(Vec3::splat(2.0)).unwrap();
        let r = Transform::rotate_degrees(Vec3::new(0.0, 0.0, 90.0));
        // scale, then move, then rotate.
        let chain = TimedTransform::Fixed(s).then_motion(&mv).then(&r);
        let p = chain.at(0.5).point(Vec3::new(1.0, 0.0, 0.0));
        // (1,0,0) -> (2,0,0) -> (3,0,0) -> (0,3,0)
        assert!((p - Vec3::new(0.0, 3.0, 0.0)).length() < 1e-12);
        assert!(chain.is_moving());
        let pre = chain.after(&Transform::translate(Vec3::new(0.0, 1.0, 0.0)));
        let q = pre.at(1.0).point(Vec3::ZERO);
        // (0,0,0) -> (0,1,0) -> (0,2,0) -> (2,2,0) -> (-2,2,0)
        assert!((q - Vec3::new(-2.0, 2.0, 0.0)).length() < 1e-12, "{q:?}");
        let b = chain.bound(&Bounds3::new(Vec3::splat(-1.0), Vec3::ONE));
        assert!(b.contains(Vec3::new(0.0, 4.0, 0.0)) && b.contains(Vec3::new(0.0, -2.0, 0.0)));
        assert!(!b.contains(Vec3::new(0.0, 4.5, 0.0)));
    }

    #[test]
    fn bad_keys_are_errors() {
        assert!(Motion::new(&[]).is_err());
        let t = Transform::IDENTITY;
        assert!(Motion::new(&[(1.0, t), (1.0, t)]).is_err());
        assert!(Motion::new(&[(1.0, t), (0.0, t)]).is_err());
        assert!(Motion::new(&[(f64::NAN, t)]).is_err());
    }
}
