//! Dense linear algebra of the solvers, on faer: the rank-revealing least-squares step
//! `V = J^+ L` (seed Eq. 4.7, by SVD) and the damped normal equations of Levenberg-Marquardt.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Mat, MatMut, MatRef, Par};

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
    /// The factored system, column-major: `n x n` normal matrix or `m x m` row-space matrix.
    system: Vec<f64>,
    rhs: Vec<f64>,
    /// A copy of a Jacobian whose columns are not contiguous (see [`contiguous`]).
    jacobian: Vec<f64>,
    /// `diag(J^T J)`, then `1 / D` in the row-space form.
    diag: Vec<f64>,
    /// faer's factorisation scratch, for systems above [`SMALL_SYSTEM`].
    buffer: MemBuffer,
}

/// Systems up to this size are factored by [`cholesky_solve`], above it by faer. Profiled on
/// the Panda's damped solves (8 x 8): faer's blocked, SIMD-dispatched Cholesky took about
/// 1,400 instructions per solve, as much as forward kinematics and the Jacobian together, for
/// a factorisation of about 100 multiply-adds; the plain loops are many times cheaper at
/// these sizes, and faer's blocking pays only on large systems.
const SMALL_SYSTEM: usize = 16;

impl std::fmt::Debug for DampedSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DampedSolver").field("size", &self.rhs.len()).finish()
    }
}

impl DampedSolver {
    /// A solver whose buffers are sized at the first [`DampedSolver::solve`].
    pub(crate) fn new() -> Self {
        DampedSolver {
            system: Vec::new(),
            rhs: Vec::new(),
            jacobian: Vec::new(),
            diag: Vec::new(),
            buffer: MemBuffer::new(faer::dyn_stack::StackReq::EMPTY),
        }
    }

    /// Sizes the buffers for a `k x k` system.
    fn reserve(&mut self, k: usize) {
        if self.rhs.len() != k {
            self.system.resize(k * k, 0.0);
            self.rhs.resize(k, 0.0);
            if k > SMALL_SYSTEM {
                let req = llt::factor::cholesky_in_place_scratch::<f64>(k, Par::Seq, Default::default());
                self.buffer = MemBuffer::new(req);
            }
        }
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
        let n = j.ncols();
        self.reserve(n);
        let j = contiguous(j, &mut self.jacobian);
        let col = |c: usize| j.col(c).try_as_col_major().expect("contiguous columns").as_slice();
        for c in 0..n {
            for r in c..n {
                let s = dot(col(r), col(c));
                self.system[r + c * n] = s;
                self.system[c + r * n] = s;
            }
            self.rhs[c] = dot(col(c), e);
        }
        // Marquardt scaling plus a small isotropic floor.
        let trace = (0..n).map(|i| self.system[i * (n + 1)]).sum::<f64>() / n.max(1) as f64;
        for i in 0..n {
            let d = self.system[i * (n + 1)];
            self.system[i * (n + 1)] = d + lambda * (d + 1e-3 * trace + 1e-12);
        }
        if !factor_and_solve(&mut self.system, &mut self.rhs, &mut self.buffer) {
            return false;
        }
        x.copy_from_slice(&self.rhs);
        true
    }

    /// The row-space form `x = D^-1 J^T (I + J D^-1 J^T)^-1 e` (Woodbury).
    #[allow(clippy::needless_range_loop)] // symmetric fill by (row, column) indices
    fn solve_row_space(&mut self, j: MatRef<'_, f64>, e: &[f64], lambda: f64, x: &mut [f64]) -> bool {
        let (rows, n) = j.shape();
        self.reserve(rows);
        let j = contiguous(j, &mut self.jacobian);
        let col = |c: usize| j.col(c).try_as_col_major().expect("contiguous columns").as_slice();
        self.diag.clear();
        self.diag.extend((0..n).map(|c| col(c).iter().map(|v| v * v).sum::<f64>()));
        let trace = self.diag.iter().sum::<f64>() / n.max(1) as f64;
        for d in &mut self.diag {
            *d = 1.0 / (lambda * (*d + 1e-3 * trace + 1e-12));
        }
        // I + J D^-1 J^T, lower triangle accumulated column by column of J, then mirrored.
        for c in 0..rows {
            for r in c..rows {
                self.system[r + c * rows] = if r == c { 1.0 } else { 0.0 };
            }
        }
        for (c, &w) in self.diag.iter().enumerate() {
            let col = col(c);
            for (r, &jr) in col.iter().enumerate() {
                let a = jr * w;
                if a != 0.0 {
                    for (s, &js) in col[..=r].iter().enumerate() {
                        self.system[r + s * rows] += a * js;
                    }
                }
            }
        }
        for c in 0..rows {
            for r in c + 1..rows {
                self.system[c + r * rows] = self.system[r + c * rows];
            }
            self.rhs[c] = e[c];
        }
        if !factor_and_solve(&mut self.system, &mut self.rhs, &mut self.buffer) {
            return false;
        }
        for (c, (xi, d)) in x.iter_mut().zip(&self.diag).enumerate() {
            *xi = d * dot(col(c), &self.rhs);
        }
        true
    }
}

