//! `image_map`: a colour from an image at a point of pattern space, mapped the
//! way POV-Ray 3.7 maps it (`map_pos` and its interpolations in
//! `support/imageutil.cpp`): planar on the unit square of the x-y plane,
//! spherical by longitude and latitude about y, cylindrical, torus and angular;
//! repeated unless `once`; image rows top first, so y = 1 is the top row.

use std::f64::consts::PI;

use luz_math::Vec3;
use luz_scene::{Color, Image, ImageMap, ImageUse, MapType};

/// POV-Ray's `EPSILON` added to the pixel coordinates before wrapping.
const EPSILON: f64 = 1e-10;

/// `x` wrapped into `[0, n)`.
#[inline]
fn wrap(x: f64, n: f64) -> f64 {
    let r = x - (x / n).floor() * n;
    if r >= n || r < 0.0 {
        0.0
    } else {
        r
    }
}

/// Longitude about y as a fraction of a turn, from +x towards +z (POV-Ray's
/// `acos` form, 0 at the poles).
#[inline]
fn longitude(x: f64, z: f64) -> Option<f64> {
    let len = (x * x + z * z).sqrt();
    if len == 0.0 {
        return None;
    }
    let theta = if z == 0.0 {
        if x > 0.0 {
            0.0
        } else {
            PI
        }
    } else {
        let t = (x / len).clamp(-1.0, 1.0).acos();
        if z < 0.0 {
            2.0 * PI - t
        } else {
            t
        }
    };
    Some(theta / (2.0 * PI))
}

/// The image coordinates (x right, y up, in pixels, not yet wrapped) of `p`,
/// or `None` where the map leaves the point uncovered.
fn map_uv(m: &ImageMap, p: Vec3) -> Option<(f64, f64)> {
    let (w, h) = (f64::from(m.image.width), f64::from(m.image.height));
    match m.map_type {
        MapType::Planar => {
            if m.once && !((0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y)) {
                return None;
            }
            Some(((p.x * w) % w, (p.y * h) % h))
        }
        MapType::Spherical => {
            let len = p.length();
            if len == 0.0 {
                return None;
            }
            let d = p / len;
            let v = 0.5 + d.y.clamp(-1.0, 1.0).asin() / PI;
            let u = longitude(d.x, d.z).unwrap_or(0.0);
            Some((u * w, v * h))
        }
        MapType::Cylindrical => {
            if m.once && !(0.0..=1.0).contains(&p.y) {
                return None;
            }
            let v = (p.y * h) % h;
            let len = p.length();
            if len == 0.0 {
                return None;
            }
            let u = longitude(p.x / len, p.z / len)?;
            Some((u * w, v))
        }
        MapType::Torus(r0) => {
            let len = (p.x * p.x + p.z * p.z).sqrt();
            let theta = -longitude(p.x, p.z)? * 2.0 * PI;
            let x = len - r0;
            let l2 = (x * x + p.y * p.y).sqrt();
            if l2 == 0.0 {
                return None;
            }
            let mut phi = (-x / l2).clamp(-1.0, 1.0).acos();
            if p.y > 0.0 {
                phi = 2.0 * PI - phi;
            }
            Some((-theta / (2.0 * PI) * w, phi / (2.0 * PI) * h))
        }
        MapType::Angular => {
            let len = p.length();
            if len == 0.0 {
                return None;
            }
            let d = p / len;
            let r = if d.x == 0.0 && d.y == 0.0 {
                0.0
            } else {
                d.z.clamp(-1.0, 1.0).acos() / PI / (d.x * d.x + d.y * d.y).sqrt()
            };
            Some(((d.x * r + 1.0) / 2.0 * w, (d.y * r + 1.0) / 2.0 * h))
        }
    }
}

