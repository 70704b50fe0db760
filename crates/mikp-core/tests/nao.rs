//! The built-in NAO against its published geometry: an independent URDF-style description
//! written from the Aldebaran / ros-naoqi numbers (`tests/data/nao_reference.urdf`).

mod common;

use common::{Rng, fk};
use mikp_core::math::Pose;
use mikp_core::models::{self, NaoDimensions as D};
use mikp_core::{Model, model::Coordinate};
use nalgebra::{Matrix3, Vector3};

fn reference() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/nao_reference.urdf")).unwrap()
}

const JOINTS: [&str; 24] = [
    "HeadYaw",
    "HeadPitch",
    "LShoulderPitch",
    "LShoulderRoll",
    "LElbowYaw",
    "LElbowRoll",
    "LWristYaw",
    "RShoulderPitch",
    "RShoulderRoll",
    "RElbowYaw",
    "RElbowRoll",
    "RWristYaw",
    "LHipYawPitch",
    "LHipRoll",
    "LHipPitch",
    "LKneePitch",
    "LAnklePitch",
    "LAnkleRoll",
    "RHipYawPitch",
    "RHipRoll",
    "RHipPitch",
    "RKneePitch",
    "RAnklePitch",
    "RAnkleRoll",
];

const LINKS: [&str; 29] = [
    "torso",
    "Neck",
    "Head",
    "LShoulder",
    "LBicep",
    "LElbow",
    "LForeArm",
    "l_wrist",
    "l_gripper",
    "RShoulder",
    "RBicep",
    "RElbow",
    "RForeArm",
    "r_wrist",
    "r_gripper",
    "LPelvis",
    "LHip",
    "LThigh",
    "LTibia",
    "LAnklePitch",
    "l_ankle",
    "l_sole",
    "RPelvis",
    "RHip",
    "RThigh",
    "RTibia",
    "RAnklePitch",
    "r_ankle",
    "r_sole",
];

#[test]
fn joints_links_and_coupling() {
    let independent = models::nao_independent_hips();
    assert_eq!(independent.joint_names(), JOINTS);
    let coupled = models::nao();
    let expected: Vec<&str> = JOINTS.iter().copied().filter(|j| *j != "RHipYawPitch").collect();
    assert_eq!(coupled.joint_names(), expected);
    let mut names: Vec<&str> = coupled.links().iter().map(|l| l.name.as_str()).collect();
    names.sort();
    let mut want = LINKS.to_vec();
    want.sort();
    assert_eq!(names, want);
    let r = &coupled.joints()[coupled.joint_id("RHipYawPitch").unwrap()];
    let leader = coupled.joint_names().iter().position(|n| *n == "LHipYawPitch").unwrap();
    assert_eq!(r.coordinate, Coordinate::Mimic { index: leader, multiplier: 1.0, offset: 0.0 });
}

#[test]
fn limits_and_masses_match_the_reference() {
    let nao = models::nao_independent_hips();
    let reference = reference();
    for (name, (lo, hi)) in nao.joint_names().iter().zip(nao.lower().iter().zip(nao.upper())) {
        let j = &reference.joints()[reference.joint_id(name).unwrap()];
        assert_eq!((*lo, *hi), (j.limits.lower, j.limits.upper), "{name}");
        let mine = &nao.joints()[nao.joint_id(name).unwrap()];
        assert_eq!(mine.limits.velocity, j.limits.velocity, "{name}");
    }
    // Aldebaran V5: 25 solids summing to 5.30535 kg (the hands' mass is in l_wrist/r_wrist).
    assert!((nao.total_mass() - 5.30535).abs() < 1e-9, "{}", nao.total_mass());
    assert!((nao.total_mass() - reference.total_mass()).abs() < 1e-12);
}

#[test]
fn every_link_matches_the_published_geometry_at_random_postures() {
    let nao = models::nao_independent_hips();
    let reference = reference();
    let mut rng = Rng::new(11);
    for trial in 0..50 {
        let q = if trial == 0 { vec![0.0; nao.dof()] } else { rng.configuration(&nao) };
        // The reference has the same joint order (depth-first, same chains).
        assert_eq!(nao.joint_names(), reference.joint_names());
        let (a, b) = (fk(&nao, &q, &Pose::identity()), fk(&reference, &q, &Pose::identity()));
        for link in LINKS {
            let (pa, pb) = (a.link_poses[nao.link_id(link).unwrap()], b.link_poses[reference.link_id(link).unwrap()]);
            let err = (pa.to_homogeneous() - pb.to_homogeneous()).abs().max();
            assert!(
                err < 1e-9,
                "posture {trial}, link {link}: D-H model differs from the published geometry by {err:.3e}"
            );
        }
        let (mut a, mut b) = (a, b);
        let (ca, cb) = (a.com(&nao).unwrap(), b.com(&reference).unwrap());
        assert!((ca - cb).norm() < 1e-12, "posture {trial}: CoM {ca} vs {cb}");
    }
}

