//! Motion between postures (seed chapter 7): joint-space interpolation through via points
//! ([`interpolate`]), the path metrics of section 7.1 ([`metrics`]), speed bounds that certify
//! sampled checks ([`certify`]), collision-free motion between via points ([`collision`]), and plans with stable via points, a time law and the ZMP
//! ([`plan()`]).

pub mod certify;
pub mod collision;
pub mod interpolate;
pub mod metrics;
mod plan;

pub use interpolate::{Interpolation, JointPath};
pub use metrics::{PathMetrics, path_metrics};
pub use plan::{Plan, PlanMetrics, PlanOptions, Segment, Step, min_jerk, plan};
