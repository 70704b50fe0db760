//! `mikp.Robot`: a thin handle on an immutable core [`Model`].

use crate::convert::IntArg;
use crate::convert::{array_to_py, matrix_rows, matrix_to_py, pose, pose_to_py, vector};
use crate::errors::{PyMikpError, guard, warn_model};
use crate::signals::{Runs, enter};
use crate::solve::{PySolution, SolveKeywords, solve_many, solve_one, spec_of};
use mikp_core::planning::PlanOptions;
use mikp_core::problem::SolveOptions;

/// The core's solve options, whose fields are the keyword defaults of the solving calls.
fn opt() -> SolveOptions {
    SolveOptions::default()
}
use mikp_core::kinematics::{com_batch, jacobian_batch, link_pose_batch};
use mikp_core::math::Pose;
use mikp_core::{KinematicsData, Model};
use nalgebra::{Matrix3xX, Matrix6xX, Point3};
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// A robot model: an immutable kinematic tree (see the stub file for the documented API).
#[pyclass(frozen, module = "mikp._mikp", name = "Robot")]
pub(crate) struct PyRobot {
    pub(crate) model: Arc<Model>,
    /// The URDF file the model came from (absolute), to resolve mesh file names against.
    source: Option<std::path::PathBuf>,
}

type Res<T> = Result<T, PyMikpError>;

impl PyRobot {
    pub(crate) fn new(model: Model) -> Self {
        PyRobot { model: Arc::new(model), source: None }
    }

    fn data(&self, q: &Bound<'_, PyAny>, base_pose: Option<&Bound<'_, PyAny>>) -> PyResult<KinematicsData> {
        let q = vector(q, self.model.dof(), "q")?;
        let base = pose(base_pose, "base_pose")?;
        let mut data = KinematicsData::new(&self.model);
        data.update(&self.model, &q, &base).map_err(PyMikpError::from)?;
        Ok(data)
    }

