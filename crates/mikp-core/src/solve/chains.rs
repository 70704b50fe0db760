//! Chain selection, the first half of minimal motion ([`SolveOptions::minimal_motion`]): which
//! joints a solve may move, widened stage by stage only when the narrower set fails.
//!
//! The seed observes (section 8.1, "the transition can be done by moving only one joint (rsp)
//! in one chain (right arm)"; section 8.2, "joints in kinematic chains that are not required
//! for the transition are not changed") what a full-Jacobian step does not give: the minimum
//! norm step spreads a hand's correction over the legs and the torso too, because they also
//! move the hand relative to the feet. The stages:
//!
//! 1. the joints on the paths from the tree's root to the target links (a hand's arm);
//! 2. with an anchoring support, also those on the paths from the anchor to the targets and to
//!    the other supports (the legs that carry a hip target and close the feet's loop);
//! 3. every joint (what a constraint such as stability may need: the arms to move the GCoM).
//!
//! A stage that equals the one before is skipped, and without supports or constraints the
//! first stage is the last (no other joint enters any row). The joints outside a stage are
//! held at `q0` by the problem's bounds ([`Problem::with_bounds`]), so every method, its
//! clamp, its blocked-joint logic, its repair and its restarts keep them.

use super::problem::Problem;
use crate::collision::Party;
use crate::constraints::ConstraintKind;
use crate::error::Result;
use crate::kinematics::KinematicsData;
use crate::model::{Coordinate, JointKind, Model};
use nalgebra::Point3;

/// Marks in `free` the coordinates of the joints on the tree path between links `a` and `b`
/// (a mimic joint marks its leader's coordinate).
fn mark_path(model: &Model, a: usize, b: usize, free: &mut [bool]) {
    let top = model.common_ancestor(a, b);
    for mut link in [a, b] {
        while link != top {
            let j = model.links()[link].parent_joint.expect("a link below the common ancestor has a parent joint");
            let joint = &model.joints()[j];
            match joint.coordinate {
                Coordinate::Index(i) | Coordinate::Mimic { index: i, .. } => free[i] = true,
                Coordinate::None => {}
            }
            link = joint.parent;
        }
    }
}

/// The joint sets of the stages from `q0`, narrowest first, each strictly wider than the one
/// before; the last is every coordinate, or the first when nothing outside it enters any row.
/// Every stage also frees the joints between the parties of the pairs closer than their margin
/// at `q0` ([`mark_colliding`]).
pub(crate) fn stages(problem: &Problem<'_>, q0: &[f64]) -> Vec<Vec<bool>> {
    let model = problem.model;
    let mut free = vec![false; model.dof()];
    let targets: Vec<usize> = problem.target_links().collect();
    for &t in &targets {
        mark_path(model, model.root(), t, &mut free);
    }
    mark_colliding(problem, q0, &mut free);
    let mut out = vec![free.clone()];
    let hard_constraints = problem.constraints.iter().any(|c| c.constraint.kind() != ConstraintKind::Objective);
    let Some(anchor) = problem.anchor() else {
        if hard_constraints {
            out.push(vec![true; model.dof()]);
        }
        return dedup(out);
    };
    for link in targets.into_iter().chain(problem.support_links()) {
        mark_path(model, anchor.link, link, &mut free);
    }
    out.push(free);
    out.push(vec![true; model.dof()]);
    dedup(out)
}

/// Marks in `free` the coordinates of the joints between the parties of every pair the
/// problem's collision constraints check that is closer than its margin at `q0` (for two links
/// the tree path between them; for a link and an obstacle the path from the anchoring support,
/// or the root without one, to the link): a stage without them cannot move the pair apart.
/// (Talos from its neutral posture has its grippers 6.5 cm deep in its thighs: the arm's stage
/// of a hand goal, which could not free the other gripper, spent 90 % of a 69 ms solve.)
fn mark_colliding(problem: &Problem<'_>, q0: &[f64], free: &mut [bool]) {
    let model = problem.model;
    if problem.collisions().is_empty() {
        return;
    }
    let world = problem.anchor().map_or(model.root(), |a| a.link);
    let data = placed(problem, q0);
    for c in problem.collisions() {
        for (r, p) in c.proximities(&data.link_poses, c.margin()) {
            if p.distance < c.row_margin(r) {
                let b = match p.b {
                    Party::Link(b) => b,
                    Party::Obstacle(_) => world,
                };
                mark_path(model, p.a, b, free);
            }
        }
    }
}

