//! Dense linear algebra of the solvers, on faer: the rank-revealing least-squares step
//! `V = J^+ L` (seed Eq. 4.7, by SVD) and the damped normal equations of Levenberg-Marquardt.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Mat, MatRef, Par};

/// Relative cut-off below which singular values count as zero in the pseudo-inverse.
pub(crate) const RCOND: f64 = 1e-10;

/// The minimum-norm least-squares solution `x = A^+ b` (seed Eq. 4.7 read as a pseudo-inverse,
/// which also covers rank-deficient and under-determined Jacobians), with singular values
/// below `RCOND * sigma_max` treated as zero. `damping > 0` gives the damped pseudo-inverse
/// `sigma / (sigma^2 + damping^2)` instead. Writes `x` (length `A.ncols()`).
pub(crate) fn pinv_solve(a: MatRef<'_, f64>, b: &[f64], damping: f64, x: &mut [f64]) {
    x.iter_mut().for_each(|v| *v = 0.0);
    if a.nrows() == 0 || a.ncols() == 0 {
        return;
    }
    let Ok(svd) = a.thin_svd() else { return };
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let smax = (0..s.nrows()).map(|i| s[i]).fold(0.0f64, f64::max);
    if smax == 0.0 {
        return;
    }
    for k in 0..s.nrows() {
        let sk = s[k];
        let inv = if damping > 0.0 {
            sk / (sk * sk + damping * damping)
        } else if sk > RCOND * smax {
            1.0 / sk
        } else {
            continue;
        };
        let mut ub = 0.0;
        for (r, &bv) in b.iter().enumerate() {
            ub += u[(r, k)] * bv;
        }
        let c = ub * inv;
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += v[(i, k)] * c;
        }
    }
}

/// The columns `cols` of `a` as a new matrix.
pub(crate) fn columns(a: MatRef<'_, f64>, cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(a.nrows(), cols.len(), |r, c| a[(r, cols[c])])
}

/// Above this many joints, a Jacobian with fewer rows than joints is solved in its row space.
/// Up to it the dof x dof normal equations are kept: they are as cheap there, and keep the
/// answers of the usual robots bit for bit.
const ROW_SPACE_MIN_DOF: usize = 64;

/// Solver of `(J^T J + D) x = J^T e` with `D = lambda (diag(J^T J) + mu I)`, reusing its
/// buffers (no allocation per call once they have their size); `mu` is 1e-3 of the mean
/// diagonal (plus 1e-12), which keeps `D` positive when columns are zero.
///
/// With fewer rows `m` than joints `n` (and more than [`ROW_SPACE_MIN_DOF`] joints) the step
/// is taken in the row space, by the Woodbury identity
/// `x = D^-1 J^T (I + J D^-1 J^T)^-1 e`: an `m x m` system, memory and time linear in `n`
/// (`O(m^2 n)`). Otherwise the `n x n` normal equations are factored (`min(m, n)^2` memory
/// either way, never more than the Jacobian's `m n`).
pub(crate) struct DampedSolver {
    /// The factored system: `n x n` normal matrix or `m x m` row-space matrix.
    system: Mat<f64>,
    rhs: Mat<f64>,
    /// `diag(J^T J)`, then `1 / D` in the row-space form.
    diag: Vec<f64>,
    buffer: MemBuffer,
}

impl std::fmt::Debug for DampedSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DampedSolver").field("size", &self.system.nrows()).finish()
    }
}

impl DampedSolver {
    /// A solver whose buffers are sized at the first [`DampedSolver::solve`].
    pub(crate) fn new() -> Self {
        let (system, rhs, buffer) = Self::buffers(0);
        DampedSolver { system, rhs, diag: Vec::new(), buffer }
    }

    /// The system, right-hand side and factorisation scratch of a `k x k` system.
    fn buffers(k: usize) -> (Mat<f64>, Mat<f64>, MemBuffer) {
        let req = llt::factor::cholesky_in_place_scratch::<f64>(k, Par::Seq, Default::default());
        (Mat::zeros(k, k), Mat::zeros(k, 1), MemBuffer::new(req))
    }

    /// Sizes the buffers for a `k x k` system.
    fn reserve(&mut self, k: usize) {
        if self.system.nrows() != k {
            (self.system, self.rhs, self.buffer) = Self::buffers(k);
        }
    }

    /// Cholesky-solves `system x = rhs` in place (into `rhs`); false if the factorisation failed.
    fn factor_and_solve(&mut self) -> bool {
        let stack = MemStack::new(&mut self.buffer);
        if llt::factor::cholesky_in_place(self.system.as_mut(), Default::default(), Par::Seq, stack, Default::default())
            .is_err()
        {
            return false;
        }
        llt::solve::solve_in_place(self.system.as_ref(), self.rhs.as_mut(), Par::Seq, MemStack::new(&mut []));
        true
    }

