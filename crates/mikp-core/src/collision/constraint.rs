//! Collision avoidance as inequality rows (seed Eq. 6.2): one row per checked pair,
//! `d(q) - margin >= 0`, linearised with the witness points' Jacobians:
//! `dd/dq = n^T (J_b(p_b) - J_a(p_a))`, where `n` is the unit direction from `a` to `b` along
//! which the distance grows and `J_x(p)` the translational Jacobian of the world point `p` fixed
//! to `x` (zero for an obstacle). A pair farther than `margin + activation` is not measured
//! (the broad phase drops it): its row reads `activation` with a zero Jacobian, so far pairs
//! cost nothing, as in a velocity damper.
//!
//! A self-collision pair whose links are never `margin` apart over the sampled configurations
//! ([`Model::pair_reach`]: a tight fit by design, such as G1's hip inside its pelvis cover)
//! gets the margin 0 instead: its links must not touch, since no posture keeps them `margin`
//! apart. An active row is held a little beyond its margin, never beyond halfway to the
//! farthest its pair gets ([`CollisionConstraint::hold`](Constraint::hold)).

use super::{CollisionModel, Obstacle, Party, Proximity};
use crate::constraints::{Constraint, ConstraintInput, ConstraintKind};
use crate::kinematics::KinematicsData;
use crate::model::Model;
use nalgebra::{Matrix6xX, Point3};
use std::sync::Arc;

/// How far beyond its margin an active row is held \[m\] (half the activation band). 1 mm,
/// against 2 mm before: alternated runs with each gave Talos on both feet with 1 cm
/// self-collision 90-91.5 % of 200 hand goals against 88-89 % (p95 time 66 against 170 ms in
/// the PlaCo comparison), and 468 against 462 of 480 NAO tracker frames along the margins of
/// 2-4 cm (docs/benchmarks.md): a row held farther pulls the joints against the targets.
const HOLD: f64 = 1e-3;

/// What a [`CollisionConstraint`] checks.
#[derive(Debug, Clone)]
enum Checked {
    /// The model's self-collision pairs, with each pair's margin (the asked one, or 0 for the
    /// pairs that never reach it) and hold ([`Constraint::hold`]).
    SelfPairs { margins: Arc<[f64]>, holds: Arc<[f64]> },
    /// Every link with a shape against every obstacle (half-spaces not against `floor_exempt`).
    Obstacles { obstacles: Arc<[Obstacle]>, links: Vec<usize>, floor_exempt: Vec<usize> },
}

/// Self-collision or obstacle avoidance rows, bound to a model and a problem's supports.
#[derive(Debug, Clone)]
pub struct CollisionConstraint {
    collision: Arc<CollisionModel>,
    checked: Checked,
    /// Required signed distance of every pair \[m\] (see [`CollisionConstraint::row_margin`]).
    margin: f64,
    /// Pairs farther than `margin + activation` \[m\] are not measured.
    pub activation: f64,
    /// Priority level.
    pub priority: i64,
    /// The anchoring support's link: with supports the base moves with `q`, and points move
    /// relative to it.
    anchor: Option<usize>,
}

impl CollisionConstraint {
    /// Self-collision rows over `model`'s checked pairs ([`CollisionModel::pairs`]): every
    /// pair keeps `margin`, except a pair never `margin` apart over the sampled configurations
    /// ([`Model::pair_reach`]), which keeps 0 (see the module docs).
    pub fn self_collision(model: &Model, margin: f64, activation: f64, priority: i64, anchor: Option<usize>) -> Self {
        let reach = model.pair_reach();
        let margins: Arc<[f64]> =
            reach.iter().map(|&r| if r < margin && margin > 0.0 { 0.0 } else { margin }).collect();
        let holds = reach.iter().zip(margins.iter()).map(|(&r, &m)| HOLD.min(0.5 * (r - m)).max(0.0)).collect();
        CollisionConstraint {
            collision: model.collision().clone(),
            checked: Checked::SelfPairs { margins, holds },
            margin,
            activation,
            priority,
            anchor,
        }
    }

