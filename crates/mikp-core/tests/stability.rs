//! Stability rows against finite differences, with the base implied by the supports, and the
//! stability report against a direct computation.

mod common;

use common::{Rng, fk};
use mikp_core::math::Pose;
use mikp_core::problem::{ConstraintSpec, Spec, Support, Target};
use mikp_core::solve::{Evaluation, Problem};
use mikp_core::{KinematicsData, models, stability};
use nalgebra::Vector3;
use std::sync::Arc;

#[test]
fn stability_rows_match_finite_differences_on_a_floating_base() {
    let nao = models::nao();
    let mut rng = Rng::new(9);
    let supports = [Support::new("l_sole"), Support::new("r_sole")];
    for _ in 0..5 {
        let q0 = rng.configuration(&nao);
        // A margin larger than the polygon: every half-plane row is active, so its residual is
        // `hold - c(q)` and its Jacobian row `dc/dq`.
        let problem =
            Spec::from_parts(&[Target::position("r_gripper", Vector3::zeros())], &supports, &q0, &Pose::identity())
                .stability(1.0, -Vector3::z())
                .build(&nao)
                .unwrap();
        let q = rng.configuration(&nao);
        let ev = problem.evaluate_at(&q).unwrap();
        let first = problem.rows() - stability_rows(&problem);
        assert_jacobian_rows(&problem, &q, &ev, first);
    }
}

/// The Jacobian rows `first..` of `problem` at `q` against central differences of the residual
/// (`e = -C` for active rows and objectives).
fn assert_jacobian_rows(problem: &Problem<'_>, q: &[f64], at_q: &Evaluation, first: usize) {
    let h = 1e-6;
    for c in 0..q.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[c] += h;
        qm[c] -= h;
        let (ep, em) = (problem.evaluate_at(&qp).unwrap(), problem.evaluate_at(&qm).unwrap());
        for r in first..problem.rows() {
            let fd = -(ep.e[r] - em.e[r]) / (2.0 * h);
            let j = at_q.jacobian[(r, c)];
            assert!((fd - j).abs() < 1e-6, "row {r}, joint {c}: {j} vs finite differences {fd}");
        }
    }
}

#[test]
fn com_centring_rows_match_finite_differences_and_the_direct_gcom() {
    let nao = models::nao();
    let mut rng = Rng::new(11);
    let supports = [Support::new("l_sole"), Support::new("r_sole")];
    let targets = [Target::position("r_gripper", Vector3::zeros())];
    for _ in 0..5 {
        let q0 = rng.configuration(&nao);
        let plain = Spec::from_parts(&targets, &supports, &q0, &Pose::identity()).build(&nao).unwrap();
        let polygon = plain.support_polygon(-Vector3::z()).unwrap();
        let centre = nalgebra::Vector2::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
        let weight = 10.0;
        let term = stability::ComCentring::new(&polygon, centre, weight);
        let problem = Spec::from_parts(&targets, &supports, &q0, &Pose::identity())
            .constraint(ConstraintSpec::Custom(Arc::new(term)))
            .build(&nao)
            .unwrap();
        let q = rng.configuration(&nao);
        let ev = problem.evaluate_at(&q).unwrap();
        let first = problem.rows() - 2;
        // The rows are `sqrt(w) (GCoM - centre)`, their residual the negative.
        let mut data = KinematicsData::new(&nao);
        data.update(&nao, &q, &problem.base_pose_at(&q)).unwrap();
        let gcom = polygon.project(&data.com(&nao).unwrap());
        for k in 0..2 {
            let direct = -weight.sqrt() * (gcom[k] - centre[k]);
            assert!((ev.e[first + k] - direct).abs() < 1e-12, "row {k}: {} vs {direct}", ev.e[first + k]);
        }
        assert_jacobian_rows(&problem, &q, &ev, first);
    }
}

