//! The built-in NAO H25 (V5 masses, V3.3-and-later link lengths), from the seed's Appendix A.
//!
//! Five D-H chains (Head, LArm, RArm, LLeg, RLeg) hang from the `torso` reference frame (the
//! seed's "zero point"; Aldebaran's Torso frame, 126.5 mm below the HeadYaw axis and 85 mm above
//! the hip joints; x forward, y left, z up). Joints carry Aldebaran's names, links the ros-naoqi
//! URDF names, and every link frame is parallel to the torso frame at the zero posture
//! (Aldebaran's convention for its mass tables).
//!
//! # Degrees of freedom
//! 24 joints: HeadYaw, HeadPitch, five per arm (ShoulderPitch, ShoulderRoll, ElbowYaw,
//! ElbowRoll, WristYaw) and six per leg. The seed's tables have 22 (no wrists); the hands'
//! open/close joints (LHand, RHand) move no frame mikp models and are left out. On the real
//! robot LHipYawPitch and RHipYawPitch share one motor: [`nao`] makes RHipYawPitch a mimic of
//! LHipYawPitch (23 coordinates), [`nao_independent_hips`] keeps both (24, as the seed does).
//!
//! # Corrections to the seed's tables (see SEED-GUIDE)
//! - The tables are read in the modified D-H convention; only that reading reproduces the
//!   published geometry (tested: joint positions and axes against the URDF-style description).
//! - RLeg "Rotation" is garbled ("0, Ry(-pi/2)"); it is `Rz(pi) Ry(-pi/2)` like LLeg's, which
//!   makes the soles flat at the zero posture.
//! - LAnkleRoll/RAnkleRoll rows are misaligned; they are `(0, -pi/2, 0, theta)`.
//! - The seed's arms put ElbowOffsetY into the chain base, which is exact only at zero shoulder
//!   angles. Here it is the `a` of the ElbowYaw row (the common normal between the shoulder-roll
//!   and elbow-yaw axes), with the shoulder-roll offset and elbow-yaw sign adapted, and a
//!   WristYaw row (d = LowerArmLength) is added. The arm "Rotation" becomes `Ry(-pi/2) Rx(-pi/2)`
//!   and the effector is Aldebaran's (HandOffsetX, 0, -HandOffsetZ) in the wrist frame.
//!
//! # Sources (compiled in `shared/data/nao.json`)
//! Link lengths: Aldebaran "H25 - Links - V3.3". Joint ranges: Aldebaran "H25 - Joints" (V5 & V4),
//! legs from rUNSWift bodyV5/V6 and B-Human jointLimits.cfg (they agree to 0.01 deg); velocity
//! and effort limits: ros-naoqi `naoV50_generated_urdf/nao.urdf`. Masses, CoMs and inertias:
//! ros-naoqi NaoH25V50 URDF, equal to B-Human massCalibrationH25V5.cfg. Sole outline: the HULKs
//! `LEFT_SOLE_OUTLINE` (32 points; the right foot mirrored), FootHeight 45.19 mm (Aldebaran V3.3).
//! Collision shapes: capsules along Aldebaran's link lengths with radii from B-Human's
//! simulated NAO (`Config/Scenes/Includes/NaoV6H25.rsi2`), and that scene's torso box, head
//! sphere and foot boxes (see `collision_geometry` and `docs/collision.md`).

