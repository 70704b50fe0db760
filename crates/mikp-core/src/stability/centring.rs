//! `argmin |GCoM(q) - c|^2`: the ground-projected centre of mass drawn towards a point of the
//! ground plane (an optimisation term, seed Eq. 6.3, on the GCoM of Eq. 6.14-6.16), the
//! counterpart of the CoM tasks of Pink, mink and PlaCo for the GCoM. A caller asks for it with
//! `ConstraintSpec::ComCentring` (by default the centroid of the supports' polygon); the
//! planner's CoM-aware via points use it to keep the GCoM near where it was at a step's start
//! (see `planning::plan`), so that the ZMP has room to move the CoM.

use super::SupportPolygon;
use crate::constraints::{Constraint, ConstraintInput, ConstraintKind, OBJECTIVE_PRIORITY};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::problem::Objective;
use nalgebra::{Vector2, Vector3};

/// The term `F = w |GCoM(q) - centre|^2 / 2` as two rows `sqrt(w) (GCoM(q) - centre)`, the
/// GCoM in the coordinates `(u . c, v . c)` of a plane normal to gravity.
#[derive(Debug, Clone)]
pub struct ComCentring {
    /// First plane axis.
    pub u: Vector3<f64>,
    /// Second plane axis.
    pub v: Vector3<f64>,
    /// The point the GCoM is drawn to, in the plane coordinates.
    pub centre: Vector2<f64>,
    /// Weight `w` (> 0).
    pub weight: f64,
    /// Priority (default [`OBJECTIVE_PRIORITY`]).
    pub priority: i64,
}

impl ComCentring {
    /// The default weight: the GCoM in metres against the targets' and supports' equations,
    /// which come first, it pulls the GCoM back in a few tens of iterations on the NAO and Talos
    /// (the planner's measurements with 1, 10 and 100, `docs/benchmarks.md`).
    pub const DEFAULT_WEIGHT: f64 = 10.0;

    /// The GCoM drawn to `centre` (plane coordinates of `polygon`) with weight `weight`.
    pub fn new(polygon: &SupportPolygon, centre: Vector2<f64>, weight: f64) -> Self {
        ComCentring { u: polygon.u, v: polygon.v, centre, weight, priority: OBJECTIVE_PRIORITY }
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
    /// A model with mass (the GCoM exists), a positive finite weight and a finite point.
    fn validate(&self, model: &Model) -> Result<()> {
        if model.total_mass() <= 0.0 {
            return Err(Error::NoMass);
        }
        Objective { weight: self.weight, priority: self.priority }.validate()?;
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        match self.centre.iter().find(|c| !c.is_finite()) {
            Some(&value) => Err(Error::NonFinite { what: "centring point".into(), value }),
            None if !(finite(&self.u) && finite(&self.v)) => {
                Err(Error::bad_argument("ComCentring", "plane axes must be finite"))
            }
            None => Ok(()),
        }
    }
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]) {
        let (com, jc) = (input.com.expect("centring asks for the CoM"), input.com_jacobian.expect("and its Jacobian"));
        let s = self.weight.sqrt();
        let n = input.q.len();
        for (k, axis) in [self.u, self.v].iter().enumerate() {
            value[k] = s * (axis.dot(&com.coords) - self.centre[k]);
            for c in 0..n {
                jacobian[k * n + c] = s * (axis.x * jc[(0, c)] + axis.y * jc[(1, c)] + axis.z * jc[(2, c)]);
            }
        }
    }
}