/// `ConstraintSpec::ComCentring` through a spec: the answer keeps its target and margin and
/// takes the GCoM farther inside than without it; without a point and without supports it is
/// an error.
#[test]
fn com_centring_through_a_spec_keeps_the_margin_and_moves_the_gcom_inside() {
    use mikp_core::problem::{Objective, SolveOptions, Stability};
    let nao = models::nao();
    let q0 = nao.posture("stand").unwrap().to_vec();
    let mut data = KinematicsData::new(&nao);
    data.update(&nao, &q0, &Pose::identity()).unwrap();
    let hand = data.link_poses[nao.link_id("r_gripper").unwrap()].translation.vector + Vector3::new(0.12, 0.0, -0.05);
    let spec = Spec::new(vec![Target::position("r_gripper", hand)])
        .supports(vec![Support::new("l_sole"), Support::new("r_sole")])
        .q0(q0)
        .options(SolveOptions { minimal_motion: false, ..SolveOptions::default() })
        .constraint(ConstraintSpec::Stability(Stability::new(0.01)));
    let plain = spec.solve(&nao).unwrap();
    let objective = Objective { weight: stability::ComCentring::DEFAULT_WEIGHT, ..Objective::default() };
    let centred = spec.clone().constraint(ConstraintSpec::ComCentring { point: None, objective }).solve(&nao).unwrap();
    assert!(plain.success && centred.success);
    assert!(centred.margin.unwrap() > plain.margin.unwrap() + 0.02, "{:?} vs {:?}", centred.margin, plain.margin);
    let alone = Spec::new(vec![Target::position("r_gripper", hand)])
        .constraint(ConstraintSpec::ComCentring { point: None, objective })
        .solve(&nao);
    assert!(matches!(alone, Err(mikp_core::Error::BadArgument { .. })), "{alone:?}");
    // Built directly (a custom term), a bad weight or point is an error too, not a bad solve.
    let polygon = spec.build(&nao).unwrap().support_polygon(-Vector3::z()).unwrap();
    for (centre, weight) in [(nalgebra::Vector2::new(f64::NAN, 0.0), 1.0), (nalgebra::Vector2::zeros(), -1.0)] {
        let term = stability::ComCentring::new(&polygon, centre, weight);
        let built = spec.clone().constraint(ConstraintSpec::Custom(Arc::new(term))).build(&nao);
        assert!(built.is_err(), "{centre:?} {weight}");
    }
}

/// Rows of the stability constraint: the last rows of the problem (one per hull edge).
fn stability_rows(problem: &Problem<'_>) -> usize {
    let polygon = problem.support_polygon(-Vector3::z()).unwrap();
    polygon.half_planes().len()
}

#[test]
fn report_matches_the_direct_gcom() {
    let nao = models::nao();
    let q = nao.postures().iter().find(|(n, _)| n == "stand").unwrap().1.clone();
    let supports = [Support::new("l_sole"), Support::new("r_sole")];
    let r = stability::analyse(&nao, &q, &Pose::identity(), &supports, -Vector3::z()).unwrap();
    let mut data = fk(&nao, &q, &Pose::identity());
    let com = data.com(&nao).unwrap();
    assert!((r.gcom - nalgebra::Vector2::new(com.x, com.y)).norm() < 1e-15);
    assert!(r.stable && r.margin > 0.02, "standing is stable with a few cm to spare: {}", r.margin);
    // Both soles' outlines: 64 points, of which the hull keeps the outer ones.
    assert!(r.polygon.vertices.len() >= 8 && r.polygon.area() > 2.0 * 0.0122 * 0.9);
}

/// Regression (found by the property tests): with a negative margin the stability rows (one
/// half-plane per edge) also hold near the corners of the mitred offset polygon, farther from
/// the polygon than the margin allows, and such a GCoM was reported a success. A 1 kg point
/// moved by two prismatic joints over a unit-square support, margin -0.1: its target 0.127 m
/// from the corner cannot be stable enough, one 0.071 m from it can.
#[test]
fn a_negative_margin_is_measured_from_the_polygon_not_its_edge_lines() {
    use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link};
    use mikp_core::problem::SolveOptions;
    use mikp_core::solve::solve;
    let prismatic = |name: &str, parent: &str, child: &str, axis: Vector3<f64>| JointSpec {
        name: name.into(),
        kind: JointKind::Prismatic,
        parent: parent.into(),
        child: child.into(),
        origin: Pose::identity(),
        axis,
        limits: Limits::position(-2.0, 2.0),
        mimic: None,
    };
    let links = vec![
        Link::new("floor", Inertial::massless()),
        Link::new("rail", Inertial::massless()),
        Link::new("mass", Inertial::point(1.0, Vector3::zeros())),
    ];
    let joints = vec![prismatic("x", "floor", "rail", Vector3::x()), prismatic("y", "rail", "mass", Vector3::y())];
    let model = mikp_core::Model::new("slider", links, joints).unwrap();
    let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| nalgebra::Point3::new(x, y, 0.0));
    let supports = [Support { contacts: Some(square.to_vec()), ..Support::new("floor") }];
    let q0 = [0.5, 0.5];
    for (beyond, stable_enough) in [(0.09, false), (0.05, true)] {
        let goal = Vector3::new(1.0 + beyond, 1.0 + beyond, 0.0);
        let problem = Spec::from_parts(&[Target::position("mass", goal)], &supports, &q0, &Pose::identity())
            .stability(-0.1, -Vector3::z())
            .build(&model)
            .unwrap();
        let sol = solve(&problem, &SolveOptions::default()).unwrap();
        assert_eq!(sol.success, stable_enough, "target {beyond} m beyond both edges: {sol:?}");
        // The point mass is the CoM; beyond the corner (1, 1) its distance to the square is the
        // distance to the corner.
        let com = fk(&model, &sol.q, &sol.base_pose).com(&model).unwrap();
        let outside = (com.x - 1.0).max(0.0).hypot((com.y - 1.0).max(0.0));
        assert!(outside > 0.0 && (sol.margin.unwrap() + outside).abs() < 1e-12, "{com} vs margin {:?}", sol.margin);
        if sol.success {
            assert!(outside <= 0.1 + 1e-6 && (com.coords - goal).norm() <= 1e-6);
        }
    }
}

