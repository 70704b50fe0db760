//! `mikp.Step`, `mikp.Plan` and `Robot.plan`.

use crate::convert::{array_to_py, count, matrix_to_py, pose, pose_to_py, vector};
use crate::errors::PyMikpError;
use crate::signals::{Runs, enter};
use crate::solve::{PySupport, PyTarget, supports_of};
use mikp_core::Model;
use mikp_core::buffer;
use mikp_core::math::{Pose, pose_to_row_major};
use mikp_core::planning::{self, Interpolation, Plan, PlanOptions, Step};
use mikp_core::problem::SolveOptions;
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// One step of a plan: ``targets`` to reach while ``supports`` keep their poses at the
/// step's start.
#[pyclass(frozen, module = "mikp._mikp", name = "Step")]
#[derive(Clone)]
pub(crate) struct PyStep {
    inner: Step,
}

#[pymethods]
impl PyStep {
    #[new]
    #[pyo3(signature = (targets, supports=None))]
    fn new(targets: &Bound<'_, PyAny>, supports: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let targets = if let Ok(t) = targets.cast::<PyTarget>() {
            vec![t.get().inner.clone()]
        } else {
            targets
                .try_iter()
                .map_err(|_| PyTypeError::new_err("targets must be a Target or a sequence of Target"))?
                .map(|t| {
                    let t = t?;
                    t.cast::<PyTarget>()
                        .map(|t| t.get().inner.clone())
                        .map_err(|_| PyTypeError::new_err("targets must hold mikp.Target objects"))
                })
                .collect::<PyResult<_>>()?
        };
        Ok(PyStep { inner: Step { targets, supports: supports_of(supports)? } })
    }

    #[getter]
    fn targets(&self) -> Vec<PyTarget> {
        self.inner.targets.iter().map(|t| PyTarget { inner: t.clone() }).collect()
    }

    #[getter]
    fn supports(&self) -> Vec<PySupport> {
        self.inner.supports.iter().map(|s| PySupport { inner: s.clone() }).collect()
    }
}

/// A float64 vector and matrix handed to Python.
type Array1<'py> = Bound<'py, PyArray1<f64>>;
type Array2<'py> = Bound<'py, PyArray2<f64>>;

/// A planned, timed motion (:meth:`Robot.plan`).
#[pyclass(frozen, module = "mikp._mikp", name = "Plan")]
pub(crate) struct PyPlan {
    model: Arc<Model>,
    inner: Plan,
}

fn poses_to_py<'py>(py: Python<'py>, poses: &[Pose]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut flat = buffer::with_capacity("base poses", poses.len() as u128 * 16).map_err(PyMikpError::from)?;
    flat.extend(poses.iter().flat_map(pose_to_row_major));
    Ok(array_to_py(py, flat, &[poses.len(), 4, 4]))
}

