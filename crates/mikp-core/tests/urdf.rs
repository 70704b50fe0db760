//! Loading URDF: what is accepted, what is skipped, and every error path.

use mikp_core::model::{Inertial, JointKind, Link, Shape};
use mikp_core::{Error, Model};
use nalgebra::{Matrix3, Vector3};

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="t">{body}</robot>"#)
}

const INERTIA: &str = r#"<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}"><inertial><mass value="1"/>{INERTIA}</inertial></link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn model_error(xml: &str) -> (String, String) {
    match Model::from_urdf_str(xml) {
        Err(Error::Model { element, reason }) => (element, reason),
        other => panic!("expected a model error, got {other:?}"),
    }
}

#[test]
fn real_file_extras_are_skipped_and_every_kind_is_read() {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/test_arm.urdf")).unwrap();
    assert_eq!(model.name(), "test_arm");
    assert_eq!(model.joint_names(), ["shoulder", "elbow", "extend", "twist", "finger_a_joint"]);
    let kind = |n: &str| model.joints()[model.joint_id(n).unwrap()].kind;
    assert_eq!(kind("twist"), JointKind::Continuous);
    assert_eq!(kind("extend"), JointKind::Prismatic);
    assert_eq!(kind("tool_fixed"), JointKind::Fixed);
    let twist = model.joint_names().iter().position(|n| *n == "twist").unwrap();
    assert_eq!((model.lower()[twist], model.upper()[twist]), (f64::NEG_INFINITY, f64::INFINITY));
    assert!(model.links()[model.link_id("tool").unwrap()].inertial.mass == 0.0, "no <inertial>: massless");
    assert!((model.total_mass() - 4.6).abs() < 1e-12);
    let base = &model.links()[model.link_id("base").unwrap()];
    assert!(matches!(base.collisions[0].shape, Shape::Box { .. }));
    // The rotated inertial frame is turned into link axes: same eigenvalues, not the same matrix.
    let upper = &model.links()[model.link_id("upper").unwrap()].inertial;
    let mut eig: Vec<f64> = upper.inertia.symmetric_eigenvalues().iter().copied().collect();
    eig.sort_by(f64::total_cmp);
    assert!((eig.iter().sum::<f64>() - 0.009).abs() < 1e-12);
    assert!((upper.inertia[(0, 0)] - 0.002).abs() > 1e-6);
}

#[test]
fn malformed_and_truncated_files_are_urdf_errors() {
    for xml in [
        "<robot name='x'><link name='a'>",
        "not xml at all",
        "",
        "<robot><link name='a'/><joint name='j' type='fixed'><parent/></joint></robot>",
    ] {
        assert!(matches!(Model::from_urdf_str(xml), Err(Error::Urdf(_) | Error::Model { .. })), "{xml:?} should fail");
    }
}