/// The pixel at integer coordinates (wrapped, or clamped to the edge with `once`).
#[inline]
fn pixel(image: &Image, once: bool, x: f64, y: f64) -> [f32; 4] {
    let (w, h) = (f64::from(image.width), f64::from(image.height));
    let (ix, iy) = if once {
        (
            x.clamp(0.0, w - 1.0) as usize,
            y.clamp(0.0, h - 1.0) as usize,
        )
    } else {
        (wrap(x, w) as usize, wrap(y, h) as usize)
    };
    let ix = ix.min(image.width as usize - 1);
    let iy = iy.min(image.height as usize - 1);
    image.pixels[iy * image.width as usize + ix]
}

/// Where pattern-space point `p` falls on the map's image: pixel
/// coordinates wrapped into the image (rows top down), or `None` where the
/// map does not cover `p` (or the image is empty).
fn covered(m: &ImageMap, p: Vec3) -> Option<(f64, f64)> {
    let image = &m.image;
    if image.width == 0 || image.height == 0 || image.pixels.is_empty() {
        return None;
    }
    let (x, y) = map_uv(m, p)?;
    let (w, h) = (f64::from(image.width), f64::from(image.height));
    let (x, y) = (x + EPSILON, y + EPSILON);
    if !(x.is_finite() && y.is_finite()) {
        return None;
    }
    if m.once && (x >= w || y >= h || x < 0.0 || y < 0.0) {
        return None;
    }
    // Image rows run top down.
    Some((wrap(x, w), wrap(-y, h)))
}

/// POV-Ray's `material_map` entry at pattern-space point `p`: the palette
/// index of the pixel there (without interpolation), else the red of the
/// map's colour there times 255; 0 where the map does not cover `p`.
pub fn material_index(m: &ImageMap, p: Vec3) -> usize {
    let Some((x, y)) = covered(m, p) else {
        return 0;
    };
    match index_at(m, x, y) {
        Some(i) => usize::from(i),
        None => (color_at(m, x, y)[0] * 255.0).max(0.0) as usize,
    }
}

/// The colour of the image map at pattern-space point `p`: clear (transmit 1)
/// where the map does not cover it.
pub fn image_map_color(m: &ImageMap, p: Vec3) -> Color {
    let clear = Color {
        rgb: Vec3::splat(1.0),
        filter: 0.0,
        transmit: 1.0,
    };
    let Some((x, y)) = covered(m, p) else {
        return clear;
    };
    let c = color_at(m, x, y);
    Color {
        rgb: Vec3::new(c[0], c[1], c[2]),
        filter: m.filter_all,
        transmit: c[3] + m.transmit_all,
    }
}

/// POV-Ray's grey of a colour.
#[inline]
fn grey(c: [f64; 4]) -> f64 {
    0.297 * c[0] + 0.589 * c[1] + 0.114 * c[2]
}

/// The palette index at wrapped pixel coordinates `(x, y)`, where the image
/// has one and is not interpolated (POV-Ray's `index`, else −1).
fn index_at(m: &ImageMap, x: f64, y: f64) -> Option<u8> {
    let indices = m.indices.as_ref().filter(|_| m.interpolate == 0)?;
    let width = m.image.width as usize;
    let ix = (x as usize).min(width - 1);
    let iy = (y as usize).min(m.image.height as usize - 1);
    indices.get(iy * width + ix).copied()
}

/// POV-Ray 3.7's `image_pattern` at pattern-space point `p`: the grey of
/// the image there (its transparency with `use_alpha`, or its red where it
/// has none), clamped to [0, 1]; 0 where the map does not cover `p`. (POV-Ray
/// 3.7 marks every image pattern as using its colours, so a palette index is
/// never read here.)
pub fn pattern_value(m: &ImageMap, p: Vec3) -> f64 {
    let Some((x, y)) = covered(m, p) else {
        return 0.0;
    };
    let c = color_at(m, x, y);
    let v = match m.usage {
        ImageUse::Alpha => c[3],
        ImageUse::Red => c[0],
        ImageUse::Color | ImageUse::Index => grey(c),
    };
    v.clamp(0.0, 1.0)
}

