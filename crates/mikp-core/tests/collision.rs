//! Solves from a start in collision (the built-in NAO's right forearm folded into its torso):
//! the answer is clear of the collision by a fresh measurement, or `success == false`; never a
//! success in collision.

mod common;

use mikp_core::KinematicsData;
use mikp_core::Model;
use mikp_core::math::Pose;
use mikp_core::problem::{Clearance, ConstraintSpec, SolveOptions, Spec, Target};

const MARGIN: f64 = 0.005;

/// The right arm down with its forearm folded inwards, within the joint limits: the hand's
/// capsule is inside the torso box (tests/test_collision_nao.py); the other joints at zero,
/// clipped into their limits.
fn arm_through_torso(nao: &Model) -> Vec<f64> {
    let mut q: Vec<f64> = nao.lower().iter().zip(nao.upper()).map(|(lo, hi)| 0.0f64.clamp(*lo, *hi)).collect();
    let names = nao.joint_names();
    for (joint, v) in [("RShoulderPitch", 2.0), ("RShoulderRoll", 0.2), ("RElbowYaw", 0.7), ("RElbowRoll", 1.4)] {
        q[names.iter().position(|n| *n == joint).unwrap()] = v;
    }
    q
}

/// The smallest signed distance over the model's checked pairs at `q`, from new kinematics.
fn clearance(nao: &Model, q: &[f64]) -> f64 {
    let mut data = KinematicsData::new(nao);
    data.update(nao, q, &Pose::identity()).unwrap();
    nao.collision()
        .self_distances(&data.link_poses, f64::INFINITY)
        .iter()
        .map(|(_, p)| p.distance)
        .fold(f64::INFINITY, f64::min)
}

fn gripper(nao: &Model, q: &[f64]) -> Target {
    let mut data = KinematicsData::new(nao);
    data.update(nao, q, &Pose::identity()).unwrap();
    Target::position("r_gripper", data.link_poses[nao.link_id("r_gripper").unwrap()].translation.vector)
}

#[test]
fn a_start_in_self_collision_climbs_out_or_fails() {
    let nao = mikp_core::models::nao();
    let q0 = arm_through_torso(&nao);
    assert!(clearance(&nao, &q0) < -0.05, "the start is deep in collision");
    let cons = ConstraintSpec::SelfCollision(Clearance::new(MARGIN));
    // A clear target in front of the chest: reached, clear of the torso.
    let forward = gripper(&nao, nao.posture("arms_forward").unwrap());
    let sol = Spec::new(vec![forward]).q0(q0.clone()).constraint(cons.clone()).solve(&nao).unwrap();
    assert!(sol.success, "{:?} residual {}", sol.status, sol.residual);
    assert!(sol.min_distance.unwrap() >= MARGIN - 1e-6);
    assert!(clearance(&nao, &sol.q) >= MARGIN - 1e-6);
    // The hand's own place inside the torso cannot be reached clear of it.
    let inside = gripper(&nao, &q0);
    let sol = Spec::new(vec![inside]).q0(q0).constraint(cons).solve(&nao).unwrap();
    assert!(!sol.success);
    assert!(sol.min_distance.is_some());
}

/// Goals of the right gripper whose answer from the same single start without the constraint
/// passes through the body: with `SelfCollision` a start first descends without its rows and
/// keeps that answer only when a fresh check finds it clear, otherwise goes on with every row.
/// Every success is clear by a fresh measurement, most goals still succeed, and a batch gives
/// the same answers.
#[test]
fn an_answer_found_without_the_collision_rows_counts_only_when_clear() {
    let nao = mikp_core::models::nao();
    let mut rng = common::Rng::new(11);
    let single = SolveOptions::default().with_restarts(0);
    let mut goals = Vec::new();
    while goals.len() < 12 {
        let q = rng.configuration(&nao);
        if clearance(&nao, &q) < 0.02 {
            continue;
        }
        let goal = gripper(&nao, &q);
        let plain = Spec::new(vec![goal.clone()]).options(single.clone()).solve(&nao).unwrap();
        if plain.success && clearance(&nao, &plain.q) < MARGIN {
            goals.push(goal);
        }
    }
    let spec = Spec::new(Vec::new()).constraint(ConstraintSpec::SelfCollision(Clearance::new(MARGIN))).options(single);
    let lists: Vec<Vec<Target>> = goals.iter().map(|g| vec![g.clone()]).collect();
    let batch = spec.solve_batch(&nao, &lists).unwrap();
    for (targets, b) in lists.iter().zip(&batch) {
        let one = Spec { targets: targets.clone(), ..spec.clone() }.solve(&nao).unwrap();
        assert_eq!(one.q, b.q, "a batch answers as the single solves do");
        if b.success {
            assert!(clearance(&nao, &b.q) >= MARGIN - 1e-6, "a success in collision");
        }
    }
    let successes = batch.iter().filter(|s| s.success).count();
    assert!(successes >= goals.len() / 2, "{successes} of {}", goals.len());
}

