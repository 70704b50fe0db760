//! Kinematics of a [`Model`]: forward kinematics, Jacobians and the centre of mass.
//!
//! All computations read a [`KinematicsData`] filled by [`KinematicsData::update`] (one pass
//! over the tree, no allocation after the first call), so several quantities at the same
//! configuration share one forward-kinematics pass.

mod batch;
mod com;
mod jacobian;

pub use batch::{
    com_batch, com_batch_into, jacobian_batch, jacobian_batch_into, link_pose_batch, link_pose_batch_into,
};
pub use jacobian::Jacobian6;

use crate::error::Result;
use crate::math::Pose;
use crate::model::Model;
use nalgebra::{Dim, Dyn, MatrixViewMut, U1, Vector3};

/// A row-major (C-order, numpy's default) `rows x cols` buffer seen as a nalgebra matrix, so
/// that the `_into` calls ([`KinematicsData::jacobian_into`],
/// [`KinematicsData::com_jacobian_into`]) write into it directly, with no copy or transpose.
///
/// Panics when `buf` holds fewer than `rows * cols` values.
pub fn row_major_mut<R: Dim>(buf: &mut [f64], rows: R, cols: usize) -> MatrixViewMut<'_, f64, R, Dyn, Dyn, U1> {
    MatrixViewMut::from_slice_with_strides_generic(buf, rows, Dyn(cols), Dyn(cols), U1)
}

/// Reusable buffers for one configuration of one model: the world pose of every link and the
/// per-subtree mass sums used by the centre of mass.
///
/// Create one per thread with [`KinematicsData::new`] and refill it with
/// [`KinematicsData::update`].
#[derive(Debug, Clone)]
pub struct KinematicsData {
    /// World pose of every link, indexed like [`Model::links`].
    pub link_poses: Vec<Pose>,
    subtree_mass: Vec<f64>,
    subtree_moment: Vec<Vector3<f64>>,
    com_ready: bool,
}

impl KinematicsData {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.links().len();
        KinematicsData {
            link_poses: vec![Pose::identity(); n],
            subtree_mass: vec![0.0; n],
            subtree_moment: vec![Vector3::zeros(); n],
            com_ready: false,
        }
    }

    /// Forward kinematics of every link in one pass over the tree: the root at `base` (world
    /// pose of the root link), each child at `parent * origin * motion(q_joint)` (seed Eq. 4.1).
    ///
    /// Errors: [`crate::Error::DimensionMismatch`] or [`crate::Error::NonFinite`] for a bad `q`.
    ///
    /// ```
    /// use mikp_core::{KinematicsData, models};
    /// let nao = models::nao();
    /// let mut data = KinematicsData::new(&nao);
    /// data.update(&nao, &nao.neutral(), &mikp_core::math::Pose::identity()).unwrap();
    /// let sole = data.link_pose(nao.link_id("l_sole").unwrap());
    /// assert!((sole.translation.z - (-0.085 - 0.1 - 0.1029 - 0.04519)).abs() < 1e-12);
    /// ```
    pub fn update(&mut self, model: &Model, q: &[f64], base: &Pose) -> Result<()> {
        model.check_configuration(q)?;
        self.update_unchecked(model, q, base);
        Ok(())
    }

    /// [`KinematicsData::update`] without the checks on `q` (its length must be `dof`).
    pub fn update_unchecked(&mut self, model: &Model, q: &[f64], base: &Pose) {
        debug_assert_eq!(q.len(), model.dof());
        if self.link_poses.len() != model.links().len() {
            *self = KinematicsData::new(model);
        }
        self.link_poses[model.root()] = *base;
        let joints = model.joints();
        for &j in model.joint_order() {
            let joint = &joints[j];
            let parent = self.link_poses[joint.parent];
            self.link_poses[joint.child] = parent * joint.placement(joint.value(q));
        }
        self.com_ready = false;
    }

    /// Forward kinematics of only the links from the root down to `link` (what its pose and
    /// Jacobian need), leaving the other link poses stale. `q` must have length `dof`.
    pub fn update_path_unchecked(&mut self, model: &Model, q: &[f64], base: &Pose, link: usize) {
        debug_assert_eq!(q.len(), model.dof());
        if self.link_poses.len() != model.links().len() {
            *self = KinematicsData::new(model);
        }
        let joints = model.joints();
        let depth = model.depth(link);
        // Walk up to collect the path, then down to compose it; depth bounds the walk.
        let mut path = [0usize; 64];
        let mut stack: Vec<usize>;
        let ids: &mut [usize] = if depth <= path.len() {
            &mut path[..depth]
        } else {
            stack = vec![0; depth];
            &mut stack
        };
        let mut l = link;
        for slot in ids.iter_mut().rev() {
            let j = model.links()[l].parent_joint.expect("depth counts the parent joints");
            *slot = j;
            l = joints[j].parent;
        }
        self.link_poses[model.root()] = *base;
        for &j in ids.iter() {
            let joint = &joints[j];
            let parent = self.link_poses[joint.parent];
            self.link_poses[joint.child] = parent * joint.placement(joint.value(q));
        }
        self.com_ready = false;
    }

    /// Moves the whole robot rigidly: every link pose `P` becomes `base * P` (for a root whose
    /// world pose is only known after forward kinematics, as when a support fixes it).
    pub fn rebase(&mut self, base: &Pose) {
        for p in &mut self.link_poses {
            *p = base * *p;
        }
        self.com_ready = false;
    }

    /// World pose of link `link` (an index from [`Model::link_id`]).
    pub fn link_pose(&self, link: usize) -> &Pose {
        &self.link_poses[link]
    }
}
