//! The iteration shared by every solver: evaluate, ask the method's step rule for a
//! correction `V`, clamp into the joint limits, accept (with the damped rule's
//! accept/reject protocol or a backtracking line search), record, and stop (seed Algorithm 1's
//! loop, lines 7-14).
//!
//! Inequality constraints form a linearised active set: rows below their hold point are
//! equations; a step that would take an inactive row below it either activates the row (when
//! it is already near its bound) and is computed again, or is cut where the row reaches its
//! bound (a ratio test).
//!
//! Joint limits (seed Eq. 6.1) hold in every iterate: steps are clamped into the ranges, and a
//! joint that sits at a limit while the proposed step pushes it further out has its Jacobian
//! column removed and the step is proposed again (an active set on the bounds), so the other
//! joints take up the motion instead of the clamp silently eating it.

use super::active_set::StepLimit;
use super::assembly::Evaluation;
use super::problem::Problem;
use super::solution::{IterationRecord, Status};
use super::workspace::Workspace;
use crate::problem::{Interrupt, SolveOptions};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Stops a start early: the caller's interrupt, the time budget, or a lower-index start that
/// already succeeded.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cancel<'a> {
    pub(crate) deadline: Option<Instant>,
    pub(crate) interrupt: Option<&'a Interrupt>,
    /// The lowest successful start index so far, and this start's index.
    pub(crate) first_success: Option<(&'a AtomicUsize, usize)>,
}

impl Cancel<'_> {
    pub(crate) fn check(&self) -> Option<Status> {
        if self.interrupt.is_some_and(Interrupt::requested) {
            return Some(Status::Interrupted);
        }
        if let Some((first, me)) = self.first_success {
            if first.load(Ordering::Relaxed) < me {
                return Some(Status::Skipped);
            }
        }
        match self.deadline {
            Some(d) if Instant::now() >= d => Some(Status::TimedOut),
            _ => None,
        }
    }
}

/// Everything a method needs besides its own state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ctx<'a, 'm> {
    pub(crate) problem: &'a Problem<'m>,
    pub(crate) opts: &'a SolveOptions,
    pub(crate) cancel: Cancel<'a>,
    pub(crate) effort: Effort,
}

/// How long a start goes on without progress, and whether anything follows it. A solve's last
/// start has [`Effort::FULL`]; a start with more to come (a restart, a narrower stage of
/// minimal motion) gives way sooner, and so does a tracker frame, which starts at the previous
/// answer inside a small box: a frame out of reach stops as soon as its steps stop shrinking
/// the merit, and the next frame resumes from its answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Effort {
    /// Iterations without a relative merit decrease of `progress` after which a start has
    /// stalled.
    pub(crate) stall_window: usize,
    pub(crate) progress: f64,
    /// Whether nothing follows the start (no more starts, no wider stage): such a start, when
    /// its collision rows waited and its second pass failed, descends once more from its start
    /// with every row, its second pass is not cut short, and its failure is repaired at once
    /// (see `multi_start::run_start`); one with more to come leaves all three.
    pub(crate) last_chance: bool,
}

impl Effort {
    /// A whole solve's: [`STALL_WINDOW`] iterations without a relative decrease of 1e-9.
    pub(crate) const FULL: Effort = Effort { stall_window: STALL_WINDOW, progress: 1e-9, last_chance: true };

    /// A narrower stage's single start under minimal motion without supports: the full
    /// effort, but a wider stage follows it, so it is not the last chance. (Panda among a
    /// table and a shelf, where the arm's stage is followed by the one that frees the fingers:
    /// a third pass there cost 7 % more CPU per success and 0.5 % of the successes under a 5 ms
    /// budget.)
    pub(crate) const NARROWER_STAGE: Effort = Effort { last_chance: false, ..Effort::FULL };

