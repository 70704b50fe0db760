//! The Multiple IKP (seed section 4.1.2): targets and supports, turned into a stacked residual
//! and Jacobian (Eq. 4.4-4.6).
//!
//! # Formulation
//! Without supports the root sits at `base_pose` and every target equation is the world pose
//! of its point. With supports the reference frame is free: the first support is the anchor
//! and stays at its world pose at `q0`, which fixes the implied base pose
//! `B(q) = W_anchor * A(q)^-1` (`A` the anchor's pose in the root frame). Every target's pose
//! relative to the anchor must equal the goal's (the seed's Eq. 4.3 for the pair (anchor,
//! target)), and every further support's pose relative to the anchor must stay what it was at
//! `q0` (the kinematic loops closed by several supports). The seed writes one equation per
//! (support, target) pair; given the support-loop equations those are implied, so the
//! anchored form has the same solutions with fewer, better conditioned rows. The Jacobian rows
//! are relative Jacobians (Eq. 4.5) in world axes.
//!
//! Each equation's error is `[p_goal - p; log(R_goal R^T)]` in world axes (position \[m\], then
//! rotation vector \[rad\]), masked per axis and scaled by the equation's weight.

use crate::constraints::{Constraint, ConstraintInput, ConstraintKind};
use crate::error::{Error, Result};
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use crate::stability::contacts::world_contacts;
use crate::stability::{StabilityConstraint, SupportPolygon};
use faer::Mat;
use nalgebra::{Matrix3xX, Matrix6xX, Point3, Vector3};
use std::sync::Arc;

/// Which of the six error components an equation constrains: world-axis position x, y, z,
/// then rotation about world x, y, z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mask(pub [bool; 6]);

impl Mask {
    /// Position only.
    pub const POSITION: Mask = Mask([true, true, true, false, false, false]);
    /// Full pose.
    pub const FULL: Mask = Mask([true; 6]);

    /// Number of constrained components.
    pub fn count(&self) -> usize {
        self.0.iter().filter(|&&b| b).count()
    }
}

/// A point on a link that must reach a world pose.
#[derive(Debug, Clone)]
pub struct Target {
    /// Link name.
    pub link: String,
    /// The point (and frame) on the link, in the link frame.
    pub offset: Pose,
    /// The goal pose in the world (only its position counts with [`Mask::POSITION`]).
    pub pose: Pose,
    /// Constrained components.
    pub mask: Mask,
    /// Scale of the equation's rows (> 0) in the weighted least squares.
    pub weight: f64,
    /// Priority level, 0 the highest (seed Algorithm 3). Supports always come first.
    pub priority: u32,
}

impl Target {
    /// The full pose `pose` for the origin of `link`.
    pub fn pose(link: impl Into<String>, pose: Pose) -> Self {
        Target { link: link.into(), offset: Pose::identity(), pose, mask: Mask::FULL, weight: 1.0, priority: 0 }
    }

    /// The position `xyz` for the origin of `link`.
    pub fn position(link: impl Into<String>, xyz: Vector3<f64>) -> Self {
        Target {
            pose: Pose::translation(xyz.x, xyz.y, xyz.z),
            mask: Mask::POSITION,
            ..Target::pose(link, Pose::identity())
        }
    }
}

/// A link that stays where it is at `q0` (a foot on the floor, a hand on a table).
#[derive(Debug, Clone)]
pub struct Support {
    /// Link name.
    pub link: String,
    /// The support frame in the link frame.
    pub offset: Pose,
    /// Contact points in the link frame for the support polygon; `None` takes the model's own
    /// or the link's collision primitives ([`crate::stability::contacts`]).
    pub contacts: Option<Vec<Point3<f64>>>,
}

impl Support {
    /// The origin frame of `link`.
    pub fn new(link: impl Into<String>) -> Self {
        Support { link: link.into(), offset: Pose::identity(), contacts: None }
    }
}

