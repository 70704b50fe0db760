//! `mikp.Robot`: a thin handle on an immutable core [`Model`].

use crate::convert::IntArg;
use crate::convert::{array_to_py, matrix_rows, matrix_to_py, pose, pose_to_py, vector};
use crate::errors::{PyMikpError, guard, warn_model};
use crate::origin::Origin;
use crate::signals::{Runs, enter};
use crate::solve::{PySolution, SolveKeywords, solve_many, solve_one, spec_of};
use mikp_core::collision::Decomposition;
use mikp_core::planning::PlanOptions;
use mikp_core::problem::SolveOptions;

/// The core's solve options, whose fields are the keyword defaults of the solving calls.
fn opt() -> SolveOptions {
    SolveOptions::default()
}
use crate::output::{fill, filled};
use mikp_core::kinematics::{
    com_batch, com_batch_into, jacobian_batch, jacobian_batch_into, link_pose_batch, link_pose_batch_into,
    row_major_mut,
};
use mikp_core::math::{Pose, pose_to_row_major};
use mikp_core::{KinematicsData, Model};
use nalgebra::{Matrix6xX, Point3, U3, U6};
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Arc, Mutex, TryLockError};

/// An immutable robot model: a kinematic tree of links and joints.
///
/// Configurations ``q`` are converted with ``np.asarray(q, dtype=float)`` and must be 1-D of
/// length :attr:`dof`, finite, in :attr:`joint_names` order (mimic joints are not in ``q``),
/// and give no joint (mimic followers included) a value beyond ±1e100 rad or m;
/// otherwise :class:`ValueError` (or :class:`TypeError` for non-numeric input). ``base_pose``
/// is a rigid (4, 4) transform placing the root link in the world (default: the identity);
/// ``offset`` is a rigid (4, 4) transform in the link frame. Poses are (4, 4) homogeneous
/// matrices in metres.
///
/// The kinematics queries (:meth:`link_pose`, :meth:`jacobian`, :meth:`com`,
/// :meth:`com_jacobian` and the ``*_batch`` calls) return new arrays that own their memory
/// (valid after the robot is gone; never a view of mikp's buffers), written once, in place.
/// In a loop, pass ``out=``: a float64, C-contiguous, writeable ndarray of the result's exact
/// shape, which is filled and returned instead, so the call allocates nothing. Any other
/// ``out`` raises before anything is computed: :class:`TypeError` for a non-array or another
/// dtype, :class:`ValueError` for another shape, a non-contiguous view or a read-only array.
#[pyclass(frozen, module = "mikp._mikp", name = "Robot")]
pub(crate) struct PyRobot {
    pub(crate) model: Arc<Model>,
    /// The URDF file the model came from (absolute), to resolve mesh file names against.
    source: Option<std::path::PathBuf>,
    /// How it was made, for pickling.
    origin: Arc<Origin>,
    /// The kinematics buffers of the per-call queries, reused from call to call (see
    /// [`PyRobot::kinematics`]).
    scratch: Mutex<KinematicsData>,
}

type Res<T> = Result<T, PyMikpError>;

impl PyRobot {
    pub(crate) fn new(model: Model, origin: Origin) -> Self {
        PyRobot::with_source(model, None, origin)
    }

    fn with_source(model: Model, source: Option<std::path::PathBuf>, origin: Origin) -> Self {
        let scratch = Mutex::new(KinematicsData::new(&model));
        PyRobot { model: Arc::new(model), source, origin: Arc::new(origin), scratch }
    }

    /// Runs `f` on the kinematics at `q`: of the whole tree (`path = None`), or of the links
    /// from the root down to each of `path` only (what their poses and Jacobians need; the other
    /// link poses are then stale).
    ///
    /// The buffers are the robot's own, reused, so a query allocates none. A call that finds
    /// them in use (another thread, or re-entrantly from a destructor run while one is open)
    /// gets fresh ones, so it never waits. Every call refills what it reads, so buffers a panic
    /// left half-written (a poisoned lock) are as good as new.
    fn kinematics<T>(
        &self,
        q: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        path: Option<&[usize]>,
        f: impl FnOnce(&mut KinematicsData) -> PyResult<T>,
    ) -> PyResult<T> {
        let q = vector(q, self.model.dof(), "q")?;
        let base = pose(base_pose, "base_pose")?;
        let run = |data: &mut KinematicsData| {
            match path {
                None => data.update(&self.model, &q, &base).map_err(PyMikpError::from)?,
                Some(links) => links.iter().for_each(|&l| data.update_path_unchecked(&self.model, &q, &base, l)),
            }
            f(data)
        };
        match self.scratch.try_lock() {
            Ok(mut data) => run(&mut data),
            Err(TryLockError::Poisoned(data)) => run(&mut data.into_inner()),
            Err(TryLockError::WouldBlock) => run(&mut KinematicsData::new(&self.model)),
        }
    }

    fn link(&self, name: &str) -> Res<usize> {
        Ok(self.model.link_id(name)?)
    }

