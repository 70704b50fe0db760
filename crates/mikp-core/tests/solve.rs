//! The solver family on the seed's NAO cases and on a 7-DoF arm; soundness by fresh FK.

mod common;

use common::{Rng, fk};
use mikp_core::math::Pose;
use mikp_core::problem::{SolveOptions, Spec, Support, Target};
use mikp_core::solve::{Method, Status, VariableRule, solve};
use mikp_core::{Model, models};
use nalgebra::Vector3;

fn all_methods() -> Vec<Method> {
    Method::all().collect()
}

/// Independent check: FK from scratch, every target and support within tolerance.
fn assert_sound(
    model: &Model,
    sol: &mikp_core::solve::Solution,
    targets: &[Target],
    supports: &[(usize, Pose)],
    tol: f64,
) {
    let data = fk(model, &sol.q, &sol.base_pose);
    for t in targets {
        let pose = data.link_poses[model.link_id(&t.link).unwrap()] * t.offset;
        let dp = (pose.translation.vector - t.pose.translation.vector).norm();
        assert!(dp <= tol * 1.0001, "target {} off by {dp}", t.link);
        if t.mask == mikp_core::problem::Mask::FULL {
            let dr = (t.pose.rotation * pose.rotation.inverse()).angle();
            assert!(dr <= tol * 1.0001, "target {} rotated by {dr}", t.link);
        }
    }
    for (link, world) in supports {
        let d = (data.link_poses[*link].to_homogeneous() - world.to_homogeneous()).abs().max();
        assert!(d < 1e-6, "support moved by {d}");
    }
    for (i, (&v, (&lo, &hi))) in sol.q.iter().zip(model.lower().iter().zip(model.upper())).enumerate() {
        assert!(v >= lo && v <= hi, "joint {i} = {v} outside [{lo}, {hi}]");
    }
}

#[test]
fn every_method_raises_the_nao_right_hand_with_both_feet_planted() {
    let nao = models::nao();
    let q0 = nao.neutral();
    let start = fk(&nao, &q0, &Pose::identity());
    let soles: Vec<(usize, Pose)> =
        ["l_sole", "r_sole"].iter().map(|s| nao.link_id(s).unwrap()).map(|l| (l, start.link_poses[l])).collect();
    let hand = start.link_poses[nao.link_id("r_gripper").unwrap()].translation.vector;
    let targets = [Target::position("r_gripper", hand + Vector3::new(-0.05, 0.0, 0.08))];
    let supports = [Support::new("l_sole"), Support::new("r_sole")];
    let problem = Spec::from_parts(&targets, &supports, &q0, &Pose::identity()).build(&nao).unwrap();
    for method in all_methods() {
        let opts = SolveOptions { method, max_iterations: budget(method), ..SolveOptions::default() };
        let sol = solve(&problem, &opts).unwrap();
        eprintln!(
            "{method}: success {} status {:?} iterations {} residual {:.2e} time {:?}",
            sol.success, sol.status, sol.iterations, sol.residual, sol.time
        );
        if literal(method) {
            // The seed's residual-blind rules may stall here; they must say so.
            assert!(sol.success || matches!(sol.status, Status::Stalled | Status::MaxIterations));
            continue;
        }
        assert!(sol.success, "{method}: {:?} residual {}", sol.status, sol.residual);
        assert_sound(&nao, &sol, &targets, &soles, 1e-6);
    }
}

/// Iterations each method needs at most on a full 6-D pose: the one-joint-at-a-time methods
/// converge linearly, so they get a larger budget.
fn budget(method: Method) -> usize {
    match method {
        Method::SingleVariable(_) | Method::TopK | Method::TopKSeed => 50000,
        _ => 200,
    }
}

/// The seed's literal variants (Algorithms 4, 5, 6, 9 and 10 as written), which may stall.
fn literal(method: Method) -> bool {
    matches!(
        method,
        Method::SingleVariable(VariableRule::Diagonal | VariableRule::ColumnSum)
            | Method::TopKSeed
            | Method::MikpStarSeed
            | Method::IntervalInitSeed
    )
}

