//! Forward kinematics, Jacobians and the centre of mass against finite differences and
//! hand-computed values.

mod common;

use common::{
    Rng, assert_close_columns, assert_com_jacobian_matches_fd, assert_link_jacobians_match_fd, fd_columns, fk,
};
use mikp_core::math::Pose;
use mikp_core::{KinematicsData, Model, models};
use nalgebra::{Matrix6xX, Point3, Vector3};

fn test_arm() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/test_arm.urdf")).unwrap()
}

fn models_under_test() -> Vec<Model> {
    vec![models::nao(), models::nao_independent_hips(), test_arm()]
}

#[test]
fn link_jacobians_match_finite_differences() {
    let mut rng = Rng::new(1);
    for model in models_under_test() {
        for _ in 0..5 {
            let q = rng.configuration(&model);
            let base = rng.pose();
            let point = Point3::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
            assert_link_jacobians_match_fd(&model, &q, &base, &point);
        }
    }
}

#[test]
fn relative_jacobian_matches_finite_differences_and_is_zero_off_path() {
    let mut rng = Rng::new(2);
    let model = models::nao();
    let pairs = [("l_sole", "r_gripper"), ("r_sole", "l_sole"), ("LBicep", "l_gripper"), ("Head", "r_sole")];
    for _ in 0..5 {
        let q = rng.configuration(&model);
        let base = rng.pose();
        let data = fk(&model, &q, &base);
        for (support, target) in pairs {
            let (s, t) = (model.link_id(support).unwrap(), model.link_id(target).unwrap());
            let point = Point3::new(0.01, -0.02, 0.03);
            let mut j = Matrix6xX::zeros(model.dof());
            data.relative_jacobian_into(&model, s, t, &point, &mut j);
            // FD of the target point and orientation seen from the support frame, then
            // rotated into world axes at q.
            let rs = data.link_poses[s].rotation;
            let fd = fd_columns(&model, &q, |q| {
                let d = fk(&model, q, &base);
                let rel = d.link_poses[s].inverse() * d.link_poses[t];
                (rel * point, *rel.rotation.to_rotation_matrix().matrix())
            });
            let fd: Vec<[f64; 6]> = fd
                .iter()
                .map(|c| {
                    let v = rs * Vector3::new(c[0], c[1], c[2]);
                    let w = rs * Vector3::new(c[3], c[4], c[5]);
                    [v.x, v.y, v.z, w.x, w.y, w.z]
                })
                .collect();
            assert_close_columns(&format!("relative {support}->{target}"), |r, c| j[(r, c)], &fd, 6);
            // Columns of joints not on the path between the two links are exactly zero.
            let on_path = |link: usize| model.path_from_root(link);
            let (ps, pt) = (on_path(s), on_path(t));
            for (col, &joint) in model.active_joints().iter().enumerate() {
                let mimics: Vec<usize> = model
                    .joints()
                    .iter()
                    .enumerate()
                    .filter(|(_, jj)| jj.column().map(|(c, _)| c) == Some(col))
                    .map(|(i, _)| i)
                    .collect();
                let between = mimics.iter().any(|m| ps.contains(m) != pt.contains(m));
                if !between {
                    assert!(
                        j.column(col).iter().all(|&v| v == 0.0),
                        "{support}->{target}: joint {} off the path has a column",
                        model.joints()[joint].name
                    );
                }
            }
        }
    }
}

#[test]
fn com_and_com_jacobian_match_direct_sum_and_finite_differences() {
    let mut rng = Rng::new(3);
    for model in models_under_test() {
        for _ in 0..5 {
            let q = rng.configuration(&model);
            let base = rng.pose();
            let mut data = fk(&model, &q, &base);
            // Independent sum over links (Eq. 6.14).
            let mut moment = Vector3::zeros();
            for (link, pose) in model.links().iter().zip(&data.link_poses) {
                moment += (pose * Point3::from(link.inertial.com)).coords * link.inertial.mass;
            }
            let expected = moment / model.total_mass();
            let com = data.com(&model).unwrap();
            assert!((com.coords - expected).norm() < 1e-12, "{}: com {com} vs {expected}", model.name());
            assert_com_jacobian_matches_fd(&model, &q, &base);
        }
    }
}

