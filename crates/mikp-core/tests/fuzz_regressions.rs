//! Replays every saved fuzz input (`tests/data/fuzz/<target>/`) through the fuzz targets' own
//! code (`tests/fuzzing`, which asserts the targets' invariants), and checks each one's
//! expected outcome. A file without an entry in [`EXPECTED`] fails the test: say what it must do.
//!
//! The binary inputs of the generator targets (`urdf_structured`, `dh`, `solve`, `sizes`)
//! decode through the generators as they are now; if a generator changes, they replay as other
//! inputs, so the behaviour each one found is also pinned by a direct test (below, or with the
//! tests of the part it broke).

mod common;
mod fuzzing;

use mikp_core::constraints::{Constraint, JointChange, PostureRegularization};
use mikp_core::math::Pose;
use mikp_core::model::dh::{Convention, DhRobot, DhRow};
use mikp_core::model::{Inertial, Limits, Link};
use mikp_core::problem::{ConstraintSpec, Spec};
use mikp_core::{Error, Model};
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

/// What replaying an input must give.
type Expectation = fn(&Outcome) -> bool;

/// The result of replaying an input: whether it went all the way (a model loaded, a problem
/// solved; `false` when the solve target found no valid problem in it), or the error.
type Outcome = Result<bool, Error>;

/// A model error whose reason contains `text`.
fn model_error(outcome: &Outcome, text: &str) -> bool {
    matches!(outcome, Err(Error::Model { reason, .. }) if reason.contains(text))
}

