//! Joint-space interpolation through via points, over a path parameter `s` in `[0, 1]` with
//! via point `i` of `n + 1` at `s = i / n` ([`JointPath::breaks`]; the smooth spline's knots
//! are at the via points' cumulative joint-space distance instead, chord-length knots, which
//! keep it from bending sharply where the via points' spacing changes).
//!
//! - [`Interpolation::Linear`]: each joint moves linearly between consecutive via points
//!   (seed Eq. 7.3: what a low-level controller does between commanded points).
//! - [`Interpolation::CubicSpline`]: a cubic spline through every via point (seed Eq. 7.14),
//!   the shape-preserving (monotone) one of Fritsch and Carlson: continuous velocity, and
//!   between two via points each joint stays between its two values (no overshoot). The seed's
//!   natural spline overshoots, and so leaves the joint limits near a via point at a limit.
//! - [`Interpolation::Smooth`]: the natural cubic spline through every via point (seed
//!   Eq. 7.14 itself): continuous velocity and acceleration, the path a timed trajectory
//!   through the via points needs. It may overshoot between via points: its box is that of its
//!   Bezier control points (which hold the curve), and a plan checks that box against the joint
//!   limits.
//! - [`Interpolation::Bezier2`] / [`Interpolation::Bezier3`]: Bezier splines with the via points
//!   as control points (seed Eq. 7.15): the quadratic one (the seed's choice) joins the
//!   midpoints of consecutive via points with parabolic arcs that the inner via points
//!   attract; the cubic one is the uniform cubic B-spline of the same control points, clamped
//!   at both ends. Both start at the first via point and end at the last, but only approach the
//!   inner ones (they round the corners).
//!
//! Every path but the smooth one stays in the box of its via points (per joint, between their
//! smallest and largest value): the linear and Bezier curves by the convex hull property, the
//! monotone spline by its monotonicity. Samples are clamped into that box, so rounding cannot step outside either: a
//! path through via points within the joint limits is within them everywhere.

use crate::error::{Error, Result};

/// How to interpolate between via points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Piecewise linear in joint space.
    Linear,
    /// Shape-preserving (monotone, Fritsch-Carlson) cubic spline through the via points.
    CubicSpline,
    /// Quadratic Bezier spline with the via points as control points.
    Bezier2,
    /// Clamped uniform cubic B-spline (cubic Bezier segments) with the via points as control points.
    Bezier3,
    /// Natural cubic spline through the via points: continuous accelerations (may overshoot).
    Smooth,
}

impl Interpolation {
    /// The name the interpolation is selected by (`linear`, `spline`, `bezier`, `bezier3`,
    /// `smooth`).
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::CubicSpline => "spline",
            Interpolation::Bezier2 => "bezier",
            Interpolation::Bezier3 => "bezier3",
            Interpolation::Smooth => "smooth",
        }
    }
}

impl std::str::FromStr for Interpolation {
    type Err = Error;

    /// Parses a [`Interpolation::name`]; `cartesian` is the linear plan too (the straight line of
    /// seed Eq. 7.13 is tracked by IK at the via points).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "linear" | "cartesian" => Ok(Interpolation::Linear),
            "spline" => Ok(Interpolation::CubicSpline),
            "bezier" => Ok(Interpolation::Bezier2),
            "bezier3" => Ok(Interpolation::Bezier3),
            "smooth" => Ok(Interpolation::Smooth),
            other => Err(Error::bad_argument(
                "interpolation",
                format!("must be 'smooth', 'linear', 'spline', 'bezier', 'bezier3' or 'cartesian', got '{other}'"),
            )),
        }
    }
}

/// A joint-space path through via points.
#[derive(Debug, Clone)]
pub struct JointPath {
    kind: Interpolation,
    points: Vec<Vec<f64>>,
    /// Spline slopes `dq/dt` at the via points (per joint, `t` the local parameter of a
    /// segment), for `CubicSpline` and `Smooth`.
    slopes: Vec<Vec<f64>>,
    /// Per joint: the smallest and the largest value over the via points (for `Smooth`, over
    /// its Bezier control points).
    range: Vec<(f64, f64)>,
    /// The parameter `s` of each via point: `i / n`, or for `Smooth` the via points' cumulative
    /// joint-space distance over the whole (chord-length knots, where it is positive).
    breaks: Vec<f64>,
}

