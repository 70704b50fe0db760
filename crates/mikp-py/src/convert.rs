//! Conversions between Python inputs (array-likes) and core types, with clear errors.

use crate::errors::PyMikpError;
use mikp_core::buffer;
use mikp_core::math::{Pose, pose_from_row_major, pose_to_row_major};
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// `numpy.asarray(obj, dtype=float)` as a float64 ndarray of any dimension.
fn as_float_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, numpy::PyUntypedArray>> {
    let py = obj.py();
    if let Ok(a) = obj.cast::<numpy::PyArrayDyn<f64>>() {
        return Ok(a.as_untyped().clone());
    }
    // numpy would drop the imaginary part with only a warning.
    if let Ok(a) = obj.cast::<numpy::PyUntypedArray>() {
        if a.dtype().kind() == b'c' {
            return Err(PyTypeError::new_err(format!("{what} must be real, got a complex array")));
        }
    }
    let asarray =
        ASARRAY.get_or_try_init(py, || -> PyResult<_> { Ok(py.import("numpy")?.getattr("asarray")?.unbind()) })?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    // numpy's own exception type is kept (ValueError for "abc", TypeError for a dict,
    // MemoryError for a view too large to convert), with the argument's name added.
    let arr = asarray.bind(py).call((obj,), Some(&kwargs)).map_err(|e| {
        if e.is_instance_of::<PyMemoryError>(py) {
            return PyMemoryError::new_err(format!("{what} cannot be converted to float64: {}", e.value(py)));
        }
        let msg = format!("{what} must be an array of numbers: {}", e.value(py));
        if e.is_instance_of::<PyTypeError>(py) { PyTypeError::new_err(msg) } else { PyValueError::new_err(msg) }
    })?;
    Ok(arr.cast_into::<numpy::PyUntypedArray>()?)
}

/// The shape `obj` has as a float array.
pub(crate) fn shape_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<usize>> {
    Ok(as_float_array(obj, what)?.shape().to_vec())
}

/// A finite 1-D float vector of length `len` (`what` names it in errors).
pub(crate) fn vector(obj: &Bound<'_, PyAny>, len: usize, what: &str) -> PyResult<Vec<f64>> {
    let arr = as_float_array(obj, what)?;
    if arr.ndim() != 1 || arr.len() != len {
        return Err(PyValueError::new_err(format!("{what} must have shape ({len},), got {:?}", arr.shape())));
    }
    let arr = arr.cast_into::<PyArray1<f64>>()?;
    // A contiguous array is copied in one go, without registering a borrow (the GIL is held
    // and nothing runs in between); a strided view element by element.
    let v = arr.to_vec().or_else(|_| Ok::<_, PyErr>(arr.readonly().as_array().to_vec()))?;
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} must be finite, got {x}")));
    }
    Ok(v)
}

/// A finite 2-D float array with `cols` columns, flattened row-major, and its row count.
pub(crate) fn matrix_rows(obj: &Bound<'_, PyAny>, cols: usize, what: &str) -> PyResult<(Vec<f64>, usize)> {
    let arr = as_float_array(obj, what)?;
    if arr.ndim() != 2 || arr.shape()[1] != cols {
        return Err(PyValueError::new_err(format!("{what} must have shape (n, {cols}), got {:?}", arr.shape())));
    }
    let rows = arr.shape()[0];
    let arr = arr.cast_into::<PyArray2<f64>>()?;
    // A view (broadcast, strided) may stand for far more values than its memory holds.
    let mut v = buffer::with_capacity(what, rows as u128 * cols as u128).map_err(PyMikpError::from)?;
    if arr.is_c_contiguous() {
        // SAFETY: copied at once with the GIL held (as `to_vec` does), after the fallible
        // reservation above.
        v.extend_from_slice(unsafe { arr.as_slice() }.expect("C-contiguous"));
    } else {
        v.extend(arr.readonly().as_array().iter().copied());
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} must be finite, got {x}")));
    }
    Ok((v, rows))
}

/// A count (`m`, `samples`): an integer of at least `min` and below 2**63 (a `ValueError`
/// outside, a `TypeError` for a float, bool or other type).
pub(crate) fn count(obj: &Bound<'_, PyAny>, what: &str, min: usize) -> PyResult<usize> {
    let arg: IntArg =
        obj.extract().map_err(|e: PyErr| PyTypeError::new_err(format!("{what} {}", e.value(obj.py()))))?;
    Ok(arg.within(what, min as i128, i64::MAX.into(), false)? as usize)
}

