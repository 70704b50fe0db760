//! Large inputs keep the time and memory promises: a solve on a model of tens of thousands of
//! joints needs memory linear in the joints, and stops within a few tens of milliseconds of its
//! timeout or interrupt; a support of a hundred thousand contact points builds its polygon in
//! O(n log n). The bounds are loose (a hang or a 40x overrun is the bug, not the speed).

mod common;

use mikp_core::math::Pose;
use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link};
use mikp_core::problem::{ConstraintSpec, Interrupt, Method, Objective, SolveOptions, Spec, Support, Target};
use mikp_core::solve::{Solution, Status, solve};
use mikp_core::{Error, Model};
use nalgebra::{Point3, Vector3};
use std::time::{Duration, Instant};

/// The peak resident memory of this process so far \[bytes\] (Linux), if known.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

/// A position target for `tip` a little away from where it is at `q0`.
fn nearby_target(model: &Model, q0: &[f64], tip: &str) -> Target {
    let mut data = mikp_core::KinematicsData::new(model);
    data.update(model, q0, &Pose::identity()).expect("FK");
    let p = data.link_poses[model.link_id(tip).expect("the tip")].translation.vector;
    Target::position(tip, p + Vector3::new(1e-3, -1e-3, 0.0))
}

/// Solves for `tip` near where it is (`None`) or at `goal`, from a slightly curled `q0`.
fn timed_solve(model: &Model, tip: &str, goal: Option<Vector3<f64>>, opts: &SolveOptions) -> (Solution, Duration) {
    let q0 = vec![5e-4; model.dof()];
    let targets = [goal.map_or_else(|| nearby_target(model, &q0, tip), |g| Target::position(tip, g))];
    let problem = Spec::from_parts(&targets, &[], &q0, &Pose::identity()).build(model).expect("a problem");
    let t0 = Instant::now();
    let sol = solve(&problem, opts).expect("a solve");
    (sol, t0.elapsed())
}

/// `joints` revolute links of 10 g hanging from a root (built directly: parsing a URDF of this
/// size takes longer than the solves).
fn star(joints: usize) -> Model {
    let mut links = vec![Link::new("l0", Inertial::massless())];
    let mut specs = Vec::with_capacity(joints);
    for i in 1..=joints {
        links.push(Link::new(format!("l{i}"), Inertial::point(0.01, Vector3::zeros())));
        specs.push(JointSpec {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            parent: "l0".into(),
            child: format!("l{i}"),
            origin: Pose::translation(1e-3 * (i % 100) as f64, 1e-3 * (i / 100 % 100) as f64, 1e-3),
            axis: if i % 2 == 0 { Vector3::z() } else { Vector3::y() },
            limits: Limits::position(-1.0, 1.0),
            mimic: None,
        });
    }
    Model::new("star", links, specs).expect("a star")
}

#[test]
fn a_200000_joint_star_solves_in_memory_linear_in_the_joints() {
    let model = star(200_000);
    for method in [Method::Auto, Method::Damped, Method::Hierarchical, Method::Basic, Method::TopK] {
        let opts = SolveOptions {
            method,
            max_iterations: 3,
            timeout: Some(Duration::from_secs(5)),
            ..SolveOptions::default()
        };
        let (sol, took) = timed_solve(&model, "l7", None, &opts);
        eprintln!("{method:?}: {:?} in {took:?}, peak RSS {:?}", sol.status, peak_rss());
        assert!(sol.q.iter().all(|v| v.is_finite()));
        assert!(took < Duration::from_secs(10), "{method:?} took {took:?}");
    }
    // Out of reach, with restarts without end: only the budget stops it, a few passes over the
    // model later (one pass, forward kinematics and Jacobian, is some milliseconds here).
    for method in [Method::Auto, Method::Basic] {
        let far = Some(Vector3::new(30.0, 0.0, 0.0));
        let opts = SolveOptions {
            method,
            restarts: usize::MAX,
            timeout: Some(Duration::from_millis(20)),
            ..SolveOptions::default()
        };
        let (sol, took) = timed_solve(&model, "l7", far, &opts);
        eprintln!("{method:?}, timeout 0.02: {:?} after {} starts in {took:?}", sol.status, sol.starts_run);
        assert!(!sol.success && took < Duration::from_millis(500), "{method:?}: timeout 0.02 s took {took:?}");
    }
    // A posture term has one row per joint: its Jacobians (3 x 200,000 x 200,000 values) cannot
    // be made, and building the problem says so instead of aborting.
    let posture = ConstraintSpec::Posture { q: model.neutral(), objective: Objective::default() };
    match Spec::new(vec![]).constraint(posture).build(&model) {
        Err(Error::Allocation { bytes, .. }) => assert!(bytes > 900_000_000_000, "{bytes} bytes"),
        other => panic!("expected an allocation error, got {:?}", other.map(|p| p.rows())),
    }
    // A dof x dof matrix would be 320 GB; the model, the Jacobians and the buffers are far less.
    if let Some(peak) = peak_rss() {
        assert!(peak < 1 << 30, "peak RSS {} MiB", peak >> 20);
    }
}

