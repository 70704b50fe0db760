//! The timed motion of a plan: segments (joint paths from rest to rest, each over `s in [0,
//! 1]`) with their time laws, the kinematic state along them (configuration, joint velocity and
//! acceleration, base pose, CoM and ZMP), and their time-optimal parameterisation under the
//! joint velocity and acceleration limits and the ZMP ([`super::timing`]).
//!
//! # Limits of the timed motion
//! At every grid point of a segment (at least [`GRID_PER_PIECE`] per piece between via points),
//! `|q'_j| s_d <= v_j`, `|q'_j u + q''_j x| <= a_j` and the ZMP of the cart-table model
//! (seed 6.4.3: `zmp = c - h / g c_dd` in the plane of the support polygon, `h` the CoM's
//! height above the support, `c_dd = c' u + c'' x`) at least `margin` inside every edge of
//! the polygon: linear in `(u, x)`. The path derivatives come from central differences of the
//! joint path, those of the CoM from fresh forward kinematics at neighbouring `s`.
//!
//! After the smooth law is built ([`super::timing::TimeLaw`]), the segment is checked at dense
//! instants (every 1/30 of its averaging window, at least 400 per
//! segment); where a limit is exceeded the segment is stretched in time by the factor that
//! brings every checked instant back within it: velocities scale with `1 / k`, accelerations
//! with `1 / k^2`, and the ZMP moves towards the ground-projected CoM (`zmp = c - h / (g k^2)
//! c_dd`), whose margin the path's certification guarantees; the signed distance to a convex
//! polygon is concave inside it, so the ZMP's margin is at least the interpolation of the two.
//! Before that uniform stretch, up to 6 rounds of local re-parameterisation: at
//! the grid points within one averaging window of each checked instant that exceeds a limit,
//! `s_d^2` is capped at its value divided by the `k^2` that instant needs, and the path is
//! timed again; the fastest of the laws so tried (each with its own uniform stretch) is kept.
//! One tight spot then slows the motion around it, not all of it.

use super::interpolate::{Interpolation, JointPath};
use super::timing::{Row, TimeLaw, reachability};
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use crate::solve::Anchor;
use crate::stability::SupportPolygon;
use nalgebra::{Point3, Vector3};

/// Standard gravity [m/s^2], for the ZMP.
pub const G: f64 = 9.80665;
/// Grid points of the reachability analysis per piece of a segment (at least; a segment has at
/// least 400).
pub const GRID_PER_PIECE: usize = 16;
/// Fraction of the averaging window between two checked instants.
const CHECK_SPACING: f64 = 1.0 / 30.0;
/// The averaging window of the smooth law, as a fraction of the optimal law's duration...
pub const WINDOW: f64 = 0.01;
/// ...and at least this long \[s\] (halved up to 3 times where the averaged law would need a
/// stretch of more than 1 %): a jump of `a` in the optimal law's acceleration becomes a ramp
/// over the window.
pub const MIN_WINDOW: f64 = 0.01;
/// Fraction of the limits the reachability analysis plans with; the dense check and its
/// stretch take the rest.
const PLANNED: f64 = 0.995;
/// Rounds of local re-parameterisation, with the full window (see the module docs).
const LOCAL_ROUNDS: usize = 6;

/// The averaging window of `seg`'s law as it runs (a 24th of a minimum-jerk segment) \[s\].
fn seg_window(seg: &Segment) -> f64 {
    match &seg.law {
        Law::Optimal(law) => law.window(),
        Law::MinJerk => seg.duration / 24.0,
    }
}

/// A target point and its straight line: (link, point in the link frame, start, goal).
pub(crate) type Line = (usize, Point3<f64>, Point3<f64>, Point3<f64>);

/// Per step: how the base is placed and what is checked.
#[derive(Debug, Clone)]
pub(crate) struct StepFrame {
    pub(crate) anchor: Option<Anchor>,
    pub(crate) base: Pose,
    pub(crate) polygon: Option<SupportPolygon>,
    /// The first target's point (link, local point) and its straight line.
    pub(crate) line: Option<Line>,
    /// The further supports: (link, local point, world position at the step's start).
    pub(crate) loops: Vec<(usize, Point3<f64>, Point3<f64>)>,
    /// The plan's collision constraints, certified between via points.
    pub(crate) collisions: Vec<std::sync::Arc<crate::collision::CollisionConstraint>>,
}

