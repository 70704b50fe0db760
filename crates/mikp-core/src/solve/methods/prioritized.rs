//! Priorities. Algorithm 3 solves stage by stage: stage `k` takes every equation of priority
//! group `<= k`, starts from the previous stage's answer and iterates Algorithm 1 to
//! convergence; a stage that fails ends the solve. The strict hierarchy instead takes one
//! step per iteration in which each group moves only in the null space of the groups above it:
//! `V = sum_k N_{k-1} (J_k N_{k-1})^+ (L_k - J_k V_{k-1})`, `N_k = N_{k-1} - (J_k N_{k-1})^+ (J_k N_{k-1})`.
//!
//! Groups: further supports (the kinematic loops) first, then the targets by increasing
//! `priority` value.

use super::super::descent::{Attempt, Ctx, StepRule, descend};
use super::super::solution::Status;
use super::super::workspace::Workspace;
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

/// The minimum-norm solution of `A x = r` for the `m` rows of `a` (row-major, `m x n`), added to
/// `dq`, and an orthonormal basis of their span appended to `basis` (rows of `n`), from the
/// Cholesky factor of the Gram matrix `A A^T = L L^T`: the basis rows are those of `L^-1 A`,
/// and `x = A^T L^-T L^-1 r`. This is the truncated pseudo-inverse's answer whenever no singular
/// value is near `cutoff`, at a fraction of an eigen-decomposition's cost; false (nothing
/// written) when the rows could be that close to dependent (`sigma_min^2 >= 1 / |L^-1|_F^2`
/// proves they are not) or outnumber the columns.
fn full_rank(
    a: &[f64],
    m: usize,
    r: &[f64],
    cutoff: f64,
    dq: &mut [f64],
    basis: Option<&mut Vec<f64>>,
    scratch: &mut Scratch,
) -> bool {
    let n = dq.len();
    if m == 0 || m > n {
        return false;
    }
    let row = |i: usize| &a[i * n..(i + 1) * n];
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let Scratch { l, inv, q, .. } = scratch;
    l.clear();
    l.resize(m * m, 0.0);
    inv.clear();
    inv.resize(m * m, 0.0);
    q.clear();
    q.resize(n, 0.0);
    // Cholesky of the Gram matrix, lower triangle, row-major m x m.
    for i in 0..m {
        for k in 0..=i {
            let mut v = dot(row(i), row(k));
            for t in 0..k {
                v -= l[i * m + t] * l[k * m + t];
            }
            if i == k {
                if !(v > 0.0) {
                    return false;
                }
                l[i * m + i] = v.sqrt();
            } else {
                l[i * m + k] = v / l[k * m + k];
            }
        }
    }
    // L^-1 by forward substitution, column by column.
    for c in 0..m {
        for i in c..m {
            let mut v = if i == c { 1.0 } else { 0.0 };
            for t in c..i {
                v -= l[i * m + t] * inv[t * m + c];
            }
            inv[i * m + c] = v / l[i * m + i];
        }
    }
    // A thousand times the cut-off keeps the Gram matrix's conditioning harmless.
    let frobenius: f64 = inv.iter().map(|v| v * v).sum();
    if !(frobenius * (1e3 * cutoff).powi(2) < 1.0) {
        return false;
    }
    let mut basis = basis;
    for j in 0..m {
        // Basis row j = sum_i (L^-1)_ji a_i; its coefficient in x is (L^-1 r)_j.
        q.iter_mut().for_each(|v| *v = 0.0);
        let mut y = 0.0;
        for i in 0..=j {
            let w = inv[j * m + i];
            y += w * r[i];
            q.iter_mut().zip(row(i)).for_each(|(v, a)| *v += w * a);
        }
        dq.iter_mut().zip(q.iter()).for_each(|(d, v)| *d += y * v);
        if let Some(out) = basis.as_deref_mut() {
            out.extend_from_slice(q);
        }
    }
    true
}

/// Algorithm 3: the groups solved stage by stage. A stage that fails ends the solve (the seed's
/// "no solution"), returning the previous stage's answer, which meets the higher priorities.
pub(crate) fn staged(ctx: &Ctx<'_, '_>, q0: &[f64]) -> Attempt {
    let mut q = q0.to_vec();
    let (mut iterations, mut history, mut iterates) = (0, Vec::new(), Vec::new());
    for stage in 0..ctx.problem.groups {
        let sub = ctx.problem.restricted(stage);
        let sub_ctx = Ctx { problem: &sub, ..*ctx };
        let mut ws = Workspace::new(&sub);
        let a = descend(&sub_ctx, &q, &mut ws, &mut Basic);
        iterations += a.iterations;
        history.extend(a.history);
        iterates.extend(a.iterates);
        if a.status != Status::Converged {
            let q = if stage == 0 { a.q } else { q };
            return Attempt { q, status: a.status, iterations, history, iterates };
        }
        q = a.q;
    }
    Attempt { q, status: Status::Converged, iterations, history, iterates }
}