/// `(target, file, expectation)` for every saved input.
const EXPECTED: &[(&str, &str, Expectation)] = &[
    ("urdf", "cycle.urdf", |o| model_error(o, "cycle")),
    // urdf-rs walks the element tree recursively: deep nesting is refused up front.
    ("urdf", "deep-nesting.urdf", |o| matches!(o, Err(Error::Urdf(m)) if m.contains("nest deeper than 64"))),
    ("urdf", "duplicate-link.urdf", |o| model_error(o, "duplicate link name")),
    ("urdf", "floating-joint.urdf", |o| model_error(o, "not supported")),
    // Found by the fuzzer: the norm of (1e300, 1e300, 0) overflowed and the axis became zero.
    ("urdf", "huge-axis.urdf", |o| matches!(o, Ok(true))),
    ("urdf", "infinite-limits.urdf", |o| model_error(o, "limits [inf, inf] hold no finite position")),
    // Found by the fuzzer in the check: a link 1e308 m out loads, but a goal there is refused
    // (beyond what double precision resolves); the check now only solves for nearer links.
    ("urdf", "far-link-goal.urdf", |o| matches!(o, Ok(true))),
    ("urdf", "inverted-limits.urdf", |o| model_error(o, "lower limit 2 is above upper limit 1")),
    ("urdf", "mimic-loop.urdf", |o| model_error(o, "itself a mimic")),
    ("urdf", "missing-parent.urdf", |o| model_error(o, "parent link 'ghost' does not exist")),
    ("urdf", "nan-limit.urdf", |o| model_error(o, "lower limit is NaN")),
    ("urdf", "negative-infinite-limits.urdf", |o| model_error(o, "limits [-inf, -inf] hold no finite position")),
    ("urdf", "negative-mass.urdf", |o| model_error(o, "negative mass")),
    ("urdf", "no-link.urdf", |o| model_error(o, "no link")),
    ("urdf", "not-utf8.urdf", |o| matches!(o, Err(Error::Urdf(_)))),
    // Loads (each origin is finite); forward kinematics overflows to infinity without a panic.
    ("urdf", "overflowing-origins.urdf", |o| matches!(o, Ok(true))),
    ("urdf", "tiny-axis.urdf", |o| model_error(o, "axis is zero")),
    ("urdf", "truncated.urdf", |o| matches!(o, Err(Error::Urdf(_)))),
    ("urdf", "zero-axis.urdf", |o| model_error(o, "axis is zero")),
    // Found by the fuzzer: a revolute row limited to [-inf, -inf] loaded, with an infinite
    // neutral configuration.
    ("dh", "infinite-limits", |o| model_error(o, "limits [-inf, -inf] hold no finite position")),
    // Found by the fuzzer: a posture objective shorter than the dof panicked in the solve; it
    // is now refused by `Problem::with_constraint`, and the target gives up on the input.
    ("solve", "posture-wrong-length", |o| matches!(o, Ok(false))),
    // Seeds of the sizes target. No input: a robot of one link and no joint, on which every
    // count and magnitude is still tried (nothing to succeed at).
    ("sizes", "empty", |o| matches!(o, Ok(false))),
    ("sizes", "random-built", |o| model_error(o, "effort limit -1 is negative")),
    ("sizes", "random-long", |o| model_error(o, "origin rotation is not finite")),
    ("sizes", "random-urdf", |o| model_error(o, "beyond ±1e100")),
    // Found by the fuzzer: path metrics at a point whose Jacobian overflows (NaN entries)
    // panicked in nalgebra's SVD; the smallest singular value is now NaN, and the rest runs.
    ("sizes", "path-metrics-overflowing-jacobian", |o| matches!(o, Ok(false))),
    // Found by the fuzzer (a timeout): a URDF origin whose norm overflows hung the planner's
    // speed bounds, which took an infinite distance for a link not yet reached.
    ("sizes", "speed-bounds-infinite-origin", |o| matches!(o, Ok(false))),
    // Found by the fuzzer: a step redone for blocked joints or active rows could be NaN (the
    // first step of an iteration was checked, the redone ones not), and a plan's solve panicked
    // on the NaN configuration; such a step now stalls the descent like the first.
    ("sizes", "solver-nan", |o| matches!(o, Ok(false))),
    // Found by the fuzzer: a velocity limit of 1e-310 made a segment last forever, and the
    // "successful" plan's dense samples were NaN; such a plan is now a BadArgument error.
    ("sizes", "dense-nan", |o| matches!(o, Ok(false))),
    // Found by the fuzzer, in the check rather than the core: a target offset of 1e16 m puts
    // the compared point that far out, and the re-check's rounding slack did not count offsets.
    ("sizes", "offset-1e16-rounding", |o| o.is_ok()),
    // Found by the fuzzer, in the check: origins whose sum overflows f64 made the solver report
    // a NaN support error where a fresh FK gave 0; the check compares nothing in such a scene.
    ("sizes", "support-error-overflow", |o| o.is_ok()),
    // Found by the fuzzer: a two-point support polygon whose segment has a zero squared length
    // in f64 tripped parry's assertion in the signed distance; it is measured as a point now.
    ("sizes", "segment-polygon-tiny", |o| o.is_ok()),
];

fn replay(target: &str, data: &[u8]) -> Outcome {
    match target {
        "urdf" => fuzzing::urdf::raw(data).map(|_| true),
        "urdf_structured" => fuzzing::urdf::structured(data).map(|_| true),
        "dh" => fuzzing::dh::load(data).map(|_| true),
        "solve" => fuzzing::solve::run(data).map(|s| s.is_some()),
        "sizes" => fuzzing::sizes::run(data),
        other => panic!("no fuzz target '{other}'"),
    }
}

#[test]
fn every_saved_input_replays_with_its_expected_outcome() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut seen = 0;
    for target in ["urdf", "urdf_structured", "dh", "solve", "sizes"] {
        let Ok(dir) = std::fs::read_dir(root.join(target)) else { continue };
        let mut files: Vec<_> = dir.map(|e| e.expect("a readable directory").path()).collect();
        files.sort();
        for path in files {
            let name = path.file_name().and_then(|n| n.to_str()).expect("a UTF-8 file name").to_string();
            let data = std::fs::read(&path).expect("a readable input");
            let outcome = replay(target, &data);
            let Some((_, _, expected)) = EXPECTED.iter().find(|(t, f, _)| *t == target && *f == name) else {
                panic!("{target}/{name} has no expectation in EXPECTED; it gave {outcome:?}");
            };
            assert!(expected(&outcome), "{target}/{name}: unexpected outcome {outcome:?}");
            seen += 1;
        }
    }
    assert_eq!(seen, EXPECTED.len(), "an entry of EXPECTED has no file");
}