use crate::math::{Pose, translation};
use crate::model::dh::{Convention, DhChain, DhEffector, DhRobot, DhRow};
use crate::model::{Geometry, Inertial, Limits, Link, Mimic, Model, Shape};
use nalgebra::{Matrix3, Point3, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// Aldebaran's link dimensions of the NAO H25 V3.3 and later \[m\].
#[derive(Debug, Clone, Copy)]
pub struct NaoDimensions;

impl NaoDimensions {
    /// HeadYaw axis above the torso origin.
    pub const NECK_OFFSET_Z: f64 = 0.1265;
    /// Shoulder joints to the side of the torso origin.
    pub const SHOULDER_OFFSET_Y: f64 = 0.098;
    /// Shoulder joints above the torso origin.
    pub const SHOULDER_OFFSET_Z: f64 = 0.100;
    /// Elbow to the side of the shoulder.
    pub const ELBOW_OFFSET_Y: f64 = 0.015;
    /// Shoulder to elbow.
    pub const UPPER_ARM_LENGTH: f64 = 0.105;
    /// Elbow to wrist.
    pub const LOWER_ARM_LENGTH: f64 = 0.05595;
    /// Arm effector point ahead of the wrist.
    pub const HAND_OFFSET_X: f64 = 0.05775;
    /// Arm effector point below the wrist.
    pub const HAND_OFFSET_Z: f64 = 0.01231;
    /// Hip joints below the torso origin.
    pub const HIP_OFFSET_Z: f64 = 0.085;
    /// Hip joints to the side of the torso origin.
    pub const HIP_OFFSET_Y: f64 = 0.050;
    /// Hip to knee.
    pub const THIGH_LENGTH: f64 = 0.100;
    /// Knee to ankle.
    pub const TIBIA_LENGTH: f64 = 0.1029;
    /// Sole below the ankle.
    pub const FOOT_HEIGHT: f64 = 0.04519;
}

struct JointData {
    name: &'static str,
    lower: f64,
    upper: f64,
    velocity: f64,
    effort: f64,
}

struct MassData {
    link: &'static str,
    mass: f64,
    com: [f64; 3],
    /// ixx, ixy, ixz, iyy, iyz, izz about the CoM [kg m^2].
    inertia: [f64; 6],
}

// Data tables generated from the compiled NAO facts (see the module docs for the sources).
const JOINTS: [JointData; 24] = [
    JointData { name: "HeadYaw", lower: -2.085668, upper: 2.085668, velocity: 8.26797, effort: 1.547 },
    JointData { name: "HeadPitch", lower: -0.671952, upper: 0.514872, velocity: 7.19407, effort: 1.532 },
    JointData { name: "LShoulderPitch", lower: -2.085668, upper: 2.085668, velocity: 8.26797, effort: 1.329 },
    JointData { name: "LShoulderRoll", lower: -0.314159, upper: 1.32645, velocity: 7.19407, effort: 1.7835 },
    JointData { name: "LElbowYaw", lower: -2.085668, upper: 2.085668, velocity: 8.26797, effort: 1.547 },
    JointData { name: "LElbowRoll", lower: -1.544616, upper: -0.034907, velocity: 7.19407, effort: 1.532 },
    JointData { name: "LWristYaw", lower: -1.823869, upper: 1.823869, velocity: 24.6229, effort: 0.4075 },
    JointData { name: "RShoulderPitch", lower: -2.085668, upper: 2.085668, velocity: 8.26797, effort: 1.329 },
    JointData { name: "RShoulderRoll", lower: -1.32645, upper: 0.314159, velocity: 7.19407, effort: 1.783 },
    JointData { name: "RElbowYaw", lower: -2.085668, upper: 2.085668, velocity: 8.26797, effort: 1.547 },
    JointData { name: "RElbowRoll", lower: 0.034907, upper: 1.544616, velocity: 7.19407, effort: 1.532 },
    JointData { name: "RWristYaw", lower: -1.823869, upper: 1.823869, velocity: 24.6229, effort: 0.4075 },
    JointData { name: "LHipYawPitch", lower: -1.145285, upper: 0.740718, velocity: 4.16174, effort: 3.348 },
    JointData { name: "LHipRoll", lower: -0.379435, upper: 0.79046, velocity: 4.16174, effort: 3.348 },
    JointData { name: "LHipPitch", lower: -1.53589, upper: 0.48398, velocity: 6.40239, effort: 3.023 },
    JointData { name: "LKneePitch", lower: -0.092328, upper: 2.112547, velocity: 6.40239, effort: 3.023 },
    JointData { name: "LAnklePitch", lower: -1.189442, upper: 0.922581, velocity: 6.40239, effort: 3.023 },
    JointData { name: "LAnkleRoll", lower: -0.397761, upper: 0.768992, velocity: 4.16174, effort: 3.348 },
    JointData { name: "RHipYawPitch", lower: -1.145285, upper: 0.740718, velocity: 4.16174, effort: 3.348 },
    JointData { name: "RHipRoll", lower: -0.79046, upper: 0.379435, velocity: 4.16174, effort: 3.348 },
    JointData { name: "RHipPitch", lower: -1.53589, upper: 0.48398, velocity: 6.40239, effort: 3.0226 },
    JointData { name: "RKneePitch", lower: -0.102974, upper: 2.120051, velocity: 6.40239, effort: 3.0226 },
    JointData { name: "RAnklePitch", lower: -1.1863, upper: 0.932006, velocity: 6.40239, effort: 3.0226 },
    JointData { name: "RAnkleRoll", lower: -0.768992, upper: 0.397935, velocity: 4.16174, effort: 3.348 },
];
const MASSES: [MassData; 25] = [
    MassData {
        link: "torso",
        mass: 1.04956,
        com: [-0.00413, 0.0, 0.04342],
        inertia: [0.00308361, 1.43116e-05, -3.30211e-05, 0.0028835, -2.70793e-05, 0.0015924],
    },
    MassData {
        link: "Neck",
        mass: 0.07842,
        com: [-1e-05, 0.0, -0.02742],
        inertia: [1.60324e-05, 1.57e-09, 3.16276e-09, 1.70394e-05, -5.295e-08, 5.53372e-06],
    },
    MassData {
        link: "Head",
        mass: 0.60533,
        com: [-0.00112, 0.0, 0.05258],
        inertia: [0.000957766, 8.78814e-06, 5.33702e-06, 0.000816836, -2.99579e-05, 0.000984976],
    },
    MassData {
        link: "RShoulder",
        mass: 0.09304,
        com: [-0.00165, 0.02663, 0.00014],
        inertia: [1.83025e-05, -2.06011e-06, 1.88776e-09, 1.39005e-05, 3.66592e-07, 2.01862e-05],
    },
    MassData {
        link: "RBicep",
        mass: 0.15777,
        com: [0.02455, -0.00563, 0.0033],
        inertia: [0.000103401, 5.48849e-05, -1.32643e-05, 0.00027077, 9.16707e-06, 0.000254529],
    },
    MassData {
        link: "RElbow",
        mass: 0.06483,
        com: [-0.02744, 0.0, -0.00014],
        inertia: [5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05, -1.84e-09, 2.76294e-05],
    },
    MassData {
        link: "RForeArm",
        mass: 0.07761,
        com: [0.02556, -0.00281, 0.00076],
        inertia: [2.47331e-05, -3.2418e-06, 9.06451e-07, 3.84719e-05, -1.38804e-07, 3.59319e-05],
    },
    MassData {
        link: "r_wrist",
        mass: 0.18533,
        com: [0.03434, 0.00088, 0.00308],
        inertia: [6.86477e-05, 1.13165e-05, -2.87254e-06, 0.000135756, 3.68003e-06, 0.000133228],
    },
    MassData {
        link: "LShoulder",
        mass: 0.09304,
        com: [-0.00165, -0.02663, 0.00014],
        inertia: [1.83025e-05, 2.06011e-06, 1.88776e-09, 1.39005e-05, -3.66592e-07, 2.01862e-05],
    },
    MassData {
        link: "LBicep",
        mass: 0.15777,
        com: [0.02455, 0.00563, 0.0033],
        inertia: [8.7181e-05, -2.53381e-05, -1.4213e-05, 0.000274712, 4.71439e-07, 0.000241812],
    },
    MassData {
        link: "LElbow",
        mass: 0.06483,
        com: [-0.02744, 0.0, -0.00014],
        inertia: [5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05, -1.84e-09, 2.76294e-05],
    },
    MassData {
        link: "LForeArm",
        mass: 0.07761,
        com: [0.02556, 0.00281, 0.00076],
        inertia: [2.46746e-05, 3.23152e-06, 1.58221e-06, 3.83837e-05, 1.39194e-07, 3.59708e-05],
    },
    MassData {
        link: "l_wrist",
        mass: 0.18533,
        com: [0.03434, -0.00088, 0.00308],
        inertia: [6.86477e-05, 1.15465e-07, -2.87254e-06, 0.000135756, 2.67539e-06, 0.000133228],
    },
    MassData {
        link: "RPelvis",
        mass: 0.06981,
        com: [-0.00781, 0.01114, 0.02661],
        inertia: [3.18766e-05, -1.07152e-06, -1.77295e-06, 5.18361e-05, -7.00664e-06, 5.39657e-05],
    },
    MassData {
        link: "RHip",
        mass: 0.14053,
        com: [-0.01549, -0.00029, -0.00515],
        inertia: [2.38475e-05, 6.12085e-07, 7.10235e-06, 6.0824e-05, 2.12392e-07, 5.43727e-05],
    },
    MassData {
        link: "RThigh",
        mass: 0.38968,
        com: [0.00138, -0.00221, -0.05373],
        inertia: [0.000510607, -2.02799e-06, 5.69893e-05, 0.0004665, 7.09563e-06, 0.000301333],
    },
    MassData {
        link: "RTibia",
        mass: 0.30142,
        com: [0.00453, -0.00225, -0.04936],
        inertia: [0.000446921, -3.96872e-06, -3.94009e-05, 0.000387711, -5.00034e-06, 0.000183741],
    },
    MassData {
        link: "RAnklePitch",
        mass: 0.13416,
        com: [0.00045, -0.00029, 0.00685],
        inertia: [3.22017e-05, 4.68321e-08, 4.28821e-06, 6.79885e-05, -2.71089e-07, 5.48747e-05],
    },
    MassData {
        link: "r_ankle",
        mass: 0.17184,
        com: [0.02542, -0.0033, -0.03239],
        inertia: [8.71513e-05, -8.53992e-06, -2.35184e-06, 0.000352156, -4.81708e-07, 0.000412125],
    },
    MassData {
        link: "LPelvis",
        mass: 0.06981,
        com: [-0.00781, -0.01114, 0.02661],
        inertia: [2.3407e-05, 1.07922e-06, -1.76003e-06, 4.76355e-05, 2.76058e-06, 4.97021e-05],
    },
    MassData {
        link: "LHip",
        mass: 0.14053,
        com: [-0.01549, 0.00029, -0.00515],
        inertia: [2.38445e-05, -6.53605e-07, 7.12893e-06, 6.08246e-05, -2.14072e-07, 5.43691e-05],
    },
    MassData {
        link: "LThigh",
        mass: 0.38968,
        com: [0.00138, 0.00221, -0.05373],
        inertia: [0.000509844, 2.11296e-06, 5.64129e-05, 0.000465358, -7.91029e-06, 0.000301098],
    },
    MassData {
        link: "LTibia",
        mass: 0.30142,
        com: [0.00453, 0.00225, -0.04936],
        inertia: [0.000446171, 3.70584e-06, -3.09008e-05, 0.000388084, 6.01953e-06, 0.000185516],
    },
    MassData {
        link: "LAnklePitch",
        mass: 0.13416,
        com: [0.00045, 0.00029, 0.00685],
        inertia: [3.22034e-05, -8.83212e-09, 4.27549e-06, 6.7943e-05, 2.84849e-07, 5.48269e-05],
    },
    MassData {
        link: "l_ankle",
        mass: 0.17184,
        com: [0.02542, 0.0033, -0.03239],
        inertia: [8.72911e-05, 8.71925e-06, -2.10563e-06, 0.000353024, 3.73459e-07, 0.000412846],
    },
];
const LEFT_SOLE_OUTLINE: [[f64; 2]; 32] = [
    [-0.05457, -0.015151],
    [-0.050723, -0.021379],
    [-0.04262, -0.030603],
    [-0.037661, -0.033714],
    [-0.03297, -0.034351],
    [0.0577, -0.038771],
    [0.063951, -0.038362],
    [0.073955, -0.03729],
    [0.079702, -0.03532],
    [0.084646, -0.033221],
    [0.087648, -0.031482],
    [0.091805, -0.027692],
    [0.094009, -0.024299],
    [0.096868, -0.018802],
    [0.099419, -0.01015],
    [0.100097, -0.001573],
    [0.098991, 0.008695],
    [0.097014, 0.016504],
    [0.093996, 0.02418],
    [0.090463, 0.02951],
    [0.084545, 0.0361],
    [0.079895, 0.039545],
    [0.074154, 0.042654],
    [0.065678, 0.046145],
    [0.057207, 0.047683],
    [0.049911, 0.048183],
    [-0.031248, 0.051719],
    [-0.03593, 0.049621],
    [-0.040999, 0.045959],
    [-0.045156, 0.042039],
    [-0.04905, 0.037599],
    [-0.054657, 0.029814],
];

/// The built-in NAO with the coupled hip: RHipYawPitch follows LHipYawPitch (23 coordinates).
///
/// ```
/// let nao = mikp_core::models::nao();
/// assert_eq!(nao.dof(), 23);
/// assert!((nao.total_mass() - 5.30535).abs() < 1e-9);
/// ```
pub fn nao() -> Model {
    build(true)
}

/// The built-in NAO with independent hip yaw-pitch joints, as in the seed (24 coordinates).
pub fn nao_independent_hips() -> Model {
    build(false)
}

fn joint_data(name: &str) -> &'static JointData {
    JOINTS.iter().find(|j| j.name == name).expect("every NAO joint has a data row")
}

