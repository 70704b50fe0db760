//! Centre of mass of the robot and of its subtrees, and the CoM Jacobian (seed Eq. 6.14-6.16).

use super::KinematicsData;
use crate::model::{JointKind, Model};
use nalgebra::{Dyn, Matrix, Point3, StorageMut, U3, Vector3};

impl KinematicsData {
    /// Fills the per-subtree masses and first moments (one backward pass), once per update.
    /// Masses are divided by the heaviest link's ([`Model::mass_scale`]): the CoM and its
    /// Jacobian are ratios of these sums, unchanged by the scale, and the moments stay finite
    /// for any finite masses and positions (`1e300 kg` at `1e10 m` would overflow).
    fn ensure_com(&mut self, model: &Model) {
        if self.com_ready {
            return;
        }
        let scale = model.mass_scale();
        for (i, link) in model.links().iter().enumerate() {
            let m = link.inertial.mass / scale;
            self.subtree_mass[i] = m;
            self.subtree_moment[i] = (self.link_poses[i] * Point3::from(link.inertial.com)).coords * m;
        }
        let joints = model.joints();
        for &j in model.joint_order().iter().rev() {
            let (p, c) = (joints[j].parent, joints[j].child);
            self.subtree_mass[p] += self.subtree_mass[c];
            let moment = self.subtree_moment[c];
            self.subtree_moment[p] += moment;
        }
        self.com_ready = true;
    }

    /// Centre of mass of the subtree below (and including) `link` in world coordinates
    /// (Eq. 6.14: the mass-weighted mean of the link CoMs), or `None` when it has no mass.
    /// With `link = model.root()` this is the whole robot, root and fixed links included.
    pub fn subtree_com(&mut self, model: &Model, link: usize) -> Option<Point3<f64>> {
        self.ensure_com(model);
        let m = self.subtree_mass[link];
        (m > 0.0).then(|| Point3::from(self.subtree_moment[link] / m))
    }

    /// Centre of mass of the whole robot in world coordinates (`None` for a massless robot).
    pub fn com(&mut self, model: &Model) -> Option<Point3<f64>> {
        self.subtree_com(model, model.root())
    }

    /// The Jacobian of the whole-body centre of mass (3 x dof, world) into `out`; zero for a
    /// massless robot. Column of joint j: `a_j x (M_j (c_j - o_j)) / M` for a revolute joint
    /// and `a_j M_j / M` for a prismatic one, with `M_j`, `c_j` the mass and CoM of the
    /// subtree the joint moves (O(links) in all). `out` may be an owned matrix or a strided
    /// view on the caller's memory.
    pub fn com_jacobian_into<S: StorageMut<f64, U3, Dyn>>(&mut self, model: &Model, out: &mut Matrix<f64, U3, Dyn, S>) {
        assert_eq!(out.ncols(), model.dof(), "CoM jacobian buffer must have dof columns");
        out.fill(0.0);
        self.ensure_com(model);
        let total = self.subtree_mass[model.root()];
        if total <= 0.0 {
            return;
        }
        for joint in model.joints() {
            let Some((col, factor)) = joint.column() else {
                continue;
            };
            let frame = &self.link_poses[joint.child];
            let axis = frame.rotation * joint.axis.into_inner();
            let m = self.subtree_mass[joint.child];
            let v: Vector3<f64> = match joint.kind {
                JointKind::Prismatic => axis * m,
                _ => axis.cross(&(self.subtree_moment[joint.child] - frame.translation.vector * m)),
            };
            let mut c = out.column_mut(col);
            c += v * (factor / total);
        }
    }
}