    /// A narrower stage's single start under minimal motion with supports: it keeps its last
    /// chance (see `multi_start::solve_staged`) but gives way as start 0 does
    /// ([`Effort::FIRST_GIVES_WAY`]): a wider stage follows. (G1 on both feet with
    /// `Stability(0.01)`, 100 hand goals 0.2-0.6 m ahead, 52 of whose 72 answers need the legs:
    /// median 0.52 ms with the full effort, 0.33 ms so, the same successes; Talos 88-89 % of 200
    /// hand goals with self-collision either way, docs/benchmarks.md.)
    pub(crate) const SUPPORTED_NARROWER_STAGE: Effort = Effort { last_chance: true, ..Effort::FIRST_GIVES_WAY };

    /// A restart's when more starts follow it: it gives way to the next start once
    /// [`GIVE_WAY_WINDOW`] iterations pass without a relative merit decrease of 5%, where
    /// [`Effort::FULL`] would wait out a local minimum for [`STALL_WINDOW`] iterations. (Panda
    /// among a table and a shelf, collision-free targets from random starts: successes take 14
    /// iterations on average and the failures 62, of which 30 only wait; with the restarts
    /// giving way a success cost 1.4x less CPU, docs/benchmarks.md.)
    pub(crate) const GIVE_WAY: Effort = Effort { stall_window: GIVE_WAY_WINDOW, progress: 0.05, last_chance: false };

    /// Start 0's when it gives way (see `multi_start::solve_in`): the caller's `q0` is at least
    /// as good a start as a random one, so it waits longer, 8 iterations without a 1 % decrease.
    /// From the mid-limit start, 1000 random goals per arm (5 ms budget): median 0.030 ms on
    /// the Panda against 0.040 with [`Effort::GIVE_WAY`] and 0.029 with the full effort; UR5
    /// 0.050, 0.053 and 0.071 ms (docs/benchmarks.md).
    pub(crate) const FIRST_GIVES_WAY: Effort = Effort { stall_window: 8, progress: 0.01, ..Effort::GIVE_WAY };
}

/// Iterations without progress after which a restart that is not the last gives way.
const GIVE_WAY_WINDOW: usize = 3;

/// The outcome of one start.
#[derive(Debug, Clone)]
pub(crate) struct Attempt {
    pub(crate) q: Vec<f64>,
    pub(crate) status: Status,
    pub(crate) iterations: usize,
    pub(crate) history: Vec<IterationRecord>,
    /// The configuration before each iteration (with [`SolveOptions::iterates`]).
    pub(crate) iterates: Vec<Vec<f64>>,
}

/// How a rule's candidates are accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Acceptance {
    /// Levenberg-Marquardt: a candidate that raises the cost is rejected and the rule told.
    Damped,
    /// Gauss-Newton family: the step is halved while it raises the cost (when line search is
    /// on), then taken.
    LineSearch,
}

/// A method's choice of correction at the current evaluation (`ws.current`, Jacobian filled).
pub(crate) trait StepRule {
    /// Writes the proposed correction into `dq`; false when there is none.
    fn propose(&mut self, ctx: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace, dq: &mut [f64]) -> bool;

    /// How candidates are accepted.
    fn acceptance(&self) -> Acceptance {
        Acceptance::LineSearch
    }

    /// Whether candidates are compared group by group in priority order (a lower group may
    /// not be bought with a higher one), instead of by the total cost.
    fn lexicographic(&self) -> bool {
        false
    }

    /// After a damped candidate: `accepted` or not. Returns false when the rule gives up.
    fn feedback(&mut self, accepted: bool) -> bool {
        let _ = accepted;
        true
    }
}

/// Clamps `q` into the problem's joint bounds ([`Problem::lower`]), and into the values it
/// represents ([`crate::Model::representable`]), in place.
pub(crate) fn clamp(problem: &Problem<'_>, q: &mut [f64]) {
    let m = problem.model;
    for (((v, &lo), &hi), &(rlo, rhi)) in q.iter_mut().zip(problem.lower()).zip(problem.upper()).zip(m.representable())
    {
        *v = v.clamp(lo.max(rlo), hi.min(rhi));
    }
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}

