//! Time-optimal parameterisation of a path `q(s)`, `s in [0, 1]`, from rest to rest, by
//! reachability analysis (TOPP-RA, Pham & Pham 2018), and the smooth time law built from it.
//!
//! # Reachability analysis
//! Along the path, with `x = s_d^2` and `u = s_dd`, the joint velocity `q' s_d`, the joint
//! acceleration `q' u + q'' x` and the ZMP of the cart-table model (`c - h / g c_dd` with
//! `c_dd = c' u + c'' x`) are linear in `(u, x)`: each limit is a half-plane `a u + b x <= c`
//! at every grid point `s_i`. With `u` constant between grid points, `x_{i+1} = x_i + 2 Delta_i
//! u_i`. A backward pass computes the controllable sets `K_i = [lo_i, hi_i]` of `x_i` (those
//! from which the end can be reached at rest, `K_N = {0}`), each by two 2-D linear programs
//! (Seidel's incremental algorithm, [`lp2`]); a forward pass from `x_0 = 0` then takes the
//! largest `u_i` that keeps `x_{i+1}` in `K_{i+1}`: the time-optimal motion on the grid.
//!
//! # Smooth law
//! The optimal law has piecewise-constant `s_dd`: its accelerations jump. [`TimeLaw`] averages
//! it over a sliding window of `tau` seconds, `s_f(t) = (1 / tau) int_{t - tau}^t s`, so that
//! `s_f' = (s(t) - s(t - tau)) / tau` and `s_f'' = (s_d(t) - s_d(t - tau)) / tau`: positions,
//! velocities and accelerations are continuous (the jerk is bounded), the motion still starts
//! and ends at rest, and it lasts `tau` longer. The law can then be stretched uniformly in time
//! (velocities divide by the factor, accelerations by its square).

/// A limit `a u + b x <= c` at one grid point (`u = s_dd`, `x = s_d^2`).
pub type Row = [f64; 3];

/// Largest `x = s_d^2` the linear programs consider (a path that nothing limits moves at
/// `s_d = 1e4` per second).
const X_MAX: f64 = 1e8;
/// Largest `|u| = |s_dd|` the linear programs consider.
const U_MAX: f64 = 1e12;

/// Maximises `c . z` over `z = (u, x)` in the box `[-U_MAX, U_MAX] x [0, X_MAX]` and the
/// half-planes `rows` (`a u + b x <= c`), by Seidel's incremental algorithm (the optimum moves
/// onto a violated constraint's line, where a 1-D program over the earlier ones decides it).
/// `None` when the set is empty.
pub fn lp2(objective: [f64; 2], rows: &[Row]) -> Option<[f64; 2]> {
    let boxed: [Row; 4] = [[1.0, 0.0, U_MAX], [-1.0, 0.0, U_MAX], [0.0, 1.0, X_MAX], [0.0, -1.0, 0.0]];
    // Each row scaled to a unit normal, so that one tolerance fits all.
    let unit = |r: &Row| -> Option<Row> {
        let n = r[0].hypot(r[1]);
        if n > 0.0 { Some([r[0] / n, r[1] / n, r[2] / n]) } else { None }
    };
    let mut all: Vec<Row> = boxed.to_vec();
    for r in rows {
        match unit(r) {
            Some(r) => all.push(r),
            // 0 <= c: always or never.
            None if r[2] >= -1e-12 * r[2].abs().max(1.0) => {}
            None => return None,
        }
    }
    let pick = |c: f64, lo: f64, hi: f64| {
        if c > 0.0 {
            hi
        } else if c < 0.0 {
            lo
        } else {
            0.0f64.clamp(lo, hi)
        }
    };
    let mut z = [pick(objective[0], -U_MAX, U_MAX), pick(objective[1], 0.0, X_MAX)];
    let tol = |r: &Row| 1e-9 * (1.0 + r[2].abs());
    for k in 4..all.len() {
        let r = all[k];
        if r[0] * z[0] + r[1] * z[1] <= r[2] + tol(&r) {
            continue;
        }
        // On the line r . z = c: z = p + t d.
        let p = [r[0] * r[2], r[1] * r[2]];
        let d = [-r[1], r[0]];
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for e in &all[..k] {
            let ad = e[0] * d[0] + e[1] * d[1];
            let rest = e[2] - (e[0] * p[0] + e[1] * p[1]);
            if ad.abs() < 1e-14 {
                if rest < -tol(e) {
                    return None;
                }
            } else if ad > 0.0 {
                hi = hi.min(rest / ad);
            } else {
                lo = lo.max(rest / ad);
            }
        }
        if lo > hi + 1e-9 * (1.0 + lo.abs().max(hi.abs())) {
            return None;
        }
        let hi = hi.max(lo);
        let t = pick(objective[0] * d[0] + objective[1] * d[1], lo, hi);
        z = [p[0] + t * d[0], p[1] + t * d[1]];
    }
    Some(z)
}

