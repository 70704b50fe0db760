//! `argmin |GCoM(q) - c|^2`: the ground-projected centre of mass drawn towards a point of the
//! support polygon's plane (an optimisation term, seed Eq. 6.3, on the GCoM of Eq. 6.14-6.16).
//! The planner keeps the GCoM of a step's via points near where it was at the step's start with
//! it (see `planning::plan`), so that the ZMP has room to move the CoM.

use super::SupportPolygon;
use crate::constraints::{Constraint, ConstraintInput, ConstraintKind, OBJECTIVE_PRIORITY};
use nalgebra::Vector2;

/// The term `F = w |GCoM(q) - centre|^2 / 2` as two rows `sqrt(w) (GCoM(q) - centre)` in the
/// polygon's plane coordinates.
#[derive(Debug, Clone)]
pub struct ComCentring {
    /// The polygon whose plane the GCoM is projected on.
    pub polygon: SupportPolygon,
    /// The point the GCoM is drawn to, in the polygon's plane coordinates.
    pub centre: Vector2<f64>,
    /// Weight `w` (> 0).
    pub weight: f64,
    /// Priority (default [`OBJECTIVE_PRIORITY`]).
    pub priority: i64,
}

impl ComCentring {
    /// The GCoM drawn to `centre` (plane coordinates of `polygon`) with weight `weight`.
    pub fn new(polygon: SupportPolygon, centre: Vector2<f64>, weight: f64) -> Self {
        ComCentring { polygon, centre, weight, priority: OBJECTIVE_PRIORITY }
    }
}

impl Constraint for ComCentring {
    fn name(&self) -> &str {
        "com_centring"
    }
    fn kind(&self) -> ConstraintKind {
        ConstraintKind::Objective
    }
    fn priority(&self) -> i64 {
        self.priority
    }
    fn dim(&self) -> usize {
        2
    }
    fn needs_com(&self) -> bool {
        true
    }
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]) {
        let (com, jc) = (input.com.expect("centring asks for the CoM"), input.com_jacobian.expect("and its Jacobian"));
        let s = self.weight.sqrt();
        let g = self.polygon.project(&com) - self.centre;
        let n = input.q.len();
        for (k, axis) in [self.polygon.u, self.polygon.v].iter().enumerate() {
            value[k] = s * g[k];
            for c in 0..n {
                jacobian[k * n + c] = s * (axis.x * jc[(0, c)] + axis.y * jc[(1, c)] + axis.z * jc[(2, c)]);
            }
        }
    }
}