#[test]
fn a_missing_or_unreadable_file_is_an_io_error_and_bad_text_a_urdf_error() {
    match Model::from_urdf_file("/nonexistent/robot.urdf") {
        Err(e @ Error::Io { .. }) => {
            assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");
            let Error::Io { path, source } = e else { unreachable!() };
            assert_eq!(path, std::path::Path::new("/nonexistent/robot.urdf"));
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected an I/O error, got {other:?}"),
    }
    // A directory exists but cannot be read as a file.
    assert!(matches!(Model::from_urdf_file(env!("CARGO_MANIFEST_DIR")), Err(Error::Io { .. })));
    // A readable file that is not a URDF is a parse error, not an I/O error.
    let dir = std::env::temp_dir().join(format!("mikp-urdf-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in
        [("truncated.urdf", &b"<robot name='x'><link name='a'>"[..]), ("latin1.urdf", &b"<robot name='\xe9'/>"[..])]
    {
        let file = dir.join(name);
        std::fs::write(&file, bytes).unwrap();
        assert!(matches!(Model::from_urdf_file(&file), Err(Error::Urdf(_))), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unsupported_joint_types_name_the_joint() {
    for kind in ["planar", "floating"] {
        let (element, reason) =
            model_error(&robot(&format!("{}{}{}", link("a"), link("b"), joint("j1", kind, "a", "b"))));
        assert_eq!(element, "joint 'j1'");
        assert!(reason.contains(kind) && reason.contains("not supported"), "{reason}");
    }
}

#[test]
fn duplicate_names_are_errors() {
    let (element, reason) = model_error(&robot(&format!("{}{}", link("a"), link("a"))));
    assert_eq!((element.as_str(), reason.as_str()), ("link 'a'", "duplicate link name"));
    let (element, reason) = model_error(&robot(&format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("j", "revolute", "a", "b"),
        joint("j", "revolute", "b", "c")
    )));
    assert_eq!((element.as_str(), reason.as_str()), ("joint 'j'", "duplicate joint name"));
}

#[test]
fn missing_links_and_cycles_are_errors() {
    let (element, reason) = model_error(&robot(&format!("{}{}", link("a"), joint("j", "revolute", "a", "ghost"))));
    assert_eq!(element, "joint 'j'");
    assert!(reason.contains("child link 'ghost' does not exist"), "{reason}");
    let (_, reason) = model_error(&robot(&format!("{}{}", link("a"), joint("j", "revolute", "ghost", "a"))));
    assert!(reason.contains("parent link 'ghost'"), "{reason}");
    // a -> b -> a: no root.
    let (_, reason) = model_error(&robot(&format!(
        "{}{}{}{}",
        link("a"),
        link("b"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "a")
    )));
    assert!(reason.contains("cycle"), "{reason}");
    // root -> a -> b -> c, and c -> a again: a has two parents.
    let body = format!(
        "{}{}{}{}{}{}{}{}",
        link("root"),
        link("a"),
        link("b"),
        link("c"),
        joint("j0", "revolute", "root", "a"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "c"),
        joint("j3", "revolute", "c", "a")
    );
    let (element, reason) = model_error(&robot(&body));
    assert_eq!(element, "joint 'j3'");
    assert!(reason.contains("loop"), "{reason}");
    // Two separate trees.
    let (_, reason) = model_error(&robot(&format!("{}{}", link("a"), link("b"))));
    assert!(reason.contains("several root links"), "{reason}");
}

#[test]
fn bad_limits_masses_and_inertias_are_errors() {
    let xml = robot(&format!(
        r#"{}{}<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="2" upper="1" effort="1" velocity="1"/></joint>"#,
        link("a"),
        link("b")
    ));
    let (element, reason) = model_error(&xml);
    assert_eq!(element, "joint 'j'");
    assert!(reason.contains("lower limit 2 is above upper limit 1"), "{reason}");
    let neg = robot(&format!(r#"<link name="heavy"><inertial><mass value="-1"/>{INERTIA}</inertial></link>"#));
    let (element, reason) = model_error(&neg);
    assert_eq!(element, "link 'heavy'");
    assert!(reason.contains("negative mass"), "{reason}");
    let odd =
        |inertia: &str| robot(&format!(r#"<link name="odd"><inertial><mass value="1"/>{inertia}</inertial></link>"#));
    let (element, reason) = model_error(&odd(r#"<inertia ixx="nan" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#));
    assert_eq!(element, "link 'odd'");
    assert!(reason.contains("inertia is not finite"), "{reason}");
    let mass = robot(&format!(r#"<link name="odd"><inertial><mass value="inf"/>{INERTIA}</inertial></link>"#));
    assert_eq!(model_error(&mass), ("link 'odd'".into(), "mass is not finite (inf)".into()));
    // A non-physical tensor does not break what mikp computes: it loads, with a warning naming
    // the link (TIAGo's antenna links have a slightly negative principal moment).
    for inertia in [
        r#"<inertia ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#, // not positive
        r#"<inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>"#,  // indefinite
    ] {
        let model = Model::from_urdf_str(&odd(inertia)).unwrap();
        assert_eq!(model.warnings().len(), 1, "{inertia}");
        assert!(model.warnings()[0].starts_with("link 'odd': inertia tensor is not positive semi-definite"));
        assert_eq!(model.total_mass(), 1.0);
    }
    let skew = vec![Link::new(
        "odd",
        Inertial {
            inertia: Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            ..Inertial::point(1.0, Vector3::zeros())
        },
    )];
    let model = Model::new("skew", skew, vec![]).unwrap();
    assert_eq!(
        model.warnings(),
        [
            "link 'odd': inertia tensor is not symmetric; mikp does not use the tensor (kinematics and the CoM need only the mass)"
        ]
    );
    // Real CAD exports break the triangle inequality; such files load (as in Pinocchio).
    let lopsided = robot(
        r#"<link name="cad"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>"#,
    );
    assert!(Model::from_urdf_str(&lopsided).unwrap().warnings().is_empty());
    let zero_axis = robot(&format!(
        r#"{}{}<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        link("a"),
        link("b")
    ));
    assert_eq!(model_error(&zero_axis), ("joint 'j'".into(), "axis is zero".into()));
}

#[test]
fn zero_mass_is_a_massless_link_and_unknown_names_suggest_matches() {
    let xml = robot(&format!(r#"<link name="ghost_link"><inertial><mass value="0"/>{INERTIA}</inertial></link>"#));
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.total_mass(), 0.0);
    assert_eq!(model.dof(), 0);
    match model.link_id("ghost_lnk") {
        Err(Error::UnknownLink { name, suggestions }) => {
            assert_eq!(name, "ghost_lnk");
            assert_eq!(suggestions, ["ghost_link"]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_revolute_or_prismatic_joint_without_limit_is_refused_like_urdfdom() {
    for kind in ["revolute", "prismatic"] {
        let xml = robot(&format!(
            r#"{}{}<joint name="free" type="{kind}"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
            <transmission name="t"><joint name="free"><limit/></joint></transmission>"#,
            link("a"),
            link("b")
        ));
        let (element, reason) = model_error(&xml);
        assert_eq!(element, "joint 'free'", "{kind}");
        assert!(reason.contains("<limit>"), "{reason}");
    }
    // Continuous and fixed joints need none; an explicit zero range is a locked joint.
    let xml = robot(&format!(
        r#"{}{}{}<joint name="spin" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
        <joint name="locked" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><limit lower="0" upper="0" velocity="1"/></joint>"#,
        link("a"),
        link("b"),
        link("c")
    ));
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.joint_names(), ["spin", "locked"]);
    assert_eq!((model.lower()[1], model.upper()[1]), (0.0, 0.0));
}

#[test]
fn negative_or_nan_velocity_and_effort_are_refused_naming_the_attribute() {
    for (attrs, what) in [
        (r#"velocity="-2" effort="1""#, "velocity limit -2 is negative"),
        (r#"velocity="1" effort="-5""#, "effort limit -5 is negative"),
        (r#"velocity="nan" effort="1""#, "velocity limit is NaN"),
        (r#"velocity="1" effort="nan""#, "effort limit is NaN"),
    ] {
        let xml = robot(&format!(
            r#"{}{}<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" {attrs}/></joint>"#,
            link("a"),
            link("b")
        ));
        let (element, reason) = model_error(&xml);
        assert_eq!(element, "joint 'j'");
        assert_eq!(reason, what);
    }
    // Zero means unknown, as in real files.
    let xml = robot(&format!(
        r#"{}{}<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="0" effort="0"/></joint>"#,
        link("a"),
        link("b")
    ));
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.velocity_limits(), [f64::INFINITY]);
    assert_eq!(model.joints()[0].limits.effort, f64::INFINITY);
}

/// A revolute `lead` in [-1, 1] and a prismatic follower `slide` in [0, 0.1] that mimics it.
fn mimic_robot(multiplier: f64, offset: f64) -> String {
    robot(&format!(
        r#"{}{}{}<joint name="lead" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
        <joint name="slide" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" velocity="1"/>
        <mimic joint="lead" multiplier="{multiplier}" offset="{offset}"/></joint>"#,
        link("a"),
        link("b"),
        link("c")
    ))
}

#[test]
fn a_mimic_followers_limits_bound_its_leader() {
    for (multiplier, offset, lower, upper) in
        [(1.0, 0.0, 0.0, 0.1), (-2.0, 0.05, -0.025, 0.025), (0.5, -0.2, 0.4, 0.6), (10.0, 0.0, 0.0, 0.01)]
    {
        let model = Model::from_urdf_str(&mimic_robot(multiplier, offset)).unwrap();
        assert!(
            (model.lower()[0] - lower).abs() < 1e-15 && (model.upper()[0] - upper).abs() < 1e-15,
            "{multiplier} {offset}: [{}, {}]",
            model.lower()[0],
            model.upper()[0]
        );
        let lead = &model.joints()[model.joint_id("lead").unwrap()];
        assert_eq!((lead.limits.lower, lead.limits.upper), (model.lower()[0], model.upper()[0]));
        assert_eq!(model.warnings().len(), 1);
        let w = &model.warnings()[0];
        assert!(w.starts_with("joint 'lead': limits [-1, 1] narrowed to") && w.contains("joint 'slide'"), "{w}");
        // Every configuration within the limits keeps the follower within its own.
        let slide = &model.joints()[model.joint_id("slide").unwrap()];
        for t in 0..=10 {
            let q = lower + (upper - lower) * f64::from(t) / 10.0;
            let v = slide.value(&[q]);
            assert!((-1e-15..=0.1 + 1e-15).contains(&v), "{multiplier} {offset}: q {q} gives {v}");
        }
    }
    // A follower whose range holds the leader's whole range narrows nothing and says nothing.
    let model = Model::from_urdf_str(&mimic_robot(0.01, 0.05)).unwrap();
    assert_eq!((model.lower()[0], model.upper()[0]), (-1.0, 1.0));
    assert!(model.warnings().is_empty());
    // Zero multiplier: a constant follower, fine within its limits, an error outside them.
    assert!(Model::from_urdf_str(&mimic_robot(0.0, 0.05)).unwrap().warnings().is_empty());
    let (element, reason) = model_error(&mimic_robot(0.0, 0.2));
    assert_eq!(element, "joint 'slide'");
    assert!(reason.contains("outside its limits [0, 0.1]"), "{reason}");
    // No leader value keeps the follower within its limits.
    let (element, reason) = model_error(&mimic_robot(1.0, 5.0));
    assert_eq!(element, "joint 'slide'");
    assert!(reason.contains("need lead in [-5, -4.9]"), "{reason}");
    // A sub-model cut from such a robot keeps the narrowed limits.
    let model = Model::from_urdf_str(&mimic_robot(1.0, 0.0)).unwrap();
    let chain = model.chain("a", "c").unwrap();
    assert_eq!((chain.lower()[0], chain.upper()[0]), (0.0, 0.1));
    assert!(mikp_core::models::nao().warnings().is_empty());
}

#[test]
fn joint_values_beyond_the_representable_are_refused_and_fk_stays_finite() {
    let one = |kind: &str, lower: &str, upper: &str| {
        robot(&format!(
            r#"{}{}<joint name="j" type="{kind}"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="{lower}" upper="{upper}" velocity="1"/></joint>"#,
            link("a"),
            link("b")
        ))
    };
    for kind in ["revolute", "prismatic"] {
        let (element, reason) = model_error(&one(kind, "-1e300", "1e300"));
        assert_eq!(element, "joint 'j'");
        assert_eq!(reason, "lower limit -1e300 is beyond ±1e100, the largest joint value mikp represents");
        assert!(model_error(&one(kind, "0", "1e101")).1.starts_with("upper limit 1e101"));
        // Gazebo's "unlimited" rotors (iris in example-robot-data) and the bound itself load.
        for (lower, upper) in [("-1e16", "1e16"), ("-1e100", "1e100")] {
            let model = Model::from_urdf_str(&one(kind, lower, upper)).unwrap();
            let mut data = mikp_core::KinematicsData::new(&model);
            for q in [1e100, -1e100, 1.3e154 / 1e60, 3.0] {
                data.update(&model, &[q], &mikp_core::math::Pose::identity()).unwrap();
                let p = data.link_pose(model.link_id("b").unwrap());
                assert!(
                    p.translation.vector.iter().chain(p.rotation.coords.iter()).all(|v| v.is_finite()),
                    "{kind} {q}"
                );
                assert!(data.com(&model).unwrap().coords.iter().all(|v| v.is_finite()));
            }
            // Beyond the bound, q is refused instead of giving NaN.
            for q in [1.3e154, -1e101] {
                match data.update(&model, &[q], &mikp_core::math::Pose::identity()) {
                    Err(e @ Error::BadArgument { .. }) => {
                        let m = e.to_string();
                        assert!(m.contains("joint 'j'") && m.contains("beyond ±1e100"), "{m}")
                    }
                    other => panic!("{kind} {q}: expected an error, got {other:?}"),
                }
            }
        }
    }
    // A continuous joint keeps infinite limits but the same bound on its values.
    let model = Model::from_urdf_str(&one("continuous", "0", "0")).unwrap();
    assert_eq!((model.lower()[0], model.upper()[0]), (f64::NEG_INFINITY, f64::INFINITY));
    assert!(model.check_configuration(&[1e100]).is_ok() && model.check_configuration(&[1e150]).is_err());
    // A mimic follower's value counts: a huge multiplier narrows what its leader represents
    // (the limits stay infinite, the follower has none of its own), a huge offset is refused.
    let mimic = |multiplier: &str, offset: &str| {
        robot(&format!(
            r#"{}{}{}<joint name="lead" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
            <joint name="spin" type="continuous"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><mimic joint="lead" multiplier="{multiplier}" offset="{offset}"/></joint>"#,
            link("a"),
            link("b"),
            link("c")
        ))
    };
    let model = Model::from_urdf_str(&mimic("1e200", "0")).unwrap();
    assert_eq!((model.lower()[0], model.upper()[0]), (f64::NEG_INFINITY, f64::INFINITY));
    let (lo, hi) = model.representable()[0];
    assert!((hi - 1e-100).abs() < 1e-112 && (lo + 1e-100).abs() < 1e-112, "{lo} {hi}");
    assert!(model.warnings().is_empty());
    // Solves clamp into it: restarts drawn in [-pi, pi] end inside, with a finite residual.
    let target = mikp_core::problem::Target::position("c", Vector3::new(0.0, 0.0, 1.0));
    let opts = mikp_core::problem::SolveOptions { restarts: 3, ..Default::default() };
    let sol = mikp_core::problem::Spec::new(vec![target]).q0(vec![0.0]).options(opts).solve(&model).unwrap();
    assert!(sol.q[0].abs() <= 1e-100 && sol.residual.is_finite(), "{:?}", sol.q);
    assert!(model.check_configuration(&[1e-101]).is_ok());
    assert!(
        matches!(model.check_configuration(&[1.0]), Err(e @ Error::BadArgument { .. }) if e.to_string().contains("joint 'lead'"))
    );
    let (element, reason) = model_error(&mimic("1", "1e101"));
    assert_eq!(element, "joint 'spin'");
    assert!(reason.starts_with("mimic offset 1e101 is beyond"), "{reason}");
}