/// One pose equation of the problem, resolved against the model.
#[derive(Debug, Clone)]
pub(crate) struct Equation {
    pub(crate) link: usize,
    pub(crate) offset: Pose,
    /// World goal (targets) or world pose at q0 (supports).
    pub(crate) goal: Pose,
    pub(crate) mask: Mask,
    pub(crate) weight: f64,
    /// Priority key (supports: `i64::MIN`).
    priority: i64,
    /// Priority group index (rank of the key).
    pub(crate) group: usize,
    /// First row in the stacked residual.
    pub(crate) row: usize,
}

/// A constraint of the problem with its place in the stacked system.
#[derive(Debug, Clone)]
pub(crate) struct Placed {
    pub(crate) constraint: Arc<dyn Constraint>,
    pub(crate) group: usize,
    pub(crate) row: usize,
}

/// A validated Multiple IKP, ready to be evaluated at any configuration.
#[derive(Debug, Clone)]
pub struct Problem<'m> {
    pub(crate) model: &'m Model,
    pub(crate) equations: Vec<Equation>,
    pub(crate) constraints: Vec<Placed>,
    /// The first support: (link, offset, world pose).
    anchor: Option<(usize, Pose, Pose)>,
    /// Every support with its world pose at `q0` and its explicit contacts.
    supports: Vec<(usize, Pose, Option<Vec<Point3<f64>>>)>,
    base_pose: Pose,
    q0: Vec<f64>,
    rows: usize,
    /// Number of priority groups.
    pub(crate) groups: usize,
    /// The stability constraint, kept for the margin report.
    stability: Option<Arc<StabilityConstraint>>,
}

/// The residual and Jacobian of a problem at one configuration.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Stacked weighted residual `L` (Eq. 4.6), one row per constrained component, then the
    /// constraint rows.
    pub e: Vec<f64>,
    /// Stacked weighted Jacobian (rows x dof), world axes (Eq. 4.5, with the constraints' rows
    /// of Eq. 6.2).
    pub jacobian: Mat<f64>,
    /// `|e|^2 / 2`.
    pub cost: f64,
    /// `|e_k|^2 / 2` of each priority group `k`, in priority order.
    pub group_costs: Vec<f64>,
    /// Per equation (further supports, then targets), the norms of the unweighted position error
    /// \[m\] and rotation error \[rad\] over the constrained components.
    pub errors: Vec<(f64, f64)>,
    /// Per constraint, how far it is from holding (0 when it holds; objectives are always 0).
    pub violations: Vec<f64>,
    /// Inactive inequality rows (value above their hold point), which a step may activate.
    pub(crate) pending: Vec<Pending>,
    /// Their Jacobian rows, `pending.len() x dof`, row-major.
    pub(crate) pending_rows: Vec<f64>,
    /// The base pose (implied by the anchor support, or the given one).
    pub base: Pose,
}

/// Pending rows within this many hold distances of their bound are activated when a step
/// would cross them (farther ones cut the step instead): rows that second-order drift left
/// just outside a narrow band would otherwise cut every other step to a sliver.
pub(crate) const NEAR: f64 = 8.0;

impl Evaluation {
    fn new(problem: &Problem<'_>) -> Self {
        let (rows, dof) = (problem.rows, problem.model.dof());
        Evaluation {
            e: vec![0.0; rows],
            jacobian: Mat::zeros(rows, dof),
            cost: 0.0,
            group_costs: vec![0.0; problem.groups],
            errors: vec![(0.0, 0.0); problem.equations.len()],
            violations: vec![0.0; problem.constraints.len()],
            pending: Vec::new(),
            pending_rows: Vec::new(),
            base: Pose::identity(),
        }
    }