    /// Rows for every link with a shape against every obstacle; half-spaces (the floor) are not
    /// checked against the links in `floor_exempt` (the supports).
    pub fn obstacles(
        model: &Model,
        obstacles: Arc<[Obstacle]>,
        floor_exempt: Vec<usize>,
        margin: f64,
        activation: f64,
        priority: i64,
        anchor: Option<usize>,
    ) -> Self {
        let collision = model.collision().clone();
        let links = collision.links_with_geometry();
        CollisionConstraint {
            collision,
            checked: Checked::Obstacles { obstacles, links, floor_exempt },
            margin,
            activation,
            priority,
            anchor,
        }
    }

    /// The distance asked of every pair \[m\] (`d_ij(q) >= margin`; see
    /// [`CollisionConstraint::row_margin`] for the pairs that cannot keep it).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The distance row `row` must keep \[m\]: the margin, or 0 for a self-collision pair
    /// never `margin` apart (see the module docs).
    pub fn row_margin(&self, row: usize) -> f64 {
        match &self.checked {
            Checked::SelfPairs { margins, .. } => margins[row],
            Checked::Obstacles { .. } => self.margin,
        }
    }

    /// The measured pairs closer than `cutoff` at the world link poses, with their row.
    pub(crate) fn proximities(&self, link_poses: &[nalgebra::Isometry3<f64>], cutoff: f64) -> Vec<(usize, Proximity)> {
        match &self.checked {
            Checked::SelfPairs { .. } => self.collision.self_distances(link_poses, cutoff),
            Checked::Obstacles { obstacles, links, floor_exempt } => {
                let per_link = obstacles.len();
                self.collision
                    .obstacle_distances(link_poses, obstacles, floor_exempt, cutoff)
                    .into_iter()
                    .map(|(link, k, p)| {
                        let i = links.binary_search(&link).expect("only links with shapes are measured");
                        (i * per_link + k, p)
                    })
                    .collect()
            }
        }
    }

    /// Each row's parties: a self-collision row's two links, an obstacle row's link and `None`.
    pub(crate) fn row_links(&self) -> Vec<(usize, Option<usize>)> {
        match &self.checked {
            Checked::SelfPairs { .. } => self.collision.pairs().iter().map(|&(a, b)| (a, Some(b))).collect(),
            Checked::Obstacles { obstacles, links, .. } => {
                links.iter().flat_map(|&l| std::iter::repeat_n((l, None), obstacles.len())).collect()
            }
        }
    }

    /// Measures at least the rows `rows` at the world link poses (an obstacle constraint
    /// measures all of its rows) and writes each measured row's signed distance into `out`
    /// (one value per row), as `cutoff` when it is farther; other rows are left as they are.
    pub(crate) fn row_distances(
        &self,
        link_poses: &[nalgebra::Isometry3<f64>],
        cutoff: f64,
        rows: &[usize],
        out: &mut [f64],
    ) {
        let found = match &self.checked {
            Checked::SelfPairs { .. } => {
                rows.iter().for_each(|&r| out[r] = cutoff);
                self.collision.pair_distances(link_poses, rows.iter().copied(), cutoff)
            }
            Checked::Obstacles { .. } => {
                out.fill(cutoff);
                self.proximities(link_poses, cutoff)
            }
        };
        for (r, p) in found {
            out[r] = p.distance;
        }
    }

    /// The smallest signed distance over the checked pairs at the world link poses, as
    /// `cutoff` when every pair is farther.
    pub fn closest(&self, link_poses: &[nalgebra::Isometry3<f64>], cutoff: f64) -> f64 {
        self.proximities(link_poses, cutoff).iter().map(|(_, p)| p.distance).fold(cutoff, f64::min)
    }

