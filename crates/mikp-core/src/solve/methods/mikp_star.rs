//! Algorithm 9 (MIKP*): the start is the best of `q0`, Algorithm 2's library posture and
//! Algorithms 8/10's searched start; then each iteration tries the variants' corrections
//! (Algorithm 1's full step, the damped step, Algorithm 5's top-k step, Algorithm 7's best
//! chain, the single-variable step) and executes the one that reaches the lowest residual
//! ("by trial"). The trials cost one forward-kinematics pass each, no Jacobian.

use super::super::descent::{Ctx, StepRule, clamp};
use super::super::linalg::pinv_solve;
use super::super::workspace::Workspace;
use super::VariableRule;
use super::{Damped, PerChain, SingleVariable, TopK, init};

/// The start of Algorithm 9.
pub(crate) fn start(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Vec<f64> {
    let library = init::posture_library(ctx, q0, ws);
    init::interval_then_refine(ctx, &library, ws)
}

/// Per-iteration choice among the variants.
#[derive(Debug)]
pub(crate) struct MikpStar {
    damped: Damped,
    top_k: TopK,
    per_chain: PerChain,
    trial: Vec<f64>,
    cand: Vec<f64>,
}

impl MikpStar {
    pub(crate) fn new(n: usize, k: usize) -> Self {
        MikpStar {
            damped: Damped::new(),
            top_k: TopK { k },
            per_chain: PerChain::default(),
            trial: vec![0.0; n],
            cand: vec![0.0; n],
        }
    }

    /// The cost after taking `trial` from `q` (clamped).
    fn trial_cost(&mut self, ctx: &Ctx<'_, '_>, q: &[f64], trial: &[f64], ws: &mut Workspace) -> f64 {
        for i in 0..q.len() {
            self.cand[i] = q[i] + trial[i];
        }
        clamp(ctx.problem, &mut self.cand);
        ctx.problem.evaluate(&self.cand, ws, true, false);
        ws.candidate.cost
    }
}

impl StepRule for MikpStar {
    fn propose(&mut self, ctx: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        let mut trial = std::mem::take(&mut self.trial);
        let mut best = f64::INFINITY;
        for variant in 0..5 {
            let ok = match variant {
                0 => {
                    pinv_solve(ws.current.jacobian.as_ref(), &ws.current.e, 0.0, &mut trial);
                    true
                }
                1 => self.damped.step(ws, &mut trial),
                2 => self.top_k.propose(ctx, q, ws, &mut trial),
                3 => SingleVariable { rule: VariableRule::PredictedReduction }.propose(ctx, q, ws, &mut trial),
                _ => self.per_chain.best_chain(ctx, q, ws, &mut trial).is_some(),
            };
            if ok {
                let c = self.trial_cost(ctx, q, &trial, ws);
                if c < best {
                    best = c;
                    dq.copy_from_slice(&trial);
                }
            }
        }
        self.trial = trial;
        // The damping relaxes while the trials keep lowering the cost, and grows when none does.
        self.damped.lambda =
            if best < ws.current.cost { (self.damped.lambda / 3.0).max(1e-12) } else { self.damped.lambda * 4.0 };
        best.is_finite()
    }
}