fn inertial(link: &str) -> Inertial {
    let m = MASSES.iter().find(|m| m.link == link).expect("every NAO solid has a mass row");
    let [xx, xy, xz, yy, yz, zz] = m.inertia;
    Inertial { mass: m.mass, com: Vector3::from(m.com), inertia: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz) }
}

/// A row of a NAO chain: `(joint, link, a, alpha, d, theta offset)`, joint sign +1.
type Row = (&'static str, &'static str, f64, f64, f64, f64);

fn rows(table: &[Row], coupled: bool) -> Vec<DhRow> {
    table
        .iter()
        .map(|&(joint, link, a, alpha, d, theta_offset)| {
            let j = joint_data(joint);
            DhRow {
                joint: joint.into(),
                link: link.into(),
                a,
                alpha,
                d,
                theta_offset,
                sign: 1.0,
                limits: Limits { lower: j.lower, upper: j.upper, velocity: j.velocity, effort: j.effort },
                inertial: inertial(link),
                mimic: (coupled && joint == "RHipYawPitch").then(|| Mimic {
                    leader: "LHipYawPitch".into(),
                    multiplier: 1.0,
                    offset: 0.0,
                }),
            }
        })
        .collect()
}

fn sole(link: &str, mirror: f64) -> DhEffector {
    DhEffector {
        link: link.into(),
        pose: translation(0.0, 0.0, -NaoDimensions::FOOT_HEIGHT),
        contacts: LEFT_SOLE_OUTLINE.iter().map(|&[x, y]| Point3::new(x, mirror * y, 0.0)).collect(),
    }
}

