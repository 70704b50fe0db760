//! Result arrays: a new numpy array that the core writes into in place, or the caller's
//! `out=` array, checked first (an ndarray of float64, C-contiguous, writeable, of the
//! result's exact shape), so a call in a loop allocates nothing.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Fills a float64 array of `shape` with `write` (given the C-order values) and returns it:
/// `out` itself when given (after [`checked_out`]), else a new array. `write` may release
/// the GIL (the batches do); the caller's array stays borrowed mutably until it returns.
pub(crate) fn fill<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
    write: impl FnOnce(&mut [f64]) -> PyResult<()>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    match out.filter(|o| !o.is_none()) {
        Some(out) => {
            let arr = checked_out(out, shape)?;
            {
                let mut rw =
                    arr.try_readwrite().map_err(|e| PyValueError::new_err(format!("out cannot be written: {e}")))?;
                write(rw.as_slice_mut().expect("checked C-contiguous"))?;
            }
            Ok(arr)
        }
        None => {
            let arr = PyArrayDyn::<f64>::zeros(py, shape, false);
            // SAFETY: the array was created just above and nothing else refers to it yet.
            write(unsafe { arr.as_slice_mut() }.expect("a new array is contiguous"))?;
            Ok(arr)
        }
    }
}

/// [`fill`] with `values` (C order, as many as `shape` holds).
pub(crate) fn filled<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
    values: &[f64],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    fill(py, out, shape, |dst| {
        dst.copy_from_slice(values);
        Ok(())
    })
}

/// `out` as a float64 array of exactly `shape`, C-contiguous and writeable, else a
/// `TypeError` (not an ndarray, another dtype) or a `ValueError` (shape, layout, read-only).
fn checked_out<'py>(out: &Bound<'py, PyAny>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let Ok(arr) = out.cast::<PyUntypedArray>() else {
        let kind = out.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        return Err(PyTypeError::new_err(format!("out must be a numpy.ndarray, got {kind}")));
    };
    if arr.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "out must have shape {:?}, got {:?}",
            Shape(shape),
            Shape(arr.shape())
        )));
    }
    let Ok(arr) = arr.cast::<PyArrayDyn<f64>>() else {
        return Err(PyTypeError::new_err(format!("out must have dtype float64, got {}", arr.dtype())));
    };
    if !arr.is_c_contiguous() {
        return Err(PyValueError::new_err("out must be C-contiguous (a strided view cannot be written in place)"));
    }
    if !arr.is_aligned() {
        return Err(PyValueError::new_err("out must be aligned"));
    }
    Ok(arr.clone())
}

/// A shape as Python prints it: `(4, 4)`, `(3,)`.
struct Shape<'a>(&'a [usize]);

impl std::fmt::Debug for Shape<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            [n] => write!(f, "({n},)"),
            dims => write!(f, "({})", dims.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
        }
    }
}
