//! Collision-free motion at every instant between via points, by conservative advancement.
//!
//! Along a joint path `q(s)`, `s` in `[0, 1]`, a point within `R` of a link's origin moves at
//! most at `V_link = sum_j (r_j + R) |dq_j/ds|` ([`SpeedBounds::point_speed`], with
//! [`JointPath::speed_bound`] as the joint speeds), so the distance of two links changes at
//! most at `V_a + V_b <= V = 2 max V_link` and that of a link to an obstacle at most at `V`.
//! A distance `d > 0` measured at `s` therefore stays above `d / 2` up to `s + d / (2 V)`: the
//! next instant checked. The path is certified collision-free when every checked instant has a
//! positive distance and the advance reaches `s = 1` within [`MAX_INSTANTS`].

use super::certify::SpeedBounds;
use super::interpolate::JointPath;
use crate::collision::CollisionConstraint;
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use nalgebra::Point3;
use std::sync::Arc;

/// Most instants checked along one path before it is declared not certified.
pub const MAX_INSTANTS: usize = 20_000;

/// Pairs farther than this are measured as this far \[m\] (the broad phase drops them).
const CUTOFF: f64 = 0.25;

/// What the advancement found along a path.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clear {
    /// No collision at any instant of the path (certified).
    pub(crate) ok: bool,
    /// The smallest distance measured at the checked instants \[m\].
    pub(crate) min_distance: f64,
}

/// Certifies that `path` keeps every pair of the `collisions` constraints apart (see the
/// module docs); `base_at` gives the root's pose at a configuration (implied by the supports).
pub(crate) fn certify_clear(
    model: &Model,
    bounds: &SpeedBounds,
    collisions: &[Arc<CollisionConstraint>],
    path: &JointPath,
    data: &mut KinematicsData,
    base_at: &dyn Fn(&[f64], &mut KinematicsData) -> Pose,
) -> Clear {
    let dq = path.speed_bound();
    let cm = model.collision();
    let v = 2.0
        * cm.links_with_geometry()
            .into_iter()
            .map(|l| bounds.point_speed(l, &Point3::new(cm.link_radius(l), 0.0, 0.0), &dq))
            .fold(0.0, f64::max);
    let mut q = vec![0.0; model.dof()];
    let mut measure = |s: f64, cutoff: f64| -> f64 {
        path.sample_into(s, &mut q);
        let base = base_at(&q, data);
        data.update_unchecked(model, &q, &base);
        collisions.iter().map(|c| c.closest(&data.link_poses, cutoff)).fold(f64::INFINITY, f64::min)
    };
    // An exact distance at the end (the broad phase cut at the cutoff elsewhere).
    let mut min_distance = measure(1.0, f64::INFINITY);
    let mut s = 0.0;
    for _ in 0..MAX_INSTANTS {
        let d = measure(s, CUTOFF);
        min_distance = min_distance.min(d);
        if !(d > 0.0) {
            return Clear { ok: false, min_distance };
        }
        if s >= 1.0 || v == 0.0 {
            return Clear { ok: true, min_distance };
        }
        s = (s + d / (2.0 * v)).min(1.0);
    }
    Clear { ok: false, min_distance }
}
