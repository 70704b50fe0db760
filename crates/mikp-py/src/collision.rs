//! `mikp.Obstacle`, `mikp.SelfCollision`, `mikp.Collision` and the distance records of
//! `Robot.distances`: the core's collision types as Python values.

use crate::convert::{IntArg, matrix_rows, pose, vector};
use crate::errors::PyMikpError;
use mikp_core::collision::{Obstacle, ObstacleShape, Party, Proximity};
use mikp_core::problem::{Clearance, ConstraintSpec};
use nalgebra::{Point3, Vector3};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use std::sync::Arc;

/// A fixed obstacle in the world, for :class:`Collision` and :meth:`Robot.distances`.
///
/// Make one with the static constructors (sizes as in URDF: full box sides, cylinders and
/// capsules along their z axis with their full length). ``pose`` is a (4, 4) world transform
/// (identity by default); ``name`` appears in distance records (``"obstacle i"`` without one).
///
/// Example:
///     >>> import numpy as np, mikp
///     >>> table = mikp.Obstacle.box([0.8, 1.2, 0.05], pose=np.eye(4), name="table")
///     >>> floor = mikp.Obstacle.half_space([0, 0, 1], 0.0)
///     >>> table.kind, floor.name
///     ('box', None)
///
/// Raises:
///     ValueError: a size, radius or length that is not positive and finite (a capsule's
///         length may be 0), vertices without a hull of volume, a zero normal, a pose that is
///         not a rigid transform.
#[pyclass(frozen, module = "mikp._mikp", name = "Obstacle")]
#[derive(Clone)]
pub(crate) struct PyObstacle {
    pub(crate) inner: Obstacle,
}

fn obstacle(shape: ObstacleShape, pose_obj: Option<&Bound<'_, PyAny>>, name: Option<String>) -> PyResult<PyObstacle> {
    let p = pose(pose_obj, "pose")?;
    Ok(PyObstacle { inner: Obstacle::new(shape, p, name).map_err(PyMikpError::from)? })
}

