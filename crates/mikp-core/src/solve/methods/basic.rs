//! Algorithm 1: the basic Multiple IKP iteration, `V = J^+ L` (Eq. 4.7) with the SVD
//! pseudo-inverse (rank-revealing, minimum norm).

use super::super::descent::{Ctx, StepRule};
use super::super::linalg::pinv_solve;
use super::super::workspace::Workspace;

/// The full Gauss-Newton step on every joint.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Basic;

impl StepRule for Basic {
    fn propose(&mut self, _: &Ctx<'_, '_>, _: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        pinv_solve(ws.current.jacobian.as_ref(), &ws.current.e, 0.0, dq);
        dq.iter().any(|v| *v != 0.0)
    }
}
