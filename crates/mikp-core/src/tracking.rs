//! Real-time tracking: a [`Tracker`] that solves one frame of a control loop from the previous
//! answer, and [`velocity_step`], the same frame as joint velocities and a base twist (the
//! differential-IK step of Pink- and mink-style loops).
//!
//! Every frame is a [`Spec`] problem (seed section 4.1.2) built at the tracker's first start, so
//! the supports keep the world poses they had there and the stability polygon stays the one of
//! that start (anchoring to the previous frame instead would let the solver's tolerance
//! accumulate over thousands of frames). The frame's start is the previous answer, and its joint
//! bounds ([`Problem::with_bounds`]) are the model's limits intersected with
//! `q_prev ± velocity_limit * dt`: every iterate, the repair and any restart stay inside, so
//! the answer is a motion the joints can make in one control period. A target out of reach is
//! followed as closely as the bounds and constraints allow, with `success == false` and the
//! residual; a frame never trades the supports or a constraint for a target (if the solver's
//! best answer breaks them more than the previous frame did, the previous frame is kept).

use crate::error::{Error, Result};
use crate::math::Pose;
use crate::model::Model;
use crate::problem::{ConstraintSpec, SolveOptions, Spec, Support, Target};
use crate::solve::{Detached, Effort, FirstStart, Problem, Solution, Workspace, solve_in};
use nalgebra::Vector6;
use std::sync::Arc;
use std::time::Instant;

/// The default control period \[s\] (100 Hz).
pub const DEFAULT_DT: f64 = 0.01;

/// Iterations a frame runs at most by default ([`frame_options`]): a frame starts at the previous
/// answer and moves within a small box, so a reachable target converges in a few iterations
/// (2-5 on the G1 benchmark of `benches/tracking.rs`), and the cap bounds the latency of the
/// frames whose target is out of reach, which the next frame resumes. Measured there (3,000
/// frames, 16 % out of reach): with 40 the out-of-reach frames' p99 was 1.1 ms, with 10 about
/// 0.4 ms, and their mean residual the same (1.00 m against 1.01 m): the iterations beyond
/// the first few of a frame out of reach do not bring the hand closer over the motion.
pub const FRAME_MAX_ITERATIONS: usize = 10;

/// The default solve options of a tracker frame and a [`velocity_step`]: [`SolveOptions`]'s
/// defaults with at most [`FRAME_MAX_ITERATIONS`] iterations and no restarts (a frame starts at
/// the previous answer, and one out of reach is resumed by the next frame: restarts would cost
/// every such frame the whole budget).
pub fn frame_options() -> SolveOptions {
    SolveOptions { max_iterations: FRAME_MAX_ITERATIONS, restarts: 0, ..SolveOptions::default() }
}

/// Joint speed \[rad/s or m/s\] assumed for a joint whose URDF gives no velocity limit (or 0,
/// which URDF readers take as "none"): about a servo's no-load speed, so a frame at 100 Hz moves
/// such a joint at most 0.03 rad.
pub const DEFAULT_VELOCITY_LIMIT: f64 = 3.0;

/// The per-joint speed limits a tracker uses: the model's velocity limits, with
/// [`DEFAULT_VELOCITY_LIMIT`] where a limit is missing, infinite or not positive.
pub fn velocity_limits(model: &Model) -> Vec<f64> {
    model
        .velocity_limits()
        .into_iter()
        .map(|v| if v.is_finite() && v > 0.0 { v } else { DEFAULT_VELOCITY_LIMIT })
        .collect()
}

fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::bad_argument("dt", format!("must be positive and finite, got {dt}")))
    }
}

/// A frame's effort ([`Effort`]): it has stalled after 2 iterations without shrinking the
/// merit by 1% (a frame out of reach stops there; the next frame resumes from its answer). A
/// reachable frame converges faster than that (its merit falls by orders of magnitude per
/// iteration); with 3 iterations and 0.1% the out-of-reach frames of `benches/tracking.rs` took
/// 5 iterations at the median instead of 4, for the same mean residual.
const FRAME_EFFORT: Effort = Effort { stall_window: 2, progress: 1e-2, last_chance: true };