#[test]
fn a_10000_joint_chain_keeps_its_timeout_and_its_interrupt() {
    let model = Model::from_urdf_str(&common::chain_urdf(10_000)).expect("a chain");
    let opts = SolveOptions { max_iterations: 3, timeout: Some(Duration::from_secs(1)), ..SolveOptions::default() };
    let (sol, took) = timed_solve(&model, "l10000", None, &opts);
    eprintln!("3 iterations: {:?} after {} in {took:?}", sol.status, sol.iterations);
    assert!(took < Duration::from_secs(2), "max_iter=3, timeout=1: {took:?}");
    // Out of reach (the chain is 10 m long), with restarts without end: only the budget stops it.
    let far = Some(Vector3::new(30.0, 0.0, 0.0));
    let opts =
        SolveOptions { max_iterations: 200, restarts: usize::MAX, timeout: Some(Duration::from_millis(200)), ..opts };
    let (sol, took) = timed_solve(&model, "l10000", far, &opts);
    eprintln!("timeout 0.2: {:?} after {} starts in {took:?}", sol.status, sol.starts_run);
    assert!(!sol.success && took < Duration::from_secs(1), "timeout=0.2: {took:?}");
    let stop = Interrupt::new(|| false);
    let trigger = stop.clone();
    let opts = SolveOptions { timeout: None, interrupt: Some(stop), ..opts };
    let at = Instant::now();
    let waker = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        trigger.trigger();
    });
    let (sol, _) = timed_solve(&model, "l10000", far, &opts);
    let took = at.elapsed();
    waker.join().expect("the trigger thread");
    eprintln!("interrupt at 0.2: {:?} after {} starts in {took:?}", sol.status, sol.starts_run);
    assert_eq!(sol.status, Status::Interrupted);
    assert!(took < Duration::from_secs(1), "interrupt at 0.2 s: {took:?}");
}

#[test]
fn a_support_of_120000_contacts_builds_its_polygon_quickly() {
    let nao = mikp_core::models::nao();
    let q0 = nao.postures().iter().find(|(n, _)| n == "stand").expect("the stand posture").1.clone();
    // A 400 x 300 grid over the sole, every point distinct.
    let contacts: Vec<Point3<f64>> = (0..120_000)
        .map(|k| Point3::new(-0.05 + 0.15 * (k % 400) as f64 / 399.0, -0.04 + 0.08 * (k / 400) as f64 / 299.0, 0.0))
        .collect();
    let supports = [Support { contacts: Some(contacts), ..Support::new("l_sole") }];
    let t0 = Instant::now();
    let problem = Spec::from_parts(&[], &supports, &q0, &Pose::identity())
        .stability(0.0, -Vector3::z())
        .build(&nao)
        .expect("a problem");
    let opts = SolveOptions { timeout: Some(Duration::from_millis(10)), ..SolveOptions::default() };
    let sol = solve(&problem, &opts).expect("a solve");
    let took = t0.elapsed();
    eprintln!("120,000 contacts: polygon and solve in {took:?}");
    assert!(took < Duration::from_secs(2), "{took:?}");
    let polygon = problem.support_polygon(-Vector3::z()).expect("the polygon");
    assert_eq!(polygon.vertices.len(), 4, "the grid's corners: {:?}", polygon.vertices);
    assert!((polygon.area() - 0.15 * 0.08).abs() < 1e-9);
    assert!(sol.margin.is_some());
}
