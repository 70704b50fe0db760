//! `mikp.Stability`, `mikp.JointChange`, `mikp.Posture`, `mikp.ComCentring`: the core's constraint specifications
//! ([`ConstraintSpec`]) as Python values, passed as `constraints=[...]`.

use crate::collision::{PyCollision, PySelfCollision};
use crate::convert::{IntArg, array_to_py, matrix_rows, vector};
use crate::errors::PyMikpError;
use mikp_core::constraints::OBJECTIVE_PRIORITY;
use mikp_core::problem::{ConstraintSpec, Objective, Stability, StabilityModel};
use mikp_core::stability::ComCentring;
use nalgebra::Vector3;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

/// Whole-body static stability (seed section 6.4): the ground-projected centre of mass at
/// least ``margin`` [m] inside the support polygon (the convex hull of every support's contact
/// points projected on the plane normal to ``gravity``).
///
/// The seed's inside test (Eq. 6.32-6.33) is the verdict (``Solution.stable``); the solver
/// uses the smooth form, one half-plane per hull edge. A degenerate polygon (one contact point,
/// or all collinear) has no inside: its margin is minus the distance to it, so a margin above
/// the tolerance cannot be met and the solve reports ``success=False`` (inequalities hold to
/// ``tol``, so ``margin=0`` can succeed on the point or segment itself, with ``stable=False``).
///
/// With ``model="friction"`` (beyond the seed) the region is instead the static-equilibrium
/// region of Bretl and Lall: the CoM positions (across gravity) at which contact forces inside
/// every contact's friction cone balance gravity, so hands on walls and feet on slopes count.
/// The cones are linearised as inscribed pyramids of ``sides`` edges (conservative: every point
/// of the region is in equilibrium under the exact cones too); the region is computed once per
/// solve, from the supports at ``q0``, and clipped to 10 m about the contacts. Contacts without
/// any equilibrium raise ``ValueError`` naming the reason. Coplanar horizontal contacts give
/// the support polygon for any ``mu``. ``Solution.margin``/``stable`` are measured on the
/// chosen region.
///
/// Args:
///     margin: Required signed distance to the region's boundary [m] (negative tolerates the
///         GCoM outside by that much).
///     model: ``"projected"`` (the seed's support polygon) or ``"friction"``.
///     mu: Friction coefficient of the contacts whose :class:`Support` gives none (friction
///         model).
///     sides: Edges of each linearised friction pyramid, 3 to 256 (friction model).
///     gravity: Gravity direction (default ``(0, 0, -1)``); only its direction counts.
///     priority: Priority level (default -1: before the targets' default 0).
#[pyclass(frozen, module = "mikp._mikp", name = "Stability")]
#[derive(Clone)]
pub(crate) struct PyStability {
    pub(crate) inner: Stability,
}

/// `gravity=`: a finite (3,) vector, default the core's (the core refuses a zero one where it
/// uses it).
pub(crate) fn gravity_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(Stability::default().gravity),
        Some(g) => {
            let v = vector(g, 3, "gravity")?;
            Ok(Vector3::new(v[0], v[1], v[2]))
        }
    }
}

/// `priority=`: an int in the i64 range.
fn priority_of(p: IntArg) -> PyResult<i64> {
    Ok(p.within("priority", i64::MIN.into(), i64::MAX.into(), false)? as i64)
}

/// The default priority of objectives, as the argument's default.
const OBJECTIVE: IntArg = IntArg::Value(OBJECTIVE_PRIORITY as i128);

/// An objective's weight and priority, checked by the core.
fn objective_of(weight: f64, priority: IntArg) -> PyResult<Objective> {
    let o = Objective { weight, priority: priority_of(priority)? };
    o.validate().map_err(PyMikpError::from)?;
    Ok(o)
}

#[pymethods]
impl PyStability {
    #[new]
    #[pyo3(text_signature = "(margin=0.01, *, model='projected', mu=0.7, sides=8, gravity=None, priority=None)")]
    #[pyo3(signature = (margin=Stability::DEFAULT_MARGIN, *, model="projected", mu=None, sides=None, gravity=None, priority=None))]
    fn new(
        margin: f64,
        model: &str,
        mu: Option<f64>,
        sides: Option<IntArg>,
        gravity: Option<&Bound<'_, PyAny>>,
        priority: Option<IntArg>,
    ) -> PyResult<Self> {
        let d = Stability::default();
        let inner = Stability {
            margin,
            priority: priority.map(priority_of).transpose()?.unwrap_or(d.priority),
            ..stability_model_of(model, mu, sides, gravity)?
        };
        inner.validate().map_err(PyMikpError::from)?;
        Ok(PyStability { inner })
    }

    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }

    #[getter]
    fn gravity(&self) -> [f64; 3] {
        [self.inner.gravity.x, self.inner.gravity.y, self.inner.gravity.z]
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.inner.priority
    }

    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model.name()
    }

    #[getter]
    fn mu(&self) -> f64 {
        self.inner.mu
    }

    #[getter]
    fn sides(&self) -> usize {
        self.inner.sides
    }

    fn __repr__(&self) -> String {
        format!(
            "Stability(margin={}, model={:?}, mu={}, sides={}, gravity={:?}, priority={})",
            self.inner.margin,
            self.inner.model.name(),
            self.inner.mu,
            self.inner.sides,
            self.gravity(),
            self.inner.priority
        )
    }
}

