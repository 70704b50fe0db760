//! A small dense tableau simplex for the equilibrium LPs of [`super::equilibrium`]: `min c.z`
//! subject to `A z = b`, `z >= 0`, with a handful of rows (eight) and a few dozen columns.
//!
//! Written by hand because it was measured to be worth it (docs/benchmarks.md, "Static
//! equilibrium region"): Bretl-Lall solves one LP per direction over the *same* feasible set,
//! so phase 1 runs once and every further direction is a few phase-2 pivots from the last
//! optimal basis (warm start). Measured on the benchmark's 10 contacts with 4-sided pyramids
//! (40 force columns): 3.1 us per warm LP and 21 us cold, against 147 us for minilp 0.2.2 and
//! 870 us for clarabel 0.11.1 (950 us with the exact second-order cones), each rebuilt per
//! direction as their APIs require.
//!
//! Pivoting: Dantzig's largest reduced cost, switching to Bland's smallest index (which cannot
//! cycle) after [`DANTZIG_PIVOTS`] pivots in one solve; an iteration cap ends a solve with an
//! error rather than a hang.

/// Pivots of one solve under Dantzig's rule before Bland's takes over.
const DANTZIG_PIVOTS: usize = 64;

/// Entries at most this large (relative to the row scale) are zero for pivoting.
const PIVOT_TOL: f64 = 1e-10;

/// Why a simplex solve did not give an optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LpFailure {
    /// No `z >= 0` satisfies `A z = b`.
    Infeasible,
    /// The objective decreases without bound.
    Unbounded,
    /// The iteration cap was reached (numerical trouble).
    Stalled,
}

/// A tableau in canonical form for its basis: `rows x (cols + 1)` (the last column is the
/// right-hand side), after phase 1 over the original columns only.
#[derive(Debug, Clone)]
pub(crate) struct Simplex {
    cols: usize,
    tab: Vec<f64>,
    basis: Vec<usize>,
}

impl Simplex {
    fn at(&self, r: usize, c: usize) -> f64 {
        self.tab[r * (self.cols + 1) + c]
    }

    fn rhs(&self, r: usize) -> f64 {
        self.at(r, self.cols)
    }

    /// Phase 1 for `A z = b` (`a` row-major, `rows x cols`): a feasible basis, the artificial
    /// columns removed and rows that are combinations of others dropped.
    pub(crate) fn feasible(a: &[f64], b: &[f64], cols: usize) -> Result<Simplex, LpFailure> {
        let rows = b.len();
        debug_assert_eq!(a.len(), rows * cols);
        // Columns: the originals, then one artificial per row; the rhs last.
        let width = cols + rows + 1;
        let mut tab = vec![0.0; rows * width];
        for r in 0..rows {
            let sign = if b[r] < 0.0 { -1.0 } else { 1.0 };
            for c in 0..cols {
                tab[r * width + c] = sign * a[r * cols + c];
            }
            tab[r * width + cols + r] = 1.0;
            tab[r * width + cols + rows] = sign * b[r];
        }
        let mut basis: Vec<usize> = (cols..cols + rows).collect();
        let mut cost = vec![0.0; cols + rows];
        cost[cols..].iter_mut().for_each(|c| *c = 1.0);
        let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        run(&mut tab, &mut basis, cols + rows, &cost)?;
        let residual: f64 = (0..rows).filter(|&r| basis[r] >= cols).map(|r| tab[r * width + cols + rows]).sum();
        if residual > 1e-9 * scale {
            return Err(LpFailure::Infeasible);
        }
        // Drive the artificials out of the basis; a row with no original column left is a
        // combination of the others.
        let mut keep = vec![true; rows];
        for r in 0..rows {
            if basis[r] < cols {
                continue;
            }
            let best = (0..cols).max_by(|&i, &j| tab[r * width + i].abs().total_cmp(&tab[r * width + j].abs()));
            match best.filter(|&c| tab[r * width + c].abs() > PIVOT_TOL) {
                Some(c) => pivot(&mut tab, &mut basis, width, r, c),
                None => keep[r] = false,
            }
        }
        let kept: Vec<usize> = (0..rows).filter(|&r| keep[r]).collect();
        let mut out = Vec::with_capacity(kept.len() * (cols + 1));
        for &r in &kept {
            out.extend_from_slice(&tab[r * width..r * width + cols]);
            out.push(tab[r * width + cols + rows]);
        }
        Ok(Simplex { cols, tab: out, basis: kept.iter().map(|&r| basis[r]).collect() })
    }

