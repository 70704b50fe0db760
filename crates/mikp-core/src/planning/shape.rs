//! The seed's minimum-jerk criterion (Eq. 6.34-6.39) for a plan: the integral of the squared
//! Cartesian jerk of a point, `int |d^3 p / dt^3|^2 dt` ([`super::PlanMetrics::jerk`]), and
//! the shaping of the smooth path through the via points that lowers it
//! ([`Smoothing::MinJerk`]).
//!
//! # Shaping
//! A natural cubic spline through fixed via points is fixed by its knots, the parameter of
//! each via point: they decide how the path bends between via points, and so where the timed
//! motion must slow down and how sharply the point's acceleration changes. With
//! [`Smoothing::MinJerk`] the planner builds, certifies and times the spline for each knot
//! sequence of [`KNOT_FAMILY`] (chord lengths of the via points' joint values to the powers 1,
//! 1/2 and 0, or of the point's world positions to the powers 1, 1/2 and 1/4), stretches each
//! timed motion to the duration of the plain spline's (or to `duration`; one that cannot be
//! that fast is left out) and keeps the one of the smallest jerk integral. The comparison is at one duration
//! because the integral of a motion slowed uniformly by `k` falls as `k^-5`: without it the
//! slowest motion would win. The plain spline is time-optimal, so another knot sequence is
//! often a little slower (the Talos reach of `docs/benchmarks.md`: every one, by less than 3
//! %), and none could compete at its duration: without `duration`, the common duration is
//! then the least at which one candidate fits, at most [`MIN_JERK_SLACK`] longer than the
//! plain spline's, and the plain spline stretched to it competes too (a win by the stretch
//! alone keeps the plain spline at its own duration). Every candidate is certified and timed exactly as the plain
//! spline is (a piece that fails is replaced by its linear segment), so the plan keeps every
//! certified property. This is a minimisation over the knot sequences of that family, not over
//! every path through the via points.

use super::trajectory::{Segment, State, Timer};
use crate::error::{Error, Result};
use crate::kinematics::KinematicsData;
use crate::model::Model;
use nalgebra::{Point3, Vector3};

/// How much longer than the plain spline's a [`Smoothing::MinJerk`] motion may last when no
/// candidate is as fast as the plain spline and no duration was asked (a fraction).
pub const MIN_JERK_SLACK: f64 = 0.05;

/// Sampling period of the jerk metric \[s\].
pub const JERK_STEP: f64 = 0.001;

/// How the smooth path through the via points is shaped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Smoothing {
    /// The natural spline through the via points at chord-length knots (the joint-space
    /// distance between consecutive via points).
    Through,
    /// The spline whose knots give the smallest jerk integral of the chosen point at the
    /// plain spline's duration (see the module docs).
    MinJerk,
}

impl Smoothing {
    /// The name the smoothing is selected by (`none`, `min_jerk`).
    pub fn name(self) -> &'static str {
        match self {
            Smoothing::Through => "none",
            Smoothing::MinJerk => "min_jerk",
        }
    }
}

impl std::str::FromStr for Smoothing {
    type Err = Error;

    /// Parses a [`Smoothing::name`].
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(Smoothing::Through),
            "min_jerk" => Ok(Smoothing::MinJerk),
            other => Err(Error::bad_argument("smoothing", format!("must be None or 'min_jerk', got '{other}'"))),
        }
    }
}

/// The knots of a smooth path: the chord lengths, to the power `alpha`, of the via points'
/// joint values or of the jerk point's world positions at the via points
/// ([`super::interpolate::chord_breaks`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Knots {
    /// Of the joint values (`Joint(1.0)`: the plain spline's).
    Joint(f64),
    /// Of the jerk point's world positions.
    Point(f64),
}

/// The knot sequences [`Smoothing::MinJerk`] chooses from, the plain spline's first.
pub const KNOT_FAMILY: [Knots; 6] =
    [Knots::Joint(1.0), Knots::Joint(0.5), Knots::Joint(0.0), Knots::Point(1.0), Knots::Point(0.5), Knots::Point(0.25)];

/// The state of the timed `segments` (each with its start) at `t`, `None` without segments.
pub(crate) fn state_in(timer: &Timer<'_>, segments: &[Segment], t: f64, data: &mut KinematicsData) -> Option<State> {
    let seg = segments.iter().find(|s| t <= s.start + s.duration).or(segments.last())?;
    Some(timer.state(seg, t - seg.start, data))
}

/// The integral over the motion of `segments` (starting at 0) of the squared jerk of the
/// world position of `point` on `link` \[m^2/s^5\] (seed Eq. 6.36-6.37), by central third
/// differences of positions sampled every [`JERK_STEP`] (or 1/2000 of the motion when
/// shorter), at rest before the start and after the end; 0 for a motion of no duration.
pub(crate) fn jerk_integral(
    model: &Model,
    timer: &Timer<'_>,
    segments: &[Segment],
    link: usize,
    point: &Point3<f64>,
) -> f64 {
    let duration = segments.last().map_or(0.0, |s| s.start + s.duration);
    if !(duration > 0.0 && duration.is_finite()) {
        return 0.0;
    }
    let h = JERK_STEP.min(duration / 2000.0);
    let n = (duration / h).ceil().min(1e7) as usize;
    let h = duration / n as f64;
    let mut data = KinematicsData::new(model);
    // Two samples beyond each end.
    let p: Vec<Vector3<f64>> = (0..n + 5)
        .map(|k| {
            let t = ((k as f64 - 2.0) * h).clamp(0.0, duration);
            let s = state_in(timer, segments, t, &mut data).expect("a motion of positive duration has segments");
            data.update_unchecked(model, &s.q, &s.base);
            (data.link_poses[link] * point).coords
        })
        .collect();
    (2..n + 3)
        .map(|k| ((p[k + 2] - 2.0 * p[k + 1] + 2.0 * p[k - 1] - p[k - 2]) / (2.0 * h * h * h)).norm_squared() * h)
        .sum()
}
