//! `mikp._mikp.defaults()`: the core's defaults of every keyword a call leaves out, so that the
//! stub and the docs can be checked against them (they are defined once, in the core).

use mikp_core::planning::PlanOptions;
use mikp_core::problem::{Clearance, Objective, SolveOptions, Stability, Target};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{"solve": {...}, "plan": {...}, "export": {...}, "Target": {...}, "Stability": {...},
/// "JointChange": {...}, "Posture": {...}, "ComCentring": {...}, "SelfCollision": {...}, "Collision": {...},
/// "decomposed_collision": {...}}`,
/// keyword -> default value.
pub(crate) fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let s = SolveOptions::default();
    let solve = PyDict::new(py);
    solve.set_item("method", s.method.name())?;
    solve.set_item("tol", s.tolerance)?;
    solve.set_item("max_iter", s.max_iterations)?;
    solve.set_item("restarts", s.restarts)?;
    solve.set_item("seed", s.seed)?;
    solve.set_item("timeout", s.timeout.map(|t| t.as_secs_f64()))?;
    solve.set_item("select", "first")?;
    solve.set_item("top_k", s.top_k)?;
    solve.set_item("line_search", s.line_search)?;
    solve.set_item("max_step", s.max_step)?;
    solve.set_item("minimal_motion", s.minimal_motion)?;
    solve.set_item("iterates", s.iterates)?;
    let p = PlanOptions::default();
    let plan = PyDict::new(py);
    plan.set_item("interpolation", p.interpolation.name())?;
    plan.set_item("max_deviation", p.max_deviation)?;
    plan.set_item("joint_precision", p.joint_precision)?;
    plan.set_item("support_tolerance", p.support_tolerance)?;
    plan.set_item("timing", p.timing.name())?;
    plan.set_item("speed", p.speed)?;
    plan.set_item("duration", p.duration)?;
    // Empty in the core: DEFAULT_MAX_ACCELERATION on every joint.
    plan.set_item("max_acceleration", None::<f64>)?;
    plan.set_item("stop_at_steps", p.stop_at_steps)?;
    plan.set_item("zmp", p.zmp)?;
    // Through (the plain spline) is None in Python.
    plan.set_item("smoothing", (p.smoothing != mikp_core::planning::Smoothing::Through).then(|| p.smoothing.name()))?;
    plan.set_item("jerk_link", p.jerk_link.clone())?;
    plan.set_item("restarts", p.solve.restarts)?;
    plan.set_item("minimal_motion", p.solve.minimal_motion)?;
    let export = PyDict::new(py);
    export.set_item("dt", mikp_core::planning::EXPORT_PERIOD)?;
    let t = Target::pose("", mikp_core::math::Pose::identity());
    let target = PyDict::new(py);
    target.set_item("weight", t.weight)?;
    target.set_item("priority", t.priority)?;
    let st = Stability::default();
    let stability = PyDict::new(py);
    stability.set_item("margin", st.margin)?;
    stability.set_item("gravity", [st.gravity.x, st.gravity.y, st.gravity.z])?;
    stability.set_item("priority", st.priority)?;
    stability.set_item("model", st.model.name())?;
    stability.set_item("mu", st.mu)?;
    stability.set_item("sides", st.sides)?;
    let o = Objective::default();
    let objective = PyDict::new(py);
    objective.set_item("weight", o.weight)?;
    objective.set_item("priority", o.priority)?;
    let c = Clearance::default();
    let clearance = PyDict::new(py);
    clearance.set_item("margin", c.margin)?;
    clearance.set_item("activation", c.activation)?;
    clearance.set_item("priority", c.priority)?;
    let d = mikp_core::collision::Decomposition::default();
    let decomposed = PyDict::new(py);
    decomposed.set_item("max_parts", d.max_parts)?;
    decomposed.set_item("resolution", d.resolution)?;
    let tracker = PyDict::new(py);
    tracker.set_item("dt", mikp_core::tracking::DEFAULT_DT)?;
    let frame = PyDict::new(py);
    let f = mikp_core::tracking::frame_options();
    frame.set_item("max_iter", f.max_iterations)?;
    frame.set_item("restarts", f.restarts)?;
    let out = PyDict::new(py);
    out.set_item("solve", solve)?;
    out.set_item("plan", plan)?;
    out.set_item("export", export)?;
    out.set_item("tracker", tracker)?;
    out.set_item("frame", frame)?;
    out.set_item("Target", target)?;
    out.set_item("Stability", stability)?;
    out.set_item("JointChange", objective.copy()?)?;
    out.set_item("Posture", objective)?;
    let centring = PyDict::new(py);
    centring.set_item("point", py.None())?;
    centring.set_item("weight", mikp_core::stability::ComCentring::DEFAULT_WEIGHT)?;
    centring.set_item("priority", o.priority)?;
    out.set_item("ComCentring", centring)?;
    out.set_item("SelfCollision", clearance.copy()?)?;
    out.set_item("Collision", clearance)?;
    out.set_item("decomposed_collision", decomposed)?;
    Ok(out)
}