    /// The linearised active set for the step `dq`. Pending (inactive) inequality rows that
    /// `dq` would take below their hold point: those already near it (`value <` [`NEAR`]
    /// `hold`) are activated (equations holding them at the hold point) and `Activate` asks for
    /// the step again; otherwise the step is cut where the first of them reaches its hold point
    /// (`Cut(alpha)`, a ratio test), so the next iteration finds it at the boundary.
    pub(crate) fn limit_step(&mut self, dq: &[f64]) -> StepLimit {
        let n = dq.len();
        let mut activated = false;
        let mut alpha = 1.0f64;
        let mut k = 0;
        while k < self.pending.len() {
            let row = &self.pending_rows[k * n..(k + 1) * n];
            let p = self.pending[k];
            let predicted = p.value + row.iter().zip(dq).map(|(a, b)| a * b).sum::<f64>();
            if predicted >= p.hold {
                k += 1;
                continue;
            }
            if p.value >= NEAR * p.hold {
                alpha = alpha.min((p.value - p.hold) / (p.value - predicted));
                k += 1;
                continue;
            }
            let e = p.hold - p.value;
            self.e[p.row] = e;
            self.cost += 0.5 * e * e;
            self.group_costs[p.group] += 0.5 * e * e;
            for (c, v) in row.iter().enumerate() {
                self.jacobian[(p.row, c)] = *v;
            }
            self.pending.swap_remove(k);
            let last = self.pending.len();
            if k != last {
                let (head, tail) = self.pending_rows.split_at_mut(last * n);
                head[k * n..(k + 1) * n].copy_from_slice(&tail[..n]);
            }
            self.pending_rows.truncate(last * n);
            activated = true;
        }
        if activated {
            StepLimit::Activate
        } else if alpha < 1.0 {
            StepLimit::Cut(alpha)
        } else {
            StepLimit::Free
        }
    }

    /// Whether every equation is within `tol` (position \[m\] and rotation \[rad\]) and every
    /// constraint holds to `tol`.
    pub fn satisfied(&self, tol: f64) -> bool {
        self.errors.iter().all(|&(p, r)| p <= tol && r <= tol) && self.violations.iter().all(|&v| v <= tol)
    }

    /// Euclidean norm of the unweighted errors of all equations.
    pub fn residual(&self) -> f64 {
        // From +0.0: an empty sum of floats is -0.0, which would print as a negative residual.
        self.errors.iter().fold(0.0, |sum, (p, r)| sum + p * p + r * r).sqrt()
    }
}

/// What the active set makes of a proposed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepLimit {
    /// No inequality is in the way.
    Free,
    /// Rows near their bound joined the active set: propose again.
    Activate,
    /// Scale the step by this factor (a far row would otherwise be crossed).
    Cut(f64),
}

/// An inactive inequality row of an evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pending {
    row: usize,
    value: f64,
    hold: f64,
    group: usize,
}

/// Reusable buffers for evaluating one problem (one per thread).
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) data: KinematicsData,
    j6: Matrix6xX<f64>,
    jcom: Matrix3xX<f64>,
    value: Vec<f64>,
    rows: Vec<f64>,
    pub(crate) current: Evaluation,
    pub(crate) candidate: Evaluation,
}

impl Workspace {
    /// Buffers sized for `problem`.
    pub fn new(problem: &Problem<'_>) -> Self {
        let dof = problem.model.dof();
        let widest = problem.constraints.iter().map(|c| c.constraint.dim()).max().unwrap_or(0);
        Workspace {
            data: KinematicsData::new(problem.model),
            j6: Matrix6xX::zeros(dof),
            jcom: Matrix3xX::zeros(dof),
            value: vec![0.0; widest],
            rows: vec![0.0; widest * dof],
            current: Evaluation::new(problem),
            candidate: Evaluation::new(problem),
        }
    }
}

fn check_pose(pose: &Pose, what: &str) -> Result<()> {
    let m = pose.to_homogeneous();
    match m.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(Error::NonFinite { what: what.into(), value: *v }),
        None => Ok(()),
    }
}

