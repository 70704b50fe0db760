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

use crate::model::{JointKind, Model};
use nalgebra::Point3;

/// Configuration-independent speed bounds of the CoM and of effector points.
#[derive(Debug, Clone)]
pub struct SpeedBounds {
    /// Per joint (configuration index): bound on the CoM's speed per unit joint speed.
    com: Vec<f64>,
    /// Per link and joint: bound on the distance from the joint's axis to the link origin.
    reach: Vec<Vec<f64>>,
    prismatic: Vec<bool>,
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
        let total = model.total_mass();
        let mut com = vec![0.0; dof];
        for joint in joints {
            let Some((col, factor)) = joint.column() else { continue };
            prismatic[col] |= joint.kind == JointKind::Prismatic;
            // The axis passes through the child link's origin.
            let d = dist_from(joint.child);
            for (l, link) in links.iter().enumerate() {
                let r = if joint.kind == JointKind::Prismatic { 1.0 } else { d[l] };
                reach[l][col] += factor.abs() * r;
                if total > 0.0 {
                    let rc = if joint.kind == JointKind::Prismatic { 1.0 } else { d[l] + link.inertial.com.norm() };
                    com[col] += factor.abs() * link.inertial.mass / total * rc;
                }
            }
        }
        SpeedBounds { com, reach, prismatic }
    }

    /// Bound on the CoM's speed for the joint step `dq` (per unit of the segment parameter).
    pub fn com_speed(&self, dq: &[f64]) -> f64 {
        self.com.iter().zip(dq).map(|(b, d)| b * d.abs()).sum()
    }

    /// Bound on the speed of `point` (in `link`'s frame) for the joint step `dq`.
    pub fn point_speed(&self, link: usize, point: &Point3<f64>, dq: &[f64]) -> f64 {
        self.reach[link]
            .iter()
            .zip(dq)
            .zip(&self.prismatic)
            .map(|((r, d), &p)| (if p { *r } else { r + point.coords.norm() }) * d.abs())
            .sum()
    }
}
