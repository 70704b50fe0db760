//! Plans through a sequence of steps (seed chapter 7): the IK answer of each step, stable via
//! points between consecutive postures (Algorithm 13, with certified segments), a minimum-jerk
//! time law within the velocity limits (Eq. 6.34-6.36), and the ZMP of the timed motion
//! (cart-table model, seed 6.4.3) with the time law slowed where it would leave the polygon.
//!
//! # Via points (Algorithm 13, certified)
//! From the current posture, the farthest point `lambda` along the straight Cartesian line of
//! the step's first target (Eq. 7.13; `lambda = 1, 1/2, 1/4, ...` of the remaining way) whose IK
//! answer is reachable by linear joint interpolation that keeps the robot stable and the target
//! point within `max_deviation` of the line becomes the next via point; repeated to the goal.
//! Beyond the seed's linearised midpoint test, each segment is certified: it is checked at
//! samples `delta_s` apart with the margin required to exceed `m + V delta_s / 2`, `V` a
//! configuration-independent bound on the ground-projected CoM's speed along the segment
//! ([`super::certify`]), so the margin holds at every instant; likewise for the deviation.
//! Further supports (a second foot) are held within `support_tolerance` of where they started in
//! the same way: linear joint interpolation opens a closed kinematic loop at second order.
//! Cubic spline and Bezier plans pass through (or are shaped by) the same via points; each
//! step's curve is certified as a whole for the margin, with a bound on its joint speeds
//! ([`JointPath::speed_bound`]) in place of the linear segment's joint step. A step whose
//! curve cannot be certified keeps the certified linear segments through the same via points
//! instead (its [`Segment::path`] says which). Every interpolation stays
//! within the box of its via points, hence within the joint limits.

use super::certify::SpeedBounds;
use super::interpolate::{Interpolation, JointPath};
use crate::collision::CollisionConstraint;
use crate::error::{Error, Result};
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use crate::problem::{ConstraintSpec, SolveOptions, Spec, Support, Target};
use crate::solve::{Anchor, Problem, solve_from};
use crate::stability::SupportPolygon;
use nalgebra::{Point3, Vector3};
use std::sync::Arc;

/// Standard gravity [m/s^2], for the ZMP.
const G: f64 = 9.80665;

/// One step of a plan: targets to reach with some links kept in place.
#[derive(Debug, Clone)]
pub struct Step {
    /// The targets of the step.
    pub targets: Vec<Target>,
    /// The supports of the step (their poses at the step's start are kept).
    pub supports: Vec<Support>,
}

/// Options of a plan.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// Interpolation between via points (default linear).
    pub interpolation: Interpolation,
    /// Largest distance of the first target point from the straight line \[m\] (default 0.005).
    pub max_deviation: f64,
    /// Joint precision for the accuracy metric \[rad\] (default 0.001).
    pub joint_precision: f64,
    /// The constraints of every step's solves (default none). A
    /// [`ConstraintSpec::Stability`] is also kept, and certified, at every instant of the motion.
    pub constraints: Vec<ConstraintSpec>,
    /// Options of the IK solves.
    pub solve: SolveOptions,
    /// Largest number of via points per step (default 64).
    pub max_via_points: usize,
    /// Shortest segment duration \[s\] (default 0.05).
    pub min_segment_time: f64,
    /// Largest drift \[m\] of a further support between via points (default 1e-4): linear joint
    /// interpolation between two postures that close a kinematic loop (both feet down) opens it
    /// at second order, and segments are shortened until the drift stays below this.
    pub support_tolerance: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            interpolation: Interpolation::Linear,
            max_deviation: 0.005,
            joint_precision: 0.001,
            constraints: Vec::new(),
            solve: SolveOptions::default(),
            max_via_points: 64,
            min_segment_time: 0.05,
            support_tolerance: 1e-4,
        }
    }
}

impl PlanOptions {
    /// The stability asked for, as (margin \[m\], gravity): the first
    /// [`ConstraintSpec::Stability`] of `constraints`.
    pub fn stability(&self) -> Option<(f64, Vector3<f64>)> {
        self.constraints.iter().find_map(|c| match c {
            ConstraintSpec::Stability(s) => Some((s.margin, s.gravity)),
            _ => None,
        })
    }

