//! Collision-free motion with its margin at every instant between via points, by conservative
//! advancement.
//!
//! Along a joint path `q(s)`, `s` in `[0, 1]`, a point within `R` of a link's origin moves at
//! most at `V_link = sum_j (r_j + R) |dq_j/ds|` ([`SpeedBounds::point_speed`], with
//! [`JointPath::speed_bound`] as the joint speeds), so the distance of two links changes at
//! most at `V_a + V_b <= V = 2 max V_link` and that of a link to an obstacle at most at `V`:
//! every distance `D(s)` is `V`-Lipschitz in `s`.
//!
//! Each collision constraint `c` of margin `m_c` is certified to keep
//! `D_c(s) >= f m_c` at every instant, `f` = [`MARGIN_FRACTION`] (the via points, solved with
//! the constraint, keep the whole margin; between them the path may cut into it by at most
//! half). With the slack `g(s) = min_c (D_c(s) - f m_c)`, also `V`-Lipschitz, a slack
//! `g > 0` measured at `s` stays above `g / 2` up to `s + g / (2 V)`: the next instant
//! checked. Between two checked instants `s_i < s_{i+1}`, `D_c` is at least
//! `max(d_i - V (s - s_i), d_{i+1} - V (s_{i+1} - s))`, whose smallest value
//! `(d_i + d_{i+1} - V (s_{i+1} - s_i)) / 2` is the certified lower bound reported. The path
//! is certified when every checked instant has a positive slack and the advance reaches
//! `s = 1` within [`MAX_INSTANTS`].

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

/// The fraction of each collision constraint's margin that a certified path keeps at every
/// instant between its via points (the via points keep all of it).
pub const MARGIN_FRACTION: f64 = 0.5;

/// Pairs farther than this are measured as this far \[m\] (the broad phase drops them): a lower
/// bound on their distance, which is all the certificate needs.
const CUTOFF: f64 = 0.25;

/// What the advancement found along a path.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clear {
    /// Every constraint keeps [`MARGIN_FRACTION`] of its margin at every instant (certified).
    pub(crate) ok: bool,
    /// A lower bound on the smallest distance at any instant of the path \[m\] (pairs beyond
    /// the cutoff of 0.25 m count as that far); for a path that is not certified, the bound
    /// up to where the advance stopped.
    pub(crate) min_distance: f64,
}

/// Certifies that `path` keeps every pair of the `collisions` constraints [`MARGIN_FRACTION`]
/// of its margin apart (see the module docs); `base_at` gives the root's pose at a
/// configuration (implied by the supports).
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
    let floors: Vec<f64> = collisions.iter().map(|c| MARGIN_FRACTION * c.margin().max(0.0)).collect();
    let mut q = vec![0.0; model.dof()];
    let mut measure = |s: f64, out: &mut Vec<f64>| {
        path.sample_into(s, &mut q);
        let base = base_at(&q, data);
        data.update_unchecked(model, &q, &base);
        out.clear();
        out.extend(collisions.iter().map(|c| c.closest(&data.link_poses, CUTOFF)));
    };
    let slack = |d: &[f64]| d.iter().zip(&floors).map(|(d, f)| d - f).fold(f64::INFINITY, f64::min);
    let (mut here, mut next) = (Vec::new(), Vec::new());
    measure(0.0, &mut here);
    let mut min_distance = here.iter().copied().fold(f64::INFINITY, f64::min);
    let mut s = 0.0;
    for _ in 0..MAX_INSTANTS {
        let g = slack(&here);
        if !(g > 0.0) {
            return Clear { ok: false, min_distance };
        }
        if s >= 1.0 || v == 0.0 {
            return Clear { ok: true, min_distance };
        }
        let s_next = (s + g / (2.0 * v)).min(1.0);
        measure(s_next, &mut next);
        let reach = v * (s_next - s);
        let bound = here.iter().zip(&next).map(|(a, b)| 0.5 * (a + b - reach)).fold(f64::INFINITY, f64::min);
        min_distance = min_distance.min(bound);
        std::mem::swap(&mut here, &mut next);
        s = s_next;
    }
    Clear { ok: false, min_distance }
}
