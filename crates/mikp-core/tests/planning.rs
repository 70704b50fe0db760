//! Path metrics against hand-computed values on a planar two-link arm (seed 7.1).

mod common;

use mikp_core::Model;
use mikp_core::math::Pose;
use mikp_core::planning::{Interpolation, JointPath, path_metrics};
use nalgebra::Point3;
use std::f64::consts::{FRAC_PI_2, PI};

/// Two unit links rotating about z.
fn planar() -> Model {
    common::planar(&[1.0, 1.0], PI)
}

#[test]
fn quarter_turn_of_the_shoulder() {
    // Joint 1 from 0 to pi/2, joint 2 straight: the tip sweeps a quarter circle of radius 2.
    let arm = planar();
    let tip = arm.link_id("tip").unwrap();
    let path = JointPath::new(Interpolation::Linear, vec![vec![0.0, 0.0], vec![FRAC_PI_2, 0.0]]).unwrap();
    let m = path_metrics(&arm, &path, tip, &Point3::origin(), &Pose::identity(), 2000, 1e-3).unwrap();
    assert!((m.distance - 2.0 * 2f64.sqrt()).abs() < 1e-12, "D = chord {}", m.distance);
    assert!((m.length - PI).abs() < 1e-5, "L = quarter of 2 pi 2: {}", m.length);
    // E: joint 1 turns pi/2 and moves a link of length 1 (to joint 2); joint 2 does not move.
    assert!((m.joint_motion - FRAC_PI_2).abs() < 1e-9, "E = {}", m.joint_motion);
    // The arc bulges 2 - sqrt(2) from the chord.
    assert!((m.max_deviation - (2.0 - 2f64.sqrt())).abs() < 1e-6, "{}", m.max_deviation);
    // Accuracy (Eq. 7.10-7.11 aggregated): at the one via point after the start |J_1| = 2 (tip
    // 2 m from joint 1) and |J_2| = 1, so sigma sqrt(5), plus the deviation from the line.
    assert!((m.accuracy - (1e-3 * 5f64.sqrt() + m.max_deviation)).abs() < 1e-12, "{}", m.accuracy);
    assert!((m.accuracy - (1e-3 * 5f64.sqrt() + 2.0 - 2f64.sqrt())).abs() < 1e-6);
    // Stretched out, the arm is singular along its length: smallest singular value 0.
    assert!(m.min_sigma < 1e-9);
    assert!(m.feasible);
}

#[test]
fn elbow_motion_and_limits() {
    let arm = planar();
    let tip = arm.link_id("tip").unwrap();
    // Joint 2 from pi/2 to -pi/2 with joint 1 fixed: the tip sweeps a half circle of radius 1.
    let path = JointPath::new(Interpolation::Linear, vec![vec![0.0, FRAC_PI_2], vec![0.0, -FRAC_PI_2]]).unwrap();
    let m = path_metrics(&arm, &path, tip, &Point3::origin(), &Pose::identity(), 2000, 0.0).unwrap();
    assert!((m.distance - 2.0).abs() < 1e-12);
    assert!((m.length - PI).abs() < 1e-5);
    assert!((m.joint_motion - PI).abs() < 1e-9, "joint 2 moves a link of length 1 by pi");
    assert!((m.max_deviation - 1.0).abs() < 1e-6);
    // With sigma = 0 nothing propagates: the accuracy is the deviation alone.
    assert_eq!(m.accuracy, m.max_deviation);
    // Through the stretched posture: singular there.
    assert!(m.min_sigma < 1e-3);
    let beyond = JointPath::new(Interpolation::Linear, vec![vec![0.0, 0.0], vec![4.0, 0.0]]).unwrap();
    assert!(!path_metrics(&arm, &beyond, tip, &Point3::origin(), &Pose::identity(), 10, 0.0).unwrap().feasible);
    assert!(path_metrics(&arm, &beyond, tip, &Point3::origin(), &Pose::identity(), 0, 0.0).is_err());
}

