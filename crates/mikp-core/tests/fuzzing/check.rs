//! The invariants every fuzz target asserts: a model that loads is usable, and a solution
//! that claims success is one by an independent forward-kinematics check.

use mikp_core::math::Pose;
use mikp_core::problem::{SolveOptions, Spec, Support, Target};
use mikp_core::solve::{Method, Solution, Status, solve};
use mikp_core::{KinematicsData, Model};
use nalgebra::{Matrix3xX, Matrix6xX, Point3, Vector3};

/// Links whose Jacobians are computed (all of them in small models).
const JACOBIAN_LINKS: usize = 64;

/// Uses every kinematic query on a model that loaded: its neutral configuration must be a
/// valid one, and nothing may panic. Ends with a short solve towards a moved link.
pub fn exercise(model: &Model) {
    let dof = model.dof();
    assert_eq!((model.lower().len(), model.upper().len(), model.joint_names().len()), (dof, dof, dof));
    for (i, (&lo, &hi)) in model.lower().iter().zip(model.upper()).enumerate() {
        assert!(lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY, "joint {i} has limits [{lo}, {hi}]");
    }
    let q = model.neutral();
    model.check_configuration(&q).expect("the neutral configuration of a valid model is valid");
    let mut data = KinematicsData::new(model);
    data.update(model, &q, &Pose::identity()).expect("neutral FK");
    let mut jac = Matrix6xX::zeros(dof);
    let n = model.links().len();
    let root = model.root();
    for link in (0..n).step_by(n.div_ceil(JACOBIAN_LINKS).max(1)) {
        data.jacobian_into(model, link, &Point3::new(0.1, 0.0, 0.0), &mut jac);
        data.relative_jacobian_into(model, root, link, &Point3::origin(), &mut jac);
        let other = model.common_ancestor(link, n - 1);
        assert!(model.depth(other) <= model.depth(link));
        assert_eq!(model.path_from_root(link).len(), model.depth(link));
    }
    let _ = data.com(model);
    let mut jcom = Matrix3xX::zeros(dof);
    data.com_jacobian_into(model, &mut jcom);
    for chain in model.chains() {
        assert!(chain.coordinates.iter().all(|&c| c < dof), "chain {} has a bad coordinate", chain.name);
    }
    let tip = model.links()[n - 1].name.clone();
    let sub = model.chain(&model.root_link().name, &tip).expect("the path from the root to any link is a chain");
    assert_eq!(sub.links().len(), model.depth(n - 1) + 1);
    // A short solve on the loaded model: the last link moved by a few centimetres (when its
    // position is finite, and near enough for double precision to resolve the tolerance: huge
    // origins may add up beyond f64, and a goal 1e308 m out is refused by the problem).
    let goal = data.link_poses[n - 1].translation.vector + Vector3::new(0.02, -0.01, 0.03);
    if !goal.iter().all(|v| v.is_finite() && v.abs() < 1e6) {
        return;
    }
    let targets = [Target::position(tip, goal)];
    let problem = Spec::from_parts(&targets, &[], &q, &Pose::identity()).build(model).expect("a valid problem");
    let opts = SolveOptions { method: Method::Basic, max_iterations: 8, ..SolveOptions::default() };
    let sol = solve(&problem, &opts).expect("valid options");
    assert_solution(model, &targets, &[], &q, &Pose::identity(), &opts, &sol);
}

/// The configuration is in the limits, the anchoring support (the first) is where it was at
/// `q0` (root at `base`), and the reported errors are those of a fresh FK from
/// `sol.base_pose`; when `sol.success`, every further support and every target is within
/// tolerance by that FK.
pub fn assert_solution(
    model: &Model,
    targets: &[Target],
    supports: &[Support],
    q0: &[f64],
    base: &Pose,
    opts: &SolveOptions,
    sol: &Solution,
) {
    assert_eq!(sol.q.len(), model.dof());
    for (i, (&v, (&lo, &hi))) in sol.q.iter().zip(model.lower().iter().zip(model.upper())).enumerate() {
        assert!(v.is_finite() && lo <= v && v <= hi, "joint {i} = {v} outside [{lo}, {hi}]");
    }
    assert_eq!(sol.errors.len(), supports.len().saturating_sub(1) + targets.len());
    assert!(!sol.success || sol.status == Status::Converged, "success with status {:?}", sol.status);
    let data = fk(model, &sol.q, &sol.base_pose);
    let start = fk(model, q0, base);
    // Rounding of long compositions with large coordinates, relative to their size.
    let size = data.link_poses.iter().chain(&start.link_poses).map(|p| p.translation.vector.norm()).fold(0.0, f64::max);
    let size = targets.iter().map(|t| t.pose.translation.vector.norm()).fold(size, f64::max);
    // Offsets too: a target or support offset of 1e16 m puts the compared point that far out.
    let offsets = targets.iter().map(|t| &t.offset).chain(supports.iter().map(|s| &s.offset));
    let size = offsets.map(|o| o.translation.vector.norm()).fold(size, f64::max);
    let slack = 1e-9 * (1.0 + size);
    // Fresh errors in the solution's order (the supports after the anchor, then the targets).
    let mut fresh = Vec::new();
    for (k, s) in supports.iter().enumerate() {
        let link = model.link_id(&s.link).expect("a support link of a built problem exists");
        let (now, then) = (data.link_poses[link] * s.offset, start.link_poses[link] * s.offset);
        let (dp, dr) = (
            (then.translation.vector - now.translation.vector).norm(),
            (then.rotation * now.rotation.inverse()).angle(),
        );
        if k == 0 {
            assert!(!(dp > slack || dr > 1e-9), "the anchoring support '{}' moved by {dp} m, {dr} rad", s.link);
        } else {
            fresh.push((format!("support '{}'", s.link), dp, dr));
        }
    }
    for t in targets {
        let link = model.link_id(&t.link).expect("a target link of a built problem exists");
        let pose = data.link_poses[link] * t.offset;
        let dp = t.pose.translation.vector - pose.translation.vector;
        let dr = (t.pose.rotation * pose.rotation.inverse()).scaled_axis();
        let masked = |v: Vector3<f64>, from: usize| {
            (0..3).filter(|&i| t.mask.0[from + i]).map(|i| v[i] * v[i]).sum::<f64>().sqrt()
        };
        fresh.push((format!("target '{}'", t.link), masked(dp, 0), masked(dr, 3)));
    }
    let tol = opts.tolerance;
    for ((what, dp, dr), &(p, r)) in fresh.iter().zip(&sol.errors) {
        // FK overflowed (huge origins or goals), here or anywhere in the scene (an infinite
        // size: the solver's own compositions may then give NaN where this one gives 0):
        // nothing to compare.
        if !(dp.is_finite() && dr.is_finite() && slack.is_finite()) {
            continue;
        }
        assert!(
            (dp - p).abs() <= slack && (dr - r).abs() <= 1e-9,
            "{what}: reported errors ({p}, {r}), fresh ({dp}, {dr})"
        );
        if sol.success {
            assert!(
                *dp <= tol + slack && *dr <= tol + 1e-9,
                "success, yet {what} is off by {dp} m, {dr} rad (tolerance {tol})"
            );
        }
    }
}

/// Forward kinematics from scratch.
pub fn fk(model: &Model, q: &[f64], base: &Pose) -> KinematicsData {
    let mut data = KinematicsData::new(model);
    data.update(model, q, base).expect("a checked configuration");
    data
}
