//! Geometric Jacobians of points on links (seed Eq. 4.1-4.5).

use super::KinematicsData;
use crate::model::{JointKind, Model};
use nalgebra::{Dyn, Matrix, Point3, StorageMut, U6, Vector3};

/// A 6 x dof Jacobian buffer of any layout: an owned [`nalgebra::Matrix6xX`], or a view on
/// memory the caller owns (a row-major numpy array, a batch's output row).
pub type Jacobian6<S> = Matrix<f64, U6, Dyn, S>;

impl KinematicsData {
    /// The geometric Jacobian of the point `point` (in the frame of `link`) into `out`
    /// (6 x dof, column-major, world-aligned): rows 0-2 are d(position)/dq, rows 3-5 the angular
    /// velocity per unit dq. Only the joints between the root and `link` give non-zero columns;
    /// a mimic joint adds its column, times its multiplier, to its leader's.
    ///
    /// `out` must be 6 x dof (any storage: an owned matrix or a strided view); it is
    /// overwritten.
    pub fn jacobian_into<S: StorageMut<f64, U6, Dyn>>(
        &self,
        model: &Model,
        link: usize,
        point: &Point3<f64>,
        out: &mut Jacobian6<S>,
    ) {
        assert_eq!(out.ncols(), model.dof(), "jacobian buffer must have dof columns");
        out.fill(0.0);
        let p = self.link_poses[link] * point;
        self.add_path_columns(model, link, None, &p, 1.0, out);
    }

    /// The Jacobian of the pose of a target frame relative to a support frame (seed Eq. 4.3-4.5),
    /// into `out` (6 x dof, world-aligned).
    ///
    /// Rows 0-2: the velocity of the target point `target_point` (on `target_link`) relative to
    /// the frame of `support_link`, expressed in world axes, that is
    /// `J_target(p) - J_support(p)` with both evaluated at the target point's position `p`;
    /// rows 3-5: `omega_target - omega_support`. The joints above the two links' common
    /// ancestor cancel exactly, so only the joints on the tree path between the two links have
    /// non-zero columns. The support point does not enter: a frame's motion is that of its
    /// link.
    pub fn relative_jacobian_into<S: StorageMut<f64, U6, Dyn>>(
        &self,
        model: &Model,
        support_link: usize,
        target_link: usize,
        target_point: &Point3<f64>,
        out: &mut Jacobian6<S>,
    ) {
        assert_eq!(out.ncols(), model.dof(), "jacobian buffer must have dof columns");
        out.fill(0.0);
        let p = self.link_poses[target_link] * target_point;
        let common = model.common_ancestor(support_link, target_link);
        self.add_path_columns(model, target_link, Some(common), &p, 1.0, out);
        self.add_path_columns(model, support_link, Some(common), &p, -1.0, out);
    }

    /// Adds `scale` times the columns of the joints from `link` up to `stop` (exclusive; the
    /// root when `None`) for the world point `p`.
    fn add_path_columns<S: StorageMut<f64, U6, Dyn>>(
        &self,
        model: &Model,
        link: usize,
        stop: Option<usize>,
        p: &Point3<f64>,
        scale: f64,
        out: &mut Jacobian6<S>,
    ) {
        let joints = model.joints();
        let links = model.links();
        let mut l = link;
        while Some(l) != stop {
            let Some(j) = links[l].parent_joint else {
                break;
            };
            let joint = &joints[j];
            if let Some((col, factor)) = joint.column() {
                let frame = &self.link_poses[joint.child];
                let axis = frame.rotation * joint.axis.into_inner();
                let k = scale * factor;
                let (lin, ang) = match joint.kind {
                    JointKind::Prismatic => (axis, Vector3::zeros()),
                    _ => (axis.cross(&(p - frame.translation.vector).coords), axis),
                };
                let mut c = out.column_mut(col);
                for r in 0..3 {
                    c[r] += k * lin[r];
                    c[r + 3] += k * ang[r];
                }
            }
            l = joint.parent;
        }
    }
}
