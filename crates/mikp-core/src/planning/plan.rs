//! Plans through a sequence of steps (seed chapter 7): the IK answer of each step, stable via
//! points between consecutive postures (Algorithm 13, with certified segments), one continuous
//! path through them, its time-optimal parameterisation within the joint velocity and
//! acceleration limits and the ZMP (cart-table model, seed 6.4.3), see [`super::trajectory`].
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
//! With stability, when the ZMP makes the timed motion more than `CENTRING_TRIGGER` times as
//! long as the same path without it, the via points are searched a second time with their
//! ground-projected CoM held near its start (`search`), and the shorter motion is kept.
//!
//! # The path through the via points
//! With [`Interpolation::Smooth`] (the default) the plan's via points are joined by one natural
//! cubic spline (continuous velocity and acceleration) across steps, which stops only at the
//! end, at each step's goal with `stop_at_steps`, and where the supports change. Each piece of
//! the spline between two via points is certified like a linear segment, with the bound on its
//! joint speeds of [`JointPath::speed_bound`], for the margin, the deviation and the drift of
//! the supports, and its Bezier control points (which hold it) must be within the joint limits.
//! A piece that fails is replaced by the certified linear segment between its via points, with
//! a stop at both ends, and the spline is rebuilt on either side of it; so every property the
//! via points were certified for holds on the whole motion. With [`Smoothing::MinJerk`] the
//! spline's knots are those, of a family, whose timed motion has the least jerk of the jerk
//! point ([`super::shape`]). With the other interpolations,
//! `linear` stops at every via point; cubic spline and Bezier plans shape one curve per step,
//! certified as a whole (or replaced by the linear segments through the same via points, as
//! its [`Segment::path`] says) and stop at each step's goal.
//!
//! # Time law
//! [`Timing::Optimal`] (the default) gives each segment its smoothed time-optimal law
//! ([`super::timing`], [`super::trajectory`]); [`Timing::MinJerkSegments`] the rest-to-rest
//! minimum-jerk law of each segment within the velocity limits, slowed until the ZMP keeps the
//! margin (at most 15 times by 1.3). `speed` then slows the whole motion uniformly (velocities
//! times `speed`, accelerations times `speed^2`) and `duration` stretches it to a given time.

use super::certify::{Allowance, SpeedBounds};
use super::interpolate::{Interpolation, JointPath, chord_breaks};
use super::shape::{KNOT_FAMILY, Knots, MIN_JERK_SLACK, Smoothing, jerk_integral, state_in};
use super::trajectory::{Law, State, StepFrame, Timer, Verdict};
use crate::error::{Error, Result};
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use crate::problem::{ConstraintSpec, SolveOptions, Spec, Support, Target};
use crate::solve::{FirstStart, Problem, solve_from, solve_staged};
use crate::stability::{ComCentring, SupportPolygon};
use nalgebra::{Point3, Vector2, Vector3};
use std::sync::Arc;

pub use super::trajectory::Segment;

/// Joint acceleration limit \[rad/s^2 or m/s^2\] of every joint when none is given (URDF has
/// no acceleration limits).
pub const DEFAULT_MAX_ACCELERATION: f64 = 10.0;

/// Sampling period of a plan's exports (`Plan.to_npz`, `Plan.to_csv`) \[s\]: 1 kHz.
pub const EXPORT_PERIOD: f64 = 0.001;

/// Extra stability margin \[m\] the planner first asks of the IK answers of via points up to
/// 90 % of a step's way (and of the step's goal as seen from the last via point), falling back
/// to the plan's margin where that fails: a via point whose ground-projected CoM sits on the
/// margin's boundary leaves the ZMP no room, and the timed motion must all but stop there.
pub const ZMP_ROOM: f64 = 0.003;

/// The fraction of a step's way up to which via points are first asked for [`ZMP_ROOM`] and
/// [`LIMIT_ROOM`] (and, in the CoM-aware search, keep their GCoM near its start).
const ROOM_UNTIL: f64 = 0.9;

/// How much longer than without it the ZMP must make a motion for the planner to search for
/// a CoM-aware path as well.
const CENTRING_TRIGGER: f64 = 1.1;

/// Room \[rad or m\] the planner first asks the IK answers of via points of a plan with
/// stability (as for [`ZMP_ROOM`]) to keep from the joint limits, on every joint whose range is wider than four
/// times that, falling back to the limits themselves where that fails: the natural spline
/// through via points on a limit leaves it between them (it overshoots), and a piece of the
/// spline that leaves the limits gives way to a linear segment with a stop at both ends.
pub const LIMIT_ROOM: f64 = 0.01;

/// The joint limits of `model` less [`LIMIT_ROOM`] on every joint whose range is wider than
/// four times that.
fn limits_with_room(model: &Model) -> (Vec<f64>, Vec<f64>) {
    model
        .lower()
        .iter()
        .zip(model.upper())
        .map(|(&lo, &hi)| if hi - lo > 4.0 * LIMIT_ROOM { (lo + LIMIT_ROOM, hi - LIMIT_ROOM) } else { (lo, hi) })
        .unzip()
}

/// One step of a plan: targets to reach with some links kept in place.
#[derive(Debug, Clone)]
pub struct Step {
    /// The targets of the step.
    pub targets: Vec<Target>,
    /// The supports of the step (their poses at the step's start are kept).
    pub supports: Vec<Support>,
}

/// How a plan's motion is timed (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// Time-optimal within the velocity and acceleration limits and the ZMP (TOPP-RA), smoothed.
    Optimal,
    /// Each segment rest to rest by the minimum-jerk law (for comparison).
    MinJerkSegments,
}

impl Timing {
    /// The name the timing is selected by (`optimal`, `min_jerk_segments`).
    pub fn name(self) -> &'static str {
        match self {
            Timing::Optimal => "optimal",
            Timing::MinJerkSegments => "min_jerk_segments",
        }
    }
}

impl std::str::FromStr for Timing {
    type Err = Error;

    /// Parses a [`Timing::name`].
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "optimal" => Ok(Timing::Optimal),
            "min_jerk_segments" => Ok(Timing::MinJerkSegments),
            other => {
                Err(Error::bad_argument("timing", format!("must be 'optimal' or 'min_jerk_segments', got '{other}'")))
            }
        }
    }
}