fn gripper(link: &str) -> DhEffector {
    DhEffector {
        link: link.into(),
        pose: translation(NaoDimensions::HAND_OFFSET_X, 0.0, -NaoDimensions::HAND_OFFSET_Z),
        contacts: Vec::new(),
    }
}

fn build(coupled: bool) -> Model {
    type D = NaoDimensions;
    let leg_rotation = Pose::rotation(Vector3::z() * PI) * Pose::rotation(Vector3::y() * -FRAC_PI_2);
    let arm_rotation = Pose::rotation(Vector3::y() * -FRAC_PI_2) * Pose::rotation(Vector3::x() * -FRAC_PI_2);
    let leg = |side: f64, names: [(&'static str, &'static str); 6]| -> Vec<Row> {
        // Left: alpha -3pi/4, roll offset +pi/4; right: alpha -pi/4, roll offset -pi/4 (Tables A.2, A.3).
        let (yaw_alpha, roll_offset) =
            if side > 0.0 { (-3.0 * FRAC_PI_4, FRAC_PI_4) } else { (-FRAC_PI_4, -FRAC_PI_4) };
        vec![
            (names[0].0, names[0].1, 0.0, yaw_alpha, 0.0, -FRAC_PI_2),
            (names[1].0, names[1].1, 0.0, -FRAC_PI_2, 0.0, roll_offset),
            (names[2].0, names[2].1, 0.0, FRAC_PI_2, 0.0, 0.0),
            (names[3].0, names[3].1, -D::THIGH_LENGTH, 0.0, 0.0, 0.0),
            (names[4].0, names[4].1, -D::TIBIA_LENGTH, 0.0, 0.0, 0.0),
            (names[5].0, names[5].1, 0.0, -FRAC_PI_2, 0.0, 0.0),
        ]
    };
    let arm = |side: f64, names: [(&'static str, &'static str); 5]| -> Vec<Row> {
        vec![
            (names[0].0, names[0].1, 0.0, -FRAC_PI_2, 0.0, 0.0),
            (names[1].0, names[1].1, 0.0, FRAC_PI_2, 0.0, FRAC_PI_2),
            (names[2].0, names[2].1, side * D::ELBOW_OFFSET_Y, FRAC_PI_2, D::UPPER_ARM_LENGTH, 0.0),
            (names[3].0, names[3].1, 0.0, -FRAC_PI_2, 0.0, 0.0),
            (names[4].0, names[4].1, 0.0, FRAC_PI_2, D::LOWER_ARM_LENGTH, 0.0),
        ]
    };
    let chain = |name: &str, base: Pose, table: Vec<Row>, rotation: Pose, effector: Option<DhEffector>| DhChain {
        name: name.into(),
        parent_link: "torso".into(),
        base,
        rows: rows(&table, coupled),
        rotation,
        effector,
    };
    let head = vec![("HeadYaw", "Neck", 0.0, 0.0, 0.0, 0.0), ("HeadPitch", "Head", 0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2)];
    let robot = DhRobot {
        name: "NAO H25 V5".into(),
        root: Link::new("torso", inertial("torso")),
        convention: Convention::Modified,
        align_link_frames: true,
        chains: vec![
            chain("Head", translation(0.0, 0.0, D::NECK_OFFSET_Z), head, Pose::identity(), None),
            chain(
                "LArm",
                translation(0.0, D::SHOULDER_OFFSET_Y, D::SHOULDER_OFFSET_Z),
                arm(
                    1.0,
                    [
                        ("LShoulderPitch", "LShoulder"),
                        ("LShoulderRoll", "LBicep"),
                        ("LElbowYaw", "LElbow"),
                        ("LElbowRoll", "LForeArm"),
                        ("LWristYaw", "l_wrist"),
                    ],
                ),
                arm_rotation,
                Some(gripper("l_gripper")),
            ),
            chain(
                "RArm",
                translation(0.0, -D::SHOULDER_OFFSET_Y, D::SHOULDER_OFFSET_Z),
                arm(
                    -1.0,
                    [
                        ("RShoulderPitch", "RShoulder"),
                        ("RShoulderRoll", "RBicep"),
                        ("RElbowYaw", "RElbow"),
                        ("RElbowRoll", "RForeArm"),
                        ("RWristYaw", "r_wrist"),
                    ],
                ),
                arm_rotation,
                Some(gripper("r_gripper")),
            ),
            chain(
                "LLeg",
                translation(0.0, D::HIP_OFFSET_Y, -D::HIP_OFFSET_Z),
                leg(
                    1.0,
                    [
                        ("LHipYawPitch", "LPelvis"),
                        ("LHipRoll", "LHip"),
                        ("LHipPitch", "LThigh"),
                        ("LKneePitch", "LTibia"),
                        ("LAnklePitch", "LAnklePitch"),
                        ("LAnkleRoll", "l_ankle"),
                    ],
                ),
                leg_rotation,
                Some(sole("l_sole", 1.0)),
            ),
            chain(
                "RLeg",
                translation(0.0, -D::HIP_OFFSET_Y, -D::HIP_OFFSET_Z),
                leg(
                    -1.0,
                    [
                        ("RHipYawPitch", "RPelvis"),
                        ("RHipRoll", "RHip"),
                        ("RHipPitch", "RThigh"),
                        ("RKneePitch", "RTibia"),
                        ("RAnklePitch", "RAnklePitch"),
                        ("RAnkleRoll", "r_ankle"),
                    ],
                ),
                leg_rotation,
                Some(sole("r_sole", -1.0)),
            ),
        ],
    };
    let model = Model::from_dh(&robot).expect("the built-in NAO tables are valid");
    let library = POSTURES.iter().map(|(name, values)| ((*name).to_string(), posture(&model, values))).collect();
    let model = model.with_postures(library).expect("the built-in NAO postures lie within the limits");
    model
        .with_link_aliases(ALDEBARAN_NAMES.iter().copied())
        .and_then(|m| m.with_collision_geometry(collision_geometry()))
        .expect("the aliases and collision shapes name links of the NAO")
}