    /// Checks the options: positive finite `max_deviation` and `support_tolerance`, a finite
    /// `joint_precision >= 0`, positive `min_segment_time`, valid solve options and constraints.
    pub fn validate(&self) -> Result<()> {
        let positive = |v: f64, what: &str| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(Error::bad_argument(what, format!("must be positive and finite, got {v}")))
            }
        };
        positive(self.max_deviation, "max_deviation")?;
        positive(self.support_tolerance, "support_tolerance")?;
        positive(self.min_segment_time, "min_segment_time")?;
        if !(self.joint_precision.is_finite() && self.joint_precision >= 0.0) {
            return Err(Error::bad_argument(
                "joint_precision",
                format!("must be finite and >= 0, got {}", self.joint_precision),
            ));
        }
        self.solve.validate()?;
        self.constraints.iter().try_for_each(ConstraintSpec::validate)
    }

    /// The problem of one step (or of a point on its way): `targets` with the step's supports
    /// taken at `q` (root at `base`), the plan's constraints and solve options.
    fn step_spec(&self, targets: Vec<Target>, supports: &[Support], q: &[f64], base: &Pose) -> Spec {
        Spec {
            targets,
            supports: supports.to_vec(),
            constraints: self.constraints.clone(),
            q0: Some(q.to_vec()),
            base_pose: *base,
            options: self.solve.clone(),
        }
    }
}

/// One timed piece of a plan.
#[derive(Debug, Clone)]
pub struct Segment {
    /// The joint path over `s in [0, 1]`.
    pub path: JointPath,
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\]; `s(t)` follows the minimum-jerk law `10 u^3 - 15 u^4 + 6 u^5`.
    pub duration: f64,
    /// The step it belongs to.
    pub step: usize,
}

/// Metrics of a whole plan (seed 7.1 along every segment, plus stability and the ZMP).
#[derive(Debug, Clone, Default)]
pub struct PlanMetrics {
    /// Sum over steps of the first target's start-to-goal distance \[m\] (Eq. 7.1).
    pub distance: f64,
    /// Path length of the first target point \[m\] (Eq. 7.2-7.6).
    pub length: f64,
    /// Aggregated joint motion weighted by link length [rad m] (Eq. 7.7).
    pub joint_motion: f64,
    /// Smallest stability margin along the plan \[m\] (when stability was asked for).
    pub min_margin: Option<f64>,
    /// With collision constraints: the smallest distance over their pairs at the instants the
    /// certificate checked \[m\] (every instant in between is certified collision-free, see
    /// [`super::collision`]).
    pub min_distance: Option<f64>,
    /// Smallest ZMP margin of the timed plan \[m\] (when stability was asked for).
    pub min_zmp_margin: Option<f64>,
    /// Smallest singular value of the target point's position Jacobian along the plan.
    pub min_sigma: f64,
    /// Largest deviation of the target point from its straight line \[m\].
    pub max_deviation: f64,
    /// Worst propagated position error from the joint precision \[m\] (Eq. 7.10-7.11).
    pub accuracy: f64,
    /// Whether every sample is within the joint limits.
    pub feasible: bool,
}

/// A target point and its straight line: (link, point in the link frame, start, goal).
type Line = (usize, Point3<f64>, Point3<f64>, Point3<f64>);

/// Per step: how the base is placed and what is checked.
#[derive(Debug, Clone)]
struct StepFrame {
    anchor: Option<Anchor>,
    base: Pose,
    polygon: Option<SupportPolygon>,
    /// The first target's point (link, local point) and its straight line.
    line: Option<Line>,
    /// The further supports: (link, local point, world position at the step's start).
    loops: Vec<(usize, Point3<f64>, Point3<f64>)>,
    /// The plan's collision constraints, certified between via points.
    collisions: Vec<Arc<CollisionConstraint>>,
}

impl StepFrame {
    fn base_at(&self, model: &Model, q: &[f64], data: &mut KinematicsData) -> Pose {
        match &self.anchor {
            Some(anchor) => anchor.base_at(model, q, data),
            None => self.base,
        }
    }
}