/// Options of a plan.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// Interpolation between via points (default smooth: the natural cubic spline).
    pub interpolation: Interpolation,
    /// Largest distance of the first target point from the straight line \[m\] (default 0.005).
    pub max_deviation: f64,
    /// Joint precision for the accuracy metric \[rad\] (default 0.001).
    pub joint_precision: f64,
    /// The constraints of every step's solves (default none). A
    /// [`ConstraintSpec::Stability`] is also kept, and certified, at every instant of the motion.
    pub constraints: Vec<ConstraintSpec>,
    /// Options of the IK solves (default [`SolveOptions`]'s with no restarts: each via point's
    /// solve is warm-started at the last one so that the segment stays short, and many of them
    /// are expected to fail, with room from the limits first, before the plan takes a shorter
    /// step; a restart's answer would be far away, and every failing attempt would pay the
    /// whole restart budget; and without minimal motion: on the NAO's demos, the via points of
    /// the arm alone sit near its joint limits, where the spline's pieces give way to linear
    /// ones that stop, so the reach plan stopped 6 times and took 3.8 s instead of 3.0 s, and
    /// the raise-hand 0.88 s instead of 0.32 s). With
    /// [`SolveOptions::minimal_motion`] set, a step's goal is solved by its stages and its via
    /// points keep the joints that stage held.
    pub solve: SolveOptions,
    /// Largest number of via points per step (default 64).
    pub max_via_points: usize,
    /// Shortest segment duration of the minimum-jerk timing \[s\] (default 0.05).
    pub min_segment_time: f64,
    /// Largest drift \[m\] of a further support between via points (default 1e-4): linear joint
    /// interpolation between two postures that close a kinematic loop (both feet down) opens it
    /// at second order, and segments are shortened until the drift stays below this.
    pub support_tolerance: f64,
    /// The time law (default optimal).
    pub timing: Timing,
    /// Fraction of the fastest motion, in `(0, 1]` (default 1): velocities scale with it,
    /// accelerations with its square.
    pub speed: f64,
    /// Total duration to stretch the motion to \[s\] (default none); it must not be shorter
    /// than the fastest motion within the limits, and takes the place of `speed`.
    pub duration: Option<f64>,
    /// Joint acceleration limits: empty (default) for [`DEFAULT_MAX_ACCELERATION`] on every
    /// joint, one value for all joints, or one per joint.
    pub max_acceleration: Vec<f64>,
    /// Stop at each step's goal (default false: the motion runs through them).
    pub stop_at_steps: bool,
    /// With stability, keep the ZMP `margin` inside the support polygon in the timing (default
    /// true); false times the motion within the joint limits only (the ground-projected CoM's
    /// margin is still certified), for comparisons, on the nearest via points (without the
    /// CoM-aware search that the ZMP may call for, see [`plan`]).
    pub zmp: bool,
    /// How the smooth path is shaped through the via points (default [`Smoothing::Through`];
    /// [`Smoothing::MinJerk`] lowers the jerk integral of the jerk point, see
    /// [`super::shape`]). Only the smooth interpolation is shaped.
    pub smoothing: Smoothing,
    /// The link whose point's jerk is measured ([`PlanMetrics::jerk`]) and, with
    /// [`Smoothing::MinJerk`], lowered: `None` (default) for the first step's first target
    /// point; a link for its origin, or the first target's point when it is on that link.
    pub jerk_link: Option<String>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            interpolation: Interpolation::Smooth,
            max_deviation: 0.005,
            joint_precision: 0.001,
            constraints: Vec::new(),
            solve: SolveOptions { restarts: 0, minimal_motion: false, ..SolveOptions::default() },
            max_via_points: 64,
            min_segment_time: 0.05,
            support_tolerance: 1e-4,
            timing: Timing::Optimal,
            speed: 1.0,
            duration: None,
            max_acceleration: Vec::new(),
            stop_at_steps: false,
            zmp: true,
            smoothing: Smoothing::Through,
            jerk_link: None,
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
    /// `joint_precision >= 0`, positive `min_segment_time`, `speed` in `(0, 1]`, a positive
    /// finite `duration`, positive (not NaN) accelerations, valid solve options and constraints.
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
        if !(self.speed > 0.0 && self.speed <= 1.0) {
            return Err(Error::bad_argument(
                "speed",
                format!("must be in (0, 1] (a fraction of the limits), got {}", self.speed),
            ));
        }
        if let Some(d) = self.duration {
            positive(d, "duration")?;
        }
        if let Some(a) = self.max_acceleration.iter().find(|a| !(**a > 0.0)) {
            return Err(Error::bad_argument("max_acceleration", format!("must be positive, got {a}")));
        }
        self.solve.validate()?;
        self.constraints.iter().try_for_each(ConstraintSpec::validate)
    }

    /// The acceleration limit of every joint of `model`.
    ///
    /// Errors: [`Error::DimensionMismatch`] when `max_acceleration` holds neither 0, 1 nor
    /// `dof` values.
    pub fn acceleration_limits(&self, model: &Model) -> Result<Vec<f64>> {
        let dof = model.dof();
        match self.max_acceleration.len() {
            0 => Ok(vec![DEFAULT_MAX_ACCELERATION; dof]),
            1 => Ok(vec![self.max_acceleration[0]; dof]),
            n if n == dof => Ok(self.max_acceleration.clone()),
            n => Err(Error::DimensionMismatch {
                what: "max_acceleration".into(),
                expected: format!("one value or {dof} (one per joint)"),
                found: format!("{n}"),
            }),
        }
    }

    /// These options with [`ZMP_ROOM`] more stability margin for the IK solves of via points
    /// (`None` without stability).
    fn with_room(&self) -> Option<PlanOptions> {
        self.stability()?;
        let constraints = self
            .constraints
            .iter()
            .map(|c| match c {
                ConstraintSpec::Stability(s) => {
                    ConstraintSpec::Stability(crate::problem::Stability { margin: s.margin + ZMP_ROOM, ..*s })
                }
                other => other.clone(),
            })
            .collect();
        Some(PlanOptions { constraints, ..self.clone() })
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

/// Metrics of a whole plan (seed 7.1 along every segment, plus stability, the ZMP and the
/// limits of the timed motion).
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
    /// With collision constraints: a certified lower bound on the smallest distance over their
    /// pairs at every instant of the motion \[m\] (pairs beyond 0.25 m count as 0.25 m away);
    /// a successful plan keeps at least half of each constraint's margin at every instant
    /// ([`super::collision::MARGIN_FRACTION`]).
    pub min_distance: Option<f64>,
    /// Smallest ZMP margin of the timed plan \[m\] (when stability was asked for).
    pub min_zmp_margin: Option<f64>,
    /// Smallest singular value of the target point's position Jacobian along the plan.
    pub min_sigma: f64,
    /// Largest deviation of the target point from its straight line \[m\].
    pub max_deviation: f64,
    /// The aggregated deviation of the target point's path from its straight line \[m\]: the
    /// errors the joint precision propagates to at every via point after the start (Eq.
    /// 7.10-7.11), summed, plus `max_deviation` (see [`super::metrics`]).
    pub accuracy: f64,
    /// Whether every sample is within the joint limits.
    pub feasible: bool,
    /// Largest joint speed as a fraction of its velocity limit, at the dense checks.
    pub max_velocity_ratio: f64,
    /// Largest joint acceleration as a fraction of its limit, at the dense checks.
    pub max_acceleration_ratio: f64,
    /// Integral over the motion of the squared Cartesian jerk of the jerk point (the point of
    /// [`PlanOptions::jerk_link`], by default the first step's first target point),
    /// `int |d^3 p / dt^3|^2 dt` \[m^2/s^5\] (the seed's minimum-jerk criterion, Eq.
    /// 6.34-6.39), by finite differences of the point's world positions sampled every
    /// [`JERK_STEP`](super::JERK_STEP) (or 1/2000 of the motion when shorter); 0 without a target.
    pub jerk: f64,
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
    /// The timed segments, each from rest to rest.
    pub segments: Vec<Segment>,
    /// Metrics.
    pub metrics: PlanMetrics,
    /// Every step's goal was reached, every checked sample is within the joint limits, when
    /// stability was asked for the plan is [`Plan::stable`], and with the optimal timing every
    /// checked instant keeps the velocity and acceleration limits and the ZMP margin.
    pub success: bool,
    /// Stability was asked for and holds at every instant (certified, see the module docs).
    pub stable: bool,
    /// Steps reached.
    pub steps_reached: usize,
    /// The joint velocity limits the motion was timed with (`inf`: none).
    pub velocity_limits: Vec<f64>,
    /// The joint acceleration limits the motion was timed with.
    pub acceleration_limits: Vec<f64>,
    frames: Vec<StepFrame>,
}

