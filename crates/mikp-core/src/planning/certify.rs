//! Certified segments: bounds on how fast the ground-projected CoM and an effector point can
//! move along a joint path, so that checking a segment at finitely many instants proves a
//! property at every instant.
//!
//! For a linear joint segment `q(s) = q_a + s (q_b - q_a)`, any point `x` of the robot moves at
//! `|dx/ds| <= sum_j r_j |q_b,j - q_a,j|`, where `r_j` bounds the distance between joint `j`'s
//! axis and `x` over all configurations: the length of the tree path between them (the sum of
//! the joint origin offsets and the CoM offset on the way, by the triangle inequality), 1 for a
//! prismatic joint. The CoM is a mass-weighted mean, so its bound is the mass-weighted mean of
//! the links' bounds; its ground projection and a signed distance to a polygon are
//! 1-Lipschitz. Hence, with samples `delta_s` apart, a margin of at least `m + V delta_s / 2` at
//! every sample gives a margin of at least `m` everywhere on the segment (`V` the CoM bound), and
//! likewise for the deviation of the effector from a line. The bounds hold with the base
//! implied by a support as well: relative to the support every joint moves only the part of the
//! robot on its far side, and the tree-path distance bounds that part's points too.
//!
//! # Second order
//! A point's acceleration along the path, `x'' = sum_j J_j q_j'' + sum_jk H_jk q_j' q_k'`, is
//! bounded too: `|J_j| <= r_j`, and for two revolute joints the mixed second derivative is the
//! axis of the one nearer the supports crossed with the other's `J_k`, so `|H_jk| <= max(r_j,
//! r_k) <= r_j + r_k` (at most 1 with a prismatic joint, whose `r` is 1); summed over the pairs,
//! `|x''| <= sum_j r_j |q_j''| + 2 (sum_j r_j |q_j'|) (sum_k f_k |q_k'|)` with `f_k` the
//! joint's mimic factors (1 for a plain joint), and the CoM's bound is again the mass-weighted
//! mean ([`SpeedBounds::com_accel`], [`SpeedBounds::point_accel`]). On an interval of length
//! `delta_s` a function whose derivative changes at most `M` per unit departs from the chord
//! of its two end values by at most `M delta_s^2 / 8`; the margin (the signed distance to a
//! convex polygon is concave), the deviation (the distance to a segment is convex) and the
//! drift (a norm) are then at least as good as the worse end sample, less that. So the
//! allowance at `n` samples is the smaller of `V / (2 n)` and `M / (8 n^2)` ([`Allowance`]):
//! quadratic in the spacing, which proves a tenth of a millimetre of drift of a second foot
//! with tens of samples where the first-order bound needed tens of thousands.

use crate::model::{JointKind, Model};
use nalgebra::Point3;

/// What a movable joint contributes to the speed of the links it moves.
#[derive(Debug, Clone)]
struct JointReach {
    /// Its configuration index.
    col: usize,
    /// `|factor|` (a mimic follower's multiplier, 1 otherwise).
    factor: f64,
    prismatic: bool,
    /// Per link: the bound on the distance from its axis to the link origin (1 for a
    /// prismatic joint).
    reach: Vec<f64>,
}

/// Configuration-independent speed bounds of the CoM and of effector points.
#[derive(Debug, Clone)]
pub struct SpeedBounds {
    /// Per joint (configuration index): bound on the CoM's speed per unit joint speed.
    com: Vec<f64>,
    /// Per link and joint: bound on the distance from the joint's axis to the link origin.
    reach: Vec<Vec<f64>>,
    prismatic: Vec<bool>,
    /// Per joint (configuration index): the sum of the mimic factors' magnitudes of the joints
    /// it drives (1 for a plain joint).
    factors: Vec<f64>,
    /// Per joint (index in [`Model::joints`]); `None` for a fixed joint.
    joint_reach: Vec<Option<JointReach>>,
    /// Per link: the joints from the root to it (indices in [`Model::joints`], sorted).
    chains: Vec<Vec<usize>>,
}

/// The allowance of a sampled check: a quantity that changes at most `speed` per unit of the
/// path parameter and whose derivative changes at most `accel` per unit (see the module docs;
/// `inf` where unknown) is, between samples `1 / n` apart, within the smaller of `speed / (2 n)`
/// and `accel / (8 n^2)` of the worse neighbouring sample.
#[derive(Debug, Clone, Copy)]
pub struct Allowance {
    /// First-order bound \[per unit of the path parameter\].
    pub speed: f64,
    /// Second-order bound \[per unit squared\].
    pub accel: f64,
}

