//! Algorithm 7: each iteration, the least-squares step of the one kinematic chain that lowers
//! the residual most, found by trying every chain's step ([`crate::model::Chain`]).

use super::super::descent::{Ctx, StepRule, clamp};
use super::super::workspace::Workspace;
use super::top_k::step_on_columns;

/// One chain per iteration.
#[derive(Debug, Clone, Default)]
pub(crate) struct PerChain {
    trial: Vec<f64>,
    best: Vec<f64>,
}

impl PerChain {
    /// The best chain's step into `dq` and the cost it reaches; false if no chain helps.
    pub(crate) fn best_chain(
        &mut self,
        ctx: &Ctx<'_, '_>,
        q: &[f64],
        ws: &mut Workspace,
        dq: &mut [f64],
    ) -> Option<f64> {
        let n = q.len();
        self.trial.resize(n, 0.0);
        self.best.resize(n, 0.0);
        let mut best_cost = f64::INFINITY;
        let mut cand = vec![0.0; n];
        for chain in ctx.problem.model.chains() {
            if !step_on_columns(ws, &chain.coordinates, &mut self.trial) {
                continue;
            }
            for i in 0..n {
                cand[i] = q[i] + self.trial[i];
            }
            clamp(ctx.problem, &mut cand);
            ctx.problem.evaluate(&cand, ws, true, false);
            if ws.candidate.cost < best_cost {
                best_cost = ws.candidate.cost;
                self.best.copy_from_slice(&self.trial);
            }
        }
        dq.copy_from_slice(&self.best);
        best_cost.is_finite().then_some(best_cost)
    }
}

impl StepRule for PerChain {
    fn propose(&mut self, ctx: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        self.best_chain(ctx, q, ws, dq).is_some()
    }
}