/// A planned motion.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Via points, including the start and every step's goal.
    pub waypoints: Vec<Vec<f64>>,
    /// Base pose at each via point.
    pub base_poses: Vec<Pose>,
    /// Time of each via point \[s\].
    pub times: Vec<f64>,
    /// The timed segments.
    pub segments: Vec<Segment>,
    /// Metrics.
    pub metrics: PlanMetrics,
    /// Every step's goal was reached, every checked sample is within the joint limits and, when
    /// stability was asked for, the plan is [`Plan::stable`].
    pub success: bool,
    /// Stability was asked for and holds at every instant (certified, see the module docs).
    pub stable: bool,
    /// Steps reached.
    pub steps_reached: usize,
    frames: Vec<StepFrame>,
}

impl Plan {
    /// Total duration \[s\].
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The configuration and base pose at time `t` (clamped into the plan).
    pub fn sample(&self, model: &Model, t: f64) -> (Vec<f64>, Pose) {
        let mut q = vec![0.0; model.dof()];
        let base = self.sample_into(model, t, &mut q, &mut KinematicsData::new(model));
        (q, base)
    }

    /// [`Plan::sample`] into `q`, with `data` as scratch space; returns the base pose.
    fn sample_into(&self, model: &Model, t: f64, q: &mut [f64], data: &mut KinematicsData) -> Pose {
        let Some(seg) = self.segments.iter().find(|s| t <= s.start + s.duration).or(self.segments.last()) else {
            q.copy_from_slice(&self.waypoints[0]);
            return self.base_poses[0];
        };
        let u = ((t - seg.start) / seg.duration).clamp(0.0, 1.0);
        seg.path.sample_into(min_jerk(u), q);
        self.frames[seg.step].base_at(model, q, data)
    }

    /// `m` samples evenly spaced in time, the first at the start and the last at the end: the
    /// configurations row-major (`m x dof` values) and the base poses.
    ///
    /// Errors: [`Error::BadArgument`] when `m < 2`, [`Error::Allocation`] when `m` samples
    /// do not fit in memory.
    pub fn dense(&self, model: &Model, m: usize) -> Result<(Vec<f64>, Vec<Pose>)> {
        if m < 2 {
            return Err(Error::bad_argument("m", format!("must be at least 2 (the start and the end), got {m}")));
        }
        let dof = model.dof();
        let mut qs = crate::buffer::filled("m (samples of the plan)", m as u128 * dof as u128, 0.0)?;
        let mut bases = crate::buffer::with_capacity("m (samples of the plan)", m as u128)?;
        let mut data = KinematicsData::new(model);
        for k in 0..m {
            // The fraction first: duration * k would overflow for a duration near f64::MAX.
            let t = self.duration() * (k as f64 / (m - 1) as f64);
            bases.push(self.sample_into(model, t, &mut qs[k * dof..(k + 1) * dof], &mut data));
        }
        Ok((qs, bases))
    }
}

/// Checks that the plan's time still fits in f64 after step `step`: a velocity limit so small
/// (1e-310 rad/s) or a `min_segment_time` so large that the motion would last beyond f64 is an
/// error, never an infinite duration whose samples are NaN.
fn check_timing(segments: &[Segment], step: usize) -> Result<()> {
    match segments.last() {
        Some(s) if !(s.start + s.duration).is_finite() => Err(Error::bad_argument(
            &format!("step {step}"),
            format!(
                "cannot be timed: within the velocity limits and min_segment_time its motion would last longer \
                 than {:e} s",
                f64::MAX
            ),
        )),
        _ => Ok(()),
    }
}

/// The minimum-jerk time law `s(u) = 10 u^3 - 15 u^4 + 6 u^5` (seed Eq. 6.34-6.36).
pub fn min_jerk(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

/// Peak of `ds/du` of the minimum-jerk law.
const MIN_JERK_PEAK: f64 = 1.875;

struct Checker<'a> {
    model: &'a Model,
    bounds: SpeedBounds,
    opts: &'a PlanOptions,
    data: KinematicsData,
}

/// What a check of a joint segment found.
struct Check {
    /// Everything held (with the allowances) at every sample.
    ok: bool,
    /// The stability margin held (with its allowance) at every sample.
    stable: bool,
    /// Every sample was within the joint limits.
    feasible: bool,
    min_margin: f64,
    max_deviation: f64,
    max_drift: f64,
    /// With collision constraints: the smallest distance at the checked instants.
    min_distance: Option<f64>,
}