impl JointPath {
    /// The path of `kind` through `points` (at least one; all of one length, finite).
    pub fn new(kind: Interpolation, points: Vec<Vec<f64>>) -> Result<Self> {
        Self::validate(&points)?;
        let n = points.len() - 1;
        let breaks = if kind == Interpolation::Smooth {
            chord_breaks(&points, 1.0)
        } else {
            (0..=n).map(|i| i as f64 / n.max(1) as f64).collect()
        };
        Ok(Self::build(kind, points, breaks))
    }

    /// The natural cubic spline ([`Interpolation::Smooth`]) through `points` with the via
    /// points at the parameters `breaks` (one per point, from 0 to 1, increasing), for knots
    /// other than the chord-length ones (see [`chord_breaks`]).
    pub fn smooth(points: Vec<Vec<f64>>, breaks: Vec<f64>) -> Result<Self> {
        Self::validate(&points)?;
        let n = points.len() - 1;
        let increasing = breaks.windows(2).all(|w| w[1] > w[0]);
        if breaks.len() != n + 1 || breaks[0] != 0.0 || (n > 0 && breaks[n] != 1.0) || !increasing {
            return Err(Error::bad_argument(
                "breaks",
                format!("must hold {} increasing values from 0 to 1, got {breaks:?}", n + 1),
            ));
        }
        Ok(Self::build(Interpolation::Smooth, points, breaks))
    }

