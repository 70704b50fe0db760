//! Criterion benchmarks of whole solves: the NAO's seed 8.1 (raise the right hand, both feet
//! planted) and 8.2 (stand to sit with `margin >= 1 cm`), a Panda full-pose target, and the
//! stable far reaches of `bench/stability_vs_placo.py` on Talos and the Unitree G1 (one target
//! each, both feet planted, the GCoM 1 cm inside the polygon).
//!
//! The URDFs come from `example-robot-data` (see `benches/common`); without them only the NAO
//! is measured.

use criterion::{Criterion, criterion_group, criterion_main};
use mikp_core::math::Pose;
use mikp_core::problem::{SolveOptions, Spec, Support, Target};
use mikp_core::solve::solve;
use mikp_core::{KinematicsData, Model, models};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;

mod common;
use common::robots_dir;

const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// A named problem: the model, its targets and supports, the start, and the stability margin.
struct Case {
    name: &'static str,
    model: Model,
    targets: Vec<Target>,
    supports: Vec<Support>,
    q0: Vec<f64>,
    margin: Option<f64>,
}

fn hand_at(model: &Model, q: &[f64], link: &str, shift: Vector3<f64>) -> Vector3<f64> {
    let mut data = KinematicsData::new(model);
    data.update(model, q, &Pose::identity()).unwrap();
    data.link_poses[model.link_id(link).unwrap()].translation.vector + shift
}

fn cases() -> Vec<Case> {
    let nao = models::nao();
    let neutral = nao.neutral();
    let stand = nao.postures().iter().find(|(n, _)| n == "stand").unwrap().1.clone();
    let feet = || vec![Support::new("l_sole"), Support::new("r_sole")];
    let raise = hand_at(&nao, &neutral, "r_gripper", Vector3::new(-0.05, 0.0, 0.08));
    let sit = hand_at(&nao, &stand, "torso", Vector3::new(-0.09, 0.0, -0.05));
    let mut list = vec![
        Case {
            name: "nao-raise-hand",
            model: nao.clone(),
            targets: vec![Target::position("r_gripper", raise)],
            supports: feet(),
            q0: neutral,
            margin: None,
        },
        Case {
            name: "nao-stand-to-sit-stable",
            model: nao,
            targets: vec![Target::position("torso", sit)],
            supports: feet(),
            q0: stand,
            margin: Some(0.01),
        },
    ];
    let Some(dir) = robots_dir() else {
        eprintln!("example-robot-data not found (set EXAMPLE_ROBOT_DATA_ROBOTS): benchmarking the NAO only");
        return list;
    };
    let panda = Model::from_urdf_file(dir.join("panda_description/urdf/panda.urdf")).unwrap();
    let arm = panda.chain("panda_link0", "panda_link8").unwrap();
    let q = vec![0.3, -0.4, 0.2, -1.8, 0.1, 1.6, 0.5];
    let mut data = KinematicsData::new(&arm);
    data.update(&arm, &q, &Pose::identity()).unwrap();
    let goal = data.link_poses[arm.link_id("panda_link8").unwrap()];
    list.push(Case {
        name: "panda-pose",
        targets: vec![Target::pose("panda_link8", goal)],
        supports: Vec::new(),
        q0: vec![0.0, -0.3, 0.0, -1.5, 0.0, 1.2, 0.0],
        model: arm,
        margin: None,
    });
    let sole: Vec<Point3<f64>> = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .map(|(x, y)| Point3::new(0.1 * x, 0.05 * y, 0.0))
        .collect();
    let talos = Model::from_urdf_file(dir.join("talos_data/robots/talos_full_v2.urdf")).unwrap();
    let g1 = Model::from_urdf_file(dir.join("g1_description/urdf/g1_29dof_rev_1_0.urdf")).unwrap();
    for (name, model, hand, feet, contacts) in [
        ("talos-stable-reach", talos, "gripper_left_base_link", ["left_sole_link", "right_sole_link"], Some(sole)),
        ("g1-stable-reach", g1, "left_rubber_hand", ["left_ankle_roll_link", "right_ankle_roll_link"], None),
    ] {
        let q0 = model.neutral();
        let goal = hand_at(&model, &q0, hand, Vector3::new(0.35, 0.1, -0.1));
        let supports = feet.iter().map(|f| Support { contacts: contacts.clone(), ..Support::new(*f) }).collect();
        list.push(Case { name, targets: vec![Target::position(hand, goal)], supports, q0, model, margin: Some(0.01) });
    }
    list
}

fn solves(c: &mut Criterion) {
    let opts = SolveOptions { history: false, ..SolveOptions::default() };
    for case in cases() {
        let mut spec = Spec::from_parts(&case.targets, &case.supports, &case.q0, &Pose::identity());
        if let Some(m) = case.margin {
            spec = spec.stability(m, GRAVITY);
        }
        let problem = spec.build(&case.model).unwrap();
        let sol = solve(&problem, &opts).unwrap();
        assert!(sol.success, "{}: the benchmark problem must be solvable ({:?})", case.name, sol.status);
        eprintln!("{}: {} iterations", case.name, sol.iterations);
        c.bench_function(&format!("solve/{}", case.name), |b| b.iter(|| solve(black_box(&problem), &opts)));
    }
}

criterion_group!(benches, solves);
criterion_main!(benches);