impl Allowance {
    /// The allowance with `n` (> 0) intervals.
    pub fn at(&self, n: usize) -> f64 {
        let n = n as f64;
        let first = self.speed / (2.0 * n);
        let second = self.accel / (8.0 * n * n);
        // NaN (an infinite bound times a zero step) proves nothing.
        let first = if first.is_nan() { f64::INFINITY } else { first };
        if second.is_nan() { first } else { first.min(second) }
    }

    /// The number of intervals (at least 1) whose allowance is at most `room` (> 0).
    pub fn intervals(&self, room: f64) -> f64 {
        let first = self.speed / (2.0 * room);
        let second = (self.accel / (8.0 * room)).sqrt();
        let first = if first.is_nan() { f64::INFINITY } else { first };
        let best = if second.is_nan() { first } else { first.min(second) };
        best.max(1.0)
    }
}

impl SpeedBounds {
    /// The bounds of `model`.
    pub fn new(model: &Model) -> Self {
        let links = model.links();
        let joints = model.joints();
        let n = links.len();
        // Tree distance bounds between link origins: d(parent, child) = |joint origin offset|.
        let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for j in joints {
            let w = j.origin.translation.vector.norm();
            adjacency[j.parent].push((j.child, w));
            adjacency[j.child].push((j.parent, w));
        }
        // Visited links are marked apart from their distance: a distance may itself be infinite
        // (finite origins whose norms overflow), and taking infinity for "not yet reached"
        // walked such an edge back and forth forever.
        let dist_from = |start: usize| -> Vec<f64> {
            let mut d = vec![f64::INFINITY; n];
            let mut seen = vec![false; n];
            (d[start], seen[start]) = (0.0, true);
            let mut stack = vec![start];
            while let Some(l) = stack.pop() {
                for &(m, w) in &adjacency[l] {
                    if !seen[m] {
                        (d[m], seen[m]) = (d[l] + w, true);
                        stack.push(m);
                    }
                }
            }
            d
        };
        let dof = model.dof();
        let mut reach = vec![vec![0.0; dof]; n];
        let mut prismatic = vec![false; dof];
        let mut factors = vec![0.0; dof];
        let total = model.total_mass();
        let mut com = vec![0.0; dof];
        let mut joint_reach = Vec::with_capacity(joints.len());
        for joint in joints {
            let Some((col, factor)) = joint.column() else {
                joint_reach.push(None);
                continue;
            };
            prismatic[col] |= joint.kind == JointKind::Prismatic;
            factors[col] += factor.abs();
            // The axis passes through the child link's origin.
            let d = dist_from(joint.child);
            let r: Vec<f64> = d.iter().map(|&d| if joint.kind == JointKind::Prismatic { 1.0 } else { d }).collect();
            for (l, link) in links.iter().enumerate() {
                reach[l][col] += factor.abs() * r[l];
                if total > 0.0 {
                    let rc = if joint.kind == JointKind::Prismatic { 1.0 } else { d[l] + link.inertial.com.norm() };
                    com[col] += factor.abs() * link.inertial.mass / total * rc;
                }
            }
            joint_reach.push(Some(JointReach {
                col,
                factor: factor.abs(),
                prismatic: joint.kind == JointKind::Prismatic,
                reach: r,
            }));
        }
        let chains = (0..n)
            .map(|mut l| {
                let mut chain = Vec::new();
                while let Some(j) = links[l].parent_joint {
                    chain.push(j);
                    l = joints[j].parent;
                }
                chain.sort_unstable();
                chain
            })
            .collect();
        SpeedBounds { com, reach, prismatic, factors, joint_reach, chains }
    }

    /// Bound on the CoM's speed for the joint step `dq` (per unit of the segment parameter).
    pub fn com_speed(&self, dq: &[f64]) -> f64 {
        self.com.iter().zip(dq).map(|(b, d)| b * d.abs()).sum()
    }

    /// Bound on the speed of `point` (in `link`'s frame) for the joint step `dq`.
    pub fn point_speed(&self, link: usize, point: &Point3<f64>, dq: &[f64]) -> f64 {
        self.point_reach(link, point).zip(dq).map(|(r, d)| r * d.abs()).sum()
    }

    /// Per joint, the bound on the distance from its axis to `point` (in `link`'s frame), times
    /// the joint's mimic factors: the tree-path bound to the link's origin plus `|point|`.
    fn point_reach<'a>(&'a self, link: usize, point: &'a Point3<f64>) -> impl Iterator<Item = f64> + 'a {
        let far = point.coords.norm();
        (self.reach[link].iter().zip(&self.prismatic).zip(&self.factors))
            .map(move |((r, &p), f)| if p { *r } else { r + f * far })
    }