    /// Checks via points: at least one, all of one length, finite.
    fn validate(points: &[Vec<f64>]) -> Result<()> {
        let Some(first) = points.first() else {
            return Err(Error::bad_argument("via points", "must hold at least one: a path needs one"));
        };
        let dof = first.len();
        for (i, p) in points.iter().enumerate() {
            if p.len() != dof {
                return Err(Error::DimensionMismatch {
                    what: format!("via point {i}"),
                    expected: format!("{dof} values"),
                    found: format!("{}", p.len()),
                });
            }
            if let Some(v) = p.iter().find(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: format!("via point {i}"), value: *v });
            }
        }
        Ok(())
    }

    /// The path of `kind` through the checked `points` at `breaks`.
    fn build(kind: Interpolation, points: Vec<Vec<f64>>, breaks: Vec<f64>) -> Self {
        let dof = points[0].len();
        let slopes = match kind {
            Interpolation::CubicSpline => monotone_slopes(&points),
            Interpolation::Smooth => natural_slopes(&points, &breaks),
            _ => Vec::new(),
        };
        let range = (0..dof)
            .map(|j| points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[j]), hi.max(p[j]))))
            .collect();
        let mut path = JointPath { kind, points, slopes, range, breaks };
        if kind == Interpolation::Smooth {
            for i in 0..path.points.len() - 1 {
                for j in 0..dof {
                    for c in path.hermite_controls(i, j) {
                        let r = &mut path.range[j];
                        *r = (r.0.min(c), r.1.max(c));
                    }
                }
            }
        }
        path
    }

    /// The via points (via point `i` at `s = breaks()[i]`).
    pub fn points(&self) -> &[Vec<f64>] {
        &self.points
    }

    /// The interpolation.
    pub fn kind(&self) -> Interpolation {
        self.kind
    }

    /// The configuration at `s` (clamped into `[0, 1]`) into `out`.
    pub fn sample_into(&self, s: f64, out: &mut [f64]) {
        let n = self.points.len() - 1;
        let s = s.clamp(0.0, 1.0);
        if n == 0 {
            out.copy_from_slice(&self.points[0]);
            return;
        }
        match self.kind {
            Interpolation::Linear => {
                let (i, t) = segment(s, n);
                for (j, o) in out.iter_mut().enumerate() {
                    *o = self.points[i][j] + t * (self.points[i + 1][j] - self.points[i][j]);
                }
            }
            Interpolation::CubicSpline | Interpolation::Smooth => {
                let (i, t) = self.locate(s);
                for (j, o) in out.iter_mut().enumerate() {
                    let [c0, c1, c2, c3] = self.hermite_controls(i, j);
                    let u = 1.0 - t;
                    *o = u * u * u * c0 + 3.0 * u * u * t * c1 + 3.0 * u * t * t * c2 + t * t * t * c3;
                }
            }
            Interpolation::Bezier2 => self.bezier2(s, out),
            Interpolation::Bezier3 => self.bspline3(s, out),
        }
        for (o, (lo, hi)) in out.iter_mut().zip(&self.range) {
            *o = o.clamp(*lo, *hi);
        }
    }

    /// The cubic Bezier control values of spline segment `i` for joint `j`.
    fn hermite_controls(&self, i: usize, j: usize) -> [f64; 4] {
        let (y0, y1) = (self.points[i][j], self.points[i + 1][j]);
        // Monotone slopes are per segment parameter; natural ones per s, scaled to the piece.
        let h = if self.kind == Interpolation::Smooth { self.breaks[i + 1] - self.breaks[i] } else { 1.0 };
        [y0, y0 + h * self.slopes[i][j] / 3.0, y1 - h * self.slopes[i + 1][j] / 3.0, y1]
    }

    /// The parameter `s` of each via point.
    pub fn breaks(&self) -> &[f64] {
        &self.breaks
    }

    /// The piece holding `s` (clamped into `[0, 1]`) and the local parameter on it.
    pub fn locate(&self, s: f64) -> (usize, f64) {
        let n = self.points.len() - 1;
        if self.kind != Interpolation::Smooth || n == 0 {
            return segment(s.clamp(0.0, 1.0), n.max(1));
        }
        let i = self.breaks.partition_point(|&b| b <= s).saturating_sub(1).min(n - 1);
        let (a, b) = (self.breaks[i], self.breaks[i + 1]);
        (i, ((s - a) / (b - a)).clamp(0.0, 1.0))
    }

    /// Per joint, a bound on `|dq/ds|` over the whole path: the largest derivative control
    /// value of its Bezier (or B-spline) pieces, which bounds the derivative by the convex hull
    /// property. Exact for linear paths; it certifies sampled checks of curved ones
    /// ([`super::certify`]).
    #[allow(clippy::needless_range_loop)] // joint j of every via point: clearer indexed
    pub fn speed_bound(&self) -> Vec<f64> {
        let p = &self.points;
        let n = p.len();
        let dof = p[0].len();
        let mut bound = vec![0.0f64; dof];
        let mut raise = |j: usize, v: f64| bound[j] = bound[j].max(v.abs());
        match self.kind {
            _ if n == 1 => {}
            Interpolation::Linear => {
                for w in p.windows(2) {
                    (0..dof).for_each(|j| raise(j, (n - 1) as f64 * (w[1][j] - w[0][j])));
                }
            }
            Interpolation::CubicSpline | Interpolation::Smooth => {
                for i in 0..n - 1 {
                    for j in 0..dof {
                        let c = self.hermite_controls(i, j);
                        let h = self.breaks[i + 1] - self.breaks[i];
                        c.windows(2).for_each(|w| raise(j, 3.0 * (w[1] - w[0]) / h));
                    }
                }
            }
            Interpolation::Bezier2 if n == 2 => (0..dof).for_each(|j| raise(j, p[1][j] - p[0][j])),
            Interpolation::Bezier2 => {
                let segments = n - 2;
                for k in 0..segments {
                    for j in 0..dof {
                        let start = if k == 0 { p[0][j] } else { 0.5 * (p[k][j] + p[k + 1][j]) };
                        let end = if k + 1 == segments { p[n - 1][j] } else { 0.5 * (p[k + 1][j] + p[k + 2][j]) };
                        let c = p[k + 1][j];
                        raise(j, 2.0 * segments as f64 * (c - start));
                        raise(j, 2.0 * segments as f64 * (end - c));
                    }
                }
            }
            Interpolation::Bezier3 => {
                // The derivative of a degree-d B-spline is a degree-(d-1) B-spline with control
                // values d (P_{i+1} - P_i) / (u_{i+d+1} - u_{i+1}).
                let degree = 3.min(n - 1);
                for i in 0..n - 1 {
                    let span = self.knot(i + degree + 1, degree) - self.knot(i + 1, degree);
                    if span > 0.0 {
                        (0..dof).for_each(|j| raise(j, degree as f64 * (p[i + 1][j] - p[i][j]) / span));
                    }
                }
            }
        }
        bound
    }

    /// Per joint, a bound on `|d^2 q / ds^2|` over a path whose `dq/ds` is continuous: of a
    /// path through one or two via points 0, of a single Bezier curve ([`Interpolation::Bezier3`] of at most
    /// four points, such as a [`JointPath::piece`]) the largest second-derivative control value
    /// `d (d - 1) |P_{i+2} - 2 P_{i+1} + P_i|` (convex hull property); `None` for the other
    /// paths, whose certificates keep the first-order bound ([`super::certify`]).
    pub fn accel_bound(&self) -> Option<Vec<f64>> {
        let p = &self.points;
        let n = p.len();
        let dof = p[0].len();
        match self.kind {
            // One or two via points: a point or a straight segment, whatever the interpolation.
            _ if n <= 2 => Some(vec![0.0; dof]),
            Interpolation::Bezier3 if n <= 4 => {
                let d = (n - 1) as f64;
                Some(
                    (0..dof)
                        .map(|j| {
                            (0..n - 2).map(|i| (p[i + 2][j] - 2.0 * p[i + 1][j] + p[i][j]).abs()).fold(0.0, f64::max)
                                * d
                                * (d - 1.0)
                        })
                        .collect(),
                )
            }
            _ => None,
        }
    }

    /// Per joint, the box `(lowest, highest)` that holds the whole path.
    pub fn range(&self) -> &[(f64, f64)] {
        &self.range
    }

    /// Piece `i` (between via points `i` and `i + 1`) of a `Smooth` or `CubicSpline` path as
    /// its own path over `[0, 1]`: the cubic Bezier curve of its four control points (a
    /// [`Interpolation::Bezier3`] of four points); of any other path, the linear segment
    /// between the two via points.
    pub fn piece(&self, i: usize) -> JointPath {
        let dof = self.points[0].len();
        let points = match self.kind {
            Interpolation::CubicSpline | Interpolation::Smooth => {
                (0..4).map(|c| (0..dof).map(|j| self.hermite_controls(i, j)[c]).collect()).collect()
            }
            _ => vec![self.points[i].clone(), self.points[i + 1].clone()],
        };
        let kind = if points.len() == 4 { Interpolation::Bezier3 } else { Interpolation::Linear };
        JointPath::new(kind, points).expect("finite control points of a finite path")
    }

    /// The configuration at `s`.
    pub fn sample(&self, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.points[0].len()];
        self.sample_into(s, &mut out);
        out
    }

    /// Quadratic Bezier spline: segment `k` runs from `m_{k}` to `m_{k+1}` (midpoints of the
    /// control polygon, with the first and last via points as the outer ends) with control point
    /// `p_{k+1}`.
    fn bezier2(&self, s: f64, out: &mut [f64]) {
        let p = &self.points;
        let n = p.len();
        if n == 2 {
            for (j, o) in out.iter_mut().enumerate() {
                *o = p[0][j] + s * (p[1][j] - p[0][j]);
            }
            return;
        }
        let segments = n - 2;
        let (k, t) = segment(s, segments);
        for (j, o) in out.iter_mut().enumerate() {
            let start = if k == 0 { p[0][j] } else { 0.5 * (p[k][j] + p[k + 1][j]) };
            let end = if k + 1 == segments { p[n - 1][j] } else { 0.5 * (p[k + 1][j] + p[k + 2][j]) };
            let c = p[k + 1][j];
            *o = (1.0 - t) * (1.0 - t) * start + 2.0 * (1.0 - t) * t * c + t * t * end;
        }
    }

    /// Clamped uniform cubic B-spline of the via points (de Boor), which is a chain of cubic
    /// Bezier segments.
    fn bspline3(&self, s: f64, out: &mut [f64]) {
        let p = &self.points;
        let n = p.len();
        let degree = 3.min(n - 1);
        let knot = |i: usize| self.knot(i, degree);
        let mut span = degree;
        while span < n - 1 && s >= knot(span + 1) {
            span += 1;
        }
        for (j, o) in out.iter_mut().enumerate() {
            let mut d: Vec<f64> = (0..=degree).map(|r| p[span - degree + r][j]).collect();
            for r in 1..=degree {
                for i in (r..=degree).rev() {
                    let k = span - degree + i;
                    let (lo, hi) = (knot(k), knot(k + degree + 1 - r));
                    let alpha = if hi > lo { (s - lo) / (hi - lo) } else { 0.0 };
                    d[i] = (1.0 - alpha) * d[i - 1] + alpha * d[i];
                }
            }
            *o = d[degree];
        }
    }
}