/// B-Human's simulated NAO (`bhuman/BHumanCodeRelease`,
/// `Config/Scenes/Includes/NaoV6H25.rsi2` @8245f77): the section and placement of its
/// collision shapes \[m\], the source of every collision size below that is not one of
/// Aldebaran's link lengths ([`NaoDimensions`]).
struct BHumanScene;

impl BHumanScene {
    /// Torso box: depth (x), width (y), height (z), centred 20 mm above the torso origin.
    const TORSO_BOX: [f64; 3] = [0.100, 0.120, 0.190];
    /// Height of the torso box's centre above the torso origin.
    const TORSO_BOX_Z: f64 = 0.020;
    /// Head sphere radius, centred 55 mm above the HeadPitch axis.
    const HEAD_RADIUS: f64 = 0.062;
    /// Height of the head sphere's centre above the HeadPitch axis.
    const HEAD_Z: f64 = 0.055;
    /// Side of the upper arm's square section (box 140 x 50 x 50 mm).
    const UPPER_ARM_SIDE: f64 = 0.050;
    /// Side of the forearm's square section (box 55 x 47 x 47 mm).
    const FOREARM_SIDE: f64 = 0.047;
    /// Side of the hand's square section (box 80 x 50 x 50 mm).
    const HAND_SIDE: f64 = 0.050;
    /// Side of the thigh's and the tibia's square section (boxes 70 x 70 x 90 mm).
    const LEG_SIDE: f64 = 0.070;
    /// Foot box: length (x), width (y), height (z).
    const FOOT_BOX: [f64; 3] = [0.150, 0.075, 0.030];
    /// Centre of the left foot's box in the ankle frame (the right foot's is mirrored in y).
    const FOOT_BOX_CENTRE: [f64; 3] = [0.020, 0.003, -0.03011];
}

