//! `mikp._mikp`: the compiled core of the `mikp` Python package (PyO3).
//!
//! Thin by design: inputs are converted and checked (`convert`), the core computes, and core
//! errors map to the Python exception tree once (`errors`). No algorithm lives here.

mod collision;
mod constraints;
mod convert;
mod defaults;
mod errors;
mod origin;
mod output;
mod plan;
mod robot;
mod signals;
mod solve;
mod tracking;

use pyo3::prelude::*;

/// The compiled module; `mikp/__init__.py` re-exports its public names.
#[pymodule]
mod _mikp {
    use super::*;

    #[pymodule_export]
    use crate::robot::PyRobot;

    #[pymodule_export]
    use crate::solve::PyTarget;

    #[pymodule_export]
    use crate::solve::PySupport;

    #[pymodule_export]
    use crate::solve::PySolution;

    #[pymodule_export]
    use crate::constraints::PyStability;

    #[pymodule_export]
    use crate::plan::PyStep;

    #[pymodule_export]
    use crate::plan::PyPlan;

    #[pymodule_export]
    use crate::constraints::PyJointChange;

    #[pymodule_export]
    use crate::constraints::PyPosture;

    #[pymodule_export]
    use crate::constraints::PyComCentring;

    #[pymodule_export]
    use crate::collision::PyObstacle;

    #[pymodule_export]
    use crate::collision::PySelfCollision;

    #[pymodule_export]
    use crate::collision::PyCollision;

    #[pymodule_export]
    use crate::collision::PyPairDistance;

    #[pymodule_export]
    use crate::tracking::PyTracker;

    #[pymodule_export]
    use crate::errors::MikpError;

    #[pymodule_export]
    use crate::errors::ModelError;

    #[pymodule_export]
    use crate::errors::ModelWarning;

    /// The built-in NAO, RHipYawPitch coupled to LHipYawPitch (dof 23).
    #[pyfunction]
    fn nao() -> PyRobot {
        PyRobot::new(mikp_core::models::nao(), crate::origin::Origin::Nao { coupled_hips: true })
    }

    /// The built-in NAO with independent hip yaw-pitch joints (dof 24).
    #[pyfunction]
    fn nao_independent_hips() -> PyRobot {
        PyRobot::new(mikp_core::models::nao_independent_hips(), crate::origin::Origin::Nao { coupled_hips: false })
    }

    /// Panics inside mikp's panic guard (a test hook): raises :class:`MikpError`.
    #[pyfunction]
    #[pyo3(signature = (in_thread=false))]
    fn _internal_error_for_tests(in_thread: bool) -> PyResult<()> {
        crate::errors::guard(|| {
            let fail = || panic!("deliberate panic from the test hook");
            if in_thread {
                std::thread::scope(|s| {
                    s.spawn(fail);
                });
            } else {
                fail();
            }
            Ok(())
        })
    }

    /// The core's default of every keyword a call leaves out, by call (``"solve"`` for the solve
    /// options of :meth:`Robot.solve`, :meth:`Robot.solve_batch` and :meth:`Robot.plan`, ``"plan"``,
    /// ``"tracker"``, ``"frame"`` (the solve options of :meth:`Robot.tracker` and
    /// :meth:`Robot.velocity_step` that differ), ``"Target"``, ``"Stability"``, ``"JointChange"``, ``"Posture"``, ``"ComCentring"``): keyword -> value. The
    /// defaults are defined once, in the Rust core; these stubs show the same values.
    #[pyfunction]
    fn defaults(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
        crate::defaults::defaults(py)
    }

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("METHODS", mikp_core::solve::Method::names().collect::<Vec<_>>())?;
        m.add("UnknownLinkError", crate::errors::unknown_link_error(m.py())?)?;
        m.add("UnknownJointError", crate::errors::unknown_joint_error(m.py())?)?;
        Ok(())
    }
}
