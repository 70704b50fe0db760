//! Collision-free motion with its margin at every instant between via points, by conservative
//! advancement.
//!
//! Along a joint path `q(s)`, `s` in `[0, 1]`, a point within `R` of a link's origin moves at
//! most at `V_link = sum_j (r_j + R) |dq_j/ds|` ([`SpeedBounds::point_speed`], with
//! [`JointPath::speed_bound`] as the joint speeds), so the distance of a link to an obstacle
//! changes at most at `L = V_link`. The distance of two links `a`, `b` depends only on the
//! joints on the tree path between them (a motion of both together is rigid): it changes at
//! most at `L = min(V_a|b, V_b|a)`, the speed of one seen from the other
//! ([`SpeedBounds::relative_point_speed`]). Every row `r` (a checked pair) of a constraint has
//! its own rate `L_r`: its distance `D_r(s)` is `L_r`-Lipschitz in `s`, and a row of rate 0
//! (two links that do not move one relative to the other, as a hand's fingers while the arm
//! moves) keeps its distance and is measured once.
//!
//! Every row `r` of margin `m_r` (its constraint's margin, or 0 for a self-collision pair that
//! never gets that far apart, [`CollisionConstraint::row_margin`]) is certified to keep
//! `D_r(s) >= f m_r` at every instant, `f` = [`MARGIN_FRACTION`] (the via points, solved with
//! the constraint, keep the whole margin; between them the path may cut into it by at most
//! half). A slack `g_r = D_r(s) - f m_r > 0` measured at `s` stays above `g_r / 2` up to
//! `s + g_r / (2 L_r)`; the next instant checked is the nearest of these over the rows.
//! Between two checked instants `s_i < s_{i+1}`, `D_r` is at least
//! `max(d_i - L_r (s - s_i), d_{i+1} - L_r (s_{i+1} - s))`, whose smallest value
//! `(d_i + d_{i+1} - L_r (s_{i+1} - s_i)) / 2` is the certified lower bound reported (the
//! smallest over the rows). The path is certified when every checked instant has positive
//! slacks and the advance reaches `s = 1` within [`MAX_INSTANTS`].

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
    // Per constraint: each row's floor `f m_c`, rate `L_r`, and the rows that move.
    let rates: Vec<Vec<f64>> = collisions
        .iter()
        .map(|c| {
            let radius = |l: usize| Point3::new(cm.link_radius(l), 0.0, 0.0);
            let rate = |(a, b): (usize, Option<usize>)| match b {
                Some(b) => bounds.relative_point_speed(a, &radius(a), b, &dq).min(bounds.relative_point_speed(
                    b,
                    &radius(b),
                    a,
                    &dq,
                )),
                None => bounds.point_speed(a, &radius(a), &dq),
            };
            c.row_links().into_iter().map(rate).collect()
        })
        .collect();
    let moving: Vec<Vec<usize>> = rates.iter().map(|r| (0..r.len()).filter(|&i| r[i] > 0.0).collect()).collect();
    let floors: Vec<Vec<f64>> = collisions
        .iter()
        .zip(&rates)
        .map(|(c, r)| (0..r.len()).map(|row| MARGIN_FRACTION * c.row_margin(row).max(0.0)).collect())
        .collect();
    let mut q = vec![0.0; model.dof()];
    let mut measure = |s: f64, rows: &[Vec<usize>], out: &mut [Vec<f64>]| {
        path.sample_into(s, &mut q);
        let base = base_at(&q, data);
        data.update_unchecked(model, &q, &base);
        for ((c, rows), out) in collisions.iter().zip(rows).zip(out.iter_mut()) {
            c.row_distances(&data.link_poses, CUTOFF, rows, out);
        }
    };
    let all: Vec<Vec<usize>> = rates.iter().map(|r| (0..r.len()).collect()).collect();
    let mut here: Vec<Vec<f64>> = rates.iter().map(|r| vec![CUTOFF; r.len()]).collect();
    measure(0.0, &all, &mut here);
    let mut min_distance = here.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    if here.iter().zip(&floors).any(|(d, f)| d.iter().zip(f).any(|(d, f)| !(d - f > 0.0))) {
        return Clear { ok: false, min_distance };
    }
    let mut next = here.clone();
    let mut s = 0.0;
    for _ in 0..MAX_INSTANTS {
        // The farthest advance every moving row's slack allows.
        let mut step = f64::INFINITY;
        for (c, rows) in moving.iter().enumerate() {
            for &r in rows {
                step = step.min((here[c][r] - floors[c][r]) / (2.0 * rates[c][r]));
            }
        }
        if s >= 1.0 || step == f64::INFINITY {
            return Clear { ok: true, min_distance };
        }
        let s_next = (s + step).min(1.0);
        measure(s_next, &moving, &mut next);
        for (c, rows) in moving.iter().enumerate() {
            for &r in rows {
                let (a, b) = (here[c][r], next[c][r]);
                min_distance = min_distance.min(0.5 * (a + b - rates[c][r] * (s_next - s)));
                if !(b - floors[c][r] > 0.0) {
                    return Clear { ok: false, min_distance };
                }
            }
        }
        std::mem::swap(&mut here, &mut next);
        s = s_next;
    }
    Clear { ok: false, min_distance }
}
