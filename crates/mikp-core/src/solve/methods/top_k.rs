//! Algorithm 5: each iteration, the least-squares step on the `k` joints (columns) that advance
//! the targets most.
//!
//! The seed ranks joint `i` by "norm <- sum_j |RHS(E_j) - LHS(E_j(theta_i))|" and keeps the
//! three smallest (its line 11): read as the L1 norm of the residual left once joint `i` alone
//! takes its least-squares correction, `sum_r |L_r - J_ri v_i|` with `v_i = J_i^T L / |J_i|^2`
//! ([`Ranking::SeedNorm`], method `top_k_seed`, as in the seed). The default picks the joints
//! one at a time by the predicted reduction of the squared residual, `(J_i^T r)^2 / |J_i|^2`,
//! where `r` is the residual the joints picked before leave after their least-squares step
//! (greedy matching pursuit; [`Ranking::PredictedReduction`], method `top_k`): changed,
//! because it is the quantity the least-squares step lowers, and because ranking every joint
//! against the full residual `L` picks joints that advance the targets the same way: on the
//! seed's 8.1 the shoulder pitch, elbow yaw and shoulder roll columns had singular values
//! 0.22, 0.22 and 8e-4, the undamped step on them overshot and the solve was 2.5 mm away after
//! 25 iterations, where the greedy choice converges in 12.

use super::super::descent::{Ctx, StepRule};
use super::super::linalg::{columns, pinv_solve};
use super::super::workspace::Workspace;
use super::single_variable::column_stats;

/// How Algorithm 5 ranks the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ranking {
    /// Greedy: each joint of the largest predicted reduction `(J_i^T r)^2 / |J_i|^2` of the
    /// residual `r` the joints before it leave (method `top_k`).
    PredictedReduction,
    /// The seed's norm: the smallest L1 residual after joint `i`'s own correction (`top_k_seed`).
    SeedNorm,
}

/// The `k` most effective joints per iteration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TopK {
    pub(crate) k: usize,
    pub(crate) ranking: Ranking,
}

impl TopK {
    /// The columns of the `k` best-ranked joints (columns that cannot move the residual left out).
    pub(crate) fn select(&self, ws: &Workspace) -> Vec<usize> {
        match self.ranking {
            Ranking::PredictedReduction => self.pursue(ws),
            Ranking::SeedNorm => self.seed_norm(ws),
        }
    }

    /// The seed's ranking: the `k` joints of least L1 residual after their own correction.
    fn seed_norm(&self, ws: &Workspace) -> Vec<usize> {
        let (j, e) = (ws.current.jacobian.as_ref(), &ws.current.e);
        let mut scored: Vec<(usize, f64)> = column_stats(ws)
            .enumerate()
            .filter(|(_, (g, n2, _))| *n2 > 0.0 && *g != 0.0)
            .map(|(c, (g, n2, _))| {
                let v = g / n2;
                (c, -(0..j.nrows()).map(|r| (e[r] - j[(r, c)] * v).abs()).sum::<f64>())
            })
            .collect();
        scored.sort_by(|a, b| b.1.total_cmp(&a.1));
        scored.into_iter().take(self.k).map(|(c, _)| c).collect()
    }

    /// Greedy matching pursuit: `k` times, the joint of the largest predicted reduction of the
    /// residual that the joints chosen so far leave after their least-squares step.
    fn pursue(&self, ws: &Workspace) -> Vec<usize> {
        let (j, e) = (ws.current.jacobian.as_ref(), &ws.current.e);
        let norms: Vec<f64> = column_stats(ws).map(|(_, n2, _)| n2).collect();
        let mut chosen: Vec<usize> = Vec::with_capacity(self.k);
        let mut r = e.to_vec();
        let mut x = Vec::with_capacity(self.k);
        while chosen.len() < self.k {
            let score = |c: usize| {
                let g: f64 = (0..j.nrows()).map(|row| j[(row, c)] * r[row]).sum();
                g * g / norms[c]
            };
            let best = (0..j.ncols())
                .filter(|c| norms[*c] > 0.0 && !chosen.contains(c))
                .map(|c| (c, score(c)))
                .filter(|(_, s)| *s > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let Some((c, _)) = best else { break };
            chosen.push(c);
            x.resize(chosen.len(), 0.0);
            pinv_solve(columns(j, &chosen).as_ref(), e, 0.0, &mut x);
            for (row, ri) in r.iter_mut().enumerate() {
                *ri = e[row] - chosen.iter().zip(&x).map(|(&c, v)| j[(row, c)] * v).sum::<f64>();
            }
        }
        chosen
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