    /// `sum_k f_k |dq_k|` of the module docs' second-order bound.
    fn factored(&self, dq: &[f64]) -> f64 {
        self.factors.iter().zip(dq).map(|(f, d)| f * d.abs()).sum()
    }

    /// Bound on the CoM's acceleration along a path whose joint speeds are at most `dq` and
    /// joint accelerations at most `ddq` (per unit of the path parameter; see the module docs).
    pub fn com_accel(&self, dq: &[f64], ddq: &[f64]) -> f64 {
        let direct: f64 = self.com.iter().zip(ddq).map(|(b, a)| b * a.abs()).sum();
        direct + 2.0 * self.com_speed(dq) * self.factored(dq)
    }

    /// Bound on the acceleration of `point` (in `link`'s frame) along a path whose joint
    /// speeds are at most `dq` and joint accelerations at most `ddq` (see the module docs).
    pub fn point_accel(&self, link: usize, point: &Point3<f64>, dq: &[f64], ddq: &[f64]) -> f64 {
        let direct: f64 = self.point_reach(link, point).zip(ddq).map(|(r, a)| r * a.abs()).sum();
        direct + 2.0 * self.point_speed(link, point, dq) * self.factored(dq)
    }

    /// Bound on the speed of `point` (in `link`'s frame) seen from link `other`'s frame, for
    /// the joint step `dq`: only the joints on the tree path between the two links move one
    /// relative to the other, so this bounds how fast their distance changes, whatever the
    /// root does. Seen from `other`, joint `j` on the path turns `link` about its axis, which
    /// passes through `j`'s child link origin: `sum_{j on the path} |f_j| (r_j + |point|)
    /// |dq_j|`, `r_j` the tree-path distance bound of [`SpeedBounds::new`] (`|f_j| |dq_j|` for
    /// a prismatic joint).
    pub fn relative_point_speed(&self, link: usize, point: &Point3<f64>, other: usize, dq: &[f64]) -> f64 {
        let (a, b) = (&self.chains[link], &self.chains[other]);
        let on_path =
            a.iter().filter(|j| b.binary_search(j).is_err()).chain(b.iter().filter(|j| a.binary_search(j).is_err()));
        on_path
            .filter_map(|&j| self.joint_reach[j].as_ref())
            .map(|j| {
                let arm = if j.prismatic { j.reach[link] } else { j.reach[link] + point.coords.norm() };
                j.factor * arm * dq[j.col].abs()
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::KinematicsData;
    use crate::math::Pose;
    use crate::solve::rng::Stream;

    #[test]
    fn relative_speed_bounds_the_motion_of_a_link_seen_from_another() {
        // The NAO (mimic-coupled hips): random linear segments, a point on one link seen from
        // another's frame never moves faster than the bound, nor than the world bound.
        let model = crate::models::nao();
        let bounds = SpeedBounds::new(&model);
        let n = model.links().len();
        let mut s = Stream::new(3, 0);
        let mut data = KinematicsData::new(&model);
        let seen = |data: &mut KinematicsData, q: &[f64], a: usize, b: usize, p: &Point3<f64>| {
            data.update(&model, q, &Pose::identity()).unwrap();
            data.link_poses[b].inverse_transform_point(&(data.link_poses[a] * p))
        };
        for _ in 0..200 {
            let qa = s.configuration(model.lower(), model.upper());
            let qb = s.configuration(model.lower(), model.upper());
            let dq: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| b - a).collect();
            let pick = s.configuration(&[0.0; 5], &[1.0; 5]);
            let (a, b) = ((pick[0] * n as f64) as usize % n, (pick[1] * n as f64) as usize % n);
            let p = Point3::new(pick[2] - 0.5, pick[3] - 0.5, pick[4] - 0.5) * 0.2;
            let bound = bounds.relative_point_speed(a, &p, b, &dq);
            assert!(bound <= bounds.point_speed(a, &p, &dq) + 1e-12);
            let h = 1e-4;
            for k in 0..20 {
                let t = k as f64 / 20.0;
                let at = |t: f64| qa.iter().zip(&dq).map(|(q, d)| q + t * d).collect::<Vec<_>>();
                let v = (seen(&mut data, &at(t + h), a, b, &p) - seen(&mut data, &at(t), a, b, &p)).norm() / h;
                assert!(v <= bound * (1.0 + 1e-3) + 1e-9, "links {a}, {b} at {t}: {v} > {bound}");
            }
        }
    }
}
