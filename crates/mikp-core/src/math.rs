//! Rigid transforms: conversion from and to row-major 4x4 matrices, with validation.

use crate::error::{Error, Result};
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, SVector, Translation3, Unit, UnitQuaternion, Vector3};

/// A rigid transform (rotation and translation) in 3D, in metres.
pub type Pose = Isometry3<f64>;

/// Tolerance on `R^T R = I` and `det R = 1` when a 4x4 matrix is accepted as rigid.
pub const RIGID_TOLERANCE: f64 = 1e-6;

/// Builds a pose from a row-major 4x4 homogeneous matrix, checking that it is rigid.
///
/// The rotation block must be orthonormal with determinant +1 (to [`RIGID_TOLERANCE`]) and
/// the last row must be `0 0 0 1`; the rotation is re-orthonormalised on the way in.
///
/// ```
/// let m = [1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.2, 0.0, 0.0, 0.0, 1.0];
/// let pose = mikp_core::math::pose_from_row_major(&m, "target").unwrap();
/// assert_eq!(pose.translation.x, 0.5);
/// assert!(mikp_core::math::pose_from_row_major(&[0.0; 16], "target").is_err());
/// ```
pub fn pose_from_row_major(m: &[f64], what: &str) -> Result<Pose> {
    if m.len() != 16 {
        return Err(Error::DimensionMismatch {
            what: what.to_string(),
            expected: "a 4x4 matrix (16 values)".into(),
            found: format!("{} values", m.len()),
        });
    }
    if let Some(v) = m.iter().find(|v| !v.is_finite()) {
        return Err(Error::NonFinite { what: what.to_string(), value: *v });
    }
    let mat = Matrix4::from_row_slice(m);
    let bad = |reason: String| Error::InvalidPose { what: what.to_string(), reason };
    let last = [mat[(3, 0)], mat[(3, 1)], mat[(3, 2)], mat[(3, 3)]];
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > RIGID_TOLERANCE {
        return Err(bad(format!("last row is {last:?}, expected [0, 0, 0, 1]")));
    }
    let r: Matrix3<f64> = mat.fixed_view::<3, 3>(0, 0).into_owned();
    let err = (r.transpose() * r - Matrix3::identity()).abs().max();
    if err > RIGID_TOLERANCE {
        return Err(bad(format!("rotation block is not orthonormal (|R^T R - I| = {err:.3e})")));
    }
    if r.determinant() < 0.0 {
        return Err(bad("rotation block has determinant -1 (a reflection)".into()));
    }
    // Shepperd's quaternion of the (checked) near-orthonormal block, then normalised: exact to
    // rounding for an orthonormal input.
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::new(mat[(0, 3)], mat[(1, 3)], mat[(2, 3)]), rot))
}

/// The direction of a finite vector `v` (of any dimension), `None` when its length is 1e-12 or less. `v` is scaled
/// by its largest component first, so that a huge vector (`1e300 1e300 0`, or gravity
/// `0 0 -1e155`, whose norms overflow to infinity) keeps its direction instead of becoming a
/// zero "unit" vector.
///
/// ```
/// use nalgebra::Vector3;
/// let d = mikp_core::math::unit_direction(&Vector3::new(0.0, 0.0, -1e155)).unwrap();
/// assert_eq!(d.into_inner(), -Vector3::z());
/// assert!(mikp_core::math::unit_direction(&Vector3::new(1e-13, 0.0, 0.0)).is_none());
/// ```
pub fn unit_direction<const D: usize>(v: &SVector<f64, D>) -> Option<Unit<SVector<f64, D>>> {
    let largest = v.amax();
    if largest == 0.0 || !largest.is_finite() {
        return None;
    }
    let scaled = v / largest;
    (largest * scaled.norm() > 1e-12).then(|| Unit::new_normalize(scaled))
}

/// The row-major 4x4 homogeneous matrix of a pose.
pub fn pose_to_row_major(pose: &Pose) -> [f64; 16] {
    let m = pose.to_homogeneous();
    let mut out = [0.0; 16];
    for r in 0..4 {
        for c in 0..4 {
            out[4 * r + c] = m[(r, c)];
        }
    }
    out
}

/// The pose `Rz(theta)` about the z axis.
pub(crate) fn rot_z(theta: f64) -> Pose {
    Isometry3::rotation(Vector3::z() * theta)
}

/// The pose `Rx(theta)` about the x axis.
pub(crate) fn rot_x(theta: f64) -> Pose {
    Isometry3::rotation(Vector3::x() * theta)
}

/// A pure translation.
pub(crate) fn translation(x: f64, y: f64, z: f64) -> Pose {
    Isometry3::translation(x, y, z)
}

/// The URDF `<origin xyz rpy>` pose: fixed-axis roll about x, then pitch about y, then yaw about z.
pub(crate) fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}
