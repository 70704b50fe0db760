//! The solver family: each method is a step rule (or a start-point search) run by the shared
//! iteration in [`super::descent`].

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

use super::descent::{Attempt, Ctx, descend};
use super::options::Method;
use super::problem::Workspace;

/// Runs one start of `method` (never [`Method::Auto`], which is resolved before).
pub(crate) fn run(method: Method, ctx: &Ctx<'_, '_>, q0: &[f64], ws: &mut Workspace) -> Attempt {
    let n = ctx.problem.model.dof();
    match method {
        Method::Auto | Method::Damped => descend(ctx, q0, ws, &mut Damped::new(n)),
        Method::Basic => descend(ctx, q0, ws, &mut Basic),
        Method::PostureLibrary => {
            let start = init::posture_library(ctx, q0, ws);
            descend(ctx, &start, ws, &mut Basic)
        }
        Method::Prioritized => prioritized::staged(ctx, q0),
        Method::Hierarchical => descend(ctx, q0, ws, &mut prioritized::Hierarchical::default()),
        Method::SingleVariable(rule) => descend(ctx, q0, ws, &mut SingleVariable { rule }),
        Method::TopK => descend(ctx, q0, ws, &mut TopK { k: ctx.opts.top_k }),
        Method::PerChain => descend(ctx, q0, ws, &mut PerChain::default()),
        Method::IntervalInit => {
            let start = init::interval_then_refine(ctx, q0, ws);
            descend(ctx, &start, ws, &mut Basic)
        }
        Method::MikpStar => {
            let start = mikp_star::start(ctx, q0, ws);
            descend(ctx, &start, ws, &mut mikp_star::MikpStar::new(n, ctx.opts.top_k))
        }
    }
}