/// POV-Ray 3.7's `bump_map` at pattern-space point `p` of the unit normal
/// `n` (pattern space): the normal of the triangle of heights at the pixel
/// and at its neighbours one pixel left and right on the next row
/// (`bump_size` × the grey, or × the palette index with `use_index`), turned
/// from the image's frame (height along y) into the frame of `n`. Where the
/// map does not cover `p`, `n` itself.
pub fn bump_normal(m: &ImageMap, p: Vec3, n: Vec3, amount: f64) -> Vec3 {
    const EPS: f64 = 1e-10;
    let Some((x, y)) = covered(m, p) else {
        return n;
    };
    let (w, h) = (f64::from(m.image.width), f64::from(m.image.height));
    let step = |v: f64, d: f64, size: f64| {
        let v = v + d;
        if v < 0.0 {
            v + size
        } else if v >= size {
            v - size
        } else {
            v
        }
    };
    let (x2, y2) = (step(x, -1.0, w), step(y, 1.0, h));
    let x3 = step(x2, 2.0, w);
    let at = [(x, y), (x2, y2), (x3, y2)];
    let indices = at.map(|(x, y)| index_at(m, x, y));
    let heights: [f64; 3] = match (m.usage, indices) {
        (ImageUse::Index, [Some(a), Some(b), Some(c)]) => [a, b, c].map(f64::from),
        _ => at.map(|(x, y)| grey(color_at(m, x, y))),
    };
    let [h1, h2, h3] = heights.map(|v| v * amount);
    let (p1, p2, p3) = (
        Vec3::new(0.0, h1, 0.0),
        Vec3::new(-1.0, h2, 1.0),
        Vec3::new(1.0, h3, 1.0),
    );
    let bump = (p3 - p2).cross(p1 - p2).normalize();
    let mut yp = n;
    let mut xp = yp.cross(Vec3::Y);
    let mut len = xp.length();
    if len < EPS {
        yp = if (n.y - 1.0).abs() < EPS {
            Vec3::Y
        } else {
            -Vec3::Y
        };
        xp = Vec3::X;
        len = 1.0;
    }
    let xp = xp / len;
    let zp = xp.cross(yp).normalize();
    xp * bump.x + yp * bump.y - zp * bump.z
}