#[test]
fn every_method_reaches_random_reachable_arm_poses() {
    let arm = common::panda();
    let tip = arm.link_id("panda_link8").unwrap();
    let mut rng = Rng::new(42);
    let goals: Vec<Pose> =
        (0..12).map(|_| fk(&arm, &rng.configuration(&arm), &Pose::identity()).link_poses[tip]).collect();
    for method in all_methods() {
        let mut ok = 0;
        for goal in &goals {
            let targets = [Target::pose("panda_link8", *goal)];
            let q0 = arm.neutral();
            let problem = Spec::from_parts(&targets, &[], &q0, &Pose::identity()).build(&arm).unwrap();
            let opts = SolveOptions {
                method,
                restarts: 20,
                seed: 1,
                max_iterations: budget(method),
                ..SolveOptions::default()
            };
            let sol = solve(&problem, &opts).unwrap();
            if sol.success {
                assert_sound(&arm, &sol, &targets, &[], 1e-6);
                ok += 1;
            } else {
                eprintln!(
                    "  {method} failed: {:?} after {} iterations, residual {:.2e}, starts {}",
                    sol.status, sol.iterations, sol.residual, sol.starts_run
                );
                assert!(sol.residual > 1e-6, "{method}: a failure must have a residual above tolerance");
            }
        }
        eprintln!("{method}: {ok}/{}", goals.len());
        if !literal(method) {
            assert_eq!(ok, goals.len(), "{method} must reach every reachable pose (with restarts)");
        }
    }
}

#[test]
fn an_interrupt_ends_a_solve_with_no_time_limit_and_a_plan_with_an_error() {
    use mikp_core::planning::{PlanOptions, Step, plan};
    use mikp_core::problem::Interrupt;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let arm = common::panda();
    let far = [Target::position("panda_link8", Vector3::new(5.0, 0.0, 0.0))];
    let q0 = arm.neutral();
    let problem = Spec::from_parts(&far, &[], &q0, &Pose::identity()).build(&arm).unwrap();
    // The hook says stop on its third call; without it the solve would never end.
    let calls = Arc::new(AtomicUsize::new(0));
    let counter = calls.clone();
    let stop = Interrupt::new(move || counter.fetch_add(1, Ordering::Relaxed) >= 2);
    let opts = SolveOptions { restarts: usize::MAX, interrupt: Some(stop), ..SolveOptions::default() };
    let sol = solve(&problem, &opts).unwrap();
    assert!(!sol.success);
    assert_eq!(sol.status, Status::Interrupted);
    assert_eq!(calls.load(Ordering::Relaxed), 3, "asked once per period until it said stop");
    assert!(sol.starts_run > 1 && sol.q.iter().zip(arm.lower()).all(|(q, lo)| q >= lo));
    // The same (sticky) interrupt ends a plan at its first solve, with an error.
    let steps = [Step { targets: far.to_vec(), supports: Vec::new() }];
    let plan_opts = PlanOptions { solve: opts, ..PlanOptions::default() };
    let err = plan(&arm, &q0, &Pose::identity(), &steps, &plan_opts, &mut |_, _| {}).unwrap_err();
    assert!(matches!(err, mikp_core::Error::Interrupted), "{err}");
}