    fn stability(
        &self,
        q: &Bound<'_, PyAny>,
        supports: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<mikp_core::stability::StabilityReport> {
        let q = vector(q, self.model.dof(), "q")?;
        let base = pose(base_pose, "base_pose")?;
        let supports = crate::solve::supports_of(Some(supports))?;
        let gravity = crate::constraints::gravity_of(gravity)?;
        Ok(mikp_core::stability::analyse(&self.model, &q, &base, &supports, gravity).map_err(PyMikpError::from)?)
    }

    fn batch_input(
        &self,
        qs: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(Vec<f64>, usize, Pose)> {
        let (qs, rows) = matrix_rows(qs, self.model.dof(), "qs")?;
        Ok((qs, rows, pose(base_pose, "base_pose")?))
    }
}

#[pymethods]
impl PyRobot {
    /// Loads a robot from a URDF file, and optionally its SRDF.
    ///
    /// A mimic follower's limits bound its leader: the leader's limits are narrowed so that
    /// ``multiplier * leader + offset`` stays within the follower's.
    ///
    /// Collision meshes (STL, OBJ) are read and kept as their convex hulls, for the collision
    /// checks and default support contacts; files are found as the viewer finds visuals
    /// (``package://pkg/...`` in the URDF's ancestor directories named ``pkg``, then
    /// ``ROS_PACKAGE_PATH``; ``file://``, absolute, or relative to the URDF).
    ///
    /// With ``srdf``, every ``<group_state>`` becomes a named posture of
    /// :attr:`postures` (joints the state does not name take their neutral value, values
    /// beyond the limits are clamped), so Algorithm 2's posture library works on real robots;
    /// every ``<disable_collisions>`` pair is recorded as exempt from collision checks. Other
    /// SRDF elements are ignored::
    ///
    ///     talos = mikp.Robot.from_urdf(robots / "talos_data/robots/talos_reduced.urdf",
    ///                                  srdf=robots / "talos_data/srdf/talos.srdf")
    ///     q = talos.postures["half_sitting"]
    ///
    /// Warns:
    ///     ModelWarning: for what loads but looks wrong, one warning per finding naming the
    ///         element: a collision mesh that cannot be found or read, an inertia tensor that is not symmetric or not positive semi-definite
    ///         (mikp uses only the mass), a leader's limits narrowed by its mimic follower's,
    ///         SRDF joints or links the model does not have, SRDF values clamped to limits.
    ///
    /// Raises:
    ///     OSError: the file cannot be opened or read (``FileNotFoundError``,
    ///         ``PermissionError``, ``IsADirectoryError``), with its ``filename``.
    ///     ModelError: malformed file (or not UTF-8), unsupported joint type (planar,
    ///         floating), duplicate link or joint names, a joint whose link is missing, a
    ///         cycle, a revolute or prismatic joint without ``<limit>`` (as in urdfdom),
    ///         limits with lower > upper or beyond ±1e100, a negative or NaN velocity or
    ///         effort limit, a negative or non-finite mass, masses that sum beyond the largest
    ///         float, a mimic of a missing, fixed or mimic joint, a mimic follower whose limits
    ///         leave its leader no value; a malformed SRDF, or a ``group_state`` value that
    ///         is not a number.
    #[staticmethod]
    #[pyo3(signature = (path, srdf = None), text_signature = "(path, srdf=None)")]
    fn from_urdf(py: Python<'_>, path: std::path::PathBuf, srdf: Option<std::path::PathBuf>) -> PyResult<Self> {
        guard(|| {
            let mut model = Model::from_urdf_file(&path).map_err(PyMikpError::from)?;
            if let Some(srdf) = &srdf {
                let srdf = mikp_core::model::Srdf::from_file(srdf).map_err(PyMikpError::from)?;
                model = model.with_srdf(&srdf).map_err(PyMikpError::from)?;
            }
            warn_model(py, &model)?;
            let absolute = |p: &std::path::Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
            let origin = Origin::Urdf { path: absolute(&path), srdf: srdf.as_deref().map(absolute) };
            Ok(PyRobot::with_source(model, std::path::absolute(&path).ok(), origin))
        })
    }

    /// Loads a robot from URDF text (same checks and warnings as :meth:`from_urdf`; with no
    /// file to resolve them against, collision meshes are not read).
    #[staticmethod]
    fn from_urdf_string(py: Python<'_>, xml: &str) -> PyResult<Self> {
        guard(|| {
            let model = Model::from_urdf_str(xml).map_err(PyMikpError::from)?;
            warn_model(py, &model)?;
            Ok(PyRobot::new(model, Origin::UrdfText(xml.to_owned())))
        })
    }

    /// The robot with every collision shape replaced by one that contains it, for speed.
    ///
    /// ``"capsules"``: each shape's bounding capsule along its principal axis (a cylinder's
    /// along its own axis); ``"spheres"``: its bounding ball. A simplified distance never
    /// exceeds the exact one, so a posture clear by the simplified check is clear; the
    /// checked pairs are computed afresh (an SRDF's disabled pairs stay disabled). What it
    /// gives away is measured in ``docs/collision.md``.
    ///
    /// Raises:
    ///     ValueError: ``kind`` is neither ``"capsules"`` nor ``"spheres"``.
    fn simplified_collision(&self, kind: &str) -> PyResult<Self> {
        guard(|| {
            let how = mikp_core::collision::Simplification::from_name(kind).map_err(PyMikpError::from)?;
            let model = (*self.model).clone().with_simplified_collision(how);
            let origin = Origin::Simplified(self.origin.clone(), kind.to_owned());
            Ok(PyRobot::with_source(model, self.source.clone(), origin))
        })
    }

    /// The robot with every collision mesh split into convex parts (parry's VHACD), which
    /// follow a concave mesh closer than its convex hull (the default shape).
    ///
    /// Each STL or OBJ mesh is read again from beside the URDF, voxelised with
    /// ``resolution`` voxels along its longest side and split into at most ``max_parts``
    /// parts, each the exact convex hull of the mesh triangles it holds, grown until every
    /// triangle lies in a part (a distance to the parts never exceeds the distance to the
    /// mesh); a mesh that cannot be read or split (COLLADA, a missing file) keeps its hull,
    /// which contains it. The checked
    /// pairs are computed afresh (an SRDF's disabled pairs stay disabled). The distance error
    /// against the real mesh and the cost of both shapes are measured in
    /// ``docs/collision.md``.
    ///
    /// Raises:
    ///     ValueError: a robot not loaded from a URDF file (:meth:`from_urdf`), a
    ///         ``max_parts`` of 0, a ``resolution`` outside 8..256.
    #[pyo3(
        signature = (*, max_parts = Decomposition::default().max_parts, resolution = Decomposition::default().resolution),
        text_signature = "(self, *, max_parts=8, resolution=64)"
    )]
    fn decomposed_collision(&self, max_parts: u32, resolution: u32) -> PyResult<Self> {
        guard(|| {
            let urdf = self.source.as_ref().ok_or_else(|| {
                PyMikpError::from(mikp_core::Error::bad_argument(
                    "robot",
                    "has no URDF file to read its meshes from (load it with Robot.from_urdf)",
                ))
            })?;
            let how = Decomposition { max_parts, resolution, ..Decomposition::default() };
            let model = (*self.model).clone().with_decomposed_meshes(urdf, &how).map_err(PyMikpError::from)?;
            let origin = Origin::Decomposed(self.origin.clone(), max_parts, resolution);
            Ok(PyRobot::with_source(model, self.source.clone(), origin))
        })
    }

    /// The serial sub-model of the joints from ``base_link`` down to ``tip_link``.
    ///
    /// The chain is rooted at ``base_link``; links branching off the path are left out. A
    /// mimic joint whose leader is not on the path becomes independent.
    ///
    /// Raises:
    ///     UnknownLinkError: an unknown link name.
    ///     ValueError: ``tip_link`` is not below ``base_link``.
    fn chain(&self, base_link: &str, tip_link: &str) -> PyResult<Self> {
        guard(|| {
            let model = self.model.chain(base_link, tip_link).map_err(PyMikpError::from)?;
            Ok(PyRobot::new(model, Origin::Chain(self.origin.clone(), base_link.to_owned(), tip_link.to_owned())))
        })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// Number of coordinates of ``q``.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Names of the independent joints, in ``q`` order (``len == dof``).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().into_iter().map(String::from).collect()
    }