/// `j` itself when each column is contiguous (faer's own matrices), else a copy in `scratch`.
fn contiguous<'a>(j: MatRef<'a, f64>, scratch: &'a mut Vec<f64>) -> MatRef<'a, f64> {
    if j.row_stride() == 1 {
        return j;
    }
    let (rows, n) = j.shape();
    scratch.clear();
    scratch.extend((0..n).flat_map(|c| (0..rows).map(move |r| j[(r, c)])));
    MatRef::from_column_major_slice(scratch, rows, n)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Cholesky-solves the symmetric `system x = rhs` (`k x k`, both triangles filled) in place
/// into `rhs`: by [`cholesky_solve`] up to [`SMALL_SYSTEM`], by faer above. False if the
/// matrix is not positive definite.
fn factor_and_solve(system: &mut [f64], rhs: &mut [f64], buffer: &mut MemBuffer) -> bool {
    let k = rhs.len();
    if k <= SMALL_SYSTEM {
        return cholesky_solve(system, rhs);
    }
    let mut a = MatMut::from_column_major_slice_mut(system, k, k);
    if llt::factor::cholesky_in_place(
        a.as_mut(),
        Default::default(),
        Par::Seq,
        MemStack::new(buffer),
        Default::default(),
    )
    .is_err()
    {
        return false;
    }
    let b = MatMut::from_column_major_slice_mut(rhs, k, 1);
    llt::solve::solve_in_place(a.as_ref(), b, Par::Seq, MemStack::new(&mut []));
    true
}

/// Solves `A x = b` in place for a symmetric positive-definite `A` (`k x k`, row-major, which
/// for a symmetric matrix is also column-major): its lower triangle is overwritten, row by
/// row, by the Cholesky factor `L` (`A = L L^T`), and `b` becomes `x`. False when a pivot is
/// not positive (or NaN), as faer's `llt` refuses the matrix. Every inner loop is a dot
/// product of contiguous row prefixes.
fn cholesky_solve(a: &mut [f64], b: &mut [f64]) -> bool {
    let k = b.len();
    for r in 0..k {
        let (above, row) = a.split_at_mut(r * k);
        for c in 0..r {
            let v = row[c] - dot(&row[..c], &above[c * k..c * k + c]);
            row[c] = v / above[c * k + c];
        }
        let d = row[r] - dot(&row[..r], &row[..r]);
        if !(d > 0.0) {
            return false;
        }
        row[r] = d.sqrt();
    }
    // L y = b, then L^T x = y (column-oriented, so that it reads rows of L too).
    for r in 0..k {
        b[r] = (b[r] - dot(&a[r * k..r * k + r], &b[..r])) / a[r * k + r];
    }
    for r in (0..k).rev() {
        b[r] /= a[r * k + r];
        let (head, tail) = b.split_at_mut(r);
        let x = tail[0];
        for (bp, l) in head.iter_mut().zip(&a[r * k..r * k + r]) {
            *bp -= l * x;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both Cholesky paths (the small systems' loops and faer above them) solve the system,
    /// and refuse an indefinite or NaN matrix.
    #[test]
    fn both_cholesky_paths_solve_and_refuse_alike() {
        let mut seed = 3u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in [1, 2, 7, SMALL_SYSTEM, SMALL_SYSTEM + 1, 3 * SMALL_SYSTEM] {
            let req = llt::factor::cholesky_in_place_scratch::<f64>(k, Par::Seq, Default::default());
            let mut buffer = MemBuffer::new(req);
            let m = Mat::from_fn(k + 3, k, |_, _| next());
            let a = m.transpose() * &m + Mat::<f64>::identity(k, k) * 1e-3;
            let b: Vec<f64> = (0..k).map(|_| next()).collect();
            let mut flat: Vec<f64> = (0..k * k).map(|i| a[(i % k, i / k)]).collect();
            let mut x = b.clone();
            assert!(factor_and_solve(&mut flat, &mut x, &mut buffer), "k {k}");
            // The residual of the original system, against the scale of its terms.
            for r in 0..k {
                let ax: f64 = (0..k).map(|c| a[(r, c)] * x[c]).sum();
                let scale: f64 = (0..k).map(|c| (a[(r, c)] * x[c]).abs()).sum::<f64>() + b[r].abs();
                assert!((ax - b[r]).abs() <= 1e-12 * scale, "k {k}: row {r}: {ax} vs {}", b[r]);
            }
            let mut indefinite: Vec<f64> = (0..k * k).map(|i| if i % (k + 1) == 0 { -1.0 } else { 0.0 }).collect();
            assert!(!factor_and_solve(&mut indefinite, &mut b.clone(), &mut buffer));
            let mut nan = vec![f64::NAN; k * k];
            assert!(!factor_and_solve(&mut nan, &mut b.clone(), &mut buffer));
        }
    }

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
