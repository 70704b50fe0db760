//! The reusable buffers of one thread's evaluations of a problem.

use super::assembly::Evaluation;
use super::problem::Problem;
use crate::kinematics::KinematicsData;
use nalgebra::{Matrix3xX, Matrix6xX};

/// Reusable buffers for evaluating one problem (one per thread).
///
/// The dof-wide Jacobian buffers (`j6` and each evaluation's stacked Jacobian) are allocated on
/// the first evaluation that needs them (`Workspace::size_jacobians`): a fresh check needs
/// none, and on a model of 200,000 joints allocating them took longer than an FK pass.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) data: KinematicsData,
    pub(crate) j6: Matrix6xX<f64>,
    pub(crate) jcom: Matrix3xX<f64>,
    pub(crate) value: Vec<f64>,
    pub(crate) rows: Vec<f64>,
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
            j6: Matrix6xX::zeros(0),
            jcom: Matrix3xX::zeros(dof),
            value: vec![0.0; widest],
            rows: vec![0.0; widest * dof],
            current: Evaluation::new(problem),
            candidate: Evaluation::new(problem),
        }
    }

    /// Whether the buffers, made for a problem on the same model, are sized for `problem` (the
    /// same rows, priority groups, equations and constraints): a tracker keeps its workspace
    /// while the frames' targets keep their shape.
    pub(crate) fn fits(&self, problem: &Problem<'_>) -> bool {
        let ev = &self.current;
        ev.e.len() == problem.rows
            && ev.group_costs.len() == problem.groups
            && ev.errors.len() == problem.equations.len()
            && ev.violations.len() == problem.constraints.len()
    }

    /// Sizes `j6` and, with `stacked`, the stacked Jacobian of `current` (or `candidate`) for
    /// `dof` joints, allocating only the first time.
    pub(crate) fn size_jacobians(&mut self, dof: usize, stacked: Option<bool>) {
        if self.j6.ncols() != dof {
            self.j6 = Matrix6xX::zeros(dof);
        }
        if let Some(candidate) = stacked {
            let ev = if candidate { &mut self.candidate } else { &mut self.current };
            if ev.jacobian.ncols() != dof {
                ev.jacobian = faer::Mat::zeros(ev.e.len(), dof);
            }
        }
    }
}
