//! Solve inputs: random problems on the NAO or on a small tree built from the bytes: targets
//! (reachable, random or hostile), supports, masks, every method, options, stability and
//! objectives. A quarter of the inputs draw hostile values (NaN, infinities, bad lengths and
//! weights, invalid options); the others only valid ones, so that most reach the solvers.
//! Each solve is bounded (few iterations and restarts, a short timeout).

use super::check::{assert_solution, fk};
use super::input::Input;
use mikp_core::constraints::STABILITY_PRIORITY;
use mikp_core::constraints::{Constraint, JointChange, PostureRegularization};
use mikp_core::math::Pose;
use mikp_core::model::{Geometry, Inertial, JointKind, JointSpec, Limits, Link, Mimic, Shape};
use mikp_core::problem::{ConstraintSpec, Mask, Select, SolveOptions, Spec, Stability, Support, Target};
use mikp_core::solve::{Method, Solution, solve};
use mikp_core::{Model, models};
use nalgebra::Vector3;
use std::sync::{Arc, LazyLock};
use std::time::Duration;

static NAO: LazyLock<Model> = LazyLock::new(models::nao);

/// The target: `Ok(None)` when the bytes make no valid problem, the solution otherwise; an
/// error from `solve` itself only for options or a start that are invalid.
pub fn run(data: &[u8]) -> mikp_core::Result<Option<Solution>> {
    let mut u = Input::new(data);
    // Zero bytes (and an exhausted input) decode to the common case throughout.
    u.hostile = u.below(4) == 3;
    let built;
    let model: &Model = if u.flag() {
        &NAO
    } else {
        built = match tree(&mut u) {
            Ok(m) => m,
            Err(_) => return Ok(None),
        };
        &built
    };
    let names: Vec<String> = model.links().iter().map(|l| l.name.clone()).collect();
    // From the last link (a leaf) backwards.
    let link = |u: &mut Input<'_>| match u.below(32) {
        31 => "nowhere".to_string(),
        _ => names[names.len() - 1 - u.below(names.len())].clone(),
    };
    let q0 = configuration(&mut u, model);
    let base = match u.below(4) {
        0 => u.pose(),
        1 => u.sane_pose(),
        _ => Pose::identity(),
    };
    let mut targets = Vec::new();
    let count = (1 + u.below(4)) % 4;
    for _ in 0..count {
        let name = link(&mut u);
        targets.push(target(&mut u, model, name, &base));
    }
    let mut supports = Vec::new();
    for _ in 0..u.below(3) {
        let name = link(&mut u);
        let offset = if u.below(4) == 0 { u.pose() } else { Pose::identity() };
        let contacts = u.flag().then(|| (0..u.below(5)).map(|_| u.point()).collect());
        supports.push(Support { link: name, offset, contacts, normals: None, mu: None });
    }
    let mut spec = Spec::from_parts(&targets, &supports, &q0, &base);
    if u.flag() {
        let margin = if u.below(4) == 0 { u.float() } else { u.range(-0.05, 0.05) };
        let gravity = if u.flag() { -Vector3::z() } else { u.vector() };
        let priority = if u.flag() { i64::from(u.byte()) - 128 } else { STABILITY_PRIORITY };
        spec =
            spec.constraint(ConstraintSpec::Stability(Stability { margin, gravity, priority, ..Stability::default() }));
    }
    let mut objectives: Vec<Arc<dyn Constraint>> = Vec::new();
    if u.below(4) == 3 {
        let dof = if u.hostile && u.flag() { u.below(model.dof() + 2) } else { model.dof() };
        objectives.push(Arc::new(JointChange::new(dof, weight(&mut u))));
    }
    if u.below(4) == 3 {
        let posture = configuration(&mut u, model);
        objectives.push(Arc::new(PostureRegularization::new(posture, weight(&mut u))));
    }
    for c in objectives {
        spec = spec.constraint(ConstraintSpec::Custom(c));
    }
    // Refused (a typed error) when a value, a length or a weight does not fit.
    let Ok(problem) = spec.build(model) else { return Ok(None) };
    let opts = options(&mut u, model);
    let start = if u.below(8) == 7 { configuration(&mut u, model) } else { q0.clone() };
    let sol = match solve(&problem, &opts) {
        Ok(sol) => sol,
        Err(e) => {
            assert!(opts.validate().is_err() || model.check_configuration(&start).is_err(), "solve failed: {e}");
            return Err(e);
        }
    };
    // Success is judged against the supports' poses at q0, which anchor the problem.
    assert_solution(model, &targets, &supports, &q0, &base, &opts, &sol);
    if let (true, Some(s)) = (sol.success, problem.stability()) {
        let report = problem.stability_report(&sol.q, &sol.base_pose).expect("a stability problem has mass");
        if s.margin - opts.tolerance > 0.0 {
            assert!(
                report.0 >= s.margin - opts.tolerance - 1e-9,
                "success, yet the margin is {} < {}",
                report.0,
                s.margin
            );
        }
    }
    Ok(Some(sol))
}