#[test]
fn a_jacobian_that_overflows_has_no_smallest_singular_value() {
    // Found by the `sizes` fuzz target: a point ~1e308 m off the tip makes the Jacobian infinite,
    // and nalgebra's SVD panicked on the NaN singular values.
    let arm = planar();
    let tip = arm.link_id("tip").unwrap();
    let path = JointPath::new(Interpolation::Linear, vec![vec![0.0, 0.5], vec![0.5, 0.5]]).unwrap();
    for point in [Point3::new(f64::MAX, f64::MAX, 0.0), Point3::new(-f64::MAX, f64::MAX, 1.0)] {
        let m = path_metrics(&arm, &path, tip, &point, &Pose::identity(), 4, 1e-3).unwrap();
        assert!(m.min_sigma.is_nan(), "{point:?}: {m:?}");
    }
    let m = path_metrics(&arm, &path, tip, &Point3::origin(), &Pose::identity(), 4, 1e-3).unwrap();
    assert!(m.min_sigma.is_finite() && m.min_sigma > 0.0);
}

#[test]
fn any_number_of_via_points_is_a_bound() {
    // `max_via_points + 1` overflowed for usize::MAX (a panic with overflow checks, no via point
    // at all without).
    use mikp_core::planning::{PlanOptions, Step, plan};
    use mikp_core::problem::Target;
    let arm = planar();
    let step = Step { targets: vec![Target::position("tip", nalgebra::Vector3::new(1.2, 0.8, 0.0))], supports: vec![] };
    for max_via_points in [usize::MAX, usize::MAX - 1, 64] {
        let opts = PlanOptions { max_via_points, ..PlanOptions::default() };
        let p = plan(&arm, &[0.3, 0.3], &Pose::identity(), std::slice::from_ref(&step), &opts, &mut |_, _| {}).unwrap();
        assert!(p.success, "max_via_points {max_via_points}");
    }
}

#[test]
fn origins_whose_norms_overflow_do_not_hang_the_planner() {
    // Found by the `sizes` fuzz target: each origin is finite but its norm is not, and the
    // planner's speed bounds took an infinite distance for an unvisited link, walking the edge
    // back and forth forever.
    use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link};
    use mikp_core::planning::certify::SpeedBounds;
    use nalgebra::Vector3;
    let body = |name: &str| Link::new(name, Inertial::point(1.0, Vector3::zeros()));
    let joint = |name: &str, parent: &str, child: &str, x: f64| JointSpec {
        name: name.into(),
        kind: JointKind::Revolute,
        parent: parent.into(),
        child: child.into(),
        origin: Pose::new(Vector3::new(x, x, 0.0), Vector3::zeros()),
        axis: Vector3::z(),
        limits: Limits::position(-1.0, 1.0),
        mimic: None,
    };
    let links = vec![body("base"), body("mid"), body("tip")];
    let joints = vec![joint("j1", "base", "mid", 0.1), joint("j2", "mid", "tip", f64::MAX)];
    let model = Model::new("far", links, joints).expect("finite origins load");
    let bounds = SpeedBounds::new(&model);
    // The tip is infinitely far from the first axis and the base from the second: no finite
    // bound, which certifies no motion.
    assert_eq!(bounds.com_speed(&[1.0, 1.0]), f64::INFINITY);
}

