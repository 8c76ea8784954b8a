//! POV-Ray 3.7's solid noise, turbulence and the patterns built on them.
//!
//! The tables are generated as POV-Ray generates them, not copied:
//! - the 4096-entry hash permutation by POV-Ray's linear congruential shuffle
//!   (`r = r·1812433253 + 12345`, `j = ((r >> 16) & 0x7FFF) mod 4096`, swap from the
//!   top), duplicated to 8192 entries so that `index + 1` needs no wrap;
//! - the 267 gradient values by the DKB-Trace method POV-Ray's table was made with:
//!   CRC-16 (ARC) of the big-endian bytes of `(i·0.12345, i·0.12345, i·0.12345)`,
//!   scaled to [-1, 1] and rounded to six significant digits. They are stored
//!   interleaved with their halves, as POV-Ray keeps them.
//!
//! `noise` is POV-Ray's "original" (generator 1) or "range corrected" (generator 2,
//! 3.7's default) lattice noise: at each of the 8 corners of the unit cell, a
//! linear function picked by hashing the corner, weighted by the s-curve
//! `3f² - 2f³`. `dnoise` is the vector version used by turbulence (POV-Ray's
//! for every generator). Generator 3 is Perlin's gradient noise on POV-Ray's
//! own tables ([`perlin`]), generated as POV-Ray generates them too.

use std::sync::OnceLock;

use luz_math::Vec3;

struct Tables {
    /// The shuffle of 0..4096, twice (fixed sizes, so that masked indices need
    /// no bounds checks in the hot loops).
    hash: [u16; 8192],
    /// 267 values, each followed by its half (534 slots).
    r: [f64; 534],
}

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let mut hash: Vec<u16> = (0..4096).collect();
        let mut state: i32 = 0;
        for i in (0..4096usize).rev() {
            state = state.wrapping_mul(1_812_433_253).wrapping_add(12345);
            let j = (((state >> 16) & 0x7FFF) % 4096) as usize;
            hash.swap(i, j);
        }
        let mut twice = [0u16; 8192];
        twice[..4096].copy_from_slice(&hash);
        twice[4096..].copy_from_slice(&hash);
        let mut r = [0.0; 534];
        for i in 0..267 {
            let v = i as f64 * 0.12345;
            let mut crc: u16 = 0;
            for _ in 0..3 {
                for byte in v.to_be_bytes() {
                    crc ^= u16::from(byte);
                    for _ in 0..8 {
                        crc = if crc & 1 != 0 {
                            (crc >> 1) ^ 0xA001
                        } else {
                            crc >> 1
                        };
                    }
                }
            }
            let x = f64::from(crc) * (2.0 / 65535.0) - 1.0;
            // Six significant digits, as the table was printed.
            let x: f64 = format!("{x:.5e}").parse().unwrap_or(x);
            r[2 * i] = x;
            r[2 * i + 1] = x * 0.5;
        }
        Tables { hash: twice, r }
    })
}

/// POV-Ray's table of 32768 pattern random numbers in [0, 1) (its
/// `gPatternRands`): the first outputs of the Mersenne Twister MT19937 with
/// its default seed 5489, each divided by 2³², as Boost's `uniform_real` makes
/// them.
pub(crate) fn pattern_rands() -> &'static [f64] {
    static T: OnceLock<Vec<f64>> = OnceLock::new();
    T.get_or_init(|| {
        let mut mt = [0u32; 624];
        mt[0] = 5489;
        for i in 1..624 {
            mt[i] = 1_812_433_253u32
                .wrapping_mul(mt[i - 1] ^ (mt[i - 1] >> 30))
                .wrapping_add(i as u32);
        }
        let mut index = 624;
        let mut next = move || {
            if index >= 624 {
                for i in 0..624 {
                    let y = (mt[i] & 0x8000_0000) | (mt[(i + 1) % 624] & 0x7fff_ffff);
                    let mut v = mt[(i + 397) % 624] ^ (y >> 1);
                    if y & 1 != 0 {
                        v ^= 0x9908_b0df;
                    }
                    mt[i] = v;
                }
                index = 0;
            }
            let mut y = mt[index];
            index += 1;
            y ^= y >> 11;
            y ^= (y << 7) & 0x9d2c_5680;
            y ^= (y << 15) & 0xefc6_0000;
            y ^ (y >> 18)
        };
        (0..32768)
            .map(|_| f64::from(next()) / 4_294_967_296.0)
            .collect()
    })
}

