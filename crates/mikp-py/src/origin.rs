//! How a `Robot` was made, so that pickling makes it again: `Robot.__reduce__` hands
//! `mikp._pickle.robot` the recipe as nested plain tuples (Ray workers, multiprocessing).

use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::PathBuf;
use std::sync::Arc;

/// The call that made a robot, with the arguments it took.
#[derive(Debug)]
pub(crate) enum Origin {
    /// `Robot.from_urdf(path, srdf)`, with absolute paths.
    Urdf { path: PathBuf, srdf: Option<PathBuf> },
    /// `Robot.from_urdf_string(xml)`.
    UrdfText(String),
    /// `mikp.models.nao(coupled_hips=...)`.
    Nao { coupled_hips: bool },
    /// `parent.chain(base_link, tip_link)`.
    Chain(Arc<Origin>, String, String),
    /// `parent.simplified_collision(kind)`.
    Simplified(Arc<Origin>, String),
    /// `parent.decomposed_collision(max_parts=, resolution=)`.
    Decomposed(Arc<Origin>, u32, u32),
}

impl Origin {
    /// The recipe as a tuple `(kind, *arguments)`, parents as nested tuples.
    pub(crate) fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let text = |p: &PathBuf| p.display().to_string();
        match self {
            Origin::Urdf { path, srdf } => ("urdf", text(path), srdf.as_ref().map(text)).into_pyobject(py),
            Origin::UrdfText(xml) => ("urdf_string", xml.as_str()).into_pyobject(py),
            Origin::Nao { coupled_hips } => ("nao", *coupled_hips).into_pyobject(py),
            Origin::Chain(parent, base, tip) => {
                ("chain", parent.to_py(py)?, base.as_str(), tip.as_str()).into_pyobject(py)
            }
            Origin::Simplified(parent, kind) => ("simplified", parent.to_py(py)?, kind.as_str()).into_pyobject(py),
            Origin::Decomposed(parent, parts, resolution) => {
                ("decomposed", parent.to_py(py)?, *parts, *resolution).into_pyobject(py)
            }
        }
    }
}

/// A pose as seven numbers, the translation then the unit quaternion `(i, j, k, w)` exactly as
/// stored, so that pickling gives back the same bits (a (4, 4) matrix would not).
pub(crate) fn pose_state(p: &mikp_core::math::Pose) -> [f64; 7] {
    let (t, q) = (p.translation.vector, p.rotation.quaternion());
    [t.x, t.y, t.z, q.i, q.j, q.k, q.w]
}

/// The pose of a [`pose_state`]; a ValueError unless the quaternion is a unit one (to 1e-9).
pub(crate) fn pose_from_state(s: [f64; 7]) -> PyResult<mikp_core::math::Pose> {
    let q = nalgebra::Quaternion::new(s[6], s[3], s[4], s[5]);
    if !s.iter().all(|v| v.is_finite()) || (q.norm() - 1.0).abs() > 1e-9 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!("not a pickled pose: {s:?}")));
    }
    let rotation = nalgebra::UnitQuaternion::new_unchecked(q);
    Ok(mikp_core::math::Pose::from_parts(nalgebra::Translation3::new(s[0], s[1], s[2]), rotation))
}
