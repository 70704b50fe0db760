//! The options of a solve, with their defaults ([`SolveOptions::default`]), and the caller's
//! stop request ([`Interrupt`]).

pub use crate::solve::{Method, VariableRule};

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Which successful start a multi-start solve returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Select {
    /// The successful start with the lowest index (reproducible on any thread count when no
    /// timeout cuts the run short); the run stops at the first success.
    First,
    /// The success with the smallest joint change `|q - q0|` among all starts run.
    MinChange,
    /// The success with the smallest residual among all starts run.
    MinResidual,
}

impl Select {
    /// The name the selection is chosen by.
    pub fn name(self) -> &'static str {
        match self {
            Select::First => "first",
            Select::MinChange => "min_change",
            Select::MinResidual => "min_residual",
        }
    }
}

impl FromStr for Select {
    type Err = crate::Error;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "first" => Ok(Select::First),
            "min_change" => Ok(Select::MinChange),
            "min_residual" => Ok(Select::MinResidual),
            _ => Err(crate::Error::bad_argument(
                "select",
                format!("'{s}' is unknown; choose first, min_change or min_residual"),
            )),
        }
    }
}

/// The default number of restarts: the budget with which a solve with default options reaches
/// at least 99.9% of the targets reachable within the limits (measured on 10,000 random Panda
/// poses and NAO arm positions, docs/reliability.md: with restarts that give way after 3
/// iterations without progress, 32 reached 99.79% of the Panda poses and 64 all of them),
/// counted in starts rather than seconds so that the answer for a seed is the same on any
/// machine and thread count.
pub const DEFAULT_RESTARTS: usize = 64;

/// Options of a solve. Build with `SolveOptions::default()` and the `with_*` setters or the
/// public fields.
#[derive(Debug, Clone)]
pub struct SolveOptions {
    /// The solver (default [`Method::Auto`]).
    pub method: Method,
    /// Success tolerance on every equation: position error \[m\] and rotation error \[rad\]
    /// (default 1e-6).
    pub tolerance: f64,
    /// Largest number of iterations per start (default 200).
    pub max_iterations: usize,
    /// The seed's stop on a small correction: a start ends when the RMS of the joint step falls
    /// below this (default 1e-10 rad or m).
    pub step_tolerance: f64,
    /// Extra starts after `q0` (default [`DEFAULT_RESTARTS`]): Algorithm 2's library posture
    /// first, Algorithms 8 and 10's searched start as restart 16, the others random within the
    /// limits (with supports, perturbations of `q0`). With [`Select::First`] they run only while no start
    /// has succeeded, so a target reached from `q0` costs one start and an unreachable one all
    /// of them; 0 is the single start from `q0`.
    pub restarts: usize,
    /// Seed of the random starts; start `i` draws from its own stream (default 0).
    pub seed: u64,
    /// Wall-clock budget of the whole solve (default none).
    pub timeout: Option<Duration>,
    /// Which success to return (default [`Select::First`]).
    pub select: Select,
    /// Joints per iteration for [`Method::TopK`] and [`Method::TopKSeed`] (default 3, seed Algorithm 5).
    pub top_k: usize,
    /// Halve a step that raises the cost (up to 8 times) in the non-damped methods (default
    /// true). False takes the seed's full steps.
    pub line_search: bool,
    /// Largest change of any joint in one step [rad or m] for the non-damped methods (default
    /// 0.5); `f64::INFINITY` takes the seed's unbounded steps.
    pub max_step: f64,
    /// Named start postures for [`Method::PostureLibrary`] and [`Method::MikpStar`], on top of
    /// the model's own library.
    pub postures: Vec<(String, Vec<f64>)>,
    /// Record the residual and step norm of every iteration (default true).
    pub history: bool,
    /// Record the configuration before every iteration in
    /// [`Solution::iterates`](crate::solve::Solution::iterates) (default false: on a model of
    /// many joints it is `dof` values per iteration), e.g. to check a constraint along the
    /// process (the seed's Figure 8-22).
    pub iterates: bool,
    /// Minimal motion (default true): the solve first moves only the joints on the chains from
    /// the root to the targets, then, if that fails, also those between the anchoring support
    /// and the targets and the other supports, and only then every joint
    /// (`solve::chains`), so that chains the problem does not need (the legs and the
    /// other arm of a one-hand reach, the head) do not move. It wraps any method: the literal
    /// seed variants keep their steps. False runs the method on every joint at once, as the
    /// seed's whole-body iteration does.
    pub minimal_motion: bool,
    /// The caller's stop request, polled while solving: the solve then ends with
    /// [`Status::Interrupted`](crate::solve::Status::Interrupted) (default none).
    pub interrupt: Option<Interrupt>,
}