impl Plan {
    /// Total duration \[s\].
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The times \[s\] at which the motion is at rest: the start, the end of each segment
    /// (see the module docs for where the motion stops).
    pub fn stops(&self) -> Vec<f64> {
        std::iter::once(0.0).chain(self.segments.iter().map(|s| s.start + s.duration)).collect()
    }

    /// The configuration and base pose at time `t` (clamped into the plan).
    pub fn sample(&self, model: &Model, t: f64) -> (Vec<f64>, Pose) {
        let s = self.state(model, t, &mut KinematicsData::new(model));
        (s.q, s.base)
    }

    fn timer<'a>(&'a self, model: &'a Model) -> Timer<'a> {
        Timer {
            model,
            frames: &self.frames,
            velocity: self.velocity_limits.clone(),
            acceleration: self.acceleration_limits.clone(),
            margin: None,
        }
    }

    /// Configuration, joint velocities and accelerations and base pose at time `t` (clamped
    /// into the plan), with `data` as scratch space.
    pub fn state(&self, model: &Model, t: f64, data: &mut KinematicsData) -> State {
        state_in(&self.timer(model), &self.segments, t, data).unwrap_or_else(|| State {
            q: self.waypoints[0].clone(),
            qd: vec![0.0; model.dof()],
            qdd: vec![0.0; model.dof()],
            base: self.base_poses[0],
        })
    }

    /// [`Plan::sample`] into `q`, with `data` as scratch space; returns the base pose.
    fn sample_into(&self, model: &Model, t: f64, q: &mut [f64], data: &mut KinematicsData) -> Pose {
        let s = self.state(model, t, data);
        q.copy_from_slice(&s.q);
        s.base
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

    /// The motion sampled every `dt` seconds from 0, its end included (the last interval may
    /// be shorter): the times, then configurations, joint velocities and accelerations
    /// (row-major, `dof` values per sample) and base poses.
    ///
    /// Errors: [`Error::BadArgument`] when `dt` is not positive and finite,
    /// [`Error::Allocation`] when the samples do not fit in memory.
    #[allow(clippy::type_complexity)]
    pub fn at_rate(&self, model: &Model, dt: f64) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<Pose>)> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::bad_argument("dt", format!("must be positive and finite, got {dt}")));
        }
        let steps = (self.duration() / dt).ceil();
        let m = if steps.is_finite() && steps < 1e15 { steps as u128 + 1 } else { u128::MAX };
        let dof = model.dof() as u128;
        let what = "dt (samples of the plan)";
        let (mut ts, mut bases) = (crate::buffer::with_capacity(what, m)?, crate::buffer::with_capacity(what, m)?);
        let mut qs = crate::buffer::with_capacity(what, m.saturating_mul(dof))?;
        let mut qds = crate::buffer::with_capacity(what, m.saturating_mul(dof))?;
        let mut qdds = crate::buffer::with_capacity(what, m.saturating_mul(dof))?;
        let mut data = KinematicsData::new(model);
        for k in 0..m as usize {
            let t = (k as f64 * dt).min(self.duration());
            let s = self.state(model, t, &mut data);
            ts.push(t);
            qs.extend_from_slice(&s.q);
            qds.extend_from_slice(&s.qd);
            qdds.extend_from_slice(&s.qdd);
            bases.push(s.base);
        }
        Ok((ts, qs, qds, qdds, bases))
    }
}

