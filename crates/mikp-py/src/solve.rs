//! `mikp.Target`, `mikp.Support`, `mikp.Solution` and the solve entry points behind
//! `Robot.solve` / `Robot.solve_batch`.

use crate::convert::{IntArg, matrix_to_py, pose, pose_to_py, shape_of, vector};
use crate::errors::PyMikpError;
use crate::origin::{pose_from_state, pose_state};
use crate::signals::{Runs, enter, enter_watched};
use mikp_core::Model;
use mikp_core::math::Pose;
use mikp_core::problem::{Mask, Method, Select, SolveOptions, Spec, Support, Target};
use mikp_core::solve::Solution;
use nalgebra::{Point3, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use std::time::Duration;

/// A point on a link that must reach a world pose (seed section 4.1.2).
///
/// Args:
///     link: The link name.
///     goal: A (4, 4) world pose (full pose by default) or a (3,) world position
///         (position only by default) [m].
///     offset: The point (and frame) on the link, a (4, 4) pose in the link frame.
///     mask: Which error components count, in world axes: ``"position"``, ``"orientation"``,
///         ``"full"`` (also ``"pose"``), or 6 booleans (x, y, z, rx, ry, rz). Default from
///         ``goal``'s shape.
///     weight: Scale of the target's rows in the least squares (> 0).
///     priority: Priority level, 0 the highest (used by ``method="prioritized"``,
///         ``"hierarchical"`` and ``"auto"``).
///     contact: A contact reached at the goal (the seed's section 8.2: the buttocks on the
///         seat at the sitting posture): ``True`` (the link's own contact points, as for a
///         :class:`Support`) or (k, 3) contact points in the link frame. The link, placed at
///         its goal (in its ``q0`` orientation when the goal leaves the rotation free), is
///         then one more support of the :class:`Stability` region, the final posture's: the
///         GCoM is kept inside the region of the supports and these contacts together at
///         every iterate. It holds nothing itself: the link moves to its goal. When the goal
///         leaves the rotation free, each given point off the target's own point must reach
///         its place in that region too (one more equation, named ``"target i (link)
///         contact k"`` in :attr:`Solution.equations`): two points on a seat keep the pelvis
///         level, as sitting does.
///
/// Raises:
///     ValueError: a goal of another shape, a non-rigid or non-finite pose, a weight <= 0,
///         a negative priority, a mask that constrains nothing, empty or non-finite contacts.
#[pyclass(frozen, module = "mikp._mikp", name = "Target")]
#[derive(Clone)]
pub(crate) struct PyTarget {
    pub(crate) inner: Target,
}

fn parse_mask(obj: Option<&Bound<'_, PyAny>>, default: Mask) -> PyResult<Mask> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(default) };
    if let Ok(s) = obj.cast::<PyString>() {
        return match s.to_str()? {
            "position" => Ok(Mask::POSITION),
            "full" | "pose" => Ok(Mask::FULL),
            "orientation" => Ok(Mask([false, false, false, true, true, true])),
            other => Err(PyValueError::new_err(format!(
                "mask must be 'position', 'orientation', 'full' (or 'pose') or 6 booleans, got '{other}'"
            ))),
        };
    }
    let flags: Vec<bool> =
        obj.extract().map_err(|_| PyTypeError::new_err("mask must be a string or a sequence of 6 booleans"))?;
    let arr: [bool; 6] = flags.try_into().map_err(|v: Vec<bool>| {
        PyValueError::new_err(format!("mask must have 6 entries (x, y, z, rx, ry, rz), got {}", v.len()))
    })?;
    if !arr.iter().any(|&b| b) {
        return Err(PyValueError::new_err("mask constrains nothing: at least one entry must be true"));
    }
    Ok(Mask(arr))
}

#[pymethods]
impl PyTarget {
    #[new]
    #[pyo3(text_signature = "(link, goal, *, offset=None, mask=None, weight=1.0, priority=0, contact=False)")]
    #[pyo3(signature = (link, goal, *, offset=None, mask=None, weight=Target::DEFAULT_WEIGHT, priority=IntArg::Value(Target::DEFAULT_PRIORITY.into()), contact=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        link: String,
        goal: &Bound<'_, PyAny>,
        offset: Option<&Bound<'_, PyAny>>,
        mask: Option<&Bound<'_, PyAny>>,
        weight: f64,
        priority: IntArg,
        contact: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (goal_pose, default_mask) = match shape_of(goal, "goal")?.as_slice() {
            [3] => {
                let p = vector(goal, 3, "goal")?;
                (Pose::translation(p[0], p[1], p[2]), Mask::POSITION)
            }
            [4, 4] => (pose(Some(goal), "goal")?, Mask::FULL),
            other => {
                return Err(PyValueError::new_err(format!(
                    "goal must be a (4, 4) pose or a (3,) position, got shape {other:?}"
                )));
            }
        };
        let mut inner = Target::pose(link, goal_pose);
        inner.offset = pose(offset, "offset")?;
        inner.mask = parse_mask(mask, default_mask)?;
        inner.weight = weight;
        inner.priority = u32::try_from(priority.within("priority", 0, u32::MAX.into(), false)?).expect("in range");
        if let Some(c) = contact.filter(|c| !c.is_none()) {
            match c.cast::<pyo3::types::PyBool>() {
                Ok(flag) => inner.contact = flag.is_true(),
                Err(_) => {
                    inner.contact = true;
                    inner.contacts = crate::constraints::contacts_of(Some(c))?;
                }
            }
        }
        inner.validate().map_err(PyMikpError::from)?;
        Ok(PyTarget { inner })
    }

    /// Pickling, exactly: ``(mikp._pickle.target, (state,))``, the goal and offset as
    /// translation and unit quaternion (a (4, 4) matrix would not give back the same bits).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyTuple>,))> {
        let t = &self.inner;
        let contacts = t.contacts.as_ref().map(|c| c.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>());
        let state = (
            t.link.as_str(),
            pose_state(&t.pose),
            pose_state(&t.offset),
            t.mask.0,
            t.weight,
            t.priority,
            t.contact,
            contacts,
        );
        Ok((py.import("mikp._pickle")?.getattr("target")?, (state.into_pyobject(py)?,)))
    }

    /// The target of a pickled state (see ``__reduce__``): one argument per field.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _from_state(
        link: String,
        pose: [f64; 7],
        offset: [f64; 7],
        mask: [bool; 6],
        weight: f64,
        priority: u32,
        contact: bool,
        contacts: Option<Vec<[f64; 3]>>,
    ) -> PyResult<Self> {
        let (pose, offset) = (pose_from_state(pose)?, pose_from_state(offset)?);
        let contacts = contacts.map(|c| c.into_iter().map(nalgebra::Point3::from).collect());
        let inner = Target { link, pose, offset, mask: Mask(mask), weight, priority, contact, contacts };
        inner.validate().map_err(PyMikpError::from)?;
        Ok(PyTarget { inner })
    }

    #[getter]
    fn link(&self) -> &str {
        &self.inner.link
    }

    /// The goal as a (4, 4) pose.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_py(py, &self.inner.pose)
    }

    #[getter]
    fn offset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_py(py, &self.inner.offset)
    }

    #[getter]
    fn mask(&self) -> Vec<bool> {
        self.inner.mask.0.to_vec()
    }

    #[getter]
    fn weight(&self) -> f64 {
        self.inner.weight
    }

    #[getter]
    fn priority(&self) -> u32 {
        self.inner.priority
    }

    /// Whether the target is a contact reached at its goal.
    #[getter]
    fn contact(&self) -> bool {
        self.inner.contact
    }

    /// The contact points of a goal contact in the link frame, (k, 3), or ``None``.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.contacts.as_ref().map(|c| points_to_py(py, c))
    }

    fn __repr__(&self) -> String {
        let t = self.inner.pose.translation.vector;
        let kind = if self.inner.mask == Mask::POSITION {
            "position"
        } else if self.inner.mask == Mask::FULL {
            "pose"
        } else {
            "masked"
        };
        format!(
            "Target({:?}, {kind} at ({:.4}, {:.4}, {:.4}), weight={}, priority={})",
            self.inner.link, t.x, t.y, t.z, self.inner.weight, self.inner.priority
        )
    }
}