impl StepFrame {
    /// The root's world pose at `q`.
    pub(crate) fn base_at(&self, model: &Model, q: &[f64], data: &mut KinematicsData) -> Pose {
        match &self.anchor {
            Some(anchor) => anchor.base_at(model, q, data),
            None => self.base,
        }
    }
}

/// How a segment's path parameter follows time.
#[derive(Debug, Clone)]
pub enum Law {
    /// The rest-to-rest minimum-jerk law `s(u) = 10 u^3 - 15 u^4 + 6 u^5`, `u = t / duration`
    /// (seed Eq. 6.34-6.36 for a straight path).
    MinJerk,
    /// The smoothed time-optimal law (TOPP-RA, see [`super::timing`]).
    Optimal(TimeLaw),
}

/// One timed piece of a plan: a joint path from rest to rest.
#[derive(Debug, Clone)]
pub struct Segment {
    /// The joint path over `s in [0, 1]`.
    pub path: JointPath,
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// The step of its first piece.
    pub step: usize,
    /// The step of each piece between consecutive via points of `path` (a smooth segment can
    /// run through several steps with the same supports).
    pub steps: Vec<usize>,
    /// Its time law.
    pub law: Law,
}

impl Segment {
    /// `(s, s_d, s_dd)` at time `t` from the segment's start (clamped into it).
    pub fn law_at(&self, t: f64) -> (f64, f64, f64) {
        match &self.law {
            Law::MinJerk => {
                let d = self.duration;
                let u = (t / d).clamp(0.0, 1.0);
                let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
                let sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / d;
                let sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (d * d);
                (s, sd, sdd)
            }
            Law::Optimal(law) => law.eval(t),
        }
    }

    /// The step whose frame holds the path at `s`.
    pub fn step_at(&self, s: f64) -> usize {
        let n = self.steps.len();
        let i = if self.path.points().len() == n + 1 {
            self.path.locate(s).0
        } else {
            (s * n as f64).floor().max(0.0) as usize
        };
        self.steps[i.min(n - 1)]
    }

    /// Stretches the segment's time by `factor`.
    pub fn stretch(&mut self, factor: f64) {
        self.duration *= factor;
        if let Law::Optimal(law) = &mut self.law {
            law.stretch(factor);
        }
    }

    /// The time from the segment's start at which it reaches `s` (bisection on the
    /// monotone law).
    pub fn time_of(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, self.duration);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.law_at(mid).0 < s { lo = mid } else { hi = mid }
        }
        hi
    }
}

/// Step of the central differences along a path's parameter.
const H: f64 = 1e-5;

/// `q(s)`, `q'(s)` and `q''(s)` of `path` into the three slices, by central differences (at a
/// parameter kept `H` inside the ends).
pub fn path_derivatives(path: &JointPath, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
    path.sample_into(s, q);
    if path.points().len() < 2 {
        dq.fill(0.0);
        ddq.fill(0.0);
        return;
    }
    let c = s.clamp(H, 1.0 - H);
    let (a, b) = (path.sample(c - H), path.sample(c + H));
    let m = path.sample(c);
    for j in 0..q.len() {
        dq[j] = (b[j] - a[j]) / (2.0 * H);
        ddq[j] = if path.kind() == Interpolation::Linear { 0.0 } else { (b[j] - 2.0 * m[j] + a[j]) / (H * H) };
    }
}

/// The kinematic state of the motion at one instant.
#[derive(Debug, Clone)]
pub struct State {
    /// Configuration.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Joint accelerations.
    pub qdd: Vec<f64>,
    /// The root's world pose.
    pub base: Pose,
}

/// What the planner needs of the model and the steps to time segments.
pub(crate) struct Timer<'a> {
    pub(crate) model: &'a Model,
    pub(crate) frames: &'a [StepFrame],
    /// Joint velocity limits (`inf`: none).
    pub(crate) velocity: Vec<f64>,
    /// Joint acceleration limits.
    pub(crate) acceleration: Vec<f64>,
    /// The ZMP margin \[m\], when stability was asked for.
    pub(crate) margin: Option<f64>,
}