impl Plan {
    /// The motion sampled every `dt` seconds ([`Plan::at_rate`]) as CSV text: a header
    /// `t,q:<joint>...,qd:<joint>...,qdd:<joint>...,base_x,base_y,base_z,base_qx,base_qy,base_qz,base_qw`
    /// (joints in configuration order, the root's world position \[m\] and orientation as a unit
    /// quaternion), then one row per sample, every value in the shortest form that reads back
    /// to the same f64.
    ///
    /// Errors: as [`Plan::at_rate`].
    pub fn to_csv(&self, model: &Model, dt: f64) -> Result<String> {
        use std::fmt::Write;
        let (ts, qs, qds, qdds, bases) = self.at_rate(model, dt)?;
        let names = model.joint_names();
        let mut out = String::from("t");
        for prefix in ["q", "qd", "qdd"] {
            names.iter().for_each(|n| write!(out, ",{prefix}:{n}").expect("writing to a String"));
        }
        out.push_str(",base_x,base_y,base_z,base_qx,base_qy,base_qz,base_qw\n");
        let dof = model.dof();
        for (k, t) in ts.iter().enumerate() {
            write!(out, "{t}").expect("writing to a String");
            for values in [&qs, &qds, &qdds] {
                values[k * dof..(k + 1) * dof].iter().for_each(|v| write!(out, ",{v}").expect("writing to a String"));
            }
            let (p, r) = (bases[k].translation.vector, bases[k].rotation);
            for v in [p.x, p.y, p.z, r.i, r.j, r.k, r.w] {
                write!(out, ",{v}").expect("writing to a String");
            }
            out.push('\n');
        }
        Ok(out)
    }
}