#[test]
fn a_motion_too_slow_for_f64_is_an_error_not_an_infinite_plan() {
    // Found by the `sizes` fuzz target: a velocity limit of 1e-310 m/s made a segment last
    // forever, and a "successful" plan's dense samples were NaN.
    use mikp_core::Error;
    use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link};
    use mikp_core::planning::{PlanOptions, Step, Timing, plan};
    use mikp_core::problem::Target;
    use nalgebra::Vector3;
    let arm = |velocity| {
        let links =
            vec![Link::new("base", Inertial::massless()), Link::new("tip", Inertial::point(1.0, Vector3::zeros()))];
        let joint = JointSpec {
            name: "j".into(),
            kind: JointKind::Prismatic,
            parent: "base".into(),
            child: "tip".into(),
            origin: Pose::identity(),
            axis: Vector3::x(),
            limits: Limits { velocity, ..Limits::position(-3.0, 3.0) },
            mimic: None,
        };
        Model::new("arm", links, vec![joint]).unwrap()
    };
    let step = Step { targets: vec![Target::position("tip", Vector3::new(0.5, 0.0, 0.0))], supports: vec![] };
    let run = |model: &Model, opts: &PlanOptions| {
        plan(model, &[0.0], &Pose::identity(), std::slice::from_ref(&step), opts, &mut |_, _| {})
    };
    match run(&arm(1e-310), &PlanOptions::default()) {
        Err(e @ Error::BadArgument { .. }) => assert!(e.to_string().contains("cannot be timed"), "{e}"),
        other => panic!("expected an error, got {other:?}"),
    }
    // The longest time f64 holds is a plan; its dense samples (k/(m-1) of it) are finite.
    let min_jerk =
        PlanOptions { timing: Timing::MinJerkSegments, min_segment_time: f64::MAX, ..PlanOptions::default() };
    let slow = run(&arm(1.0), &min_jerk).unwrap();
    assert!(slow.success && slow.duration() == f64::MAX);
    let (qs, _) = slow.dense(&arm(1.0), 5).unwrap();
    assert!(qs.iter().all(|v| v.is_finite()) && (qs[4] - 0.5).abs() < 1e-6, "{qs:?}");
    let fine = run(&arm(1.0), &PlanOptions::default()).unwrap();
    assert!(fine.success && fine.duration().is_finite());
    let (qs, _) = fine.dense(&arm(1.0), 5).unwrap();
    assert!(qs.iter().all(|v| v.is_finite()));
}

mod nao_plans {
    use mikp_core::math::Pose;
    use mikp_core::planning::{Interpolation, PlanOptions, Step, plan};
    use mikp_core::problem::{ConstraintSpec, Stability, Support, Target};
    use mikp_core::{KinematicsData, models, stability};
    use nalgebra::Vector3;

    fn stand() -> Vec<f64> {
        models::nao().postures().iter().find(|(n, _)| n == "stand").unwrap().1.clone()
    }

    fn feet() -> Vec<Support> {
        vec![Support::new("l_sole"), Support::new("r_sole")]
    }

    fn torso_step(nao: &mikp_core::Model, q0: &[f64], dx: f64, dz: f64) -> Step {
        let mut data = KinematicsData::new(nao);
        data.update(nao, q0, &Pose::identity()).unwrap();
        let torso = data.link_poses[nao.link_id("torso").unwrap()].translation.vector;
        Step { targets: vec![Target::position("torso", torso + Vector3::new(dx, 0.0, dz))], supports: feet() }
    }