impl JointPath {
    /// Knot `i` of the clamped uniform B-spline of `degree` through the via points:
    /// `degree + 1` zeros, uniform inner knots, `degree + 1` ones.
    fn knot(&self, i: usize, degree: usize) -> f64 {
        let n = self.points.len();
        if i <= degree {
            0.0
        } else if i >= n {
            1.0
        } else {
            (i - degree) as f64 / (n - degree) as f64
        }
    }
}

/// Chord-length knots of the via points whose coordinates are `coords` (joint values, or any
/// other coordinates of the via points, such as a point's world position): the via point `i`
/// at the cumulative distance `sum_{k < i} |c_{k+1} - c_k|^alpha` over the whole, so `alpha = 1`
/// is chord length, `1/2` centripetal and 0 uniform. Every piece gets a positive share (a
/// repeated via point a thousandth of the mean); uniform when the total is 0 or not finite.
pub fn chord_breaks(coords: &[Vec<f64>], alpha: f64) -> Vec<f64> {
    let n = coords.len().saturating_sub(1);
    let uniform = || (0..=n).map(|i| i as f64 / n.max(1) as f64).collect();
    if n == 0 {
        return uniform();
    }
    let lengths: Vec<f64> = coords
        .windows(2)
        .map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (b - a) * (b - a)).sum::<f64>().sqrt().powf(alpha))
        .collect();
    let total: f64 = lengths.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return uniform();
    }
    let floor = 1e-3 * total / n as f64;
    let mut acc = vec![0.0];
    for l in &lengths {
        acc.push(acc[acc.len() - 1] + l.max(floor));
    }
    let mut breaks: Vec<f64> = acc.iter().map(|a| a / acc[n]).collect();
    breaks[n] = 1.0;
    breaks
}