/// A capsule from `a` to `b` (link frame \[m\]) of radius `radius`.
fn capsule(a: Vector3<f64>, b: Vector3<f64>, radius: f64) -> Geometry {
    let axis = b - a;
    let turn = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
        // Opposite to z (the legs): half a turn about x.
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
    });
    Geometry {
        origin: Pose::from_parts(nalgebra::Translation3::from((a + b) / 2.0), turn),
        shape: Shape::Capsule { radius, length: axis.norm() },
    }
}

/// The built-in NAO's collision model, one convex shape per link that has a body (every link
/// frame is parallel to the torso frame at the zero posture, at the joint that drives it):
/// - `torso`: B-Human's torso box; `Head`: B-Human's head sphere.
/// - `LBicep`/`RBicep` (upper arms): a capsule from the shoulder to the elbow
///   (UpperArmLength, +-ElbowOffsetY), `LForeArm`/`RForeArm`: from the elbow to the wrist
///   (LowerArmLength), `l_wrist`/`r_wrist` (hands): from the wrist to the hand's effector
///   point (HandOffsetX, -HandOffsetZ); radius half the side of B-Human's box section.
/// - `LThigh`/`RThigh`: a capsule from the hip to the knee (ThighLength), `LTibia`/`RTibia`:
///   from the knee to the ankle (TibiaLength); radius half of B-Human's 70 mm section.
/// - `l_ankle`/`r_ankle` (feet): B-Human's foot box, its bottom 0.08 mm above the sole.
///
/// The small joint housings between them (Neck, shoulders, elbows' yaw links, pelvis and hip
/// links, ankle pitch links) have no shape of their own: the neighbouring capsules cover them.
fn collision_geometry() -> Vec<(&'static str, Geometry)> {
    type D = NaoDimensions;
    type B = BHumanScene;
    let at = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
    let o = Vector3::zeros();
    let placed =
        |origin: Vector3<f64>, shape: Shape| Geometry { origin: translation(origin.x, origin.y, origin.z), shape };
    let mut out = vec![
        ("torso", placed(at(0.0, 0.0, B::TORSO_BOX_Z), Shape::Box { size: Vector3::from(B::TORSO_BOX) })),
        ("Head", placed(at(0.0, 0.0, B::HEAD_Z), Shape::Sphere { radius: B::HEAD_RADIUS })),
    ];
    for (side, bicep, forearm, wrist, thigh, tibia, ankle) in [
        (1.0, "LBicep", "LForeArm", "l_wrist", "LThigh", "LTibia", "l_ankle"),
        (-1.0, "RBicep", "RForeArm", "r_wrist", "RThigh", "RTibia", "r_ankle"),
    ] {
        let [fx, fy, fz] = B::FOOT_BOX_CENTRE;
        out.extend([
            (bicep, capsule(o, at(D::UPPER_ARM_LENGTH, side * D::ELBOW_OFFSET_Y, 0.0), B::UPPER_ARM_SIDE / 2.0)),
            (forearm, capsule(o, at(D::LOWER_ARM_LENGTH, 0.0, 0.0), B::FOREARM_SIDE / 2.0)),
            (wrist, capsule(o, at(D::HAND_OFFSET_X, 0.0, -D::HAND_OFFSET_Z), B::HAND_SIDE / 2.0)),
            (thigh, capsule(o, at(0.0, 0.0, -D::THIGH_LENGTH), B::LEG_SIDE / 2.0)),
            (tibia, capsule(o, at(0.0, 0.0, -D::TIBIA_LENGTH), B::LEG_SIDE / 2.0)),
            (ankle, placed(at(fx, side * fy, fz), Shape::Box { size: Vector3::from(B::FOOT_BOX) })),
        ]);
    }
    out
}