#[pymethods]
impl PyObstacle {
    /// A box of full side lengths ``size`` (3,) [m].
    #[staticmethod]
    #[pyo3(signature = (size, pose=None, name=None), text_signature = "(size, pose=None, name=None)")]
    fn r#box(size: &Bound<'_, PyAny>, pose: Option<&Bound<'_, PyAny>>, name: Option<String>) -> PyResult<Self> {
        let s = vector(size, 3, "size")?;
        obstacle(ObstacleShape::Box { size: Vector3::new(s[0], s[1], s[2]) }, pose, name)
    }

    /// A sphere of ``radius`` [m] centred at ``pose``'s origin.
    #[staticmethod]
    #[pyo3(signature = (radius, pose=None, name=None), text_signature = "(radius, pose=None, name=None)")]
    fn sphere(radius: f64, pose: Option<&Bound<'_, PyAny>>, name: Option<String>) -> PyResult<Self> {
        obstacle(ObstacleShape::Sphere { radius }, pose, name)
    }

    /// A capsule along z: a cylinder of ``length`` [m] capped by half-spheres of ``radius``.
    #[staticmethod]
    #[pyo3(signature = (radius, length, pose=None, name=None), text_signature = "(radius, length, pose=None, name=None)")]
    fn capsule(radius: f64, length: f64, pose: Option<&Bound<'_, PyAny>>, name: Option<String>) -> PyResult<Self> {
        obstacle(ObstacleShape::Capsule { radius, length }, pose, name)
    }

    /// A cylinder along z of ``radius`` and full ``length`` [m].
    #[staticmethod]
    #[pyo3(signature = (radius, length, pose=None, name=None), text_signature = "(radius, length, pose=None, name=None)")]
    fn cylinder(radius: f64, length: f64, pose: Option<&Bound<'_, PyAny>>, name: Option<String>) -> PyResult<Self> {
        obstacle(ObstacleShape::Cylinder { radius, length }, pose, name)
    }

    /// The convex hull of ``vertices`` (n, 3) [m] (at least four, not all in a plane).
    #[staticmethod]
    #[pyo3(signature = (vertices, pose=None, name=None), text_signature = "(vertices, pose=None, name=None)")]
    fn convex(vertices: &Bound<'_, PyAny>, pose: Option<&Bound<'_, PyAny>>, name: Option<String>) -> PyResult<Self> {
        let (flat, _) = matrix_rows(vertices, 3, "vertices")?;
        let vertices = flat.chunks(3).map(|c| Point3::new(c[0], c[1], c[2])).collect();
        obstacle(ObstacleShape::Convex { vertices }, pose, name)
    }

    /// The solid ``normal . x <= offset`` (the free side is ``normal . x >= offset``); the
    /// floor is ``half_space([0, 0, 1], 0.0)``. Never checked against a solve's supports (nor the
    /// links fixed to them).
    #[staticmethod]
    #[pyo3(signature = (normal, offset=0.0, name=None), text_signature = "(normal, offset=0.0, name=None)")]
    fn half_space(normal: &Bound<'_, PyAny>, offset: f64, name: Option<String>) -> PyResult<Self> {
        let n = vector(normal, 3, "normal")?;
        obstacle(ObstacleShape::HalfSpace { normal: Vector3::new(n[0], n[1], n[2]), offset }, None, name)
    }

    /// The name given, or None.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name.clone()
    }

    /// The shape's kind: ``"box"``, ``"sphere"``, ``"capsule"``, ``"cylinder"``, ``"convex"``
    /// or ``"half_space"``.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner.shape {
            ObstacleShape::Box { .. } => "box",
            ObstacleShape::Sphere { .. } => "sphere",
            ObstacleShape::Capsule { .. } => "capsule",
            ObstacleShape::Cylinder { .. } => "cylinder",
            ObstacleShape::Convex { .. } => "convex",
            ObstacleShape::HalfSpace { .. } => "half_space",
        }
    }

    /// The shape's parameters by name, as its constructor took them (in the obstacle frame,
    /// metres): ``size`` (3,) of a box; ``radius`` of a sphere; ``radius`` and ``length`` of a
    /// capsule or cylinder; ``vertices`` (n, 3) of a convex; ``normal`` (3,, unit) and
    /// ``offset`` of a half-space. What a viewer needs to draw it.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let out = pyo3::types::PyDict::new(py);
        match &self.inner.shape {
            ObstacleShape::Box { size } => out.set_item("size", PyArray1::from_slice(py, size.as_slice()))?,
            ObstacleShape::Sphere { radius } => out.set_item("radius", radius)?,
            ObstacleShape::Capsule { radius, length } | ObstacleShape::Cylinder { radius, length } => {
                out.set_item("radius", radius)?;
                out.set_item("length", length)?;
            }
            ObstacleShape::Convex { vertices } => {
                let flat: Vec<f64> = vertices.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
                out.set_item("vertices", PyArray1::from_vec(py, flat).reshape([vertices.len(), 3])?)?;
            }
            ObstacleShape::HalfSpace { normal, offset } => {
                out.set_item("normal", PyArray1::from_slice(py, normal.as_slice()))?;
                out.set_item("offset", offset)?;
            }
        }
        Ok(out)
    }

    /// The obstacle frame in the world, (4, 4) (a half-space's: on its plane).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        crate::convert::pose_to_py(py, &self.inner.pose)
    }

    /// The pose as stored (translation, unit quaternion), for exact pickling.
    fn _pose_state(&self) -> [f64; 7] {
        crate::origin::pose_state(&self.inner.pose)
    }

    /// This obstacle at the stored pose ``state`` (see ``_pose_state``), for exact pickling.
    fn _placed(&self, state: [f64; 7]) -> PyResult<Self> {
        let pose = crate::origin::pose_from_state(state)?;
        let inner =
            Obstacle::new(self.inner.shape.clone(), pose, self.inner.name.clone()).map_err(PyMikpError::from)?;
        Ok(PyObstacle { inner })
    }

    fn __repr__(&self) -> String {
        format!("Obstacle.{}(name={:?})", self.kind(), self.inner.name)
    }
}

/// A clearance from the keyword arguments, checked by the core (`priority=`: an int in the
/// i64 range, default the core's).
fn clearance_of(margin: f64, activation: f64, priority: Option<IntArg>) -> PyResult<Clearance> {
    let priority = match priority {
        Some(p) => p.within("priority", i64::MIN.into(), i64::MAX.into(), false)? as i64,
        None => Clearance::default().priority,
    };
    let c = Clearance { margin, activation, priority };
    c.validate().map_err(PyMikpError::from)?;
    Ok(c)
}

/// No self-collision: every checked link pair (:attr:`Robot.collision_pairs`) at least
/// ``margin`` [m] apart, measured on the convex collision shapes.
///
/// Inequality rows ``d(q) >= margin`` linearised with the witness points' Jacobians; pairs
/// farther than ``margin + activation`` are not measured and cost nothing. ``success``
/// requires every pair's margin by a fresh check (within ``tol``), and
/// :attr:`Solution.min_distance` reports the smallest distance.
///
/// A pair whose links are never ``margin`` apart (its :attr:`Robot.collision_pair_reach` is
/// below the margin: a tight fit by design, such as G1's hip pitch links in the pelvis cover)
/// keeps margin 0 instead: its links must not touch. Without that, no posture could keep the
/// margin; ``min_distance`` may then be below ``margin`` in a successful solution.
///
/// Args:
///     margin: Required distance [m].
///     activation: Distance beyond the margin within which pairs are measured [m].
///     priority: Priority level (default -1: before the targets' default 0).
#[pyclass(frozen, module = "mikp._mikp", name = "SelfCollision")]
#[derive(Clone)]
pub(crate) struct PySelfCollision {
    pub(crate) inner: Clearance,
}