#[test]
fn a_huge_axis_keeps_its_direction() {
    let urdf =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz/urdf/huge-axis.urdf"))
            .expect("a saved input");
    let model = Model::from_urdf_str(&urdf).expect("a huge finite axis has a direction");
    let axis = model.joints()[model.joint_id("j").expect("joint j")].axis;
    let expected = nalgebra::Vector3::new(1.0, 1.0, 0.0).normalize();
    assert!((axis.into_inner() - expected).norm() < 1e-15, "axis {axis:?}");
}

fn planar_dh(rows: Vec<DhRow>) -> DhRobot {
    common::one_chain("hostile", Link::new("base", Inertial::massless()), Convention::Standard, rows, None, false)
}

fn row(i: usize) -> DhRow {
    DhRow {
        joint: format!("j{i}"),
        link: format!("l{i}"),
        a: 0.1,
        alpha: 0.0,
        d: 0.0,
        theta_offset: 0.0,
        sign: 1.0,
        limits: Limits::position(-1.0, 1.0),
        inertial: Inertial::massless(),
        mimic: None,
    }
}

#[test]
fn hostile_dh_tables_are_typed_errors() {
    let error = |rows| match Model::from_dh(&planar_dh(rows)) {
        Err(Error::Model { reason, .. }) => reason,
        other => panic!("expected a model error, got {other:?}"),
    };
    assert!(error(vec![DhRow { a: f64::NAN, ..row(0) }]).contains("a is not finite"));
    assert!(error(vec![DhRow { d: f64::INFINITY, ..row(0) }]).contains("d is not finite"));
    assert!(error(vec![DhRow { sign: 0.0, ..row(0) }]).contains("sign must be +1 or -1"));
    assert!(error(vec![DhRow { sign: f64::NAN, ..row(0) }]).contains("sign must be +1 or -1"));
    for (lower, upper) in [(f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY)] {
        let limits = Limits::position(lower, upper);
        assert!(error(vec![DhRow { limits, ..row(0) }]).contains("hold no finite position"));
    }
    let limits = Limits::position(f64::NAN, 1.0);
    assert!(error(vec![DhRow { limits, ..row(0) }]).contains("NaN"));
    assert!(error(vec![row(0), DhRow { joint: "j0".into(), ..row(1) }]).contains("duplicate joint"));
    let mut ghost = planar_dh(vec![row(0)]);
    ghost.chains[0].parent_link = "ghost".into();
    assert!(
        matches!(Model::from_dh(&ghost), Err(Error::Model { reason, .. }) if reason.contains("'ghost' does not exist"))
    );
    let mut nan_base = planar_dh(vec![row(0)]);
    nan_base.chains[0].base = Pose::translation(f64::NAN, 0.0, 0.0);
    assert!(matches!(Model::from_dh(&nan_base), Err(Error::Model { reason, .. }) if reason.contains("not finite")));
    // An empty table is a model of the root alone; (-inf, inf) limits are a valid revolute range.
    assert_eq!(Model::from_dh(&planar_dh(vec![])).expect("an empty table").dof(), 0);
    let open = Limits::position(f64::NEG_INFINITY, f64::INFINITY);
    let model = Model::from_dh(&planar_dh(vec![DhRow { limits: open, ..row(0) }])).expect("open limits");
    assert_eq!(model.neutral(), [0.0]);
}