impl<'a> Timer<'a> {
    /// The timer of a plan's `frames` under the model's velocity limits, `acceleration` and
    /// the ZMP `margin`.
    pub(crate) fn new(model: &'a Model, frames: &'a [StepFrame], acceleration: &[f64], margin: Option<f64>) -> Self {
        Timer { model, frames, velocity: model.velocity_limits(), acceleration: acceleration.to_vec(), margin }
    }
}

/// The CoM and its first two derivatives along the path at `s` (world frame).
struct ComAlong {
    c: Vector3<f64>,
    d1: Vector3<f64>,
    d2: Vector3<f64>,
}

/// What the dense check of a timed segment found.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Verdict {
    /// Largest `|qd_j| / v_j`.
    pub(crate) velocity: f64,
    /// Largest `|qdd_j| / a_j`.
    pub(crate) acceleration: f64,
    /// Smallest signed distance of the ZMP to the polygon's boundary (`inf` without stability).
    pub(crate) zmp: f64,
    /// The stretch of time that brings every checked instant within the limits (>= 1).
    pub(crate) stretch: f64,
}

/// A time law, its verdict and the spots where it exceeds a limit (instant, factor needed).
type CheckedLaw = (TimeLaw, Verdict, Vec<(f64, f64)>);

impl Timer<'_> {
    /// The state of `seg` at time `t` from its start.
    pub(crate) fn state(&self, seg: &Segment, t: f64, data: &mut KinematicsData) -> State {
        let (s, sd, sdd) = seg.law_at(t);
        let dof = self.model.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        path_derivatives(&seg.path, s, &mut q, &mut dq, &mut ddq);
        let qd = dq.iter().map(|d| d * sd).collect();
        let qdd = dq.iter().zip(&ddq).map(|(d, dd)| d * sdd + dd * sd * sd).collect();
        let base = self.frames[seg.step_at(s)].base_at(self.model, &q, data);
        State { q, qd, qdd, base }
    }

    /// The world CoM of `seg` at `s`, by one pass of forward kinematics: from the root at
    /// identity, the base implied by the anchor then moves the CoM into the world.
    fn com(&self, seg: &Segment, s: f64, data: &mut KinematicsData) -> Vector3<f64> {
        let q = seg.path.sample(s);
        let frame = &self.frames[seg.step_at(s)];
        let Some(anchor) = &frame.anchor else {
            data.update_unchecked(self.model, &q, &frame.base);
            return data.com(self.model).map_or(Vector3::zeros(), |c| c.coords);
        };
        data.update_unchecked(self.model, &q, &Pose::identity());
        let base = anchor.base(&data.link_poses[anchor.link]);
        data.com(self.model).map_or(Vector3::zeros(), |c| (base * c).coords)
    }

    /// The CoM at `s` and its path derivatives by central differences (`s` kept `h` inside
    /// the ends for them).
    fn com_along(&self, seg: &Segment, s: f64, data: &mut KinematicsData) -> ComAlong {
        let h = 1e-4;
        let mid = s.clamp(h, 1.0 - h);
        let (a, m, b) = (self.com(seg, mid - h, data), self.com(seg, mid, data), self.com(seg, mid + h, data));
        let c = if mid == s { m } else { self.com(seg, s, data) };
        ComAlong { c, d1: (b - a) / (2.0 * h), d2: (b - 2.0 * m + a) / (h * h) }
    }

    /// `(up, ground height)` of the step at `s`'s polygon.
    fn vertical(&self, frame: &StepFrame, poly: &SupportPolygon) -> (Vector3<f64>, f64) {
        let up = -poly.gravity.into_inner();
        (up, frame.anchor.map_or(0.0, |a| a.world.translation.vector.dot(&up)))
    }

    /// The limits `a u + b x <= c` of `seg` at `s` (see the module docs), the limits scaled by
    /// `share`.
    fn rows(&self, seg: &Segment, s: f64, share: f64, data: &mut KinematicsData) -> Vec<Row> {
        let dof = self.model.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        path_derivatives(&seg.path, s, &mut q, &mut dq, &mut ddq);
        let mut rows = Vec::with_capacity(3 * dof + 8);
        for j in 0..dof {
            let (v, a) = (self.velocity[j] * share, self.acceleration[j] * share);
            if v.is_finite() && dq[j] != 0.0 {
                rows.push([0.0, dq[j] * dq[j], v * v]);
            }
            if a.is_finite() {
                rows.push([dq[j], ddq[j], a]);
                rows.push([-dq[j], -ddq[j], a]);
            }
        }
        let frame = &self.frames[seg.step_at(s)];
        if let (Some(poly), Some(margin)) = (&frame.polygon, self.margin) {
            let com = self.com_along(seg, s, data);
            let (up, ground) = self.vertical(frame, poly);
            let k = (com.c.dot(&up) - ground) / G;
            let (pc, p1, p2) =
                (poly.project(&com.c.into()), poly.project(&com.d1.into()), poly.project(&com.d2.into()));
            for (a, n) in poly.half_planes() {
                rows.push([k * n.dot(&p1), k * n.dot(&p2), n.dot(&(pc - a)) - margin]);
            }
        }
        rows
    }

    /// The smoothed time-optimal law of `seg`'s path, stretched until its dense check passes
    /// (which [`Timer::check`] then confirms); `None` when no motion along the path keeps the
    /// limits or its time overflows f64.
    pub(crate) fn optimal(&self, seg: &mut Segment, data: &mut KinematicsData) -> Option<()> {
        let pieces = seg.steps.len().max(1);
        let n = (GRID_PER_PIECE * pieces).max(400);
        let grid: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        let mut rows: Vec<Vec<Row>> = grid.iter().map(|&s| self.rows(seg, s, PLANNED, data)).collect();
        let mut x = reachability(&grid, &rows)?;
        let raw = TimeLaw::new(&grid, &x, 0.0)?;
        // The window, halved (at most 3 times) while the averaged law needs a stretch of more
        // than 1 %: averaging over a window crosses narrow dips of the speed limit (a tight
        // bend of the path), which a shorter window follows more closely; the fastest wins.
        let mut best: Option<(f64, TimeLaw)> = None;
        let mut window = (WINDOW * raw.duration()).max(MIN_WINDOW);
        // The local rounds keep the full window: accelerations ramp over it.
        let full = window;
        let keep = |law: &TimeLaw, verdict: &Verdict, best: &mut Option<(f64, TimeLaw)>| {
            let total = law.duration() * verdict.stretch;
            if best.as_ref().is_none_or(|(t, _)| total < *t) {
                let mut law = law.clone();
                law.stretch(verdict.stretch);
                *best = Some((total, law));
            }
        };
        // The law with the full window on the current profile, its verdict and its spots: each
        // law is checked once, the local round re-uses the check of the law it refines.
        let mut last: Option<CheckedLaw> = None;
        for round in 0..4 {
            let law = TimeLaw::new(&grid, &x, window)?;
            let (verdict, spots) = self.check_spots(seg, law.clone(), data);
            if !verdict.stretch.is_finite() {
                return None;
            }
            keep(&law, &verdict, &mut best);
            let done = verdict.stretch <= 1.01;
            if round == 0 {
                last = Some((law, verdict, spots));
            }
            if done {
                break;
            }
            window /= 2.0;
        }
        // Local re-parameterisation: where the averaged law exceeds a limit, the speed is
        // capped around that spot alone (the instants within a window of it, by the factor
        // that spot needs) and the path timed again, rather than the whole segment stretched.
        for _ in 0..LOCAL_ROUNDS {
            let Some((law, verdict, spots)) = last.take() else { break };
            if verdict.stretch <= 1.0 + 1e-6 {
                break;
            }
            seg.duration = law.duration();
            seg.law = Law::Optimal(law);
            let tau = seg_window(seg);
            for (t, k) in spots {
                let (a, b) = (seg.law_at(t - tau).0, seg.law_at(t + tau).0);
                for (i, &si) in grid.iter().enumerate() {
                    if si >= a && si <= b && x[i] > 0.0 {
                        rows[i].push([0.0, 1.0, x[i] / (k * k)]);
                    }
                }
            }
            x = reachability(&grid, &rows)?;
            let law = TimeLaw::new(&grid, &x, full)?;
            let (verdict, spots) = self.check_spots(seg, law.clone(), data);
            if !verdict.stretch.is_finite() {
                break;
            }
            keep(&law, &verdict, &mut best);
            last = Some((law, verdict, spots));
        }
        let (total, law) = best?;
        seg.duration = total;
        seg.law = Law::Optimal(law);
        (seg.duration.is_finite() && seg.duration > 0.0).then_some(())
    }

    /// [`Timer::check`] of `seg` timed by `law` (which it keeps) and the instants (time,
    /// stretch factor) where a limit is exceeded.
    fn check_spots(&self, seg: &mut Segment, law: TimeLaw, data: &mut KinematicsData) -> (Verdict, Vec<(f64, f64)>) {
        seg.duration = law.duration();
        seg.law = Law::Optimal(law);
        let mut spots = Vec::new();
        let verdict = self.dense(seg, data, &mut |t, k| spots.push((t, k)));
        (verdict, spots)
    }

    /// The dense check of the timed `seg` (see the module docs).
    pub(crate) fn check(&self, seg: &Segment, data: &mut KinematicsData) -> Verdict {
        self.dense(seg, data, &mut |_, _| {})
    }

    /// [`Timer::check`], calling `spot(t, k)` at each checked instant `t` that needs the
    /// stretch `k > 1` to keep the limits.
    fn dense(&self, seg: &Segment, data: &mut KinematicsData, spot: &mut dyn FnMut(f64, f64)) -> Verdict {
        let target = 0.999;
        let m = ((seg.duration / (seg_window(seg) * CHECK_SPACING)).ceil() as usize).clamp(400, 200_000);
        let mut out = Verdict { velocity: 0.0, acceleration: 0.0, zmp: f64::INFINITY, stretch: 1.0 };
        let mut zmp_stretch = 1.0f64;
        for k in 0..=m {
            let t = seg.duration * (k as f64 / m as f64);
            let (s, sd, sdd) = seg.law_at(t);
            let st = self.state(seg, t, data);
            let (mut velocity, mut acceleration, mut here) = (0.0f64, 0.0f64, 1.0f64);
            for j in 0..st.q.len() {
                if self.velocity[j].is_finite() && self.velocity[j] > 0.0 {
                    velocity = velocity.max(st.qd[j].abs() / self.velocity[j]);
                }
                acceleration = acceleration.max(st.qdd[j].abs() / self.acceleration[j]);
            }
            out.velocity = out.velocity.max(velocity);
            out.acceleration = out.acceleration.max(acceleration);
            let frame = &self.frames[seg.step_at(s)];
            if let (Some(poly), Some(margin)) = (&frame.polygon, self.margin) {
                let com = self.com_along(seg, s, data);
                let (up, ground) = self.vertical(frame, poly);
                let acc = com.d1 * sdd + com.d2 * sd * sd;
                let h = com.c.dot(&up) - ground;
                let zmp = com.c - (acc - up * acc.dot(&up)) * (h / G);
                let z = poly.signed_distance(&poly.project(&zmp.into()));
                let g = poly.signed_distance(&poly.project(&com.c.into()));
                out.zmp = out.zmp.min(z);
                // A little above the margin where the CoM leaves room for it.
                let target = margin + (1e-6f64).min(0.5 * (g - margin)).max(0.0);
                if z < target {
                    // The largest 1 / k^2 that keeps the margin, by concavity (module docs).
                    let lambda = if g > target { (g - target) / (g - z) } else { 0.0 };
                    here = here.max(1.0 / lambda.sqrt());
                }
            }
            zmp_stretch = zmp_stretch.max(here);
            let here = here.max(velocity / target).max((acceleration / target).sqrt());
            if here > 1.0 {
                spot(t, here);
            }
        }
        out.stretch = (out.velocity / target).max((out.acceleration / target).sqrt()).max(zmp_stretch).max(1.0);
        out
    }
}
