//! Motion between postures (seed chapter 7): joint-space interpolation through via points
//! ([`interpolate`]), the path metrics of section 7.1 ([`metrics`]), speed bounds that certify
//! sampled checks ([`certify`]), collision-free motion between via points ([`collision`]),
//! time-optimal parameterisation ([`timing`]) and timed segments ([`trajectory`]), the
//! minimum-jerk criterion and shaping ([`shape`]), and plans
//! with stable via points, one smooth path through them, its time law within the joint limits
//! and the ZMP ([`plan()`]).

pub mod certify;
pub mod collision;
pub mod interpolate;
pub mod metrics;
mod plan;
pub mod shape;
pub mod timing;
pub mod trajectory;

pub use interpolate::{Interpolation, JointPath, chord_breaks};
pub use metrics::{PathMetrics, path_metrics, path_metrics_supported};
pub use plan::{
    DEFAULT_MAX_ACCELERATION, EXPORT_PERIOD, LIMIT_ROOM, Plan, PlanMetrics, PlanOptions, Segment, Step, Timing,
    ZMP_ROOM, min_jerk, plan,
};
pub use shape::{JERK_STEP, KNOT_FAMILY, Knots, Smoothing};
pub use trajectory::{Law, State};
