//! Affine transforms as 4x4 matrices with their inverses, composed in POV-Ray's
//! order: each new transform applies after the ones before it.

use crate::Vec3;

/// A row-major 4x4 matrix acting on column vectors (`p' = M p`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Matrix4 {
    /// Rows of the matrix.
    pub m: [[f64; 4]; 4],
}

impl Matrix4 {
    /// The identity.
    pub const IDENTITY: Matrix4 = Matrix4 {
        m: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };
    /// Matrix product `self * o` (apply `o` first).
    pub fn mul(&self, o: &Matrix4) -> Matrix4 {
        let mut r = [[0.0; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..4).map(|k| self.m[i][k] * o.m[k][j]).sum();
            }
        }
        Matrix4 { m: r }
    }
    /// The transpose.
    pub fn transpose(&self) -> Matrix4 {
        let mut r = [[0.0; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = self.m[j][i];
            }
        }
        Matrix4 { m: r }
    }
    /// The inverse by Gauss-Jordan elimination with partial pivoting, or `None` when singular.
    pub fn inverse(&self) -> Option<Matrix4> {
        let mut a = self.m;
        let mut inv = Matrix4::IDENTITY.m;
        for col in 0..4 {
            let pivot = (col..4)
                .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
                .unwrap_or(col);
            if a[pivot][col].abs() < 1e-300 {
                return None;
            }
            a.swap(col, pivot);
            inv.swap(col, pivot);
            let p = a[col][col];
            for j in 0..4 {
                a[col][j] /= p;
                inv[col][j] /= p;
            }
            for i in 0..4 {
                if i != col {
                    let f = a[i][col];
                    if f != 0.0 {
                        for j in 0..4 {
                            a[i][j] -= f * a[col][j];
                            inv[i][j] -= f * inv[col][j];
                        }
                    }
                }
            }
        }
        Some(Matrix4 { m: inv })
    }
}

/// An invertible affine transform that keeps its inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Forward matrix (object to world, for an object's transform).
    pub matrix: Matrix4,
    /// Its inverse.
    pub inverse: Matrix4,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        matrix: Matrix4::IDENTITY,
        inverse: Matrix4::IDENTITY,
    };
    /// From a matrix; `None` when it is singular.
    pub fn from_matrix(matrix: Matrix4) -> Option<Transform> {
        Some(Transform {
            inverse: matrix.inverse()?,
            matrix,
        })
    }
    /// A translation by `v`.
    pub fn translate(v: Vec3) -> Transform {
        let mut m = Matrix4::IDENTITY;
        let mut i = Matrix4::IDENTITY;
        for a in 0..3 {
            m.m[a][3] = v[a];
            i.m[a][3] = -v[a];
        }
        Transform {
            matrix: m,
            inverse: i,
        }
    }
    /// A scale by `v`; `None` when a component is zero.
    pub fn scale(v: Vec3) -> Option<Transform> {
        if v.x == 0.0 || v.y == 0.0 || v.z == 0.0 {
            return None;
        }
        let mut m = Matrix4::IDENTITY;
        let mut i = Matrix4::IDENTITY;
        for a in 0..3 {
            m.m[a][a] = v[a];
            i.m[a][a] = 1.0 / v[a];
        }
        Some(Transform {
            matrix: m,
            inverse: i,
        })
    }
    /// POV-Ray's `rotate <ax, ay, az>`: degrees about x, then y, then z, each by the
    /// left-hand rule of POV-Ray's left-handed space.
    pub fn rotate_degrees(v: Vec3) -> Transform {
        let mut t = Transform::IDENTITY;
        for axis in 0..3 {
            let a = v[axis].to_radians();
            if a == 0.0 {
                continue;
            }
            let (s, c) = a.sin_cos();
            let mut m = Matrix4::IDENTITY;
            let (i, j) = match axis {
                0 => (1, 2),
                1 => (2, 0),
                _ => (0, 1),
            };
            m.m[i][i] = c;
            m.m[i][j] = -s;
            m.m[j][i] = s;
            m.m[j][j] = c;
            let r = Transform {
                matrix: m,
                inverse: m.transpose(),
            };
            t = t.then(&r);
        }
        t
    }
    /// Rotation by `angle` radians about the unit `axis` (right-hand rule in the
    /// coordinate sense; same convention as `rotate_degrees`).
    pub fn rotate_axis(axis: Vec3, angle: f64) -> Transform {
        let a = axis.normalize();
        let (s, c) = angle.sin_cos();
        let t = 1.0 - c;
        let m = Matrix4 {
            m: [
                [
                    t * a.x * a.x + c,
                    t * a.x * a.y - s * a.z,
                    t * a.x * a.z + s * a.y,
                    0.0,
                ],
                [
                    t * a.x * a.y + s * a.z,
                    t * a.y * a.y + c,
                    t * a.y * a.z - s * a.x,
                    0.0,
                ],
                [
                    t * a.x * a.z - s * a.y,
                    t * a.y * a.z + s * a.x,
                    t * a.z * a.z + c,
                    0.0,
                ],
                [0.0, 0.0, 0.0, 1.0],
            ],
        };
        Transform {
            matrix: m,
            inverse: m.transpose(),
        }
    }
    /// `self` followed by `next`.
    pub fn then(&self, next: &Transform) -> Transform {
        Transform {
            matrix: next.matrix.mul(&self.matrix),
            inverse: self.inverse.mul(&next.inverse),
        }
    }
    /// The inverse transform.
    pub fn inverted(&self) -> Transform {
        Transform {
            matrix: self.inverse,
            inverse: self.matrix,
        }
    }
    /// True when this is exactly the identity.
    pub fn is_identity(&self) -> bool {
        self.matrix == Matrix4::IDENTITY
    }
    /// Transform a point.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        apply_point(&self.matrix, p)
    }
    /// Transform a direction (no translation).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        apply_vector(&self.matrix, v)
    }
    /// Inverse-transform a point.
    #[inline]
    pub fn inverse_point(&self, p: Vec3) -> Vec3 {
        apply_point(&self.inverse, p)
    }
    /// Inverse-transform a direction.
    #[inline]
    pub fn inverse_vector(&self, v: Vec3) -> Vec3 {
        apply_vector(&self.inverse, v)
    }
    /// Apply the transpose of the linear part (takes a world normal to object space,
    /// up to length: the inverse of [`Transform::normal`]).
    #[inline]
    pub fn transpose_vector(&self, v: Vec3) -> Vec3 {
        let m = &self.matrix.m;
        Vec3::new(
            m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z,
            m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
            m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z,
        )
    }
    /// Transform a surface normal (by the inverse transpose); not normalised.
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        let m = &self.inverse.m;
        Vec3::new(
            m[0][0] * n.x + m[1][0] * n.y + m[2][0] * n.z,
            m[0][1] * n.x + m[1][1] * n.y + m[2][1] * n.z,
            m[0][2] * n.x + m[1][2] * n.y + m[2][2] * n.z,
        )
    }
}

