//! Sizes and magnitudes from the caller: counts that are zero, tiny, or near 2^64 (plan
//! samples, path-metric samples, batch rows, via points, the buffers they size), and values
//! that are huge (1e300, 1e155, 1e16), tiny (1e-300, subnormal), zero or negative zero, in
//! targets, base poses, contacts, gravity, margins, weights, tolerances and in the masses,
//! inertias, origins and limits of a small generated robot (URDF text or `Model::new`). Every
//! call must give a typed error or an answer that holds: configurations within the limits, a
//! claimed success confirmed by fresh forward kinematics, counts that fit the request.
//!
//! A count is either small (at most [`SMALL`]) or absurd (at least 2^60, so its buffer cannot
//! be addressed and must be refused before anything is reserved): sizes in between would
//! really be allocated, and a fuzzing build treats gigabytes as a crash.

use super::check::assert_solution;
use super::input::Input;
use mikp_core::buffer;
use mikp_core::kinematics::{com_batch, jacobian_batch, link_pose_batch};
use mikp_core::math::Pose;
use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link};
use mikp_core::planning::{self, Interpolation, JointPath, PlanOptions, Step};
use mikp_core::problem::{ConstraintSpec, Mask, Objective, SolveOptions, Spec, Stability, Support, Target};
use mikp_core::solve::Method;
use mikp_core::{Error, Model, stability};
use nalgebra::{Matrix3, Point3, Vector3};
use std::fmt::Write;
use std::time::Duration;

/// The largest small count.
pub const SMALL: usize = 64;

/// The smallest absurd count.
pub const ABSURD: usize = 1 << 60;

/// The magnitudes the target draws, with their signs.
const MAGNITUDES: [f64; 16] = [
    0.0,
    -0.0,
    1e300,
    -1e300,
    1e155,
    -1e155,
    1e16,
    -1e16,
    1e-300,
    -1e-300,
    5e-324,
    -5e-324,
    1e-310,
    f64::MAX,
    1.0,
    -1.0,
];

/// What a run reached: the model loaded, and some solve or plan claimed success.
pub fn run(data: &[u8]) -> mikp_core::Result<bool> {
    let mut u = Input::new(data);
    u.hostile = false;
    let model = if u.flag() { Model::from_urdf_str(&urdf(&mut u))? } else { built(&mut u)? };
    buffers(&mut u);
    batches(&mut u, &model);
    let mut succeeded = solves(&mut u, &model);
    succeeded |= plans(&mut u, &model);
    metrics(&mut u, &model);
    polygons(&mut u, &model);
    Ok(succeeded)
}

/// A magnitude from [`MAGNITUDES`] a third of the time, else an ordinary value in `[-1, 1]`.
fn value(u: &mut Input<'_>) -> f64 {
    match u.below(48) {
        i @ 0..16 => MAGNITUDES[i],
        _ => u.range(-1.0, 1.0),
    }
}

/// A value from `scale` (ordinary values) that is a magnitude one time in `1 / odds`.
fn scaled(u: &mut Input<'_>, odds: usize, lo: f64, hi: f64) -> f64 {
    if u.below(odds) == 0 { u.pick(&MAGNITUDES) } else { u.range(lo, hi) }
}

fn vector(u: &mut Input<'_>) -> Vector3<f64> {
    Vector3::new(value(u), value(u), value(u))
}

/// Mostly a modest pose, sometimes one with magnitudes.
fn pose(u: &mut Input<'_>) -> Pose {
    match u.below(4) {
        0 => Pose::identity(),
        1 => Pose::new(vector(u), vector(u)),
        _ => Pose::new(
            Vector3::new(u.range(-0.5, 0.5), u.range(-0.5, 0.5), u.range(-0.5, 0.5)),
            Vector3::new(u.range(-3.2, 3.2), u.range(-3.2, 3.2), u.range(-3.2, 3.2)),
        ),
    }
}

/// A small count (`0..=SMALL`, often 0, 1 or 2) or an absurd one (`>= ABSURD`, up to
/// `usize::MAX`).
fn count(u: &mut Input<'_>) -> usize {
    match u.below(16) {
        0 => 0,
        1 => 1,
        2 => 2,
        3 => ABSURD,
        4 => usize::MAX,
        5 => usize::MAX - 1,
        6 => 1 << 62,
        7 => 1 << 63,
        8 => usize::MAX / 2 + 1 + u.below(1 << 16),
        _ => u.below(SMALL + 1),
    }
}

