//! Four `f32` lanes: SSE on x86-64 (part of the baseline, so no runtime
//! detection), plain arrays elsewhere. Every operation is IEEE-exact and has the
//! same result on both paths, so SIMD and scalar code agree bit for bit:
//! `min(a, b)` is `if a < b { a } else { b }` per lane (SSE's `minps`), and
//! `max(a, b)` is `if a > b { a } else { b }`, so a NaN in `a` yields `b`.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Four lanes of `f32`.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct F4(
    #[cfg(target_arch = "x86_64")] __m128,
    #[cfg(not(target_arch = "x86_64"))] [f32; 4],
);

/// A lane mask from a comparison.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct M4(
    #[cfg(target_arch = "x86_64")] __m128,
    #[cfg(not(target_arch = "x86_64"))] [bool; 4],
);

#[cfg(target_arch = "x86_64")]
mod imp {
    use super::*;

    // SAFETY (every function here): SSE and SSE2 are part of the x86-64 baseline, so the
    // intrinsics are always available; the loads and stores go through references to
    // `[f32; 4]`, which are valid for 16 bytes (`loadu`/`storeu` need no alignment).
    impl F4 {
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            unsafe { F4(_mm_set1_ps(x)) }
        }
        #[inline(always)]
        pub fn load(a: &[f32; 4]) -> F4 {
            unsafe { F4(_mm_loadu_ps(a.as_ptr())) }
        }
        #[inline(always)]
        pub fn to_array(self) -> [f32; 4] {
            let mut out = [0.0f32; 4];
            unsafe { _mm_storeu_ps(out.as_mut_ptr(), self.0) };
            out
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            unsafe { F4(_mm_add_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            unsafe { F4(_mm_sub_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            unsafe { F4(_mm_mul_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            unsafe { F4(_mm_div_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            unsafe { F4(_mm_min_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            unsafe { F4(_mm_max_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn lt(self, o: F4) -> M4 {
            unsafe { M4(_mm_cmplt_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn le(self, o: F4) -> M4 {
            unsafe { M4(_mm_cmple_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn gt(self, o: F4) -> M4 {
            unsafe { M4(_mm_cmpgt_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn eq(self, o: F4) -> M4 {
            unsafe { M4(_mm_cmpeq_ps(self.0, o.0)) }
        }
        /// Lanes truncated towards zero (for lanes in i32's range).
        #[inline(always)]
        pub fn to_i32(self) -> [i32; 4] {
            let mut out = [0i32; 4];
            unsafe { _mm_storeu_si128(out.as_mut_ptr().cast(), _mm_cvttps_epi32(self.0)) };
            out
        }
    }

    impl M4 {
        #[inline(always)]
        pub fn and(self, o: M4) -> M4 {
            unsafe { M4(_mm_and_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn or(self, o: M4) -> M4 {
            unsafe { M4(_mm_or_ps(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn and_not(self, o: M4) -> M4 {
            // self & !o
            unsafe { M4(_mm_andnot_ps(o.0, self.0)) }
        }
        #[inline(always)]
        pub fn bits(self) -> u32 {
            unsafe { _mm_movemask_ps(self.0) as u32 }
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    use super::*;

    #[inline(always)]
    fn map2(a: [f32; 4], b: [f32; 4], f: impl Fn(f32, f32) -> f32) -> [f32; 4] {
        [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
    }
    #[inline(always)]
    fn cmp(a: [f32; 4], b: [f32; 4], f: impl Fn(f32, f32) -> bool) -> [bool; 4] {
        [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
    }

    impl F4 {
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        pub fn load(a: &[f32; 4]) -> F4 {
            F4(*a)
        }
        #[inline(always)]
        pub fn to_array(self) -> [f32; 4] {
            self.0
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            F4(map2(self.0, o.0, |a, b| a + b))
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            F4(map2(self.0, o.0, |a, b| a - b))
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            F4(map2(self.0, o.0, |a, b| a * b))
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            F4(map2(self.0, o.0, |a, b| a / b))
        }
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            F4(map2(self.0, o.0, |a, b| if a < b { a } else { b }))
        }
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            F4(map2(self.0, o.0, |a, b| if a > b { a } else { b }))
        }
        #[inline(always)]
        pub fn lt(self, o: F4) -> M4 {
            M4(cmp(self.0, o.0, |a, b| a < b))
        }
        #[inline(always)]
        pub fn le(self, o: F4) -> M4 {
            M4(cmp(self.0, o.0, |a, b| a <= b))
        }
        #[inline(always)]
        pub fn gt(self, o: F4) -> M4 {
            M4(cmp(self.0, o.0, |a, b| a > b))
        }
        #[inline(always)]
        pub fn eq(self, o: F4) -> M4 {
            M4(cmp(self.0, o.0, |a, b| a == b))
        }
        #[inline(always)]
        pub fn to_i32(self) -> [i32; 4] {
            self.0.map(|x| x as i32)
        }
    }

    impl M4 {
        #[inline(always)]
        pub fn and(self, o: M4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] && o.0[i]))
        }
        #[inline(always)]
        pub fn or(self, o: M4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] || o.0[i]))
        }
        #[inline(always)]
        pub fn and_not(self, o: M4) -> M4 {
            M4([0, 1, 2, 3].map(|i| self.0[i] && !o.0[i]))
        }
        #[inline(always)]
        pub fn bits(self) -> u32 {
            (0..4).map(|i| u32::from(self.0[i]) << i).sum()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_behave_like_scalar_code() {
        let a = F4::load(&[1.0, f32::NAN, -0.0, 3.0]);
        let b = F4::load(&[2.0, 5.0, 0.0, f32::NAN]);
        // min/max: the second operand wins on NaN or equality.
        let mn = a.min(b).to_array();
        assert_eq!(mn[0], 1.0);
        assert_eq!(mn[1], 5.0);
        assert!(mn[2] == 0.0 && mn[2].is_sign_positive());
        assert!(mn[3].is_nan());
        let mx = a.max(b).to_array();
        assert_eq!(mx[0], 2.0);
        assert_eq!(mx[1], 5.0);
        assert!(mx[3].is_nan());
        assert_eq!(a.lt(b).bits(), 0b0001);
        assert_eq!(a.le(b).bits(), 0b0101);
        assert_eq!(a.eq(b).bits(), 0b0100);
        assert_eq!(b.gt(a).bits(), 0b0001);
        assert_eq!(a.lt(b).or(a.eq(b)).bits(), 0b0101);
        assert_eq!(a.le(b).and_not(a.eq(b)).bits(), 0b0001);
        let q = F4::splat(1.0)
            .div(F4::load(&[3.0, 7.0, 0.0, -2.0]))
            .to_array();
        assert_eq!(q, [1.0 / 3.0, 1.0 / 7.0, f32::INFINITY, -0.5]);
        let s = a.add(b).sub(b).mul(F4::splat(2.0)).to_array();
        assert_eq!(s[0], 2.0);
    }

    #[test]
    fn eight_lanes_agree_on_both_paths() {
        let a = [1.0, f32::NAN, -0.0, 3.0, -5.0, f32::INFINITY, 2.0, 7.0];
        let b = [2.0, 5.0, 0.0, f32::NAN, -6.0, 1.0, 2.0, f32::NEG_INFINITY];
        let (x, y) = (F8x2::load(&a), F8x2::load(&b));
        let pair = (
            x.min(y).to_array(),
            x.max(y).to_array(),
            x.sub(y).mul(y).to_array(),
            x.le(y).bits(),
        );
        assert_eq!(pair.3, 0b0100_0101);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            #[target_feature(enable = "avx")]
            fn on_avx(a: &[f32; 8], b: &[f32; 8]) -> ([f32; 8], [f32; 8], [f32; 8], u32) {
                let (x, y) = (avx::F8::load(a), avx::F8::load(b));
                (
                    x.min(y).to_array(),
                    x.max(y).to_array(),
                    x.sub(y).mul(y).to_array(),
                    x.le(y).bits(),
                )
            }
            // SAFETY: AVX is present.
            let wide = unsafe { on_avx(&a, &b) };
            // The same bits, except that any NaN matches any NaN (its payload and
            // sign depend on the operand order the optimiser picks).
            let bits = |v: [f32; 8]| v.map(|x| if x.is_nan() { u32::MAX } else { x.to_bits() });
            assert_eq!(bits(wide.0), bits(pair.0));
            assert_eq!(bits(wide.1), bits(pair.1));
            assert_eq!(bits(wide.2), bits(pair.2));
            assert_eq!(wide.3, pair.3);
        }
    }
}

/// Eight `f32` lanes as two [`F4`] halves: the baseline for 8-wide nodes.
#[derive(Clone, Copy, Debug)]
pub struct F8x2(F4, F4);

/// The mask of an [`F8x2`] comparison.
#[derive(Clone, Copy, Debug)]
pub struct M8x2(M4, M4);

impl F8x2 {
    /// All lanes `x`.
    #[inline(always)]
    pub fn splat(x: f32) -> F8x2 {
        F8x2(F4::splat(x), F4::splat(x))
    }
    /// Lanes from memory.
    #[inline(always)]
    pub fn load(a: &[f32; 8]) -> F8x2 {
        let (l, h) = a.split_at(4);
        F8x2(
            F4::load(l.try_into().expect("four")),
            F4::load(h.try_into().expect("four")),
        )
    }
    /// Lanes to memory.
    #[inline(always)]
    pub fn to_array(self) -> [f32; 8] {
        let (l, h) = (self.0.to_array(), self.1.to_array());
        [l[0], l[1], l[2], l[3], h[0], h[1], h[2], h[3]]
    }
    /// `self - o`.
    #[inline(always)]
    pub fn sub(self, o: F8x2) -> F8x2 {
        F8x2(self.0.sub(o.0), self.1.sub(o.1))
    }
    /// `self * o`.
    #[inline(always)]
    pub fn mul(self, o: F8x2) -> F8x2 {
        F8x2(self.0.mul(o.0), self.1.mul(o.1))
    }
    /// As [`F4::min`].
    #[inline(always)]
    pub fn min(self, o: F8x2) -> F8x2 {
        F8x2(self.0.min(o.0), self.1.min(o.1))
    }
    /// As [`F4::max`].
    #[inline(always)]
    pub fn max(self, o: F8x2) -> F8x2 {
        F8x2(self.0.max(o.0), self.1.max(o.1))
    }
    /// `self <= o`.
    #[inline(always)]
    pub fn le(self, o: F8x2) -> M8x2 {
        M8x2(self.0.le(o.0), self.1.le(o.1))
    }
}

impl M8x2 {
    /// One bit per lane.
    #[inline(always)]
    pub fn bits(self) -> u32 {
        self.0.bits() | self.1.bits() << 4
    }
}

/// Eight lanes in one AVX register. Every method needs AVX: call them only from
/// functions compiled with it (see `is_x86_feature_detected!("avx")`).
#[cfg(target_arch = "x86_64")]
pub mod avx {
    use std::arch::x86_64::*;

    /// Eight `f32` lanes.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct F8(__m256);

    /// The mask of an [`F8`] comparison.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct M8(__m256);

    // SAFETY (the `unsafe` blocks below): the functions are compiled with AVX and
    // only run where it is present; loads and stores go through `[f32; 8]` references.
    impl F8 {
        /// All lanes `x`.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn splat(x: f32) -> F8 {
            F8(_mm256_set1_ps(x))
        }
        /// Lanes from memory.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn load(a: &[f32; 8]) -> F8 {
            F8(unsafe { _mm256_loadu_ps(a.as_ptr()) })
        }
        /// Lanes to memory.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn to_array(self) -> [f32; 8] {
            let mut out = [0.0f32; 8];
            unsafe { _mm256_storeu_ps(out.as_mut_ptr(), self.0) };
            out
        }
        /// `self - o`.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn sub(self, o: F8) -> F8 {
            F8(_mm256_sub_ps(self.0, o.0))
        }
        /// `self * o`.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn mul(self, o: F8) -> F8 {
            F8(_mm256_mul_ps(self.0, o.0))
        }
        /// `if self < o { self } else { o }` per lane.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn min(self, o: F8) -> F8 {
            F8(_mm256_min_ps(self.0, o.0))
        }
        /// `if self > o { self } else { o }` per lane.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn max(self, o: F8) -> F8 {
            F8(_mm256_max_ps(self.0, o.0))
        }
        /// `self <= o` (ordered: false with a NaN).
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn le(self, o: F8) -> M8 {
            M8(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0))
        }
    }

    impl M8 {
        /// One bit per lane.
        #[inline]
        #[target_feature(enable = "avx")]
        pub fn bits(self) -> u32 {
            _mm256_movemask_ps(self.0) as u32
        }
    }
}