/// POV-Ray's `Hash3d` of a lattice cell.
pub(crate) fn hash3d(x: i64, y: i64, z: i64) -> usize {
    let h = &tables().hash;
    let a = h[(x & 0xfff) as usize] as usize;
    let b = h[a ^ (y & 0xfff) as usize] as usize;
    h[b ^ (z & 0xfff) as usize] as usize
}

/// The offsets of the cells `crackle` looks in: every cell within a "3D
/// knight's move" (at most one axis 2 away), in POV-Ray's order.
fn crackle_cells() -> &'static [[i64; 3]] {
    static T: OnceLock<Vec<[i64; 3]>> = OnceLock::new();
    T.get_or_init(|| {
        let mut v = Vec::with_capacity(81);
        for x in -2i64..=2 {
            for y in -2i64..=2 {
                for z in -2i64..=2 {
                    if [x, y, z].iter().filter(|c| c.abs() == 2).count() <= 1 {
                        v.push([x, y, z]);
                    }
                }
            }
        }
        v
    })
}

/// POV-Ray's random point of the unit cell at lattice point `(x, y, z)`
/// (PickInCube's, which crackle and facets share).
#[inline]
fn cell_point(x: i64, y: i64, z: i64) -> Vec3 {
    let rands = pattern_rands();
    let seed = hash3d(x, y, z);
    let at = |k: usize| rands[(seed + k) % rands.len()];
    Vec3::new(x as f64 + at(0), y as f64 + at(1), z as f64 + at(2))
}

/// POV-Ray 3.7's `facets` normal at pattern-space point `q` of normal `n`
/// (pattern space): the random point of each cell within a knight's move
/// of `t` (the point with `coords`, else the normal, over `size`), and the
/// nearest by `metric` (2: squared distance; 1: the plain sum of the
/// differences, as POV-Ray takes it; else the sum of their powers). Without
/// `coords` that point is the new normal (facets by direction); with it,
/// the normal is pushed by `coords` times the part of the noise gradient
/// there across the normal.
pub fn facets(q: Vec3, n: Vec3, size: f64, coords: f64, metric: f64) -> Vec3 {
    let n = n.normalize();
    let scale = if size < 1e-6 { 1e6 } else { 1.0 / size };
    let t = if coords != 0.0 { q } else { n } * scale;
    let distance = |d: Vec3| {
        if metric == 2.0 {
            d.length_squared()
        } else if metric == 1.0 {
            d.x + d.y + d.z
        } else {
            d.x.abs().powf(metric) + d.y.abs().powf(metric) + d.z.abs().powf(metric)
        }
    };
    let mut best = (f64::INFINITY, Vec3::ZERO);
    for (k, o) in crackle_cells().iter().enumerate() {
        // POV-Ray's PickInCube of the cell of t + offset.
        let s = t + Vec3::new(o[0] as f64, o[1] as f64, o[2] as f64);
        let f = |v: f64| (v - EPSILON).floor() as i64;
        let point = cell_point(f(s.x), f(s.y), f(s.z));
        let d = distance(point - t);
        if k == 0 || d < best.0 {
            best = (d, point);
        }
    }
    let nearest = best.1;
    if coords != 0.0 {
        let pert = dnoise(nearest);
        let across = pert - n * pert.dot(n);
        n + across * coords
    } else {
        nearest
    }
}

/// [`crackle_cells`] ordered by their offset's length (ties in POV-Ray's order).
fn crackle_cells_nearest_first() -> &'static [[i64; 3]] {
    static T: OnceLock<Vec<[i64; 3]>> = OnceLock::new();
    T.get_or_init(|| {
        let mut v = crackle_cells().to_vec();
        v.sort_by_key(|o| o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
        v
    })
}