/// A frame's problem and the workspace it is solved in, kept from one frame to the next.
#[derive(Debug, Clone)]
struct Frame {
    /// `spec` built at its own start; each frame replaces its targets, start and bounds.
    problem: Detached,
    ws: Workspace,
}

impl Frame {
    /// The frame of `spec`, and whether its start holds the supports and constraints.
    fn at_start(model: &Model, spec: &Spec) -> Result<(Self, bool)> {
        let problem = spec.build(model)?;
        let mut ws = Workspace::new(&problem);
        let held = broken(&problem, problem.q0(), spec.options.tolerance, &mut ws)? == 0.0;
        Ok((Frame { problem: problem.detach(), ws }, held))
    }
}

/// What a frame starts from: the previous answer, and whether it held the supports and
/// constraints (known from the previous frame, so a failed frame checks its start only when
/// it did not).
#[derive(Debug, Clone, Copy)]
struct Start<'a> {
    q: &'a [f64],
    held: bool,
}

/// Sets `problem` up as the frame of `targets` from `start`, bounded to `q ± speed * dt`, and
/// solves it in `ws` (resized when the targets changed shape). Returns the answer and whether
/// it holds the supports and constraints.
fn solve_frame(
    problem: &mut Problem<'_>,
    ws: &mut Workspace,
    targets: &[Target],
    start: Start<'_>,
    (speed, dt): (&[f64], f64),
    opts: &SolveOptions,
    t0: Instant,
) -> Result<(Solution, bool)> {
    problem.set_targets(targets, opts.tolerance)?;
    problem.set_start(start.q)?;
    problem.set_bounds_around(start.q, speed, dt)?;
    if !ws.fits(problem) {
        *ws = Workspace::new(problem);
    }
    let sol = solve_in(problem, start.q, FirstStart::Warm, opts, t0, FRAME_EFFORT, ws)?;
    if sol.success {
        return Ok((sol, true));
    }
    let start_broken = if start.held { 0.0 } else { broken(problem, start.q, opts.tolerance, ws)? };
    let answer_broken = broken(problem, &sol.q, opts.tolerance, ws)?;
    if answer_broken > start_broken {
        let hold = SolveOptions { max_iterations: 0, restarts: 0, ..opts.clone() };
        return Ok((solve_in(problem, start.q, FirstStart::Warm, &hold, t0, FRAME_EFFORT, ws)?, start.held));
    }
    Ok((sol, answer_broken == 0.0))
}

/// How far `q` breaks the problem's supports and constraints beyond the tolerance (0 when all
/// hold).
fn broken(problem: &Problem<'_>, q: &[f64], tol: f64, ws: &mut Workspace) -> Result<f64> {
    let ev = problem.verify_in(q, ws)?;
    Ok(problem.hard_violation(ev, tol))
}

/// A tracking loop at a fixed control period: [`Tracker::update`] takes the frame's targets
/// and returns a configuration reachable from the previous one in `dt`.
///
/// ```
/// use mikp_core::problem::{ConstraintSpec, Spec, Stability, Support, Target};
/// use mikp_core::tracking::Tracker;
/// use nalgebra::Vector3;
/// use std::sync::Arc;
///
/// let nao = Arc::new(mikp_core::models::nao());
/// let spec = Spec::default()
///     .options(mikp_core::tracking::frame_options())
///     .supports(vec![Support::new("l_sole"), Support::new("r_sole")])
///     .constraint(ConstraintSpec::Stability(Stability::new(0.01)));
/// let mut tracker = Tracker::new(nao.clone(), &spec, 0.01).unwrap();
/// for i in 0..50 {
///     let goal = Vector3::new(0.10, -0.10, 0.10 + 0.001 * i as f64);
///     let sol = tracker.update(&[Target::position("r_gripper", goal)]).unwrap();
///     assert!(sol.margin.unwrap() >= 0.01 - 1e-6);
/// }
/// ```
#[derive(Debug, Clone)]
pub struct Tracker {
    model: Arc<Model>,
    /// Supports, constraints, options, the first start and base pose (no targets).
    spec: Spec,
    dt: f64,
    speed: Vec<f64>,
    q: Vec<f64>,
    /// Whether `q` holds the supports and constraints.
    held: bool,
    /// The frame problem and workspace, built once and reused by every frame (`None` only
    /// while a frame runs).
    frame: Option<Frame>,
}

