//! The result of a solve.

use super::methods::Method;
use crate::math::Pose;

/// Why a start ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every equation is within tolerance.
    Converged,
    /// The iteration budget ran out.
    MaxIterations,
    /// The correction vanished (seed: RMS step below epsilon) or the residual stopped falling
    /// before the equations were met: a local minimum, a singularity or an unreachable goal.
    Stalled,
    /// The time budget ran out.
    TimedOut,
    /// The caller's [`Interrupt`](crate::problem::Interrupt) asked to stop.
    Interrupted,
    /// Not run (another start had already succeeded, or no time was left).
    Skipped,
}

impl Status {
    /// A short lowercase name (`converged`, `max_iterations`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::MaxIterations => "max_iterations",
            Status::Stalled => "stalled",
            Status::TimedOut => "timed_out",
            Status::Interrupted => "interrupted",
            Status::Skipped => "skipped",
        }
    }
}

/// One iteration of the history: the residual norm before the step and the RMS of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationRecord {
    /// Norm of the unweighted errors of all equations [m and rad].
    pub residual: f64,
    /// RMS of the joint step taken (seed's Delta, Algorithm 1); 0 for a damped trial step that
    /// raised the cost and was not taken.
    pub step: f64,
}

/// The answer of a solve (never an error: an unreachable target is `success == false`).
#[derive(Debug, Clone)]
pub struct Solution {
    /// The configuration (within the joint limits).
    pub q: Vec<f64>,
    /// The root's world pose: implied by the supports, or the given base pose.
    pub base_pose: Pose,
    /// True only when a fresh forward-kinematics check finds every equation within tolerance.
    pub success: bool,
    /// Why the solve ended: the returned start's own reason, except that a failed solve cut short
    /// (starts left) by the caller's interrupt or the timeout says so.
    pub status: Status,
    /// Iterations of the returned start (at most the options' `max_iterations`).
    pub iterations: usize,
    /// Iterations of the repair pass that restored a failed start's supports and constraints
    /// (a short hierarchical descent on them alone; 0 when it did not run or did not help).
    pub repair_iterations: usize,
    /// Norm of the unweighted errors of all equations at `q` (fresh check).
    pub residual: f64,
    /// Per equation (further supports first, then targets), position \[m\] and rotation \[rad\]
    /// errors at `q` (fresh check).
    pub errors: Vec<(f64, f64)>,
    /// The name of each row of [`Solution::errors`]: `support i (link)` or `target i (link)`,
    /// `i` the index in the spec's supports or targets (the first support anchors the base and
    /// has no row).
    pub equations: Vec<String>,
    /// With stability asked for: the signed distance of the GCoM to the support polygon's
    /// boundary at `q` \[m\] (positive inside).
    pub margin: Option<f64>,
    /// With collision constraints asked for: the smallest signed distance over every pair they
    /// check at `q` \[m\] (fresh check of every pair; negative is a penetration depth).
    pub min_distance: Option<f64>,
    /// With stability asked for: the seed's inside test (Eq. 6.32-6.33) at `q`.
    pub stable: Option<bool>,
    /// Residual and step of each of the returned start's [`Solution::iterations`] (the repair
    /// pass not included); the residual is the one the iteration starts from.
    pub history: Vec<IterationRecord>,
    /// With [`SolveOptions::iterates`](crate::problem::SolveOptions::iterates): the
    /// configuration before each iteration of [`Solution::history`] (the first is the start;
    /// the one after the last is [`Solution::q`], unless the repair pass changed it); else empty.
    pub iterates: Vec<Vec<f64>>,
    /// The method that produced the answer (`auto` resolved).
    pub method: Method,
    /// Index of the returned start (0 is `q0`).
    pub start_index: usize,
    /// Starts that were run.
    pub starts_run: usize,
    /// Wall-clock time of the whole solve.
    pub time: std::time::Duration,
}