/// The minimum-jerk time law `s(u) = 10 u^3 - 15 u^4 + 6 u^5` (seed Eq. 6.34-6.36).
pub fn min_jerk(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

/// Peak of `ds/du` of the minimum-jerk law.
const MIN_JERK_PEAK: f64 = 1.875;

/// The error of a motion whose time does not fit in f64: a velocity limit so small (1e-310
/// rad/s) or a `min_segment_time` so large that it would last beyond f64 is an error, never an
/// infinite duration whose samples are NaN.
fn untimeable(step: usize) -> Error {
    Error::bad_argument(
        &format!("step {step}"),
        format!(
            "cannot be timed: within the velocity limits and min_segment_time its motion would last longer than {:e} s",
            f64::MAX
        ),
    )
}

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
    /// With collision constraints: the certified lower bound on the distance along the path.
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
    /// speeds and, where the path has one, [`JointPath::accel_bound`] as the joint
    /// accelerations (the second-order allowance of [`super::certify`]): the sample spacing is
    /// chosen so that the allowances fit in half of what the end points leave (at most 8192
    /// samples per piece).
    fn certify(&mut self, frame: &StepFrame, path: &JointPath) -> Check {
        let dq = path.speed_bound();
        let ddq = path.accel_bound();
        let at_ends = self.check(frame, path, 1, 0.0, 0.0, 0.0);
        if !at_ends.ok {
            return Check { stable: false, ..at_ends }; // not certified
        }
        let bounds = &self.bounds;
        let second = |f: &dyn Fn(&[f64]) -> f64| ddq.as_deref().map_or(f64::INFINITY, f);
        let none = Allowance { speed: 0.0, accel: 0.0 };
        let required = self.opts.stability().map_or(0.0, |s| s.0);
        let ground = match frame.polygon {
            Some(_) => Allowance { speed: bounds.com_speed(&dq), accel: second(&|a| bounds.com_accel(&dq, a)) },
            None => none,
        };
        let point = |l: usize, p: &Point3<f64>| Allowance {
            speed: bounds.point_speed(l, p, &dq),
            accel: second(&|a| bounds.point_accel(l, p, &dq, a)),
        };
        let line = frame.line.as_ref().map_or(none, |(l, p, _, _)| point(*l, p));
        let loops = frame
            .loops
            .iter()
            .map(|(l, p, _)| point(*l, p))
            .fold(none, |a, b| Allowance { speed: a.speed.max(b.speed), accel: a.accel.max(b.accel) });
        let room_g = if frame.polygon.is_some() { 0.5 * (at_ends.min_margin - required) } else { f64::INFINITY };
        let room_p =
            if frame.line.is_some() { 0.5 * (self.opts.max_deviation - at_ends.max_deviation) } else { f64::INFINITY };
        let room_l = 0.5 * (self.opts.support_tolerance - at_ends.max_drift);
        let need = |a: &Allowance, room: f64| {
            if a.speed == 0.0 || a.accel == 0.0 { 1.0 } else { a.intervals(room.clamp(1e-7, 1e-3)) }
        };
        // Up to 8192 samples per piece between via points (a linear segment is one piece).
        let most = 8192 * path.points().len().saturating_sub(1).max(1);
        let n =
            (need(&ground, room_g).max(need(&line, room_p)).max(need(&loops, room_l)).ceil() as usize).clamp(4, most);
        let check = self.check(frame, path, n, ground.at(n), line.at(n), loops.at(n));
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
/// Errors: bad input (a `q0` outside the joint limits is [`Error::JointLimit`], a `duration`
/// shorter than the fastest motion is [`Error::BadArgument`]), and [`Error::Interrupted`] when
/// `opts.solve.interrupt` stops a solve.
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
    let acceleration_limits = opts.acceleration_limits(model)?;
    let jerk_link = opts.jerk_link.as_deref().map(|l| model.link_id(l)).transpose()?;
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
        velocity_limits: model.velocity_limits(),
        acceleration_limits,
        frames: Vec::new(),
    };
    let mut vias = search(&mut checker, q0, base_pose, steps, false, progress)?;
    // The jerk point: on `jerk_link` (the first target's point when it is on that link, else
    // the origin), by default the first step's first target point.
    let first = vias.frames.first().and_then(|f| f.line).map(|(l, p, _, _)| (l, p));
    let jerk_point = match jerk_link {
        Some(l) => Some((l, first.filter(|f| f.0 == l).map_or(Point3::origin(), |f| f.1))),
        None => first,
    };
    let margin = opts.stability().map(|s| s.0).filter(|_| opts.zmp);
    let mut data = KinematicsData::new(model);
    let paths = geometry(&mut checker, &vias.frames, &vias.points, steps, KNOT_FAMILY[0], jerk_point)?;
    // The paths again for the CoM-aware search's trigger, only where it may run.
    let retry = (margin.is_some() && opts.timing == Timing::Optimal && vias.complete).then(|| paths.clone());
    let mut segments =
        time_paths(&Timer::new(model, &vias.frames, &out.acceleration_limits, margin), paths, opts, &mut data)?;
    // A CoM-aware path: when the ZMP lengthens the motion by more than `CENTRING_TRIGGER`, the
    // via points are searched again with their GCoM kept near its start (see `search`), and
    // the faster of the two timed motions is kept (both are certified the same way).
    if let Some(paths) = retry {
        let with_zmp: f64 = segments.iter().map(|s| s.duration).sum();
        // The second search is optional: an error in it (other than an interrupt) keeps the
        // nearest path.
        let centred = || -> Result<Option<(Vias, Vec<Segment>)>> {
            let free = time_paths(
                &Timer { margin: None, ..Timer::new(model, &vias.frames, &out.acceleration_limits, margin) },
                paths,
                opts,
                &mut data,
            )?;
            if with_zmp <= CENTRING_TRIGGER * free.iter().map(|s| s.duration).sum::<f64>() {
                return Ok(None);
            }
            let centred = search(&mut checker, q0, base_pose, steps, true, &mut |_, _| {})?;
            if !centred.complete {
                return Ok(None);
            }
            let paths = geometry(&mut checker, &centred.frames, &centred.points, steps, KNOT_FAMILY[0], jerk_point)?;
            let timed = time_paths(
                &Timer::new(model, &centred.frames, &out.acceleration_limits, margin),
                paths,
                opts,
                &mut data,
            )?;
            Ok((timed.iter().map(|s| s.duration).sum::<f64>() < with_zmp).then_some((centred, timed)))
        };
        match centred() {
            Ok(Some(kept)) => (vias, segments) = kept,
            Err(Error::Interrupted) => return Err(Error::Interrupted),
            Ok(None) | Err(_) => {}
        }
    }
    out.success = vias.complete;
    out.stable &= vias.complete;
    out.steps_reached = vias.frames.len();
    out.metrics.distance = vias.distance;
    out.frames = vias.frames;
    let step_vias = vias.points;
    let timer = Timer::new(model, &out.frames, &out.acceleration_limits, margin);
    // speed and duration: one uniform stretch of the whole motion.
    let total: f64 = segments.iter().map(|s| s.duration).sum();
    let factor = match opts.duration {
        Some(d) if total > 0.0 && d < total * (1.0 - 1e-12) => {
            return Err(Error::bad_argument(
                "duration",
                format!("is shorter than the fastest motion within the limits, {total} s, got {d} s"),
            ));
        }
        Some(d) if total > 0.0 => d / total,
        _ => 1.0 / opts.speed,
    };
    stretch_all(&mut segments, factor)?;
    // Minimum jerk: the knots of the smallest jerk integral at one duration: the plain
    // spline's (or `duration`), or, when no candidate is that fast and no duration was asked,
    // the least one within `MIN_JERK_SLACK` at which one is (see `shape`'s module docs).
    if let Some((link, point)) = jerk_point
        .filter(|_| opts.smoothing == Smoothing::MinJerk && opts.interpolation == Interpolation::Smooth && total > 0.0)
    {
        let plain = total * factor;
        let mut candidates = Vec::with_capacity(KNOT_FAMILY.len() - 1);
        for knots in &KNOT_FAMILY[1..] {
            let paths = geometry(&mut checker, &out.frames, &step_vias, steps, *knots, jerk_point)?;
            let candidate = time_paths(&timer, paths, opts, &mut data)?;
            let fastest: f64 = candidate.iter().map(|s| s.duration).sum();
            if fastest > 0.0 && fastest.is_finite() {
                candidates.push((fastest * factor, candidate));
            }
        }
        let duration = match opts.duration {
            Some(_) => plain,
            None => candidates
                .iter()
                .map(|(fastest, _)| fastest.max(plain))
                .filter(|d| *d <= plain * (1.0 + MIN_JERK_SLACK))
                .fold(f64::INFINITY, f64::min)
                .min(plain * (1.0 + MIN_JERK_SLACK)),
        };
        let mut best: Option<(f64, Vec<Segment>)> = None;
        for (fastest, mut candidate) in candidates {
            if fastest > duration * (1.0 + 1e-12) {
                continue;
            }
            stretch_all(&mut candidate, duration * factor / fastest)?;
            let jerk = jerk_integral(model, &timer, &candidate, link, &point);
            if best.as_ref().is_none_or(|(b, _)| jerk < *b) {
                best = Some((jerk, candidate));
            }
        }
        if let Some((jerk, candidate)) = best {
            // The plain spline at that duration competes too; when it wins, it keeps its own.
            let mut slowed = segments.clone();
            stretch_all(&mut slowed, duration / plain)?;
            if jerk < jerk_integral(model, &timer, &slowed, link, &point) {
                segments = candidate;
            }
        }
    }
    let mut zmp_ok = true;
    for seg in &segments {
        let Verdict { velocity, acceleration, zmp, .. } = timer.check(seg, &mut data);
        let m = &mut out.metrics;
        m.max_velocity_ratio = m.max_velocity_ratio.max(velocity);
        m.max_acceleration_ratio = m.max_acceleration_ratio.max(acceleration);
        if let Some(margin) = timer.margin.filter(|_| seg.steps.iter().any(|&k| out.frames[k].polygon.is_some())) {
            m.min_zmp_margin = Some(m.min_zmp_margin.map_or(zmp, |z: f64| z.min(zmp)));
            zmp_ok &= zmp >= margin - 1e-9;
        }
    }
    // Metrics and the final check of each piece of the motion.
    for seg in &segments {
        let parts = parts(seg);
        let count = parts.len();
        for (i, (part, k)) in parts.into_iter().enumerate() {
            let frame = &out.frames[k];
            let check = if part.kind() == Interpolation::Linear {
                checker.check(frame, &part, 64, 0.0, 0.0, 0.0)
            } else {
                checker.certify(frame, &part)
            };
            out.metrics.feasible &= check.feasible && within_limits(model, &part);
            if frame.polygon.is_some() {
                out.metrics.min_margin =
                    Some(out.metrics.min_margin.map_or(check.min_margin, |m: f64| m.min(check.min_margin)));
                out.stable &= check.stable;
            }
            out.metrics.max_deviation = out.metrics.max_deviation.max(check.max_deviation);
            if !frame.collisions.is_empty() {
                // A certified piece carries its collision certificate; a straight one gets it here.
                let clear = match check.min_distance {
                    Some(_) => check,
                    None => checker.certify_clear(frame, &part, Check { ok: true, ..check }),
                };
                out.success &= clear.ok;
                let d = clear.min_distance.unwrap_or(f64::INFINITY);
                out.metrics.min_distance = Some(out.metrics.min_distance.map_or(d, |m: f64| m.min(d)));
            }
            let qe = part.sample(1.0);
            if let Some((link, point, _, _)) = frame.line {
                let m = super::metrics::path_metrics_anchored(
                    model,
                    &part,
                    std::slice::from_ref(&qe),
                    link,
                    &point,
                    64,
                    opts.joint_precision,
                    frame.anchor.map(|a| a.link),
                    &|q, d| frame.base_at(model, q, d),
                )?;
                out.metrics.length += m.length;
                out.metrics.joint_motion += m.joint_motion;
                out.metrics.min_sigma = out.metrics.min_sigma.min(m.min_sigma);
                out.metrics.accuracy += m.propagated;
                out.metrics.feasible &= m.feasible;
            }
            out.base_poses.push(frame.base_at(model, &qe, &mut checker.data));
            out.waypoints.push(qe);
            let t = if i + 1 == count { seg.duration } else { seg.time_of(seg.path.breaks()[i + 1]) };
            out.times.push(seg.start + t);
        }
    }
    out.segments = segments;
    if let Some((link, point)) = jerk_point {
        out.metrics.jerk = jerk_integral(model, &timer, &out.segments, link, &point);
    }
    if out.metrics.min_sigma.is_infinite() {
        out.metrics.min_sigma = 0.0;
    }
    out.metrics.accuracy += out.metrics.max_deviation;
    out.stable &= out.success;
    // Success means every step reached, every checked sample within the joint limits, and the
    // margin held at every instant when stability was asked for; with the optimal timing, the
    // velocity, acceleration and ZMP limits at every checked instant.
    let timed = opts.timing != Timing::Optimal
        || (out.metrics.max_velocity_ratio <= 1.0 + 1e-9 && out.metrics.max_acceleration_ratio <= 1.0 + 1e-9 && zmp_ok);
    out.success &= out.metrics.feasible && (opts.stability().is_none() || out.stable) && timed;
    Ok(out)
}