    /// Kinematics of the links from the root down to `links` only (for poses and Jacobians).
    fn path_data(
        &self,
        q: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        links: &[usize],
    ) -> PyResult<KinematicsData> {
        let q = vector(q, self.model.dof(), "q")?;
        let base = pose(base_pose, "base_pose")?;
        let mut data = KinematicsData::new(&self.model);
        for &l in links {
            data.update_path_unchecked(&self.model, &q, &base, l);
        }
        Ok(data)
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
    /// Loads a robot from a URDF file (emitting the model's warnings as `ModelWarning`s).
    #[staticmethod]
    fn from_urdf(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        guard(|| {
            let model = Model::from_urdf_file(&path).map_err(PyMikpError::from)?;
            warn_model(py, &model)?;
            Ok(PyRobot { model: Arc::new(model), source: std::path::absolute(&path).ok() })
        })
    }

    /// Loads a robot from URDF text (emitting the model's warnings as `ModelWarning`s).
    #[staticmethod]
    fn from_urdf_string(py: Python<'_>, xml: &str) -> PyResult<Self> {
        guard(|| {
            let model = Model::from_urdf_str(xml).map_err(PyMikpError::from)?;
            warn_model(py, &model)?;
            Ok(PyRobot::new(model))
        })
    }

    /// The serial sub-model from `base_link` down to `tip_link`.
    fn chain(&self, base_link: &str, tip_link: &str) -> PyResult<Self> {
        guard(|| Ok(PyRobot::new(self.model.chain(base_link, tip_link).map_err(PyMikpError::from)?)))
    }

    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().into_iter().map(String::from).collect()
    }

    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.links().iter().map(|l| l.name.clone()).collect()
    }

    #[getter]
    fn root_link(&self) -> &str {
        &self.model.root_link().name
    }

    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.lower())
    }

    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.upper())
    }

    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.velocity_limits())
    }

    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.neutral())
    }

    #[getter]
    fn source_path(&self) -> Option<String> {
        self.source.as_ref().map(|p| p.display().to_string())
    }

    #[getter]
    fn chains(&self) -> Vec<(String, Vec<String>)> {
        let names = self.model.joint_names();
        self.model
            .chains()
            .iter()
            .map(|c| (c.name.clone(), c.coordinates.iter().map(|&i| names[i].to_string()).collect()))
            .collect()
    }

    #[getter]
    fn link_parents(&self) -> Vec<Option<String>> {
        let links = self.model.links();
        (0..links.len()).map(|l| self.model.parent_link(l).map(|p| links[p].name.clone())).collect()
    }

    /// The visual or collision shapes of every link, as dictionaries (see the stub file).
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
                    Shape::Mesh { filename, scale } => {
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

    /// Contact points of `link` in its frame, (k, 3) (empty when the model has none).
    fn contact_points<'py>(&self, py: Python<'py>, link: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let l = &self.model.links()[self.link(link)?];
            let flat: Vec<f64> = l.contacts.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            Ok(matrix_to_py(py, flat, l.contacts.len(), 3))
        })
    }

    #[pyo3(signature = (q, base_pose=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let data = self.data(q, base_pose)?;
            let out = PyDict::new(py);
            for (link, p) in self.model.links().iter().zip(&data.link_poses) {
                out.set_item(&link.name, pose_to_py(py, p))?;
            }
            Ok(out)
        })
    }

    #[pyo3(signature = (q, link, offset=None, base_pose=None))]
    fn link_pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let offset = pose(offset, "offset")?;
            let data = self.path_data(q, base_pose, &[l])?;
            Ok(pose_to_py(py, &(data.link_poses[l] * offset)))
        })
    }

    #[pyo3(signature = (q, link, offset=None, base_pose=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let point = Point3::from(pose(offset, "offset")?.translation.vector);
            let data = self.path_data(q, base_pose, &[l])?;
            let mut j = Matrix6xX::zeros(self.model.dof());
            data.jacobian_into(&self.model, l, &point, &mut j);
            Ok(matrix_to_py(py, j.transpose().as_slice().to_vec(), 6, self.model.dof()))
        })
    }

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
            let data = self.path_data(q, base_pose, &[s, t])?;
            let mut j = Matrix6xX::zeros(self.model.dof());
            data.relative_jacobian_into(&self.model, s, t, &point, &mut j);
            Ok(matrix_to_py(py, j.transpose().as_slice().to_vec(), 6, self.model.dof()))
        })
    }

    #[pyo3(signature = (q, base_pose=None, subtree=None))]
    fn com<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
        subtree: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let link = subtree.map(|s| self.link(s)).transpose()?.unwrap_or(self.model.root());
            let mut data = self.data(q, base_pose)?;
            let c = data.subtree_com(&self.model, link).ok_or_else(|| {
                crate::errors::MikpError::new_err(format!(
                    "the subtree of link '{}' has no mass: its centre of mass is undefined",
                    self.model.links()[link].name
                ))
            })?;
            Ok(PyArray1::from_slice(py, c.coords.as_slice()))
        })
    }

    #[pyo3(signature = (q, base_pose=None))]
    fn com_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let mut data = self.data(q, base_pose)?;
            let mut j = Matrix3xX::zeros(self.model.dof());
            data.com_jacobian_into(&self.model, &mut j);
            Ok(matrix_to_py(py, j.transpose().as_slice().to_vec(), 3, self.model.dof()))
        })
    }

    #[pyo3(signature = (qs, link, offset=None, base_pose=None))]
    fn link_pose_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let offset = pose(offset, "offset")?;
            let (qs, rows, base) = self.batch_input(qs, base_pose)?;
            let model = &self.model;
            let out = enter(py, Runs::Here, |_| link_pose_batch(model, &qs, &base, l, &offset))?;
            Ok(array_to_py(py, out, &[rows, 4, 4]))
        })
    }

    #[pyo3(signature = (qs, link, offset=None, base_pose=None))]
    fn jacobian_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        link: &str,
        offset: Option<&Bound<'py, PyAny>>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let l = self.link(link)?;
            let point = Point3::from(pose(offset, "offset")?.translation.vector);
            let (qs, rows, base) = self.batch_input(qs, base_pose)?;
            let model = &self.model;
            let out = enter(py, Runs::Here, |_| jacobian_batch(model, &qs, &base, l, &point))?;
            Ok(array_to_py(py, out, &[rows, 6, self.model.dof()]))
        })
    }

    #[pyo3(signature = (qs, base_pose=None))]
    fn com_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let (qs, rows, base) = self.batch_input(qs, base_pose)?;
            let model = &self.model;
            let out = enter(py, Runs::Here, |_| com_batch(model, &qs, &base))?;
            Ok(matrix_to_py(py, out, rows, 3))
        })
    }

    /// Solves the Multiple IKP (see the stub for the documented API).
    #[pyo3(
        text_signature = "(self, targets, *, supports=None, q0=None, base_pose=None, constraints=None, method='auto', tol=1e-06, max_iter=200, restarts=0, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None)"
    )]
    #[pyo3(signature = (targets, *, supports=None, q0=None, base_pose=None, constraints=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(opt().max_iterations), restarts=IntArg::from(opt().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None))]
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
        }
        .options(&self.model)?;
        let spec = spec_of(&self.model, Vec::new(), supports, q0, base_pose, constraints, options)?;
        solve_one(py, &self.model, targets, spec)
    }

    /// Solves one problem per target list, in parallel (same supports, start and options).
    #[pyo3(
        text_signature = "(self, target_lists, *, supports=None, q0=None, base_pose=None, constraints=None, method='auto', tol=1e-06, max_iter=200, restarts=0, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None)"
    )]
    #[pyo3(signature = (target_lists, *, supports=None, q0=None, base_pose=None, constraints=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(opt().max_iterations), restarts=IntArg::from(opt().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve_batch(
        &self,
        py: Python<'_>,
        target_lists: &Bound<'_, PyAny>,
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
        }
        .options(&self.model)?;
        let spec = spec_of(&self.model, Vec::new(), supports, q0, base_pose, constraints, options)?;
        solve_many(py, &self.model, target_lists, spec)
    }

    /// The support polygon of `supports` at `q`: (h, 2) hull vertices, counter-clockwise.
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

    /// The signed distance \[m\] of the GCoM to the support polygon's boundary at `q` (positive
    /// inside).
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

    /// The ground-projected centre of mass at `q` in the support polygon's plane coordinates.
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

    /// Plans through `steps` from `q0` (see the stub for the documented API).
    #[pyo3(
        text_signature = "(self, q0, steps, *, base_pose=None, constraints=None, interpolation='linear', max_deviation=0.005, joint_precision=0.001, support_tolerance=0.0001, progress=None, method='auto', tol=1e-06, max_iter=200, restarts=0, seed=0, timeout=None, select='first', top_k=3, line_search=True, max_step=0.5, postures=None)"
    )]
    #[pyo3(signature = (q0, steps, *, base_pose=None, constraints=None, interpolation=PlanOptions::default().interpolation.name(), max_deviation=PlanOptions::default().max_deviation, joint_precision=PlanOptions::default().joint_precision, support_tolerance=PlanOptions::default().support_tolerance, progress=None, method=opt().method.name(), tol=opt().tolerance, max_iter=IntArg::from(opt().max_iterations), restarts=IntArg::from(opt().restarts), seed=IntArg::Value(opt().seed.into()), timeout=None, select=opt().select.name(), top_k=IntArg::from(opt().top_k), line_search=opt().line_search, max_step=opt().max_step, postures=None))]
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
        }
        .options(&self.model)?;
        let keywords = crate::plan::PlanKeywords { interpolation, max_deviation, joint_precision, support_tolerance };
        crate::plan::plan_steps(py, &self.model, q0, steps, base_pose, constraints, keywords, solve, progress)
    }

    /// Seed 7.1 metrics of the joint path through `waypoints` (k, dof) for a point on `link`.
    #[pyo3(signature = (waypoints, link, *, interpolation="linear", offset=None, base_pose=None, samples=None, joint_precision=1e-3))]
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
    ) -> PyResult<Bound<'py, PyDict>> {
        let samples = samples.map_or(Ok(400), |s| crate::convert::count(s, "samples", 1))?;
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
            let m = mikp_core::planning::path_metrics(&self.model, &path, l, &point, &base, samples, joint_precision)
                .map_err(PyMikpError::from)?;
            let d = PyDict::new(py);
            d.set_item("D", m.distance)?;
            d.set_item("L", m.length)?;
            d.set_item("E", m.joint_motion)?;
            d.set_item("feasible", m.feasible)?;
            d.set_item("min_sigma", m.min_sigma)?;
            d.set_item("accuracy", m.accuracy)?;
            d.set_item("max_deviation", m.max_deviation)?;
            Ok(d)
        })
    }

    /// The model's named postures (start-point library), by name.
    #[getter]
    fn postures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (name, q) in self.model.postures() {
            out.set_item(name, PyArray1::from_slice(py, q))?;
        }
        Ok(out)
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
