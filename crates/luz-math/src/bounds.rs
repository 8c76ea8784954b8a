//! Axis-aligned bounding boxes.

use crate::{Transform, Vec3};

/// An axis-aligned box; empty when `min > max` on any axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds3 {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Bounds3 {
    /// The empty box (the identity of `union`).
    pub const EMPTY: Bounds3 = Bounds3 {
        min: Vec3::splat(f64::INFINITY),
        max: Vec3::splat(f64::NEG_INFINITY),
    };
    /// All of space.
    pub const INFINITE: Bounds3 = Bounds3 {
        min: Vec3::splat(f64::NEG_INFINITY),
        max: Vec3::splat(f64::INFINITY),
    };
    /// The box spanned by two corners in any order.
    pub fn new(a: Vec3, b: Vec3) -> Bounds3 {
        Bounds3 {
            min: a.min(b),
            max: a.max(b),
        }
    }
    /// True when the box contains no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }
    /// True when every coordinate of both corners is finite.
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }
    /// The smallest box containing both.
    pub fn union(&self, o: &Bounds3) -> Bounds3 {
        Bounds3 {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    /// The box grown to contain `p`.
    pub fn include(&self, p: Vec3) -> Bounds3 {
        Bounds3 {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }
    /// The common part of both boxes.
    pub fn intersect(&self, o: &Bounds3) -> Bounds3 {
        Bounds3 {
            min: self.min.max(o.min),
            max: self.max.min(o.max),
        }
    }
    /// Extent along each axis.
    pub fn diagonal(&self) -> Vec3 {
        self.max - self.min
    }
    /// Centre point.
    pub fn centroid(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// Surface area (0 for an empty box).
    pub fn surface_area(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let d = self.diagonal();
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }
    /// True when `p` is inside or on the boundary.
    pub fn contains(&self, p: Vec3) -> bool {
        p.x >= self.min.x
            && p.x <= self.max.x
            && p.y >= self.min.y
            && p.y <= self.max.y
            && p.z >= self.min.z
            && p.z <= self.max.z
    }
    /// The bounds of this box after `transform` (the box of its eight transformed corners).
    pub fn transformed(&self, transform: &Transform) -> Bounds3 {
        if self.is_empty() {
            return *self;
        }
        if !self.is_finite() {
            return Bounds3::INFINITE;
        }
        let mut out = Bounds3::EMPTY;
        for i in 0..8 {
            let p = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            out = out.include(transform.point(p));
        }
        out
    }
}
