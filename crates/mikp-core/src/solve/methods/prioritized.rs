//! Priorities. Algorithm 3 solves stage by stage: stage `k` takes every equation of priority
//! group `<= k`, starts from the previous stage's answer and iterates Algorithm 1 to
//! convergence; a stage that fails ends the solve. The strict hierarchy instead takes one
//! step per iteration in which each group moves only in the null space of the groups above it:
//! `V = sum_k N_{k-1} (J_k N_{k-1})^+ (L_k - J_k V_{k-1})`, `N_k = N_{k-1} - (J_k N_{k-1})^+ (J_k N_{k-1})`.
//!
//! Groups: further supports (the kinematic loops) first, then the targets by increasing
//! `priority` value.

use super::super::descent::{Attempt, Ctx, StepRule, descend};
use super::super::problem::Workspace;
use super::super::solution::Status;
use super::basic::Basic;
use nalgebra::{DMatrix, DVector};

/// The singular triplets `(sigma, u, v)` of `a` (rows <= a few dozen) with `sigma > cutoff`,
/// from the symmetric eigen-decomposition of the smaller Gram matrix (`A A^T`, or `A^T A` when
/// `a` is tall): much cheaper than a general SVD at these sizes, and accurate to about 1e-8 of
/// the largest singular value, well inside the cut-off.
fn right_singular(a: &DMatrix<f64>, cutoff: f64) -> Vec<(f64, DVector<f64>, DVector<f64>)> {
    // nalgebra's eigen-decomposition panics on an empty matrix (a model without movable joints).
    if a.is_empty() {
        return Vec::new();
    }
    let wide = a.nrows() <= a.ncols();
    let gram = if wide { a * a.transpose() } else { a.transpose() * a };
    let eig = gram.symmetric_eigen();
    let mut out = Vec::new();
    for (k, &lambda) in eig.eigenvalues.iter().enumerate() {
        if !(lambda > cutoff * cutoff) {
            continue;
        }
        let sigma = lambda.sqrt();
        let w = eig.eigenvectors.column(k).into_owned();
        let (u, v) = if wide { (w.clone(), a.transpose() * &w / sigma) } else { (a * &w / sigma, w) };
        out.push((sigma, u, v));
    }
    out
}

/// The minimum-norm solution of `a x = r` and an orthonormal basis of the row space of `a`
/// (columns, `dof x rows`), from the Cholesky factor of the Gram matrix `a a^T = L L^T`: the
/// basis is `Q = a^T L^-T` and `x = Q L^-1 r`. This is the truncated pseudo-inverse's answer
/// whenever no singular value is near `cutoff`, at a fraction of an eigen-decomposition's cost;
/// `None` when `a` is tall or could be that close to rank-deficient (`sigma_min^2 >= 1 /
/// |L^-1|_F^2` proves it is not).
fn full_rank(a: &DMatrix<f64>, r: &DVector<f64>, cutoff: f64) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let m = a.nrows();
    if m == 0 || m > a.ncols() {
        return None;
    }
    let l = (a * a.transpose()).cholesky()?.unpack();
    let l_inv = l.solve_lower_triangular(&DMatrix::identity(m, m))?;
    // A thousand times the cut-off keeps the Gram matrix's conditioning harmless.
    if !(l_inv.norm_squared() * (1e3 * cutoff).powi(2) < 1.0) {
        return None;
    }
    let basis = a.transpose() * l_inv.transpose();
    let x = &basis * (&l_inv * r);
    Some((x, basis))
}

/// Algorithm 3: the groups solved stage by stage. A stage that fails ends the solve (the seed's
/// "no solution"), returning the previous stage's answer, which meets the higher priorities.
pub(crate) fn staged(ctx: &Ctx<'_, '_>, q0: &[f64]) -> Attempt {
    let mut q = q0.to_vec();
    let (mut iterations, mut history) = (0, Vec::new());
    for stage in 0..ctx.problem.groups {
        let sub = ctx.problem.restricted(stage);
        let sub_ctx = Ctx { problem: &sub, ..*ctx };
        let mut ws = Workspace::new(&sub);
        let a = descend(&sub_ctx, &q, &mut ws, &mut Basic);
        iterations += a.iterations;
        history.extend(a.history);
        if a.status != Status::Converged {
            let q = if stage == 0 { a.q } else { q };
            return Attempt { q, status: a.status, iterations, history };
        }
        q = a.q;
    }
    Attempt { q, status: Status::Converged, iterations, history }
}

/// The strict hierarchy (null-space projection), one step per iteration.
#[derive(Debug, Default)]
pub(crate) struct Hierarchical;

impl StepRule for Hierarchical {
    fn lexicographic(&self) -> bool {
        true
    }

    fn propose(&mut self, ctx: &Ctx<'_, '_>, _: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        let n = dq.len();
        let (j, e) = (ws.current.jacobian.as_ref(), &ws.current.e);
        dq.iter_mut().for_each(|v| *v = 0.0);
        // The null space of the groups done so far is N = I - V V^T, V the orthonormal right
        // singular vectors they used: projecting costs rows x dof per vector, not dof^2.
        let mut used: Vec<DVector<f64>> = Vec::new();
        // Rows that take part: inactive inequality rows (all zero) do not.
        let live = |row: usize| e[row] != 0.0 || (0..n).any(|c| j[(row, c)] != 0.0);
        let groups: Vec<Vec<usize>> = (0..ctx.problem.groups)
            .map(|group| {
                ctx.problem
                    .row_groups()
                    .filter(|&(_, _, g)| g == group)
                    .flat_map(|(r, k, _)| r..r + k)
                    .filter(|&r| live(r))
                    .collect()
            })
            .collect();
        let last = groups.iter().rposition(|rows| !rows.is_empty());
        for (group, rows) in groups.iter().enumerate() {
            if rows.is_empty() {
                continue;
            }
            // A = J_k N = J_k - (J_k V) V^T, r = L_k - J_k V_step.
            let jk = DMatrix::from_fn(rows.len(), n, |i, c| j[(rows[i], c)]);
            let mut a = jk.clone();
            for v in &used {
                let w = &jk * v;
                a.ger(-1.0, &w, v, 1.0);
            }
            let r = DVector::from_iterator(rows.len(), rows.iter().map(|&row| e[row]))
                - &jk * DVector::from_column_slice(dq);
            // Directions the higher groups have used up leave singular values at rounding
            // level; the cut-off is relative to this group's own Jacobian, not to the projected one.
            let cutoff = 1e-7 * jk.amax();
            let objective = ctx.problem.group_is_objective(group);
            if !objective {
                if let Some((x, basis)) = full_rank(&a, &r, cutoff) {
                    dq.iter_mut().zip(x.iter()).for_each(|(d, x)| *d += x);
                    if Some(group) != last {
                        used.extend(basis.column_iter().map(|c| c.into_owned()));
                    }
                    continue;
                }
            }
            for (sigma, u, v) in right_singular(&a, cutoff) {
                // Objectives take a damped step (sigma / (sigma^2 + 1)), so that their weight sets
                // how fast they pull instead of the full null-space jump.
                let gain = if objective { sigma / (sigma * sigma + 1.0) } else { 1.0 / sigma };
                let c = u.dot(&r) * gain;
                // v lies in the range of N (a combination of A's rows).
                for i in 0..n {
                    dq[i] += v[i] * c;
                }
                // The last group leaves no one to project for.
                if Some(group) != last {
                    used.push(v);
                }
            }
        }
        dq.iter().any(|v| *v != 0.0)
    }
}