/// Optimisation term ``argmin w |q - q0|^2 / 2`` (seed Eq. 6.3): the answer closest to the
/// start. Lowest priority by default: with ``"auto"``, ``"hierarchical"`` and
/// ``"prioritized"`` it only uses the freedom the targets leave; the other methods weigh its
/// rows against the targets' (least squares), which pulls them off by about ``weight``.
#[pyclass(frozen, module = "mikp._mikp", name = "JointChange")]
#[derive(Clone)]
pub(crate) struct PyJointChange {
    inner: Objective,
}

#[pymethods]
impl PyJointChange {
    #[new]
    #[pyo3(text_signature = "(weight=0.001, *, priority=1000000)")]
    #[pyo3(signature = (weight=Objective::DEFAULT_WEIGHT, *, priority=OBJECTIVE))]
    fn new(weight: f64, priority: IntArg) -> PyResult<Self> {
        Ok(PyJointChange { inner: objective_of(weight, priority)? })
    }

    #[getter]
    fn weight(&self) -> f64 {
        self.inner.weight
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.inner.priority
    }
}

/// Optimisation term ``argmin w |q - q_ref|^2 / 2``: posture regularisation towards ``q``.
#[pyclass(frozen, module = "mikp._mikp", name = "Posture")]
#[derive(Clone)]
pub(crate) struct PyPosture {
    posture: Vec<f64>,
    inner: Objective,
}

#[pymethods]
impl PyPosture {
    #[new]
    #[pyo3(text_signature = "(q, weight=0.001, *, priority=1000000)")]
    #[pyo3(signature = (q, weight=Objective::DEFAULT_WEIGHT, *, priority=OBJECTIVE))]
    fn new(q: &Bound<'_, PyAny>, weight: f64, priority: IntArg) -> PyResult<Self> {
        let n = crate::convert::shape_of(q, "q")?.first().copied().unwrap_or(0);
        Ok(PyPosture { posture: vector(q, n, "q")?, inner: objective_of(weight, priority)? })
    }

    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArrayDyn<f64>> {
        array_to_py(py, self.posture.clone(), &[self.posture.len()])
    }

    #[getter]
    fn weight(&self) -> f64 {
        self.inner.weight
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.inner.priority
    }
}

/// Optimisation term ``argmin w |GCoM(q) - point|^2 / 2``: the ground-projected centre of
/// mass (on the plane normal to ``(0, 0, -1)``) drawn to ``point``, the world ``(x, y)`` of a
/// ground point, by default the centroid of the supports' polygon at ``q0`` (a CoM task, as
/// in Pink, mink or PlaCo, on the GCoM). Lowest priority by default, like :class:`Posture`:
/// it only uses the freedom the targets and supports leave, so that with :class:`Stability`
/// the answer keeps its margin and moves the GCoM as far towards ``point`` as it can. A weight
/// of 10 pulls the GCoM (in metres) back in a few tens of iterations. With minimal motion (the
/// default) only the joints of the stage that answers serve it, and a narrower stage may
/// answer before it moved the GCoM at all: pass ``minimal_motion=False`` to let the whole
/// body serve it.
///
/// Args:
///     point: The world ``(x, y)`` the GCoM is drawn to, or ``None`` (the default) for the
///         centroid of the supports' polygon (the problem then needs supports).
///     weight: The term's weight ``w > 0``.
///     priority: Priority level (default 1000000, after every target).
///
/// Raises:
///     ValueError: a non-finite point or a weight that is not positive and finite; at the
///         solve, no point and no supports.
///
/// Example:
///     >>> import mikp
///     >>> nao = mikp.models.nao()
///     >>> feet = [mikp.Support("l_sole"), mikp.Support("r_sole")]
///     >>> hand = nao.link_pose(nao.postures["stand"], "r_gripper")[:3, 3] + [0.12, 0.0, -0.05]
///     >>> q0 = nao.postures["stand"]
///     >>> plain = nao.solve(mikp.Target("r_gripper", hand), supports=feet, q0=q0,
///     ...                   constraints=[mikp.Stability(0.01)])
///     >>> centred = nao.solve(mikp.Target("r_gripper", hand), supports=feet, q0=q0,
///     ...                     constraints=[mikp.Stability(0.01), mikp.ComCentring()],
///     ...                     minimal_motion=False)
///     >>> centred.success and centred.margin > plain.margin
///     True
#[pyclass(frozen, module = "mikp._mikp", name = "ComCentring")]
#[derive(Clone)]
pub(crate) struct PyComCentring {
    point: Option<[f64; 2]>,
    inner: Objective,
}

