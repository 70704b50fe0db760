//! Multi-start: `restarts` more starts after `q0` (the seed's own start strategies among them,
//! Algorithm 2's library posture first and Algorithms 8/10's searched start after the first
//! random ones, the others random within
//! the limits, start `i` from its own stream of `seed`: see [`start_point`]), run in parallel
//! with rayon until a success, all starts, or the timeout, whichever comes first. The answer is
//! the lowest-index success, so it is the same on any thread count.
//!
//! With collision constraints a start first descends without their rows (a collision check
//! costs ten times the rest of an iteration, docs/benchmarks.md) and keeps that answer when the
//! fresh check of the whole problem, collisions included, accepts it; otherwise it goes on from
//! that answer with every row, and the solve's last chance once more from its start (see
//! [`run_start`]). A warm start 0 (a planner's via point, a tracker's frame:
//! [`FirstStart::Warm`]) has every row from the first iteration.

use super::chains;
use super::descent::{Attempt, Cancel, Ctx, Effort, StepRule, descend};
use super::methods;
use super::methods::Damped;
use super::methods::Method;
use super::methods::prioritized::Hierarchical;
use super::problem::Problem;
use super::rng::Stream;
use super::solution::{Solution, Status};
use super::workspace::Workspace;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::problem::{Interrupt, Select, SolveOptions, Spec, Target};
use rayon::prelude::*;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Iterations of the repair that restores a failed start's supports and constraints.
const REPAIR_ITERATIONS: usize = 30;

/// Iterations of a start's second pass, with every collision row, from a first pass's answer
/// that reached the targets but not the clearance, when more starts follow: the second passes
/// that succeed take 5 iterations at the median and 18 at the 99th percentile (Panda among a
/// table and a shelf), those that fail 8 at the median and up to 200 (they make slow progress
/// against the collision rows; docs/benchmarks.md).
const SECOND_PASS_ITERATIONS: usize = 20;

/// How long restarts run one after another on the calling thread before going parallel.
const SERIAL_BUDGET: Duration = Duration::from_millis(1);

/// A start's attempt with its fresh soundness check.
#[derive(Debug, Clone)]
struct Checked {
    index: usize,
    attempt: Attempt,
    success: bool,
    residual: f64,
    /// How badly the hard requirements fail: the support loop errors and the constraint
    /// violations, summed (0 when they all hold within tolerance).
    broken: f64,
    errors: Vec<(f64, f64)>,
    base_pose: crate::math::Pose,
    /// The stability report of the answer (see [`Problem::stability_report`]), from the fresh
    /// check's kinematics.
    report: Option<(f64, bool)>,
    /// Iterations of the repair pass (0 when it did not run or did not help).
    repair_iterations: usize,
    /// Whether the repair ran (or the answer needed none); see [`repair`].
    repaired: bool,
}

impl Checked {
    /// Replaces the check's findings with `v`'s (of the same attempt's configuration).
    fn take(&mut self, v: Verdict) {
        (self.success, self.residual, self.broken, self.errors, self.base_pose, self.report) =
            (v.success, v.residual, v.broken, v.errors, v.base, v.report);
    }
}

/// What the fresh check of a configuration says, read out of the workspace it ran in.
struct Verdict {
    success: bool,
    residual: f64,
    broken: f64,
    errors: Vec<(f64, f64)>,
    base: crate::math::Pose,
    report: Option<(f64, bool)>,
}

fn verdict(problem: &Problem<'_>, q: &[f64], tolerance: f64, ws: &mut Workspace) -> Verdict {
    let check = problem.verify_in(q, ws).expect("a solver returns a configuration of the model's size");
    let (success, residual, broken) =
        (check.satisfied(tolerance), check.residual(), problem.hard_violation(check, tolerance));
    let (errors, base) = (check.errors.clone(), check.base);
    Verdict { success, residual, broken, errors, base, report: problem.stability_report_of(&mut ws.data) }
}