/// Contact points as a (k, 3) array.
fn points_to_py<'py>(py: Python<'py>, points: &[Point3<f64>]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    matrix_to_py(py, flat, points.len(), 3)
}

/// A link that stays where it is at ``q0`` (a foot on the floor, a hand on a table).
///
/// With supports the reference frame is free: the solver moves the base so that every support
/// keeps its world pose, and the solution reports the implied ``base_pose``.
///
/// Args:
/// link: The link name.
/// offset: The support frame, a (4, 4) pose in the link frame.
/// contacts: (k, 3) contact points in the link frame for the support polygon; by
///     default the model's own (the NAO's sole outline) or the corners and rims of the
///     link's collision shapes (a mesh's lowest hull vertices along gravity, within
///     5 mm: a sole's outline); a link without shapes, such as a sole frame, takes
///     those of the links fixed to it.
/// normals: Contact normals in the link frame for ``Stability(model="friction")``,
///     pointing from the environment into the robot: one (3,) normal for every contact,
///     or (k, 3), one per point of ``contacts``; by default the support frame's z axis.
/// mu: Friction coefficient of this support's contacts (>= 0); by default the
///     stability constraint's ``mu``.
#[pyclass(frozen, module = "mikp._mikp", name = "Support")]
#[derive(Clone)]
pub(crate) struct PySupport {
    pub(crate) inner: Support,
}