/// Aldebaran's (NAOqi's) effector and chain names for the NAO's links, as hints for an unknown
/// link name (`RHand` suggests `r_gripper`).
const ALDEBARAN_NAMES: &[(&str, &str)] = &[
    ("RHand", "r_gripper"),
    ("LHand", "l_gripper"),
    ("RArm", "r_gripper"),
    ("LArm", "l_gripper"),
    ("RFoot", "r_sole"),
    ("LFoot", "l_sole"),
    ("RLeg", "r_sole"),
    ("LLeg", "l_sole"),
    ("RWrist", "r_wrist"),
    ("LWrist", "l_wrist"),
    ("RAnkle", "r_ankle"),
    ("LAnkle", "l_ankle"),
];

/// Some joint values of a posture, by joint name \[rad\].
type Values = &'static [(&'static str, f64)];

/// Arms hanging by the sides, elbows a little bent.
const ARMS_DOWN: Values = &[
    ("LShoulderPitch", 1.45),
    ("LShoulderRoll", 0.15),
    ("LElbowYaw", -1.2),
    ("LElbowRoll", -0.4),
    ("RShoulderPitch", 1.45),
    ("RShoulderRoll", -0.15),
    ("RElbowYaw", 1.2),
    ("RElbowRoll", 0.4),
];

