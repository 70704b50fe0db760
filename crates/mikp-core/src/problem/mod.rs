//! The description of a Multiple IKP (seed section 4.1.2), as plain data below every solver:
//! the [`terms`](Target) (targets, supports, masks), the constraints asked for
//! ([`ConstraintSpec`]), the solve options with their defaults ([`SolveOptions`]) and the whole
//! question ([`Spec`]). Nothing here needs a model; [`Spec::build`] resolves a spec against one
//! into a [`crate::solve::Problem`].

mod options;
mod spec;
mod terms;

pub use options::{DEFAULT_RESTARTS, Interrupt, Method, Select, SolveOptions, VariableRule};
pub use spec::{Clearance, ConstraintSpec, Objective, Spec, Stability, StabilityModel};
pub use terms::{Mask, Support, Target};