/// The image's colour (`[r, g, b, transmit]`, interpolated as the map says)
/// at wrapped pixel coordinates `(x, y)`.
fn color_at(m: &ImageMap, x: f64, y: f64) -> [f64; 4] {
    let image = &m.image;
    let once = m.once;
    let px = |x: f64, y: f64| pixel(image, once, x, y).map(f64::from);
    let c: [f64; 4] = match m.interpolate {
        2 | 4 => {
            let (x, y) = (x + 0.5, y + 0.5);
            let (ix, iy) = (x.trunc(), y.trunc());
            let corners = [
                px(ix, iy),
                px(ix - 1.0, iy),
                px(ix, iy - 1.0),
                px(ix - 1.0, iy - 1.0),
            ];
            let (p, q) = (x - ix, y - iy);
            let f = if m.interpolate == 2 {
                [p * q, (1.0 - p) * q, p * (1.0 - q), (1.0 - p) * (1.0 - q)]
            } else {
                let sq = |a: f64, b: f64| 1.0 / (a * a + b * b);
                let wts = [
                    sq(1.0 - p, 1.0 - q),
                    sq(p, 1.0 - q),
                    sq(1.0 - p, q),
                    sq(p, q),
                ];
                let s: f64 = wts.iter().sum();
                if s.is_finite() {
                    wts.map(|v| v / s)
                } else {
                    // Exactly on a pixel centre.
                    wts.map(|v| if v.is_infinite() { 1.0 } else { 0.0 })
                }
            };
            let mut acc = [0.0; 4];
            for (c, k) in corners.iter().zip(f) {
                for (a, v) in acc.iter_mut().zip(c) {
                    *a += v * k;
                }
            }
            acc
        }
        3 => {
            let (x, y) = (x + 0.5, y + 0.5);
            let (ix, iy) = (x.trunc(), y.trunc());
            let cubic = |t: f64| {
                let p = t - t.trunc();
                let q = 1.0 - p;
                [
                    -0.5 * p * q * q,
                    0.5 * q * (q * (3.0 * p + 1.0) + 1.0),
                    0.5 * p * (p * (3.0 * q + 1.0) + 1.0),
                    -0.5 * q * p * p,
                ]
            };
            let (fx, fy) = (cubic(x), cubic(y));
            let mut acc = [0.0; 4];
            for (i, wx) in fx.iter().enumerate() {
                for (j, wy) in fy.iter().enumerate() {
                    let c = px(ix + i as f64 - 2.0, iy + j as f64 - 2.0);
                    for (a, v) in acc.iter_mut().zip(c) {
                        *a += v * wx * wy;
                    }
                }
            }
            acc
        }
        _ => px(x, y),
    };
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    /// A 4 × 2 image whose pixel (x, y) has red x/4 and green y/2.
    fn map(map_type: MapType, interpolate: u8, once: bool) -> ImageMap {
        let pixels = (0..2)
            .flat_map(|y| (0..4).map(move |x| [x as f32 / 4.0, y as f32 / 2.0, 0.0, 0.0]))
            .collect();
        ImageMap {
            image: Arc::new(Image {
                path: "test".into(),
                width: 4,
                height: 2,
                pixels,
                high_dynamic_range: false,
            }),
            map_type,
            interpolate,
            once,
            filter_all: 0.0,
            transmit_all: 0.0,
            indices: None,
            usage: ImageUse::Index,
        }
    }

    #[test]
    fn planar_maps_the_unit_square_with_the_top_row_at_y_one() {
        let m = map(MapType::Planar, 0, false);
        // Near the top-left corner: pixel (0, 0).
        let c = image_map_color(&m, Vec3::new(0.1, 0.9, 0.0));
        assert_eq!((c.rgb.x, c.rgb.y), (0.0, 0.0));
        // Bottom right: pixel (3, 1).
        let c = image_map_color(&m, Vec3::new(0.9, 0.1, 5.0));
        assert_eq!((c.rgb.x, c.rgb.y), (0.75, 0.5));
        // Repeated beyond the square, and clear there with `once`.
        let c = image_map_color(&m, Vec3::new(1.9, -0.9, 0.0));
        assert_eq!((c.rgb.x, c.rgb.y), (0.75, 0.5));
        let once = map(MapType::Planar, 0, true);
        assert_eq!(
            image_map_color(&once, Vec3::new(1.5, 0.5, 0.0)).transmit,
            1.0
        );
    }

    #[test]
    fn spherical_maps_longitude_from_x_towards_z_and_latitude_up() {
        let m = map(MapType::Spherical, 0, false);
        // +x, on the equator just above: column 0, top row (y > 0 is the upper half).
        let c = image_map_color(&m, Vec3::new(1.0, 0.1, 0.001));
        assert_eq!((c.rgb.x, c.rgb.y), (0.0, 0.0));
        // +z is a quarter turn: column 1; below the equator: row 1.
        let c = image_map_color(&m, Vec3::new(-0.001, -0.1, 1.0));
        assert_eq!((c.rgb.x, c.rgb.y), (0.25, 0.5));
        // −z is three quarters: column 3.
        let c = image_map_color(&m, Vec3::new(0.001, 0.5, -1.0));
        assert_eq!(c.rgb.x, 0.75);
    }

    #[test]
    fn bilinear_interpolation_blends_neighbouring_pixels() {
        let m = map(MapType::Planar, 2, false);
        // Halfway between the centres of pixels 1 and 2 of the top row.
        let c = image_map_color(&m, Vec3::new(0.5, 0.75, 0.0));
        assert!((c.rgb.x - 0.375).abs() < 1e-6, "{c:?}");
        // At a pixel centre it is that pixel.
        let c = image_map_color(&m, Vec3::new(0.375, 0.75, 0.0));
        assert!((c.rgb.x - 0.25).abs() < 1e-6, "{c:?}");
        let c = image_map_color(&map(MapType::Planar, 4, false), Vec3::new(0.375, 0.75, 0.0));
        assert!((c.rgb.x - 0.25).abs() < 1e-6, "{c:?}");
    }
}
