//! The linearised active set of the inequality constraints (seed section 6.1, Eq. 6.2): which
//! inactive rows a proposed step may cross, and whether they join the active set or cut the
//! step (a ratio test).

use super::assembly::Evaluation;

/// Pending rows within this many hold distances of their bound are activated when a step
/// would cross them (farther ones cut the step instead): rows that second-order drift left
/// just outside a narrow band would otherwise cut every other step to a sliver.
pub(crate) const NEAR: f64 = 8.0;

impl Evaluation {
    /// The linearised active set for the step `dq`. Pending (inactive) inequality rows that
    /// `dq` would take below their hold point: those already near it (`value <` [`NEAR`]
    /// `hold`) are activated (equations holding them at the hold point) and `Activate` asks for
    /// the step again; otherwise the step is cut where the first of them reaches its hold point
    /// (`Cut(alpha)`, a ratio test), so the next iteration finds it at the boundary.
    pub(crate) fn limit_step(&mut self, dq: &[f64]) -> StepLimit {
        let n = dq.len();
        let mut activated = false;
        let mut alpha = 1.0f64;
        let mut k = 0;
        while k < self.pending.len() {
            let row = &self.pending_rows[k * n..(k + 1) * n];
            let p = self.pending[k];
            let predicted = p.value + row.iter().zip(dq).map(|(a, b)| a * b).sum::<f64>();
            if predicted >= p.hold {
                k += 1;
                continue;
            }
            if p.value >= NEAR * p.hold {
                alpha = alpha.min((p.value - p.hold) / (p.value - predicted));
                k += 1;
                continue;
            }
            let e = p.hold - p.value;
            self.e[p.row] = e;
            self.cost += 0.5 * e * e;
            self.group_costs[p.group] += 0.5 * e * e;
            for (c, v) in row.iter().enumerate() {
                self.jacobian[(p.row, c)] = *v;
            }
            self.pending.swap_remove(k);
            let last = self.pending.len();
            if k != last {
                let (head, tail) = self.pending_rows.split_at_mut(last * n);
                head[k * n..(k + 1) * n].copy_from_slice(&tail[..n]);
            }
            self.pending_rows.truncate(last * n);
            activated = true;
        }
        if activated {
            StepLimit::Activate
        } else if alpha < 1.0 {
            StepLimit::Cut(alpha)
        } else {
            StepLimit::Free
        }
    }

    /// Leaves joint `c` out of the step: its column of the Jacobian is zeroed, and so is its
    /// entry of every pending row, so that a row the active set activates later in the same
    /// iteration does not bring the joint back. (It did: the activated row's full Jacobian row
    /// moved a joint blocked at its limit, which the support and target rows, blind to it, did
    /// not account for. With the hierarchy's null-space projection the joint took the whole
    /// target correction, several radians, and broke the support loop: the seed's 8.1 with
    /// stability stalled at 0.11 m.)
    pub(crate) fn block_column(&mut self, c: usize) {
        for r in 0..self.jacobian.nrows() {
            self.jacobian[(r, c)] = 0.0;
        }
        let n = self.jacobian.ncols();
        self.pending_rows.iter_mut().skip(c).step_by(n.max(1)).for_each(|v| *v = 0.0);
    }
}

/// What the active set makes of a proposed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepLimit {
    /// No inequality is in the way.
    Free,
    /// Rows near their bound joined the active set: propose again.
    Activate,
    /// Scale the step by this factor (a far row would otherwise be crossed).
    Cut(f64),
}

/// An inactive inequality row of an evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pending {
    pub(crate) row: usize,
    pub(crate) value: f64,
    pub(crate) hold: f64,
    pub(crate) group: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// A pending row activated after a joint was blocked does not bring the joint back.
    #[test]
    fn an_activated_row_keeps_a_blocked_joint_out() {
        let mut ev = Evaluation {
            e: vec![0.1, 0.0],
            jacobian: Mat::from_fn(2, 3, |r, c| if r == 0 { 1.0 + c as f64 } else { 0.0 }),
            cost: 0.005,
            group_costs: vec![0.005],
            errors: vec![(0.1, 0.0)],
            violations: vec![0.0],
            pending: vec![Pending { row: 1, value: 2e-3, hold: 5e-4, group: 0 }],
            pending_rows: vec![1.0, 1.0, 1.0],
            base: crate::math::Pose::identity(),
        };
        ev.block_column(1);
        assert_eq!((0..2).map(|r| ev.jacobian[(r, 1)]).collect::<Vec<_>>(), [0.0, 0.0]);
        // The step lowers the row's value below its hold point: the row is activated.
        assert_eq!(ev.limit_step(&[-1.0, 0.0, -1.0]), StepLimit::Activate);
        assert_eq!((0..3).map(|c| ev.jacobian[(1, c)]).collect::<Vec<_>>(), [1.0, 0.0, 1.0]);
    }
}