    /// Minimises `cost . z` from the current basis (phase 2, warm-started), leaving the
    /// optimal basis for the next call.
    pub(crate) fn minimise(&mut self, cost: &[f64]) -> Result<(), LpFailure> {
        run(&mut self.tab, &mut self.basis, self.cols, cost)
    }

    /// The value of variable `c` at the current basis.
    pub(crate) fn value(&self, c: usize) -> f64 {
        self.basis.iter().position(|&b| b == c).map_or(0.0, |r| self.rhs(r))
    }
}

/// Pivots the tableau (`width` columns including the rhs) on row `r`, column `c`.
fn pivot(tab: &mut [f64], basis: &mut [usize], width: usize, r: usize, c: usize) {
    let rows = basis.len();
    let p = tab[r * width + c];
    for k in 0..width {
        tab[r * width + k] /= p;
    }
    for i in (0..rows).filter(|&i| i != r) {
        let f = tab[i * width + c];
        if f != 0.0 {
            for k in 0..width {
                tab[i * width + k] -= f * tab[r * width + k];
            }
        }
    }
    basis[r] = c;
}

/// Primal simplex on a canonical tableau over its first `cols` columns (the rhs at column
/// `cols`) minimising `cost`.
fn run(tab: &mut [f64], basis: &mut [usize], cols: usize, cost: &[f64]) -> Result<(), LpFailure> {
    let rows = basis.len();
    let width = cols + 1;
    let cap = 50 * (rows + cols) + DANTZIG_PIVOTS;
    let mut reduced = vec![0.0; cols];
    for it in 0..cap {
        // Reduced costs c_j - c_B . T_j.
        reduced.copy_from_slice(&cost[..cols]);
        for (r, &b) in basis.iter().enumerate() {
            let cb = cost[b];
            if cb != 0.0 {
                for (j, d) in reduced.iter_mut().enumerate() {
                    *d -= cb * tab[r * width + j];
                }
            }
        }
        let scale = cost.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        let candidates = (0..cols).filter(|&j| reduced[j] < -1e-12 * scale);
        let entering = if it < DANTZIG_PIVOTS {
            candidates.min_by(|&i, &j| reduced[i].total_cmp(&reduced[j]))
        } else {
            candidates.min()
        };
        let Some(c) = entering else { return Ok(()) };
        // Ratio test; ties by the smallest basis index (Bland).
        let mut leave: Option<(usize, f64)> = None;
        for r in 0..rows {
            let a = tab[r * width + c];
            if a > PIVOT_TOL {
                let ratio = tab[r * width + cols].max(0.0) / a;
                let better = match leave {
                    None => true,
                    Some((l, best)) => ratio < best - 1e-14 || (ratio <= best + 1e-14 && basis[r] < basis[l]),
                };
                if better {
                    leave = Some((r, ratio));
                }
            }
        }
        let Some((r, _)) = leave else { return Err(LpFailure::Unbounded) };
        pivot(tab, basis, width, r, c);
    }
    Err(LpFailure::Stalled)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_lp_reaches_its_optimum_and_warm_starts() {
        // x + y + s = 4, x - y + t = 1 (x, y, s, t >= 0).
        let a = [1.0, 1.0, 1.0, 0.0, 1.0, -1.0, 0.0, 1.0];
        let mut lp = Simplex::feasible(&a, &[4.0, 1.0], 4).unwrap();
        lp.minimise(&[-1.0, 0.0, 0.0, 0.0]).unwrap(); // max x = 2.5 at y = 1.5
        assert!((lp.value(0) - 2.5).abs() < 1e-12 && (lp.value(1) - 1.5).abs() < 1e-12);
        lp.minimise(&[0.0, -1.0, 0.0, 0.0]).unwrap(); // max y = 4
        assert!((lp.value(1) - 4.0).abs() < 1e-12 && lp.value(0).abs() < 1e-12);
        assert_eq!(lp.minimise(&[0.0, 0.0, 0.0, -1.0]), Ok(()));
        assert!((lp.value(3) - 5.0).abs() < 1e-12, "t = 1 + y with y = 4");
    }

    #[test]
    fn infeasible_unbounded_and_redundant_rows() {
        // x + y = -1 has no non-negative solution.
        assert_eq!(Simplex::feasible(&[1.0, 1.0], &[-1.0], 2).err(), Some(LpFailure::Infeasible));
        // x - y = 0 twice: one row is dropped, and x grows without bound.
        let mut lp = Simplex::feasible(&[1.0, -1.0, 2.0, -2.0], &[0.0, 0.0], 2).unwrap();
        assert_eq!(lp.basis.len(), 1);
        assert_eq!(lp.minimise(&[-1.0, 0.0]), Err(LpFailure::Unbounded));
    }
}