/// The segment index and local parameter of `s` on `n` uniform segments.
fn segment(s: f64, n: usize) -> (usize, f64) {
    let x = s * n as f64;
    let i = (x.floor() as usize).min(n - 1);
    (i, x - i as f64)
}

/// Slopes `dq/dt` (per segment parameter) at the via points of the shape-preserving cubic
/// spline (Fritsch-Carlson, uniform knots): at an inner via point the harmonic mean of the two
/// neighbouring secants, 0 where they differ in sign (a local extremum stays one); at the ends
/// the one-sided three-point estimate, limited to keep the end segment monotone. Every slope is
/// then at most 3 times the secants beside it, which keeps each segment monotone.
fn monotone_slopes(points: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = points.len();
    let dof = points[0].len();
    let mut m = vec![vec![0.0; dof]; n];
    if n < 2 {
        return m;
    }
    for j in 0..dof {
        let d: Vec<f64> = points.windows(2).map(|w| w[1][j] - w[0][j]).collect();
        if n == 2 {
            (m[0][j], m[1][j]) = (d[0], d[0]);
            continue;
        }
        for i in 1..n - 1 {
            let (a, b) = (d[i - 1], d[i]);
            m[i][j] = if a * b > 0.0 { 2.0 * a * b / (a + b) } else { 0.0 };
        }
        let end = |near: f64, far: f64| {
            let e = (3.0 * near - far) / 2.0;
            if e * near <= 0.0 {
                0.0
            } else if near * far < 0.0 && e.abs() > 3.0 * near.abs() {
                3.0 * near
            } else {
                e
            }
        };
        m[0][j] = end(d[0], d[1]);
        m[n - 1][j] = end(d[n - 2], d[n - 3]);
    }
    m
}