/// Legs with hip, knee and ankle pitch `(-a, 2a, -a)`: the torso straight above the feet.
const fn bent(a: f64) -> [(&'static str, f64); 6] {
    [
        ("LHipPitch", -a),
        ("LKneePitch", 2.0 * a),
        ("LAnklePitch", -a),
        ("RHipPitch", -a),
        ("RKneePitch", 2.0 * a),
        ("RAnklePitch", -a),
    ]
}

const STAND: [(&str, f64); 6] = bent(0.35);
const CROUCH: [(&str, f64); 6] = bent(0.85);

/// The built-in library (seed Algorithm 2's CPG postures): name and the joints that differ from 0.
const POSTURES: &[(&str, &[Values])] = &[
    ("zero", &[]),
    ("stand", &[&STAND, ARMS_DOWN]),
    ("stand_straight", &[ARMS_DOWN]),
    ("crouch", &[&CROUCH, ARMS_DOWN]),
    (
        "sit",
        &[
            &[("LHipPitch", -1.45), ("LKneePitch", 1.45), ("RHipPitch", -1.45), ("RKneePitch", 1.45)],
            &[("LShoulderPitch", 0.9), ("RShoulderPitch", 0.9), ("LElbowRoll", -0.8), ("RElbowRoll", 0.8)],
        ],
    ),
    (
        "lean_forward",
        &[
            &[
                ("LHipPitch", -0.75),
                ("LKneePitch", 0.5),
                ("LAnklePitch", 0.1),
                ("RHipPitch", -0.75),
                ("RKneePitch", 0.5),
                ("RAnklePitch", 0.1),
            ],
            ARMS_DOWN,
        ],
    ),
    (
        "arms_up",
        &[&STAND, &[("LShoulderPitch", -1.5), ("RShoulderPitch", -1.5), ("LElbowRoll", -0.1), ("RElbowRoll", 0.1)]],
    ),
    ("arms_forward", &[&STAND, &[("LShoulderPitch", 0.0), ("RShoulderPitch", 0.0)]]),
    (
        "right_arm_forward",
        &[&STAND, &[("RShoulderPitch", -0.3), ("RElbowRoll", 0.3), ("LShoulderPitch", 1.45), ("LElbowRoll", -0.4)]],
    ),
];

/// The configuration of `parts` (unlisted joints 0, everything clipped into the limits).
fn posture(model: &Model, parts: &[Values]) -> Vec<f64> {
    let names = model.joint_names();
    let mut q = vec![0.0; names.len()];
    for &(joint, v) in parts.iter().flat_map(|p| p.iter()) {
        let i = names.iter().position(|n| *n == joint).expect("postures name NAO joints");
        q[i] = v;
    }
    for (i, v) in q.iter_mut().enumerate() {
        *v = v.clamp(model.lower()[i], model.upper()[i]);
    }
    q
}