#[pymethods]
impl PySupport {
    #[new]
    #[pyo3(signature = (link, offset=None, contacts=None, normals=None, mu=None))]
    fn new(
        link: String,
        offset: Option<&Bound<'_, PyAny>>,
        contacts: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
        mu: Option<f64>,
    ) -> PyResult<Self> {
        let inner = Support {
            link,
            offset: pose(offset, "offset")?,
            contacts: crate::constraints::contacts_of(contacts)?,
            normals: crate::constraints::normals_of(normals)?,
            mu,
        };
        inner.validate().map_err(PyMikpError::from)?;
        Ok(PySupport { inner })
    }

    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.contacts.as_ref().map(|c| points_to_py(py, c))
    }

    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.normals.as_ref().map(|c| {
            let flat: Vec<f64> = c.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            matrix_to_py(py, flat, c.len(), 3)
        })
    }

    #[getter]
    fn mu(&self) -> Option<f64> {
        self.inner.mu
    }

    /// Pickling, exactly: ``(mikp._pickle.support, (state,))``, the offset as translation and
    /// unit quaternion.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyTuple>,))> {
        let s = &self.inner;
        let points = |v: &Vec<Point3<f64>>| v.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
        let vectors = |v: &Vec<Vector3<f64>>| v.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
        let state = (
            s.link.as_str(),
            pose_state(&s.offset),
            s.contacts.as_ref().map(points),
            s.normals.as_ref().map(vectors),
            s.mu,
        );
        Ok((py.import("mikp._pickle")?.getattr("support")?, (state.into_pyobject(py)?,)))
    }

    /// The support of a pickled state (see ``__reduce__``).
    #[staticmethod]
    #[pyo3(signature = (link, offset, contacts, normals, mu))]
    fn _from_state(
        link: String,
        offset: [f64; 7],
        contacts: Option<Vec<[f64; 3]>>,
        normals: Option<Vec<[f64; 3]>>,
        mu: Option<f64>,
    ) -> PyResult<Self> {
        let inner = Support {
            link,
            offset: pose_from_state(offset)?,
            contacts: contacts.map(|c| c.into_iter().map(Point3::from).collect()),
            normals: normals.map(|n| n.into_iter().map(Vector3::from).collect()),
            mu,
        };
        inner.validate().map_err(PyMikpError::from)?;
        Ok(PySupport { inner })
    }

    #[getter]
    fn link(&self) -> &str {
        &self.inner.link
    }

    #[getter]
    fn offset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_py(py, &self.inner.offset)
    }

    fn __repr__(&self) -> String {
        format!("Support({:?})", self.inner.link)
    }
}