impl Tracker {
    /// A tracker of `spec`'s supports, constraints and solve options from its `q0` (default the
    /// neutral configuration) with the root at its `base_pose`, at control period `dt` \[s\].
    /// The spec's targets are ignored: each [`Tracker::update`] brings its own.
    ///
    /// Errors: a `dt` that is not positive and finite, and whatever [`Spec::build`] refuses.
    pub fn new(model: Arc<Model>, spec: &Spec, dt: f64) -> Result<Self> {
        check_dt(dt)?;
        let spec = Spec { targets: Vec::new(), ..spec.clone() };
        let q = spec.start(&model);
        let (frame, held) = Frame::at_start(&model, &spec)?;
        let speed = velocity_limits(&model);
        Ok(Tracker { model, q, spec, dt, speed, held, frame: Some(frame) })
    }

    /// A tracker from its parts (see [`Tracker::new`]).
    pub fn from_parts(
        model: Arc<Model>,
        supports: Vec<Support>,
        constraints: Vec<ConstraintSpec>,
        dt: f64,
        q0: Option<Vec<f64>>,
        base_pose: Pose,
        options: SolveOptions,
    ) -> Result<Self> {
        let spec = Spec { targets: Vec::new(), supports, constraints, q0, base_pose, options };
        Tracker::new(model, &spec, dt)
    }

    /// Solves the next frame: `targets` from the previous answer, each joint moving at most
    /// `velocity_limit * dt` ([`velocity_limits`]), the supports at their world poses of the
    /// first start, every constraint kept. An unreachable target gives the closest answer the
    /// bounds and constraints allow, with `success == false`; the tracker moves on from it.
    ///
    /// Errors: bad targets (unknown links, non-finite or out-of-scale poses, bad weights or
    /// masks); the tracker's state is then unchanged.
    pub fn update(&mut self, targets: &[Target]) -> Result<Solution> {
        let t0 = Instant::now();
        // A frame that panicked (never expected) took the kept one with it: build it again.
        let Frame { problem, mut ws } = match self.frame.take() {
            Some(frame) => frame,
            None => Frame::at_start(&self.model, &self.spec)?.0,
        };
        let mut problem = problem.attach(&self.model);
        let start = Start { q: &self.q, held: self.held };
        let speed = (self.speed.as_slice(), self.dt);
        let out = solve_frame(&mut problem, &mut ws, targets, start, speed, &self.spec.options, t0);
        self.frame = Some(Frame { problem: problem.detach(), ws });
        let (sol, held) = out?;
        self.held = held;
        self.q.clone_from(&sol.q);
        Ok(sol)
    }

    /// Restarts the tracker at `q`, with the root at `base_pose`: the supports are taken again
    /// there. Errors: a `q` of the wrong length or non-finite, a non-rigid base pose, or
    /// anything [`Spec::build`] refuses at the new start (the tracker is then unchanged).
    pub fn reset(&mut self, q: Vec<f64>, base_pose: Pose) -> Result<()> {
        let spec = Spec { q0: Some(q.clone()), base_pose, ..self.spec.clone() };
        let (frame, held) = Frame::at_start(&self.model, &spec)?;
        (self.spec, self.q, self.held, self.frame) = (spec, q, held, Some(frame));
        Ok(())
    }

    /// The last answer (the start of the next frame).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The control period \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The per-joint speed limits the frames keep ([`velocity_limits`]).
    pub fn speed_limits(&self) -> &[f64] {
        &self.speed
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }
}

/// One differential-IK step: joint velocities and the base twist that take `spec`'s start
/// towards its targets in `dt`.
#[derive(Debug, Clone)]
pub struct VelocityStep {
    /// Joint velocities (dof), within the speed limits ([`velocity_limits`]).
    pub qd: Vec<f64>,
    /// The root's twist in the world `[vx, vy, vz, wx, wy, wz]` (linear velocity of its origin
    /// and angular velocity, both in world axes); non-zero only with supports, which move the
    /// root as the legs move.
    pub base_twist: Vector6<f64>,
    /// The frame's solution (the configuration reached after `dt`).
    pub solution: Solution,
}