    /// The smallest signed distance over every checked pair at `q` with the root at `base`
    /// (a fresh check); `f64::INFINITY` when nothing is checked. Exact without measuring every
    /// pair: the pairs closer than a cutoff are measured, from `margin + activation` up
    /// (multiplied by 4 each time, then unbounded) until one is found; every pair left out is
    /// farther than the cutoff, so the smallest one found is the smallest of all.
    pub fn min_distance(&self, model: &Model, q: &[f64], base: &crate::math::Pose) -> f64 {
        let mut data = KinematicsData::new(model);
        data.update_unchecked(model, q, base);
        let mut cutoff = (self.margin + self.activation).max(1e-3);
        loop {
            let found = self.closest(&data.link_poses, cutoff);
            if found < cutoff || cutoff == f64::INFINITY {
                return found;
            }
            cutoff = if cutoff < 10.0 { 4.0 * cutoff } else { f64::INFINITY };
        }
    }

    /// Adds `scale` times the translational Jacobian of the world point `p` fixed to `link`
    /// (relative to the anchor when there is one) to `row`.
    fn add_point_jacobian(
        &self,
        input: &ConstraintInput<'_>,
        link: usize,
        p: &Point3<f64>,
        normal: &nalgebra::Vector3<f64>,
        buffer: &mut Matrix6xX<f64>,
        row: &mut [f64],
    ) {
        let local = input.data.link_poses[link].inverse_transform_point(p);
        match self.anchor {
            Some(anchor) => input.data.relative_jacobian_into(input.model, anchor, link, &local, buffer),
            None => input.data.jacobian_into(input.model, link, &local, buffer),
        }
        for (c, v) in row.iter_mut().enumerate() {
            *v += normal.x * buffer[(0, c)] + normal.y * buffer[(1, c)] + normal.z * buffer[(2, c)];
        }
    }
}

impl Constraint for CollisionConstraint {
    fn name(&self) -> &str {
        match self.checked {
            Checked::SelfPairs { .. } => "self-collision",
            Checked::Obstacles { .. } => "collision",
        }
    }
    fn kind(&self) -> ConstraintKind {
        ConstraintKind::Inequality
    }
    fn priority(&self) -> i64 {
        self.priority
    }
    fn dim(&self) -> usize {
        match &self.checked {
            Checked::SelfPairs { .. } => self.collision.pairs().len(),
            Checked::Obstacles { obstacles, links, .. } => links.len() * obstacles.len(),
        }
    }
    /// Active within 2 mm of the margin.
    fn activation(&self) -> f64 {
        2.0 * HOLD
    }
    /// Held 1 mm beyond the margin, or halfway to the farthest a self-collision pair gets
    /// ([`Model::pair_reach`]): G1's wrist roll and yaw links, never more than 10.05 mm apart,
    /// held 2 mm beyond a 1 cm margin (as every row was) pulled the wrist against what it cannot
    /// reach at every step (a plan of G1 with a 1 cm margin found no via point).
    fn hold(&self, row: usize) -> f64 {
        match &self.checked {
            Checked::SelfPairs { holds, .. } => holds[row],
            Checked::Obstacles { .. } => HOLD,
        }
    }
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]) {
        value.fill(self.activation);
        jacobian.fill(0.0);
        let n = input.q.len();
        let mut buffer = Matrix6xX::zeros(n);
        for (r, p) in self.proximities(&input.data.link_poses, self.margin + self.activation) {
            value[r] = p.distance - self.row_margin(r);
            let row = &mut jacobian[r * n..(r + 1) * n];
            // d' = n . (v_b(p_b) - v_a(p_a)); an obstacle does not move.
            self.add_point_jacobian(input, p.a, &p.point_a, &(-p.normal), &mut buffer, row);
            if let Party::Link(b) = p.b {
                self.add_point_jacobian(input, b, &p.point_b, &p.normal, &mut buffer, row);
            }
        }
    }
}