/// The answer of :meth:`Robot.solve`. An unreachable target is ``success=False``, not an
/// exception.
#[pyclass(frozen, module = "mikp._mikp", name = "Solution")]
pub(crate) struct PySolution {
    inner: Solution,
    joint_names: Vec<String>,
}

#[pymethods]
impl PySolution {
    /// The configuration (dof,), always within the joint limits.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.q)
    }

    /// The root's (4, 4) world pose: implied by the supports, or the given base pose.
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_py(py, &self.inner.base_pose)
    }

    /// True only when a fresh forward-kinematics check finds every target and support within
    /// ``tol`` (the seed's soundness theorem).
    #[getter]
    fn success(&self) -> bool {
        self.inner.success
    }

    /// ``converged``, ``max_iterations``, ``stalled``, ``timed_out``, ``interrupted`` (Ctrl-C:
    /// :meth:`Robot.solve` then raises ``KeyboardInterrupt`` instead) or ``skipped``.
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.name()
    }

    /// Iterations of the returned start (at most ``max_iter``).
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Iterations of the repair pass that restored a failed start's supports and constraints
    /// (a short hierarchical descent on them alone; 0 when it did not run or did not help).
    #[getter]
    fn repair_iterations(&self) -> usize {
        self.inner.repair_iterations
    }

    /// Norm of the unweighted errors of all equations [m and rad] (fresh check).
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }

    /// (equations, 2): position [m] and rotation [rad] error per equation: the supports
    /// after the first, then the targets (fresh check); :attr:`equations` names the rows.
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.errors.iter().flat_map(|&(p, r)| [p, r]).collect();
        matrix_to_py(py, flat, self.inner.errors.len(), 2)
    }

    /// The name of each row of :attr:`errors`: ``"support i (link)"`` for the supports after
    /// the first (which anchors the base), then ``"target i (link)"``, ``i`` the index in the
    /// ``supports`` or ``targets`` list of the call.
    #[getter]
    fn equations(&self) -> Vec<String> {
        self.inner.equations.clone()
    }

    /// (iterations, 2): residual before and RMS step of each iteration (step 0 for a damped trial that raised the cost and was not taken).
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.history.iter().flat_map(|h| [h.residual, h.step]).collect();
        matrix_to_py(py, flat, self.inner.history.len(), 2)
    }

    /// With ``iterates=True``: the configuration before each iteration of :attr:`history`, (iterations, dof).
    #[getter]
    fn iterates<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.iterates.iter().flatten().copied().collect();
        matrix_to_py(py, flat, self.inner.iterates.len(), self.inner.q.len())
    }

    /// The method that produced the answer (``auto`` resolved).
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method.name()
    }

    /// Which start produced the answer (0 is ``q0``).
    #[getter]
    fn start_index(&self) -> usize {
        self.inner.start_index
    }

    #[getter]
    fn starts_run(&self) -> usize {
        self.inner.starts_run
    }

    /// Wall-clock time of the solve [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time.as_secs_f64()
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// With :class:`Stability`: the GCoM's signed distance at ``q`` [m] (positive inside) to
    /// the boundary of the support polygon of the solve, the supports' contacts where they were
    /// at ``q0`` (where they must stay; a failed solve restores them when it can); else None.
    #[getter]
    fn margin(&self) -> Option<f64> {
        self.inner.margin
    }

    /// With :class:`SelfCollision` or :class:`Collision` asked for: the smallest signed
    /// distance over every pair they check at ``q`` [m] (a fresh check of every pair).
    #[getter]
    fn min_distance(&self) -> Option<f64> {
        self.inner.min_distance
    }

    /// With :class:`Stability`: the seed's inside test at ``q``; else None.
    #[getter]
    fn stable(&self) -> Option<bool> {
        self.inner.stable
    }

    fn __bool__(&self) -> bool {
        self.inner.success
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution(success={}, status={:?}, method={:?}, iterations={}, residual={:.3e}, start={}, time={:.3e} s)",
            if self.inner.success { "True" } else { "False" },
            self.inner.status.name(),
            self.inner.method.name(),
            self.inner.iterations,
            self.inner.residual,
            self.inner.start_index,
            self.inner.time.as_secs_f64()
        )
    }
}

