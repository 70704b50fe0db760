//! Algorithms 4 and 6: one joint per iteration, with the least-squares step of that column
//! alone, `V_j = (J_j^T J_j)^-1 J_j^T L` (the seed's `(J_j^T J)^-1` read as the column's own
//! normal equation, see SEED-GUIDE).
//!
//! The seed's choices ignore the residual (Algorithm 4: the largest diagonal of `J^T J`;
//! Algorithm 6: the largest column sum of `|J|`) and can keep picking a joint that cannot help,
//! which the shared iteration reports as a stall. The default picks the joint with the largest
//! predicted reduction `(J_j^T L)^2 / |J_j|^2`: exact coordinate descent on the linearised
//! problem, which converges.

use super::super::descent::{Ctx, StepRule};
use super::super::workspace::Workspace;
use super::VariableRule;

/// One joint per iteration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SingleVariable {
    pub(crate) rule: VariableRule,
}

/// For each column: `(J_j^T L, |J_j|^2, sum |J_ij|)`.
pub(crate) fn column_stats(ws: &Workspace) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
    let (j, e) = (ws.current.jacobian.as_ref(), &ws.current.e);
    (0..j.ncols()).map(move |c| {
        let (mut g, mut n2, mut abs) = (0.0, 0.0, 0.0);
        for r in 0..j.nrows() {
            let v = j[(r, c)];
            g += v * e[r];
            n2 += v * v;
            abs += v.abs();
        }
        (g, n2, abs)
    })
}

impl StepRule for SingleVariable {
    fn propose(&mut self, _: &Ctx<'_, '_>, _: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        dq.iter_mut().for_each(|v| *v = 0.0);
        let score = |(g, n2, abs): (f64, f64, f64)| match self.rule {
            VariableRule::PredictedReduction => {
                if n2 > 0.0 {
                    g * g / n2
                } else {
                    0.0
                }
            }
            VariableRule::Diagonal => n2,
            VariableRule::ColumnSum => abs,
        };
        let best = column_stats(ws).enumerate().map(|(c, s)| (c, s, score(s))).max_by(|a, b| a.2.total_cmp(&b.2));
        match best {
            Some((c, (g, n2, _), s)) if s > 0.0 && n2 > 0.0 => {
                dq[c] = g / n2;
                true
            }
            _ => false,
        }
    }
}
