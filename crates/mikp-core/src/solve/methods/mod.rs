//! The solver family and its registry. A method is a name, a start strategy and a step rule
//! run by the shared iteration in [`super::descent`]: [`REGISTRY`] lists every method once
//! (name, variant, runner), and [`Method::name`], its parsing and the dispatch all read it.
//! Adding a method is a variant of [`Method`], a row of [`REGISTRY`] and, for a new step rule,
//! its own module here.

mod basic;
mod damped;
pub(crate) mod init;
mod mikp_star;
mod per_chain;
pub(crate) mod prioritized;
mod single_variable;
mod top_k;

pub(crate) use basic::Basic;
pub(crate) use damped::Damped;
pub(crate) use per_chain::PerChain;
pub(crate) use single_variable::SingleVariable;
pub(crate) use top_k::TopK;

use mikp_star::Variants;
use top_k::Ranking;

use super::descent::{Attempt, Ctx, descend};
use super::workspace::Workspace;
use std::fmt;
use std::str::FromStr;

/// How a single-variable solver picks its joint each iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableRule {
    /// The largest predicted reduction `(J_j^T L)^2 / |J_j|^2`: exact coordinate descent on the
    /// linearised problem, which converges (the default).
    PredictedReduction,
    /// Seed Algorithm 4: the largest diagonal entry of `J^T J` (ignores the residual; may stall).
    Diagonal,
    /// Seed Algorithm 6: the largest column sum of `|J|` (ignores the residual; may stall).
    ColumnSum,
}

/// The solver family (each its own module under `solve::methods`), selectable by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// `damped` without priority levels, `hierarchical` with them.
    Auto,
    /// Algorithm 1: Gauss-Newton with the SVD pseudo-inverse.
    Basic,
    /// Algorithm 2 start (posture library), then Algorithm 1.
    PostureLibrary,
    /// Algorithm 3: priority groups solved stage by stage.
    Prioritized,
    /// Strict hierarchy: each priority level moves only in the null space of the higher ones.
    Hierarchical,
    /// Algorithms 4 and 6 (and the default coordinate-descent rule): one joint per iteration.
    SingleVariable(VariableRule),
    /// Algorithm 5: the `top_k` most effective joints per iteration, ranked by the predicted
    /// reduction (changed, because it is what the step lowers; see `top_k_seed`).
    TopK,
    /// Algorithm 5 as in the seed: the `top_k` joints of least residual norm after their own
    /// correction (the seed's line 11).
    TopKSeed,
    /// Algorithm 7: the one chain that lowers the residual most per iteration.
    PerChain,
    /// Algorithms 8 and 10: interval search and range refinement for the start, each kept
    /// where it lowers the residual, then Algorithm 1 (Algorithm 10 changed, because the seed's
    /// per-equation ranges are usually empty: it refines on the summed residual).
    IntervalInit,
    /// Algorithms 8 and 10 as in the seed (per-equation extremum analysis, "empty range: stop"),
    /// then Algorithm 1.
    IntervalInitSeed,
    /// Algorithm 9 (MIKP*): per-iteration choice among the variants, with Algorithm 2/8/10
    /// starts (changed, because the seed's variants can all stall: the damped step is added).
    MikpStar,
    /// Algorithm 9 as in the seed: Algorithm 2 then 8 for the start, then per iteration the best
    /// of Algorithms 1, 3, 5 (the seed's norm), 4 and 7.
    MikpStarSeed,
    /// Damped least squares (Levenberg-Marquardt) with adaptive damping and limit handling.
    Damped,
}

/// How one start of a method runs: from `q0`, with the workspace of its thread.
type Runner = fn(&Ctx<'_, '_>, &[f64], &mut Workspace) -> Attempt;

/// One method of the registry.
struct Entry {
    name: &'static str,
    method: Method,
    run: Runner,
}