#[test]
fn objectives_that_do_not_fit_the_model_are_refused() {
    let nao = mikp_core::models::nao();
    let q0 = nao.neutral();
    let problem = |c: Arc<dyn Constraint>| {
        Spec::from_parts(&[], &[], &q0, &Pose::identity()).constraint(ConstraintSpec::Custom(c)).build(&nao)
    };
    let short = PostureRegularization::new(vec![0.0; nao.dof() - 1], 1.0);
    assert!(matches!(problem(Arc::new(short)), Err(Error::DimensionMismatch { .. })));
    let wide = JointChange::new(nao.dof() + 1, 1.0);
    assert!(matches!(problem(Arc::new(wide)), Err(Error::DimensionMismatch { .. })));
    let nan = PostureRegularization::new(vec![f64::NAN; nao.dof()], 1.0);
    assert!(matches!(problem(Arc::new(nan)), Err(Error::NonFinite { .. })));
    for weight in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let bad = JointChange::new(nao.dof(), weight);
        assert!(matches!(problem(Arc::new(bad)), Err(Error::BadArgument { .. })), "weight {weight}");
    }
    let fine = PostureRegularization::new(q0.clone(), 1e-3);
    assert!(problem(Arc::new(fine)).is_ok());
}

#[test]
fn a_stability_residual_that_overflows_stalls_the_solve_without_a_nan() {
    // The `solver-nan` input: a link's centre of mass at 1e300 m makes the stability rows
    // overflow; a step redone for the active rows was NaN and the plan's solve panicked.
    use mikp_core::model::{JointKind, JointSpec};
    use mikp_core::planning::{Interpolation, PlanOptions, Step, plan};
    use mikp_core::problem::{SolveOptions, Stability, Support, Target};
    use nalgebra::{Matrix3, Point3, Vector3};
    let inertial = |mass, com| Inertial { mass, com, inertia: Matrix3::from_diagonal_element(0.01) };
    let links = vec![
        Link::new("l0", inertial(1e16, Vector3::new(0.036, 1e155, 1e300))),
        Link::new("l1", inertial(0.0, Vector3::new(-0.52, 0.89, 0.18))),
        Link::new("l2", inertial(0.32, Vector3::new(-0.79, -0.79, -0.79))),
    ];
    let origin = Pose::new(Vector3::new(-0.236, -0.236, -0.236), Vector3::new(1.0, -0.5, 1.0));
    let joint = |name: &str, child: &str, axis, lower, upper| JointSpec {
        name: name.into(),
        kind: JointKind::Prismatic,
        parent: "l0".into(),
        child: child.into(),
        origin,
        axis,
        limits: Limits::position(lower, upper),
        mimic: None,
    };
    let joints = vec![
        joint("j1", "l1", Vector3::new(-1.0, -1.0, -1.0), -2.68, -2.36),
        joint("j2", "l2", Vector3::new(-9e-156, 3.7e-156, 1.0), -1.48, -1.36),
    ];
    let model = Model::new("far-com", links, joints).expect("finite values load");
    let goal = Target::position("l1", Vector3::new(-1.0 / 3.0, -1.0 / 3.0, -1.0 / 3.0));
    let support =
        Support { contacts: Some(vec![Point3::new(-1.0 / 3.0, -1.0 / 3.0, -1.0 / 3.0)]), ..Support::new("l1") };
    let step = Step { targets: vec![goal.clone(), goal], supports: vec![support] };
    let solve = SolveOptions {
        max_iterations: 6,
        restarts: 0,
        timeout: Some(Duration::from_millis(10)),
        ..SolveOptions::default()
    };
    let opts = PlanOptions {
        interpolation: Interpolation::CubicSpline,
        constraints: vec![ConstraintSpec::Stability(Stability { margin: 0.05, ..Stability::default() })],
        solve,
        max_via_points: 5,
        ..PlanOptions::default()
    };
    let base = Pose::new(Vector3::new(0.5, 0.5, -0.17), Vector3::new(-1.5, -1.5, -1.5));
    let plan = plan(&model, &[-2.36, -1.36], &base, &[step], &opts, &mut |_, _| {}).expect("a plan");
    assert!(!plan.success);
}