#[test]
fn base_pose_moves_every_link_rigidly() {
    let mut rng = Rng::new(4);
    let model = test_arm();
    let q = rng.configuration(&model);
    let base = rng.pose();
    let at_origin = fk(&model, &q, &Pose::identity());
    let moved = fk(&model, &q, &base);
    for (a, b) in at_origin.link_poses.iter().zip(&moved.link_poses) {
        let expected = base * a;
        assert!((expected.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12);
    }
}

#[test]
fn mimic_joint_follows_its_leader() {
    let model = test_arm();
    assert_eq!(model.dof(), 5, "finger_b_joint is a mimic: not a coordinate");
    assert!(!model.joint_names().contains(&"finger_b_joint"));
    let mut q = model.neutral();
    let a = model.joint_names().iter().position(|n| *n == "finger_a_joint").unwrap();
    let fb = model.link_id("finger_b").unwrap();
    let wrist = model.link_id("wrist").unwrap();
    for value in [0.0, 0.01, 0.02] {
        q[a] = value;
        let d = fk(&model, &q, &Pose::identity());
        let local = d.link_poses[wrist].inverse() * d.link_poses[fb];
        // origin (0.03, -0.01, 0) plus the motion along -y by 1.5 * value + 0.001.
        let expected = Vector3::new(0.03, -0.01 - (1.5 * value + 0.001), 0.0);
        assert!((local.translation.vector - expected).norm() < 1e-12, "{local:?}");
    }
}

#[test]
fn standard_dh_planar_arm_matches_hand_computation() {
    // Two links of length 0.3 and 0.2 rotating about z: x = l1 cos q1 + l2 cos(q1 + q2).
    let model = common::planar(&[0.3, 0.2], 3.0);
    let tip = model.link_id("tip").unwrap();
    for (q1, q2) in [(0.0, 0.0), (0.4, -1.1), (2.0, 0.7)] {
        let d = fk(&model, &[q1, q2], &Pose::identity());
        let p = d.link_poses[tip].translation.vector;
        let expected =
            Vector3::new(0.3 * q1.cos() + 0.2 * (q1 + q2).cos(), 0.3 * q1.sin() + 0.2 * (q1 + q2).sin(), 0.0);
        assert!((p - expected).norm() < 1e-12, "q = ({q1}, {q2}): {p} vs {expected}");
    }
}

#[test]
fn kinematics_data_is_reusable_across_models_and_configurations() {
    let nao = models::nao();
    let arm = test_arm();
    let mut data = KinematicsData::new(&nao);
    let mut rng = Rng::new(5);
    let q = rng.configuration(&arm);
    data.update(&arm, &q, &Pose::identity()).unwrap();
    let fresh = fk(&arm, &q, &Pose::identity());
    assert_eq!(data.link_poses.len(), arm.links().len());
    for (a, b) in data.link_poses.iter().zip(&fresh.link_poses) {
        assert_eq!(a, b);
    }
}

#[test]
fn chain_reproduces_the_full_model_along_its_path() {
    let mut rng = Rng::new(6);
    let nao = models::nao();
    let leg = nao.chain("torso", "r_sole").unwrap();
    // RHipYawPitch's leader is not on the right-leg path: it becomes independent.
    assert_eq!(leg.joint_names(), ["RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"]);
    let q = rng.configuration(&nao);
    let full = fk(&nao, &q, &Pose::identity());
    let names = nao.joint_names();
    let leader = names.iter().position(|n| *n == "LHipYawPitch").unwrap();
    let q_leg: Vec<f64> = leg
        .joint_names()
        .iter()
        .map(|n| if *n == "RHipYawPitch" { q[leader] } else { q[names.iter().position(|m| m == n).unwrap()] })
        .collect();
    let sub = fk(&leg, &q_leg, &Pose::identity());
    let (a, b) = (full.link_poses[nao.link_id("r_sole").unwrap()], sub.link_poses[leg.link_id("r_sole").unwrap()]);
    assert!((a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12);
    // A sub-chain rooted below the torso sits at the origin.
    let fore = nao.chain("LBicep", "l_gripper").unwrap();
    assert_eq!(fore.dof(), 3);
    assert!(nao.chain("l_gripper", "torso").is_err(), "a chain must run downwards");
}

#[test]
fn bad_configurations_are_errors() {
    let model = test_arm();
    let mut data = KinematicsData::new(&model);
    assert!(matches!(
        data.update(&model, &[0.0; 3], &Pose::identity()),
        Err(mikp_core::Error::DimensionMismatch { .. })
    ));
    let q = [0.0, f64::NAN, 0.0, 0.0, 0.0];
    assert!(matches!(data.update(&model, &q, &Pose::identity()), Err(mikp_core::Error::NonFinite { .. })));
}

#[test]
fn path_update_matches_the_full_pass_on_its_path() {
    let mut rng = Rng::new(8);
    for model in models_under_test() {
        let q = rng.configuration(&model);
        let base = rng.pose();
        let full = fk(&model, &q, &base);
        for link in 0..model.links().len() {
            let mut data = KinematicsData::new(&model);
            data.update_path_unchecked(&model, &q, &base, link);
            assert_eq!(data.link_poses[link], full.link_poses[link], "{}", model.links()[link].name);
            let mut a = Matrix6xX::zeros(model.dof());
            let mut b = Matrix6xX::zeros(model.dof());
            data.jacobian_into(&model, link, &Point3::new(0.1, 0.0, 0.0), &mut a);
            full.jacobian_into(&model, link, &Point3::new(0.1, 0.0, 0.0), &mut b);
            assert_eq!(a, b);
        }
    }
}

/// A foot (0.2 x 0.1 m box) at the origin and, on a revolute joint, a leg whose two links carry
/// `mass` each at `x` metres.
fn heavy_legged(mass: f64, x: f64) -> String {
    let heavy = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{x} 0 0.3"/><mass value="{mass}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#
        )
    };
    format!(
        r#"<robot name="heavy"><link name="foot"><collision><geometry><box size="0.2 0.1 0.02"/></geometry></collision></link>{}{}
        <joint name="ankle" type="revolute"><parent link="foot"/><child link="leg"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1"/></joint>
        <joint name="weld" type="fixed"><parent link="leg"/><child link="load"/></joint></robot>"#,
        heavy("leg"),
        heavy("load")
    )
}