/// POV-Ray's `cells` at `p`: the pattern random number of the unit cube
/// around it.
pub fn cells(p: Vec3) -> f64 {
    let f = |v: f64| (v + EPSILON).floor() as i64;
    let seed = hash3d(f(p.x), f(p.y), f(p.z));
    let rands = pattern_rands();
    rands[seed % rands.len()].min(1.0)
}

/// POV-Ray's `crackle` at `p`: one random point per unit cell, and the
/// `form`-weighted sum of the `metric` distances to the three nearest (or,
/// `solid`, the noise at the nearest one), clamped to [0, 1].
pub fn crackle(p: Vec3, c: &luz_scene::Crackle, generator: u8) -> f64 {
    let flo = [
        (p.x - EPSILON).floor() as i64,
        (p.y - EPSILON).floor() as i64,
        (p.z - EPSILON).floor() as i64,
    ];
    let metric = c.metric;
    let term = |d: f64| {
        if metric == 2.0 {
            d * d
        } else if metric == 1.0 {
            d.abs()
        } else {
            d.abs().powf(metric)
        }
    };
    let dist = |d: Vec3| {
        if metric == 2.0 {
            d.length_squared()
        } else {
            term(d.x) + term(d.y) + term(d.z)
        }
    };
    // Per axis and cell offset -2..=2, the least term any point of that cell
    // can give: a cell whose least distance is no nearer than the third
    // nearest point so far cannot change the answer, and is passed over
    // (exactly: rounding keeps the bound below the point's own distance).
    // Computed when first needed (NaN until then); a cell two away on an
    // axis is nearly 1 away there (the lattice floor's epsilon aside: 0.99
    // bounds (1 - 1e-10)^metric for any metric to 1e8), which often settles
    // it first.
    let pc = [p.x, p.y, p.z];
    let mut least = [[f64::NAN; 5]; 3];
    let mut exact = |k: usize, o: usize| {
        let v = least[k][o];
        if !v.is_nan() {
            return v;
        }
        let lo = (flo[k] + o as i64 - 2) as f64;
        let gap = if pc[k] < lo {
            lo - pc[k]
        } else if pc[k] > lo + 1.0 {
            pc[k] - (lo + 1.0)
        } else {
            0.0
        };
        let v = if gap == 0.0 { 0.0 } else { term(gap) };
        least[k][o] = v;
        v
    };
    const AT_LEAST: [f64; 5] = [0.99, 0.0, 0.0, 0.0, 0.99];
    // The three least distances (a multiset, whatever order the cells come
    // in) and the nearest point: POV-Ray's answer, the cells taken nearest
    // first so that the bound passes over most of them.
    let mut best = [f64::INFINITY; 3];
    let mut nearest = Vec3::ZERO;
    for off in crackle_cells_nearest_first() {
        let idx = |k: usize| (off[k] + 2) as usize;
        let (i, j, l) = (idx(0), idx(1), idx(2));
        if AT_LEAST[i] + AT_LEAST[j] + AT_LEAST[l] >= best[2]
            || exact(0, i) + exact(1, j) + exact(2, l) >= best[2]
        {
            continue;
        }
        let q = cell_point(flo[0] + off[0], flo[1] + off[1], flo[2] + off[2]);
        let s = dist(q - p);
        if s < best[0] {
            best = [s, best[0], best[1]];
            nearest = q;
        } else if s < best[1] {
            best = [best[0], s, best[1]];
        } else if s < best[2] {
            best[2] = s;
        }
    }
    if c.offset != 0.0 {
        let o = if metric == 2.0 {
            c.offset * c.offset
        } else if metric == 1.0 {
            c.offset
        } else {
            c.offset.powf(metric)
        };
        for b in &mut best {
            *b += o;
        }
    }
    let root = |v: f64| {
        if metric == 2.0 {
            v.sqrt()
        } else if metric == 1.0 {
            v
        } else {
            v.powf(1.0 / metric)
        }
    };
    let tf = if c.solid {
        noise(nearest, generator)
    } else {
        c.form.x * root(best[0]) + c.form.y * root(best[1]) + c.form.z * root(best[2])
    };
    tf.clamp(0.0, 1.0)
}