/// URDF text of a chain of 1-6 links with magnitudes in its numbers.
fn urdf(u: &mut Input<'_>) -> String {
    let n = 1 + u.below(6);
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"sizes\">\n");
    for i in 0..n {
        let _ = write!(s, "<link name=\"l{i}\">");
        if u.below(4) != 0 {
            let m = scaled(u, 4, 0.0, 3.0).abs();
            let (c, d) = (vector(u), [scaled(u, 4, 0.0, 0.1), scaled(u, 4, 0.0, 0.1), scaled(u, 4, 0.0, 0.1)]);
            let _ = write!(
                s,
                "<inertial><origin xyz=\"{:?} {:?} {:?}\"/><mass value=\"{m:?}\"/>\
                 <inertia ixx=\"{:?}\" ixy=\"0\" ixz=\"0\" iyy=\"{:?}\" iyz=\"0\" izz=\"{:?}\"/></inertial>",
                c.x,
                c.y,
                c.z,
                d[0].abs(),
                d[1].abs(),
                d[2].abs()
            );
        }
        if u.below(4) == 0 {
            let b = [scaled(u, 4, 0.01, 0.3), scaled(u, 4, 0.01, 0.3), scaled(u, 4, 0.01, 0.3)];
            let _ = write!(
                s,
                "<collision><geometry><box size=\"{:?} {:?} {:?}\"/></geometry></collision>",
                b[0], b[1], b[2]
            );
        }
        s += "</link>\n";
    }
    for i in 1..n {
        let kind = u.pick(&["revolute", "revolute", "prismatic", "continuous", "fixed"]);
        let (o, r) = (
            [scaled(u, 4, -0.3, 0.3), scaled(u, 4, -0.3, 0.3), scaled(u, 4, -0.3, 0.3)],
            [scaled(u, 6, -3.2, 3.2), scaled(u, 6, -3.2, 3.2), scaled(u, 6, -3.2, 3.2)],
        );
        let a = [scaled(u, 4, -1.0, 1.0), scaled(u, 4, -1.0, 1.0), scaled(u, 4, -1.0, 1.0)];
        let lower = scaled(u, 4, -3.0, 0.0);
        let upper = if u.below(4) == 0 { u.pick(&MAGNITUDES) } else { lower + u.range(0.0, 3.0) };
        let (effort, velocity) = (scaled(u, 4, 0.1, 10.0), scaled(u, 4, 0.1, 10.0));
        let _ = writeln!(
            s,
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{:?} {:?} {:?}\" rpy=\"{:?} {:?} {:?}\"/><axis xyz=\"{:?} {:?} {:?}\"/>\
             <limit lower=\"{lower:?}\" upper=\"{upper:?}\" effort=\"{effort:?}\" velocity=\"{velocity:?}\"/></joint>",
            u.below(i),
            o[0],
            o[1],
            o[2],
            r[0],
            r[1],
            r[2],
            a[0],
            a[1],
            a[2]
        );
    }
    s += "</robot>\n";
    s
}

/// The same kind of robot through `Model::new`.
fn built(u: &mut Input<'_>) -> mikp_core::Result<Model> {
    let n = 1 + u.below(6);
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for i in 0..n {
        let mass = scaled(u, 4, 0.0, 3.0).abs();
        let d = Vector3::new(scaled(u, 4, 0.0, 0.1), scaled(u, 4, 0.0, 0.1), scaled(u, 4, 0.0, 0.1)).abs();
        let inertial = Inertial { mass, com: vector(u), inertia: Matrix3::from_diagonal(&d) };
        links.push(Link::new(format!("l{i}"), inertial));
        if i == 0 {
            continue;
        }
        let kind = u.pick(&[JointKind::Revolute, JointKind::Revolute, JointKind::Prismatic, JointKind::Continuous]);
        let lower = scaled(u, 4, -3.0, 0.0);
        let upper = if u.below(4) == 0 { u.pick(&MAGNITUDES) } else { lower + u.range(0.0, 3.0) };
        let origin = Pose::new(
            Vector3::new(scaled(u, 4, -0.3, 0.3), scaled(u, 4, -0.3, 0.3), scaled(u, 4, -0.3, 0.3)),
            Vector3::new(scaled(u, 6, -3.2, 3.2), scaled(u, 6, -3.2, 3.2), scaled(u, 6, -3.2, 3.2)),
        );
        let axis = Vector3::new(scaled(u, 4, -1.0, 1.0), scaled(u, 4, -1.0, 1.0), scaled(u, 4, -1.0, 1.0));
        let limits = Limits { lower, upper, velocity: scaled(u, 4, 0.1, 10.0), effort: scaled(u, 4, 0.1, 10.0) };
        joints.push(JointSpec {
            name: format!("j{i}"),
            kind,
            parent: format!("l{}", u.below(i)),
            child: format!("l{i}"),
            origin,
            axis,
            limits,
            mimic: None,
        });
    }
    Model::new("sizes", links, joints)
}