#[inline]
fn apply_point(m: &Matrix4, p: Vec3) -> Vec3 {
    let m = &m.m;
    Vec3::new(
        m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
        m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
        m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3],
    )
}

#[inline]
fn apply_vector(m: &Matrix4, v: Vec3) -> Vec3 {
    let m = &m.m;
    Vec3::new(
        m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
        m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
        m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-9
    }

    #[test]
    fn povray_rotation_direction() {
        // POV-Ray: rotate 90*y takes +x to -z (left-handed), rotate 90*z takes +x to +y.
        let r = Transform::rotate_degrees(Vec3::new(0.0, 90.0, 0.0));
        assert!(close(r.point(Vec3::X), Vec3::new(0.0, 0.0, -1.0)));
        let r = Transform::rotate_degrees(Vec3::new(0.0, 0.0, 90.0));
        assert!(close(r.point(Vec3::X), Vec3::Y));
        let r = Transform::rotate_degrees(Vec3::new(90.0, 0.0, 0.0));
        assert!(close(r.point(Vec3::Y), Vec3::Z));
    }

    #[test]
    fn compose_and_invert() {
        let t = Transform::translate(Vec3::new(1.0, 2.0, 3.0))
            .then(&Transform::scale(Vec3::new(2.0, 2.0, 2.0)).unwrap())
            .then(&Transform::rotate_degrees(Vec3::new(10.0, 20.0, 30.0)));
        let p = Vec3::new(0.3, -0.7, 5.0);
        assert!(close(t.inverse_point(t.point(p)), p));
        let inv = Transform::from_matrix(t.matrix).unwrap();
        assert!(close(inv.inverse_point(t.point(p)), p));
        // translate then scale: (0,0,0) -> (1,2,3) -> (2,4,6)
        let t = Transform::translate(Vec3::new(1.0, 2.0, 3.0))
            .then(&Transform::scale(Vec3::splat(2.0)).unwrap());
        assert!(close(t.point(Vec3::ZERO), Vec3::new(2.0, 4.0, 6.0)));
    }
}
