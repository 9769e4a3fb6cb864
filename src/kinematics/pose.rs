//! Rigid transforms as a rotation matrix and a translation (mm).
//!
//! nalgebra's `Isometry3` stores a unit quaternion; every DH link is naturally a matrix and
//! the Jacobian needs the frame axes as columns, so a plain `Matrix3` avoids a conversion per link.

use nalgebra::{Matrix3, Matrix4, Vector3};

/// A rigid transform `x ↦ R x + p`: `rotation` is orthonormal with det +1, `translation` in mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The rotation part R; its columns are the frame's x, y, z axes in the parent frame.
    pub rotation: Matrix3<f64>,
    /// The frame's origin in the parent frame, mm.
    pub translation: Vector3<f64>,
}

/// Why a 4×4 matrix is not accepted as a rigid transform.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PoseError {
    /// A NaN or infinite entry, at (row, column).
    #[error("entry [{0}][{1}] is not a finite number")]
    NotFinite(usize, usize),
    /// The bottom row must be exactly 0 0 0 1.
    #[error("the bottom row must be [0, 0, 0, 1]")]
    BottomRow,
    /// The rotation block is not orthonormal with determinant +1 (within `ROTATION_TOLERANCE`).
    #[error("the upper-left 3x3 block is not a rotation (|RᵀR − I| = {orthogonality:.3e}, det = {det:.6})")]
    NotARotation { orthogonality: f64, det: f64 },
}

/// How far RᵀR may be from I (max abs entry) for a matrix to be taken as a rotation. Loose enough
/// for matrices printed with 9–10 significant digits; the rotation is re-orthonormalised on input.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

impl Pose {
    /// The identity transform.
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// A pure translation.
    pub fn from_translation(p: Vector3<f64>) -> Self {
        Self { rotation: Matrix3::identity(), translation: p }
    }

    /// From a rotation and a translation; `rotation` must already be a rotation.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self { rotation, translation }
    }

    /// Composition `self ∘ other` (apply `other` first): the transform of frame c in frame a
    /// given a→b (`self`) and b→c (`other`).
    #[inline]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse transform `x ↦ Rᵀ(x − p)`.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Applies the transform to a point.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// True when this is the identity to machine precision (lets callers skip a product).
    pub fn is_identity(&self) -> bool {
        self.rotation == Matrix3::identity() && self.translation == Vector3::zeros()
    }

    /// The homogeneous 4×4 matrix.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// Row-major nested arrays, the wire format of poses.
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        let m = self.to_matrix();
        std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
    }

    /// Parses a row-major 4×4 homogeneous matrix, checking that it is a rigid transform.
    /// The accepted rotation is re-orthonormalised (polar decomposition by SVD) so that small
    /// rounding in the input does not leak into every later product.
    pub fn from_rows(rows: &[[f64; 4]; 4]) -> Result<Pose, PoseError> {
        for (r, row) in rows.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return Err(PoseError::NotFinite(r, c));
                }
            }
        }
        if rows[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(PoseError::BottomRow);
        }
        let r = Matrix3::from_fn(|i, j| rows[i][j]);
        let p = Vector3::new(rows[0][3], rows[1][3], rows[2][3]);
        let orthogonality = (r.transpose() * r - Matrix3::identity()).amax();
        let det = r.determinant();
        if orthogonality > ROTATION_TOLERANCE || det <= 0.0 {
            return Err(PoseError::NotARotation { orthogonality, det });
        }
        Ok(Pose { rotation: orthonormalize(&r), translation: p })
    }
}

/// The rotation nearest to `r` (polar factor U Vᵀ of its SVD); returns `r` unchanged when it is
/// already orthonormal to machine precision, so exact inputs stay bit-identical.
fn orthonormalize(r: &Matrix3<f64>) -> Matrix3<f64> {
    if (r.transpose() * r - Matrix3::identity()).amax() <= 4.0 * f64::EPSILON {
        return *r;
    }
    let svd = r.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => u * v_t,
        _ => *r,
    }
}

/// Rotation about x by `angle` rad.
pub fn rot_x(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about z by `angle` rad.
pub fn rot_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The angle of the rotation `R` (rad, in [0, π]), robust near 0 and π: atan2(|axis·sinθ|, cosθ).
pub fn rotation_angle(r: &Matrix3<f64>) -> f64 {
    let axis = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let cos = (r.trace() - 1.0) * 0.5;
    (axis.norm() * 0.5).atan2(cos)
}

/// The angle between two directions (rad, in [0, π]); atan2 form, accurate for tiny angles
/// where acos of a dot product loses half the digits.
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    super::angles::angle_from(a.cross(b).norm(), a.dot(b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn compose_with_inverse_is_identity() {
        let t = Pose::new(rot_z(0.3) * rot_x(-1.1), Vector3::new(1.0, -2.0, 3.5));
        let i = t.compose(&t.inverse());
        assert_relative_eq!(i.rotation, Matrix3::identity(), epsilon = 1e-15);
        assert_relative_eq!(i.translation, Vector3::zeros(), epsilon = 1e-14);
    }

    #[test]
    fn rows_round_trip_and_validation() {
        let t = Pose::new(rot_x(std::f64::consts::PI), Vector3::new(100.0, 50.0, -50.0));
        let back = Pose::from_rows(&t.to_rows()).unwrap();
        assert_eq!(back, t);
        let mut rows = t.to_rows();
        rows[0][0] = 2.0;
        assert!(matches!(Pose::from_rows(&rows), Err(PoseError::NotARotation { .. })));
        let mut rows = t.to_rows();
        rows[3][0] = 1.0;
        assert_eq!(Pose::from_rows(&rows), Err(PoseError::BottomRow));
        let mut rows = t.to_rows();
        rows[1][3] = f64::NAN;
        assert_eq!(Pose::from_rows(&rows), Err(PoseError::NotFinite(1, 3)));
        // A reflection is orthonormal but not a rotation.
        let mut rows = Pose::identity().to_rows();
        rows[2][2] = -1.0;
        assert!(matches!(Pose::from_rows(&rows), Err(PoseError::NotARotation { .. })));
    }

    #[test]
    fn slightly_rounded_rotation_is_accepted_and_orthonormalised() {
        let mut rows = Pose::new(rot_z(0.7), Vector3::zeros()).to_rows();
        for row in rows.iter_mut().take(3) {
            for v in row.iter_mut().take(3) {
                *v = (*v * 1e8).round() / 1e8;
            }
        }
        let p = Pose::from_rows(&rows).unwrap();
        assert!((p.rotation.transpose() * p.rotation - Matrix3::identity()).amax() < 1e-15);
    }

    #[test]
    fn rotation_angle_small_and_large() {
        assert_relative_eq!(rotation_angle(&rot_x(1e-9)), 1e-9, max_relative = 1e-9);
        assert_relative_eq!(rotation_angle(&rot_z(3.0)), 3.0, epsilon = 1e-14);
        assert_relative_eq!(rotation_angle(&rot_x(std::f64::consts::PI)), std::f64::consts::PI, epsilon = 1e-15);
    }
}