/// Buffers sized by the caller: refused (naming the argument and the bytes) when absurd,
/// reserved when small.
fn buffers(u: &mut Input<'_>) {
    let n = count(u);
    match buffer::with_capacity::<f64>("n", n as u128) {
        Ok(v) => assert!(n <= SMALL && v.capacity() >= n, "{n} values reserved"),
        Err(Error::Allocation { what, bytes }) => {
            assert!(n >= ABSURD && what == "n" && bytes == n as u128 * 8, "{n}: refused {what}, {bytes} bytes");
        }
        Err(e) => panic!("with_capacity({n}): {e}"),
    }
    // The product of two counts, as a batch of rows x columns asks for it (u128: no overflow).
    let (rows, width) = (count(u), count(u));
    match buffer::filled("rows", rows as u128 * width as u128, 0.0f64) {
        Ok(v) => assert_eq!(v.len(), rows * width),
        Err(Error::Allocation { bytes, .. }) => {
            assert!(rows.max(width) >= ABSURD && bytes >= rows as u128 * width as u128, "{rows} x {width}")
        }
        Err(e) => panic!("filled({rows} x {width}): {e}"),
    }
}

/// A configuration within the limits (clamped to +-3 where they are wide), or one value a
/// magnitude.
fn configuration(u: &mut Input<'_>, model: &Model) -> Vec<f64> {
    let mut q: Vec<f64> = model
        .lower()
        .iter()
        .zip(model.upper())
        .map(|(&lo, &hi)| {
            let (lo, hi) = (lo.max(-3.0).min(hi), hi.min(3.0).max(lo));
            let (lo, hi) = if lo <= hi && hi - lo < f64::INFINITY { (lo, hi) } else { (0.0, 0.0) };
            (lo + u.range(0.0, 1.0) * (hi - lo)).clamp(lo, hi)
        })
        .collect();
    if !q.is_empty() && u.below(8) == 0 {
        let i = u.below(q.len());
        q[i] = u.pick(&MAGNITUDES);
    }
    q
}

/// Batch kinematics on `rows` configurations with a length that may not be a multiple of the
/// dof (what a zero-stride or mis-shaped view would pass).
fn batches(u: &mut Input<'_>, model: &Model) {
    let dof = model.dof();
    let rows = u.below(5);
    let mut qs: Vec<f64> = (0..rows).flat_map(|_| configuration(u, model)).collect();
    match u.below(6) {
        0 => qs.push(0.0),
        1 => {
            qs.pop();
        }
        _ => {}
    }
    let base = pose(u);
    let link = u.below(model.links().len());
    let valid = dof > 0 && qs.len() % dof == 0;
    let rows = qs.len().checked_div(dof).unwrap_or(0);
    let in_limits = valid && qs.chunks(dof).all(|q| model.check_configuration(q).is_ok());
    let check = |what: &str, out: mikp_core::Result<Vec<f64>>, width: usize| match out {
        Ok(v) => {
            assert!(in_limits, "{what}: accepted {} values for {dof} dof", qs.len());
            assert_eq!(v.len(), rows * width, "{what}");
        }
        Err(Error::DimensionMismatch { .. }) => assert!(!valid, "{what}: refused {} values for {dof} dof", qs.len()),
        Err(e) => assert!(!in_limits, "{what}: {e}"),
    };
    check("com_batch", com_batch(model, &qs, &base), 3);
    let offset = pose(u);
    check("link_pose_batch", link_pose_batch(model, &qs, &base, link, &offset), 16);
    let point = Point3::from(vector(u));
    check("jacobian_batch", jacobian_batch(model, &qs, &base, link, &point), 6 * dof);
}

