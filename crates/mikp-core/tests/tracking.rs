//! The tracker and the velocity step on the NAO: every frame within the speed limits, the feet
//! at their first world poses, stable, and the hand on its target whenever it is reachable.

use mikp_core::KinematicsData;
use mikp_core::math::Pose;
use mikp_core::problem::{ConstraintSpec, Spec, Stability, Support, Target};
use mikp_core::tracking::{Tracker, frame_options, velocity_limits, velocity_step};
use nalgebra::Vector3;
use std::sync::Arc;

fn feet_spec() -> Spec {
    Spec::default()
        .options(frame_options())
        .supports(vec![Support::new("l_sole"), Support::new("r_sole")])
        .constraint(ConstraintSpec::Stability(Stability::new(0.01)))
}

fn link_pose(model: &mikp_core::Model, q: &[f64], base: &Pose, link: &str) -> Pose {
    let mut data = KinematicsData::new(model);
    data.update(model, q, base).unwrap();
    data.link_poses[model.link_id(link).unwrap()]
}

#[test]
fn tracker_keeps_speed_feet_and_stability_and_follows_out_of_reach() {
    let nao = Arc::new(mikp_core::models::nao());
    let dt = 0.01;
    let mut tracker = Tracker::new(nao.clone(), &feet_spec(), dt).unwrap();
    let q0 = nao.neutral();
    let feet0: Vec<Pose> = ["l_sole", "r_sole"].iter().map(|l| link_pose(&nao, &q0, &Pose::identity(), l)).collect();
    let hand0 = link_pose(&nao, &q0, &Pose::identity(), "r_gripper").translation.vector;
    let speed = velocity_limits(&nao);
    let mut prev = q0.clone();
    let (mut reached, mut missed) = (0, 0);
    for i in 0..400 {
        // Out to 1 m ahead (beyond the arm's reach) and back, at 0.1 m/s.
        let s = (i as f64 * dt * 0.1).min(0.4 - (i as f64 * dt * 0.1 - 0.4).max(0.0) * 2.0).max(0.0);
        let goal = hand0 + Vector3::new(s * 2.5, 0.0, 0.0);
        let sol = tracker.update(&[Target::position("r_gripper", goal)]).unwrap();
        for (j, ((a, b), v)) in sol.q.iter().zip(&prev).zip(&speed).enumerate() {
            assert!((a - b).abs() <= v * dt * (1.0 + 1e-12) + 1e-15, "frame {i} joint {j}: {a} from {b}");
        }
        for (foot, pose0) in ["l_sole", "r_sole"].iter().zip(&feet0) {
            let p = link_pose(&nao, &sol.q, &sol.base_pose, foot);
            assert!((p.translation.vector - pose0.translation.vector).norm() < 1e-6, "frame {i}: {foot} moved");
            assert!((p.rotation * pose0.rotation.inverse()).angle() < 1e-6, "frame {i}: {foot} turned");
        }
        assert!(sol.margin.unwrap() >= 0.01 - 1e-6, "frame {i}: margin {:?}", sol.margin);
        let hand = link_pose(&nao, &sol.q, &sol.base_pose, "r_gripper").translation.vector;
        if sol.success {
            assert!((hand - goal).norm() < 1e-4);
            reached += 1;
        } else {
            assert!(sol.residual > 0.0);
            missed += 1;
        }
        prev = sol.q.clone();
    }
    assert!(reached > 50 && missed > 50, "reached {reached}, missed {missed}");
    assert_eq!(tracker.q(), &prev[..]);
}

#[test]
fn reset_restarts_and_bad_input_is_an_error() {
    let nao = Arc::new(mikp_core::models::nao());
    assert!(Tracker::new(nao.clone(), &feet_spec(), 0.0).is_err());
    assert!(Tracker::new(nao.clone(), &feet_spec(), f64::NAN).is_err());
    let mut tracker = Tracker::new(nao.clone(), &feet_spec(), 0.01).unwrap();
    let before = tracker.q().to_vec();
    assert!(tracker.update(&[Target::position("no_such_link", Vector3::zeros())]).is_err());
    assert_eq!(tracker.q(), &before[..]);
    assert!(tracker.reset(vec![0.0; 3], Pose::identity()).is_err());
    let q = nao.neutral();
    tracker.reset(q.clone(), Pose::translation(1.0, 0.0, 0.0)).unwrap();
    let hand = link_pose(&nao, &q, &Pose::translation(1.0, 0.0, 0.0), "r_gripper").translation.vector;
    let sol = tracker.update(&[Target::position("r_gripper", hand)]).unwrap();
    assert!(sol.success);
    assert!((sol.base_pose.translation.vector - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-6);
}

#[test]
fn velocity_step_integrates_to_its_solution_within_limits() {
    let nao = mikp_core::models::nao();
    let q0 = nao.neutral();
    let hand = link_pose(&nao, &q0, &Pose::identity(), "r_gripper").translation.vector;
    let spec = Spec::new(vec![Target::position("r_gripper", hand + Vector3::new(0.05, 0.0, 0.05))])
        .supports(vec![Support::new("l_sole"), Support::new("r_sole")])
        .q0(q0.clone());
    let dt = 0.01;
    let step = velocity_step(&nao, &spec, dt).unwrap();
    for ((qd, v), (a, b)) in step.qd.iter().zip(velocity_limits(&nao)).zip(step.solution.q.iter().zip(&q0)) {
        assert!(qd.abs() <= v * (1.0 + 1e-9));
        assert!((b + qd * dt - a).abs() < 1e-12);
    }
    assert!(step.qd.iter().any(|v| v.abs() > 1e-3));
    // The base twist integrates to the solution's base pose (to first order over dt).
    let b1 = step.solution.base_pose.translation.vector;
    let b0 = spec.build(&nao).unwrap().base_pose_at(&q0).translation.vector;
    let v = Vector3::new(step.base_twist[0], step.base_twist[1], step.base_twist[2]);
    assert!((b0 + v * dt - b1).norm() < 1e-12);
    assert!(velocity_step(&nao, &spec, -1.0).is_err());
}