impl<'m> Problem<'m> {
    /// Builds the problem. Support world poses are taken at `q0` with the root at `base_pose`
    /// (with supports, `base_pose` only places the robot at `q0`).
    ///
    /// Errors: unknown links, a non-finite goal, a weight that is not positive and finite, or
    /// a bad `q0`.
    pub fn new(
        model: &'m Model,
        targets: &[Target],
        supports: &[Support],
        q0: &[f64],
        base_pose: &Pose,
    ) -> Result<Self> {
        model.check_configuration(q0)?;
        check_pose(base_pose, "base_pose")?;
        let mut data = KinematicsData::new(model);
        data.update(model, q0, base_pose)?;
        let mut equations = Vec::new();
        let mut placed = Vec::new();
        for s in supports {
            let link = model.link_id(&s.link)?;
            check_pose(&s.offset, &format!("offset of support '{}'", s.link))?;
            if let Some(c) =
                s.contacts.as_ref().and_then(|c| c.iter().find(|p| p.coords.iter().any(|v| !v.is_finite())))
            {
                return Err(Error::NonFinite {
                    what: format!("contacts of support '{}'", s.link),
                    value: c.x + c.y + c.z,
                });
            }
            let goal = data.link_poses[link] * s.offset;
            placed.push((link, data.link_poses[link], s.contacts.clone()));
            equations.push(Equation {
                link,
                offset: s.offset,
                goal,
                mask: Mask::FULL,
                weight: 1.0,
                priority: i64::MIN,
                group: 0,
                row: 0,
            });
        }
        // The anchor's own equation is an identity: drop it, keep the others as loop closures.
        let anchor = (!equations.is_empty()).then(|| equations.remove(0)).map(|e| (e.link, e.offset, e.goal));
        for t in targets {
            let link = model.link_id(&t.link)?;
            check_pose(&t.pose, &format!("pose of target '{}'", t.link))?;
            check_pose(&t.offset, &format!("offset of target '{}'", t.link))?;
            if !(t.weight.is_finite() && t.weight > 0.0) {
                return Err(Error::InvalidArgument(format!(
                    "weight of target '{}' must be positive and finite, got {}",
                    t.link, t.weight
                )));
            }
            let priority = i64::from(t.priority);
            equations.push(Equation {
                link,
                offset: t.offset,
                goal: t.pose,
                mask: t.mask,
                weight: t.weight,
                priority,
                group: 0,
                row: 0,
            });
        }
        let mut problem = Problem {
            model,
            equations,
            constraints: Vec::new(),
            anchor,
            supports: placed,
            base_pose: *base_pose,
            q0: q0.to_vec(),
            rows: 0,
            groups: 1,
            stability: None,
        };
        problem.layout();
        Ok(problem)
    }

    /// Adds a constraint or optimisation term (seed section 6.1).
    ///
    /// Errors: whatever [`Constraint::validate`] finds wrong for this model (for the built-in
    /// objectives, a length other than the dof or a weight that is not positive and finite).
    pub fn with_constraint(mut self, constraint: Arc<dyn Constraint>) -> Result<Self> {
        constraint.validate(self.model)?;
        self.constraints.push(Placed { constraint, group: 0, row: 0 });
        self.layout();
        Ok(self)
    }

    /// Adds whole-body static stability (seed section 6.4): the GCoM at least `margin` \[m\]
    /// inside the support polygon of the problem's supports (their contacts at `q0`, projected
    /// along `gravity`), at `priority` (default [`crate::constraints::STABILITY_PRIORITY`]).
    ///
    /// Errors: no support, a support without contact points, zero or non-finite gravity, a
    /// massless robot, a non-finite margin.
    pub fn with_stability(mut self, margin: f64, gravity: Vector3<f64>, priority: Option<i64>) -> Result<Self> {
        if !margin.is_finite() {
            return Err(Error::InvalidArgument(format!("stability margin must be finite, got {margin}")));
        }
        if self.model.total_mass() <= 0.0 {
            return Err(Error::InvalidArgument("stability needs mass: the robot's total mass is zero".into()));
        }
        if self.supports.is_empty() {
            return Err(Error::InvalidArgument("stability needs at least one support".into()));
        }
        let polygon = self.support_polygon(gravity)?;
        let mut c = StabilityConstraint::new(polygon, margin);
        if let Some(p) = priority {
            c.priority = p;
        }
        let c = Arc::new(c);
        self.stability = Some(c.clone());
        self.with_constraint(c)
    }