/// The restart that is Algorithms 8 and 10's searched start (see [`start_point`]). The search
/// makes about 180 passes over the model per joint (Algorithm 8's 64 interval steps of two
/// least-squares corrections each, Algorithm 10's 50 samples): on a 7-joint arm about 1 ms, as
/// much as 20-50 random restarts. It is a good start (Panda, 500 random goals, `restarts=2`
/// with it as restart 2: 92.4 % solved, 85.6 % with a random one instead) but not worth its
/// cost early: with 8 restarts 96.2 % against 95.8 % at 7x the CPU time, and the Panda and UR5
/// problems that start 0 misses took 2.8-3.5 ms at the median with it as restart 2, 150-180 us
/// without (docs/benchmarks.md). So it comes after the first random restarts, for the problems
/// that they do not solve.
const SEARCHED_START: usize = 16;

/// The most joints for which restart [`SEARCHED_START`] is Algorithms 8 and 10's searched
/// start: `dof` of its passes cost about as much as `dof` starts of 200 iterations; beyond this
/// size a random start is worth more.
const SEARCHED_START_MAX_DOF: usize = 64;

/// Start `index` of a multi-start. Start 0 is `q0`. Unless the method already begins with
/// them ([`Method::searches_its_start`]), restart 1 is Algorithm 2's start (the library posture
/// of least residual) and restart [`SEARCHED_START`] is Algorithms 8 and 10's (interval search
/// then range refinement from `q0`, on models of at most [`SEARCHED_START_MAX_DOF`] joints).
/// Every other restart, and a strategy start that would just repeat `q0`, is random from its
/// own stream of `opts.seed`: within the limits, or with supports a perturbation of `q0`. (A
/// random start in collision was drawn again, up to 16 times, while a start descended with
/// every collision row; now that a start's first pass ignores them the draws only cost: 1.1x
/// more CPU per collision-free success on the Panda among a table and a shelf.)
///
/// `search` is the problem the strategies search on, with a workspace of it: the problem
/// itself, or without its collision rows when the start defers them (a start strategy looks
/// for the targets; the descent from it keeps the clearance, and Algorithm 8's search cost 35 ms
/// on the Panda with a table and a shelf when every pass measured the collision pairs, against
/// about 1 ms without).
fn start_point(
    ctx: &Ctx<'_, '_>,
    search: Option<(&Problem<'_>, &mut Workspace)>,
    q0: &[f64],
    method: Method,
    index: usize,
    ws: &mut Workspace,
) -> Vec<f64> {
    let (problem, opts) = (ctx.problem, ctx.opts);
    if index == 0 {
        return q0.to_vec();
    }
    if (index == 1 || index == SEARCHED_START) && !method.searches_its_start() {
        let (search, sws) = match search {
            Some((p, sws)) => (Ctx { problem: p, ..*ctx }, sws),
            None => (*ctx, &mut *ws),
        };
        let strategy = match index {
            1 => Some(methods::init::posture_library(&search, q0, sws)),
            _ if q0.len() <= SEARCHED_START_MAX_DOF => Some(methods::init::interval_then_refine(&search, q0, sws)),
            _ => None,
        };
        if let Some(q) = strategy.filter(|q| q.as_slice() != q0) {
            return q;
        }
    }
    let mut stream = Stream::new(opts.seed, index as u64);
    // With supports, a configuration drawn over the whole range puts the legs anywhere and
    // rarely helps: restarts perturb q0 instead, by up to 10%, 20%, 30% or 40% of each joint's
    // range in turn (clipped).
    if problem.is_anchored() {
        let fraction = 0.1 * (1 + (index - 1) % 4) as f64;
        return stream.perturbation(q0, problem.lower(), problem.upper(), fraction);
    }
    stream.configuration(problem.lower(), problem.upper())
}

/// What start 0, the caller's `q0`, is to the caller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FirstStart {
    /// A start like the others: any answer the fresh check accepts will do (a posture asked of
    /// `solve` or `solve_batch`), so its collision rows may wait (see [`run_start`]).
    Any,
    /// A warm start whose nearby answer the caller relies on (a planner's via point from the
    /// one before, a tracker's frame from the last): every row acts from the first iteration,
    /// so that the descent keeps clear of obstacles on its way there.
    Warm,
}

