//! Optimisation terms (seed Eq. 6.3): the smallest joint change from `q0`, and the closeness
//! to a reference posture. Each is `F = w |q - q_ref|^2 / 2`, as rows `sqrt(w) (q - q_ref)`.

use super::{Constraint, ConstraintInput, ConstraintKind, OBJECTIVE_PRIORITY};
use crate::error::{Error, Result};
use crate::model::Model;

/// The checks both terms share: `values` (the reference's length) matches the model's dof, and
/// the weight is positive and finite.
fn check(name: &str, weight: f64, values: usize, model: &Model) -> Result<()> {
    if values != model.dof() {
        return Err(Error::DimensionMismatch {
            what: format!("{name} objective"),
            expected: format!("{} values (dof)", model.dof()),
            found: format!("{values} values"),
        });
    }
    if !(weight.is_finite() && weight > 0.0) {
        return Err(Error::bad_argument(
            &format!("{name} weight"),
            format!("must be positive and finite, got {weight}"),
        ));
    }
    Ok(())
}

fn rows(weight: f64, q: &[f64], reference: &[f64], value: &mut [f64], jacobian: &mut [f64]) {
    let n = q.len();
    let s = weight.sqrt();
    jacobian.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        value[i] = s * (q[i] - reference[i]);
        jacobian[i * n + i] = s;
    }
}

/// `argmin |q - q0|`: prefer the answer closest to the start.
#[derive(Debug, Clone)]
pub struct JointChange {
    /// Weight `w` (> 0).
    pub weight: f64,
    /// Priority (default [`OBJECTIVE_PRIORITY`]).
    pub priority: i64,
    dof: usize,
}

impl JointChange {
    /// The term for a model with `dof` coordinates.
    pub fn new(dof: usize, weight: f64) -> Self {
        JointChange { weight, priority: OBJECTIVE_PRIORITY, dof }
    }
}

impl Constraint for JointChange {
    fn name(&self) -> &str {
        "joint_change"
    }
    fn kind(&self) -> ConstraintKind {
        ConstraintKind::Objective
    }
    fn priority(&self) -> i64 {
        self.priority
    }
    fn dim(&self) -> usize {
        self.dof
    }
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]) {
        rows(self.weight, input.q, input.q0, value, jacobian);
    }
    fn validate(&self, model: &Model) -> Result<()> {
        check(self.name(), self.weight, self.dof, model)
    }
}

/// `argmin |q - q_ref|`: posture regularisation towards a reference configuration.
#[derive(Debug, Clone)]
pub struct PostureRegularization {
    /// The reference configuration.
    pub posture: Vec<f64>,
    /// Weight `w` (> 0).
    pub weight: f64,
    /// Priority (default [`OBJECTIVE_PRIORITY`]).
    pub priority: i64,
}

impl PostureRegularization {
    /// The term towards `posture` with weight `weight`.
    pub fn new(posture: Vec<f64>, weight: f64) -> Self {
        PostureRegularization { posture, weight, priority: OBJECTIVE_PRIORITY }
    }
}

impl Constraint for PostureRegularization {
    fn name(&self) -> &str {
        "posture"
    }
    fn kind(&self) -> ConstraintKind {
        ConstraintKind::Objective
    }
    fn priority(&self) -> i64 {
        self.priority
    }
    fn dim(&self) -> usize {
        self.posture.len()
    }
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]) {
        rows(self.weight, input.q, &self.posture, value, jacobian);
    }
    fn validate(&self, model: &Model) -> Result<()> {
        check(self.name(), self.weight, self.posture.len(), model)?;
        match self.posture.iter().find(|v| !v.is_finite()) {
            Some(&value) => Err(Error::NonFinite { what: "posture objective".into(), value }),
            None => Ok(()),
        }
    }
}