/// Whether every checked pair at `q` keeps `fraction` of its margin under `SelfCollision(margin)`
/// (a fresh measurement): `margin`, or not touching for a pair never `margin` apart.
fn keeps(nao: &Model, q: &[f64], margin: f64, fraction: f64) -> bool {
    let mut data = KinematicsData::new(nao);
    data.update(nao, q, &Pose::identity()).unwrap();
    let reach = nao.pair_reach();
    nao.collision().self_distances(&data.link_poses, f64::INFINITY).iter().all(|(k, p)| {
        let floor = if reach[*k] < margin { 0.0 } else { fraction * margin };
        p.distance >= floor - 1e-9
    })
}

/// The NAO's thighs, side by side at the hips, are never more than 3 cm apart: with a 3.5 cm
/// margin (which no posture could keep for them) they keep from touching instead, and every
/// other pair keeps 3.5 cm, through `solve`, `solve_batch`, a plan and the tracker.
#[test]
fn a_margin_a_pair_never_reaches_keeps_that_pair_from_touching() {
    use mikp_core::planning::{PlanOptions, Step, plan};
    use mikp_core::tracking::{Tracker, frame_options};
    let nao = mikp_core::models::nao();
    let margin = 0.035;
    let pairs = nao.collision().pairs();
    let thighs = (nao.link_id("LThigh").unwrap(), nao.link_id("RThigh").unwrap());
    let tight: Vec<_> = pairs.iter().zip(nao.pair_reach()).filter(|(_, r)| **r < margin).map(|(p, _)| *p).collect();
    assert_eq!(tight, [(thighs.0.min(thighs.1), thighs.0.max(thighs.1))]);
    // Right-gripper goals drawn in from the zero posture (arms stretched forward).
    let q0 = vec![0.0; nao.dof()];
    let spec = Spec::new(Vec::new()).constraint(ConstraintSpec::SelfCollision(Clearance::new(margin))).q0(q0.clone());
    let hand = gripper(&nao, &q0);
    let mut rng = common::Rng::new(5);
    let lists: Vec<Vec<Target>> = (0..10)
        .map(|_| {
            let offset =
                nalgebra::Vector3::new(rng.range(-0.06, -0.01), rng.range(-0.03, 0.03), rng.range(-0.03, 0.03));
            vec![Target::position("r_gripper", hand.pose.translation.vector + offset)]
        })
        .collect();
    let batch = spec.solve_batch(&nao, &lists).unwrap();
    let mut successes = 0;
    for (targets, b) in lists.iter().zip(&batch) {
        let one = Spec { targets: targets.clone(), ..spec.clone() }.solve(&nao).unwrap();
        assert_eq!(one.q, b.q, "a batch answers as the single solves do");
        if b.success {
            successes += 1;
            assert!(keeps(&nao, &b.q, margin, 1.0), "a success closer than its margins");
        }
    }
    assert!(successes >= 8, "{successes} of {}", lists.len());
    // A plan from a clear answer to the next goal: clear at every dense instant (half the margins
    // between via points, as certified).
    let start = batch.iter().find(|s| s.success).unwrap().q.clone();
    let opts = PlanOptions { constraints: spec.constraints.clone(), ..PlanOptions::default() };
    let step = Step { targets: lists[1].clone(), supports: Vec::new() };
    let p = plan(&nao, &start, &Pose::identity(), &[step], &opts, &mut |_, _| {}).unwrap();
    assert!(p.success);
    let (qs, _) = p.dense(&nao, 400).unwrap();
    assert!(qs.chunks(nao.dof()).all(|q| keeps(&nao, q, margin, 0.5)), "a plan instant closer than half its margins");
    // The tracker from there, its gripper goal drawn 2 cm in over 20 frames (forward, the
    // stretched arm would need more than its speed limits allow per frame).
    let tracking = Spec { q0: Some(start.clone()), options: frame_options(), ..spec.clone() };
    let mut tracker = Tracker::new(std::sync::Arc::new(nao.clone()), &tracking, 0.01).unwrap();
    let from = gripper(&nao, &start).pose.translation.vector;
    for i in 0..20 {
        let goal = from + nalgebra::Vector3::new(-0.001 * i as f64, 0.0, 0.0);
        let sol = tracker.update(&[Target::position("r_gripper", goal)]).unwrap();
        assert!(sol.success, "frame {i}");
        assert!(keeps(&nao, &sol.q, margin, 1.0), "frame {i} closer than its margins");
    }
}