fn target(u: &mut Input<'_>, model: &Model) -> Target {
    let link = model.links()[model.links().len() - 1 - u.below(model.links().len())].name.clone();
    let pose = Pose::new(vector(u), Vector3::new(u.range(-3.2, 3.2), 0.0, 0.0));
    let offset = if u.flag() { Pose::identity() } else { Pose::new(vector(u), Vector3::zeros()) };
    let mask = if u.flag() { Mask::POSITION } else { Mask::FULL };
    let weight = if u.below(4) == 0 { u.pick(&MAGNITUDES) } else { 1.0 };
    Target { link, offset, pose, mask, weight, priority: u32::from(u.byte() % 2), contact: false, contacts: None }
}

fn support(u: &mut Input<'_>, model: &Model) -> Support {
    let link = model.links()[u.below(model.links().len())].name.clone();
    let offset = if u.flag() { Pose::identity() } else { pose(u) };
    let contacts = u.flag().then(|| (0..u.below(4)).map(|_| Point3::from(vector(u))).collect());
    Support { link, offset, contacts, normals: None, mu: None }
}

fn options(u: &mut Input<'_>) -> SolveOptions {
    let tolerance = match u.below(6) {
        0 => u.pick(&MAGNITUDES),
        1 => 1e-3,
        _ => 1e-6,
    };
    SolveOptions {
        method: Method::all().nth(u.below(Method::all().count())).expect("in range"),
        tolerance,
        max_iterations: u.below(21),
        restarts: u.below(3),
        seed: u64::from(u.byte()),
        timeout: Some(Duration::from_millis(10)),
        max_step: if u.below(6) == 0 { u.pick(&MAGNITUDES) } else { 0.5 },
        step_tolerance: if u.below(6) == 0 { u.pick(&MAGNITUDES) } else { 1e-10 },
        top_k: 1 + u.below(2),
        ..SolveOptions::default()
    }
}

fn constraints(u: &mut Input<'_>, model: &Model) -> Vec<ConstraintSpec> {
    let mut out = Vec::new();
    if u.flag() {
        let gravity = if u.flag() { -Vector3::z() } else { vector(u) };
        let margin = if u.flag() { u.range(-0.05, 0.05) } else { u.pick(&MAGNITUDES) };
        out.push(ConstraintSpec::Stability(Stability { margin, gravity, ..Stability::default() }));
    }
    if u.below(4) == 0 {
        out.push(ConstraintSpec::JointChange(Objective { weight: u.pick(&MAGNITUDES), ..Objective::default() }));
    }
    if u.below(4) == 0 {
        let q = configuration(u, model);
        let weight = if u.flag() { 1e-3 } else { u.pick(&MAGNITUDES) };
        out.push(ConstraintSpec::Posture { q, objective: Objective { weight, ..Objective::default() } });
    }
    if u.below(4) == 0 {
        let point = u.flag().then(|| [u.pick(&MAGNITUDES), u.range(-1.0, 1.0)]);
        let weight = if u.flag() { 10.0 } else { u.pick(&MAGNITUDES) };
        out.push(ConstraintSpec::ComCentring { point, objective: Objective { weight, ..Objective::default() } });
    }
    out
}

/// A spec with magnitudes throughout, solved alone and as a batch; true when a solve succeeded.
fn solves(u: &mut Input<'_>, model: &Model) -> bool {
    let q0 = configuration(u, model);
    let base = pose(u);
    let targets: Vec<Target> = (0..u.below(3)).map(|_| target(u, model)).collect();
    let supports: Vec<Support> = (0..u.below(3)).map(|_| support(u, model)).collect();
    let mut spec = Spec::from_parts(&targets, &supports, &q0, &base).options(options(u));
    for c in constraints(u, model) {
        spec = spec.constraint(c);
    }
    let built = spec.build(model).map(|_| ());
    let mut succeeded = false;
    match (spec.solve(model), &built) {
        (Ok(sol), Ok(())) => {
            assert_solution(model, &targets, &supports, &q0, &base, &spec.options, &sol);
            succeeded |= sol.success;
        }
        (Err(_), Err(_)) => {}
        (Ok(_), Err(e)) => panic!("the spec does not build ({e}) yet solves"),
        (Err(e), Ok(())) => panic!("the spec builds yet its solve fails: {e}"),
    }
    let lists: Vec<Vec<Target>> =
        (0..u.below(4)).map(|_| (0..u.below(3)).map(|_| target(u, model)).collect()).collect();
    if let Ok(sols) = spec.solve_batch(model, &lists) {
        assert!(built.is_ok(), "the spec does not build yet its batch solves");
        assert_eq!(sols.len(), lists.len());
        for (sol, targets) in sols.iter().zip(&lists) {
            assert_solution(model, targets, &supports, &q0, &base, &spec.options, sol);
            succeeded |= sol.success;
        }
    }
    succeeded
}