    /// Every interpolation: a successful plan is stable, and every dense sample is within the
    /// joint limits and keeps the margin (the start's polygon: the feet stay put); the
    /// interpolations stay within the limits whether or not the plan succeeds.
    #[test]
    fn success_means_stable_and_within_limits_at_every_dense_sample() {
        let nao = models::nao();
        let q0 = stand();
        for kind in [Interpolation::Linear, Interpolation::CubicSpline, Interpolation::Bezier2, Interpolation::Bezier3]
        {
            let opts = PlanOptions {
                interpolation: kind,
                constraints: vec![ConstraintSpec::Stability(Stability::new(0.01))],
                ..PlanOptions::default()
            };
            let step = torso_step(&nao, &q0, -0.09, -0.05);
            let p = plan(&nao, &q0, &Pose::identity(), &[step], &opts, &mut |_, _| {}).unwrap();
            let (qs, bases) = p.dense(&nao, 4000).unwrap();
            for q in qs.chunks(nao.dof()) {
                assert!(
                    q.iter().zip(nao.lower().iter().zip(nao.upper())).all(|(v, (lo, hi))| v >= lo && v <= hi),
                    "{kind:?}"
                );
            }
            assert!(p.metrics.feasible, "{kind:?}");
            if !p.success {
                continue;
            }
            assert!(p.stable, "{kind:?}: success without stability");
            let polygon =
                stability::support_polygon(&nao, &qs[..nao.dof()], &bases[0], &feet(), -Vector3::z()).unwrap();
            for (q, base) in qs.chunks(nao.dof()).zip(&bases) {
                let mut data = KinematicsData::new(&nao);
                data.update(&nao, q, base).unwrap();
                let m = polygon.signed_distance(&polygon.project(&data.com(&nao).unwrap()));
                assert!(m >= 0.01 - 1e-9, "{kind:?}: margin {m} at a dense sample");
            }
        }
    }

    #[test]
    fn stand_to_sit_is_stable_at_every_sampled_instant() {
        let nao = models::nao();
        let q0 = stand();
        let opts = PlanOptions {
            constraints: vec![ConstraintSpec::Stability(Stability::new(0.01))],
            max_deviation: 0.01,
            ..PlanOptions::default()
        };
        let p =
            plan(&nao, &q0, &Pose::identity(), &[torso_step(&nao, &q0, -0.09, -0.05)], &opts, &mut |_, _| {}).unwrap();
        assert!(p.success && p.stable, "{:?}", p.metrics);
        let (qs, bases) = p.dense(&nao, 400).unwrap();
        for (q, base) in qs.chunks(nao.dof()).zip(&bases) {
            let r = stability::analyse(&nao, q, base, &feet(), -Vector3::z()).unwrap();
            assert!(r.margin >= 0.01 - 1e-9, "margin {} at a dense sample", r.margin);
            for (v, (lo, hi)) in q.iter().zip(nao.lower().iter().zip(nao.upper())) {
                assert!(v >= lo && v <= hi);
            }
        }
        assert!(p.metrics.max_deviation <= 0.01 + 1e-12);
        assert!(p.metrics.min_zmp_margin.is_some());
        assert!(p.times.windows(2).all(|w| w[1] > w[0]));
    }

    /// The stand-to-sit's nearest via points lean the GCoM onto the margin and the ZMP slows
    /// its motion 1.4x; the planner keeps the CoM-aware via points instead, whose motion the ZMP
    /// barely slows, with the ZMP margin kept at every checked instant.
    #[test]
    fn the_zmp_keeps_its_room_on_the_com_aware_path() {
        let nao = models::nao();
        let q0 = stand();
        let opts = PlanOptions {
            constraints: vec![ConstraintSpec::Stability(Stability::new(0.01))],
            ..PlanOptions::default()
        };
        let step = [torso_step(&nao, &q0, -0.09, -0.05)];
        let with_zmp = plan(&nao, &q0, &Pose::identity(), &step, &opts, &mut |_, _| {}).unwrap();
        let free =
            plan(&nao, &q0, &Pose::identity(), &step, &PlanOptions { zmp: false, ..opts }, &mut |_, _| {}).unwrap();
        assert!(with_zmp.success && free.success);
        assert!(with_zmp.duration() <= 1.2 * free.duration(), "{} s vs {} s", with_zmp.duration(), free.duration());
        assert!(with_zmp.metrics.min_zmp_margin.unwrap() >= 0.01 - 1e-9);
    }

