//! Path metrics (seed section 7.1) of a joint path for one effector point, by dense sampling.
//!
//! - `D` (Eq. 7.1): the Cartesian distance between the effector's start and end positions;
//! - `L` (Eq. 7.2-7.6): the effector's path length, `int |dp/ds| ds`, by the polyline through
//!   `samples + 1` evenly spaced samples (second-order accurate);
//! - `E` (Eq. 7.7): the aggregated joint motion, `sum_j l_j int |dq_j/ds| ds`, each joint weighted
//!   by the length `l_j` of the link it moves (the distance from its axis to the next joint
//!   that is apart from it, or to the effector for the last joint on the effector's path);
//! - feasibility: every sample within the joint limits;
//! - singularity: the smallest singular value of the effector's position Jacobian along the path;
//! - accuracy (Eq. 7.10-7.11, Figures 7-8 to 7-10): the aggregated deviation of the actual path
//!   from the planned one. Two deviations add up: every via point the robot is sent to (each
//!   knot after the start) carries the error `m = sigma * sqrt(sum_j |J_j|^2)` that a joint
//!   precision `sigma` propagates to there (Eq. 7.10-7.11; "these errors are aggregated during
//!   the motion": summed over the via points, [`PathMetrics::propagated`]), and between via
//!   points the interpolation leaves the straight line ([`PathMetrics::max_deviation`]). More
//!   via points shrink the second and grow the first, so the sum has a smallest value at some
//!   number of via points, the seed's "optimal number of via points, in terms of accuracy";
//! - deviation: the largest distance of the effector from the straight segment between its start
//!   and end positions.

use super::interpolate::JointPath;
use crate::error::{Error, Result};
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use nalgebra::{Matrix3xX, Matrix6xX, Point3, Vector3};

/// The metrics of one path (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PathMetrics {
    /// Cartesian distance between start and end effector positions \[m\].
    pub distance: f64,
    /// Effector path length \[m\].
    pub length: f64,
    /// Aggregated joint motion weighted by link length [rad m].
    pub joint_motion: f64,
    /// Whether every sample is within the joint limits.
    pub feasible: bool,
    /// Smallest singular value of the effector position Jacobian along the path [m/rad]; NaN
    /// when the Jacobian overflowed somewhere (a point or base pose too large for f64).
    pub min_sigma: f64,
    /// The aggregated deviation of the actual path from the planned one (see the module docs):
    /// `propagated + max_deviation` \[m\].
    pub accuracy: f64,
    /// The position errors the joint precision propagates to (Eq. 7.11), summed over the via
    /// points after the start (the knots of the path) \[m\].
    pub propagated: f64,
    /// Largest distance of the effector from the start-end segment \[m\].
    pub max_deviation: f64,
}

/// The length of the link each joint moves (see the module docs), for the effector `link`.
fn link_lengths(model: &Model, link: usize, point: &Point3<f64>) -> Vec<f64> {
    let joints = model.joints();
    let on_path = model.path_from_root(link);
    let mut lengths = vec![0.0f64; model.dof()];
    for (j, joint) in joints.iter().enumerate() {
        let Some((col, _)) = joint.column() else { continue };
        let child = &model.links()[joint.child];
        let next: f64 = if let Some(k) = on_path.iter().position(|&p| p == j) {
            // Along the effector's path: up to the next movable joint on it, or the effector.
            let mut offset = Vector3::zeros();
            let mut rest = on_path[k + 1..].iter();
            loop {
                match rest.next() {
                    Some(&n) => {
                        offset += joints[n].origin.translation.vector;
                        // Joints whose axes meet (a shoulder's pitch and roll) share one
                        // point: the link runs on to the next joint that is apart.
                        if joints[n].kind.is_movable() && offset.norm() > 1e-12 {
                            break offset.norm();
                        }
                    }
                    None => break (offset + point.coords).norm(),
                }
            }
        } else {
            child.child_joints.first().map_or(0.0, |&n| joints[n].origin.translation.vector.norm())
        };
        lengths[col] = lengths[col].max(next);
    }
    lengths
}

/// The metrics of `path` for the point `point` on `link`, with the root at `base`, from
/// `samples` intervals (at least 1) and the joint precision `sigma` \[rad\].
pub fn path_metrics(
    model: &Model,
    path: &JointPath,
    link: usize,
    point: &Point3<f64>,
    base: &Pose,
    samples: usize,
    sigma: f64,
) -> Result<PathMetrics> {
    path_metrics_anchored(model, path, &path.points()[1..], link, point, samples, sigma, None, &|_, _| *base)
}