/// Whether some position target of `problem` lies beyond what the joints in `free` can reach
/// from `q0`, the others held: then a stage of them cannot succeed and is not tried. Along the
/// tree path from the anchoring support (or the root) to the target link, the joints before
/// the first free one are held, so its origin is fixed in the world; every joint origin is
/// rigid in both links it joins (a revolute axis passes through it), so the target point stays
/// within the sum of the distances between the origins that follow (and a prismatic joint's
/// travel) of that origin, by the triangle inequality. A necessary condition only: a target
/// inside the bound may still be out of the stage's reach. (G1 on both feet, hand goals
/// 0.2-0.6 m ahead: 25 of the 52 goals that need the legs lie beyond the arm's and waist's
/// bound, and their arm stage, which failed after about 30 iterations and a repair, is skipped.)
/// `data` holds the link poses at `q0` ([`placed`]), shared by every stage of a solve.
pub(crate) fn beyond_reach(problem: &Problem<'_>, free: &[bool], data: &KinematicsData, tolerance: f64) -> bool {
    let model = problem.model;
    let from = problem.anchor().map_or(model.root(), |a| a.link);
    // Each joint on a path by its child link, whose origin is the joint's origin.
    let joint_of =
        |child: usize| &model.joints()[model.links()[child].parent_joint.expect("below the common ancestor")];
    problem.position_targets().any(|(link, offset, goal)| {
        let point = data.link_poses[link] * offset;
        // The joints on the path, in order from `from`: up to the common ancestor, then down.
        let top = model.common_ancestor(from, link);
        let up = std::iter::successors(Some(from), |&l| model.parent_link(l)).take_while(|&l| l != top);
        let mut down: Vec<usize> =
            std::iter::successors(Some(link), |&l| model.parent_link(l)).take_while(|&l| l != top).collect();
        down.reverse();
        let path: Vec<usize> = up.chain(down).collect();
        let is_free = |child: usize| match joint_of(child).coordinate {
            Coordinate::Index(i) | Coordinate::Mimic { index: i, .. } => free[i],
            Coordinate::None => false,
        };
        let origin = |child: usize| Point3::from(data.link_poses[child].translation.vector);
        let Some(first) = path.iter().position(|&c| is_free(c)) else {
            return (point - goal).norm() > tolerance; // nothing on the way moves
        };
        let mut bound = 0.0;
        let mut last = origin(path[first]);
        for &child in &path[first..] {
            let joint = joint_of(child);
            if joint.kind == JointKind::Prismatic && is_free(child) {
                bound += joint.limits.upper - joint.limits.lower;
            }
            bound += (origin(child) - last).norm();
            last = origin(child);
        }
        bound += (point - last).norm();
        (goal - origin(path[first])).norm() > bound + tolerance
    })
}

/// The link poses of `problem` at `q0` (the root placed by the anchoring support or the base
/// pose).
pub(crate) fn placed(problem: &Problem<'_>, q0: &[f64]) -> KinematicsData {
    let mut data = KinematicsData::new(problem.model);
    problem.place(q0, &mut data);
    data
}

/// Drops every set equal to the one before it.
fn dedup(mut sets: Vec<Vec<bool>>) -> Vec<Vec<bool>> {
    sets.dedup();
    sets
}