/// One group's part of the hierarchical step: `A = J_k N` (each row projected off the directions
/// used above), `r = L_k - J_k dq`, the minimum-norm `A x = r` (damped for objectives) added to
/// `dq`, and with `keep` its directions recorded for the groups below.
fn group_step(
    j: faer::MatRef<'_, f64>,
    e: &[f64],
    rows: &[usize],
    objective: bool,
    keep: bool,
    dq: &mut [f64],
    scratch: &mut Scratch,
) {
    let n = dq.len();
    let m = rows.len();
    let (a, r) = (&mut scratch.a, &mut scratch.r);
    a.clear();
    r.clear();
    let mut biggest = 0.0f64;
    for &row in rows {
        let start = a.len();
        a.extend((0..n).map(|c| j[(row, c)]));
        let jr = &a[start..];
        biggest = jr.iter().fold(biggest, |b, v| b.max(v.abs()));
        r.push(e[row] - jr.iter().zip(dq.iter()).map(|(x, y)| x * y).sum::<f64>());
        for v in scratch.used.chunks_exact(n) {
            let jr = &mut a[start..];
            let w: f64 = jr.iter().zip(v).map(|(x, y)| x * y).sum();
            jr.iter_mut().zip(v).for_each(|(x, y)| *x -= w * y);
        }
    }
    // Directions the higher groups have used up leave singular values at rounding level; the
    // cut-off is relative to this group's own Jacobian, not to the projected one.
    let cutoff = 1e-7 * biggest;
    let (a, r) = (std::mem::take(&mut scratch.a), std::mem::take(&mut scratch.r));
    let mut used = std::mem::take(&mut scratch.used);
    let solved = !objective && full_rank(&a, m, &r, cutoff, dq, keep.then_some(&mut used), scratch);
    if !solved {
        let am = DMatrix::from_row_slice(m, n, &a);
        let rv = DVector::from_column_slice(&r);
        for (sigma, u, v) in right_singular(&am, cutoff) {
            // Objectives take a damped step (sigma / (sigma^2 + 1)), so that their weight sets how
            // fast they pull instead of the full null-space jump.
            let gain = if objective { sigma / (sigma * sigma + 1.0) } else { 1.0 / sigma };
            let c = u.dot(&rv) * gain;
            // v lies in the range of N (a combination of A's rows).
            dq.iter_mut().zip(v.iter()).for_each(|(d, v)| *d += v * c);
            if keep {
                used.extend(v.iter());
            }
        }
    }
    (scratch.a, scratch.r, scratch.used) = (a, r, used);
}

/// Buffers a step reuses from one iteration to the next (no allocation once they have grown).
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    groups: Vec<Vec<usize>>,
    used: Vec<f64>,
    a: Vec<f64>,
    r: Vec<f64>,
    l: Vec<f64>,
    inv: Vec<f64>,
    q: Vec<f64>,
}

/// The strict hierarchy (null-space projection), one step per iteration.
#[derive(Debug, Default)]
pub(crate) struct Hierarchical {
    scratch: Scratch,
}

impl StepRule for Hierarchical {
    fn lexicographic(&self) -> bool {
        true
    }

    fn propose(&mut self, ctx: &Ctx<'_, '_>, _: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool {
        let n = dq.len();
        if n == 0 {
            return false; // nothing can move
        }
        let (j, e) = (ws.current.jacobian.as_ref(), &ws.current.e);
        dq.iter_mut().for_each(|v| *v = 0.0);
        // The null space of the groups done so far is N = I - V^T V, the rows of V the
        // orthonormal directions they used: projecting costs rows x dof per direction, not dof^2.
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.used.clear();
        // Rows that take part: inactive inequality rows (all zero) do not.
        let live = |row: usize| e[row] != 0.0 || (0..n).any(|c| j[(row, c)] != 0.0);
        scratch.groups.resize_with(ctx.problem.groups, Vec::new);
        scratch.groups.iter_mut().for_each(Vec::clear);
        for (first, count, group) in ctx.problem.row_groups() {
            scratch.groups[group].extend((first..first + count).filter(|&r| live(r)));
        }
        let last = scratch.groups.iter().rposition(|rows| !rows.is_empty());
        for group in 0..scratch.groups.len() {
            let rows = std::mem::take(&mut scratch.groups[group]);
            if !rows.is_empty() {
                let objective = ctx.problem.group_is_objective(group);
                group_step(j, e, &rows, objective, Some(group) != last, dq, &mut scratch);
            }
            scratch.groups[group] = rows;
        }
        self.scratch = scratch;
        dq.iter().any(|v| *v != 0.0)
    }
}
