//! Algorithm 9 (MIKP*): a start searched by the seed's "first function", then each iteration
//! tries the variants' corrections and executes the one that reaches the lowest residual ("by
//! trial", the seed's "calling the improvements and comparing their results"). The trials cost
//! one forward-kinematics pass each, no Jacobian.
//!
//! As in the seed ([`Variants::Seed`], method `mikp_star_seed`): the start is Algorithm 2's
//! library posture then Algorithm 8's interval search, taken as it comes; the variants are the
//! improvements the seed's section 5.5 names (Alg. 3-7): Algorithm 1's full step, Algorithm 3's
//! step on the equations of the priority groups up to the first unmet one, Algorithm 5's top-k
//! step ranked by the seed's norm, Algorithm 4's single variable (largest diagonal of `J^T J`)
//! and Algorithm 7's best chain.
//!
//! The default ([`Variants::Improved`], method `mikp_star`) is changed, because the seed's
//! choices can all stall where a damped step still progresses: its start is the best of `q0`,
//! Algorithm 2's posture and Algorithms 8/10's searched start (each kept only where it lowers
//! the residual); its variants add the Levenberg-Marquardt step and use the converging ranking
//! rules (predicted reduction) for the top-k and single-variable steps; Algorithm 3's step is
//! left to the `prioritized` and `hierarchical` methods.

use super::super::descent::{Ctx, StepRule, clamp};
use super::super::linalg::pinv_solve;
use super::super::workspace::Workspace;
use super::VariableRule;
use super::top_k::Ranking;
use super::{Damped, PerChain, SingleVariable, TopK, init};

/// Which start and which variants Algorithm 9 uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Variants {
    /// mikp's choice (method `mikp_star`).
    Improved,
    /// The seed's (method `mikp_star_seed`).
    Seed,
}

/// The start of Algorithm 9.
pub(crate) fn start(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace, variants: Variants) -> Vec<f64> {
    let library = init::posture_library(ctx, q0, ws);
    match variants {
        Variants::Improved => init::interval_then_refine(ctx, &library, ws),
        Variants::Seed => init::interval_search(ctx, &library, ws),
    }
}

/// Per-iteration choice among the variants.
#[derive(Debug)]
pub(crate) struct MikpStar {
    variants: Variants,
    damped: Damped,
    top_k: TopK,
    per_chain: PerChain,
    trial: Vec<f64>,
    cand: Vec<f64>,
}

/// Algorithm 3's correction at the current evaluation: the least-squares step of the equations
/// and constraints of the priority groups up to the first unmet one (the stage Algorithm 3
/// would be iterating), written into `dq`.
fn staged_step(ctx: &Ctx<'_, '_>, ws: &Workspace, dq: &mut [f64]) -> bool {
    let stage = ctx.problem.first_unmet_group(&ws.current, ctx.opts.tolerance);
    let picked: Vec<usize> =
        ctx.problem.row_groups().filter(|&(_, _, g)| g <= stage).flat_map(|(first, n, _)| first..first + n).collect();
    let j = ws.current.jacobian.as_ref();
    let sub = faer::Mat::from_fn(picked.len(), j.ncols(), |r, c| j[(picked[r], c)]);
    let e: Vec<f64> = picked.iter().map(|&r| ws.current.e[r]).collect();
    pinv_solve(sub.as_ref(), &e, 0.0, dq);
    dq.iter().any(|v| *v != 0.0)
}

impl MikpStar {
    pub(crate) fn new(n: usize, k: usize, variants: Variants) -> Self {
        let ranking = match variants {
            Variants::Improved => Ranking::PredictedReduction,
            Variants::Seed => Ranking::SeedNorm,
        };
        MikpStar {
            variants,
            damped: Damped::new(),
            top_k: TopK { k, ranking },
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

    /// Variant `variant`'s correction into `trial`; false when it has none.
    fn variant(&mut self, variant: usize, ctx: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace, trial: &mut [f64]) -> bool {
        let full = |ws: &Workspace, trial: &mut [f64]| {
            pinv_solve(ws.current.jacobian.as_ref(), &ws.current.e, 0.0, trial);
            true
        };
        match (self.variants, variant) {
            (_, 0) => full(ws, trial),
            (Variants::Improved, 1) => self.damped.step(ws, trial),
            (Variants::Seed, 1) => staged_step(ctx, ws, trial),
            (_, 2) => self.top_k.propose(ctx, q, ws, trial),
            (Variants::Improved, 3) => {
                SingleVariable { rule: VariableRule::PredictedReduction }.propose(ctx, q, ws, trial)
            }
            (Variants::Seed, 3) => SingleVariable { rule: VariableRule::Diagonal }.propose(ctx, q, ws, trial),
            _ => self.per_chain.best_chain(ctx, q, ws, trial).is_some(),
        }
    }
}

impl StepRule for MikpStar {
    fn propose(&mut self, ctx: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        let mut trial = std::mem::take(&mut self.trial);
        let mut best = f64::INFINITY;
        for variant in 0..5 {
            if self.variant(variant, ctx, q, ws, &mut trial) {
                let c = self.trial_cost(ctx, q, &trial, ws);
                if c < best {
                    best = c;
                    dq.copy_from_slice(&trial);
                }
            }
        }
        self.trial = trial;
        if self.variants == Variants::Improved {
            // The damping relaxes while the trials keep lowering the cost, and grows when none does.
            self.damped.lambda =
                if best < ws.current.cost { (self.damped.lambda / 3.0).max(1e-12) } else { self.damped.lambda * 4.0 };
        }
        best.is_finite()
    }
}