/// [`path_metrics`] of the motion the robot really makes when `support` stays put: the root
/// moves so that the support frame keeps its world pose at the path's start (root at `base`
/// there), as in a plan (seed Eq. 7.1-7.11 in the world frame). A target on the root then has
/// its true path length, not 0.
#[allow(clippy::too_many_arguments)]
pub fn path_metrics_supported(
    model: &Model,
    path: &JointPath,
    link: usize,
    point: &Point3<f64>,
    base: &Pose,
    support: &crate::problem::Support,
    samples: usize,
    sigma: f64,
) -> Result<PathMetrics> {
    let anchor_link = model.link_id(&support.link)?;
    let start = path.sample(0.0);
    let mut data = KinematicsData::new(model);
    data.update(model, &start, base)?;
    let anchor = crate::solve::Anchor {
        link: anchor_link,
        offset: support.offset,
        world: data.link_poses[anchor_link] * support.offset,
    };
    path_metrics_anchored(model, path, &path.points()[1..], link, point, samples, sigma, Some(anchor_link), &|q, d| {
        anchor.base_at(model, q, d)
    })
}

/// [`path_metrics`] with the base pose a function of the configuration (a base implied by the
/// support `anchor`, relative to which the Jacobian is then taken) and the via points after the
/// start given as `via` (the path's own points for a path through waypoints; a piece of a plan
/// passes its end, its other points being control points).
#[allow(clippy::too_many_arguments)]
pub(crate) fn path_metrics_anchored(
    model: &Model,
    path: &JointPath,
    via: &[Vec<f64>],
    link: usize,
    point: &Point3<f64>,
    samples: usize,
    sigma: f64,
    anchor: Option<usize>,
    base_at: &dyn Fn(&[f64], &mut KinematicsData) -> Pose,
) -> Result<PathMetrics> {
    if samples == 0 {
        return Err(Error::bad_argument("samples", "must be at least 1 (path metrics need one sample interval)"));
    }
    if path.points()[0].len() != model.dof() {
        return Err(Error::DimensionMismatch {
            what: "path".into(),
            expected: format!("{} joints", model.dof()),
            found: format!("{}", path.points()[0].len()),
        });
    }
    let lengths = link_lengths(model, link, point);
    let mut data = KinematicsData::new(model);
    let mut jac = Matrix6xX::zeros(model.dof());
    let mut q = vec![0.0; model.dof()];
    let mut prev_q = path.sample(0.0);
    let (mut length, mut joint_motion) = (0.0f64, 0.0f64);
    let (mut feasible, mut min_sigma) = (true, f64::INFINITY);
    let mut positions: Vec<Point3<f64>> = crate::buffer::with_capacity("samples", samples as u128 + 1)?;
    for k in 0..=samples {
        path.sample_into(k as f64 / samples as f64, &mut q);
        feasible &= q.iter().zip(model.lower().iter().zip(model.upper())).all(|(v, (lo, hi))| v >= lo && v <= hi);
        let base = base_at(&q, &mut data);
        data.update(model, &q, &base)?;
        let p = data.link_poses[link] * point;
        if let Some(last) = positions.last() {
            length += (p - last).norm();
        }
        positions.push(p);
        joint_motion += q.iter().zip(&prev_q).zip(&lengths).map(|((a, b), l)| (a - b).abs() * l).sum::<f64>();
        prev_q.copy_from_slice(&q);
        match anchor {
            Some(a) => data.relative_jacobian_into(model, a, link, point, &mut jac),
            None => data.jacobian_into(model, link, point, &mut jac),
        }
        let jv: Matrix3xX<f64> = jac.fixed_rows::<3>(0).into_owned();
        // Without joints nothing moves the point: the smallest singular value is 0 (nalgebra
        // has no SVD of a 3x0 matrix). A Jacobian that overflowed (a point or base too large
        // for f64) has none either (nalgebra's SVD panics on NaN): NaN, kept along the path.
        let smallest = if jv.ncols() == 0 {
            0.0
        } else if !jv.iter().all(|v| v.is_finite()) {
            f64::NAN
        } else {
            jv.clone().singular_values().iter().copied().fold(f64::INFINITY, f64::min)
        };
        min_sigma = if smallest.is_nan() || min_sigma.is_nan() { f64::NAN } else { min_sigma.min(smallest) };
    }
    // Eq. 7.10-7.11 at every via point the robot is sent to: sigma times the Frobenius norm of
    // the position Jacobian there.
    let mut propagated = 0.0f64;
    for knot in via {
        let base = base_at(knot, &mut data);
        data.update(model, knot, &base)?;
        match anchor {
            Some(a) => data.relative_jacobian_into(model, a, link, point, &mut jac),
            None => data.jacobian_into(model, link, point, &mut jac),
        }
        propagated += sigma * jac.fixed_rows::<3>(0).norm();
    }
    let (a, b) = (positions[0], positions[samples]);
    let ab = b - a;
    let deviation = |p: &Point3<f64>| {
        let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (p - (a + ab * t)).norm()
    };
    let max_deviation = positions.iter().map(deviation).fold(0.0, f64::max);
    Ok(PathMetrics {
        distance: ab.norm(),
        length,
        joint_motion,
        feasible,
        min_sigma,
        accuracy: propagated + max_deviation,
        propagated,
        max_deviation,
    })
}