    /// Names of all links, root first.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.links().iter().map(|l| l.name.clone()).collect()
    }

    /// Name of the root link (the reference frame).
    #[getter]
    fn root_link(&self) -> &str {
        &self.model.root_link().name
    }

    /// Sum of the link masses [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Lower position limits, (dof,) [rad or m]; ``-inf`` for continuous joints.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.lower())
    }

    /// Upper position limits, (dof,) [rad or m]; ``+inf`` for continuous joints.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.upper())
    }

    /// Velocity limits, (dof,) [rad/s or m/s]; ``+inf`` where unknown.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.velocity_limits())
    }

    /// Zeros clipped into the limits, (dof,).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.neutral())
    }

    /// The absolute path of the URDF file the robot was loaded from (``None`` otherwise).
    #[getter]
    fn source_path(&self) -> Option<String> {
        self.source.as_ref().map(|p| p.display().to_string())
    }

    /// The kinematic chains (seed 4.1.2): serial runs of joints from the root or a branching
    /// link to a leaf or the next branching, each as (last link, its joints in ``q`` order).
    #[getter]
    fn chains(&self) -> Vec<(String, Vec<String>)> {
        let names = self.model.joint_names();
        self.model
            .chains()
            .iter()
            .map(|c| (c.name.clone(), c.coordinates.iter().map(|&i| names[i].to_string()).collect()))
            .collect()
    }

    /// The parent link of each link, in ``link_names`` order (``None`` for the root).
    #[getter]
    fn link_parents(&self) -> Vec<Option<String>> {
        let links = self.model.links();
        (0..links.len()).map(|l| self.model.parent_link(l).map(|p| links[p].name.clone())).collect()
    }

    /// The URDF ``<visual>`` (or ``<collision>``) shapes of every link.
    ///
    /// Each is a dictionary with ``link``, ``origin`` (a (4, 4) pose in the link frame),
    /// ``type`` (``"box"``, ``"sphere"``, ``"cylinder"``, ``"capsule"`` or ``"mesh"``) and the
    /// shape's parameters in metres: ``size`` (3 side lengths), ``radius``, ``length`` (along
    /// z), or ``filename`` (as written in the URDF) and ``scale``. D-H models have none but
    /// what is given them (the built-in NAO's capsules, see :func:`mikp.models.nao`).
    ///
    /// Raises:
    ///     ValueError: ``kind`` is neither ``"visual"`` nor ``"collision"``.
    #[pyo3(signature = (kind="visual"))]
    fn geometries<'py>(&self, py: Python<'py>, kind: &str) -> PyResult<Vec<Bound<'py, PyDict>>> {
        use mikp_core::model::Shape;
        let mut out = Vec::new();
        for link in self.model.links() {
            let shapes = match kind {
                "visual" => &link.visuals,
                "collision" => &link.collisions,
                _ => {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "kind must be 'visual' or 'collision', got {kind:?}"
                    )));
                }
            };
            for g in shapes {
                let d = PyDict::new(py);
                d.set_item("link", &link.name)?;
                d.set_item("origin", pose_to_py(py, &g.origin))?;
                match &g.shape {
                    Shape::Box { size } => {
                        d.set_item("type", "box")?;
                        d.set_item("size", size.as_slice().to_vec())?;
                    }
                    Shape::Sphere { radius } => {
                        d.set_item("type", "sphere")?;
                        d.set_item("radius", radius)?;
                    }
                    Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
                        let capsule = matches!(g.shape, Shape::Capsule { .. });
                        d.set_item("type", if capsule { "capsule" } else { "cylinder" })?;
                        d.set_item("radius", radius)?;
                        d.set_item("length", length)?;
                    }
                    Shape::Mesh { filename, scale, .. } => {
                        d.set_item("type", "mesh")?;
                        d.set_item("filename", filename)?;
                        d.set_item("scale", scale.as_slice().to_vec())?;
                    }
                }
                out.push(d);
            }
        }
        Ok(out)
    }

    /// Contact points the model data gives for ``link``, (k, 3) in the link frame.
    fn contact_points<'py>(&self, py: Python<'py>, link: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let l = &self.model.links()[self.link(link)?];
            let flat: Vec<f64> = l.contacts.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            Ok(matrix_to_py(py, flat, l.contacts.len(), 3))
        })
    }

    /// The value of every movable joint at ``q``, mimic followers included (``multiplier *
    /// leader + offset``), by joint name in the URDF's joint order: what Pinocchio, which keeps
    /// mimic joints as coordinates of their own, needs (see :mod:`mikp.interop`).
    fn joint_values<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let q = vector(q, self.model.dof(), "q")?;
            let out = PyDict::new(py);
            for (name, v) in self.model.joint_values(&q).map_err(PyMikpError::from)? {
                out.set_item(name, v)?;
            }
            Ok(out)
        })
    }

    /// The link pairs checked for self-collision, as ``(a, b)`` link names.
    ///
    /// Every pair of links with a collision shape except adjacent ones (a link and its
    /// nearest ancestor with a shape) and, with an SRDF, its ``disable_collisions`` pairs;
    /// without an SRDF, the pairs in collision at the neutral configuration, at every one or
    /// at none of 2000 random configurations (a fixed seed, as the MoveIt setup assistant
    /// samples) are skipped. Mesh shapes are their convex hull.
    #[getter]
    fn collision_pairs(&self) -> Vec<(String, String)> {
        let links = self.model.links();
        self.model.collision().pairs().iter().map(|&(a, b)| (links[a].name.clone(), links[b].name.clone())).collect()
    }

    /// How far apart each pair of :attr:`collision_pairs` can get [m], in the same order: the
    /// largest distance of its links over the neutral and 2000 random configurations (the
    /// sampling's seed), up to 0.1 m (a pair found that far apart stops being measured).
    ///
    /// :class:`SelfCollision` keeps a pair below its margin (a tight fit by design, such as
    /// G1's hip pitch links turning inside the pelvis cover, never 4 mm from it) from touching
    /// (margin 0) instead. Found on first use (0.2 s for G1) and kept.
    #[getter]
    fn collision_pair_reach(&self) -> Vec<f64> {
        self.model.pair_reach().to_vec()
    }

    /// Signed distances at ``q``, one record per checked pair: every pair of
    /// :attr:`collision_pairs`, then every link with a collision shape against every
    /// obstacle (a half-space too: here no link is a support). A link of several shapes
    /// reports its closest one.
    ///
    /// Example:
    ///     >>> import mikp
    ///     >>> robot = mikp.Robot.from_urdf_string(
    ///     ...     '<robot name="r"><link name="a"><collision><geometry><sphere radius="0.1"/>'
    ///     ...     '</geometry></collision></link></robot>')
    ///     >>> [round(d.distance, 6) for d in robot.distances([], obstacles=mikp.Obstacle.half_space([0, 0, 1], -0.3))]
    ///     [0.2]
    #[pyo3(signature = (q, base_pose=None, obstacles=None), text_signature = "(self, q, base_pose=None, obstacles=None)")]
    fn distances(
        &self,
        q: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<crate::collision::PyPairDistance>> {
        guard(|| {
            let obstacles = crate::collision::obstacles_of(obstacles)?;
            let cm = self.model.collision();
            self.kinematics(q, base_pose, None, |data| {
                let own = cm.self_distances(&data.link_poses, f64::INFINITY).into_iter().map(|(_, p)| p);
                let world = cm
                    .obstacle_distances(&data.link_poses, &obstacles, &[], f64::INFINITY)
                    .into_iter()
                    .map(|(_, _, p)| p);
                Ok(own
                    .chain(world)
                    .map(|p| crate::collision::PyPairDistance::new(&self.model, &obstacles, &p))
                    .collect())
            })
        })
    }

    /// Whether some pair of :meth:`distances` is closer than ``margin`` [m] at ``q``.
    #[pyo3(signature = (q, base_pose=None, obstacles=None, margin=0.0), text_signature = "(self, q, base_pose=None, obstacles=None, margin=0.0)")]
    fn in_collision(
        &self,
        q: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        margin: f64,
    ) -> PyResult<bool> {
        guard(|| {
            if !margin.is_finite() {
                return Err(pyo3::exceptions::PyValueError::new_err(format!("margin must be finite, got {margin}")));
            }
            let obstacles = crate::collision::obstacles_of(obstacles)?;
            let cm = self.model.collision();
            self.kinematics(q, base_pose, None, |data| {
                Ok(cm.self_distances(&data.link_poses, margin).iter().any(|(_, p)| p.distance < margin)
                    || cm
                        .obstacle_distances(&data.link_poses, &obstacles, &[], margin)
                        .iter()
                        .any(|(_, _, p)| p.distance < margin))
            })
        })
    }

    /// World pose (4, 4) of every link, by link name.
    #[pyo3(signature = (q, base_pose=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let poses = self.kinematics(q, base_pose, None, |data| Ok(data.link_poses.clone()))?;
            let out = PyDict::new(py);
            for (link, p) in self.model.links().iter().zip(&poses) {
                out.set_item(&link.name, pose_to_py(py, p))?;
            }
            Ok(out)
        })
    }

    /// World pose (4, 4) of ``link`` (times ``offset``, a pose in the link frame).
    #[pyo3(signature = (q, link, offset=None, base_pose=None, *, out=None))]
    fn link_pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let offset = pose(offset, "offset")?;
            let p = self.kinematics(q, base_pose, Some(&[l]), |data| Ok(data.link_poses[l] * offset))?;
            filled(py, out, &[4, 4], &pose_to_row_major(&p))
        })
    }

    /// Geometric Jacobian (6, dof) of the point ``offset`` on ``link``: rows 0-2 linear,
    /// rows 3-5 angular velocity, world-aligned (seed Eq. 4.1-4.2).
    #[pyo3(signature = (q, link, offset=None, base_pose=None, *, out=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let point = Point3::from(pose(offset, "offset")?.translation.vector);
            let dof = self.model.dof();
            self.kinematics(q, base_pose, Some(&[l]), |data| {
                fill(py, out, &[6, dof], |dst| {
                    data.jacobian_into(&self.model, l, &point, &mut row_major_mut(dst, U6, dof));
                    Ok(())
                })
            })
        })
    }

    /// Jacobian (6, dof) of the target point's pose relative to the support link's frame,
    /// world-aligned: ``J_target(p) - J_support(p)`` at the target point ``p`` (seed
    /// Eq. 4.3-4.5). Only joints on the tree path between the two links are non-zero.
    #[pyo3(signature = (q, support, target, target_offset=None, base_pose=None))]
    fn relative_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        support: &str,
        target: &str,
        target_offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let (s, t) = (self.link(support)?, self.link(target)?);
            let point = Point3::from(pose(target_offset, "target_offset")?.translation.vector);
            let dof = self.model.dof();
            self.kinematics(q, base_pose, Some(&[s, t]), |data| {
                let mut j = Matrix6xX::zeros(dof);
                data.relative_jacobian_into(&self.model, s, t, &point, &mut j);
                Ok(matrix_to_py(py, j.transpose().as_slice().to_vec(), 6, dof))
            })
        })
    }

    /// Centre of mass (3,) in the world of the whole robot (every link, root included), or
    /// of the links below and including ``subtree`` (seed Eq. 6.14-6.16).
    ///
    /// Raises:
    ///     MikpError: the robot (or subtree) has no mass.
    #[pyo3(signature = (q, base_pose=None, subtree=None, *, out=None))]
    fn com<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        subtree: Option<&str>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let link = subtree.map(|s| self.link(s)).transpose()?.unwrap_or(self.model.root());
            let c = self.kinematics(q, base_pose, None, |data| Ok(data.subtree_com(&self.model, link)))?;
            let c = c.ok_or_else(|| {
                crate::errors::MikpError::new_err(format!(
                    "the subtree of link '{}' has no mass: its centre of mass is undefined",
                    self.model.links()[link].name
                ))
            })?;
            filled(py, out, &[3], c.coords.as_slice())
        })
    }

    /// Jacobian (3, dof) of the whole-body centre of mass (zeros for a massless robot).
    #[pyo3(signature = (q, base_pose=None, *, out=None))]
    fn com_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let dof = self.model.dof();
            self.kinematics(q, base_pose, None, |data| {
                fill(py, out, &[3, dof], |dst| {
                    data.com_jacobian_into(&self.model, &mut row_major_mut(dst, U3, dof));
                    Ok(())
                })
            })
        })
    }

    /// :meth:`link_pose` for each row of ``qs`` (n, dof): (n, 4, 4), computed in parallel
    /// (``MemoryError`` when n rows, or their results, do not fit in memory: a broadcast view
    /// that costs numpy nothing can stand for more).
    #[pyo3(signature = (qs, link, offset=None, base_pose=None, *, out=None))]
    fn link_pose_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let offset = pose(offset, "offset")?;
            let (qs, rows, base) = self.batch_input(qs, base_pose)?;
            let model = &self.model;
            match out.filter(|o| !o.is_none()) {
                Some(out) => fill(py, Some(out), &[rows, 4, 4], |dst| {
                    enter(py, Runs::Here, |_| link_pose_batch_into(model, &qs, &base, l, &offset, dst))
                }),
                None => {
                    let out = enter(py, Runs::Here, |_| link_pose_batch(model, &qs, &base, l, &offset))?;
                    Ok(array_to_py(py, out, &[rows, 4, 4]))
                }
            }
        })
    }

    /// :meth:`jacobian` for each row of ``qs`` (n, dof): (n, 6, dof), computed in parallel
    /// (``MemoryError`` when n rows, or their results, do not fit in memory).
    #[pyo3(signature = (qs, link, offset=None, base_pose=None, *, out=None))]
    fn jacobian_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let point = Point3::from(pose(offset, "offset")?.translation.vector);
            let (qs, rows, base) = self.batch_input(qs, base_pose)?;
            let model = &self.model;
            let shape = [rows, 6, model.dof()];
            match out.filter(|o| !o.is_none()) {
                Some(out) => fill(py, Some(out), &shape, |dst| {
                    enter(py, Runs::Here, |_| jacobian_batch_into(model, &qs, &base, l, &point, dst))
                }),
                None => {
                    let out = enter(py, Runs::Here, |_| jacobian_batch(model, &qs, &base, l, &point))?;
                    Ok(array_to_py(py, out, &shape))
                }
            }
        })
    }

    /// :meth:`com` for each row of ``qs`` (n, dof): (n, 3), computed in parallel (NaN rows
    /// for a massless robot; ``MemoryError`` when n rows do not fit in memory).
    #[pyo3(signature = (qs, base_pose=None, *, out=None))]
    fn com_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let (qs, rows, base) = self.batch_input(qs, base_pose)?;
            let model = &self.model;
            match out.filter(|o| !o.is_none()) {
                Some(out) => fill(py, Some(out), &[rows, 3], |dst| {
                    enter(py, Runs::Here, |_| com_batch_into(model, &qs, &base, dst))
                }),
                None => {
                    let out = enter(py, Runs::Here, |_| com_batch(model, &qs, &base))?;
                    Ok(array_to_py(py, out, &[rows, 3]))
                }
            }
        })
    }

    /// Solves the Multiple IKP: every target reaches its goal while every support stays put.
    ///
    /// Args:
    ///     targets: The targets.
    ///     supports: Links that keep their world pose at ``q0``; with supports the base is free.
    ///         A plain link name is a :class:`Support` with its defaults (``["l_sole", "r_sole"]``).
    ///     q0: Start configuration (default :meth:`neutral`).
    ///     base_pose: The root's world pose at ``q0`` (default identity).
    ///     method: The solver; ``"auto"`` is ``"damped"`` (Levenberg-Marquardt), or
    ///         ``"hierarchical"`` when targets have several priority levels. See :data:`METHODS`.
    ///     tol: Success tolerance on every equation: position [m] and rotation [rad].
    ///     max_iter: Iterations per start (>= 0).
    ///     restarts: Extra starts after ``q0``, run in parallel while none has succeeded
    ///         (>= 0; default 64): restart 1 is the seed's Algorithm 2 start (the library
    ///         posture of least residual), restart 16 its Algorithms 8 and 10 start (interval
    ///         search from ``q0``, on models of at most 64 joints; it costs as much as tens of
    ///         random starts, so it waits for the problems they miss), the others random
    ///         within the limits; with supports they perturb ``q0`` by 10-40% of each
    ///         joint's range. 0 is the single start from ``q0``. A start with more to come
    ///         gives way after 3 iterations without a 5% merit decrease (``q0`` too when there
    ///         are no supports: the random restarts are as good a start). When every start
    ///         fails, the answer is the one that best keeps the supports and constraints, then
    ///         the smallest residual. The default budget reaches at least 99.9% of targets
    ///         reachable within the limits (docs/reliability.md); being a count, not a time,
    ///         it gives the same answer for a seed on any machine and thread count.
    ///     seed: Seed of the random starts (start i draws from its own stream).
    ///     timeout: Wall-clock budget [s] for the whole solve.
    ///     select: Among successes: ``"first"`` (lowest start index, reproducible),
    ///         ``"min_change"`` (smallest change from ``q0``), ``"min_residual"``.
    ///     top_k: Joints per iteration for ``method="top_k"`` and ``"top_k_seed"``.
    ///     line_search: Halve steps that raise the cost (non-damped methods).
    ///     max_step: Largest joint change per step [rad or m] (non-damped methods);
    ///         ``math.inf`` for the seed's unbounded steps.
    ///     postures: Extra named start postures for ``"posture_library"``, ``"mikp_star"`` and ``"mikp_star_seed"``.
    ///     minimal_motion: Move only the chains the problem needs (default): first the
    ///         joints from the root to the targets (a hand's arm), then, if that fails, also
    ///         those between the first support and the targets and the other supports (the
    ///         legs), and only then every joint (for a constraint: stability may need the
    ///         arms). Joints outside the chain that answered stay exactly at ``q0``. Every
    ///         method runs inside it, the literal ``*_seed`` variants too (their steps are
    ///         the seed's); ``False`` runs the method on every joint at once, as the seed's
    ///         whole-body iteration does. ``iterations`` counts the stage that answered.
    ///     iterates: Record the configuration before every iteration in
    ///         :attr:`Solution.iterates` (off by default: ``dof`` values per iteration).
    ///     constraints: :class:`Stability`, :class:`SelfCollision`, :class:`Collision`,
    ///         :class:`JointChange`, :class:`Posture`, :class:`ComCentring` terms. Every method takes them (as extra
    ///         Jacobian rows, seed Eq. 6.2); with them ``"auto"`` uses the strict hierarchy
    ///         (stability, then targets, then objectives). Only the priority-aware methods
    ///         (``"auto"``, ``"hierarchical"``, ``"prioritized"``) keep objectives from trading
    ///         off the targets. With collision constraints each start first descends without
    ///         their rows (a tenth of the cost per iteration) and keeps that answer when the
    ///         fresh check finds every margin kept; otherwise it goes on from there with every
    ///         row. A plan's and a tracker's solves have every row from the start.
    ///
    /// Returns:
    ///     The solution; ``success`` is checked by fresh forward kinematics.
    ///
    /// Raises:
    ///     UnknownLinkError: a target or support names an unknown link.
    ///     ValueError: bad ``q0``/``base_pose``, ``tol <= 0``, negative counts, an unknown
    ///         method; stability without supports, without contact points or on a massless
    ///         robot.
    ///     KeyboardInterrupt: Ctrl-C while solving (the solve stops within about 20 ms).
    ///
    /// An empty target list is a problem like any other: only the supports (and constraints)
    /// must hold, so it succeeds at once when they do at ``q0``. A target on a support link
    /// is one more equation: consistent with the support, it is met; otherwise the solve fails
    /// honestly. ``restarts`` beyond what the time allows are bounded by ``timeout`` (a huge
    /// count without a timeout runs until a start succeeds).
    #[pyo3(
        text_signature = "(self, targets, *, supports=None, q0=None, base_pose=None, constraints=None, method='auto', tol=1e-06, max_iter=200, restarts=64, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None, minimal_motion=True, iterates=False)"
    )]
    #[pyo3(signature = (targets, *, supports=None, q0=None, base_pose=None, constraints=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(opt().max_iterations), restarts=IntArg::from(opt().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None, minimal_motion=opt().minimal_motion, iterates=opt().iterates))]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        supports: Option<&Bound<'_, PyAny>>,
        q0: Option<&Bound<'_, PyAny>>,
        base_pose: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyAny>>,
        method: &str,
        tol: f64,
        max_iter: IntArg,
        restarts: IntArg,
        seed: IntArg,
        timeout: Option<f64>,
        select: &str,
        top_k: IntArg,
        line_search: bool,
        max_step: f64,
        postures: Option<&Bound<'_, PyAny>>,
        minimal_motion: bool,
        iterates: bool,
    ) -> PyResult<PySolution> {
        let options = SolveKeywords {
            method,
            tol,
            max_iter,
            restarts,
            seed,
            timeout,
            select,
            top_k,
            line_search,
            max_step,
            postures,
            minimal_motion,
            iterates,
        }
        .options(&self.model)?;
        let spec = spec_of(&self.model, Vec::new(), supports, q0, base_pose, constraints, options)?;
        solve_one(py, &self.model, targets, spec)
    }

    /// :meth:`solve` for each target list, in parallel (same supports, start and options).
    ///
    /// ``starts``: one start per target list, (n, dof), instead of ``q0`` for every problem
    /// (warm starts, such as a neighbour's answer); ``q0`` still places the supports, and each
    /// problem's restarts follow its own start. A start count other than the target lists'
    /// is a ValueError.
    ///
    /// ``progress``: ``True`` for a progress bar on stderr (tqdm, from the ``viz`` extra), or
    /// a callable called on the calling thread with ``(problems solved, problems)`` as the
    /// count grows (about every 20 ms, and once at the end); an exception it raises stops the
    /// batch and propagates.
    #[pyo3(
        text_signature = "(self, target_lists, *, supports=None, q0=None, starts=None, base_pose=None, constraints=None, method='auto', tol=1e-06, max_iter=200, restarts=64, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None, minimal_motion=True, iterates=False, progress=None)"
    )]
    #[pyo3(signature = (target_lists, *, supports=None, q0=None, starts=None, base_pose=None, constraints=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(opt().max_iterations), restarts=IntArg::from(opt().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None, minimal_motion=opt().minimal_motion, iterates=opt().iterates, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve_batch(
        &self,
        py: Python<'_>,
        target_lists: &Bound<'_, PyAny>,
        supports: Option<&Bound<'_, PyAny>>,
        q0: Option<&Bound<'_, PyAny>>,
        starts: Option<&Bound<'_, PyAny>>,
        base_pose: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyAny>>,
        method: &str,
        tol: f64,
        max_iter: IntArg,
        restarts: IntArg,
        seed: IntArg,
        timeout: Option<f64>,
        select: &str,
        top_k: IntArg,
        line_search: bool,
        max_step: f64,
        postures: Option<&Bound<'_, PyAny>>,
        minimal_motion: bool,
        iterates: bool,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<PySolution>> {
        let options = SolveKeywords {
            method,
            tol,
            max_iter,
            restarts,
            seed,
            timeout,
            select,
            top_k,
            line_search,
            max_step,
            postures,
            minimal_motion,
            iterates,
        }
        .options(&self.model)?;
        let spec = spec_of(&self.model, Vec::new(), supports, q0, base_pose, constraints, options)?;
        let progress = crate::signals::progress_callback(py, progress, "solve_batch", "problem")?;
        let dof = self.model.dof();
        let starts = match starts.filter(|s| !s.is_none()) {
            Some(s) => {
                let (flat, rows) = matrix_rows(s, dof, "starts")?;
                Some((0..rows).map(|r| flat[r * dof..(r + 1) * dof].to_vec()).collect::<Vec<_>>())
            }
            None => None,
        };
        solve_many(py, &self.model, target_lists, spec, starts, progress)
    }

    /// A tracking loop at control period ``dt`` (see :class:`Tracker`).
    ///
    /// Args:
    ///     supports: Links that keep their world poses at ``q0`` for the whole run.
    ///     constraints: :class:`Stability`, :class:`JointChange`, :class:`Posture`, :class:`ComCentring` terms, kept
    ///         at every frame.
    ///     dt: The control period [s] (> 0): each frame moves each joint at most
    ///         ``velocity_limit * dt``.
    ///     q0: The start (default :meth:`neutral`).
    ///     base_pose: The root's (4, 4) world pose at ``q0`` (default identity).
    ///     method: The solve options of every frame, as in :meth:`solve`, except
    ///         ``max_iter``: 10 by default, which bounds the latency of the frames whose
    ///         target is out of reach (a reachable one converges in a few iterations; one
    ///         out of reach stops once an iteration gains less than 1 %, and the next frame
    ///         goes on from its answer), and
    ///         ``restarts``: 0 by default (a frame starts at the previous answer, and the next
    ///         frame resumes one out of reach). :meth:`solve`'s ``minimal_motion`` and
    ///         ``iterates`` are not taken: a frame is one start of the whole-body step from
    ///         the previous answer (minimal motion's stages would multiply its latency).
    ///
    /// Raises:
    ///     ValueError: ``dt <= 0``, and whatever :meth:`solve` refuses for the supports,
    ///         constraints, start and options.
    #[pyo3(
        text_signature = "(self, *, supports=None, constraints=None, dt=0.01, q0=None, base_pose=None, method='auto', tol=1e-06, max_iter=10, restarts=0, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None)"
    )]
    #[pyo3(signature = (*, supports=None, constraints=None, dt=mikp_core::tracking::DEFAULT_DT, q0=None, base_pose=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(mikp_core::tracking::FRAME_MAX_ITERATIONS), restarts=IntArg::from(mikp_core::tracking::frame_options().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None))]
    #[allow(clippy::too_many_arguments)]
    fn tracker(
        &self,
        supports: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyAny>>,
        dt: f64,
        q0: Option<&Bound<'_, PyAny>>,
        base_pose: Option<&Bound<'_, PyAny>>,
        method: &str,
        tol: f64,
        max_iter: IntArg,
        restarts: IntArg,
        seed: IntArg,
        timeout: Option<f64>,
        select: &str,
        top_k: IntArg,
        line_search: bool,
        max_step: f64,
        postures: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::tracking::PyTracker> {
        let options = SolveKeywords {
            method,
            tol,
            max_iter,
            restarts,
            seed,
            timeout,
            select,
            top_k,
            line_search,
            max_step,
            postures,
            minimal_motion: opt().minimal_motion,
            iterates: opt().iterates,
        }
        .options(&self.model)?;
        let spec = spec_of(&self.model, Vec::new(), supports, q0, base_pose, constraints, options)?;
        crate::tracking::PyTracker::new(self.model.clone(), &spec, dt)
    }

    /// One differential-IK step (as in Pink or mink loops): the :class:`Tracker` frame from
    /// ``q`` as velocities.
    ///
    /// Args:
    ///     q: The current configuration (dof,).
    ///     targets: The goals to move towards.
    ///     dt: The step's duration [s] (> 0).
    ///     supports: Links that stay at their world poses at ``q`` (the root then moves).
    ///     constraints: Terms kept after the step, as in :meth:`solve`.
    ///     base_pose: The root's (4, 4) world pose at ``q`` (default identity).
    ///     method: The solve options, as in :meth:`solve` (``max_iter`` 10 and ``restarts`` 0
    ///         by default, and no ``minimal_motion`` or ``iterates``, as for a
    ///         :class:`Tracker` frame).
    ///
    /// Returns:
    ///     ``(qd, base_twist)``: joint velocities (dof,) with ``|qd| <= velocity_limit``
    ///     (3.0 where the URDF gives none), and the root's twist (6,) ``[vx, vy, vz, wx, wy,
    ///     wz]`` in world axes (zero without supports). ``q + qd * dt`` is exactly the step's
    ///     configuration.
    ///
    /// Raises:
    ///     ValueError: ``dt <= 0``, and whatever :meth:`solve` refuses.
    #[pyo3(
        text_signature = "(self, q, targets, dt, *, supports=None, constraints=None, base_pose=None, method='auto', tol=1e-06, max_iter=10, restarts=0, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None)"
    )]
    #[pyo3(signature = (q, targets, dt, *, supports=None, constraints=None, base_pose=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(mikp_core::tracking::FRAME_MAX_ITERATIONS), restarts=IntArg::from(mikp_core::tracking::frame_options().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None))]
    #[allow(clippy::too_many_arguments)]
    fn velocity_step<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        targets: &Bound<'py, PyAny>,
        dt: f64,
        supports: Option<&Bound<'py, PyAny>>,
        constraints: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        method: &str,
        tol: f64,
        max_iter: IntArg,
        restarts: IntArg,
        seed: IntArg,
        timeout: Option<f64>,
        select: &str,
        top_k: IntArg,
        line_search: bool,
        max_step: f64,
        postures: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<crate::tracking::StepArrays<'py>> {
        let options = SolveKeywords {
            method,
            tol,
            max_iter,
            restarts,
            seed,
            timeout,
            select,
            top_k,
            line_search,
            max_step,
            postures,
            minimal_motion: opt().minimal_motion,
            iterates: opt().iterates,
        }
        .options(&self.model)?;
        let targets = crate::solve::targets_of(targets)?;
        let spec = spec_of(&self.model, targets, supports, Some(q), base_pose, constraints, options)?;
        crate::tracking::step(py, &self.model, spec, dt)
    }

    /// The support polygon at ``q``: (h, 2) hull vertices, counter-clockwise as seen from
    /// above, in the plane normal to gravity (for the default ``-z``: world x, y).
    #[pyo3(signature = (q, supports, base_pose=None, gravity=None))]
    fn support_polygon<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        supports: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let q = vector(q, self.model.dof(), "q")?;
            let base = pose(base_pose, "base_pose")?;
            let supports = crate::solve::supports_of(Some(supports))?;
            let gravity = crate::constraints::gravity_of(gravity)?;
            let polygon = mikp_core::stability::support_polygon(&self.model, &q, &base, &supports, gravity)
                .map_err(PyMikpError::from)?;
            let flat: Vec<f64> = polygon.vertices.iter().flat_map(|v| [v.x, v.y]).collect();
            Ok(matrix_to_py(py, flat, polygon.vertices.len(), 2))
        })
    }

    /// The region the GCoM must stay in at ``q`` under ``model`` (see :class:`Stability`):
    /// (k, 2) vertices, counter-clockwise, in the plane coordinates of :meth:`gcom` and
    /// :meth:`support_polygon`. ``"friction"`` raises ``ValueError`` for contacts without any
    /// static equilibrium; a region of no area (one contact) has one or two vertices.
    #[pyo3(
        signature = (q, supports, base_pose=None, model="projected", mu=None, sides=None, gravity=None),
        text_signature = "(self, q, supports, base_pose=None, model='projected', mu=0.7, sides=8, gravity=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn support_region<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        supports: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        model: &str,
        mu: Option<f64>,
        sides: Option<IntArg>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let q = vector(q, self.model.dof(), "q")?;
            let base = pose(base_pose, "base_pose")?;
            let supports = crate::solve::supports_of(Some(supports))?;
            let stability = crate::constraints::stability_model_of(model, mu, sides, gravity)?;
            let region = mikp_core::stability::support_region(&self.model, &q, &base, &supports, &stability)
                .map_err(PyMikpError::from)?;
            let flat: Vec<f64> = region.vertices.iter().flat_map(|v| [v.x, v.y]).collect();
            Ok(matrix_to_py(py, flat, region.vertices.len(), 2))
        })
    }

    /// Signed distance [m] of the ground-projected CoM to the support polygon's boundary at
    /// ``q`` (positive inside; a GCoM on the boundary is 0 and unstable).
    #[pyo3(signature = (q, supports, base_pose=None, gravity=None))]
    fn stability_margin(
        &self,
        q: &Bound<'_, PyAny>,
        supports: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        guard(|| Ok(self.stability(q, supports, base_pose, gravity)?.margin))
    }

    /// The ground-projected CoM (2,) in the support polygon's plane coordinates.
    #[pyo3(signature = (q, supports, base_pose=None, gravity=None))]
    fn gcom<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        supports: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let r = self.stability(q, supports, base_pose, gravity)?;
            Ok(PyArray1::from_slice(py, &[r.gcom.x, r.gcom.y]))
        })
    }

    /// Plans a motion through ``steps`` (seed chapter 7).
    ///
    /// Each step's goal posture is solved by IK from the previous one; between them, via points
    /// along the straight Cartesian line of the step's first target (Algorithm 13) keep the
    /// robot stable (with :class:`Stability`) and that target point within ``max_deviation``
    /// [m] of the line; each linear segment is certified at every instant by a bound on how
    /// fast the CoM and the point can move. One smooth path (a natural cubic spline, continuous
    /// accelerations) runs through all via points, each of its pieces certified the same way
    /// (a piece that fails is replaced by its linear segment, with a stop at both ends). The
    /// motion is timed time-optimally (TOPP-RA reachability analysis) within the joint
    /// velocity limits, the acceleration limits and, with stability, the ZMP (cart-table
    /// model) ``margin`` inside the support polygon, then smoothed so that accelerations are
    /// continuous; see ``docs/planning.md``.
    ///
    /// Args:
    ///     q0: Start configuration.
    ///     steps: The steps, in order.
    ///     base_pose: The root's world pose at ``q0``.
    ///     constraints: :class:`Stability` (kept, and certified, at every instant of the
    ///         motion) and optimisation terms (:class:`JointChange`, :class:`Posture`, :class:`ComCentring`, which
    ///         shape every IK solve of the plan).
    ///     interpolation: ``"smooth"``: the natural cubic spline through every via point;
    ///         ``"linear"`` joint interpolation between via points, stopping at each
    ///         (``"cartesian"`` is the same motion: the straight line of Eq. 7.13 tracked by IK
    ///         at the via points); ``"spline"`` (monotone cubic, no overshoot), ``"bezier"``
    ///         (quadratic, the seed's) or ``"bezier3"``: one curve per step, stopping at each
    ///         step's goal.
    ///     max_deviation: Largest distance of the first target point from its line [m].
    ///     joint_precision: Joint precision for the accuracy metric [rad].
    ///     support_tolerance: Largest drift [m] of a further support between via points
    ///         (linear joint motion between two postures that close a loop opens it slightly).
    ///     timing: ``"optimal"``: time-optimal within the limits, smoothed;
    ///         ``"min_jerk_segments"``: each segment rest to rest by the minimum-jerk law
    ///         within the velocity limits, slowed until the ZMP keeps the margin.
    ///     speed: Fraction of the fastest motion, in ``(0, 1]``: velocities scale with it,
    ///         accelerations with its square (``speed=0.5`` takes twice as long).
    ///     duration: Total duration [s] to stretch the motion to (instead of ``speed``); it
    ///         must not be shorter than the fastest motion.
    ///     max_acceleration: Joint acceleration limit [rad/s^2, m/s^2 for prismatic joints],
    ///         one for all joints or one per joint (URDF has none; default 10 for every joint).
    ///     stop_at_steps: Stop at each step's goal (by default the motion runs through them;
    ///         it always stops where the supports change).
    ///     zmp: With :class:`Stability`, keep the ZMP ``margin`` inside the support polygon
    ///         in the timing; ``False`` times within the joint limits only (the GCoM's margin
    ///         is still certified; ``metrics["min_zmp_margin"]`` is then ``None``), for
    ///         comparisons.
    ///     smoothing: ``None``: the smooth path has chord-length knots (the joint-space
    ///         distance between via points); ``"min_jerk"``: the seed's minimum-jerk criterion
    ///         (Eq. 6.34-6.39), the knots (chord lengths of the via points' joint values to the
    ///         powers 1, 1/2 or 0, or of the jerk point's world positions to the powers 1, 1/2
    ///         or 1/4) whose
    ///         certified, timed path has the smallest integral of the squared Cartesian jerk
    ///         of the jerk point at the plain path's duration (or ``duration``; when no
    ///         candidate is that fast, at the least duration, at most 5 % longer, at which
    ///         one is, the plain path stretched to it competing too); a minimisation over that family of knots, not over every path, see
    ///         ``docs/planning.md``. Only ``interpolation="smooth"`` is shaped.
    ///     jerk_link: The link whose point's jerk ``metrics["jerk"]`` measures and
    ///         ``smoothing="min_jerk"`` lowers: ``None`` for the first step's first target
    ///         point; a link name for its origin (or the first target's point when it is on
    ///         that link).
    ///     method, tol, max_iter, restarts, seed, select, top_k, line_search, max_step, postures, minimal_motion, iterates:
    ///         Options of the IK solves, as in :meth:`solve`, except ``restarts``: 0 by
    ///         default, because each solve is warm-started at the last via point to keep the
    ///         segment short and many are expected to fail before a shorter step is taken,
    ///         and ``minimal_motion``: ``False`` by default, because via points of fewer
    ///         joints sit nearer their limits, where the spline gives way to pieces that stop
    ///         (the NAO's reach demo stopped 6 times, 3.8 s instead of 3.0 s). With ``True``,
    ///         each step's goal is solved stage by stage and its via points hold the joints
    ///         that stage held.
    ///     timeout: Time budget [s] of each IK solve (default none).
    ///     progress: ``True`` for a progress bar on stderr (tqdm, from the ``viz`` extra), or
    ///         a callable called with ``(steps done, steps)`` after each step; an exception
    ///         it raises stops the plan and propagates.
    ///
    /// Returns:
    ///     The plan; an unreachable step gives ``success=False`` and the plan up to there.
    ///
    /// Raises:
    ///     ValueError: a ``q0`` outside the joint limits (a plan keeps them at every instant;
    ///         the exception's ``joint``, ``value``, ``lower`` and ``upper`` say where), bad
    ///         options or constraint parameters, a ``duration`` shorter than the fastest
    ///         motion (the message gives it), a ``max_acceleration`` of neither one nor
    ///         ``dof`` values, an unknown ``smoothing``.
    ///     UnknownLinkError: an unknown ``jerk_link``.
    ///     KeyboardInterrupt: Ctrl-C while planning (the plan stops within about 20 ms).
    #[pyo3(
        text_signature = "(self, q0, steps, *, base_pose=None, constraints=None, interpolation='smooth', max_deviation=0.005, joint_precision=0.001, support_tolerance=0.0001, timing='optimal', speed=1.0, duration=None, max_acceleration=None, stop_at_steps=False, zmp=True, smoothing=None, jerk_link=None, progress=None, method='auto', tol=1e-06, max_iter=200, restarts=0, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None, minimal_motion=False, iterates=False)"
    )]
    #[pyo3(signature = (q0, steps, *, base_pose=None, constraints=None, interpolation=PlanOptions::default().interpolation.name(), max_deviation=PlanOptions::default().max_deviation, joint_precision=PlanOptions::default().joint_precision, support_tolerance=PlanOptions::default().support_tolerance, timing=PlanOptions::default().timing.name(), speed=PlanOptions::default().speed, duration=None, max_acceleration=None, stop_at_steps=PlanOptions::default().stop_at_steps, zmp=PlanOptions::default().zmp, smoothing=None, jerk_link=None, progress=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(opt().max_iterations), restarts=IntArg::from(PlanOptions::default().solve.restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None, minimal_motion=PlanOptions::default().solve.minimal_motion, iterates=opt().iterates))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        py: Python<'_>,
        q0: &Bound<'_, PyAny>,
        steps: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyAny>>,
        interpolation: &str,
        max_deviation: f64,
        joint_precision: f64,
        support_tolerance: f64,
        timing: &str,
        speed: f64,
        duration: Option<f64>,
        max_acceleration: Option<&Bound<'_, PyAny>>,
        stop_at_steps: bool,
        zmp: bool,
        smoothing: Option<&str>,
        jerk_link: Option<String>,
        progress: Option<&Bound<'_, PyAny>>,
        method: &str,
        tol: f64,
        max_iter: IntArg,
        restarts: IntArg,
        seed: IntArg,
        timeout: Option<f64>,
        select: &str,
        top_k: IntArg,
        line_search: bool,
        max_step: f64,
        postures: Option<&Bound<'_, PyAny>>,
        minimal_motion: bool,
        iterates: bool,
    ) -> PyResult<crate::plan::PyPlan> {
        let solve = SolveKeywords {
            method,
            tol,
            max_iter,
            restarts,
            seed,
            timeout,
            select,
            top_k,
            line_search,
            max_step,
            postures,
            minimal_motion,
            iterates,
        }
        .options(&self.model)?;
        let keywords = crate::plan::PlanKeywords {
            interpolation,
            max_deviation,
            joint_precision,
            support_tolerance,
            timing,
            speed,
            duration,
            max_acceleration,
            stop_at_steps,
            zmp,
            smoothing,
            jerk_link,
        };
        crate::plan::plan_steps(py, &self.model, q0, steps, base_pose, constraints, keywords, solve, progress)
    }

    /// Seed 7.1 metrics of the joint path through ``waypoints`` (k, dof) for the point
    /// ``offset`` on ``link`` (root fixed at ``base_pose``): ``D`` (Eq. 7.1), ``L`` (7.2-7.6),
    /// ``E`` (7.7), ``feasible``, ``min_sigma``, ``max_deviation`` (the largest distance of the
    /// point from its start-end segment), ``propagated`` (the position errors
    /// ``joint_precision`` propagates to, Eq. 7.10-7.11 ``sigma * sqrt(sum_j |J_j|^2)``, summed
    /// over the waypoints after the first) and ``accuracy`` (``propagated + max_deviation``:
    /// the aggregated deviation of the actual path from the planned one, seed Figures 7-8 to
    /// 7-10), from ``samples`` intervals (``None``: 400).
    ///
    /// With ``support`` (a :class:`Support` or a link name), the metrics are those of the
    /// motion the robot really makes standing on it: the root moves so that the support keeps
    /// its world pose at the first waypoint (the root at ``base_pose`` there), as in a
    /// :class:`Plan`; a point on the root then travels too.
    ///
    /// Raises:
    ///     ValueError: ``samples < 1`` or beyond ``2**63 - 1``; bad waypoints.
    ///     TypeError: ``samples`` is not an integer.
    ///     MemoryError: ``samples`` or the rows of ``waypoints`` do not fit in memory.
    ///     UnknownLinkError: an unknown ``link`` or support link.
    #[pyo3(signature = (waypoints, link, *, interpolation="linear", offset=None, base_pose=None, samples=None, joint_precision=1e-3, support=None))]
    #[allow(clippy::too_many_arguments)]
    fn path_metrics<'py>(
        &self,
        py: Python<'py>,
        waypoints: &Bound<'py, PyAny>,
        link: &str,
        interpolation: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
        samples: Option<&Bound<'py, PyAny>>,
        joint_precision: f64,
        support: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let samples = samples.map_or(Ok(400), |s| crate::convert::count(s, "samples", 1))?;
        let support = match crate::solve::supports_of(support)? {
            one if one.len() <= 1 => one.into_iter().next(),
            _ => return Err(pyo3::exceptions::PyTypeError::new_err("support must be one Support or link name")),
        };
        guard(|| {
            let l = self.link(link)?;
            let point = Point3::from(pose(offset, "offset")?.translation.vector);
            let base = pose(base_pose, "base_pose")?;
            let (flat, rows) = matrix_rows(waypoints, self.model.dof(), "waypoints")?;
            let dof = self.model.dof();
            let mut points = mikp_core::buffer::with_capacity("waypoints", rows as u128).map_err(PyMikpError::from)?;
            points.extend((0..rows).map(|r| flat[r * dof..(r + 1) * dof].to_vec()));
            let kind = crate::plan::interpolation_of(interpolation)?;
            let path = mikp_core::planning::JointPath::new(kind, points).map_err(PyMikpError::from)?;
            let m = match &support {
                Some(s) => mikp_core::planning::path_metrics_supported(
                    &self.model,
                    &path,
                    l,
                    &point,
                    &base,
                    s,
                    samples,
                    joint_precision,
                ),
                None => {
                    mikp_core::planning::path_metrics(&self.model, &path, l, &point, &base, samples, joint_precision)
                }
            }
            .map_err(PyMikpError::from)?;
            let d = PyDict::new(py);
            d.set_item("D", m.distance)?;
            d.set_item("L", m.length)?;
            d.set_item("E", m.joint_motion)?;
            d.set_item("feasible", m.feasible)?;
            d.set_item("min_sigma", m.min_sigma)?;
            d.set_item("accuracy", m.accuracy)?;
            d.set_item("propagated", m.propagated)?;
            d.set_item("max_deviation", m.max_deviation)?;
            Ok(d)
        })
    }

    /// The model's named start postures (seed Algorithm 2's library; the built-in NAO's, or
    /// an SRDF's ``group_state`` elements, see :meth:`from_urdf`).
    #[getter]
    fn postures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (name, q) in self.model.postures() {
            out.set_item(name, PyArray1::from_slice(py, q))?;
        }
        Ok(out)
    }

    /// Link pairs an SRDF exempts from collision checks (``<disable_collisions>``), as
    /// ``(link1, link2)`` names in link order; empty without an SRDF.
    #[getter]
    fn disabled_collisions(&self) -> Vec<(String, String)> {
        let links = self.model.links();
        self.model.disabled_collisions().iter().map(|&(a, b)| (links[a].name.clone(), links[b].name.clone())).collect()
    }

    /// Pickling: ``(mikp._pickle.robot, (recipe,))``, the recipe being the calls that made
    /// the robot (a URDF file is read again from its absolute path, so a process on another
    /// machine needs the same files at the same place).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, pyo3::types::PyTuple>,))> {
        Ok((py.import("mikp._pickle")?.getattr("robot")?, (self.origin.to_py(py)?,)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, links={}, root={:?}, mass={:.4} kg)",
            self.model.name(),
            self.model.dof(),
            self.model.links().len(),
            self.model.root_link().name,
            self.model.total_mass()
        )
    }
}
