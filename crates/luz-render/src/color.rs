//! `Rgb`: the renderer's colour type for light quantities (radiance, throughput,
//! reflectance), linear RGB in the scene's primaries. It is its own type, not a
//! `Vec3`, so that colours and geometry cannot be mixed by accident, and so that it
//! can later become a spectral sample without touching geometry code.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Sub};

use luz_math::Vec3;

/// Linear RGB. The unit is whatever the quantity carries (radiance in
/// W·m⁻²·sr⁻¹ per channel, a dimensionless reflectance or throughput, …): each
/// use says which.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rgb {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
}

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb::new(0.0, 0.0, 0.0);
    /// White (1 in every channel).
    pub const WHITE: Rgb = Rgb::new(1.0, 1.0, 1.0);

    /// A colour from its channels.
    pub const fn new(r: f64, g: f64, b: f64) -> Rgb {
        Rgb { r, g, b }
    }

    /// The same value in every channel.
    pub const fn splat(v: f64) -> Rgb {
        Rgb::new(v, v, v)
    }

    /// Luminance (Rec. 709 / sRGB primaries).
    pub fn luminance(self) -> f64 {
        0.212671 * self.r + 0.715160 * self.g + 0.072169 * self.b
    }

    /// The largest channel.
    pub fn max_channel(self) -> f64 {
        self.r.max(self.g).max(self.b)
    }

    /// The mean of the channels.
    pub fn average(self) -> f64 {
        (self.r + self.g + self.b) / 3.0
    }

    /// True when every channel is 0.
    pub fn is_black(self) -> bool {
        self.r == 0.0 && self.g == 0.0 && self.b == 0.0
    }

    /// True when every channel is finite.
    pub fn is_finite(self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite()
    }

    /// Each channel through `f`.
    pub fn map(self, f: impl Fn(f64) -> f64) -> Rgb {
        Rgb::new(f(self.r), f(self.g), f(self.b))
    }

    /// Channels clamped to be at least 0.
    pub fn max_zero(self) -> Rgb {
        self.map(|v| v.max(0.0))
    }

    /// Channels as an array.
    pub fn to_array(self) -> [f64; 3] {
        [self.r, self.g, self.b]
    }

    /// Channels as `f32`, for films and files.
    pub fn to_f32(self) -> [f32; 3] {
        [self.r as f32, self.g as f32, self.b as f32]
    }
}

impl From<Vec3> for Rgb {
    /// A scene colour (`luz_scene` keeps colours as `Vec3`).
    fn from(v: Vec3) -> Rgb {
        Rgb::new(v.x, v.y, v.z)
    }
}

impl From<Rgb> for Vec3 {
    fn from(c: Rgb) -> Vec3 {
        Vec3::new(c.r, c.g, c.b)
    }
}

impl Add for Rgb {
    type Output = Rgb;
    fn add(self, o: Rgb) -> Rgb {
        Rgb::new(self.r + o.r, self.g + o.g, self.b + o.b)
    }
}

impl Sub for Rgb {
    type Output = Rgb;
    fn sub(self, o: Rgb) -> Rgb {
        Rgb::new(self.r - o.r, self.g - o.g, self.b - o.b)
    }
}

impl Mul for Rgb {
    type Output = Rgb;
    fn mul(self, o: Rgb) -> Rgb {
        Rgb::new(self.r * o.r, self.g * o.g, self.b * o.b)
    }
}

impl Mul<f64> for Rgb {
    type Output = Rgb;
    fn mul(self, s: f64) -> Rgb {
        Rgb::new(self.r * s, self.g * s, self.b * s)
    }
}

impl Div<f64> for Rgb {
    type Output = Rgb;
    fn div(self, s: f64) -> Rgb {
        Rgb::new(self.r / s, self.g / s, self.b / s)
    }
}

impl AddAssign for Rgb {
    fn add_assign(&mut self, o: Rgb) {
        *self = *self + o;
    }
}

impl MulAssign for Rgb {
    fn mul_assign(&mut self, o: Rgb) {
        *self = *self * o;
    }
}

impl MulAssign<f64> for Rgb {
    fn mul_assign(&mut self, s: f64) {
        *self = *self * s;
    }
}