#[test]
fn zero_posture_is_straight_legs_flat_feet_arms_forward() {
    let nao = models::nao();
    let data = fk(&nao, &vec![0.0; nao.dof()], &Pose::identity());
    let pos = |l: &str| data.link_poses[nao.link_id(l).unwrap()].translation.vector;
    let rot = |l: &str| *data.link_poses[nao.link_id(l).unwrap()].rotation.to_rotation_matrix().matrix();
    for (side, y) in [("L", D::HIP_OFFSET_Y), ("R", -D::HIP_OFFSET_Y)] {
        let s = side.to_lowercase();
        // Legs straight and vertical below the hips.
        let hip = pos(&format!("{side}Thigh"));
        assert!((hip - Vector3::new(0.0, y, -D::HIP_OFFSET_Z)).norm() < 1e-12);
        let knee = pos(&format!("{side}Tibia"));
        assert!((knee - hip - Vector3::new(0.0, 0.0, -D::THIGH_LENGTH)).norm() < 1e-12);
        let ankle = pos(&format!("{s}_ankle"));
        assert!((ankle - knee - Vector3::new(0.0, 0.0, -D::TIBIA_LENGTH)).norm() < 1e-12);
        // Flat feet: the sole frame is level, FootHeight below the ankle.
        let sole = pos(&format!("{s}_sole"));
        assert!((sole - ankle - Vector3::new(0.0, 0.0, -D::FOOT_HEIGHT)).norm() < 1e-12);
        assert!((rot(&format!("{s}_sole")) - Matrix3::identity()).abs().max() < 1e-12);
        // Arms forward: elbow ElbowOffsetY out and UpperArmLength ahead of the shoulder, wrist
        // LowerArmLength further, gripper HandOffsetX ahead and HandOffsetZ below the wrist.
        let sign = if side == "L" { 1.0 } else { -1.0 };
        let shoulder = pos(&format!("{side}Shoulder"));
        assert!((shoulder - Vector3::new(0.0, sign * D::SHOULDER_OFFSET_Y, D::SHOULDER_OFFSET_Z)).norm() < 1e-12);
        let elbow = pos(&format!("{side}Elbow"));
        assert!((elbow - shoulder - Vector3::new(D::UPPER_ARM_LENGTH, sign * D::ELBOW_OFFSET_Y, 0.0)).norm() < 1e-12);
        let wrist = pos(&format!("{s}_wrist"));
        assert!((wrist - elbow - Vector3::new(D::LOWER_ARM_LENGTH, 0.0, 0.0)).norm() < 1e-12);
        let gripper = pos(&format!("{s}_gripper"));
        assert!((gripper - wrist - Vector3::new(D::HAND_OFFSET_X, 0.0, -D::HAND_OFFSET_Z)).norm() < 1e-12);
        assert!((rot(&format!("{s}_gripper")) - Matrix3::identity()).abs().max() < 1e-12);
    }
    assert!((pos("Neck") - Vector3::new(0.0, 0.0, D::NECK_OFFSET_Z)).norm() < 1e-12);
}

#[test]
fn soles_carry_mirrored_contact_outlines() {
    let nao = models::nao();
    let left = &nao.links()[nao.link_id("l_sole").unwrap()].contacts;
    let right = &nao.links()[nao.link_id("r_sole").unwrap()].contacts;
    assert_eq!(left.len(), 32);
    assert_eq!(left.len(), right.len());
    for (l, r) in left.iter().zip(right) {
        assert_eq!((l.x, -l.y, l.z), (r.x, r.y, r.z));
        assert_eq!(l.z, 0.0, "contacts lie in the sole plane");
    }
    // The outline spans about 155 x 90 mm (HULKs' outline), toes forward.
    let (xmin, xmax) = left.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.x), b.max(p.x)));
    assert!(xmax - xmin > 0.15 && xmax - xmin < 0.16 && xmax > 0.09);
}

/// Aldebaran's names are hints, not second names: `RHand` is unknown but suggests
/// `r_gripper` alone; aliases of missing links or that shadow a link are refused.
#[test]
fn aldebaran_names_suggest_their_links() {
    let nao = models::nao();
    match nao.link_id("RHand") {
        Err(mikp_core::Error::UnknownLink { suggestions, .. }) => assert_eq!(suggestions[0], "r_gripper"),
        other => panic!("RHand resolved: {other:?}"),
    }
    let missing = nao.clone().with_link_aliases([("Hand", "no_such_link")]);
    assert!(matches!(missing, Err(mikp_core::Error::UnknownLink { .. })));
    let shadow = nao.clone().with_link_aliases([("torso", "r_gripper")]);
    assert!(matches!(shadow, Err(mikp_core::Error::BadArgument { .. })));
}

/// Every movable joint's value, the coupled RHipYawPitch included (it follows LHipYawPitch).
#[test]
fn joint_values_fill_in_mimic_joints() {
    let nao = models::nao();
    let mut q = nao.neutral();
    let leader = nao.joint_names().iter().position(|&n| n == "LHipYawPitch").unwrap();
    q[leader] = -0.3;
    let values: std::collections::HashMap<&str, f64> = nao.joint_values(&q).unwrap().into_iter().collect();
    assert_eq!(values.len(), nao.dof() + 1);
    assert_eq!(values["RHipYawPitch"], values["LHipYawPitch"]);
    assert_eq!(values["LHipYawPitch"], -0.3);
    assert!(nao.joint_values(&q[1..]).is_err());
}