/// A tree of up to six joints of every kind, with moderate origins, axes and limits, masses and
/// box collisions (for supports).
fn tree(u: &mut Input<'_>) -> mikp_core::Result<Model> {
    let n = 1 + u.below(6);
    let mut links = vec![Link::new("base", Inertial::point(1.0, Vector3::zeros()))];
    let mut joints: Vec<JointSpec> = Vec::new();
    for i in 1..=n {
        let mut link = Link::new(format!("l{i}"), Inertial::point(u.range(0.0, 2.0), Vector3::new(0.0, 0.0, 0.05)));
        if u.flag() {
            let size = Vector3::new(u.range(0.01, 0.3), u.range(0.01, 0.3), u.range(0.01, 0.3));
            link.collisions.push(Geometry { origin: Pose::identity(), shape: Shape::Box { size } });
        }
        links.push(link);
        let kind = u.pick(&[
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Continuous,
            JointKind::Prismatic,
            JointKind::Fixed,
        ]);
        let lower = u.range(-3.0, 0.0);
        let upper = if u.below(8) == 7 { lower } else { lower + u.range(0.5, 3.5) };
        let axis = Vector3::new(u.range(-1.0, 1.0), u.range(-1.0, 1.0), u.range(-1.0, 1.0));
        let mimic = (u.below(6) == 5 && !joints.is_empty()).then(|| Mimic {
            leader: u.pick(&joints).name,
            multiplier: u.range(-2.0, 2.0),
            offset: u.range(-0.5, 0.5),
        });
        let parent = links[u.below(i)].name.clone();
        joints.push(JointSpec {
            name: format!("j{i}"),
            kind,
            parent,
            child: format!("l{i}"),
            origin: Pose::new(
                Vector3::new(u.range(-0.3, 0.3), u.range(-0.3, 0.3), u.range(-0.3, 0.3)),
                Vector3::new(u.range(-3.2, 3.2), u.range(-3.2, 3.2), u.range(-3.2, 3.2)),
            ),
            axis,
            limits: Limits::position(lower, upper),
            mimic,
        });
    }
    Model::new("tree", links, joints)
}

/// Within the limits mostly, sometimes neutral; when hostile, sometimes hostile values or the
/// wrong length.
fn configuration(u: &mut Input<'_>, model: &Model) -> Vec<f64> {
    let (lower, upper) = (model.lower(), model.upper());
    match u.below(16) {
        0 if u.hostile => (0..model.dof()).map(|_| u.float()).collect(),
        1 if u.hostile => vec![0.0; u.below(model.dof() + 2)],
        2..6 => model.neutral(),
        _ => lower
            .iter()
            .zip(upper)
            .map(|(&lo, &hi)| {
                let (lo, hi) = (lo.max(-3.2), hi.min(3.2));
                u.range(lo, hi)
            })
            .collect(),
    }
}

fn weight(u: &mut Input<'_>) -> f64 {
    match u.below(4) {
        0 if u.hostile => u.float(),
        1 => u.range(0.01, 10.0),
        _ => 1.0,
    }
}

fn target(u: &mut Input<'_>, model: &Model, link: String, base: &Pose) -> Target {
    let offset = if u.below(4) == 0 { u.pose() } else { Pose::identity() };
    let pose = match (model.link_id(&link), u.below(4)) {
        // Reachable: the link's pose at a random configuration.
        (Ok(id), 0 | 1) => {
            let q = configuration(u, model);
            if model.check_configuration(&q).is_ok() { fk(model, &q, base).link_poses[id] * offset } else { u.pose() }
        }
        (_, 2) => u.sane_pose(),
        _ => u.pose(),
    };
    let mask = match u.below(4) {
        1 => Mask::FULL,
        2 => Mask(std::array::from_fn(|_| u.flag())),
        _ => Mask::POSITION,
    };
    Target {
        link,
        offset,
        pose,
        mask,
        weight: weight(u),
        priority: u32::from(u.byte() % 3),
        contact: u.below(4) == 0,
        contacts: None,
    }
}

fn options(u: &mut Input<'_>, model: &Model) -> SolveOptions {
    let method = Method::all().nth(u.below(Method::all().count())).expect("in range");
    let tolerance = match u.below(8) {
        0 if u.hostile => u.float(),
        1 => 1e-3,
        2 => 1e-9,
        _ => 1e-6,
    };
    let timeout = match u.below(8) {
        0 if u.hostile => Some(if u.flag() { Duration::ZERO } else { Duration::MAX }),
        1 => None,
        _ => Some(Duration::from_secs_f64(u.range(0.005, 0.05))),
    };
    let max_step = match u.below(8) {
        0 if u.hostile => u.float(),
        1 => f64::INFINITY,
        2 => u.range(0.01, 2.0),
        _ => 0.5,
    };
    let postures = if u.below(4) == 3 { vec![("p".to_string(), configuration(u, model))] } else { Vec::new() };
    SolveOptions {
        method,
        tolerance,
        max_iterations: (u.below(40) + 20) % 40,
        step_tolerance: if u.hostile && u.below(8) == 0 { u.float() } else { 1e-10 },
        restarts: u.below(3),
        seed: u64::from(u.byte()),
        timeout,
        select: u.pick(&[Select::First, Select::MinChange, Select::MinResidual]),
        top_k: if u.hostile { u.below(5) } else { 1 + u.below(4) },
        line_search: u.flag(),
        max_step,
        postures,
        history: u.flag(),
        minimal_motion: u.flag(),
        iterates: u.flag(),
        interrupt: None,
    }
}