/// POV-Ray's `EPSILON` for the lattice floor of negative coordinates.
const EPSILON: f64 = 1e-10;

#[inline]
fn lattice(x: f64) -> (usize, f64) {
    let t = if x >= 0.0 {
        x as i64
    } else {
        (x - (1.0 - EPSILON)) as i64
    };
    ((t.wrapping_add(10000) & 0xFFF) as usize, x - t as f64)
}

#[inline]
fn scurve(f: f64) -> f64 {
    f * f * (3.0 - 2.0 * f)
}

/// The 8 corners of a lattice cell: offsets from each, weights, table indices.
type Corners = ([(f64, f64, f64); 8], [f64; 8], [usize; 8]);

/// The cell around `p` and its 8 corners.
#[inline(always)]
fn corners(p: Vec3) -> Corners {
    let t = tables();
    let h = &t.hash;
    let (ix, fx) = lattice(p.x);
    let (iy, fy) = lattice(p.y);
    let (iz, fz) = lattice(p.z);
    let (sx, sy, sz) = (scurve(fx), scurve(fy), scurve(fz));
    let (cx, cy, cz) = (1.0 - sx, 1.0 - sy, 1.0 - sz);
    let mut d = [(0.0, 0.0, 0.0); 8];
    let mut w = [0.0; 8];
    let mut m = [0usize; 8];
    for (k, ((dk, wk), mk)) in d.iter_mut().zip(&mut w).zip(&mut m).enumerate() {
        let (i, j, l) = (k & 1, (k >> 1) & 1, (k >> 2) & 1);
        // Every index is below 8192 (the masks only say so to the compiler).
        let hxy = h[(usize::from(h[(ix + i) & 0x1FFF]) ^ (iy + j)) & 0x1FFF];
        *mk = (usize::from(h[(usize::from(hxy) ^ (iz + l)) & 0x1FFF]) & 0xFF) * 2;
        *dk = (fx - i as f64, fy - j as f64, fz - l as f64);
        *wk = if i == 1 { sx } else { cx }
            * if j == 1 { sy } else { cy }
            * if l == 1 { sz } else { cz };
    }
    (d, w, m)
}

/// Solid noise in [0, 1] (`generator` 1: original; 3: Perlin's; otherwise
/// range corrected).
pub fn noise(p: Vec3, generator: u8) -> f64 {
    if generator == 3 {
        // POV-Ray's correction of its tables' bias, clamped to [0, 1].
        return (0.5 * (1.59 * perlin(p) + 0.985)).clamp(0.0, 1.0);
    }
    let r = &tables().r;
    let (d, w, m) = corners(p);
    let mut sum = 0.0;
    for k in 0..8 {
        let (dx, dy, dz) = d[k];
        sum += w[k] * linear(r, m[k], dx, dy, dz);
    }
    if generator == 1 {
        (sum + 0.5).clamp(0.0, 1.0)
    } else {
        ((sum + 1.05242) * 0.489_855_82).clamp(0.0, 1.0)
    }
}

/// The tables of POV-Ray's Perlin noise (generator 3): 2048 random unit
/// gradients and a partly shuffled permutation of 0..2048, both repeated so
/// that lookups need no wrap.
struct PerlinTables {
    perm: [u16; PERLIN_SLOTS],
    grad: [[f64; 3]; PERLIN_SLOTS],
}

const PERLIN_N: usize = 2048;
const PERLIN_SLOTS: usize = 2 * (PERLIN_N + 1);