/// The solve options of a call's keywords (`solve`, `solve_batch`, `plan`), as Python gave
/// them; their defaults are the core's ([`SolveOptions::default`]).
pub(crate) struct SolveKeywords<'a, 'py> {
    pub(crate) method: &'a str,
    pub(crate) tol: f64,
    pub(crate) max_iter: IntArg,
    pub(crate) restarts: IntArg,
    pub(crate) seed: IntArg,
    pub(crate) timeout: Option<f64>,
    pub(crate) select: &'a str,
    pub(crate) top_k: IntArg,
    pub(crate) line_search: bool,
    pub(crate) max_step: f64,
    pub(crate) postures: Option<&'a Bound<'py, PyAny>>,
    pub(crate) minimal_motion: bool,
    pub(crate) iterates: bool,
}

/// A `timeout=` in seconds as the core's [`Duration`]: negative or NaN is refused, a budget
/// beyond `Duration`'s range (`inf`) is none at all.
fn budget(seconds: Option<f64>) -> PyResult<Option<Duration>> {
    match seconds {
        None => Ok(None),
        Some(s) if s >= 0.0 => Ok(Duration::try_from_secs_f64(s).ok()),
        Some(s) => {
            Err(PyMikpError::from(mikp_core::Error::bad_argument("timeout", format!("must be >= 0 seconds, got {s}")))
                .into())
        }
    }
}

impl SolveKeywords<'_, '_> {
    /// The core's [`SolveOptions`], checked by the core.
    pub(crate) fn options(&self, model: &Model) -> PyResult<SolveOptions> {
        let mut opts = SolveOptions {
            method: self.method.parse::<Method>().map_err(PyMikpError::from)?,
            tolerance: self.tol,
            max_iterations: self.max_iter.count("max_iter")?,
            restarts: self.restarts.count("restarts")?,
            seed: self.seed.within("seed", 0, u64::MAX.into(), false)? as u64,
            timeout: budget(self.timeout)?,
            select: self.select.parse::<Select>().map_err(PyMikpError::from)?,
            top_k: self.top_k.count("top_k")?,
            line_search: self.line_search,
            max_step: self.max_step,
            minimal_motion: self.minimal_motion,
            iterates: self.iterates,
            ..SolveOptions::default()
        };
        if let Some(v) = self.postures.filter(|p| !p.is_none()) {
            let d = v.cast::<PyDict>().map_err(|_| PyTypeError::new_err("postures must be a dict of name -> q"))?;
            for (k, q) in d.iter() {
                let name: String = k.extract().map_err(|_| PyTypeError::new_err("postures keys must be strings"))?;
                opts.postures.push((name.clone(), vector(&q, model.dof(), &format!("posture '{name}'"))?));
            }
        }
        opts.validate().map_err(PyMikpError::from)?;
        Ok(opts)
    }
}