#[pymethods]
impl PyPlan {
    /// (k, dof): the start, then per step its via points (linear plans) or the knots of
    /// its curve (spline and Bezier plans: the start and goal of each step), its goal last.
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let dof = self.model.dof();
        matrix_to_py(py, self.inner.waypoints.concat(), self.inner.waypoints.len(), dof)
    }

    /// (k, 4, 4): the root's world pose at each via point (it moves with supports).
    #[getter]
    fn base_poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        poses_to_py(py, &self.inner.base_poses)
    }

    /// (k,): the time of each via point [s].
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.times)
    }

    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Every step's goal was reached, every sample is within the joint limits and, when
    /// stability was asked for, the plan is :attr:`stable`; otherwise the plan holds the
    /// motion of the steps completed (up to the first one that failed).
    #[getter]
    fn success(&self) -> bool {
        self.inner.success
    }

    /// Stability was asked for and holds at every instant: certified for every interpolation
    /// (see the docs; a spline or Bezier curve as a whole, by a bound on its joint speeds).
    #[getter]
    fn stable(&self) -> bool {
        self.inner.stable
    }

    #[getter]
    fn steps_reached(&self) -> usize {
        self.inner.steps_reached
    }

    /// ``D``, ``L``, ``E`` (seed Eq. 7.1, 7.2-7.6, 7.7), ``min_margin``, ``min_zmp_margin``,
    /// ``min_sigma``, ``max_deviation``, ``accuracy`` (Eq. 7.10-7.11), ``feasible``, and with
    /// :class:`SelfCollision` or :class:`Collision` in ``constraints``: ``min_distance``, the
    /// smallest distance of their pairs at the instants the collision certificate checked
    /// (every instant between via points is certified collision-free; None without them).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.inner.metrics;
        let d = PyDict::new(py);
        d.set_item("D", m.distance)?;
        d.set_item("L", m.length)?;
        d.set_item("E", m.joint_motion)?;
        d.set_item("min_margin", m.min_margin)?;
        d.set_item("min_zmp_margin", m.min_zmp_margin)?;
        d.set_item("min_sigma", m.min_sigma)?;
        d.set_item("max_deviation", m.max_deviation)?;
        d.set_item("accuracy", m.accuracy)?;
        d.set_item("feasible", m.feasible)?;
        d.set_item("min_distance", m.min_distance)?;
        Ok(d)
    }

    /// ``(q, base_pose)`` at time ``t`` [s] (clamped into the plan).
    fn sample<'py>(&self, py: Python<'py>, t: f64) -> PyResult<(Array1<'py>, Array2<'py>)> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!("t must be finite, got {t}")));
        }
        crate::errors::guard(|| {
            let (q, base) = self.inner.sample(&self.model, t);
            Ok((PyArray1::from_vec(py, q), pose_to_py(py, &base)))
        })
    }

    /// ``m`` samples evenly spaced in time, the first at the start and the last at the end:
    /// ``(qs (m, dof), base_poses (m, 4, 4))``.
    ///
    /// Raises:
    ///     ValueError: ``m < 2`` or beyond ``2**63 - 1``.
    ///     TypeError: ``m`` is not an integer (a float, a bool, a string).
    ///     MemoryError: ``m`` samples do not fit in memory (the message gives the bytes).
    fn dense<'py>(
        &self,
        py: Python<'py>,
        m: &Bound<'py, PyAny>,
    ) -> PyResult<(Array2<'py>, Bound<'py, PyArrayDyn<f64>>)> {
        let m = count(m, "m", 2)?;
        crate::errors::guard(|| {
            let model = &self.model;
            let (qs, bases) = enter(py, Runs::Here, |_| self.inner.dense(model, m))?;
            Ok((matrix_to_py(py, qs, m, model.dof()), poses_to_py(py, &bases)?))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(success={}, stable={}, waypoints={}, duration={:.3} s)",
            if self.inner.success { "True" } else { "False" },
            if self.inner.stable { "True" } else { "False" },
            self.inner.waypoints.len(),
            self.inner.duration()
        )
    }
}

/// `interpolation=`, parsed by the core.
pub(crate) fn interpolation_of(name: &str) -> PyResult<Interpolation> {
    Ok(name.parse::<Interpolation>().map_err(PyMikpError::from)?)
}

/// The plan's own keywords (besides the solve options).
pub(crate) struct PlanKeywords<'a> {
    pub(crate) interpolation: &'a str,
    pub(crate) max_deviation: f64,
    pub(crate) joint_precision: f64,
    pub(crate) support_tolerance: f64,
}

/// `Robot.plan`: converts, releases the GIL (calling back for progress), plans.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_steps(
    py: Python<'_>,
    model: &Arc<Model>,
    q0: &Bound<'_, PyAny>,
    steps: &Bound<'_, PyAny>,
    base_pose: Option<&Bound<'_, PyAny>>,
    constraints: Option<&Bound<'_, PyAny>>,
    keywords: PlanKeywords<'_>,
    solve: SolveOptions,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyPlan> {
    let q0 = vector(q0, model.dof(), "q0")?;
    let base = pose(base_pose, "base_pose")?;
    let steps: Vec<Step> = steps
        .try_iter()
        .map_err(|_| PyTypeError::new_err("steps must be a sequence of mikp.Step"))?
        .map(|s| {
            let s = s?;
            s.cast::<PyStep>()
                .map(|s| s.get().inner.clone())
                .map_err(|_| PyTypeError::new_err("steps must hold mikp.Step objects"))
        })
        .collect::<PyResult<_>>()?;
    let mut opts = PlanOptions {
        interpolation: interpolation_of(keywords.interpolation)?,
        max_deviation: keywords.max_deviation,
        joint_precision: keywords.joint_precision,
        support_tolerance: keywords.support_tolerance,
        constraints: crate::constraints::specs_of(constraints)?,
        solve,
        ..PlanOptions::default()
    };
    opts.validate().map_err(PyMikpError::from)?;
    let callback = progress.filter(|p| !p.is_none()).map(|p| p.clone().unbind());
    let inner = enter(py, Runs::Here, |stop| {
        opts.solve.interrupt = Some(stop.interrupt());
        // An exception in the callback stops the plan (at its next solve) and is raised.
        let mut report = |done: usize, total: usize| {
            if let Some(cb) = &callback {
                if let Err(e) = Python::attach(|py| cb.call1(py, (done, total))) {
                    stop.fail(e);
                }
            }
        };
        planning::plan(model, &q0, &base, &steps, &opts, &mut report)
    })?;
    Ok(PyPlan { model: model.clone(), inner })
}