/// Zeroes the Jacobian columns of the joints at a limit whose gradient `J^T L` points outwards
/// (before the step: for the one-level rules, whose steps follow that gradient).
fn release_blocked_joints(problem: &Problem<'_>, q: &[f64], ws: &mut Workspace) {
    let (lower, upper) = (problem.lower(), problem.upper());
    let ev = &mut ws.current;
    for c in 0..q.len() {
        let span = 1e-9 * (1.0 + q[c].abs());
        let (at_lower, at_upper) = (q[c] <= lower[c] + span, q[c] >= upper[c] - span);
        if !(at_lower || at_upper) {
            continue;
        }
        let g: f64 = (0..ev.jacobian.nrows()).map(|r| ev.jacobian[(r, c)] * ev.e[r]).sum();
        if (at_lower && g < 0.0) || (at_upper && g > 0.0) {
            ev.block_column(c);
        }
    }
}

/// Zeroes the Jacobian columns of the joints at a limit that `dq` would push further out, so
/// that the step is computed again without them; returns whether any was zeroed.
fn fix_blocked_joints(problem: &Problem<'_>, q: &[f64], dq: &[f64], ws: &mut Workspace) -> bool {
    let (lower, upper) = (problem.lower(), problem.upper());
    let ev = &mut ws.current;
    let mut any = false;
    for c in 0..q.len() {
        let span = 1e-9 * (1.0 + q[c].abs());
        let blocked = (q[c] <= lower[c] + span && dq[c] < 0.0) || (q[c] >= upper[c] - span && dq[c] > 0.0);
        if blocked && (0..ev.jacobian.nrows()).any(|r| ev.jacobian[(r, c)] != 0.0) {
            ev.block_column(c);
            any = true;
        }
    }
    any
}

/// The merit a step must not raise: the total cost, or for a prioritized rule the cost of the
/// groups up to and including the first one not yet met (the groups below it wait their turn,
/// the met ones above it may drift at second order and are corrected at the next step).
fn merit(ev: &Evaluation, lexicographic: bool, active: usize) -> f64 {
    if lexicographic { ev.group_costs[..=active].iter().sum() } else { ev.cost }
}

/// Iterations without a relative cost decrease of 1e-9 after which a start has stalled.
const STALL_WINDOW: usize = 30;