fn perlin_tables() -> &'static PerlinTables {
    static T: OnceLock<PerlinTables> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = PerlinTables {
            perm: [0; PERLIN_SLOTS],
            grad: [[0.0; 3]; PERLIN_SLOTS],
        };
        // The same 32-bit linear congruential generator as the lattice noise,
        // starting from 1; 15 bits taken from bit 16 up.
        let mut state: i32 = 1;
        let mut next = move || {
            state = state.wrapping_mul(1_812_433_253).wrapping_add(12345);
            (state >> 16) & 0x7FFF
        };
        // Gradients: rejection sampling in the unit ball, then normalised.
        for g in t.grad.iter_mut().take(PERLIN_N) {
            let v = loop {
                let mut v = [0.0; 3];
                for c in &mut v {
                    *c = f64::from(next() % (2 * PERLIN_N as i32) - PERLIN_N as i32)
                        / PERLIN_N as f64;
                }
                let s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                if (1.0e-5..=1.0).contains(&s) {
                    let k = 1.0 / s.sqrt();
                    break [v[0] * k, v[1] * k, v[2] * k];
                }
            };
            *g = v;
        }
        // Permutation: the identity on 0..2048 (slot 2048 is 0), every second
        // slot from 2048 down swapped with a random one.
        for (i, slot) in t.perm.iter_mut().take(PERLIN_N).enumerate() {
            *slot = i as u16;
        }
        let mut i = PERLIN_N;
        while i > 0 {
            let j = (next() % PERLIN_N as i32) as usize;
            t.perm.swap(i, j);
            i -= 2;
        }
        // The repeat, in order (it reads slots it has already written).
        for i in 0..PERLIN_N + 2 {
            t.perm[PERLIN_N + i] = t.perm[i];
            t.grad[PERLIN_N + i] = t.grad[i];
        }
        t
    })
}

/// POV-Ray's Perlin gradient noise (`SolidNoise`, noise generator 3),
/// about [-0.6, 0.6].
pub fn perlin(p: Vec3) -> f64 {
    let t = perlin_tables();
    // The coordinates are offset by a large constant first, as POV-Ray does
    // (which also costs the same bits of precision).
    let setup = |v: f64| {
        let s = v + 10_000_000.023_157_213;
        let i = s.floor() as i32;
        let b0 = (i & (PERLIN_N as i32 - 1)) as usize;
        let r0 = s - f64::from(i);
        (b0, (b0 + 1) & (PERLIN_N - 1), r0, r0 - 1.0)
    };
    let (bx0, bx1, rx0, rx1) = setup(p.x);
    let (by0, by1, ry0, ry1) = setup(p.y);
    let (bz0, bz1, rz0, rz1) = setup(p.z);
    let i = usize::from(t.perm[bx0]);
    let j = usize::from(t.perm[bx1]);
    let b00 = usize::from(t.perm[i + by0]);
    let b10 = usize::from(t.perm[j + by0]);
    let b01 = usize::from(t.perm[i + by1]);
    let b11 = usize::from(t.perm[j + by1]);
    let scurve = |v: f64| v * v * (3.0 - 2.0 * v);
    let lerp = |s: f64, a: f64, b: f64| a + s * (b - a);
    let at = |k: usize, rx: f64, ry: f64, rz: f64| {
        let g = &t.grad[k];
        rx * g[0] + ry * g[1] + rz * g[2]
    };
    let (sx, sy, sz) = (scurve(rx0), scurve(ry0), scurve(rz0));
    // The cell's face at z offset `rz` (lattice row `bz`), blended in x then y.
    let face = |bz: usize, rz: f64| {
        let a = lerp(sx, at(b00 + bz, rx0, ry0, rz), at(b10 + bz, rx1, ry0, rz));
        let b = lerp(sx, at(b01 + bz, rx0, ry1, rz), at(b11 + bz, rx1, ry1, rz));
        lerp(sy, a, b)
    };
    lerp(sz, face(bz0, rz0), face(bz1, rz1))
}

/// Vector noise (each component a lattice noise of its own), about [-1, 1].
pub fn dnoise(p: Vec3) -> Vec3 {
    let r = &tables().r;
    let (d, w, m) = corners(p);
    let mut out = Vec3::ZERO;
    for k in 0..8 {
        let (dx, dy, dz) = d[k];
        let at = |o: usize| linear(r, m[k] + o, dx, dy, dz);
        out += Vec3::new(at(0), at(8), at(16)) * w[k];
    }
    out
}

