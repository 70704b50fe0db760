//! The Multiple IKP solver family (seed chapters 4 and 5).
//!
//! Describe the question as a [`crate::problem::Spec`] and [`Spec::solve`](crate::problem::Spec::solve)
//! it, or [`Spec::build`](crate::problem::Spec::build) the [`Problem`] and [`solve`] that:
//!
//! ```
//! use mikp_core::problem::{Spec, Support, Target};
//! use nalgebra::Vector3;
//!
//! let nao = mikp_core::models::nao();
//! // Raise the right hand (seed 8.1) while both feet stay where they are.
//! let spec = Spec::new(vec![Target::position("r_gripper", Vector3::new(0.10, -0.10, 0.15))])
//!     .supports(vec![Support::new("l_sole"), Support::new("r_sole")]);
//! let sol = spec.solve(&nao).unwrap();
//! assert!(sol.success, "{sol:?}");
//! ```
//!
//! - [`Problem`] ([`problem`](self::Problem)): a spec resolved against a model; the implied base
//!   pose ([`Anchor`]).
//! - `assembly`: the stacked residual and Jacobian at a configuration ([`Evaluation`]).
//! - `workspace`: the reusable buffers of one thread ([`Workspace`]).
//! - `active_set`: the linearised active set of the inequality constraints.
//! - `descent`: the iteration every method shares; `methods`: the registry of methods.
//! - `chains`: chain selection, the joints each stage of a minimal-motion solve may move.
//! - `multi_start`: restarts in parallel, selection, the fresh check ([`solve`], [`solve_batch`]).

mod active_set;
mod assembly;
pub(crate) mod chains;
mod descent;
mod linalg;
mod methods;
mod multi_start;
mod problem;
pub(crate) mod rng;
mod solution;
mod workspace;

pub use assembly::Evaluation;
pub(crate) use descent::Effort;
pub use methods::{Method, VariableRule};
pub(crate) use multi_start::{FirstStart, solve_from, solve_in, solve_staged};
pub use multi_start::{solve, solve_batch};
pub(crate) use problem::Detached;
pub use problem::{Anchor, Problem};
pub use solution::{IterationRecord, Solution, Status};
pub use workspace::Workspace;