    #[test]
    fn a_safe_transition_needs_no_via_point_and_a_far_reach_does() {
        let nao = models::nao();
        let q0 = stand();
        let opts = PlanOptions {
            constraints: vec![ConstraintSpec::Stability(Stability::new(0.01))],
            max_deviation: 0.05,
            ..PlanOptions::default()
        };
        let safe =
            plan(&nao, &q0, &Pose::identity(), &[torso_step(&nao, &q0, -0.01, -0.02)], &opts, &mut |_, _| {}).unwrap();
        assert!(safe.success);
        assert_eq!(safe.waypoints.len(), 2, "start and goal only");
        // The right hand 20 cm forward and 10 cm down (the reach demo).
        let mut data = KinematicsData::new(&nao);
        data.update(&nao, &q0, &Pose::identity()).unwrap();
        let hand = data.link_poses[nao.link_id("r_gripper").unwrap()].translation.vector;
        let reach = Step {
            targets: vec![Target::position("r_gripper", hand + Vector3::new(0.2, 0.0, -0.1))],
            supports: feet(),
        };
        let far = plan(&nao, &q0, &Pose::identity(), &[reach], &opts, &mut |_, _| {}).unwrap();
        assert!(far.success && far.stable);
        assert!(far.waypoints.len() > 2, "a far reach on the line needs via points");
    }

    #[test]
    fn unreachable_steps_end_the_plan_without_an_error() {
        let nao = models::nao();
        let q0 = stand();
        let steps = [torso_step(&nao, &q0, -0.01, -0.02), torso_step(&nao, &q0, 0.0, 1.0)];
        let mut calls = 0;
        let p = plan(&nao, &q0, &Pose::identity(), &steps, &PlanOptions::default(), &mut |_, _| calls += 1).unwrap();
        assert!(!p.success);
        assert_eq!(p.steps_reached, 1);
        assert_eq!(calls, 1);
        assert!(p.waypoints.len() >= 2);
    }

    #[test]
    fn spline_and_bezier_plans_run_through_the_same_steps() {
        let nao = models::nao();
        let q0 = stand();
        for kind in [Interpolation::CubicSpline, Interpolation::Bezier2, Interpolation::Bezier3] {
            let opts = PlanOptions {
                interpolation: kind,
                constraints: vec![ConstraintSpec::Stability(Stability::new(0.01))],
                max_deviation: 0.01,
                ..PlanOptions::default()
            };
            let p = plan(&nao, &q0, &Pose::identity(), &[torso_step(&nao, &q0, -0.09, -0.05)], &opts, &mut |_, _| {})
                .unwrap();
            assert!(
                p.success,
                "{kind:?}: reached {} stable {} feasible {} margin {:?}",
                p.steps_reached, p.stable, p.metrics.feasible, p.metrics.min_margin
            );
            let (q_end, _) = p.sample(&nao, p.duration());
            let last = p.waypoints.last().unwrap();
            assert!(q_end.iter().zip(last).all(|(a, b)| (a - b).abs() < 1e-9), "{kind:?}: {q_end:?} vs {last:?}");
        }
    }
}

/// Sizes from the caller are checked before allocating: an error, never an abort.
mod caller_sizes {
    use mikp_core::Error;
    use mikp_core::math::Pose;
    use mikp_core::planning::{Interpolation, JointPath, PlanOptions, path_metrics, plan};
    use nalgebra::Point3;

    #[test]
    fn dense_and_samples_beyond_memory_are_allocation_errors() {
        let nao = mikp_core::models::nao();
        let q0 = nao.neutral();
        let p = plan(&nao, &q0, &Pose::identity(), &[], &PlanOptions::default(), &mut |_, _| {}).unwrap();
        match p.dense(&nao, 1usize << 60) {
            Err(Error::Allocation { what, bytes }) => {
                assert!(what.starts_with('m'), "{what}");
                assert_eq!(bytes, (1u128 << 60) * nao.dof() as u128 * 8);
            }
            other => panic!("expected an allocation error, got {:?}", other.map(|d| d.1.len())),
        }
        assert!(matches!(p.dense(&nao, 1), Err(Error::BadArgument { .. })));
        let (qs, bases) = p.dense(&nao, 2).unwrap();
        assert_eq!((qs.len(), bases.len()), (2 * nao.dof(), 2));
        let path = JointPath::new(Interpolation::Linear, vec![q0.clone(), q0]).unwrap();
        let hand = nao.link_id("r_gripper").unwrap();
        let m = path_metrics(&nao, &path, hand, &Point3::origin(), &Pose::identity(), usize::MAX, 1e-3);
        assert!(matches!(m, Err(Error::Allocation { .. })), "{m:?}");
    }
}