/// The linear function of table slot `m` (below 512 + 17) at offset `(dx, dy, dz)`.
#[inline(always)]
fn linear(r: &[f64; 534], m: usize, dx: f64, dy: f64, dz: f64) -> f64 {
    let m = m.min(534 - 7);
    r[m + 1] + r[m + 2] * dx + r[m + 4] * dy + r[m + 6] * dz
}

/// Turbulence settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turb {
    /// Octaves (6).
    pub octaves: u32,
    /// Amplitude factor per octave (0.5).
    pub omega: f64,
    /// Frequency factor per octave (2).
    pub lambda: f64,
}

impl Default for Turb {
    fn default() -> Self {
        Turb {
            octaves: 6,
            omega: 0.5,
            lambda: 2.0,
        }
    }
}

/// Scalar turbulence: summed octaves of noise.
pub fn turbulence(p: Vec3, t: &Turb, generator: u8) -> f64 {
    let n = |q: Vec3| {
        let v = noise(q, generator);
        if generator == 1 {
            v
        } else {
            2.0 * v - 0.5
        }
    };
    let mut v = n(p);
    if generator != 1 {
        v = v.clamp(0.0, 1.0);
    }
    let (mut l, mut o) = (t.lambda, t.omega);
    for i in 2..=t.octaves.max(1) {
        v += o * n(p * l);
        if i < t.octaves {
            l *= t.lambda;
            o *= t.omega;
        }
    }
    v
}

/// Vector turbulence: summed octaves of vector noise.
pub fn dturbulence(p: Vec3, t: &Turb) -> Vec3 {
    let mut v = dnoise(p);
    let (mut l, mut o) = (t.lambda, t.omega);
    for i in 2..=t.octaves.max(1) {
        v += dnoise(p * l) * o;
        if i < t.octaves {
            l *= t.lambda;
            o *= t.omega;
        }
    }
    v
}

/// POV-Ray's ten wave sources of `ripples` and `waves`: unit directions from vector
/// noise at `(i, 0, 0)` and frequencies from its LCG (seed -560851967).
pub fn wave_sources() -> &'static [(Vec3, f64)] {
    static W: OnceLock<Vec<(Vec3, f64)>> = OnceLock::new();
    W.get_or_init(|| make_wave_sources(10))
}

/// The first `n` of POV-Ray's wave sources (`global_settings {
/// number_of_waves n }`; the same sequence whatever `n`), at most 65536.
pub fn wave_sources_n(n: u32) -> &'static [(Vec3, f64)] {
    let n = n as usize;
    if n <= 10 {
        return &wave_sources()[..n];
    }
    const MAX: usize = 1 << 16;
    static W: OnceLock<Vec<(Vec3, f64)>> = OnceLock::new();
    &W.get_or_init(|| make_wave_sources(MAX))[..n.min(MAX)]
}

fn make_wave_sources(count: usize) -> Vec<(Vec3, f64)> {
    let mut state: i32 = -560_851_967;
    (0..count)
        .map(|i| {
            let d = dnoise(Vec3::new(i as f64, 0.0, 0.0));
            let len = d.length();
            let src = Vec3::new(d.x / len, d.y / len, d.z / len);
            state = state.wrapping_mul(1_812_433_253).wrapping_add(12345);
            let f = f64::from((state >> 16) & 0x7FFF) * 0.000_030_518_509_476 + 0.01;
            (src, f)
        })
        .collect()
}

