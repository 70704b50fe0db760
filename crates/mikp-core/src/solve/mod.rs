//! The Multiple IKP solver family (seed chapters 4 and 5).
//!
//! Build a [`Problem`] from targets and supports, then [`solve`] it with [`SolveOptions`]:
//!
//! ```
//! use mikp_core::solve::{Problem, SolveOptions, Support, Target, solve};
//! use mikp_core::{math::Pose, models};
//! use nalgebra::Vector3;
//!
//! let nao = models::nao();
//! let q0 = nao.neutral();
//! // Raise the right hand (seed 8.1) while both feet stay where they are.
//! let targets = [Target::position("r_gripper", Vector3::new(0.10, -0.10, 0.15))];
//! let supports = [Support::new("l_sole"), Support::new("r_sole")];
//! let problem = Problem::new(&nao, &targets, &supports, &q0, &Pose::identity()).unwrap();
//! let sol = solve(&problem, &q0, &SolveOptions::default()).unwrap();
//! assert!(sol.success, "{sol:?}");
//! ```

mod descent;
mod linalg;
mod methods;
mod multi_start;
mod options;
mod problem;
mod rng;
mod solution;

pub use multi_start::{solve, solve_batch};
pub use options::{Interrupt, Method, Select, SolveOptions, VariableRule};
pub use problem::{Evaluation, Mask, Problem, Support, Target, Workspace};
pub use solution::{IterationRecord, Solution, Status};