/// The tracker's frame as a velocity (for Pink/mink-style loops that integrate velocities):
/// solves `spec`'s targets from its `q0` with each joint moving at most `velocity_limit * dt`,
/// keeping the supports and constraints, and returns `(q_next - q0) / dt` with the root's
/// twist over the step. The step is exact in configuration space (the loop integrating
/// `q0 + qd * dt` lands on [`VelocityStep::solution`]'s `q`).
///
/// Errors: a `dt` that is not positive and finite, and whatever [`Spec::build`] refuses.
pub fn velocity_step(model: &Model, spec: &Spec, dt: f64) -> Result<VelocityStep> {
    check_dt(dt)?;
    let t0 = Instant::now();
    let q0 = spec.start(model);
    let base = Spec { targets: Vec::new(), ..spec.clone() };
    let (Frame { problem, mut ws }, held) = Frame::at_start(model, &base)?;
    let mut problem = problem.attach(model);
    let speed = (velocity_limits(model), dt);
    let start = Start { q: &q0, held };
    let (solution, _) = solve_frame(&mut problem, &mut ws, &spec.targets, start, (&speed.0, dt), &spec.options, t0)?;
    let qd = solution.q.iter().zip(&q0).map(|(a, b)| (a - b) / dt).collect();
    let (b0, b1) = (problem.base_pose_at(&q0), solution.base_pose);
    let v = (b1.translation.vector - b0.translation.vector) / dt;
    let w = (b1.rotation * b0.rotation.inverse()).scaled_axis() / dt;
    Ok(VelocityStep { qd, base_twist: Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z), solution })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::KinematicsData;
    use crate::problem::Stability;
    use nalgebra::Vector3;

    /// A reachable target far from the start, with the feet and stability: the NAO's right hand
    /// 34 cm forward and low. Frames end with the feet slightly off (the last prioritized step's
    /// drift) and the legs at the frame's speed bounds; the repair must restore them, or every
    /// later frame is held where it is (the tracker froze at 0.17 m from the goal).
    #[test]
    fn a_far_reachable_goal_is_reached_without_freezing() {
        let nao = Arc::new(crate::models::nao());
        let stand = nao.postures().iter().find(|(n, _)| n == "stand").unwrap().1.clone();
        let spec = Spec::default()
            .options(frame_options())
            .supports(vec![Support::new("l_sole"), Support::new("r_sole")])
            .constraint(ConstraintSpec::Stability(Stability::new(0.005)))
            .q0(stand.clone());
        let mut tracker = Tracker::new(nao.clone(), &spec, 0.01).unwrap();
        let mut data = KinematicsData::new(&nao);
        data.update(&nao, &stand, &Pose::identity()).unwrap();
        let feet: Vec<Pose> = ["l_sole", "r_sole"].iter().map(|l| *data.link_pose(nao.link_id(l).unwrap())).collect();
        let goal = [Target::position("r_gripper", Vector3::new(0.34, -0.10, -0.20))];
        let mut reached = None;
        for frame in 0..150 {
            let before = tracker.q().to_vec();
            let sol = tracker.update(&goal).unwrap();
            for ((a, b), v) in sol.q.iter().zip(&before).zip(tracker.speed_limits()) {
                assert!((a - b).abs() <= v * 0.01 + 1e-12, "frame {frame} moved a joint too fast");
            }
            data.update(&nao, &sol.q, &sol.base_pose).unwrap();
            for (l, pose) in ["l_sole", "r_sole"].iter().zip(&feet) {
                let now = data.link_pose(nao.link_id(l).unwrap());
                assert!((now.translation.vector - pose.translation.vector).norm() < 1e-6, "frame {frame}: {l} moved");
            }
            assert!(sol.margin.unwrap() >= 0.005 - 1e-6, "frame {frame} lost stability");
            if sol.success {
                reached = Some(frame);
                break;
            }
        }
        assert!(reached.is_some(), "the tracker never reached a reachable goal");
    }
}