/// Runs `rule` from `q0` until the equations are met, the budget runs out or it stalls.
pub(crate) fn descend(ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace, rule: &mut dyn StepRule) -> Attempt {
    let (problem, opts) = (ctx.problem, ctx.opts);
    let n = problem.model.dof();
    let mut q = q0.to_vec();
    clamp(problem, &mut q);
    // Out of time (or interrupted) before the first pass: the start is returned as it is, and
    // the fresh check that follows is the solve's one pass over the model.
    if let Some(status) = ctx.cancel.check() {
        return Attempt { q, status, iterations: 0, history: Vec::new(), iterates: Vec::new() };
    }
    problem.evaluate(&q, ws, false, true);
    let (mut history, mut iterates) = (Vec::new(), Vec::new());
    let mut dq = vec![0.0; n];
    let mut cand = vec![0.0; n];
    let lexicographic = rule.lexicographic();
    let mut active = problem.first_unmet_group(&ws.current, opts.tolerance);
    let mut best = merit(&ws.current, lexicographic, active);
    let mut since_best = 0usize;
    let mut tiny_step = false;
    let mut iterations = 0;
    // With optimisation terms the iteration goes on after the equations are met, until the
    // objective stops improving (argmin F, seed Eq. 6.3).
    let polish = problem.has_objectives();
    // The budget and the interrupt are polled at the top of every iteration and again after
    // each of its passes over the model (the step, every line-search evaluation), so that on a
    // model of a hundred thousand joints one iteration cannot overrun them by several passes.
    let status = 'iterate: loop {
        let met = ws.current.satisfied(opts.tolerance);
        let window = ctx.effort.stall_window;
        if met && (!polish || tiny_step || since_best >= window / 3) {
            break Status::Converged;
        }
        if tiny_step || since_best >= window {
            break Status::Stalled;
        }
        if iterations >= opts.max_iterations {
            break if met { Status::Converged } else { Status::MaxIterations };
        }
        if let Some(s) = ctx.cancel.check() {
            break s;
        }
        iterations += 1;
        if !lexicographic {
            release_blocked_joints(problem, &q, ws);
        }
        if !rule.propose(ctx, &q, ws, &mut dq) || dq.iter().any(|v| !v.is_finite()) {
            break Status::Stalled;
        }
        // Joints the step pushes against their limits are left out and the step redone.
        for _ in 0..4 {
            if !fix_blocked_joints(problem, &q, &dq, ws) || !rule.propose(ctx, &q, ws, &mut dq) {
                break;
            }
        }
        // Inequality rows the step would violate: near ones join the active set (and the step
        // is redone), far ones cut the step where they would be crossed.
        for _ in 0..4 {
            match ws.current.limit_step(&dq) {
                StepLimit::Free => break,
                StepLimit::Cut(alpha) => {
                    dq.iter_mut().for_each(|v| *v *= alpha);
                    break;
                }
                StepLimit::Activate => {
                    if !rule.propose(ctx, &q, ws, &mut dq) || dq.iter().any(|v| !v.is_finite()) {
                        break;
                    }
                }
            }
        }
        // The steps redone above (blocked joints, active rows) can overflow as the first can:
        // a step that is not finite is never taken.
        if dq.iter().any(|v| !v.is_finite()) {
            break Status::Stalled;
        }
        if let Some(s) = ctx.cancel.check() {
            break s;
        }
        let damped = rule.acceptance() == Acceptance::Damped;
        if !damped && opts.max_step.is_finite() {
            let biggest = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if biggest > opts.max_step {
                dq.iter_mut().for_each(|v| *v *= opts.max_step / biggest);
            }
        }
        let mut t = 1.0;
        let mut halvings = 0;
        loop {
            for i in 0..n {
                cand[i] = q[i] + t * dq[i];
            }
            clamp(problem, &mut cand);
            problem.evaluate(&cand, ws, true, true);
            // A prioritized step is taken whole: it corrects the higher groups first, and the
            // second-order drift it causes there would make any merit reject the lower groups'
            // progress.
            let no_worse = merit(&ws.candidate, lexicographic, active) <= merit(&ws.current, lexicographic, active);
            if damped || lexicographic || no_worse || !opts.line_search || halvings >= 8 {
                break;
            }
            if let Some(s) = ctx.cancel.check() {
                break 'iterate s;
            }
            t *= 0.5;
            halvings += 1;
        }
        let step = rms(&cand, &q);
        // Every iteration leaves its record, a rejected damped trial too (it takes no step).
        let accepted = !damped || ws.candidate.cost < ws.current.cost;
        if opts.history {
            history.push(IterationRecord { residual: ws.current.residual(), step: if accepted { step } else { 0.0 } });
        }
        if opts.iterates {
            iterates.push(q.clone());
        }
        if damped {
            if !rule.feedback(accepted) {
                break Status::Stalled;
            }
            if !accepted {
                since_best += 1;
                continue;
            }
        }
        std::mem::swap(&mut q, &mut cand);
        std::mem::swap(&mut ws.current, &mut ws.candidate);
        tiny_step = step < opts.step_tolerance;
        let now_active = problem.first_unmet_group(&ws.current, opts.tolerance);
        let m = merit(&ws.current, lexicographic, now_active);
        if now_active != active || m < best * (1.0 - ctx.effort.progress) {
            (active, best, since_best) = (now_active, m, 0);
        } else {
            since_best += 1;
        }
    };
    Attempt { q, status, iterations, history, iterates }
}