/// A plan of one or two steps with magnitudes in its options, then sampled densely with a
/// small or absurd count; true when it succeeded.
fn plans(u: &mut Input<'_>, model: &Model) -> bool {
    let q0 = configuration(u, model);
    let base = pose(u);
    let steps: Vec<Step> = (0..1 + u.below(2))
        .map(|_| Step {
            targets: (0..1 + u.below(2)).map(|_| target(u, model)).collect(),
            supports: (0..u.below(2)).map(|_| support(u, model)).collect(),
        })
        .collect();
    let mut solve = options(u);
    solve.restarts = solve.restarts.min(1);
    let opts = PlanOptions {
        interpolation: u.pick(&[
            Interpolation::Linear,
            Interpolation::CubicSpline,
            Interpolation::Bezier2,
            Interpolation::Bezier3,
            Interpolation::Smooth,
        ]),
        max_deviation: scaled(u, 3, 0.001, 0.1),
        joint_precision: scaled(u, 3, 0.0, 0.01),
        constraints: constraints(u, model),
        solve,
        // Absurd (in effect unbounded) or at most 8: each via point costs solves.
        max_via_points: match count(u) {
            c if c >= ABSURD => c,
            c => c % 9,
        },
        min_segment_time: scaled(u, 3, 0.01, 0.1),
        support_tolerance: scaled(u, 3, 1e-5, 1e-3),
        ..PlanOptions::default()
    };
    let Ok(plan) = planning::plan(model, &q0, &base, &steps, &opts, &mut |_, _| {}) else { return false };
    let dof = model.dof();
    let m = count(u);
    match plan.dense(model, m) {
        Ok((qs, bases)) => {
            assert!((2..=SMALL).contains(&m), "dense accepted m = {m}");
            assert_eq!((qs.len(), bases.len()), (m * dof, m));
            if plan.success {
                for q in qs.chunks(dof.max(1)) {
                    model.check_configuration(q).expect("a dense sample of a successful plan is within the limits");
                }
            }
        }
        Err(Error::BadArgument { .. }) => assert!(m < 2, "dense refused m = {m}"),
        Err(Error::Allocation { .. }) => assert!(m >= ABSURD, "dense could not allocate m = {m}"),
        Err(e) => panic!("dense({m}): {e}"),
    }
    plan.success
}

/// Path metrics along a path through a few configurations, with a small or absurd sample count.
fn metrics(u: &mut Input<'_>, model: &Model) {
    let points: Vec<Vec<f64>> = (0..u.below(4)).map(|_| configuration(u, model)).collect();
    let kind =
        u.pick(&[Interpolation::Linear, Interpolation::CubicSpline, Interpolation::Bezier2, Interpolation::Bezier3]);
    let Ok(path) = JointPath::new(kind, points) else { return };
    let link = u.below(model.links().len());
    let (point, base) = (Point3::from(vector(u)), pose(u));
    let samples = count(u);
    let sigma = scaled(u, 3, 0.0, 0.01);
    match planning::path_metrics(model, &path, link, &point, &base, samples, sigma) {
        Ok(_) => assert!((1..=SMALL).contains(&samples), "path_metrics accepted {samples} samples"),
        Err(Error::Allocation { .. }) => assert!(samples >= ABSURD, "{samples} samples could not be allocated"),
        Err(_) => {}
    }
}

/// Support polygons and stability analyses with magnitudes in contacts and gravity.
fn polygons(u: &mut Input<'_>, model: &Model) {
    let q = configuration(u, model);
    let base = pose(u);
    let supports: Vec<Support> = (0..u.below(3)).map(|_| support(u, model)).collect();
    let gravity = if u.flag() { -Vector3::z() } else { vector(u) };
    if let Ok(p) = stability::support_polygon(model, &q, &base, &supports, gravity) {
        assert!(!p.vertices.is_empty(), "an empty polygon");
    }
    let _ = stability::analyse(model, &q, &base, &supports, gravity);
}
