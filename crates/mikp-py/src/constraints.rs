//! `mikp.Stability`, `mikp.JointChange`, `mikp.Posture`: constraint specifications passed as
//! `constraints=[...]`, bound to a problem when it is built.

use crate::convert::{array_to_py, matrix_rows, vector};
use mikp_core::constraints::{JointChange, PostureRegularization};
use mikp_core::solve::Problem;
use nalgebra::Vector3;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::sync::Arc;

/// Whole-body static stability: the GCoM at least `margin` inside the support polygon.
#[pyclass(frozen, module = "mikp._mikp", name = "Stability")]
#[derive(Clone)]
pub(crate) struct PyStability {
    margin: f64,
    gravity: Vector3<f64>,
    priority: Option<i64>,
}

pub(crate) fn gravity_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(-Vector3::z()),
        Some(g) => {
            let v = vector(g, 3, "gravity")?;
            let g = Vector3::new(v[0], v[1], v[2]);
            if mikp_core::math::unit_direction(&g).is_none() {
                return Err(PyValueError::new_err("gravity has zero length"));
            }
            Ok(g)
        }
    }
}

impl PyStability {
    pub(crate) fn gravity_vector(&self) -> Vector3<f64> {
        self.gravity
    }

    pub(crate) fn required_margin(&self) -> f64 {
        self.margin
    }
}

#[pymethods]
impl PyStability {
    #[new]
    #[pyo3(signature = (margin=0.01, *, gravity=None, priority=None))]
    fn new(margin: f64, gravity: Option<&Bound<'_, PyAny>>, priority: Option<i64>) -> PyResult<Self> {
        if !margin.is_finite() {
            return Err(PyValueError::new_err(format!("margin must be finite, got {margin}")));
        }
        Ok(PyStability { margin, gravity: gravity_of(gravity)?, priority })
    }

    #[getter]
    fn margin(&self) -> f64 {
        self.margin
    }

    #[getter]
    fn gravity(&self) -> [f64; 3] {
        [self.gravity.x, self.gravity.y, self.gravity.z]
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.priority.unwrap_or(mikp_core::constraints::STABILITY_PRIORITY)
    }

    fn __repr__(&self) -> String {
        format!("Stability(margin={}, gravity={:?}, priority={})", self.margin, self.gravity(), self.priority())
    }
}

/// The optimisation term `argmin |q - q0|` (smallest joint change).
#[pyclass(frozen, module = "mikp._mikp", name = "JointChange")]
#[derive(Clone)]
pub(crate) struct PyJointChange {
    weight: f64,
    priority: i64,
}

fn check_weight(weight: f64) -> PyResult<f64> {
    if weight.is_finite() && weight > 0.0 {
        Ok(weight)
    } else {
        Err(PyValueError::new_err(format!("weight must be positive and finite, got {weight}")))
    }
}

#[pymethods]
impl PyJointChange {
    #[new]
    #[pyo3(signature = (weight=1e-3, *, priority=1_000_000))]
    fn new(weight: f64, priority: i64) -> PyResult<Self> {
        Ok(PyJointChange { weight: check_weight(weight)?, priority })
    }

    #[getter]
    fn weight(&self) -> f64 {
        self.weight
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.priority
    }
}

/// The optimisation term `argmin |q - posture|` (posture regularisation).
#[pyclass(frozen, module = "mikp._mikp", name = "Posture")]
#[derive(Clone)]
pub(crate) struct PyPosture {
    posture: Vec<f64>,
    weight: f64,
    priority: i64,
}

#[pymethods]
impl PyPosture {
    #[new]
    #[pyo3(signature = (q, weight=1e-3, *, priority=1_000_000))]
    fn new(q: &Bound<'_, PyAny>, weight: f64, priority: i64) -> PyResult<Self> {
        let n = crate::convert::shape_of(q, "q")?.first().copied().unwrap_or(0);
        Ok(PyPosture { posture: vector(q, n, "q")?, weight: check_weight(weight)?, priority })
    }

    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArrayDyn<f64>> {
        array_to_py(py, self.posture.clone(), &[self.posture.len()])
    }

    #[getter]
    fn weight(&self) -> f64 {
        self.weight
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.priority
    }
}

// The Python default priority of objectives is written out in the signatures (1_000_000);
// keep it equal to the core's.
const _: () = assert!(mikp_core::constraints::OBJECTIVE_PRIORITY == 1_000_000);

/// A constraint specification extracted from Python.
#[derive(Clone)]
pub(crate) enum Spec {
    Stability(PyStability),
    JointChange(PyJointChange),
    Posture(PyPosture),
}

/// The `constraints=` argument.
pub(crate) fn specs_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Spec>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Vec::new()) };
    let one = |item: &Bound<'_, PyAny>| -> PyResult<Spec> {
        if let Ok(s) = item.cast::<PyStability>() {
            Ok(Spec::Stability(s.get().clone()))
        } else if let Ok(s) = item.cast::<PyJointChange>() {
            Ok(Spec::JointChange(s.get().clone()))
        } else if let Ok(s) = item.cast::<PyPosture>() {
            Ok(Spec::Posture(s.get().clone()))
        } else {
            Err(PyTypeError::new_err("constraints must hold mikp.Stability, mikp.JointChange or mikp.Posture objects"))
        }
    };
    if let Ok(s) = one(obj) {
        return Ok(vec![s]);
    }
    obj.try_iter()
        .map_err(|_| PyTypeError::new_err("constraints must be a sequence of constraint objects"))?
        .map(|i| one(&i?))
        .collect()
}

/// Binds the specifications to `problem`.
pub(crate) fn apply<'m>(problem: Problem<'m>, specs: &[Spec]) -> mikp_core::Result<Problem<'m>> {
    let dof = problem.model().dof();
    let mut p = problem;
    for spec in specs {
        p = match spec {
            Spec::Stability(s) => p.with_stability(s.margin, s.gravity, s.priority)?,
            Spec::JointChange(j) => {
                let mut c = JointChange::new(dof, j.weight);
                c.priority = j.priority;
                p.with_constraint(Arc::new(c))?
            }
            Spec::Posture(s) => {
                if s.posture.len() != dof {
                    return Err(mikp_core::Error::DimensionMismatch {
                        what: "Posture q".into(),
                        expected: format!("{dof} values (dof)"),
                        found: format!("{} values", s.posture.len()),
                    });
                }
                let mut c = PostureRegularization::new(s.posture.clone(), s.weight);
                c.priority = s.priority;
                p.with_constraint(Arc::new(c))?
            }
        };
    }
    Ok(p)
}

/// `contacts=` of a support: a (k, 3) array in the link frame.
pub(crate) fn contacts_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<nalgebra::Point3<f64>>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    let (flat, rows) = matrix_rows(obj, 3, "contacts")?;
    if rows == 0 {
        return Err(PyValueError::new_err("contacts must hold at least one point"));
    }
    Ok(Some(flat.chunks(3).map(|c| nalgebra::Point3::new(c[0], c[1], c[2])).collect()))
}