/// A robot without movable joints plans and measures (nothing moves; a reachable step succeeds).
#[test]
fn plans_and_metrics_on_a_robot_without_joints() {
    use mikp_core::planning::{PlanOptions, Step, plan};
    use mikp_core::problem::{Support, Target};
    let model = Model::from_urdf_str(r#"<robot name="z"><link name="a"/></robot>"#).unwrap();
    let here = Target::position("a", nalgebra::Vector3::zeros());
    let steps = [
        Step { targets: vec![here.clone()], supports: vec![Support::new("a")] },
        Step { targets: vec![], supports: vec![] },
    ];
    for kind in [Interpolation::Linear, Interpolation::CubicSpline, Interpolation::Bezier2, Interpolation::Bezier3] {
        let opts = PlanOptions { interpolation: kind, ..PlanOptions::default() };
        for steps in [&steps[..], &steps[..1], &[]] {
            let p = plan(&model, &[], &Pose::identity(), steps, &opts, &mut |_, _| {}).unwrap();
            assert!(p.success && p.steps_reached == steps.len(), "{kind:?}");
            assert_eq!(p.metrics.min_sigma, 0.0);
        }
        let path = JointPath::new(kind, vec![vec![], vec![]]).unwrap();
        let m = path_metrics(&model, &path, 0, &Point3::origin(), &Pose::identity(), 10, 1e-3).unwrap();
        assert!(m.feasible && m.length == 0.0 && m.min_sigma == 0.0);
    }
}

/// A plan keeps the joint limits at every instant, so it cannot start outside them.
#[test]
fn a_plan_cannot_start_outside_the_limits() {
    use mikp_core::Error;
    use mikp_core::math::Pose;
    use mikp_core::planning::{PlanOptions, plan};
    let nao = mikp_core::models::nao();
    let mut q0 = nao.neutral();
    q0[0] = nao.upper()[0] + 0.1;
    match plan(&nao, &q0, &Pose::identity(), &[], &PlanOptions::default(), &mut |_, _| {}) {
        Err(Error::JointLimit { what, value, upper, .. }) => assert!(what == "q0" && value > upper),
        other => panic!("expected a joint limit error, got {other:?}"),
    }
}

#[test]
fn metrics_on_a_support_follow_the_root_that_moves() {
    // The NAO bends its left knee on the left sole: with the root fixed the torso does not
    // move; standing on the sole, it travels, and D is the torso's world displacement.
    let nao = mikp_core::models::nao();
    let q0 = nao.posture("stand").expect("the stand posture").to_vec();
    let mut q1 = q0.clone();
    for (joint, delta) in [("LKneePitch", 0.3), ("LAnklePitch", -0.15), ("LHipPitch", -0.15)] {
        let j = nao.joint_names().iter().position(|n| *n == joint).expect("a NAO joint");
        q1[j] += delta;
    }
    let torso = nao.link_id("torso").unwrap();
    let path = JointPath::new(Interpolation::Linear, vec![q0.clone(), q1.clone()]).unwrap();
    let fixed = path_metrics(&nao, &path, torso, &Point3::origin(), &Pose::identity(), 200, 1e-3).unwrap();
    assert_eq!((fixed.distance, fixed.length), (0.0, 0.0));
    let sole = mikp_core::problem::Support::new("l_sole");
    let moving = mikp_core::planning::path_metrics_supported(
        &nao,
        &path,
        torso,
        &Point3::origin(),
        &Pose::identity(),
        &sole,
        200,
        1e-3,
    )
    .unwrap();
    // The implied base at q1 keeps the sole where it was at q0.
    let mut data = mikp_core::KinematicsData::new(&nao);
    let s = nao.link_id("l_sole").unwrap();
    data.update(&nao, &q0, &Pose::identity()).unwrap();
    let world_sole = data.link_poses[s];
    data.update(&nao, &q1, &Pose::identity()).unwrap();
    let base = world_sole * data.link_poses[s].inverse();
    let moved = (base * data.link_poses[torso]).translation.vector.norm();
    assert!(moved > 0.01, "{moved}");
    assert!((moving.distance - moved).abs() < 1e-12, "{} vs {moved}", moving.distance);
    assert!(moving.length >= moving.distance - 1e-12);
}

#[test]
fn second_order_bounds_hold_on_bezier_pieces_with_the_base_on_a_foot() {
    // The NAO with its root placed by the left sole (as a plan's supports place it): along
    // cubic Bezier joint paths around random configurations, the right sole's and the CoM's
    // accelerations (second differences of fresh FK) stay within `point_accel` / `com_accel`
    // of the paths' `speed_bound` / `accel_bound`, and their speeds within the first-order bounds.
    use mikp_core::models::nao;
    use mikp_core::planning::certify::SpeedBounds;
    use mikp_core::solve::Anchor;
    let model = nao();
    let bounds = SpeedBounds::new(&model);
    let (left, right) = (model.link_id("l_sole").unwrap(), model.link_id("r_sole").unwrap());
    let anchor = Anchor { link: left, offset: Pose::identity(), world: Pose::identity() };
    let point = Point3::new(0.01, -0.02, 0.0);
    let mut rng = common::Rng::new(7);
    let mut data = mikp_core::KinematicsData::new(&model);
    let mut worst = [0.0f64; 4];
    for _ in 0..20 {
        let q0 = rng.configuration(&model);
        let controls: Vec<Vec<f64>> = (0..4).map(|_| q0.iter().map(|v| v + rng.range(-0.3, 0.3)).collect()).collect();
        let path = JointPath::new(Interpolation::Bezier3, controls).unwrap();
        let (dq, ddq) = (path.speed_bound(), path.accel_bound().expect("a single cubic has one"));
        let (v_foot, a_foot) = (bounds.point_speed(right, &point, &dq), bounds.point_accel(right, &point, &dq, &ddq));
        let (v_com, a_com) = (bounds.com_speed(&dq), bounds.com_accel(&dq, &ddq));
        let mut at = |s: f64| {
            let q = path.sample(s);
            let base = anchor.base_at(&model, &q, &mut data);
            data.update(&model, &q, &base).unwrap();
            (data.link_poses[right] * point, data.com(&model).unwrap())
        };
        let h = 1e-3;
        for k in 1..200 {
            let s = k as f64 / 200.0;
            let ((f0, c0), (f1, c1), (f2, c2)) = (at(s - h), at(s), at(s + h));
            let ratios = [
                ((f2 - f0) / (2.0 * h)).norm() / v_foot,
                ((f2.coords - 2.0 * f1.coords + f0.coords) / (h * h)).norm() / a_foot,
                ((c2 - c0) / (2.0 * h)).norm() / v_com,
                ((c2.coords - 2.0 * c1.coords + c0.coords) / (h * h)).norm() / a_com,
            ];
            for (w, r) in worst.iter_mut().zip(ratios) {
                *w = w.max(r);
            }
        }
    }
    // Bounds, not estimates: the measured rates are below them (and not absurdly far).
    assert!(worst.iter().all(|&w| w <= 1.0 + 1e-3), "measured / bound: {worst:?}");
    assert!(worst[1] > 1e-3 && worst[3] > 1e-3, "the bounds should not be vacuous: {worst:?}");
}