    /// The support polygon of the problem's supports at `q0` under `gravity`.
    pub fn support_polygon(&self, gravity: Vector3<f64>) -> Result<SupportPolygon> {
        let g = crate::stability::gravity_direction(gravity)?;
        let mut points = Vec::new();
        for (link, pose, explicit) in &self.supports {
            points.extend(world_contacts(self.model, *link, pose, explicit.as_deref(), &g)?);
        }
        SupportPolygon::new(&points, gravity)
    }

    /// Assigns priority groups (ranks of the priority keys) and rows.
    fn layout(&mut self) {
        let mut keys: Vec<i64> = self.equations.iter().map(|e| e.priority).collect();
        keys.extend(self.constraints.iter().map(|c| c.constraint.priority()));
        keys.sort_unstable();
        keys.dedup();
        let rank = |k: i64| keys.binary_search(&k).expect("every key is listed");
        let mut row = 0;
        for e in &mut self.equations {
            e.group = rank(e.priority);
            e.row = row;
            row += e.mask.count();
        }
        for c in &mut self.constraints {
            c.group = rank(c.constraint.priority());
            c.row = row;
            row += c.constraint.dim();
        }
        self.rows = row;
        self.groups = keys.len().max(1);
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Number of stacked residual rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Whether a support anchors the robot (the base pose is then implied by `q`).
    pub fn is_anchored(&self) -> bool {
        self.anchor.is_some()
    }

    /// Number of priority levels of the targets and constraints (the support loop closures,
    /// always first, not counted).
    pub(crate) fn levels(&self) -> usize {
        let mut keys: Vec<i64> = self.equations.iter().map(|e| e.priority).filter(|&k| k != i64::MIN).collect();
        keys.extend(self.constraints.iter().map(|c| c.constraint.priority()));
        keys.sort_unstable();
        keys.dedup();
        keys.len()
    }

    /// The summed violation beyond `tol` of the requirements that rank above the targets: the
    /// support loop closures and the constraints (0 when all hold).
    pub(crate) fn hard_violation(&self, ev: &Evaluation, tol: f64) -> f64 {
        let loops: f64 = self
            .equations
            .iter()
            .zip(&ev.errors)
            .filter(|(e, _)| e.priority == i64::MIN)
            .map(|(_, (p, r))| (p - tol).max(0.0) + (r - tol).max(0.0))
            .sum();
        loops + ev.violations.iter().map(|v| (v - tol).max(0.0)).sum::<f64>()
    }

    /// Whether priority group `group` holds only optimisation objectives.
    pub(crate) fn group_is_objective(&self, group: usize) -> bool {
        !self.equations.iter().any(|e| e.group == group)
            && self
                .constraints
                .iter()
                .filter(|c| c.group == group)
                .all(|c| c.constraint.kind() == ConstraintKind::Objective)
            && self.constraints.iter().any(|c| c.group == group)
    }

    /// Whether some term is an optimisation objective (the solvers then polish after the
    /// equations are met).
    pub(crate) fn has_objectives(&self) -> bool {
        self.constraints.iter().any(|c| c.constraint.kind() == ConstraintKind::Objective)
    }

    /// The same problem with only the equations and constraints of priority groups
    /// `<= max_group` (seed Algorithm 3's `E_G`).
    pub(crate) fn restricted(&self, max_group: usize) -> Problem<'m> {
        let mut p = self.clone();
        p.equations.retain(|e| e.group <= max_group);
        p.constraints.retain(|c| c.group <= max_group);
        p.layout();
        p
    }

