//! The constraint framework (seed section 6.1): besides the kinematic equations, a constrained
//! Multiple IKP has
//! - ranges (joint limits, Eq. 6.1), which every solver keeps in every iterate;
//! - physical or geometric constraints `C(q) = 0` or `C(q) >= 0` (Eq. 6.2), which add rows to
//!   the Jacobian: [`ConstraintKind::Equality`] and [`ConstraintKind::Inequality`];
//! - optimisation terms `argmin F(q)` (Eq. 6.3), solved as least-squares rows `r(q) -> 0` with
//!   `F = |r|^2 / 2`: [`ConstraintKind::Objective`].
//!
//! A constraint implements [`Constraint`] (value and Jacobian); the built-in ones are
//! [`crate::stability::StabilityConstraint`], [`JointChange`] and [`PostureRegularization`].
//! Priorities follow the seed (section 6.2): stability first ([`STABILITY_PRIORITY`]), the
//! kinematic targets next (their `priority`, 0 by default), optimisation last
//! ([`OBJECTIVE_PRIORITY`]); every constraint's priority can be overridden. Supports (the
//! kinematic loops) always come before everything.
//!
//! Inequalities are handled as an active set: a row whose value is below its activation band
//! becomes an equation that holds it at half the band above its bound, an inactive row has no
//! effect. This is the smooth, linearisable form the solvers need (the seed's inside test,
//! Eq. 6.33, is piecewise constant).

mod objectives;

pub use objectives::{JointChange, PostureRegularization};

use crate::error::Result;
use crate::kinematics::KinematicsData;
use crate::model::Model;
use nalgebra::{Matrix3xX, Point3};
use std::fmt;

/// Default priority of stability constraints (before the targets' default 0).
pub const STABILITY_PRIORITY: i64 = -1;
/// Default priority of optimisation terms (after every target).
pub const OBJECTIVE_PRIORITY: i64 = 1_000_000;

/// What a constraint's rows mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    /// `C(q) = 0`: counts for success (within the tolerance).
    Equality,
    /// `C(q) >= 0`: counts for success (no row below minus the tolerance).
    Inequality,
    /// `C(q) -> 0` in the least-squares sense: shapes the answer, never decides success.
    Objective,
}

/// What a constraint sees at the configuration being evaluated.
#[derive(Debug)]
pub struct ConstraintInput<'a> {
    /// The model.
    pub model: &'a Model,
    /// World poses of every link (with the base implied by the supports, if any).
    pub data: &'a KinematicsData,
    /// The configuration.
    pub q: &'a [f64],
    /// The start configuration of the solve.
    pub q0: &'a [f64],
    /// The whole-body centre of mass in the world (when some constraint asked for it).
    pub com: Option<Point3<f64>>,
    /// Its Jacobian in world axes, relative to the anchoring support when there is one (the
    /// base then moves with `q`).
    pub com_jacobian: Option<&'a Matrix3xX<f64>>,
}

/// A constraint or optimisation term: rows `C(q)` and their Jacobian `dC/dq`.
pub trait Constraint: fmt::Debug + Send + Sync {
    /// A short name for reports.
    fn name(&self) -> &str;
    /// Equality, inequality or objective.
    fn kind(&self) -> ConstraintKind;
    /// Priority level: lower comes first (see the module docs).
    fn priority(&self) -> i64;
    /// Number of rows.
    fn dim(&self) -> usize;
    /// Whether [`ConstraintInput::com`] and [`ConstraintInput::com_jacobian`] are needed.
    fn needs_com(&self) -> bool {
        false
    }
    /// For inequalities: rows below this value are active (held at half of it).
    fn activation(&self) -> f64 {
        1e-4
    }
    /// For inequalities: the value row `row` is held at while active, and below which it is
    /// active; half of [`Constraint::activation`] unless a row cannot get that far.
    fn hold(&self, row: usize) -> f64 {
        let _ = row;
        0.5 * self.activation()
    }
    /// Writes `C(q)` (`dim` values) and `dC/dq` (`dim x dof`, row-major).
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]);
    /// How far the constraint is from holding at `input`, given its rows `value` there (0 when
    /// it holds; success needs at most the tolerance). By default the largest row error: `|C|`
    /// for equalities, `-C` for inequalities, 0 for objectives. A constraint whose rows only
    /// approximate it measures the real thing here.
    fn violation(&self, input: &ConstraintInput<'_>, value: &[f64]) -> f64 {
        let _ = input;
        match self.kind() {
            ConstraintKind::Equality => value.iter().fold(0.0, |m, v| m.max(v.abs())),
            ConstraintKind::Inequality => value.iter().fold(0.0, |m, v| m.max(-v)),
            ConstraintKind::Objective => 0.0,
        }
    }

    /// Checks that the constraint fits `model` (sizes, weights), before
    /// [`crate::problem::Spec::build`] takes it; nothing to check by default.
    fn validate(&self, model: &Model) -> Result<()> {
        let _ = model;
        Ok(())
    }
}