    /// Writes the damped step into `x`; returns false if the factorisation failed.
    pub(crate) fn solve(&mut self, j: MatRef<'_, f64>, e: &[f64], lambda: f64, x: &mut [f64]) -> bool {
        let (rows, n) = j.shape();
        let solved = if rows < n && n > ROW_SPACE_MIN_DOF {
            self.solve_row_space(j, e, lambda, x)
        } else {
            self.solve_normal(j, e, lambda, x)
        };
        solved && x.iter().all(|v| v.is_finite())
    }

    /// The `n x n` normal equations.
    fn solve_normal(&mut self, j: MatRef<'_, f64>, e: &[f64], lambda: f64, x: &mut [f64]) -> bool {
        let (rows, n) = j.shape();
        self.reserve(n);
        for c in 0..n {
            for r in c..n {
                let mut s = 0.0;
                for k in 0..rows {
                    s += j[(k, r)] * j[(k, c)];
                }
                self.system[(r, c)] = s;
                self.system[(c, r)] = s;
            }
            let mut g = 0.0;
            for (k, &ek) in e.iter().enumerate() {
                g += j[(k, c)] * ek;
            }
            self.rhs[(c, 0)] = g;
        }
        // Marquardt scaling plus a small isotropic floor.
        let trace = (0..n).map(|i| self.system[(i, i)]).sum::<f64>() / n.max(1) as f64;
        for i in 0..n {
            let d = self.system[(i, i)];
            self.system[(i, i)] = d + lambda * (d + 1e-3 * trace + 1e-12);
        }
        if !self.factor_and_solve() {
            return false;
        }
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = self.rhs[(i, 0)];
        }
        true
    }

    /// The row-space form `x = D^-1 J^T (I + J D^-1 J^T)^-1 e` (Woodbury).
    #[allow(clippy::needless_range_loop)] // symmetric fill by (row, column) indices
    fn solve_row_space(&mut self, j: MatRef<'_, f64>, e: &[f64], lambda: f64, x: &mut [f64]) -> bool {
        let (rows, n) = j.shape();
        self.reserve(rows);
        self.diag.clear();
        self.diag.extend((0..n).map(|c| (0..rows).map(|k| j[(k, c)] * j[(k, c)]).sum::<f64>()));
        let trace = self.diag.iter().sum::<f64>() / n.max(1) as f64;
        for d in &mut self.diag {
            *d = 1.0 / (lambda * (*d + 1e-3 * trace + 1e-12));
        }
        // I + J D^-1 J^T, lower triangle accumulated column by column of J, then mirrored.
        for c in 0..rows {
            for r in c..rows {
                self.system[(r, c)] = if r == c { 1.0 } else { 0.0 };
            }
        }
        for (c, &w) in self.diag.iter().enumerate() {
            for r in 0..rows {
                let a = j[(r, c)] * w;
                if a != 0.0 {
                    for s in 0..=r {
                        self.system[(r, s)] += a * j[(s, c)];
                    }
                }
            }
        }
        for c in 0..rows {
            for r in c + 1..rows {
                self.system[(c, r)] = self.system[(r, c)];
            }
            self.rhs[(c, 0)] = e[c];
        }
        if !self.factor_and_solve() {
            return false;
        }
        for (c, xi) in x.iter_mut().enumerate() {
            *xi = self.diag[c] * (0..rows).map(|r| j[(r, c)] * self.rhs[(r, 0)]).sum::<f64>();
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The row-space (Woodbury) step equals the normal-equations step.
    #[test]
    fn the_row_space_step_is_the_normal_equations_step() {
        let (rows, n) = (7, 3 * ROW_SPACE_MIN_DOF);
        let mut seed = 1u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        // Some zero columns, as for the joints left out at their limits.
        let j = Mat::from_fn(rows, n, |_, c| if c % 11 == 3 { 0.0 } else { next() });
        let e: Vec<f64> = (0..rows).map(|_| next()).collect();
        for lambda in [1e-3, 1.0, 1e6] {
            let (mut dense, mut woodbury) = (vec![0.0; n], vec![0.0; n]);
            assert!(DampedSolver::new().solve_normal(j.as_ref(), &e, lambda, &mut dense));
            assert!(DampedSolver::new().solve(j.as_ref(), &e, lambda, &mut woodbury));
            let scale = dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in dense.iter().zip(&woodbury) {
                assert!((a - b).abs() <= 1e-8 * scale, "lambda {lambda}: {a} vs {b}");
            }
            assert!(woodbury.iter().enumerate().all(|(c, v)| c % 11 != 3 || *v == 0.0));
        }
    }
}
