//! Loading URDF: what is accepted, what is skipped, and every error path.

use mikp_core::model::{JointKind, Shape};
use mikp_core::{Error, Model};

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
    for (name, bytes) in [("truncated.urdf", &b"<robot name='x'><link name='a'>"[..]), ("latin1.urdf", &b"<robot name='\xe9'/>"[..])] {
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
    for inertia in [
        r#"<inertia ixx="nan" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#, // not finite
        r#"<inertia ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,  // not positive
        r#"<inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>"#,   // indefinite
    ] {
        let (element, reason) =
            model_error(&robot(&format!(r#"<link name="odd"><inertial><mass value="1"/>{inertia}</inertial></link>"#)));
        assert_eq!(element, "link 'odd'");
        assert!(reason.contains("inertia"), "{reason}");
    }
    // Real CAD exports break the triangle inequality; such files load (as in Pinocchio).
    let lopsided = robot(
        r#"<link name="cad"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>"#,
    );
    assert!(Model::from_urdf_str(&lopsided).is_ok());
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
