//! Beyond the seed: damped least squares (Levenberg-Marquardt) with adaptive damping and joint
//! limit handling, the fast default.
//!
//! Step: `(J^T J + lambda (diag(J^T J) + mu I)) V = J^T L`. A step that lowers the cost is
//! taken and the damping divided by 3; one that does not is rejected and the damping
//! multiplied by 4. Joints at a limit whose gradient pushes further out are left out of the
//! step by the shared iteration (their columns are zero), which the damping keeps regular.

use super::super::descent::{Acceptance, Ctx, StepRule};
use super::super::linalg::DampedSolver;
use super::super::workspace::Workspace;

/// Levenberg-Marquardt state.
#[derive(Debug)]
pub(crate) struct Damped {
    pub(crate) lambda: f64,
    solver: DampedSolver,
}

impl Damped {
    pub(crate) fn new() -> Self {
        Damped { lambda: 1e-3, solver: DampedSolver::new() }
    }

    /// The damped step at the current evaluation, without the accept/reject protocol.
    pub(crate) fn step(&mut self, ws: &Workspace, dq: &mut [f64]) -> bool {
        self.solver.solve(ws.current.jacobian.as_ref(), &ws.current.e, self.lambda, dq)
    }
}

impl StepRule for Damped {
    fn propose(&mut self, _: &Ctx<'_, '_>, _: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        self.step(ws, dq)
    }

    fn acceptance(&self) -> Acceptance {
        Acceptance::Damped
    }

    fn feedback(&mut self, accepted: bool) -> bool {
        self.lambda = if accepted { (self.lambda / 3.0).max(1e-12) } else { self.lambda * 4.0 };
        self.lambda < 1e12
    }
}