/// Slopes `dq/ds` at the via points of the natural cubic spline with knots `breaks` (second
/// derivative zero at both ends, continuous at inner via points): with piece lengths `h_i` and
/// secants `d_i`, `h_i m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_{i-1} m_{i+1} = 3 (h_i d_{i-1} +
/// h_{i-1} d_i)` inside, `2 m_0 + m_1 = 3 d_0` and its mirror at the end, by the Thomas
/// algorithm.
fn natural_slopes(points: &[Vec<f64>], breaks: &[f64]) -> Vec<Vec<f64>> {
    let n = points.len();
    let dof = points[0].len();
    let mut m = vec![vec![0.0; dof]; n];
    if n < 2 {
        return m;
    }
    let h: Vec<f64> = breaks.windows(2).map(|w| w[1] - w[0]).collect();
    // Row i: (sub, diag, sup) coefficients.
    let row = |i: usize| -> (f64, f64, f64) {
        if i == 0 {
            (0.0, 2.0, 1.0)
        } else if i == n - 1 {
            (1.0, 2.0, 0.0)
        } else {
            (h[i], 2.0 * (h[i - 1] + h[i]), h[i - 1])
        }
    };
    for j in 0..dof {
        let d = |i: usize| (points[i + 1][j] - points[i][j]) / h[i];
        let rhs = |i: usize| {
            if i == 0 {
                3.0 * d(0)
            } else if i == n - 1 {
                3.0 * d(n - 2)
            } else {
                3.0 * (h[i] * d(i - 1) + h[i - 1] * d(i))
            }
        };
        let mut c = vec![0.0; n];
        let mut e = vec![0.0; n];
        let (_, b0, c0) = row(0);
        c[0] = c0 / b0;
        e[0] = rhs(0) / b0;
        for i in 1..n {
            let (a, b, cc) = row(i);
            let w = b - a * c[i - 1];
            c[i] = cc / w;
            e[i] = (rhs(i) - a * e[i - 1]) / w;
        }
        m[n - 1][j] = e[n - 1];
        for i in (0..n - 1).rev() {
            m[i][j] = e[i] - c[i] * m[i + 1][j];
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts() -> Vec<Vec<f64>> {
        vec![vec![0.0, 1.0], vec![1.0, 3.0], vec![0.5, -1.0], vec![2.0, 0.0]]
    }

    #[test]
    fn linear_and_spline_pass_through_the_via_points() {
        for kind in [Interpolation::Linear, Interpolation::CubicSpline, Interpolation::Smooth] {
            let path = JointPath::new(kind, pts()).unwrap();
            for (i, p) in pts().iter().enumerate() {
                let q = path.sample(path.breaks()[i]);
                assert!((q[0] - p[0]).abs() < 1e-12 && (q[1] - p[1]).abs() < 1e-12, "{kind:?} at via point {i}");
            }
        }
        let lin = JointPath::new(Interpolation::Linear, pts()).unwrap();
        assert!((lin.sample(0.5 / 3.0)[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn spline_has_continuous_slope_and_never_overshoots() {
        let path = JointPath::new(Interpolation::CubicSpline, pts()).unwrap();
        let d = |s: f64, h: f64| (path.sample(s + h)[0] - path.sample(s - h)[0]) / (2.0 * h);
        let knot = 1.0 / 3.0;
        let (left, right) = (
            (path.sample(knot)[0] - path.sample(knot - 1e-6)[0]) / 1e-6,
            (path.sample(knot + 1e-6)[0] - path.sample(knot)[0]) / 1e-6,
        );
        assert!((left - right).abs() < 1e-4, "slope jumps at a knot: {left} vs {right}");
        assert!(d(0.5, 1e-6).is_finite());
        // Between two via points each joint stays between their values.
        for k in 0..=3000 {
            let s = k as f64 / 3000.0;
            let (i, _) = segment(s, 3);
            let q = path.sample(s);
            for j in 0..2 {
                let (a, b) = (pts()[i][j], pts()[i + 1][j]);
                assert!(q[j] >= a.min(b) && q[j] <= a.max(b), "overshoot at s = {s}: {q:?}");
            }
        }
    }

    #[test]
    fn speed_bounds_hold_for_every_interpolation() {
        for kind in [
            Interpolation::Linear,
            Interpolation::CubicSpline,
            Interpolation::Bezier2,
            Interpolation::Bezier3,
            Interpolation::Smooth,
        ] {
            let path = JointPath::new(kind, pts()).unwrap();
            let bound = path.speed_bound();
            let h = 1e-5;
            for k in 0..2000 {
                let s = k as f64 / 2000.0;
                let (a, b) = (path.sample(s), path.sample(s + h));
                for j in 0..2 {
                    assert!(((b[j] - a[j]) / h).abs() <= bound[j] * (1.0 + 1e-6) + 1e-9, "{kind:?} at {s}: joint {j}");
                }
            }
        }
        let lin = JointPath::new(Interpolation::Linear, vec![vec![0.0], vec![2.0]]).unwrap();
        assert_eq!(lin.speed_bound(), vec![2.0]);
    }

    #[test]
    fn smooth_spline_has_continuous_acceleration_and_pieces_that_match_it() {
        let path = JointPath::new(Interpolation::Smooth, pts()).unwrap();
        let h = 1e-4;
        let second = |s: f64| (path.sample(s + h)[1] - 2.0 * path.sample(s)[1] + path.sample(s - h)[1]) / (h * h);
        let b = path.breaks().to_vec();
        assert!(b[1] > 0.0 && b[1] < b[2] && b[3] == 1.0 && (b[1] - 1.0 / 3.0).abs() > 1e-3, "chord-length: {b:?}");
        for knot in [b[1], b[2]] {
            let (left, right) = (second(knot - 2.0 * h), second(knot + 2.0 * h));
            assert!(
                (left - right).abs() < 0.05 * left.abs().max(1.0),
                "acceleration jumps at {knot}: {left} vs {right}"
            );
        }
        // Natural ends: no curvature at the start and the end.
        assert!(second(2.0 * h).abs() < 0.05 * second(b[1]).abs());
        for i in 0..3 {
            let piece = path.piece(i);
            for k in 0..=10 {
                let t = k as f64 / 10.0;
                let (a, b) = (piece.sample(t), path.sample(b[i] + t * (b[i + 1] - b[i])));
                assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12, "piece {i} at {t}");
            }
        }
        // The range holds the overshoot.
        for k in 0..=300 {
            let q = path.sample(k as f64 / 300.0);
            assert!(path.range().iter().zip(&q).all(|((lo, hi), v)| v >= lo && v <= hi));
        }
    }

    #[test]
    fn bezier_curves_start_and_end_at_the_ends_and_round_the_corners() {
        for kind in [Interpolation::Bezier2, Interpolation::Bezier3] {
            let path = JointPath::new(kind, pts()).unwrap();
            assert_eq!(path.sample(0.0), pts()[0]);
            let end = path.sample(1.0);
            assert!((end[0] - 2.0).abs() < 1e-12 && end[1].abs() < 1e-12, "{kind:?}: {end:?}");
            // Inside the convex hull of the control points (a Bezier property): here, the range.
            for k in 0..=100 {
                let q = path.sample(k as f64 / 100.0);
                assert!(q[0] >= -1e-12 && q[0] <= 2.0 + 1e-12 && q[1] >= -1.0 - 1e-12 && q[1] <= 3.0 + 1e-12);
            }
            // An inner via point is approached, not reached.
            let near =
                (0..=300).map(|k| path.sample(k as f64 / 300.0)).map(|q| (q[1] - 3.0).abs()).fold(f64::MAX, f64::min);
            assert!(near > 0.1, "{kind:?} should round the corner at (1, 3)");
        }
    }

    #[test]
    fn accel_bounds_hold_for_pieces_and_segments() {
        let path = JointPath::new(Interpolation::Smooth, pts()).unwrap();
        let h = 1e-4;
        for i in 0..3 {
            let piece = path.piece(i);
            let bound = piece.accel_bound().expect("a piece is one cubic");
            for k in 1..100 {
                let s = k as f64 / 100.0;
                let (a, m, b) = (piece.sample(s - h), piece.sample(s), piece.sample(s + h));
                for j in 0..2 {
                    let second = (b[j] - 2.0 * m[j] + a[j]) / (h * h);
                    assert!(second.abs() <= bound[j] * (1.0 + 1e-6) + 1e-6, "piece {i} at {s}: joint {j}");
                }
            }
        }
        let line = JointPath::new(Interpolation::Linear, pts()[..2].to_vec()).unwrap();
        assert_eq!(line.accel_bound(), Some(vec![0.0, 0.0]));
        // A path whose slope jumps at a via point, or one of many pieces, has none.
        assert_eq!(JointPath::new(Interpolation::Linear, pts()).unwrap().accel_bound(), None);
        assert_eq!(path.accel_bound(), None);
    }

    #[test]
    fn bad_via_points_are_errors() {
        assert!(JointPath::new(Interpolation::Linear, vec![]).is_err());
        assert!(JointPath::new(Interpolation::Linear, vec![vec![0.0], vec![0.0, 1.0]]).is_err());
        assert!(JointPath::new(Interpolation::CubicSpline, vec![vec![f64::NAN]]).is_err());
        let single = JointPath::new(Interpolation::Bezier3, vec![vec![1.0, 2.0]]).unwrap();
        assert_eq!(single.sample(0.7), vec![1.0, 2.0]);
    }
}