/// The time-optimal `x_i = s_d^2` at the grid points `grid` (increasing, from 0 to 1) under the
/// limits `rows[i]` at each, from rest to rest (see the module docs); `None` when no motion
/// along the path keeps the limits (not even at rest somewhere).
pub fn reachability(grid: &[f64], rows: &[Vec<Row>]) -> Option<Vec<f64>> {
    let n = grid.len() - 1;
    let mut sets = vec![(0.0, 0.0); n + 1];
    for i in (0..n).rev() {
        let delta = grid[i + 1] - grid[i];
        let (lo, hi) = sets[i + 1];
        let mut here = rows[i].clone();
        // lo <= x + 2 delta u <= hi.
        here.push([2.0 * delta, 1.0, hi]);
        here.push([-2.0 * delta, -1.0, -lo]);
        let top = lp2([0.0, 1.0], &here)?;
        let bottom = lp2([0.0, -1.0], &here)?;
        sets[i] = (bottom[1].max(0.0), top[1].max(0.0));
    }
    let mut x = vec![0.0; n + 1];
    for i in 0..n {
        let delta = grid[i + 1] - grid[i];
        let (lo, hi) = sets[i + 1];
        // The largest u with (u, x_i) within the limits and x_{i+1} in K_{i+1}.
        let (mut u_lo, mut u_hi) = ((lo - x[i]) / (2.0 * delta), (hi - x[i]) / (2.0 * delta));
        for r in &rows[i] {
            let rest = r[2] - r[1] * x[i];
            if r[0] > 0.0 {
                u_hi = u_hi.min(rest / r[0]);
            } else if r[0] < 0.0 {
                u_lo = u_lo.max(rest / r[0]);
            }
        }
        let u = u_hi.max(u_lo);
        x[i + 1] = (x[i] + 2.0 * delta * u).clamp(lo, hi).max(0.0);
    }
    x[n] = 0.0;
    Some(x)
}

/// A smooth rest-to-rest time law `s(t)` from a time-optimal profile (see the module docs).
#[derive(Debug, Clone)]
pub struct TimeLaw {
    /// Grid points in `s`.
    s: Vec<f64>,
    /// `s_d` at each grid point of the raw (optimal) law.
    v: Vec<f64>,
    /// Time of each grid point of the raw law.
    t: Vec<f64>,
    /// `int_0^{t_i} s dt` of the raw law.
    area: Vec<f64>,
    /// Averaging window \[s\] (0: the raw law).
    tau: f64,
    /// Uniform stretch of time (>= 0, 1: none).
    stretch: f64,
}

impl TimeLaw {
    /// The law of the profile `x` (`s_d^2`) on `grid` with an averaging window `tau` \[s\].
    /// `None` when the profile's time does not fit in f64.
    pub fn new(grid: &[f64], x: &[f64], tau: f64) -> Option<Self> {
        let v: Vec<f64> = x.iter().map(|x| x.max(0.0).sqrt()).collect();
        let mut t = vec![0.0; grid.len()];
        let mut area = vec![0.0; grid.len()];
        for i in 0..grid.len() - 1 {
            let delta = grid[i + 1] - grid[i];
            let dt = if delta > 0.0 { 2.0 * delta / (v[i] + v[i + 1]) } else { 0.0 };
            if !dt.is_finite() {
                return None;
            }
            t[i + 1] = t[i] + dt;
            // s(t) = s_i + v_i r + a r^2 / 2 on the interval; its integral over dt.
            let a = if dt > 0.0 { (v[i + 1] - v[i]) / dt } else { 0.0 };
            area[i + 1] = area[i] + grid[i] * dt + v[i] * dt * dt / 2.0 + a * dt * dt * dt / 6.0;
        }
        t.last().filter(|d| d.is_finite())?;
        Some(TimeLaw { s: grid.to_vec(), v, t, area, tau, stretch: 1.0 })
    }

    /// Duration \[s\].
    pub fn duration(&self) -> f64 {
        (self.t[self.t.len() - 1] + self.tau) * self.stretch
    }

    /// The averaging window \[s\] as the law now runs (stretched).
    pub fn window(&self) -> f64 {
        self.tau * self.stretch
    }

    /// Stretches time by `factor` (> 0).
    pub fn stretch(&mut self, factor: f64) {
        self.stretch *= factor;
    }