/// POV-Ray's `cycloidal`: `sin(2π frac(v))`, odd in `v` (its arithmetic kept, for the
/// same last bits).
pub fn cycloidal(v: f64) -> f64 {
    let q = |x: f64| {
        let f = x - x.floor();
        (f * 50000.0 / 50000.0 * std::f64::consts::TAU).sin()
    };
    if v >= 0.0 {
        q(v)
    } else {
        -q(-v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern random numbers are MT19937's (seed 5489) over 2³²: its
    /// first output is 3499211612 and its 10000th 4123659995.
    #[test]
    fn pattern_rands_are_the_mersenne_twisters() {
        let r = pattern_rands();
        assert_eq!(r.len(), 32768);
        assert_eq!(r[0], 3_499_211_612.0 / 4_294_967_296.0);
        assert_eq!(r[9999], 4_123_659_995.0 / 4_294_967_296.0);
    }

    /// POV-Ray's crackle as it computes it: every one of the 81 cells in its
    /// order, the first three seeding the three nearest.
    fn crackle_every_cell(p: Vec3, c: &luz_scene::Crackle, generator: u8) -> f64 {
        let rands = pattern_rands();
        let flo = [
            (p.x - EPSILON).floor() as i64,
            (p.y - EPSILON).floor() as i64,
            (p.z - EPSILON).floor() as i64,
        ];
        let m = c.metric;
        let dist = |d: Vec3| match m {
            2.0 => d.length_squared(),
            1.0 => d.x.abs() + d.y.abs() + d.z.abs(),
            _ => d.x.abs().powf(m) + d.y.abs().powf(m) + d.z.abs().powf(m),
        };
        let mut best = [f64::INFINITY; 3];
        let mut nearest = Vec3::ZERO;
        for (i, off) in crackle_cells().iter().enumerate() {
            let (x, y, z) = (flo[0] + off[0], flo[1] + off[1], flo[2] + off[2]);
            let seed = hash3d(x, y, z);
            let at = |k: usize| rands[(seed + k) % rands.len()];
            let q = Vec3::new(x as f64 + at(0), y as f64 + at(1), z as f64 + at(2));
            let s = dist(q - p);
            if i < 3 {
                best[i] = s;
                if i == 0 || s < best[..i].iter().copied().fold(f64::INFINITY, f64::min) {
                    nearest = q;
                }
                if i == 2 {
                    best.sort_by(f64::total_cmp);
                }
            } else if s < best[0] {
                best = [s, best[0], best[1]];
                nearest = q;
            } else if s < best[1] {
                best = [best[0], s, best[1]];
            } else if s < best[2] {
                best[2] = s;
            }
        }
        let o = match m {
            2.0 => c.offset * c.offset,
            1.0 => c.offset,
            _ => c.offset.powf(m),
        };
        let root = |v: f64| match m {
            2.0 => v.sqrt(),
            1.0 => v,
            _ => v.powf(1.0 / m),
        };
        let best = if c.offset != 0.0 {
            best.map(|b| b + o)
        } else {
            best
        };
        let tf = if c.solid {
            noise(nearest, generator)
        } else {
            c.form.x * root(best[0]) + c.form.y * root(best[1]) + c.form.z * root(best[2])
        };
        tf.clamp(0.0, 1.0)
    }

    /// The cells `crackle` passes over by their bounds change nothing: the
    /// same values as every cell in POV-Ray's order, for several metrics,
    /// forms, offsets and solid, at random points and at lattice points.
    #[test]
    fn crackle_passing_over_far_cells_changes_nothing() {
        let mut state = 11u64;
        let mut x = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 40.0 - 20.0
        };
        for (metric, form, offset, solid) in [
            (2.0, Vec3::new(-1.0, 1.0, 0.0), 0.0, false),
            (1.0, Vec3::new(1.0, 0.0, 0.0), 0.0, false),
            (2.5, Vec3::new(-1.0, 1.0, 0.0), 0.3, false),
            (0.7, Vec3::new(0.5, -0.2, 0.9), 0.0, false),
            (6.0, Vec3::new(1.0, 1.0, 1.0), 0.1, false),
            (3.0, Vec3::ZERO, 0.0, true),
        ] {
            let c = luz_scene::Crackle {
                form,
                metric,
                offset,
                solid,
            };
            for i in 0..3000 {
                let mut p = Vec3::new(x(), x(), x());
                if i % 10 == 0 {
                    p = p.map(f64::round);
                }
                assert_eq!(
                    crackle(p, &c, 2).to_bits(),
                    crackle_every_cell(p, &c, 2).to_bits(),
                    "metric {metric} at {p:?}"
                );
            }
        }
    }

    /// `crackle` with `form <1, 0, 0>` is the distance to the nearest cell
    /// point, and the 81 cells it looks in always hold it: checked against
    /// every cell within 3 of the point's.
    #[test]
    fn crackle_finds_the_nearest_cell_point() {
        let rands = pattern_rands();
        let c = luz_scene::Crackle {
            form: Vec3::new(1.0, 0.0, 0.0),
            ..luz_scene::Crackle::default()
        };
        let mut state = 7u64;
        let mut x = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 40.0 - 20.0
        };
        for _ in 0..2000 {
            let p = Vec3::new(x(), x(), x());
            let f = [p.x.floor() as i64, p.y.floor() as i64, p.z.floor() as i64];
            let mut best = f64::INFINITY;
            for dx in -3..=3 {
                for dy in -3..=3 {
                    for dz in -3..=3 {
                        let (cx, cy, cz) = (f[0] + dx, f[1] + dy, f[2] + dz);
                        let s = hash3d(cx, cy, cz);
                        let q = Vec3::new(
                            cx as f64 + rands[s % 32768],
                            cy as f64 + rands[(s + 1) % 32768],
                            cz as f64 + rands[(s + 2) % 32768],
                        );
                        best = best.min((q - p).length());
                    }
                }
            }
            let got = crackle(p, &c, 2);
            assert!(
                (got - best.min(1.0)).abs() < 1e-12,
                "{p:?}: {got} against {best}"
            );
        }
    }

    #[test]
    fn tables_are_povray_shaped() {
        let t = tables();
        // The shuffle is a permutation, duplicated.
        let mut seen = vec![false; 4096];
        for &h in &t.hash[..4096] {
            assert!(!std::mem::replace(&mut seen[h as usize], true));
        }
        assert_eq!(&t.hash[..4096], &t.hash[4096..]);
        // POV-Ray's first entries of the permutation.
        assert_eq!(
            &t.hash[..8],
            &[2291, 2574, 3654, 1557, 1196, 3388, 2637, 1820]
        );
        // Values in [-1, 1] to six digits, each followed by its half; the first is -1.
        assert_eq!(t.r.len(), 534);
        assert_eq!(t.r[0], -1.0);
        for c in t.r.chunks(2) {
            assert!((-1.0..=1.0).contains(&c[0]) && c[1] == c[0] * 0.5);
        }
    }

    #[test]
    fn noise_is_continuous_bounded_and_varied() {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut sum = 0.0;
        let n = 20_000;
        for i in 0..n {
            let p = Vec3::new(
                i as f64 * 0.0137 - 50.0,
                (i % 97) as f64 * 0.31,
                -(i as f64) * 0.0071,
            );
            let v = noise(p, 2);
            assert!((0.0..=1.0).contains(&v));
            lo = lo.min(v);
            hi = hi.max(v);
            sum += v;
            // Continuous: a tiny step changes little.
            let e = noise(p + Vec3::splat(1e-7), 2);
            assert!((e - v).abs() < 1e-4, "{p:?}");
        }
        assert!(lo < 0.15 && hi > 0.85, "{lo} {hi}");
        let mean = sum / n as f64;
        assert!((mean - 0.5).abs() < 0.08, "{mean}");
        // Across lattice cells and in negative coordinates too.
        assert!(
            (noise(Vec3::new(-1e-12, 0.5, 0.5), 2) - noise(Vec3::new(1e-12, 0.5, 0.5), 2)).abs()
                < 1e-6
        );
        let d = dnoise(Vec3::new(0.3, 0.7, 0.1));
        assert!(d.length() > 0.0 && d.length() < 3.0);
    }

    #[test]
    fn cycloidal_is_a_sine() {
        assert!(cycloidal(0.25) > 0.9999 && cycloidal(-0.25) < -0.9999);
        assert!(cycloidal(0.0).abs() < 1e-12 && cycloidal(3.5).abs() < 1e-4);
    }
}
