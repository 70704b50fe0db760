//! The Python exception tree of mikp and the mapping from core errors to it.

use mikp_core::Error;
use pyo3::exceptions::{PyException, PyKeyError, PyMemoryError, PyOSError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(mikp, MikpError, PyException, "Base class of every exception mikp raises on purpose.");
pyo3::create_exception!(
    mikp,
    ModelError,
    MikpError,
    "The robot description is invalid or unreadable; the message names the element."
);

pyo3::create_exception!(
    mikp,
    ModelWarning,
    PyUserWarning,
    "Emitted (``warnings.warn``) by :meth:`Robot.from_urdf` and :meth:`Robot.from_urdf_string`\nfor a description that loads but looks wrong where mikp does not depend on it (an inertia\ntensor that is not symmetric or not positive semi-definite: kinematics and the CoM use only\nthe mass), or that mikp reads more strictly than written (a mimic leader's limits narrowed\nso that its follower stays within its own). The message names the element."
);

/// Emits each of the model's load warnings as `warnings.warn(message, mikp.ModelWarning)`
/// (an error when the warning filter says so).
pub(crate) fn warn_model(py: Python<'_>, model: &mikp_core::Model) -> PyResult<()> {
    let category = py.get_type::<ModelWarning>();
    for message in model.warnings() {
        let text = std::ffi::CString::new(message.replace('\0', " ")).expect("no NUL left");
        PyErr::warn(py, &category, &text, 1)?;
    }
    Ok(())
}

static UNKNOWN_LINK: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static UNKNOWN_JOINT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// A class deriving from both `MikpError` and `KeyError`, whose `str()` is the plain message
/// (not `KeyError`'s quoted repr).
fn key_error_class(py: Python<'_>, name: &str, doc: &str) -> PyResult<Py<PyType>> {
    let builtins = py.import("builtins")?;
    let bases = PyTuple::new(py, [py.get_type::<MikpError>().into_any(), py.get_type::<PyKeyError>().into_any()])?;
    let ns = PyDict::new(py);
    ns.set_item("__module__", "mikp")?;
    ns.set_item("__doc__", doc)?;
    ns.set_item("__str__", builtins.getattr("BaseException")?.getattr("__str__")?)?;
    let cls = builtins.getattr("type")?.call1((name, bases, ns))?;
    Ok(cls.cast_into::<PyType>()?.unbind())
}

/// `UnknownLinkError(MikpError, KeyError)`: a link name the model does not have.
pub(crate) fn unknown_link_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    UNKNOWN_LINK
        .get_or_try_init(py, || {
            key_error_class(
                py,
                "UnknownLinkError",
                "A link name the robot does not have; the message lists close matches (for the built-in\n\
                 NAO also the links Aldebaran's names stand for: ``RHand`` suggests ``r_gripper``).",
            )
        })
        .map(|t| t.bind(py))
}

/// `UnknownJointError(MikpError, KeyError)`: a joint name the model does not have.
pub(crate) fn unknown_joint_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    UNKNOWN_JOINT
        .get_or_try_init(py, || {
            key_error_class(
                py,
                "UnknownJointError",
                "A joint name the robot does not have; the message lists close matches.",
            )
        })
        .map(|t| t.bind(py))
}

/// A core error on its way to Python.
pub(crate) struct PyMikpError(pub(crate) Error);

impl From<Error> for PyMikpError {
    fn from(e: Error) -> Self {
        PyMikpError(e)
    }
}

impl From<PyMikpError> for PyErr {
    fn from(e: PyMikpError) -> PyErr {
        let msg = e.0.to_string();
        Python::attach(|py| {
            let err = match &e.0 {
                Error::Model { .. } | Error::Urdf(_) => ModelError::new_err(msg),
                // OSError(errno, strerror, filename) becomes the matching subclass by itself
                // (FileNotFoundError, PermissionError, IsADirectoryError, ...).
                Error::Io { path, source } => match source.raw_os_error() {
                    Some(errno) => {
                        let text = source.to_string();
                        let strerror = text.trim_end_matches(&format!(" (os error {errno})")).to_string();
                        PyOSError::new_err((errno, strerror, path.display().to_string()))
                    }
                    None => PyOSError::new_err(msg),
                },
                Error::UnknownLink { .. } => match unknown_link_error(py) {
                    Ok(cls) => PyErr::from_type(cls.clone(), msg),
                    Err(err) => return err,
                },
                Error::UnknownJoint { .. } => match unknown_joint_error(py) {
                    Ok(cls) => PyErr::from_type(cls.clone(), msg),
                    Err(err) => return err,
                },
                Error::DimensionMismatch { .. }
                | Error::NonFinite { .. }
                | Error::InvalidPose { .. }
                | Error::BadArgument { .. }
                | Error::JointLimit { .. }
                | Error::NoMass
                | Error::NoEquilibrium(_) => PyValueError::new_err(msg),
                Error::Allocation { .. } => PyMemoryError::new_err(msg),
                _ => MikpError::new_err(msg),
            };
            match attach_fields(py, &err, &e.0) {
                Ok(()) => err,
                Err(failed) => failed,
            }
        })
    }
}

/// The error's named fields as attributes of the exception (`err.argument`, `err.name`,
/// `err.suggestions`, ...), so that callers need not parse the message.
fn attach_fields(py: Python<'_>, err: &PyErr, e: &Error) -> PyResult<()> {
    let v = err.value(py);
    match e {
        Error::Model { element, reason } => {
            v.setattr("element", element)?;
            v.setattr("reason", reason)?;
        }
        Error::UnknownLink { name, suggestions } | Error::UnknownJoint { name, suggestions } => {
            v.setattr("name", name)?;
            v.setattr("suggestions", suggestions.clone())?;
        }
        Error::DimensionMismatch { what, expected, found } => {
            v.setattr("argument", what)?;
            v.setattr("expected", expected)?;
            v.setattr("found", found)?;
        }
        Error::NonFinite { what, value } => {
            v.setattr("argument", what)?;
            v.setattr("value", *value)?;
        }
        Error::InvalidPose { what, reason } | Error::BadArgument { argument: what, reason } => {
            v.setattr("argument", what)?;
            v.setattr("reason", reason)?;
        }
        Error::JointLimit { what, joint, value, lower, upper } => {
            v.setattr("argument", what)?;
            v.setattr("joint", joint)?;
            v.setattr("value", *value)?;
            v.setattr("lower", *lower)?;
            v.setattr("upper", *upper)?;
        }
        _ => {}
    }
    Ok(())
}

/// Runs `f`, turning a Rust panic (a bug in mikp) into a `MikpError` instead of letting
/// PyO3's `PanicException` (a `BaseException`) reach the caller.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    // Nothing observes state a panic may have left half-updated: the core's models are
    // immutable, and every call builds its own buffers or, for a robot's reused kinematics
    // buffers, refills what it reads.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Err(MikpError::new_err(format!("internal error in mikp (please report it): {what}")))
    })
}
