//! `mikp.Tracker` and `Robot.velocity_step`: the core's [`Tracker`] and [`velocity_step`],
//! converted.

use crate::convert::{pose, vector};
use crate::errors::PyMikpError;
use crate::signals::{Runs, enter};
use crate::solve::{PySolution, targets_of, wrap};
use mikp_core::Model;
use mikp_core::problem::Spec;
use mikp_core::tracking::{Tracker, velocity_step};
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::Arc;

/// A tracking loop at a fixed control period, made by :meth:`Robot.tracker`.
///
/// Every :meth:`update` solves the frame's targets from the previous answer, each joint moving
/// at most ``velocity_limit * dt`` (the URDF's velocity limits; 3.0 rad/s or m/s where the
/// URDF gives none or 0), with the supports at their world poses of the tracker's start and
/// every constraint kept. A target out of reach is followed as closely as the limits and
/// constraints allow: the solution then has ``success=False`` and the residual, never an
/// exception or a jump.
#[pyclass(module = "mikp._mikp", name = "Tracker")]
pub(crate) struct PyTracker {
    pub(crate) inner: Tracker,
}

impl PyTracker {
    /// The core tracker of a spec (targets ignored) at period `dt`.
    pub(crate) fn new(model: Arc<Model>, spec: &Spec, dt: f64) -> PyResult<Self> {
        Ok(PyTracker { inner: Tracker::new(model, spec, dt).map_err(PyMikpError::from)? })
    }
}

#[pymethods]
impl PyTracker {
    /// Solves the next frame.
    ///
    /// Args:
    ///     targets: A :class:`Target` or a sequence of them (this frame's goals).
    ///
    /// Returns:
    ///     The frame's solution; ``success`` is checked by fresh forward kinematics, and the
    ///     next frame starts from its ``q``.
    ///
    /// Raises:
    ///     UnknownLinkError: a target names an unknown link (the tracker is unchanged).
    ///     ValueError: a bad target pose, weight or mask (the tracker is unchanged).
    #[pyo3(text_signature = "(self, targets)")]
    fn update(&mut self, py: Python<'_>, targets: &Bound<'_, PyAny>) -> PyResult<PySolution> {
        let targets = targets_of(targets)?;
        let tracker = &mut self.inner;
        let sol = enter(py, Runs::Here, |_| tracker.update(&targets))?;
        Ok(wrap(self.inner.model(), sol))
    }

    /// Restarts the tracker at ``q`` with the root at ``base_pose`` (the supports are taken
    /// again there).
    ///
    /// Args:
    ///     q: The configuration, shape (dof,).
    ///     base_pose: The root's (4, 4) world pose at ``q`` (default identity).
    ///
    /// Raises:
    ///     ValueError: a ``q`` of the wrong shape or non-finite, a non-rigid ``base_pose``, a
    ///         start where the tracker's constraints cannot be set up (the tracker is then
    ///         unchanged).
    #[pyo3(text_signature = "(self, q, base_pose=None)")]
    #[pyo3(signature = (q, base_pose=None))]
    fn reset(&mut self, q: &Bound<'_, PyAny>, base_pose: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let q = vector(q, self.inner.model().dof(), "q")?;
        let base = pose(base_pose, "base_pose")?;
        self.inner.reset(q, base).map_err(PyMikpError::from)?;
        Ok(())
    }

    /// The last answer (the start of the next frame), shape (dof,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.q())
    }

    /// The control period [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// The per-joint speed limits every frame keeps [rad/s or m/s], shape (dof,).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.speed_limits())
    }

    fn __repr__(&self) -> String {
        format!("Tracker(dof={}, dt={})", self.inner.model().dof(), self.inner.dt())
    }
}

/// `Robot.velocity_step`'s answer: joint velocities (dof,) and the base twist (6,).
pub(crate) type StepArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `Robot.velocity_step`: the core's [`velocity_step`] of `spec` (targets set), as
/// `(qd, base_twist)` arrays.
pub(crate) fn step<'py>(py: Python<'py>, model: &Model, spec: Spec, dt: f64) -> PyResult<StepArrays<'py>> {
    let s = enter(py, Runs::Here, |_| velocity_step(model, &spec, dt))?;
    Ok((PyArray1::from_vec(py, s.qd), PyArray1::from_slice(py, s.base_twist.as_slice())))
}