/// The via points of a plan's steps (Algorithm 13) and the frames their pieces are checked in.
struct Vias {
    /// One frame per step reached.
    frames: Vec<StepFrame>,
    /// Per step reached: its via points, from its start to its goal.
    points: Vec<Vec<Vec<f64>>>,
    /// Every step was reached.
    complete: bool,
    /// Sum over the steps reached of the first target's start-to-goal distance \[m\] (Eq. 7.1).
    distance: f64,
}

/// Algorithm 13 for every step in turn from `q0`: the farthest reachable, certified point
/// along the first target's line, repeatedly, until the step's goal. With `centring` (and
/// stability), the IK solves of the via points up to [`ROOM_UNTIL`] of the way (and of the goal
/// as seen from them) also draw the GCoM to where it was at the step's start ([`ComCentring`]
/// with its default weight), every halving of the way asked first with room from the joint
/// limits and only then without; beyond [`ROOM_UNTIL`] they are the nearest answers, so that
/// the way into a goal that needs the GCoM elsewhere stays continuous (the term's optimum
/// jumps where the room from the limits ends).
fn search(
    checker: &mut Checker<'_>,
    q0: &[f64],
    base_pose: &Pose,
    steps: &[Step],
    centring: bool,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vias> {
    let (model, opts) = (checker.model, checker.opts);
    let (mut q, mut base) = (q0.to_vec(), *base_pose);
    let mut out = Vias { frames: Vec::new(), points: Vec::new(), complete: true, distance: 0.0 };
    // The via points' solves: one stage, on the joints the goal's stage left free ([`bounded`]).
    let via = PlanOptions { solve: SolveOptions { minimal_motion: false, ..opts.solve.clone() }, ..opts.clone() };
    let roomy = via.with_room();
    let roomy_limits = limits_with_room(model);
    // The IK attempts of a via point, most room first: with stability, for the ZMP and from the
    // joint limits, then from the joint limits alone; last (first and only without stability:
    // the step's goal is then its solve) none.
    let attempts: Vec<(&PlanOptions, bool)> =
        roomy.iter().flat_map(|r| [(r, true), (&via, true)]).chain([(&via, false)]).collect();
    for (k, step) in steps.iter().enumerate() {
        let problem = opts.step_spec(step.targets.clone(), &step.supports, &q, &base).build(model)?;
        // The goal by minimal motion's stages; the via points of the step keep the joints its
        // stage held where they are, so that they do not switch between stages on the way.
        let (goal, free) = solve_goal(&problem, &q, opts)?;
        if !goal.success {
            out.complete = false;
            break;
        }
        let mut data = KinematicsData::new(model);
        data.update(model, &q, &base)?;
        // With `centring`, the via points' GCoM is drawn to where it is at the step's start.
        let centre = match (centring, problem.stability()) {
            (true, Some(s)) => data.com(model).map(|c| (s.polygon.clone(), s.polygon.project(&c))),
            _ => None,
        };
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
            // (a redundant robot has many; the nearest keeps the last segment short), with room
            // for the ZMP and from the joint limits first.
            for &(o, room) in &attempts {
                let p = o.step_spec(step.targets.clone(), &step.supports, &q, &base).build(model)?;
                let p = bounded(p, room.then_some(&roomy_limits), free.as_deref(), &q)?;
                let p = centred(p, centre.as_ref().filter(|_| done <= ROOM_UNTIL))?;
                let near = solve_step(&p, &current, o)?;
                let finish = if near.success { near.q } else { goal.q.clone() };
                if checker.certify_segment(&frame, &current, &finish).ok {
                    vias.push(finish);
                    reached = true;
                    break;
                }
            }
            if reached {
                break;
            }
            let mut next = None;
            // The CoM-aware search asks every halving for room from the joint limits before any
            // without: its term pushes joints onto the bounds it is given, and the spline through
            // via points on the limits themselves overshoots them.
            let passes: &[Option<bool>] = if centre.is_some() { &[Some(true), Some(false)] } else { &[None] };
            'halvings: for &pass in passes {
                for halving in 1..=10 {
                    let lambda = done + (1.0 - done) * 0.5f64.powi(halving);
                    let targets: Vec<Target> =
                        step.targets.iter().map(|t| toward(model, t, &frame, &current, lambda)).collect();
                    // Supports at the step's start, the solve warm-started at the last via point,
                    // with room for the ZMP and from the joint limits first, except on the last
                    // tenth of the way (the goal may have none: the way to it would never end).
                    let within = lambda <= ROOM_UNTIL;
                    let tried =
                        attempts.iter().filter(|(_, room)| (!room || within) && pass.is_none_or(|p| p == *room));
                    for &(o, room) in tried {
                        let p = o.step_spec(targets.clone(), &step.supports, &q, &base).build(model)?;
                        let p = bounded(p, room.then_some(&roomy_limits), free.as_deref(), &q)?;
                        let p = centred(p, centre.as_ref().filter(|_| within))?;
                        let sol = solve_step(&p, &current, o)?;
                        if sol.success && checker.certify_segment(&frame, &current, &sol.q).ok {
                            next = Some((lambda, sol.q));
                            break 'halvings;
                        }
                    }
                }
            }
            let Some((lambda, qv)) = next else { break };
            vias.push(qv.clone());
            current = qv;
            done = lambda;
        }
        if !reached {
            out.complete = false;
            break;
        }
        if let Some((_, _, a, b)) = frame.line {
            out.distance += (b - a).norm();
        }
        q = vias.last().expect("the goal was pushed").clone();
        base = frame.base_at(model, &q, &mut checker.data);
        out.frames.push(frame);
        out.points.push(vias);
        progress(k + 1, steps.len());
    }
    Ok(out)
}

