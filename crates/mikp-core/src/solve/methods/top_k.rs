//! Algorithm 5: each iteration, the least-squares step on the `k` joints (columns) that advance
//! the targets most, by the predicted single-joint reduction `(J_j^T L)^2 / |J_j|^2`.

use super::super::descent::{Ctx, StepRule};
use super::super::linalg::{columns, pinv_solve};
use super::super::workspace::Workspace;
use super::single_variable::column_stats;

/// The `k` most effective joints per iteration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TopK {
    pub(crate) k: usize,
}

impl TopK {
    /// The columns of the `k` largest predicted reductions.
    pub(crate) fn select(&self, ws: &Workspace) -> Vec<usize> {
        let mut scored: Vec<(usize, f64)> =
            column_stats(ws).enumerate().map(|(c, (g, n2, _))| (c, if n2 > 0.0 { g * g / n2 } else { 0.0 })).collect();
        scored.sort_by(|a, b| b.1.total_cmp(&a.1));
        scored.into_iter().take(self.k).filter(|(_, s)| *s > 0.0).map(|(c, _)| c).collect()
    }
}

/// The least-squares step restricted to `cols`, written into the full `dq`.
pub(crate) fn step_on_columns(ws: &Workspace, cols: &[usize], dq: &mut [f64]) -> bool {
    dq.iter_mut().for_each(|v| *v = 0.0);
    if cols.is_empty() {
        return false;
    }
    let sub = columns(ws.current.jacobian.as_ref(), cols);
    let mut x = vec![0.0; cols.len()];
    pinv_solve(sub.as_ref(), &ws.current.e, 0.0, &mut x);
    for (&c, v) in cols.iter().zip(x) {
        dq[c] = v;
    }
    dq.iter().any(|v| *v != 0.0)
}

impl StepRule for TopK {
    fn propose(&mut self, _: &Ctx<'_, '_>, _: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        let cols = self.select(ws);
        step_on_columns(ws, &cols, dq)
    }
}