impl Checker<'_> {
    /// Checks `path` at `n` intervals; `slack_*` are the certificate's allowances.
    fn check(
        &mut self,
        frame: &StepFrame,
        path: &JointPath,
        n: usize,
        slack_margin: f64,
        slack_dev: f64,
        slack_drift: f64,
    ) -> Check {
        let mut q = vec![0.0; self.model.dof()];
        let (mut min_margin, mut max_dev, mut max_drift) = (f64::INFINITY, 0.0f64, 0.0f64);
        let (mut ok, mut stable, mut feasible) = (true, true, true);
        for k in 0..=n {
            path.sample_into(k as f64 / n as f64, &mut q);
            feasible &=
                q.iter().zip(self.model.lower().iter().zip(self.model.upper())).all(|(v, (lo, hi))| v >= lo && v <= hi);
            let base = frame.base_at(self.model, &q, &mut self.data);
            self.data.update_unchecked(self.model, &q, &base);
            if let (Some(poly), Some(com)) = (&frame.polygon, self.data.com(self.model)) {
                let m = poly.signed_distance(&poly.project(&com));
                min_margin = min_margin.min(m);
                stable &= m >= self.opts.stability().map_or(0.0, |s| s.0) + slack_margin;
            }
            if let Some((link, point, a, b)) = &frame.line {
                let d = segment_distance(&(self.data.link_poses[*link] * point), a, b);
                max_dev = max_dev.max(d);
                ok &= d <= self.opts.max_deviation - slack_dev;
            }
            for (link, point, start) in &frame.loops {
                let d = (self.data.link_poses[*link] * point - start).norm();
                max_drift = max_drift.max(d);
                ok &= d <= self.opts.support_tolerance - slack_drift;
            }
        }
        Check {
            ok: ok && stable && feasible,
            stable,
            feasible,
            min_margin,
            max_deviation: max_dev,
            max_drift,
            min_distance: None,
        }
    }

    /// Certifies the linear joint segment `a -> b` (see the module docs).
    fn certify_segment(&mut self, frame: &StepFrame, a: &[f64], b: &[f64]) -> Check {
        let path = JointPath::new(Interpolation::Linear, vec![a.to_vec(), b.to_vec()]).expect("finite via points");
        self.certify(frame, &path)
    }

    /// Certifies `path` (see the module docs), with [`JointPath::speed_bound`] as the joint
    /// speeds: the sample spacing is chosen so that the allowances fit in half of what the end
    /// points leave (at most 8192 samples per piece).
    fn certify(&mut self, frame: &StepFrame, path: &JointPath) -> Check {
        let dq = path.speed_bound();
        let at_ends = self.check(frame, path, 1, 0.0, 0.0, 0.0);
        if !at_ends.ok {
            return Check { stable: false, ..at_ends }; // not certified
        }
        let required = self.opts.stability().map_or(0.0, |s| s.0);
        let vg = if frame.polygon.is_some() { self.bounds.com_speed(&dq) } else { 0.0 };
        let vp = frame.line.as_ref().map_or(0.0, |(l, p, _, _)| self.bounds.point_speed(*l, p, &dq));
        let room_g = if frame.polygon.is_some() { 0.5 * (at_ends.min_margin - required) } else { f64::INFINITY };
        let room_p =
            if frame.line.is_some() { 0.5 * (self.opts.max_deviation - at_ends.max_deviation) } else { f64::INFINITY };
        let vl = frame.loops.iter().map(|(l, p, _)| self.bounds.point_speed(*l, p, &dq)).fold(0.0, f64::max);
        let room_l = 0.5 * (self.opts.support_tolerance - at_ends.max_drift);
        let need = |v: f64, room: f64| if v == 0.0 { 1.0 } else { v / (2.0 * room.clamp(1e-7, 1e-3)) };
        // Up to 8192 samples per piece between via points (a linear segment is one piece).
        let most = 8192 * path.points().len().saturating_sub(1).max(1);
        let n = (need(vg, room_g).max(need(vp, room_p)).max(need(vl, room_l)).ceil() as usize).clamp(4, most);
        let check = self.check(frame, path, n, vg / (2.0 * n as f64), vp / (2.0 * n as f64), vl / (2.0 * n as f64));
        self.certify_clear(frame, path, check)
    }

    /// `check` with the collision certificate of `path` ([`super::collision`]) added, when the
    /// plan has collision constraints.
    fn certify_clear(&mut self, frame: &StepFrame, path: &JointPath, check: Check) -> Check {
        if frame.collisions.is_empty() || !check.ok {
            return check;
        }
        let model = self.model;
        let base_at = |q: &[f64], d: &mut KinematicsData| frame.base_at(model, q, d);
        let clear =
            super::collision::certify_clear(model, &self.bounds, &frame.collisions, path, &mut self.data, &base_at);
        Check { ok: clear.ok, min_distance: Some(clear.min_distance), ..check }
    }
}

