//! Solves from a start in collision (the built-in NAO's right forearm folded into its torso):
//! the answer is clear of the collision by a fresh measurement, or `success == false`; never a
//! success in collision.

use mikp_core::KinematicsData;
use mikp_core::Model;
use mikp_core::math::Pose;
use mikp_core::problem::{Clearance, ConstraintSpec, Spec, Target};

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
