//! Deep inputs on the default 2 MiB test-thread stack: chains of 5000 links from URDF and from
//! D-H tables must load, do forward kinematics, Jacobians and a solve; deeply nested XML must
//! be refused, not overflow the stack.

mod common;
mod fuzzing;

use fuzzing::check::{assert_solution, exercise};
use mikp_core::math::Pose;
use mikp_core::model::dh::{Convention, DhEffector, DhRow};
use mikp_core::model::{Inertial, Limits, Link};
use mikp_core::problem::{SolveOptions, Spec, Target};
use mikp_core::solve::{Method, solve};
use mikp_core::{Error, KinematicsData, Model};
use nalgebra::{Matrix3xX, Matrix6xX, Point3, Vector3};

const LINKS: usize = 5000;

/// Loads, queries and solves on a model whose last link is `LINKS` joints below the root.
fn check_deep(model: &Model, tip: &str) {
    let tip_id = model.link_id(tip).expect("the tip link");
    assert_eq!(model.depth(tip_id), LINKS);
    exercise(model);
    // Curled a little: the straight neutral chain is singular along its length.
    let q0 = vec![5e-4; model.dof()];
    let mut data = KinematicsData::new(model);
    data.update(model, &q0, &Pose::identity()).expect("FK");
    let mut jac = Matrix6xX::zeros(model.dof());
    data.jacobian_into(model, tip_id, &Point3::origin(), &mut jac);
    assert!(jac.iter().all(|v| v.is_finite()));
    let mut jcom = Matrix3xX::zeros(model.dof());
    data.com_jacobian_into(model, &mut jcom);
    let sub = model.chain(&model.root_link().name, tip).expect("the whole chain");
    assert_eq!(sub.dof(), model.dof());
    // Where the tip is when every joint turns a little: the pseudo-inverse step (a 3 x 5000
    // SVD per iteration) gets there.
    let bent: Vec<f64> = q0.iter().enumerate().map(|(i, q)| q + 0.002 * (i as f64).sin()).collect();
    let mut moved = KinematicsData::new(model);
    moved.update(model, &bent, &Pose::identity()).expect("FK");
    let goal = moved.link_poses[tip_id].translation.vector;
    assert!((goal - data.link_poses[tip_id].translation.vector).norm() > 1e-3, "the goal is elsewhere");
    let targets = [Target::position(tip, goal)];
    let problem = Spec::from_parts(&targets, &[], &q0, &Pose::identity()).build(model).expect("a problem");
    let opts = SolveOptions { method: Method::Basic, max_iterations: 20, ..SolveOptions::default() };
    let sol = solve(&problem, &opts).expect("a solve");
    assert!(sol.success, "{:?} residual {}", sol.status, sol.residual);
    assert_solution(model, &targets, &[], &q0, &Pose::identity(), &opts, &sol);
}

#[test]
fn a_5000_link_urdf_chain_loads_moves_and_solves() {
    let urdf = common::chain_urdf(LINKS);
    let model = Model::from_urdf_str(&urdf).expect("a deep chain");
    check_deep(&model, &format!("l{LINKS}"));
}

#[test]
fn a_5000_row_dh_chain_loads_moves_and_solves() {
    let rows = (1..=LINKS)
        .map(|i| DhRow {
            joint: format!("j{i}"),
            link: format!("l{i}"),
            a: 0.001,
            alpha: if i % 2 == 0 { 0.3 } else { -0.3 },
            d: 0.0005,
            theta_offset: 0.0,
            sign: 1.0,
            limits: Limits::position(-1.0, 1.0),
            inertial: Inertial::point(0.01, Vector3::zeros()),
            mimic: None,
        })
        .collect::<Vec<_>>();
    let robot =
        common::one_chain("deep", Link::new("base", Inertial::massless()), Convention::Modified, rows, None, true);
    let model = Model::from_dh(&robot).expect("a deep table");
    check_deep(&model, &format!("l{LINKS}"));
    // An effector after the rows is one link deeper.
    let mut with_tool = robot.clone();
    with_tool.chains[0].effector =
        Some(DhEffector { link: "tool".into(), pose: Pose::translation(0.0, 0.0, 0.01), contacts: vec![] });
    let model = Model::from_dh(&with_tool).expect("a deep table with a tool");
    assert_eq!(model.depth(model.link_id("tool").expect("the tool")), LINKS + 1);
}

/// A URDF whose one link holds `depth - 2` nested unknown elements (`depth` with the robot
/// and the link).
fn nested(depth: usize) -> String {
    let inner = depth - 2;
    format!("<robot name=\"r\"><link name=\"a\">{}{}</link></robot>", "<x>".repeat(inner), "</x>".repeat(inner))
}

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    assert!(Model::from_urdf_str(&nested(64)).is_ok(), "64 levels are accepted");
    for depth in [65, 100_000] {
        match Model::from_urdf_str(&nested(depth)) {
            Err(Error::Urdf(m)) => assert!(m.contains("nest deeper than 64"), "{m}"),
            other => panic!("{depth} levels: expected a URDF error, got {other:?}"),
        }
    }
}