pub(crate) fn targets_of(targets: &Bound<'_, PyAny>) -> PyResult<Vec<Target>> {
    if let Ok(t) = targets.cast::<PyTarget>() {
        return Ok(vec![t.get().inner.clone()]);
    }
    let mut out = Vec::new();
    for item in
        targets.try_iter().map_err(|_| PyTypeError::new_err("targets must be a Target or a sequence of Target"))?
    {
        let item = item?;
        let t = item.cast::<PyTarget>().map_err(|_| {
            PyTypeError::new_err(format!(
                "targets must hold mikp.Target objects, got {}",
                item.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        out.push(t.get().inner.clone());
    }
    Ok(out)
}

/// One support: a `mikp.Support`, or a link name (a plain string: `Support(link)`).
fn support_of(item: &Bound<'_, PyAny>) -> PyResult<Option<Support>> {
    if let Ok(s) = item.cast::<PySupport>() {
        return Ok(Some(s.get().inner.clone()));
    }
    if let Ok(link) = item.cast::<PyString>() {
        return Ok(Some(Support::new(link.to_str()?)));
    }
    Ok(None)
}

/// The supports of every call that takes them (`solve`, `solve_batch`, `plan`'s `Step`, the
/// stability queries): a `Support`, a link name, or a sequence of either.
pub(crate) fn supports_of(supports: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Support>> {
    let Some(supports) = supports.filter(|s| !s.is_none()) else { return Ok(Vec::new()) };
    if let Some(s) = support_of(supports)? {
        return Ok(vec![s]);
    }
    let mut out = Vec::new();
    for item in supports
        .try_iter()
        .map_err(|_| PyTypeError::new_err("supports must be a Support, a link name or a sequence of them"))?
    {
        let item = item?;
        let s = support_of(&item)?.ok_or_else(|| {
            PyTypeError::new_err(format!(
                "supports must hold mikp.Support objects or link names, got {}",
                item.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        out.push(s);
    }
    Ok(out)
}

/// The parts of a problem every solving call takes, converted into the core's [`Spec`] (the
/// core fills the defaults and checks everything when it builds the problem).
pub(crate) fn spec_of(
    model: &Model,
    targets: Vec<Target>,
    supports: Option<&Bound<'_, PyAny>>,
    q0: Option<&Bound<'_, PyAny>>,
    base_pose: Option<&Bound<'_, PyAny>>,
    constraints: Option<&Bound<'_, PyAny>>,
    options: SolveOptions,
) -> PyResult<Spec> {
    Ok(Spec {
        targets,
        supports: supports_of(supports)?,
        constraints: crate::constraints::specs_of(constraints)?,
        q0: q0.filter(|q| !q.is_none()).map(|q| vector(q, model.dof(), "q0")).transpose()?,
        base_pose: pose(base_pose, "base_pose")?,
        options,
    })
}

pub(crate) fn wrap(model: &Model, sol: Solution) -> PySolution {
    PySolution { inner: sol, joint_names: model.joint_names().into_iter().map(String::from).collect() }
}

/// `Robot.solve`: converts, then solves through the core's [`Spec`].
pub(crate) fn solve_one(py: Python<'_>, model: &Model, targets: &Bound<'_, PyAny>, spec: Spec) -> PyResult<PySolution> {
    let mut spec = Spec { targets: targets_of(targets)?, ..spec };
    let sol = enter(py, Runs::Here, move |stop| {
        spec.options.interrupt = Some(stop.interrupt());
        spec.solve(model)
    })?;
    Ok(wrap(model, sol))
}

/// `Robot.solve_batch`: one problem per target list (the rest of `spec` shared), in parallel.
pub(crate) fn solve_many(
    py: Python<'_>,
    model: &Model,
    target_lists: &Bound<'_, PyAny>,
    spec: Spec,
    starts: Option<Vec<Vec<f64>>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Vec<PySolution>> {
    let lists: Vec<Vec<Target>> = target_lists
        .try_iter()
        .map_err(|_| PyTypeError::new_err("solve_batch takes a sequence of target lists"))?
        .map(|t| targets_of(&t?))
        .collect::<PyResult<_>>()?;
    let mut spec = spec;
    let total = lists.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let shown = std::sync::atomic::AtomicUsize::new(usize::MAX);
    // The caller's thread reports the count the pool has reached, when it changed.
    let tick = |py: Python<'_>| -> PyResult<()> {
        let Some(cb) = &progress else { return Ok(()) };
        let now = done.load(std::sync::atomic::Ordering::Relaxed);
        if shown.swap(now, std::sync::atomic::Ordering::Relaxed) != now {
            cb.call1(py, (now, total))?;
        }
        Ok(())
    };
    let sols = enter_watched(py, Runs::OnPool, &tick, |stop| {
        spec.options.interrupt = Some(stop.interrupt());
        spec.solve_batch_counted(model, &lists, starts.as_deref(), &done)
    });
    crate::signals::close_progress(py, progress.as_ref())?;
    Ok(sols?.into_iter().map(|s| wrap(model, s)).collect())
}