/// `problem` with the GCoM drawn to `centre` (the polygon and the point in its plane
/// coordinates) when given.
fn centred<'m>(problem: Problem<'m>, centre: Option<&(SupportPolygon, Vector2<f64>)>) -> Result<Problem<'m>> {
    match centre {
        Some((polygon, point)) => {
            problem.with_constraint(Arc::new(ComCentring::new(polygon, *point, ComCentring::DEFAULT_WEIGHT)))
        }
        None => Ok(problem),
    }
}

/// Each of `paths` (with the step of each of its pieces) as a segment with its time law: the
/// optimal one, or the minimum-jerk one with that timing or where the reachability analysis
/// cannot time the path (not even at rest somewhere; its checks then tell).
fn time_paths(
    timer: &Timer<'_>,
    paths: Vec<(JointPath, Vec<usize>)>,
    opts: &PlanOptions,
    data: &mut KinematicsData,
) -> Result<Vec<Segment>> {
    let mut segments = Vec::with_capacity(paths.len());
    for (path, pieces) in paths {
        let mut seg = Segment { path, start: 0.0, duration: 0.0, step: pieces[0], steps: pieces, law: Law::MinJerk };
        if !(opts.timing == Timing::Optimal && timer.optimal(&mut seg, data).is_some()) {
            min_jerk_timing(timer, &mut seg, opts, data);
        }
        if !seg.duration.is_finite() {
            return Err(untimeable(seg.step));
        }
        segments.push(seg);
    }
    Ok(segments)
}

/// Stretches every segment's time by `factor` and lays them end to end from 0.
fn stretch_all(segments: &mut [Segment], factor: f64) -> Result<()> {
    let mut start = 0.0;
    for seg in segments {
        seg.stretch(factor);
        seg.start = start;
        start += seg.duration;
        if !start.is_finite() {
            return Err(untimeable(seg.step));
        }
    }
    Ok(())
}

/// The coordinates of a via point (of a step) whose chord lengths are the spline's knots.
type KnotCoords<'a> = Box<dyn FnMut(usize, &[f64]) -> Vec<f64> + 'a>;

/// The paths to time, each with the step of each of its pieces (see the module docs).
fn geometry(
    checker: &mut Checker<'_>,
    frames: &[StepFrame],
    step_vias: &[Vec<Vec<f64>>],
    steps: &[Step],
    knots: Knots,
    jerk_point: Option<(usize, Point3<f64>)>,
) -> Result<Vec<(JointPath, Vec<usize>)>> {
    let mut out = Vec::new();
    let linear = |vias: &[Vec<f64>], k: usize, out: &mut Vec<(JointPath, Vec<usize>)>| -> Result<()> {
        for w in vias.windows(2) {
            out.push((JointPath::new(Interpolation::Linear, w.to_vec())?, vec![k]));
        }
        Ok(())
    };
    match checker.opts.interpolation {
        Interpolation::Smooth => {
            // The coordinates the knots are chord lengths of, per via point of step k.
            let model = checker.model;
            let mut data = KinematicsData::new(model);
            let (alpha, mut coord): (f64, KnotCoords<'_>) = match (knots, jerk_point) {
                (Knots::Point(alpha), Some((link, point))) => (
                    alpha,
                    Box::new(move |k: usize, q: &[f64]| {
                        let base = frames[k].base_at(model, q, &mut data);
                        data.update_unchecked(model, q, &base);
                        let p = data.link_poses[link] * point;
                        vec![p.x, p.y, p.z]
                    }),
                ),
                (Knots::Joint(alpha), _) | (Knots::Point(alpha), None) => (alpha, Box::new(|_, q: &[f64]| q.to_vec())),
            };
            let mut section = Section::default();
            for (k, vias) in step_vias.iter().enumerate() {
                let joined =
                    k > 0 && !checker.opts.stop_at_steps && same_supports(&steps[k - 1].supports, &steps[k].supports);
                if !joined {
                    smooth_section(checker, frames, std::mem::take(&mut section), alpha, &mut out)?;
                }
                if section.points.is_empty() {
                    section.coords.push(coord(k, &vias[0]));
                    section.points.push(vias[0].clone());
                }
                for v in &vias[1..] {
                    // A repeated via point would tie a loop into the spline.
                    if section.points.last() != Some(v) {
                        section.coords.push(coord(k, v));
                        section.points.push(v.clone());
                        section.owners.push(k);
                    }
                }
            }
            smooth_section(checker, frames, section, alpha, &mut out)?;
        }
        Interpolation::Linear => {
            for (k, vias) in step_vias.iter().enumerate() {
                linear(vias, k, &mut out)?;
            }
        }
        kind => {
            for (k, vias) in step_vias.iter().enumerate() {
                // A curve the certificate cannot vouch for gives way to the certified linear
                // segments through the same via points.
                let curve = JointPath::new(kind, vias.clone())?;
                if checker.certify(&frames[k], &curve).ok && within_limits(checker.model, &curve) {
                    out.push((curve, vec![k; vias.len() - 1]));
                } else {
                    linear(vias, k, &mut out)?;
                }
            }
        }
    }
    Ok(out)
}

