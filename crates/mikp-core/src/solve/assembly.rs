//! The residual and Jacobian assembly (seed Eq. 4.4-4.6, with the constraint rows of Eq. 6.2):
//! a problem evaluated at one configuration, and the fresh soundness check (section 4.3.1).
//!
//! Each equation's error is `[p_goal - p; log(R_goal R^T)]` in world axes (position \[m\], then
//! rotation vector \[rad\]), masked per axis and scaled by the equation's weight. The Jacobian
//! rows are relative Jacobians (Eq. 4.5) in world axes when a support anchors the base.

use super::active_set::Pending;
use super::problem::Problem;
use super::workspace::Workspace;
use crate::constraints::{ConstraintInput, ConstraintKind};
use crate::error::Result;
use crate::math::Pose;
use faer::Mat;
use nalgebra::Point3;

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

impl Evaluation {
    pub(crate) fn new(problem: &Problem<'_>) -> Self {
        let rows = problem.rows;
        Evaluation {
            e: vec![0.0; rows],
            // Sized by the first evaluation that fills it (see `Workspace::size_jacobians`).
            jacobian: Mat::zeros(rows, 0),
            cost: 0.0,
            group_costs: vec![0.0; problem.groups],
            errors: vec![(0.0, 0.0); problem.equations.len()],
            violations: vec![0.0; problem.constraints.len()],
            pending: Vec::new(),
            pending_rows: Vec::new(),
            base: Pose::identity(),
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
impl Problem<'_> {
    /// Fills `ws.current` (or `ws.candidate` when `candidate`) with the residual, errors and
    /// (when `jacobian`) the Jacobian at `q`.
    pub(crate) fn evaluate(&self, q: &[f64], ws: &mut Workspace, candidate: bool, jacobian: bool) {
        let model = self.model;
        let anchored_com = self.anchor.is_some() && self.constraints.iter().any(|c| c.constraint.needs_com());
        if jacobian || anchored_com {
            ws.size_jacobians(model.dof(), jacobian.then_some(candidate));
        }
        self.place(q, &mut ws.data);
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
                    Some(anchor) => ws.data.relative_jacobian_into(model, anchor.link, eq.link, &point, &mut ws.j6),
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
            if let (Some(anchor), Some(c)) = (&self.anchor, com) {
                // The base follows the anchor: subtract the anchor's motion at the CoM point.
                let local = Point3::from(ws.data.link_poses[anchor.link].inverse_transform_point(&c).coords);
                ws.data.jacobian_into(model, anchor.link, &local, &mut ws.j6);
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
                        let hold = c.hold(i);
                        if value[i] < hold { (hold - value[i], true) } else { (0.0, false) }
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
                        ev.pending.push(Pending { row: r, value: value[i], hold: c.hold(i), group: placed.group });
                        ev.pending_rows.extend_from_slice(&rows[i * n..(i + 1) * n]);
                    }
                }
            }
            ev.violations[k] = c.violation(&input, value).max(0.0);
        }
    }

    /// The kinematics of `q` in `data`, with the root where the problem puts it: moved so that
    /// the anchoring support sits at its world pose, or at the given base pose.
    pub(crate) fn place(&self, q: &[f64], data: &mut crate::kinematics::KinematicsData) {
        match &self.anchor {
            // Root at the origin first, then moved so that the anchor sits at its world pose.
            Some(anchor) => {
                data.update_unchecked(self.model, q, &Pose::identity());
                let base = anchor.base(&data.link_poses[anchor.link]);
                data.rebase(&base);
            }
            None => data.update_unchecked(self.model, q, &self.base_pose),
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
        let mut ws = Workspace::new(self);
        self.verify_in(q, &mut ws)?;
        Ok(ws.current)
    }

    /// [`Problem::verify`] in the buffers of `ws`, without allocating: the evaluation is
    /// recomputed from `q` alone (kinematics from scratch; nothing `ws` held is read), so it is
    /// as independent of the solver's own evaluations as a new workspace. Leaves the kinematics
    /// of `q` in `ws.data`. On a model of 200,000 joints the allocation this saves cost as much as
    /// the FK pass itself.
    pub(crate) fn verify_in<'w>(&self, q: &[f64], ws: &'w mut Workspace) -> Result<&'w Evaluation> {
        self.model.check_configuration(q)?;
        self.evaluate(q, ws, false, false);
        Ok(&ws.current)
    }
}