#[pymethods]
impl PySelfCollision {
    #[new]
    #[pyo3(text_signature = "(margin=0.01, *, activation=0.05, priority=None)")]
    #[pyo3(signature = (margin=Clearance::DEFAULT_MARGIN, *, activation=Clearance::DEFAULT_ACTIVATION, priority=None))]
    fn new(margin: f64, activation: f64, priority: Option<IntArg>) -> PyResult<Self> {
        Ok(PySelfCollision { inner: clearance_of(margin, activation, priority)? })
    }

    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }

    #[getter]
    fn activation(&self) -> f64 {
        self.inner.activation
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.inner.priority
    }

    fn __repr__(&self) -> String {
        format!("SelfCollision(margin={}, activation={})", self.inner.margin, self.inner.activation)
    }
}

/// Every link with a collision shape at least ``margin`` [m] from every obstacle; half-spaces
/// (the floor) are not checked against the solve's supports and the links fixed to them (a
/// sole frame's foot).
///
/// Args:
///     obstacles: One :class:`Obstacle` or a sequence of them.
///     margin: Required distance [m].
///     activation: Distance beyond the margin within which pairs are measured [m].
///     priority: Priority level (default -1: before the targets' default 0).
#[pyclass(frozen, module = "mikp._mikp", name = "Collision")]
#[derive(Clone)]
pub(crate) struct PyCollision {
    pub(crate) obstacles: Arc<[Obstacle]>,
    pub(crate) inner: Clearance,
}

/// `obstacles=`: one obstacle or a sequence of them (None: none).
pub(crate) fn obstacles_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Obstacle>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Vec::new()) };
    if let Ok(o) = obj.cast::<PyObstacle>() {
        return Ok(vec![o.get().inner.clone()]);
    }
    let message = "obstacles must be a mikp.Obstacle or a sequence of them";
    obj.try_iter()
        .map_err(|_| PyTypeError::new_err(message))?
        .map(|item| Ok(item?.cast::<PyObstacle>().map_err(|_| PyTypeError::new_err(message))?.get().inner.clone()))
        .collect()
}

#[pymethods]
impl PyCollision {
    #[new]
    #[pyo3(text_signature = "(obstacles, margin=0.01, *, activation=0.05, priority=None)")]
    #[pyo3(signature = (obstacles, margin=Clearance::DEFAULT_MARGIN, *, activation=Clearance::DEFAULT_ACTIVATION, priority=None))]
    fn new(obstacles: &Bound<'_, PyAny>, margin: f64, activation: f64, priority: Option<IntArg>) -> PyResult<Self> {
        Ok(PyCollision {
            obstacles: obstacles_of(Some(obstacles))?.into(),
            inner: clearance_of(margin, activation, priority)?,
        })
    }

    /// The obstacles.
    #[getter]
    fn obstacles(&self) -> Vec<PyObstacle> {
        self.obstacles.iter().map(|o| PyObstacle { inner: o.clone() }).collect()
    }

    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }

    #[getter]
    fn activation(&self) -> f64 {
        self.inner.activation
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.inner.priority
    }

    fn __repr__(&self) -> String {
        format!("Collision({} obstacles, margin={})", self.obstacles.len(), self.inner.margin)
    }
}

impl PySelfCollision {
    pub(crate) fn spec(&self) -> ConstraintSpec {
        ConstraintSpec::SelfCollision(self.inner)
    }
}

impl PyCollision {
    pub(crate) fn spec(&self) -> ConstraintSpec {
        ConstraintSpec::Collision { obstacles: self.obstacles.clone(), clearance: self.inner }
    }
}

/// One checked pair of :meth:`Robot.distances`: its signed distance and witness points.
#[pyclass(frozen, module = "mikp._mikp", name = "PairDistance")]
pub(crate) struct PyPairDistance {
    /// The link's name.
    #[pyo3(get)]
    a: String,
    /// The other link's or the obstacle's name.
    #[pyo3(get)]
    b: String,
    /// Signed distance [m]: negative is the penetration depth.
    #[pyo3(get)]
    distance: f64,
    point_a: [f64; 3],
    point_b: [f64; 3],
}

impl PyPairDistance {
    pub(crate) fn new(model: &mikp_core::Model, obstacles: &[Obstacle], p: &Proximity) -> Self {
        let b = match p.b {
            Party::Link(l) => model.links()[l].name.clone(),
            Party::Obstacle(k) => obstacles[k].label(k),
        };
        PyPairDistance {
            a: model.links()[p.a].name.clone(),
            b,
            distance: p.distance,
            point_a: p.point_a.coords.into(),
            point_b: p.point_b.coords.into(),
        }
    }
}

#[pymethods]
impl PyPairDistance {
    /// Witness point on ``a``, (3,) in the world [m].
    #[getter]
    fn point_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.point_a)
    }

    /// Witness point on ``b``, (3,) in the world [m].
    #[getter]
    fn point_b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.point_b)
    }

    fn __repr__(&self) -> String {
        format!("PairDistance(a={:?}, b={:?}, distance={:.6})", self.a, self.b, self.distance)
    }
}