/// A start's first pass: the problem without its collision rows
/// ([`Problem::without_collisions`]), the method for it, and a workspace of it.
type Deferred<'a, 'm> = (&'a Problem<'m>, Method, &'a mut Workspace);

/// Runs start `index` and checks its answer. With `deferred` the start first descends without
/// the collision rows: an answer that the fresh check of the whole problem accepts is kept (in
/// an open scene most are: the Panda among a table and a shelf, 85 % of the answers found
/// without the rows keep 1 cm clear, at a tenth of the cost per iteration); one that reaches the
/// targets but not the clearance goes on from there with every row, which pushes the pairs
/// apart while the targets hold (going again from the start instead cost 1.3x more per
/// collision-free answer, docs/benchmarks.md); one that misses the targets even without the
/// collision rows is this start's failure (every row only narrows the problem). A start that
/// is the solve's last chance ([`Effort::last_chance`]) and whose second pass fails descends a
/// third time, from the start with every row, as it did before the first pass existed: a hand
/// answer found through the torso can be stuck there (Talos on both feet, 7 of 200 hand goals
/// that only the descent that never entered the torso reached).
///
/// A failure is repaired (see [`repair`]) only when the start is the last chance: otherwise
/// a later start usually succeeds, and the repair, a descent with every hard row, cost more
/// than the start itself; [`solve_in`] checks and repairs its answer if it is such a failure
/// after all.
fn run_start(
    ctx: Ctx<'_, '_>,
    q0: &[f64],
    method: Method,
    index: usize,
    ws: &mut Workspace,
    mut deferred: Option<Deferred<'_, '_>>,
) -> Checked {
    let (problem, opts) = (ctx.problem, ctx.opts);
    let search = deferred.as_mut().map(|(p, _, rws)| (*p, &mut **rws));
    let start = start_point(&ctx, search, q0, method, index, ws);
    let first = deferred.map(|(relaxed, relaxed_method, rws)| {
        let attempt = methods::run(relaxed_method, &Ctx { problem: relaxed, ..ctx }, &start, rws);
        let relaxed_check = verdict(relaxed, &attempt.q, opts.tolerance, rws);
        let reached = relaxed_check.success;
        // Missing the targets without the collision rows, the start fails whatever they say:
        // when more is to come their check waits, with the repair, for the end of the solve,
        // where the answer gets it if it is this failure (a collision check per start was a
        // fifth of a collision-free Panda solve's time).
        let check = if reached || ctx.effort.last_chance {
            verdict(problem, &attempt.q, opts.tolerance, ws)
        } else {
            relaxed_check
        };
        (attempt, check, reached)
    });
    // A descent with every row from `from`, its iterations added to `spent`.
    let full = |from: &[f64], opts: &SolveOptions, spent: usize, ws: &mut Workspace| {
        let mut attempt = methods::run(method, &Ctx { opts, ..ctx }, from, ws);
        attempt.iterations += spent;
        let check = verdict(problem, &attempt.q, opts.tolerance, ws);
        (attempt, check)
    };
    let (attempt, check) = match first {
        None => full(&start, opts, 0, ws),
        Some((attempt, check, reached)) if check.success || !reached => (attempt, check),
        Some((relaxed, ..)) => {
            let capped =
                SolveOptions { max_iterations: SECOND_PASS_ITERATIONS.min(opts.max_iterations), ..opts.clone() };
            let second = full(&relaxed.q, if ctx.effort.last_chance { opts } else { &capped }, relaxed.iterations, ws);
            if second.1.success || !ctx.effort.last_chance {
                second
            } else {
                full(&start, opts, second.0.iterations, ws)
            }
        }
    };
    let checked = Checked {
        index,
        success: check.success,
        residual: check.residual,
        broken: check.broken,
        errors: check.errors,
        base_pose: check.base,
        report: check.report,
        repair_iterations: 0,
        repaired: false,
        attempt,
    };
    if ctx.effort.last_chance { repair(&ctx, checked, ws) } else { checked }
}

/// Restores a failed start's supports and constraints: a failure may have traded them for the
/// targets. A short descent on the hard part alone, from where it ended, so that a failure
/// still leaves the feet where they were (not when the budget is spent: the repair would stop
/// before its first step, after a pass for nothing). The strict hierarchy goes first; where it
/// leaves something broken, damped least squares tries from its answer. The hierarchy alone
/// can be stuck: a tracker frame that ended with the feet 2e-5 m off and its leg joints at the
/// frame's speed bounds got a zero step from it (the blocked joints left no direction), so every
/// following frame was held at the same posture and the tracker froze; damped least squares,
/// whose damping keeps the other joints in the step, restored the feet in 3 iterations.
fn repair(ctx: &Ctx<'_, '_>, mut c: Checked, ws: &mut Workspace) -> Checked {
    let (problem, opts, cancel) = (ctx.problem, ctx.opts, ctx.cancel);
    c.repaired = true;
    if c.success || c.broken == 0.0 || cancel.check().is_some() {
        return c;
    }
    let hard = problem.hard_part();
    let options = SolveOptions { max_iterations: REPAIR_ITERATIONS, ..opts.clone() };
    let hard_ctx = Ctx { problem: &hard, opts: &options, cancel, effort: Effort::FULL };
    let mut hard_ws = Workspace::new(&hard);
    let rules: [&mut dyn StepRule; 2] = [&mut Hierarchical::default(), &mut Damped::new()];
    for rule in rules {
        if c.broken == 0.0 || cancel.check().is_some() {
            break;
        }
        let fixed = descend(&hard_ctx, &c.attempt.q, &mut hard_ws, rule);
        let check = verdict(problem, &fixed.q, opts.tolerance, ws);
        if check.broken < c.broken {
            c.repair_iterations += fixed.iterations;
            c.attempt.q = fixed.q;
            c.take(check);
        }
    }
    c
}

/// Runs `work` on the thread pool while this thread keeps asking `interrupt` (whose hook runs
/// only on the thread that made it, the caller's): without this, the caller would sit blocked
/// for a whole wave of starts (seconds on a large model) before it could see Ctrl-C. A true
/// answer sticks, and the starts on the pool stop at their next iteration.
///
/// On a pool thread (a solve of a batch) it just runs `work`: blocking a worker to poll could
/// starve the pool, and there the hook cannot run anyway (the batch's caller watches instead).
fn polling<T: Send>(interrupt: Option<&Interrupt>, work: impl FnOnce() -> T + Send) -> T {
    let Some(interrupt) = interrupt.filter(|_| rayon::current_thread_index().is_none()) else { return work() };
    let mut out = None;
    rayon::in_place_scope(|s| {
        let (tx, rx) = std::sync::mpsc::channel();
        s.spawn(move |_| {
            // The receiver waits for this send or for the job's panic (which the scope re-raises).
            let _ = tx.send(work());
        });
        loop {
            match rx.recv_timeout(Interrupt::PERIOD) {
                Ok(v) => break out = Some(v),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    interrupt.requested();
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
    });
    out.expect("the wave sent its results or its panic was re-raised")
}

/// Whether `method`'s every step corrects all joints at once (Gauss-Newton, damped least
/// squares, the strict hierarchy): while it converges, its merit falls by far more than
/// [`Effort::GIVE_WAY`] asks.
fn whole_steps(method: Method) -> bool {
    matches!(method, Method::Basic | Method::Damped | Method::Hierarchical)
}

/// The method `auto` stands for: the strict hierarchy when targets and constraints have
/// several priority levels (stability, targets, objectives), damped least squares otherwise.
fn resolve(method: Method, problem: &Problem<'_>) -> Method {
    match method {
        Method::Auto if problem.levels() > 1 => Method::Hierarchical,
        Method::Auto => Method::Damped,
        m => m,
    }
}

/// Solves `problem` from its `q0` with `opts` (seed Algorithms 1-10 and beyond, by
/// [`SolveOptions::method`]).
///
/// Never an error for an unreachable goal: the [`Solution`] then has `success == false` and the
/// best residual found. Errors only for bad options.
pub fn solve(problem: &Problem<'_>, opts: &SolveOptions) -> Result<Solution> {
    solve_from(problem, problem.q0(), FirstStart::Any, opts, Instant::now())
}

/// [`solve`] from `q0` instead of the problem's own start (the planner warm-starts a step's
/// problem at its last via point: [`FirstStart::Warm`]), with the clock started at `t0`
/// (before the problem was built, so that building counts against the timeout and in
/// [`Solution::time`]).
///
/// With [`SolveOptions::minimal_motion`] the joints are freed stage by stage
/// ([`chains::stages`]): each narrower stage is one start from `q0` (no restarts) with the other
/// joints held, and its success is the answer; the widest stage runs with the whole options.
/// The answer's `iterations` are those of the stage that gave it; `time` counts every stage.
pub(crate) fn solve_from(
    problem: &Problem<'_>,
    q0: &[f64],
    first: FirstStart,
    opts: &SolveOptions,
    t0: Instant,
) -> Result<Solution> {
    solve_staged(problem, q0, first, opts, t0).map(|(sol, _)| sol)
}

/// [`solve_from`], and the joints its answer was free to move (`None`: every joint): the
/// stage that gave it under [`SolveOptions::minimal_motion`]. The planner holds the others
/// for every via point of the step, so that its via points do not switch between stages.
pub(crate) fn solve_staged(
    problem: &Problem<'_>,
    q0: &[f64],
    first: FirstStart,
    opts: &SolveOptions,
    t0: Instant,
) -> Result<(Solution, Option<Vec<bool>>)> {
    opts.validate()?;
    problem.model.check_configuration(q0)?;
    let stages = if opts.minimal_motion { chains::stages(problem, q0) } else { Vec::new() };
    if let Some((widest, narrower)) = stages.split_last() {
        let single = SolveOptions { restarts: 0, ..opts.clone() };
        // Without supports a narrower stage is not the last chance: the wider stage after it
        // gives way to random restarts, which take other routes. With supports its restarts
        // perturb q0 and meet the same trap, so every stage keeps its last chance (Talos on
        // both feet: 195 of 200 hand goals so, 191 when only the widest stage had it), but
        // gives way sooner ([`Effort::SUPPORTED_NARROWER_STAGE`]). A stage whose joints cannot
        // reach a target ([`chains::beyond_reach`]) is not tried.
        let effort = if problem.is_anchored() { Effort::SUPPORTED_NARROWER_STAGE } else { Effort::NARROWER_STAGE };
        // The link poses at q0, placed once for every stage's reach test.
        let at_q0 = std::cell::OnceCell::new();
        let reachable = |free: &&Vec<bool>| {
            !chains::beyond_reach(problem, free, at_q0.get_or_init(|| chains::placed(problem, q0)), opts.tolerance)
        };
        for free in narrower.iter().filter(reachable) {
            let held = chains::restricted(problem.clone(), free, q0, None)?;
            let sol = solve_in(&held, q0, first, &single, t0, effort, &mut Workspace::new(&held))?;
            if sol.success {
                return Ok((sol, Some(free.clone())));
            }
        }
        if widest.iter().any(|f| !f) {
            let held = chains::restricted(problem.clone(), widest, q0, None)?;
            let sol = solve_in(&held, q0, first, opts, t0, Effort::FULL, &mut Workspace::new(&held))?;
            return Ok((sol, Some(widest.clone())));
        }
    }
    Ok((solve_in(problem, q0, first, opts, t0, Effort::FULL, &mut Workspace::new(problem))?, None))
}

/// [`solve_from`] with `effort` (see [`Effort`]), start 0 and the serial restarts in `ws` (a
/// workspace of `problem`, which a tracker reuses from frame to frame; the parallel waves make
/// their own).
pub(crate) fn solve_in(
    problem: &Problem<'_>,
    q0: &[f64],
    first: FirstStart,
    opts: &SolveOptions,
    t0: Instant,
    effort: Effort,
    ws: &mut Workspace,
) -> Result<Solution> {
    opts.validate()?;
    problem.model.check_configuration(q0)?;
    let deadline = opts.timeout.and_then(|budget| t0.checked_add(budget)); // none: beyond any clock
    let interrupt = opts.interrupt.as_ref();
    let stopped = || deadline.is_some_and(|d| Instant::now() >= d) || interrupt.is_some_and(Interrupt::requested);
    let method = resolve(opts.method, problem);
    let starts = opts.restarts.saturating_add(1);
    let first_success = AtomicUsize::new(usize::MAX);
    let ran = AtomicUsize::new(0);
    // The problem without its collision rows, built when a start first needs it.
    let relaxed = OnceLock::new();
    let relaxed = || {
        let build = || problem.without_collisions().map(|p| (resolve(opts.method, &p), p));
        relaxed.get_or_init(build).as_ref()
    };
    let run = |index: usize, ws: &mut Workspace, rws: &mut Option<Workspace>| -> Option<Checked> {
        let lowest = (opts.select == Select::First).then_some((&first_success, index));
        let cancel = Cancel { deadline, interrupt, first_success: lowest };
        if index > 0 && cancel.check().is_some() {
            return None;
        }
        ran.fetch_add(1, Ordering::Relaxed);
        // A start with more to come gives way early: the next start is as likely to succeed as
        // this one's last iterations. The last start keeps the full effort, and so do a
        // tracker's frame and the methods whose steps do not correct every joint (one joint or
        // chain at a time, their merit can fall by less than GIVE_WAY asks while converging).
        // Start 0 gives way (later: Effort::FIRST_GIVES_WAY) only when it is like the others
        // (FirstStart::Any) and the problem has no supports: there the restarts are random
        // draws over the limits (Panda, collision-free goals: 1.2x less CPU per success); with
        // supports they are perturbations of q0, and on Talos on both feet start 0 giving way
        // lost successes (146 of 150 hand targets -> 134) and cost more CPU
        // (docs/benchmarks.md).
        let start_0_gives_way = first == FirstStart::Any && !problem.is_anchored();
        let gives_way =
            effort == Effort::FULL && (index > 0 || start_0_gives_way) && index + 1 < starts && whole_steps(method);
        let effort = match (gives_way, index) {
            (false, _) => effort,
            (true, 0) => Effort::FIRST_GIVES_WAY,
            (true, _) => Effort::GIVE_WAY,
        };
        let deferred = (index > 0 || first == FirstStart::Any).then(relaxed).flatten();
        let deferred = deferred.map(|(m, p)| (p, *m, rws.get_or_insert_with(|| Workspace::new(p))));
        let c = run_start(Ctx { problem, opts, cancel, effort }, q0, method, index, ws, deferred);
        if c.success {
            first_success.fetch_min(index, Ordering::Relaxed);
        }
        Some(c)
    };
    let pick = |a: Checked, b: Checked| -> Checked {
        // Successes beat failures; among successes the selection criterion (then the lower
        // index), among failures the lower residual. NaN sorts last, so it never wins.
        let last_if_nan = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        let key = |c: &Checked| -> f64 {
            last_if_nan(match opts.select {
                Select::First => c.index as f64,
                Select::MinResidual => c.residual,
                Select::MinChange => c.attempt.q.iter().zip(q0).map(|(x, y)| (x - y) * (x - y)).sum::<f64>(),
            })
        };
        let better = match (a.success, b.success) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => (key(&a), a.index) <= (key(&b), b.index),
            // Among failures, the one that keeps the supports and constraints (stability) wins,
            // then the smaller residual.
            (false, false) => {
                let rank = |c: &Checked| (last_if_nan(c.broken), last_if_nan(c.residual), c.index);
                rank(&a) <= rank(&b)
            }
        };
        if better { a } else { b }
    };
    // Start 0 on this thread (most problems end here), then more starts on this thread for about
    // a millisecond, then waves of starts in parallel, in index order, growing to a few per
    // thread: between waves the budget and the first success are checked, so a huge
    // `restarts` costs nothing beyond the timeout. The answer is the lowest-index success
    // whichever path found it.
    let rws = &mut None;
    let mut best = run(0, ws, rws);
    let mut next = 1usize;
    let done = |best: &Option<Checked>| best.as_ref().is_some_and(|b| b.success && opts.select == Select::First);
    // The next starts on this thread too, for up to SERIAL_BUDGET: most problems that start 0
    // misses fall to the first few restarts, which then cost no thread-pool wake-up.
    while next < starts && !done(&best) && t0.elapsed() < SERIAL_BUDGET && !stopped() {
        if let Some(c) = run(next, ws, rws) {
            best = Some(match best.take() {
                Some(b) => pick(b, c),
                None => c,
            });
        }
        next += 1;
    }
    let mut wave = rayon::current_num_threads().max(1);
    while next < starts && !done(&best) && !stopped() {
        let end = next.saturating_add(wave).min(starts);
        let wave_of = || -> Vec<Checked> {
            let workspaces = || (Workspace::new(problem), None);
            (next..end).into_par_iter().map_init(workspaces, |(ws, rws), i| run(i, ws, rws)).flatten().collect()
        };
        let results = polling(interrupt, wave_of);
        for c in results {
            best = Some(match best.take() {
                Some(b) => pick(b, c),
                None => c,
            });
        }
        next = end;
        wave = (wave * 2).min(64 * rayon::current_num_threads().max(1));
    }
    let mut best = best.expect("start 0 always runs");
    if !best.repaired && !best.success {
        // A start that gave way failed and no other did better: checked with every row (it
        // may carry the check without its collision rows) and repaired now, within the budget
        // left (the stop at the first success does not apply any more).
        best.take(verdict(problem, &best.attempt.q, opts.tolerance, ws));
        let cancel = Cancel { deadline, interrupt, first_success: None };
        best = repair(&Ctx { problem, opts, cancel, effort: Effort::FULL }, best, ws);
    }
    let mut status = best.attempt.status;
    if best.success {
        status = Status::Converged;
    } else if interrupt.is_some_and(Interrupt::requested) {
        status = Status::Interrupted;
    } else if next < starts && deadline.is_some_and(|d| Instant::now() >= d) {
        status = Status::TimedOut; // starts were left: the budget, not the problem, ended it
    } else if status == Status::Converged {
        status = Status::Stalled; // met by the solver's own test but not by the fresh check
    }
    Ok(Solution {
        min_distance: problem.min_distance(&best.attempt.q, &best.base_pose),
        margin: best.report.map(|r| r.0),
        stable: best.report.map(|r| r.1),
        q: best.attempt.q,
        base_pose: best.base_pose,
        success: best.success,
        status,
        iterations: best.attempt.iterations,
        repair_iterations: best.repair_iterations,
        residual: best.residual,
        errors: best.errors,
        equations: problem.equation_names(),
        history: best.attempt.history,
        iterates: best.attempt.iterates,
        method,
        start_index: best.index,
        starts_run: ran.load(Ordering::Relaxed),
        time: t0.elapsed(),
    })
}

/// Solves several problems in parallel (one [`solve`] each, same options): the answer of
/// problem `i` is the one [`solve`] gives it alone, bit for bit.
pub fn solve_batch(problems: &[Problem<'_>], opts: &SolveOptions) -> Result<Vec<Solution>> {
    opts.validate()?;
    problems.par_iter().map(|p| solve(p, opts)).collect()
}

impl Spec {
    /// Builds and solves the problem (see [`Spec::build`] and [`solve`]); the time spent building
    /// counts against the timeout and in [`Solution::time`].
    pub fn solve(&self, model: &Model) -> Result<Solution> {
        self.solve_from(model, None)
    }

    /// Solves one problem per target list, each this spec with its targets replaced, in
    /// parallel. Answer `i` equals `Spec { targets: target_lists[i], ..self }.solve(model)` bit
    /// for bit; any bad input is an error before anything is solved.
    pub fn solve_batch(&self, model: &Model, target_lists: &[Vec<Target>]) -> Result<Vec<Solution>> {
        self.solve_batch_counted(model, target_lists, None, &AtomicUsize::new(0))
    }

    /// [`Spec::solve_batch`] with problem `i` started at `starts[i]` (its first start, which
    /// its restarts follow) instead of `q0`, which still places the supports: warm starts, such
    /// as a neighbour's answer in a reachability map's flood fill.
    ///
    /// Errors: as [`Spec::solve_batch`], and a start count other than the target lists' or a
    /// start that is not a configuration of the model (wrong length, not finite).
    pub fn solve_batch_from(
        &self,
        model: &Model,
        target_lists: &[Vec<Target>],
        starts: &[Vec<f64>],
    ) -> Result<Vec<Solution>> {
        self.solve_batch_counted(model, target_lists, Some(starts), &AtomicUsize::new(0))
    }

    /// [`Spec::solve_batch`] (or [`Spec::solve_batch_from`] with `starts`) that adds one to
    /// `done` as each problem is solved (in whatever order the pool finishes them), so that
    /// another thread can show the progress.
    pub fn solve_batch_counted(
        &self,
        model: &Model,
        target_lists: &[Vec<Target>],
        starts: Option<&[Vec<f64>]>,
        done: &AtomicUsize,
    ) -> Result<Vec<Solution>> {
        self.options.validate()?;
        for t in target_lists.iter().flatten() {
            t.validate()?;
            model.link_id(&t.link)?;
        }
        if let Some(starts) = starts {
            if starts.len() != target_lists.len() {
                return Err(Error::DimensionMismatch {
                    what: "starts".into(),
                    expected: format!("one start per target list ({})", target_lists.len()),
                    found: format!("{} starts", starts.len()),
                });
            }
            starts.iter().try_for_each(|q| model.check_configuration(q))?;
        }
        let with = |targets: &Vec<Target>| Spec { targets: targets.clone(), ..self.clone() };
        // Bad input common to every item (supports, constraints, q0) is reported once, up front.
        self.build(model)?;
        (0..target_lists.len())
            .into_par_iter()
            .map(|i| {
                let out = with(&target_lists[i]).solve_from(model, starts.map(|s| s[i].as_slice()));
                done.fetch_add(1, Ordering::Relaxed);
                out
            })
            .collect()
    }

    /// [`Spec::solve`] from `start` instead of `q0` when given (`q0` still places the
    /// supports).
    fn solve_from(&self, model: &Model, start: Option<&[f64]>) -> Result<Solution> {
        let t0 = Instant::now();
        let problem = self.build(model)?;
        solve_from(&problem, start.unwrap_or(problem.q0()), FirstStart::Any, &self.options, t0)
    }
}