/// A rigid 4x4 transform; `None` gives the identity.
pub(crate) fn pose(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Pose> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Pose::identity());
    };
    let arr = as_float_array(obj, what)?;
    if arr.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!("{what} must be a (4, 4) matrix, got shape {:?}", arr.shape())));
    }
    let arr = arr.cast_into::<PyArray2<f64>>()?;
    let v: Vec<f64> = if arr.is_c_contiguous() {
        arr.to_vec().expect("C-contiguous")
    } else {
        arr.readonly().as_array().iter().copied().collect()
    };
    Ok(pose_from_row_major(&v, what).map_err(PyMikpError::from)?)
}

/// A pose as a new (4, 4) float64 array.
pub(crate) fn pose_to_py<'py>(py: Python<'py>, pose: &Pose) -> Bound<'py, PyArray2<f64>> {
    matrix_to_py(py, pose_to_row_major(pose).to_vec(), 4, 4)
}

/// A row-major buffer as a new C-ordered (rows, cols) float64 array.
pub(crate) fn matrix_to_py<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    rows: usize,
    cols: usize,
) -> Bound<'py, PyArray2<f64>> {
    let arr = numpy::ndarray::Array2::from_shape_vec((rows, cols), data).expect("buffer matches its shape");
    numpy::IntoPyArray::into_pyarray(arr, py)
}

/// A row-major buffer as a new C-ordered float64 array of any shape.
pub(crate) fn array_to_py<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> Bound<'py, numpy::PyArrayDyn<f64>> {
    let arr =
        numpy::ndarray::Array::from_shape_vec(numpy::ndarray::IxDyn(shape), data).expect("buffer matches its shape");
    numpy::IntoPyArray::into_pyarray(arr, py)
}

/// An integer argument as Python gave it: its value, or beyond 128 bits above or below. Only
/// non-integers fail to extract (a `TypeError` PyO3 prefixes with the argument's name); the
/// range is checked by [`IntArg::within`], which names the argument.
#[derive(Debug, Clone, Copy)]
pub(crate) enum IntArg {
    Value(i128),
    Above,
    Below,
}

impl From<usize> for IntArg {
    fn from(v: usize) -> Self {
        IntArg::Value(v as i128)
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for IntArg {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let kind = || obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        if obj.is_instance_of::<pyo3::types::PyBool>() {
            return Err(PyTypeError::new_err("must be an integer, got a bool"));
        }
        // Python ints and anything with __index__ (numpy integers).
        match obj.extract::<i128>() {
            Ok(v) => Ok(IntArg::Value(v)),
            Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => {
                Ok(if obj.gt(0)? { IntArg::Above } else { IntArg::Below })
            }
            Err(_) => Err(PyTypeError::new_err(format!("must be an integer, got {}", kind()))),
        }
    }
}

impl IntArg {
    /// The value within `[lo, hi]`, else a `ValueError` naming `what` (never `OverflowError`);
    /// with `saturate`, values above `hi` give `hi` (counts beyond the address space mean "no
    /// limit").
    pub(crate) fn within(self, what: &str, lo: i128, hi: i128, saturate: bool) -> PyResult<i128> {
        let range = |shown: String| {
            let top = if saturate { "any size".to_string() } else { hi.to_string() };
            PyValueError::new_err(format!("{what} must be an integer in [{lo}, {top}], got {shown}"))
        };
        match self {
            IntArg::Value(v) if v >= lo && v <= hi => Ok(v),
            IntArg::Value(v) if v > hi && saturate => Ok(hi),
            IntArg::Above if saturate => Ok(hi),
            IntArg::Value(v) => Err(range(v.to_string())),
            IntArg::Above => Err(range("an integer beyond 2**127".into())),
            IntArg::Below => Err(range("an integer below -2**127".into())),
        }
    }

    /// A count (`max_iter`, `restarts`, `top_k`, samples): >= 0, saturating at `usize::MAX`.
    pub(crate) fn count(self, what: &str) -> PyResult<usize> {
        Ok(self.within(what, 0, usize::MAX as i128, true)? as usize)
    }
}