#[pymethods]
impl PyComCentring {
    #[new]
    #[pyo3(text_signature = "(point=None, weight=10.0, *, priority=1000000)")]
    #[pyo3(signature = (point=None, weight=ComCentring::DEFAULT_WEIGHT, *, priority=OBJECTIVE))]
    fn new(point: Option<&Bound<'_, PyAny>>, weight: f64, priority: IntArg) -> PyResult<Self> {
        let point = point.filter(|p| !p.is_none()).map(|p| vector(p, 2, "point")).transpose()?.map(|v| [v[0], v[1]]);
        let inner = objective_of(weight, priority)?;
        ConstraintSpec::ComCentring { point, objective: inner }.validate().map_err(PyMikpError::from)?;
        Ok(PyComCentring { point, inner })
    }

    /// The world ``(x, y)`` the GCoM is drawn to, or ``None`` for the supports' centroid.
    #[getter]
    fn point<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.point.map(|p| array_to_py(py, p.to_vec(), &[2]))
    }

    #[getter]
    fn weight(&self) -> f64 {
        self.inner.weight
    }

    #[getter]
    fn priority(&self) -> i64 {
        self.inner.priority
    }

    fn __repr__(&self) -> String {
        match self.point {
            Some([x, y]) => {
                format!(
                    "ComCentring(point=[{x:?}, {y:?}], weight={:?}, priority={})",
                    self.inner.weight, self.inner.priority
                )
            }
            None => format!("ComCentring(weight={:?}, priority={})", self.inner.weight, self.inner.priority),
        }
    }
}

/// The `constraints=` argument: one constraint object or a sequence of them.
pub(crate) fn specs_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<ConstraintSpec>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Vec::new()) };
    let one = |item: &Bound<'_, PyAny>| -> PyResult<ConstraintSpec> {
        if let Ok(s) = item.cast::<PyStability>() {
            Ok(ConstraintSpec::Stability(s.get().inner))
        } else if let Ok(s) = item.cast::<PyJointChange>() {
            Ok(ConstraintSpec::JointChange(s.get().inner))
        } else if let Ok(s) = item.cast::<PyPosture>() {
            Ok(ConstraintSpec::Posture { q: s.get().posture.clone(), objective: s.get().inner })
        } else if let Ok(s) = item.cast::<PyComCentring>() {
            Ok(ConstraintSpec::ComCentring { point: s.get().point, objective: s.get().inner })
        } else if let Ok(s) = item.cast::<PySelfCollision>() {
            Ok(s.get().spec())
        } else if let Ok(s) = item.cast::<PyCollision>() {
            Ok(s.get().spec())
        } else {
            Err(PyTypeError::new_err(
                "constraints must hold mikp.Stability, mikp.JointChange, mikp.Posture, mikp.ComCentring, mikp.SelfCollision or mikp.Collision objects",
            ))
        }
    };
    if let Ok(s) = one(obj) {
        return Ok(vec![s]);
    }
    obj.try_iter()
        .map_err(|_| PyTypeError::new_err("constraints must be a sequence of constraint objects"))?
        .map(|i| one(&i?))
        .collect()
}

/// `contacts=` of a support: a (k, 3) array in the link frame.
pub(crate) fn contacts_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<nalgebra::Point3<f64>>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    // An empty set is refused by the core's `Support::validate`.
    let (flat, _) = matrix_rows(obj, 3, "contacts")?;
    Ok(Some(flat.chunks(3).map(|c| nalgebra::Point3::new(c[0], c[1], c[2])).collect()))
}

/// `normals=` of a support: a (3,) normal for every contact or a (k, 3) array, in the link
/// frame (the core checks the count against the contacts).
pub(crate) fn normals_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<Vector3<f64>>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    let flat = if crate::convert::shape_of(obj, "normals")?.len() == 1 {
        vector(obj, 3, "normals")?
    } else {
        matrix_rows(obj, 3, "normals")?.0
    };
    Ok(Some(flat.chunks(3).map(|c| Vector3::new(c[0], c[1], c[2])).collect()))
}

/// `sides=`: the pyramid's edge count, default the core's (the core checks its range).
fn sides_of(sides: Option<IntArg>) -> PyResult<usize> {
    Ok(sides.map(|s| s.count("sides")).transpose()?.unwrap_or(Stability::default().sides))
}

/// The stability model keywords (`model`, `mu`, `sides`, `gravity`) of `Stability` and
/// `Robot.support_region` as a core [`Stability`] with the default margin and priority.
pub(crate) fn stability_model_of(
    model: &str,
    mu: Option<f64>,
    sides: Option<IntArg>,
    gravity: Option<&Bound<'_, PyAny>>,
) -> PyResult<Stability> {
    let d = Stability::default();
    Ok(Stability {
        gravity: gravity_of(gravity)?,
        model: StabilityModel::from_name(model).map_err(PyMikpError::from)?,
        mu: mu.unwrap_or(d.mu),
        sides: sides_of(sides)?,
        ..d
    })
}