fn segment_distance(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// Plans `steps` from `q0` with the root at `base_pose` (see the module docs). An unreachable
/// step ends the plan there: `success` is false and the plan holds what was reached.
/// `progress` is called after each step with (steps done, steps).
///
/// Errors: bad input (a `q0` outside the joint limits is [`Error::JointLimit`]), and
/// [`Error::Interrupted`] when `opts.solve.interrupt` stops a solve.
pub fn plan(
    model: &Model,
    q0: &[f64],
    base_pose: &Pose,
    steps: &[Step],
    opts: &PlanOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Plan> {
    model.check_configuration(q0)?;
    // A plan keeps the limits at every instant: it cannot start outside them.
    model.check_within_limits(q0, "q0")?;
    opts.validate()?;
    let mut checker = Checker { model, bounds: SpeedBounds::new(model), opts, data: KinematicsData::new(model) };
    let mut out = Plan {
        waypoints: vec![q0.to_vec()],
        base_poses: vec![*base_pose],
        times: vec![0.0],
        segments: Vec::new(),
        metrics: PlanMetrics { feasible: true, min_sigma: f64::INFINITY, ..PlanMetrics::default() },
        success: true,
        stable: opts.stability().is_some(),
        steps_reached: 0,
        frames: Vec::new(),
    };
    let (mut q, mut base) = (q0.to_vec(), *base_pose);
    for (k, step) in steps.iter().enumerate() {
        let problem = opts.step_spec(step.targets.clone(), &step.supports, &q, &base).build(model)?;
        let goal = solve_step(&problem, &q, opts)?;
        if !goal.success {
            out.success = false;
            break;
        }
        let mut data = KinematicsData::new(model);
        data.update(model, &q, &base)?;
        let line = step.targets.first().map(|t| {
            let link = model.link_id(&t.link).expect("checked by the problem");
            let point = Point3::from(t.offset.translation.vector);
            (link, point, data.link_poses[link] * point, Point3::from(t.pose.translation.vector))
        });
        let frame = StepFrame {
            anchor: problem.anchor().copied(),
            collisions: problem.collisions().to_vec(),
            base,
            polygon: problem.stability().map(|s| s.polygon.clone()),
            line,
            loops: step
                .supports
                .iter()
                .skip(1)
                .map(|s| {
                    let link = model.link_id(&s.link).expect("checked by the problem");
                    let point = Point3::from(s.offset.translation.vector);
                    (link, point, data.link_poses[link] * point)
                })
                .collect(),
        };
        // Algorithm 13: the farthest reachable, certified point along the line, repeatedly.
        let mut vias = vec![q.clone()];
        let mut done = 0.0f64;
        let mut current = q.clone();
        let mut reached = false;
        while vias.len() <= opts.max_via_points.saturating_add(1) {
            // The goal as seen from here: the IK answer warm-started at the current via point
            // (a redundant robot has many; the nearest keeps the last segment short).
            let near = solve_step(&problem, &current, opts)?;
            let finish = if near.success { near.q } else { goal.q.clone() };
            if checker.certify_segment(&frame, &current, &finish).ok {
                vias.push(finish);
                reached = true;
                break;
            }
            let mut next = None;
            for halving in 1..=10 {
                let lambda = done + (1.0 - done) * 0.5f64.powi(halving);
                let targets: Vec<Target> =
                    step.targets.iter().map(|t| toward(model, t, &frame, &current, lambda)).collect();
                // Supports at the step's start, the solve warm-started at the last via point.
                let p = opts.step_spec(targets, &step.supports, &q, &base).build(model)?;
                let sol = solve_step(&p, &current, opts)?;
                if sol.success && checker.certify_segment(&frame, &current, &sol.q).ok {
                    next = Some((lambda, sol.q));
                    break;
                }
            }
            let Some((lambda, qv)) = next else { break };
            vias.push(qv.clone());
            current = qv;
            done = lambda;
        }
        if !reached {
            out.success = false;
            out.stable = false;
            break;
        }
        // The step's segments, timed by the minimum-jerk law within the velocity limits.
        let linear = || -> Result<Vec<JointPath>> {
            vias.windows(2).map(|w| JointPath::new(Interpolation::Linear, w.to_vec())).collect()
        };
        let pieces: Vec<JointPath> = match opts.interpolation {
            Interpolation::Linear => linear()?,
            kind => {
                // A curve the certificate cannot vouch for gives way to the certified linear
                // segments through the same via points.
                let curve = JointPath::new(kind, vias.clone())?;
                if checker.certify(&frame, &curve).ok { vec![curve] } else { linear()? }
            }
        };
        let vel = model.velocity_limits();
        let first_segment = out.segments.len();
        for path in pieces {
            let mut peak = 0.0f64;
            let mut prev = path.sample(0.0);
            for i in 1..=64 {
                let cur = path.sample(i as f64 / 64.0);
                for j in 0..cur.len() {
                    if vel[j].is_finite() && vel[j] > 0.0 {
                        peak = peak.max((cur[j] - prev[j]).abs() * 64.0 / vel[j]);
                    }
                }
                prev = cur;
            }
            let duration = (MIN_JERK_PEAK * peak).max(opts.min_segment_time);
            let start = out.segments.last().map_or(0.0, |s: &Segment| s.start + s.duration);
            out.segments.push(Segment { path, start, duration, step: k });
        }
        check_timing(&out.segments, k)?;
        out.frames.push(frame);
        let frame = out.frames.last().expect("just pushed").clone();
        // ZMP: slow the step's time law until the ZMP keeps the margin (at most 15 times).
        if let (Some(poly), Some((margin, _))) = (&frame.polygon, opts.stability()) {
            let mut z = zmp_margin(model, &out.segments[first_segment..], &frame, poly, &mut checker.data);
            for _ in 0..15 {
                if z >= margin {
                    break;
                }
                retime(&mut out.segments[first_segment..], 1.3);
                z = zmp_margin(model, &out.segments[first_segment..], &frame, poly, &mut checker.data);
            }
            // The step's ZMP margin at its final timing (met or not) joins the plan's minimum.
            out.metrics.min_zmp_margin = Some(out.metrics.min_zmp_margin.map_or(z, |m: f64| m.min(z)));
        }
        // Metrics and the final check of the interpolated motion: a curve (spline, Bezier) is
        // certified as a whole for the margin and the limits, as the linear segments were.
        for seg in &out.segments[first_segment..] {
            let n = 64;
            let check = checker.check(&frame, &seg.path, n, 0.0, 0.0, 0.0);
            let curve =
                if seg.path.kind() == Interpolation::Linear { None } else { Some(checker.certify(&frame, &seg.path)) };
            out.metrics.feasible &= check.feasible && curve.as_ref().is_none_or(|c| c.feasible);
            if frame.polygon.is_some() {
                out.metrics.min_margin =
                    Some(out.metrics.min_margin.map_or(check.min_margin, |m: f64| m.min(check.min_margin)));
                out.stable &= check.stable && curve.as_ref().is_none_or(|c| c.stable);
            }
            out.metrics.max_deviation = out.metrics.max_deviation.max(check.max_deviation);
            if !frame.collisions.is_empty() {
                let clear = checker.certify_clear(&frame, &seg.path, Check { ok: true, ..check });
                out.success &= clear.ok;
                let d = clear.min_distance.unwrap_or(f64::INFINITY);
                out.metrics.min_distance = Some(out.metrics.min_distance.map_or(d, |m: f64| m.min(d)));
            }
            if let Some((link, point, _, _)) = frame.line {
                let m = super::metrics::path_metrics_anchored(
                    model,
                    &seg.path,
                    link,
                    &point,
                    n,
                    opts.joint_precision,
                    frame.anchor.map(|a| a.link),
                    &|q, d| frame.base_at(model, q, d),
                )?;
                out.metrics.length += m.length;
                out.metrics.joint_motion += m.joint_motion;
                out.metrics.min_sigma = out.metrics.min_sigma.min(m.min_sigma);
                out.metrics.accuracy = out.metrics.accuracy.max(m.accuracy);
                out.metrics.feasible &= m.feasible;
            }
        }
        if let Some((_, _, a, b)) = frame.line {
            out.metrics.distance += (b - a).norm();
        }
        check_timing(&out.segments, k)?;
        for seg in &out.segments[first_segment..] {
            let t = seg.start + seg.duration;
            let qe = seg.path.sample(1.0);
            let be = frame.base_at(model, &qe, &mut checker.data);
            out.waypoints.push(qe);
            out.base_poses.push(be);
            out.times.push(t);
        }
        q = vias.last().expect("the goal was pushed").clone();
        base = frame.base_at(model, &q, &mut checker.data);
        out.steps_reached = k + 1;
        progress(k + 1, steps.len());
    }
    if out.metrics.min_sigma.is_infinite() {
        out.metrics.min_sigma = 0.0;
    }
    out.stable &= out.success;
    // Success means every step reached, every checked sample within the joint limits, and the
    // margin held at every instant when stability was asked for.
    out.success &= out.metrics.feasible && (opts.stability().is_none() || out.stable);
    Ok(out)
}

/// `target` moved a fraction `lambda` of the way from where its point is at `current` (with the
/// step's base) to its goal: position along the straight line (Eq. 7.13), rotation by slerp.
fn toward(model: &Model, target: &Target, frame: &StepFrame, current: &[f64], lambda: f64) -> Target {
    let mut data = KinematicsData::new(model);
    let base = frame.base_at(model, current, &mut data);
    data.update_unchecked(model, current, &base);
    let link = model.link_id(&target.link).expect("checked by the problem");
    let now = data.link_poses[link] * target.offset;
    let (start, goal) = match frame.line {
        Some((l, _, a, _)) if l == link => (a.coords, target.pose.translation.vector),
        _ => (now.translation.vector, target.pose.translation.vector),
    };
    let p = start + (goal - start) * lambda;
    let r = now.rotation.slerp(&target.pose.rotation, lambda);
    Target { pose: Pose::from_parts(p.into(), r), ..target.clone() }
}

/// Scales the durations of `segments` by `factor`, keeping them back to back.
fn retime(segments: &mut [Segment], factor: f64) {
    let mut t = segments.first().map_or(0.0, |s| s.start);
    for s in segments {
        s.start = t;
        s.duration *= factor;
        t += s.duration;
    }
}

/// The smallest signed distance of the ZMP (cart-table model: `zmp = c - h/g c''` in the
/// polygon's plane, `h` the CoM height above the contacts) to the polygon boundary along the
/// timed `segments`, from 40 samples per segment and central differences.
fn zmp_margin(
    model: &Model,
    segments: &[Segment],
    frame: &StepFrame,
    poly: &SupportPolygon,
    data: &mut KinematicsData,
) -> f64 {
    let up = -poly.gravity.into_inner();
    let ground = frame.anchor.map_or(0.0, |a| a.world.translation.vector.dot(&up));
    let mut com_at = |seg: &Segment, t: f64| -> Point3<f64> {
        let q = seg.path.sample(min_jerk(((t - seg.start) / seg.duration).clamp(0.0, 1.0)));
        let base = frame.base_at(model, &q, data);
        data.update_unchecked(model, &q, &base);
        data.com(model).unwrap_or(Point3::origin())
    };
    let mut worst = f64::INFINITY;
    for seg in segments {
        let dt = seg.duration / 400.0;
        for k in 0..=40 {
            let t = seg.start + seg.duration * k as f64 / 40.0;
            let (a, c, b) = (com_at(seg, t - dt), com_at(seg, t), com_at(seg, t + dt));
            let acc = (a.coords + b.coords - 2.0 * c.coords) / (dt * dt);
            let h = c.coords.dot(&up) - ground;
            let zmp = Point3::from(c.coords - (acc - up * acc.dot(&up)) * (h / G));
            worst = worst.min(poly.signed_distance(&poly.project(&zmp)));
        }
    }
    worst
}

/// One IK solve of the planner; an interrupted solve ends the plan.
fn solve_step(problem: &Problem<'_>, q0: &[f64], opts: &PlanOptions) -> Result<crate::solve::Solution> {
    let sol = solve_from(problem, q0, &opts.solve, std::time::Instant::now())?;
    if sol.status == crate::solve::Status::Interrupted {
        return Err(Error::Interrupted);
    }
    Ok(sol)
}