/// Every method: the name it is selected by, its variant, and how one start runs
/// ([`Method::Auto`] runs as [`Method::Damped`] when called directly; [`super::solve`] resolves
/// it first).
const REGISTRY: [Entry; 16] = [
    Entry { name: "auto", method: Method::Auto, run: |c, q, ws| descend(c, q, ws, &mut Damped::new()) },
    Entry { name: "basic", method: Method::Basic, run: |c, q, ws| descend(c, q, ws, &mut Basic) },
    Entry {
        name: "posture_library",
        method: Method::PostureLibrary,
        run: |c, q, ws| {
            let start = init::posture_library(c, q, ws);
            descend(c, &start, ws, &mut Basic)
        },
    },
    Entry { name: "prioritized", method: Method::Prioritized, run: |c, q, _| prioritized::staged(c, q) },
    Entry {
        name: "hierarchical",
        method: Method::Hierarchical,
        run: |c, q, ws| descend(c, q, ws, &mut prioritized::Hierarchical::default()),
    },
    Entry {
        name: "single_variable",
        method: Method::SingleVariable(VariableRule::PredictedReduction),
        run: |c, q, ws| descend(c, q, ws, &mut SingleVariable { rule: VariableRule::PredictedReduction }),
    },
    Entry {
        name: "single_variable_diagonal",
        method: Method::SingleVariable(VariableRule::Diagonal),
        run: |c, q, ws| descend(c, q, ws, &mut SingleVariable { rule: VariableRule::Diagonal }),
    },
    Entry {
        name: "single_variable_column_sum",
        method: Method::SingleVariable(VariableRule::ColumnSum),
        run: |c, q, ws| descend(c, q, ws, &mut SingleVariable { rule: VariableRule::ColumnSum }),
    },
    Entry {
        name: "top_k",
        method: Method::TopK,
        run: |c, q, ws| descend(c, q, ws, &mut TopK { k: c.opts.top_k, ranking: Ranking::PredictedReduction }),
    },
    Entry {
        name: "top_k_seed",
        method: Method::TopKSeed,
        run: |c, q, ws| descend(c, q, ws, &mut TopK { k: c.opts.top_k, ranking: Ranking::SeedNorm }),
    },
    Entry { name: "per_chain", method: Method::PerChain, run: |c, q, ws| descend(c, q, ws, &mut PerChain::default()) },
    Entry {
        name: "interval_init",
        method: Method::IntervalInit,
        run: |c, q, ws| {
            let start = init::interval_then_refine(c, q, ws);
            descend(c, &start, ws, &mut Basic)
        },
    },
    Entry {
        name: "interval_init_seed",
        method: Method::IntervalInitSeed,
        run: |c, q, ws| {
            let start = init::interval_then_extremum_ranges(c, q, ws);
            descend(c, &start, ws, &mut Basic)
        },
    },
    Entry { name: "mikp_star", method: Method::MikpStar, run: |c, q, ws| mikp_star(c, q, ws, Variants::Improved) },
    Entry { name: "mikp_star_seed", method: Method::MikpStarSeed, run: |c, q, ws| mikp_star(c, q, ws, Variants::Seed) },
    Entry { name: "damped", method: Method::Damped, run: |c, q, ws| descend(c, q, ws, &mut Damped::new()) },
];

/// One start of Algorithm 9 with `variants`.
fn mikp_star(c: &Ctx<'_, '_>, q: &[f64], ws: &mut Workspace, variants: Variants) -> Attempt {
    let start = mikp_star::start(c, q, ws, variants);
    descend(c, &start, ws, &mut mikp_star::MikpStar::new(q.len(), c.opts.top_k, variants))
}

impl Method {
    /// The name the method is selected by.
    pub fn name(self) -> &'static str {
        entry(self).name
    }

    /// Every method's name, in the registry's order.
    pub fn names() -> impl Iterator<Item = &'static str> {
        REGISTRY.iter().map(|e| e.name)
    }

    /// Every method, in the registry's order.
    pub fn all() -> impl Iterator<Item = Method> {
        REGISTRY.iter().map(|e| e.method)
    }

    /// Whether every start of the method begins with the seed's start search (Algorithm 2's
    /// library posture, Algorithms 8 and 10's interval search), so that a multi-start's
    /// strategy restarts would only repeat it.
    pub(crate) fn searches_its_start(self) -> bool {
        matches!(
            self,
            Method::PostureLibrary
                | Method::IntervalInit
                | Method::IntervalInitSeed
                | Method::MikpStar
                | Method::MikpStarSeed
        )
    }
}

fn entry(method: Method) -> &'static Entry {
    REGISTRY.iter().find(|e| e.method == method).expect("every method is in the registry")
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = crate::Error;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        REGISTRY.iter().find(|e| e.name == s).map(|e| e.method).ok_or_else(|| {
            crate::Error::bad_argument(
                "method",
                format!("'{s}' is unknown; choose one of {}", Method::names().collect::<Vec<_>>().join(", ")),
            )
        })
    }
}

/// Runs one start of `method` from `q0`.
pub(crate) fn run(method: Method, ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Attempt {
    (entry(method).run)(ctx, q0, ws)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_names_are_unique_and_parse_back() {
        let names: Vec<&str> = Method::names().collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        for m in Method::all() {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
    }
}