#[test]
fn huge_or_tiny_gravity_and_far_contacts_keep_their_direction() {
    let nao = models::nao();
    let q = nao.neutral();
    let feet = [Support::new("l_sole"), Support::new("r_sole")];
    let margin = |g: Vector3<f64>| stability::analyse(&nao, &q, &Pose::identity(), &feet, g).unwrap().margin;
    let reference = margin(Vector3::new(0.0, 0.0, -9.81));
    assert!(reference > 0.01, "{reference}");
    for g in [
        Vector3::new(0.0, 0.0, -1e155),
        Vector3::new(0.0, 0.0, -1e300),
        Vector3::new(1e-200, 0.0, -1e-11),
        Vector3::new(-1e-300, 1e-300, -1e155),
    ] {
        assert!((margin(g) - reference).abs() < 1e-12, "{g:?}: {} vs {reference}", margin(g));
        assert!((stability::gravity_direction(g).unwrap().into_inner() + Vector3::z()).norm() < 1e-15, "{g:?}");
    }
    assert!(stability::gravity_direction(Vector3::new(0.0, 0.0, 1e-13)).is_err());
    // Contact points far apart: up to MAX_CONTACT_COORDINATE the hull's lengths and edge
    // directions stay finite; beyond it (where their squares overflow) the points are refused.
    let square = |m: f64| -> Vec<nalgebra::Point3<f64>> {
        [(-m, -m), (m, -m), (m, m), (-m, m)].map(|(x, y)| nalgebra::Point3::new(x, y, 0.0)).to_vec()
    };
    assert!(matches!(
        stability::SupportPolygon::new(&square(1e200), -Vector3::z()),
        Err(mikp_core::Error::BadArgument { ref argument, .. }) if argument == "contacts"
    ));
    let polygon = stability::SupportPolygon::new(&square(stability::MAX_CONTACT_COORDINATE), -Vector3::z()).unwrap();
    assert_eq!(polygon.vertices.len(), 4);
    for (_, normal) in polygon.half_planes() {
        assert!((normal.norm() - 1.0).abs() < 1e-12, "{normal:?}");
    }
}

#[test]
fn the_friction_model_on_coplanar_horizontal_contacts_is_the_projected_polygon_in_a_spec() {
    // Issue 18: with mu = 10 (and any mu), the problem's region equals the seed's polygon.
    let nao = models::nao();
    let supports = [Support::new("l_sole"), Support::new("r_sole")];
    let q0 = nao.neutral();
    let spec = |model| {
        let s = mikp_core::problem::Stability { model, mu: 10.0, ..mikp_core::problem::Stability::new(0.01) };
        Spec::from_parts(&[], &supports, &q0, &Pose::identity())
            .constraint(mikp_core::problem::ConstraintSpec::Stability(s))
    };
    let projected = spec(mikp_core::problem::StabilityModel::Projected).build(&nao).unwrap();
    let friction = spec(mikp_core::problem::StabilityModel::Friction).build(&nao).unwrap();
    let (a, b) = (&projected.stability().unwrap().polygon, &friction.stability().unwrap().polygon);
    assert_eq!(a.vertices.len(), b.vertices.len());
    for v in &b.vertices {
        assert!(a.vertices.iter().any(|w| (v - w).norm() < 1e-6), "{v} is not a vertex of the projected hull");
    }
    assert!((a.area() - b.area()).abs() < 1e-9);
}