    /// The raw law at `t`: `(s, s_d, integral of s from 0)`, at rest before 0 and after its end.
    fn raw(&self, t: f64) -> (f64, f64, f64) {
        let end = self.t[self.t.len() - 1];
        if t <= 0.0 {
            return (self.s[0], 0.0, 0.0);
        }
        if t >= end {
            let last = self.s.len() - 1;
            return (self.s[last], 0.0, self.area[last] + self.s[last] * (t - end));
        }
        let i = self.t.partition_point(|&ti| ti <= t).saturating_sub(1).min(self.t.len() - 2);
        let dt = self.t[i + 1] - self.t[i];
        let a = if dt > 0.0 { (self.v[i + 1] - self.v[i]) / dt } else { 0.0 };
        let r = t - self.t[i];
        let s = self.s[i] + self.v[i] * r + a * r * r / 2.0;
        let area = self.area[i] + self.s[i] * r + self.v[i] * r * r / 2.0 + a * r * r * r / 6.0;
        (s.min(self.s[i + 1]), self.v[i] + a * r, area)
    }

    /// `(s, s_d, s_dd)` at time `t` of the law (clamped into it).
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let t = t.clamp(0.0, self.duration()) / self.stretch;
        let k = self.stretch;
        if self.tau <= 0.0 {
            let end = self.t[self.t.len() - 1];
            let (s, sd, _) = self.raw(t);
            // s_dd of the raw law on the interval holding t.
            let i = self.t.partition_point(|&ti| ti <= t).saturating_sub(1).min(self.t.len() - 2);
            let dt = self.t[i + 1] - self.t[i];
            let a = if dt > 0.0 && t < end { (self.v[i + 1] - self.v[i]) / dt } else { 0.0 };
            return (s, sd / k, a / (k * k));
        }
        let (s1, v1, a1) = self.raw(t);
        let (s0, v0, a0) = self.raw(t - self.tau);
        let s = ((a1 - a0) / self.tau).clamp(self.s[0], self.s[self.s.len() - 1]);
        (s, (s1 - s0) / self.tau / k, (v1 - v0) / self.tau / (k * k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lp2_finds_the_vertex_and_reports_empty_sets() {
        // max x s.t. u + x <= 2, -u + x <= 1 -> (0.5, 1.5).
        let z = lp2([0.0, 1.0], &[[1.0, 1.0, 2.0], [-1.0, 1.0, 1.0]]).unwrap();
        assert!((z[0] - 0.5).abs() < 1e-9 && (z[1] - 1.5).abs() < 1e-9, "{z:?}");
        let z = lp2([0.0, -1.0], &[[0.0, -1.0, -0.5], [1.0, 1.0, 2.0]]).unwrap();
        assert!((z[1] - 0.5).abs() < 1e-9, "{z:?}");
        assert!(lp2([0.0, 1.0], &[[0.0, 1.0, -1.0]]).is_none()); // x <= -1 with x >= 0
        assert!(lp2([1.0, 0.0], &[[1.0, 0.0, -1.0], [-1.0, 0.0, -1.0]]).is_none());
    }

    /// A double integrator: `q = s` under `|s_d| <= 1`, `|s_dd| <= 2` on `[0, 1]`: bang-coast-bang
    /// with the analytic time 1 / 1 + 1 / 2 = 1.5 s.
    #[test]
    fn reachability_matches_the_analytic_bang_coast_bang_time() {
        let n = 2000;
        let grid: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        let rows: Vec<Vec<Row>> =
            grid.iter().map(|_| vec![[0.0, 1.0, 1.0], [1.0, 0.0, 2.0], [-1.0, 0.0, 2.0]]).collect();
        let x = reachability(&grid, &rows).unwrap();
        let law = TimeLaw::new(&grid, &x, 0.0).unwrap();
        assert!((law.duration() - 1.5).abs() < 2e-3, "{}", law.duration());
        let smooth = TimeLaw::new(&grid, &x, 0.02).unwrap();
        assert!((smooth.duration() - 1.52).abs() < 2e-3);
        // The averaged law keeps the limits, ends at rest and its acceleration is continuous.
        let mut last = smooth.eval(0.0);
        for k in 1..=3040 {
            let (s, sd, sdd) = smooth.eval(k as f64 * 0.0005);
            assert!(sd <= 1.0 + 1e-9 && sdd.abs() <= 2.0 + 1e-9 && s >= last.0);
            assert!((sdd - last.2).abs() <= 2.0 * 2.0 * 0.0005 / 0.02 + 1e-9, "jump at {k}");
            last = (s, sd, sdd);
        }
        let end = smooth.eval(smooth.duration());
        assert!((end.0 - 1.0).abs() < 1e-12 && end.1.abs() < 1e-12 && end.2.abs() < 1e-12);
    }
}