#[test]
fn huge_masses_give_the_true_com_or_a_model_error_never_a_silent_wrong_one() {
    // Two links of 1e308 kg: the total is not a number; refused, naming the robot.
    match Model::from_urdf_str(&heavy_legged(1e308, 0.5)) {
        Err(mikp_core::Error::Model { element, reason }) => {
            assert_eq!(element, "robot");
            assert!(reason.contains("masses sum"), "{reason}");
        }
        other => panic!("expected a model error, got {other:?}"),
    }
    // 1e300 kg at 1e10 m: mass times position overflows unless the sums are scaled.
    for (mass, x) in [(1e300, 1e10), (1e300, 0.5), (1e-300, 0.5), (3.0, 0.5)] {
        let model = Model::from_urdf_str(&heavy_legged(mass, x)).unwrap();
        let q = [0.0];
        let mut data = KinematicsData::new(&model);
        data.update(&model, &q, &Pose::identity()).unwrap();
        let com = data.com(&model).unwrap();
        assert!((com - Point3::new(x, 0.0, 0.3)).norm() <= 1e-12 * x, "{mass} kg at {x} m: {com:?}");
        let batch = mikp_core::kinematics::com_batch(&model, &q, &Pose::identity()).unwrap();
        assert_eq!(batch, [com.x, com.y, com.z]);
        let mut jac = nalgebra::Matrix3xX::zeros(1);
        data.com_jacobian_into(&model, &mut jac);
        // About y at the origin: d(com)/dq = y x com = (0.3, 0, -x).
        assert!((jac.column(0) - Vector3::new(0.3, 0.0, -x)).norm() <= 1e-9 * x, "{jac}");
        let report = mikp_core::stability::analyse(
            &model,
            &q,
            &Pose::identity(),
            &[mikp_core::problem::Support::new("foot")],
            -Vector3::z(),
        )
        .unwrap();
        assert!((report.margin + (x - 0.1)).abs() < 1e-9 * x, "{mass} kg: margin {}", report.margin);
        assert!(!report.stable);
    }
}

