//! `mikp.Step`, `mikp.Plan` and `Robot.plan`.

use crate::convert::{array_to_py, count, matrix_to_py, pose, pose_to_py, vector};
use crate::errors::PyMikpError;
use crate::signals::{Runs, enter};
use crate::solve::{PySupport, PyTarget, supports_of};
use mikp_core::Model;
use mikp_core::buffer;
use mikp_core::math::{Pose, pose_to_row_major};
use mikp_core::planning::{self, Interpolation, Plan, PlanOptions, Smoothing, Step, Timing};
use mikp_core::problem::SolveOptions;
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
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
    /// (k, dof): the start, then every via point the motion passes through (for Bezier
    /// plans, each step's goal), the last step's goal last.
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

    /// Every step's goal was reached, every sample is within the joint limits, when
    /// stability was asked for the plan is :attr:`stable`, and with ``timing="optimal"`` every
    /// checked instant keeps the velocity and acceleration limits and the ZMP margin;
    /// otherwise the plan holds the motion of the steps completed (up to the first one that
    /// failed).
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
    /// ``min_sigma``, ``max_deviation``, ``accuracy`` (the aggregated deviation of the
    /// target point from its straight line, as the seed's Figures 7-8 to 7-10 plot it: the
    /// position errors ``joint_precision`` propagates to at every via point after the start,
    /// Eq. 7.10-7.11, summed, plus ``max_deviation``), ``feasible``, and of the
    /// timed motion ``max_velocity_ratio`` and ``max_acceleration_ratio`` (the largest joint
    /// speed and acceleration as fractions of their limits, at the dense checks) and ``jerk``:
    /// the integral of the squared Cartesian jerk of the jerk point (``jerk_link``, by
    /// default the first step's first target point)
    /// [m^2/s^5] (the seed's minimum-jerk criterion, Eq. 6.34-6.39), by finite differences
    /// of its world positions every millisecond; with :class:`SelfCollision` or
    /// :class:`Collision` in ``constraints``, ``min_distance``: a certified lower bound on the
    /// smallest distance of their pairs at every instant of the motion (pairs farther than
    /// 0.25 m count as 0.25 m away; None without them). A successful plan keeps at least half
    /// of each constraint's margin at every instant between via points (the via points keep
    /// all of it), by conservative advancement on a bound of how fast the links move.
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
        d.set_item("max_velocity_ratio", m.max_velocity_ratio)?;
        d.set_item("max_acceleration_ratio", m.max_acceleration_ratio)?;
        d.set_item("jerk", m.jerk)?;
        d.set_item("min_distance", m.min_distance)?;
        Ok(d)
    }

    /// ``(q, base_pose)`` at time ``t`` [s] (clamped into the plan); with
    /// ``derivatives=True``, ``(q, qd, qdd, base_pose)``: the joint velocities [rad/s] and
    /// accelerations [rad/s^2] too.
    #[pyo3(signature = (t, derivatives=false), text_signature = "(self, t, derivatives=False)")]
    fn sample<'py>(&self, py: Python<'py>, t: f64, derivatives: bool) -> PyResult<Bound<'py, PyTuple>> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!("t must be finite, got {t}")));
        }
        crate::errors::guard(|| {
            let s = self.inner.state(&self.model, t, &mut mikp_core::KinematicsData::new(&self.model));
            let (q, base) = (PyArray1::from_vec(py, s.q).into_any(), pose_to_py(py, &s.base).into_any());
            if derivatives {
                PyTuple::new(
                    py,
                    [q, PyArray1::from_vec(py, s.qd).into_any(), PyArray1::from_vec(py, s.qdd).into_any(), base],
                )
            } else {
                PyTuple::new(py, [q, base])
            }
        })
    }

    /// The motion sampled every ``dt`` seconds from 0, its end included (the last interval
    /// may be shorter): ``(t (k,), q (k, dof), qd (k, dof), qdd (k, dof), base_poses (k, 4,
    /// 4))``.
    ///
    /// Raises:
    ///     ValueError: ``dt`` is not positive and finite.
    ///     MemoryError: the samples do not fit in memory.
    #[pyo3(text_signature = "(self, dt)")]
    #[allow(clippy::type_complexity)]
    fn at_rate<'py>(
        &self,
        py: Python<'py>,
        dt: f64,
    ) -> PyResult<(Array1<'py>, Array2<'py>, Array2<'py>, Array2<'py>, Bound<'py, PyArrayDyn<f64>>)> {
        crate::errors::guard(|| {
            let model = &self.model;
            let (ts, qs, qds, qdds, bases) = enter(py, Runs::Here, |_| self.inner.at_rate(model, dt))?;
            let (k, dof) = (ts.len(), model.dof());
            Ok((
                PyArray1::from_vec(py, ts),
                matrix_to_py(py, qs, k, dof),
                matrix_to_py(py, qds, k, dof),
                matrix_to_py(py, qdds, k, dof),
                poses_to_py(py, &bases)?,
            ))
        })
    }

    /// Writes the motion sampled every ``dt`` seconds (:meth:`at_rate`) to ``path`` as a
    /// NumPy ``.npz`` archive of ``t``, ``q``, ``qd``, ``qdd``, ``base_poses``,
    /// ``joint_names``, ``waypoints``, ``times`` (of the via points), ``velocity_limits`` and
    /// ``acceleration_limits``.
    ///
    /// Raises:
    ///     ValueError: ``dt`` is not positive and finite.
    ///     OSError: the file cannot be written.
    #[pyo3(signature = (path, dt=planning::EXPORT_PERIOD), text_signature = "(self, path, dt=0.001)")]
    fn to_npz(&self, py: Python<'_>, path: &Bound<'_, PyAny>, dt: f64) -> PyResult<()> {
        let (t, q, qd, qdd, bases) = self.at_rate(py, dt)?;
        let arrays = PyDict::new(py);
        arrays.set_item("t", t)?;
        arrays.set_item("q", q)?;
        arrays.set_item("qd", qd)?;
        arrays.set_item("qdd", qdd)?;
        arrays.set_item("base_poses", bases)?;
        arrays.set_item("joint_names", self.model.joint_names())?;
        arrays.set_item("waypoints", self.waypoints(py))?;
        arrays.set_item("times", self.times(py))?;
        arrays.set_item("velocity_limits", PyArray1::from_slice(py, &self.inner.velocity_limits))?;
        arrays.set_item("acceleration_limits", PyArray1::from_slice(py, &self.inner.acceleration_limits))?;
        py.import("numpy")?.call_method("savez", (path,), Some(&arrays))?;
        Ok(())
    }

    /// Writes the motion sampled every ``dt`` seconds to ``path`` as CSV: a header
    /// ``t,q:<joint>...,qd:<joint>...,qdd:<joint>...,base_x,base_y,base_z,base_qx,base_qy,base_qz,base_qw``
    /// (joints in :attr:`Robot.joint_names` order, the root's world position [m] and its
    /// orientation as a unit quaternion), then one row per sample.
    ///
    /// Raises:
    ///     ValueError: ``dt`` is not positive and finite.
    ///     OSError: the file cannot be written.
    #[pyo3(signature = (path, dt=planning::EXPORT_PERIOD), text_signature = "(self, path, dt=0.001)")]
    fn to_csv(&self, py: Python<'_>, path: std::path::PathBuf, dt: f64) -> PyResult<()> {
        let model = &self.model;
        let text = enter(py, Runs::Here, |_| self.inner.to_csv(model, dt))?;
        std::fs::write(&path, text).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err((
                e.raw_os_error().unwrap_or(0),
                e.to_string(),
                path.display().to_string(),
            ))
        })
    }

    /// (k,): the times [s] at which the motion is at rest: the start, the end, each step's
    /// goal with ``stop_at_steps``, where the supports change, and both ends of a piece of the
    /// smooth path replaced by its linear segment (or, with ``interpolation="linear"``, every
    /// via point).
    #[getter]
    fn stops<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_vec(py, self.inner.stops())
    }

    /// (dof,): the joint velocity limits the motion was timed with (``inf``: none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.velocity_limits)
    }

    /// (dof,): the joint acceleration limits the motion was timed with.
    #[getter]
    fn acceleration_limits<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.acceleration_limits)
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
pub(crate) struct PlanKeywords<'a, 'py> {
    pub(crate) interpolation: &'a str,
    pub(crate) max_deviation: f64,
    pub(crate) joint_precision: f64,
    pub(crate) support_tolerance: f64,
    pub(crate) timing: &'a str,
    pub(crate) speed: f64,
    pub(crate) duration: Option<f64>,
    pub(crate) max_acceleration: Option<&'a Bound<'py, PyAny>>,
    pub(crate) stop_at_steps: bool,
    pub(crate) zmp: bool,
    pub(crate) smoothing: Option<&'a str>,
    pub(crate) jerk_link: Option<String>,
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
    keywords: PlanKeywords<'_, '_>,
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
        timing: keywords.timing.parse::<Timing>().map_err(PyMikpError::from)?,
        speed: keywords.speed,
        duration: keywords.duration,
        max_acceleration: match keywords.max_acceleration.filter(|a| !a.is_none()) {
            None => Vec::new(),
            Some(a) => match a.extract::<f64>() {
                Ok(v) => vec![v],
                Err(_) => vector(a, model.dof(), "max_acceleration")?,
            },
        },
        stop_at_steps: keywords.stop_at_steps,
        zmp: keywords.zmp,
        smoothing: match keywords.smoothing {
            None => Smoothing::Through,
            Some(s) => s.parse::<Smoothing>().map_err(PyMikpError::from)?,
        },
        jerk_link: keywords.jerk_link,
        constraints: crate::constraints::specs_of(constraints)?,
        solve,
        ..PlanOptions::default()
    };
    opts.validate().map_err(PyMikpError::from)?;
    let callback = crate::signals::progress_callback(py, progress, "plan", "step")?;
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
    });
    crate::signals::close_progress(py, callback.as_ref())?;
    Ok(PyPlan { model: model.clone(), inner: inner? })
}