/// Regression (found by the property tests): on a robot without movable joints the strict
/// hierarchy panicked in nalgebra's eigen-decomposition of an empty matrix. Every method answers,
/// and succeeds exactly when the rigid tool already is at its goal.
#[test]
fn every_method_answers_on_a_robot_without_movable_joints() {
    use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link};
    let links =
        vec![Link::new("base", Inertial::point(1.0, Vector3::zeros())), Link::new("tool", Inertial::massless())];
    let mount = JointSpec {
        name: "mount".into(),
        kind: JointKind::Fixed,
        parent: "base".into(),
        child: "tool".into(),
        origin: Pose::translation(0.0, 0.0, 0.1),
        axis: Vector3::z(),
        limits: Limits::default(),
        mimic: None,
    };
    let model = Model::new("rigid", links, vec![mount]).unwrap();
    for method in all_methods() {
        for z in [0.1, 0.12] {
            let targets = [Target::position("tool", Vector3::new(0.0, 0.0, z))];
            let problem = Spec::from_parts(&targets, &[], &[], &Pose::identity()).build(&model).unwrap();
            let sol = solve(&problem, &SolveOptions { method, ..SolveOptions::default() }).unwrap();
            assert!(sol.q.is_empty());
            assert_eq!(sol.success, z == 0.1, "{method}, goal z = {z}: {sol:?}");
            assert!((sol.residual - (z - 0.1)).abs() < 1e-12, "{method}: residual {}", sol.residual);
        }
    }
}

/// `Spec::solve_batch_from`: problem `i` starts at `starts[i]` while `q0` places the supports,
/// so each answer equals the spec solved with that start as `q0` when there are no supports,
/// and the NAO's soles stay where they are at `q0` whatever the start; a start count or
/// length that does not fit is an error.
#[test]
fn a_batch_from_starts_solves_each_problem_from_its_own_start() {
    let nao = models::nao();
    let q0 = nao.neutral();
    let mut rng = Rng::new(21);
    let start = fk(&nao, &q0, &Pose::identity());
    let hand = start.link_poses[nao.link_id("r_gripper").unwrap()].translation.vector;
    let lists: Vec<Vec<Target>> = (0..12)
        .map(|_| {
            vec![Target::position(
                "r_gripper",
                hand + Vector3::new(rng.range(-0.04, 0.04), rng.range(-0.04, 0.04), rng.range(0.0, 0.06)),
            )]
        })
        .collect();
    let starts: Vec<Vec<f64>> = (0..lists.len()).map(|_| rng.configuration(&nao)).collect();
    let free = Spec { options: SolveOptions { restarts: 1, ..SolveOptions::default() }, ..Spec::default() };
    let batch = free.solve_batch_from(&nao, &lists, &starts).unwrap();
    for ((targets, s), b) in lists.iter().zip(&starts).zip(&batch) {
        let alone = Spec { targets: targets.clone(), q0: Some(s.clone()), ..free.clone() }.solve(&nao).unwrap();
        assert_eq!((b.q.clone(), b.iterations, b.success), (alone.q, alone.iterations, alone.success));
    }

    let feet =
        Spec { supports: vec![Support::new("l_sole"), Support::new("r_sole")], q0: Some(q0.clone()), ..free.clone() };
    let legs: Vec<usize> =
        (0..nao.dof()).filter(|&i| ["Hip", "Knee", "Ankle"].iter().any(|j| nao.joint_names()[i].contains(j))).collect();
    let bent: Vec<Vec<f64>> = (0..lists.len())
        .map(|_| {
            let mut q = q0.clone();
            legs.iter().for_each(|&i| q[i] = (q[i] + rng.range(-0.1, 0.1)).clamp(nao.lower()[i], nao.upper()[i]));
            q
        })
        .collect();
    let on_feet = feet.solve_batch_from(&nao, &lists, &bent).unwrap();
    assert!(on_feet.iter().filter(|s| s.success).count() >= lists.len() / 2);
    for sol in on_feet.iter().filter(|s| s.success) {
        let now = fk(&nao, &sol.q, &sol.base_pose);
        for sole in ["l_sole", "r_sole"] {
            let l = nao.link_id(sole).unwrap();
            assert!(
                (now.link_poses[l].translation.vector - start.link_poses[l].translation.vector).norm() < 1e-6,
                "{sole} moved"
            );
        }
    }

    assert!(free.solve_batch_from(&nao, &lists, &starts[1..]).is_err());
    let mut short = starts.clone();
    short[3].pop();
    assert!(free.solve_batch_from(&nao, &lists, &short).is_err());
}