/// The batches, into a new vector and into the caller's buffer, give every configuration
/// exactly what one `update` + `jacobian_into` / `com` gives; a buffer of the wrong length is a
/// `DimensionMismatch`, not a panic.
#[test]
fn batches_into_buffers_equal_the_lone_calls() {
    use mikp_core::kinematics::{
        com_batch, com_batch_into, jacobian_batch, jacobian_batch_into, link_pose_batch, link_pose_batch_into,
        row_major_mut,
    };
    let mut rng = Rng::new(7);
    for model in models_under_test() {
        let (dof, tip) = (model.dof(), model.links().len() - 1);
        let base = rng.pose();
        let offset = rng.pose();
        let point = Point3::from(offset.translation.vector);
        let qs: Vec<f64> = (0..37).flat_map(|_| rng.configuration(&model)).collect();
        let poses = link_pose_batch(&model, &qs, &base, tip, &offset).unwrap();
        let jacs = jacobian_batch(&model, &qs, &base, tip, &point).unwrap();
        let coms = com_batch(&model, &qs, &base).unwrap();
        let (mut p2, mut j2, mut c2) = (vec![0.0; poses.len()], vec![0.0; jacs.len()], vec![0.0; coms.len()]);
        link_pose_batch_into(&model, &qs, &base, tip, &offset, &mut p2).unwrap();
        jacobian_batch_into(&model, &qs, &base, tip, &point, &mut j2).unwrap();
        com_batch_into(&model, &qs, &base, &mut c2).unwrap();
        assert_eq!((&poses, &jacs, &coms), (&p2, &j2, &c2));
        let mut data = KinematicsData::new(&model);
        for (i, q) in qs.chunks(dof).enumerate() {
            data.update(&model, q, &base).unwrap();
            let pose = mikp_core::math::pose_to_row_major(&(data.link_poses[tip] * offset));
            assert_eq!(&poses[16 * i..16 * (i + 1)], &pose[..]);
            let mut jac = Matrix6xX::zeros(dof);
            data.jacobian_into(&model, tip, &point, &mut jac);
            let mut row_major = vec![f64::NAN; 6 * dof];
            data.jacobian_into(&model, tip, &point, &mut row_major_mut(&mut row_major, nalgebra::U6, dof));
            assert_eq!(row_major, jac.transpose().as_slice());
            assert_eq!(&jacs[6 * dof * i..6 * dof * (i + 1)], &row_major[..]);
            let c = data.com(&model).unwrap();
            assert_eq!(&coms[3 * i..3 * (i + 1)], &[c.x, c.y, c.z]);
        }
        let err = com_batch_into(&model, &qs, &base, &mut vec![0.0; coms.len() - 1]).unwrap_err();
        assert!(matches!(err, mikp_core::Error::DimensionMismatch { ref what, .. } if what == "out"), "{err}");
    }
}

/// `Joint::placement` (what forward kinematics composes) is `origin * motion(value)`, and a
/// revolute motion is the rotation by `value` about the axis, for every joint kind.
#[test]
fn joint_placement_is_origin_times_motion() {
    let mut rng = Rng::new(3);
    for model in models_under_test() {
        for joint in model.joints() {
            let value = rng.range(-3.0, 3.0);
            let expected = joint.origin * joint.motion(value);
            let got = joint.placement(value);
            assert!((got.to_homogeneous() - expected.to_homogeneous()).abs().max() < 1e-14, "{}", joint.name);
            if matches!(joint.kind, mikp_core::model::JointKind::Revolute | mikp_core::model::JointKind::Continuous) {
                let rotation = Pose::rotation(joint.axis.into_inner() * value);
                assert!((joint.motion(value).to_homogeneous() - rotation.to_homogeneous()).abs().max() < 1e-14);
            }
        }
    }
}