    /// The hard requirements alone: the support loop closures and the equality and inequality
    /// constraints (stability), without the targets and objectives.
    pub(crate) fn hard_part(&self) -> Problem<'m> {
        let mut p = self.clone();
        p.equations.retain(|e| e.priority == i64::MIN);
        p.constraints.retain(|c| c.constraint.kind() != ConstraintKind::Objective);
        p.layout();
        p
    }

    /// The first priority group with an equation or constraint outside `tol` at `ev` (the last
    /// group when all are met).
    pub(crate) fn first_unmet_group(&self, ev: &Evaluation, tol: f64) -> usize {
        let eqs =
            self.equations.iter().zip(&ev.errors).filter(|(_, (p, r))| *p > tol || *r > tol).map(|(e, _)| e.group);
        let cons = self.constraints.iter().zip(&ev.violations).filter(|(_, v)| **v > tol).map(|(c, _)| c.group);
        eqs.chain(cons).min().unwrap_or(self.groups - 1)
    }

    /// Rows of each equation and constraint as `(first row, row count, group)`.
    pub(crate) fn row_groups(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        let eqs = self.equations.iter().map(|e| (e.row, e.mask.count(), e.group));
        eqs.chain(self.constraints.iter().map(|c| (c.row, c.constraint.dim(), c.group)))
    }

    /// Fills `ws.current` (or `ws.candidate` when `candidate`) with the residual, errors and
    /// (when `jacobian`) the Jacobian at `q`.
    pub(crate) fn evaluate(&self, q: &[f64], ws: &mut Workspace, candidate: bool, jacobian: bool) {
        let model = self.model;
        match &self.anchor {
            // Root at the origin first, then moved so that the anchor sits at its world pose.
            Some((link, offset, world)) => {
                ws.data.update_unchecked(model, q, &Pose::identity());
                let base = world * (ws.data.link_poses[*link] * offset).inverse();
                ws.data.rebase(&base);
            }
            None => ws.data.update_unchecked(model, q, &self.base_pose),
        }
        let ev = if candidate { &mut ws.candidate } else { &mut ws.current };
        ev.base = ws.data.link_poses[model.root()];
        ev.pending.clear();
        ev.pending_rows.clear();
        ev.cost = 0.0;
        ev.group_costs.iter_mut().for_each(|c| *c = 0.0);
        for (k, eq) in self.equations.iter().enumerate() {
            let pose = ws.data.link_poses[eq.link] * eq.offset;
            let dp = eq.goal.translation.vector - pose.translation.vector;
            let dr = (eq.goal.rotation * pose.rotation.inverse()).scaled_axis();
            let err = [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z];
            let mut r = eq.row;
            for (i, &on) in eq.mask.0.iter().enumerate() {
                if on {
                    let v = err[i] * eq.weight;
                    ev.e[r] = v;
                    ev.cost += 0.5 * v * v;
                    ev.group_costs[eq.group] += 0.5 * v * v;
                    r += 1;
                }
            }
            // Norms over the constrained components of the position and of the rotation part.
            let norm = |range: std::ops::Range<usize>| {
                range.filter(|&i| eq.mask.0[i]).map(|i| err[i] * err[i]).fold(0.0, |a, b| a + b).sqrt()
            };
            ev.errors[k] = (norm(0..3), norm(3..6));
            if jacobian {
                let point = Point3::from(eq.offset.translation.vector);
                match &self.anchor {
                    Some((anchor, _, _)) => ws.data.relative_jacobian_into(model, *anchor, eq.link, &point, &mut ws.j6),
                    None => ws.data.jacobian_into(model, eq.link, &point, &mut ws.j6),
                }
                let mut r = eq.row;
                for (i, &on) in eq.mask.0.iter().enumerate() {
                    if on {
                        for c in 0..model.dof() {
                            ev.jacobian[(r, c)] = ws.j6[(i, c)] * eq.weight;
                        }
                        r += 1;
                    }
                }
            }
        }
        if self.constraints.is_empty() {
            return;
        }
        let com = if self.constraints.iter().any(|c| c.constraint.needs_com()) {
            let com = ws.data.com(model);
            ws.data.com_jacobian_into(model, &mut ws.jcom);
            if let (Some((anchor, _, _)), Some(c)) = (&self.anchor, com) {
                // The base follows the anchor: subtract the anchor's motion at the CoM point.
                let local = Point3::from(ws.data.link_poses[*anchor].inverse_transform_point(&c).coords);
                ws.data.jacobian_into(model, *anchor, &local, &mut ws.j6);
                for col in 0..model.dof() {
                    for r in 0..3 {
                        ws.jcom[(r, col)] -= ws.j6[(r, col)];
                    }
                }
            }
            com
        } else {
            None
        };
        let input = ConstraintInput { model, data: &ws.data, q, q0: &self.q0, com, com_jacobian: Some(&ws.jcom) };
        let n = model.dof();
        for (k, placed) in self.constraints.iter().enumerate() {
            let c = &placed.constraint;
            let dim = c.dim();
            let (value, rows) = (&mut ws.value[..dim], &mut ws.rows[..dim * n]);
            c.evaluate(&input, value, rows);
            for i in 0..dim {
                // Residual row and whether its Jacobian row counts (inactive inequality rows do not).
                let (e, active) = match c.kind() {
                    ConstraintKind::Equality | ConstraintKind::Objective => (-value[i], true),
                    ConstraintKind::Inequality => {
                        let band = c.activation();
                        if value[i] < 0.5 * band { (0.5 * band - value[i], true) } else { (0.0, false) }
                    }
                };
                let r = placed.row + i;
                ev.e[r] = e;
                ev.cost += 0.5 * e * e;
                ev.group_costs[placed.group] += 0.5 * e * e;
                if jacobian {
                    for col in 0..n {
                        ev.jacobian[(r, col)] = if active { rows[i * n + col] } else { 0.0 };
                    }
                    if !active {
                        ev.pending.push(Pending {
                            row: r,
                            value: value[i],
                            hold: 0.5 * c.activation(),
                            group: placed.group,
                        });
                        ev.pending_rows.extend_from_slice(&rows[i * n..(i + 1) * n]);
                    }
                }
            }
            ev.violations[k] = c.violation(&input, value).max(0.0);
        }
    }

    /// The residual, errors and Jacobian at `q` (new buffers), e.g. to check a constraint's
    /// Jacobian against finite differences.
    pub fn evaluate_at(&self, q: &[f64]) -> Result<Evaluation> {
        self.model.check_configuration(q)?;
        let mut ws = Workspace::new(self);
        self.evaluate(q, &mut ws, false, true);
        Ok(ws.current)
    }

    /// A fresh, independent check of `q` (new kinematics buffers): the seed's soundness test
    /// (section 4.3.1). Returns the evaluation (errors, violations, residual, base pose).
    pub fn verify(&self, q: &[f64]) -> Result<Evaluation> {
        self.model.check_configuration(q)?;
        let mut ws = Workspace::new(self);
        self.evaluate(q, &mut ws, false, false);
        Ok(ws.current)
    }

    /// The root's world pose at `q`: implied by the anchoring support (which keeps its pose at
    /// `q0`), or the fixed base pose.
    pub fn base_pose_at(&self, q: &[f64]) -> Pose {
        match &self.anchor {
            Some((link, offset, world)) => {
                let mut data = KinematicsData::new(self.model);
                data.update_path_unchecked(self.model, q, &Pose::identity(), *link);
                world * (data.link_poses[*link] * offset).inverse()
            }
            None => self.base_pose,
        }
    }

    /// The stability constraint, when one was added.
    pub fn stability(&self) -> Option<&StabilityConstraint> {
        self.stability.as_deref()
    }

    /// The anchoring support's link, when the base is implied by the supports.
    pub fn anchor_link(&self) -> Option<usize> {
        self.anchor.map(|a| a.0)
    }

    /// The stability report at `q` when the problem has a stability constraint: the signed
    /// distance of the GCoM to the support polygon's boundary \[m\] and the seed's inside verdict.
    pub fn stability_report(&self, q: &[f64], base: &Pose) -> Option<(f64, bool)> {
        let s = self.stability.as_ref()?;
        let mut data = KinematicsData::new(self.model);
        data.update_unchecked(self.model, q, base);
        let g = s.polygon.project(&data.com(self.model)?);
        Some((s.polygon.signed_distance(&g), s.polygon.contains_seed(&g)))
    }
}