/// A caller's stop request, polled during long computations (for example Python's Ctrl-C
/// check).
///
/// The hook runs only on the thread that created the `Interrupt` (the caller's: a solve checks
/// between iterations and between its parallel waves of starts), at most once per
/// [`Interrupt::PERIOD`] over the life of the `Interrupt` and its clones, the first time one
/// period after [`Interrupt::new`]. Its first true answer sticks and every thread sees it, so
/// the starts running on the thread pool stop at their next iteration.
///
/// ```
/// use mikp_core::problem::{Interrupt, SolveOptions};
/// let stop = Interrupt::new(|| true);
/// assert!(!stop.requested()); // not asked before one period has passed
/// std::thread::sleep(Interrupt::PERIOD);
/// let elsewhere = stop.clone();
/// assert!(!std::thread::spawn(move || elsewhere.requested()).join().unwrap()); // not asked there
/// assert!(stop.requested());
/// let opts = SolveOptions { interrupt: Some(stop), ..SolveOptions::default() };
/// assert!(opts.interrupt.is_some());
/// ```
#[derive(Clone)]
pub struct Interrupt(Arc<Poll>);

struct Poll {
    hook: Box<dyn Fn() -> bool + Send + Sync>,
    owner: std::thread::ThreadId,
    t0: Instant,
    /// When the hook may next be asked, in microseconds since `t0`.
    due: AtomicU64,
    hit: AtomicBool,
}

impl Interrupt {
    /// The least time between two calls of the hook.
    pub const PERIOD: Duration = Duration::from_millis(20);

    /// Wraps `hook`, which answers true to stop.
    pub fn new(hook: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        let period = Self::PERIOD.as_micros() as u64;
        Interrupt(Arc::new(Poll {
            hook: Box::new(hook),
            owner: std::thread::current().id(),
            t0: Instant::now(),
            due: AtomicU64::new(period),
            hit: AtomicBool::new(false),
        }))
    }

    /// Asks every computation polling this `Interrupt` (or a clone) to stop, from any thread.
    pub fn trigger(&self) {
        self.0.hit.store(true, Ordering::Relaxed);
    }

    /// Whether to stop: true once the hook has said so or [`Interrupt::trigger`] was called; on
    /// the creating thread, asks the hook when a
    /// period has passed.
    pub fn requested(&self) -> bool {
        let p = &self.0;
        if p.hit.load(Ordering::Relaxed) {
            return true;
        }
        if std::thread::current().id() != p.owner {
            return false;
        }
        let now = p.t0.elapsed().as_micros() as u64;
        let due = p.due.load(Ordering::Relaxed);
        let next = now + Self::PERIOD.as_micros() as u64;
        if now < due {
            return false;
        }
        p.due.store(next, Ordering::Relaxed);
        let stop = (p.hook)();
        if stop {
            p.hit.store(true, Ordering::Relaxed);
        }
        stop
    }
}

impl fmt::Debug for Interrupt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Interrupt(..)")
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            method: Method::Auto,
            tolerance: 1e-6,
            max_iterations: 200,
            step_tolerance: 1e-10,
            restarts: DEFAULT_RESTARTS,
            seed: 0,
            timeout: None,
            select: Select::First,
            top_k: 3,
            line_search: true,
            max_step: 0.5,
            postures: Vec::new(),
            history: true,
            iterates: false,
            minimal_motion: true,
            interrupt: None,
        }
    }
}

impl SolveOptions {
    /// Sets the method.
    #[must_use]
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Sets the number of extra random starts (see [`SolveOptions::with_seed`] for their seed).
    #[must_use]
    pub fn with_restarts(mut self, restarts: usize) -> Self {
        self.restarts = restarts;
        self
    }

    /// Sets the seed of the random starts.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Sets the time budget of the whole solve.
    ///
    /// ```
    /// use std::time::Duration;
    /// let opts = mikp_core::problem::SolveOptions::default().with_restarts(8).with_seed(1).with_timeout(Duration::from_millis(500));
    /// assert_eq!((opts.restarts, opts.seed, opts.timeout), (8, 1, Some(Duration::from_millis(500))));
    /// ```
    #[must_use]
    pub fn with_timeout(mut self, budget: Duration) -> Self {
        self.timeout = Some(budget);
        self
    }

    /// Sets the iteration budget of each start.
    #[must_use]
    pub fn with_max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }

    /// Sets the success tolerance on every equation \[m and rad\].
    #[must_use]
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// Checks the options: a positive finite tolerance, a step tolerance >= 0, `top_k >= 1`,
    /// a positive `max_step`.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |argument: &str, reason: String| Err(crate::Error::bad_argument(argument, reason));
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("tolerance", format!("must be positive and finite, got {}", self.tolerance));
        }
        if !(self.step_tolerance >= 0.0) {
            return bad("step_tolerance", format!("must be >= 0, got {}", self.step_tolerance));
        }
        if self.top_k == 0 {
            return bad("top_k", "must be at least 1".into());
        }
        if !(self.max_step > 0.0) {
            return bad("max_step", format!("must be positive, got {}", self.max_step));
        }
        Ok(())
    }
}