/// Via points joined by one spline: their configurations, the coordinates of their knots'
/// chord lengths, and the step of each piece between them.
#[derive(Default)]
struct Section {
    points: Vec<Vec<f64>>,
    coords: Vec<Vec<f64>>,
    owners: Vec<usize>,
}

impl Section {
    /// Via points `a..=b` (pieces `a..b`).
    fn slice(&self, a: usize, b: usize) -> Section {
        Section {
            points: self.points[a..=b].to_vec(),
            coords: self.coords[a..=b].to_vec(),
            owners: self.owners[a..b].to_vec(),
        }
    }
}

/// The natural spline through the section's points (piece `i` in step `owners[i]`, knots at
/// the chord lengths of its coordinates to the power `alpha`), or where one of its pieces
/// cannot be certified, that piece as a linear segment with the splines on either side
/// rebuilt (see the module docs).
fn smooth_section(
    checker: &mut Checker<'_>,
    frames: &[StepFrame],
    section: Section,
    alpha: f64,
    out: &mut Vec<(JointPath, Vec<usize>)>,
) -> Result<()> {
    let n = section.owners.len();
    if n == 0 {
        return Ok(());
    }
    let path = JointPath::smooth(section.points.clone(), chord_breaks(&section.coords, alpha))?;
    let bad = (0..n).find(|&i| {
        let piece = path.piece(i);
        !(within_limits(checker.model, &piece) && checker.certify(&frames[section.owners[i]], &piece).ok)
    });
    match bad {
        None => out.push((path, section.owners)),
        Some(i) => {
            smooth_section(checker, frames, section.slice(0, i), alpha, out)?;
            let line = JointPath::new(Interpolation::Linear, section.points[i..=i + 1].to_vec())?;
            out.push((line, vec![section.owners[i]]));
            smooth_section(checker, frames, section.slice(i + 1, n), alpha, out)?;
        }
    }
    Ok(())
}

/// The parts of `seg` that are checked one by one, each with its step: the pieces between via
/// points of a spline or linear path, a Bezier curve whole.
fn parts(seg: &Segment) -> Vec<(JointPath, usize)> {
    match seg.path.kind() {
        Interpolation::Bezier2 | Interpolation::Bezier3 => vec![(seg.path.clone(), seg.step)],
        _ => (0..seg.steps.len()).map(|i| (seg.path.piece(i), seg.steps[i])).collect(),
    }
}

/// The box that holds `path` is within the joint limits.
fn within_limits(model: &Model, path: &JointPath) -> bool {
    path.range().iter().zip(model.lower().iter().zip(model.upper())).all(|((a, b), (lo, hi))| a >= lo && b <= hi)
}

/// Two steps hold the same supports (then the motion may run through their junction: the base
/// follows the same links).
fn same_supports(a: &[Support], b: &[Support]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| x.link == y.link && x.offset == y.offset && x.contacts == y.contacts)
}

/// The minimum-jerk law of `seg`: the shortest duration (at least `min_segment_time`) within
/// the velocity limits (peak `ds/du` 1.875), slowed by 1.3 (at most 15 times) until the ZMP
/// keeps the margin.
fn min_jerk_timing(timer: &Timer<'_>, seg: &mut Segment, opts: &PlanOptions, data: &mut KinematicsData) {
    let vel = &timer.velocity;
    let mut peak = 0.0f64;
    let mut prev = seg.path.sample(0.0);
    for i in 1..=64 {
        let cur = seg.path.sample(i as f64 / 64.0);
        for j in 0..cur.len() {
            if vel[j].is_finite() && vel[j] > 0.0 {
                peak = peak.max((cur[j] - prev[j]).abs() * 64.0 / vel[j]);
            }
        }
        prev = cur;
    }
    seg.law = Law::MinJerk;
    seg.duration = (MIN_JERK_PEAK * peak).max(opts.min_segment_time);
    if let Some(margin) = timer.margin {
        for _ in 0..15 {
            if !seg.duration.is_finite() || timer.check(seg, data).zmp >= margin {
                break;
            }
            seg.stretch(1.3);
        }
    }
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

/// A step's goal, solved with the plan's options, and the joints it was free to move (`None`:
/// every joint; see [`SolveOptions::minimal_motion`](crate::problem::SolveOptions::minimal_motion)).
fn solve_goal(
    problem: &Problem<'_>,
    q0: &[f64],
    opts: &PlanOptions,
) -> Result<(crate::solve::Solution, Option<Vec<bool>>)> {
    let (sol, free) = solve_staged(problem, q0, FirstStart::Warm, &opts.solve, std::time::Instant::now())?;
    ended(&sol)?;
    Ok((sol, free))
}

/// A via point's IK solve (options without minimal motion: the joints its problem leaves free,
/// see [`bounded`]).
fn solve_step(problem: &Problem<'_>, q0: &[f64], opts: &PlanOptions) -> Result<crate::solve::Solution> {
    let sol = solve_from(problem, q0, FirstStart::Warm, &opts.solve, std::time::Instant::now())?;
    ended(&sol)?;
    Ok(sol)
}

/// An interrupted solve ends the plan.
fn ended(sol: &crate::solve::Solution) -> Result<()> {
    if sol.status == crate::solve::Status::Interrupted {
        return Err(Error::Interrupted);
    }
    Ok(())
}

/// A via point's problem bounded for its attempt: within `room` (limits with room) when given,
/// and with the joints outside `free` (the step's stage) held at their values at `start`.
fn bounded<'m>(
    problem: Problem<'m>,
    room: Option<&(Vec<f64>, Vec<f64>)>,
    free: Option<&[bool]>,
    start: &[f64],
) -> Result<Problem<'m>> {
    let within = room.map(|(l, u)| (l.as_slice(), u.as_slice()));
    match (free, within) {
        (Some(free), within) => crate::solve::chains::restricted(problem, free, start, within),
        (None, Some((lower, upper))) => problem.with_bounds(lower, upper),
        (None, None) => Ok(problem),
    }
}