/// `problem` with the joints outside `free` held at `q` (clamped into the problem's bounds),
/// and the free ones within `within` (default: the problem's bounds; the planner's limits with
/// room).
pub(crate) fn restricted<'m>(
    problem: Problem<'m>,
    free: &[bool],
    q: &[f64],
    within: Option<(&[f64], &[f64])>,
) -> Result<Problem<'m>> {
    let (lower, upper) = (problem.lower(), problem.upper());
    let (free_lower, free_upper) = within.unwrap_or((lower, upper));
    let held = |i: usize| q[i].clamp(lower[i], upper[i]);
    let lo: Vec<f64> = (0..q.len()).map(|i| if free[i] { free_lower[i] } else { held(i) }).collect();
    let hi: Vec<f64> = (0..q.len()).map(|i| if free[i] { free_upper[i] } else { held(i) }).collect();
    problem.with_bounds(&lo, &hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Spec, Support, Target};
    use nalgebra::Vector3;

    fn names(model: &Model, free: &[bool]) -> Vec<String> {
        model.joint_names().iter().zip(free).filter(|(_, f)| **f).map(|(n, _)| n.to_string()).collect()
    }

    #[test]
    fn a_hand_target_frees_its_arm_then_the_legs_then_everything() {
        let nao = crate::models::nao();
        let spec = Spec::new(vec![Target::position("r_gripper", Vector3::new(0.1, -0.1, 0.15))])
            .supports(vec![Support::new("l_sole"), Support::new("r_sole")]);
        let problem = spec.build(&nao).unwrap();
        let stages = stages(&problem, problem.q0());
        assert_eq!(stages.len(), 3);
        let arm = names(&nao, &stages[0]);
        assert!(
            arm.iter().all(|n| n.starts_with('R') && !n.contains("Hip") && !n.contains("Knee") && !n.contains("Ankle")),
            "{arm:?}"
        );
        assert!(arm.contains(&"RShoulderPitch".to_string()));
        let legs = names(&nao, &stages[1]);
        assert!(legs.contains(&"LKneePitch".to_string()) && legs.contains(&"RKneePitch".to_string()));
        assert!(!legs.iter().any(|n| n.starts_with("Head") || n.starts_with("LShoulder")), "{legs:?}");
        assert!(stages[2].iter().all(|&f| f));
    }

    #[test]
    fn a_pair_in_collision_at_q0_frees_the_joints_between_its_links() {
        use crate::problem::{Clearance, ConstraintSpec};
        let nao = crate::models::nao();
        // The right forearm folded into the torso (tests/collision.rs), the other joints at 0.
        let mut q0: Vec<f64> = nao.lower().iter().zip(nao.upper()).map(|(lo, hi)| 0.0f64.clamp(*lo, *hi)).collect();
        for (joint, v) in [("RShoulderPitch", 2.0), ("RShoulderRoll", 0.2), ("RElbowYaw", 0.7), ("RElbowRoll", 1.4)] {
            q0[nao.joint_names().iter().position(|n| *n == joint).unwrap()] = v;
        }
        let spec = Spec::new(vec![Target::position("l_gripper", Vector3::new(0.1, 0.1, 0.15))])
            .constraint(ConstraintSpec::SelfCollision(Clearance::new(0.005)));
        let problem = spec.clone().q0(q0.clone()).build(&nao).unwrap();
        let first = names(&nao, &stages(&problem, &q0)[0]);
        assert!(first.contains(&"LShoulderPitch".to_string()), "{first:?}");
        assert!(first.contains(&"RElbowRoll".to_string()), "the right arm frees its forearm: {first:?}");
        assert!(!first.iter().any(|n| n.contains("Knee")), "{first:?}");
        let stand = nao.posture("stand").unwrap().to_vec();
        let problem = spec.q0(stand.clone()).build(&nao).unwrap();
        let first = names(&nao, &stages(&problem, &stand)[0]);
        assert!(!first.iter().any(|n| n.starts_with('R')), "clear at q0: the left arm alone: {first:?}");
    }

    #[test]
    fn a_fixed_base_problem_without_constraints_has_one_stage() {
        let nao = crate::models::nao();
        let spec = Spec::new(vec![Target::position("r_gripper", Vector3::new(0.1, -0.1, 0.15))]);
        let problem = spec.build(&nao).unwrap();
        let stages = stages(&problem, problem.q0());
        assert_eq!(stages.len(), 1);
        assert!(stages[0].iter().any(|&f| !f));
    }

    /// A point the arm's stage reaches (the gripper at a configuration that moves only the
    /// arm's joints) is never declared beyond its reach; a goal 30 cm ahead is, for the arm's
    /// stage but not for every joint; a goal the held joints already put the gripper on is not.
    #[test]
    fn a_stage_is_beyond_reach_only_of_points_it_cannot_reach() {
        let nao = crate::models::nao();
        let feet = vec![Support::new("l_sole"), Support::new("r_sole")];
        let q0 = nao.neutral();
        let problem_for = |goal: Vector3<f64>| {
            Spec::new(vec![Target::position("r_gripper", goal)])
                .supports(feet.clone())
                .q0(q0.clone())
                .build(&nao)
                .unwrap()
        };
        let gripper = |q: &[f64]| {
            let mut data = KinematicsData::new(&nao);
            data.update(&nao, q, &crate::math::Pose::identity()).unwrap();
            data.link_poses[nao.link_id("r_gripper").unwrap()].translation.vector
        };
        let arm = stages(&problem_for(gripper(&q0)), &q0)[0].clone();
        let mut rng = crate::solve::rng::Stream::new(3, 0);
        for _ in 0..300 {
            let random = rng.configuration(nao.lower(), nao.upper());
            let q: Vec<f64> = q0.iter().zip(&random).zip(&arm).map(|((&a, &b), &f)| if f { b } else { a }).collect();
            // The feet stay where q0 puts them: the base does not move with the arm.
            let problem = problem_for(gripper(&q));
            assert!(!beyond_reach(&problem, &arm, &placed(&problem, &q0), 1e-6), "a point the arm reaches: {q:?}");
        }
        let far = problem_for(gripper(&q0) + Vector3::new(0.3, 0.0, 0.0));
        let at = |problem: &Problem<'_>| placed(problem, &q0);
        assert!(beyond_reach(&far, &arm, &at(&far), 1e-6));
        assert!(!beyond_reach(&far, &vec![true; nao.dof()], &at(&far), 1e-6), "the legs add reach");
        let none = vec![false; nao.dof()];
        let there = problem_for(gripper(&q0));
        assert!(!beyond_reach(&there, &none, &at(&there), 1e-6), "already there");
        let above = problem_for(gripper(&q0) + Vector3::new(0.0, 0.0, 1e-3));
        assert!(beyond_reach(&above, &none, &at(&above), 1e-6));
    }
}
