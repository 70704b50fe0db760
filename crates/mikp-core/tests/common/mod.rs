//! Helpers shared by the integration tests: reproducible random configurations and finite
//! differences.
#![allow(dead_code, unreachable_pub)]

use mikp_core::math::Pose;
use mikp_core::{KinematicsData, Model};
use nalgebra::{Matrix3, Matrix3xX, Matrix6xX, Point3, Vector3};

/// A small deterministic generator (xorshift64*), so tests need no extra crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A configuration within the limits (within [-pi, pi] where a limit is infinite).
    pub fn configuration(&mut self, model: &Model) -> Vec<f64> {
        model
            .lower()
            .iter()
            .zip(model.upper())
            .map(|(&lo, &hi)| self.range(lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI)))
            .collect()
    }

    /// A random rigid transform.
    pub fn pose(&mut self) -> Pose {
        let t = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
        let r = Vector3::new(self.range(-2.0, 2.0), self.range(-2.0, 2.0), self.range(-2.0, 2.0));
        Pose::new(t, r)
    }
}

pub fn fk(model: &Model, q: &[f64], base: &Pose) -> KinematicsData {
    let mut data = KinematicsData::new(model);
    data.update(model, q, base).unwrap();
    data
}

/// The angular velocity vector of `R(t)` from `R(+h)` and `R(-h)`: the axial vector of the
/// skew part of `R+ R-^T` (which is `exp([w] 2h)`) over `2h`. (Taking the angle through `acos`
/// would lose half the digits at such small angles.)
pub fn angular_fd(plus: &Matrix3<f64>, minus: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let m = plus * minus.transpose();
    Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) / (4.0 * h)
}

/// Central finite differences of `f` (a position and a rotation) along each coordinate.
pub fn fd_columns(model: &Model, q: &[f64], f: impl Fn(&[f64]) -> (Point3<f64>, Matrix3<f64>)) -> Vec<[f64; 6]> {
    let h = 1e-6;
    (0..model.dof())
        .map(|i| {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[i] += h;
            qm[i] -= h;
            let (pp, rp) = f(&qp);
            let (pm, rm) = f(&qm);
            let v = (pp - pm) / (2.0 * h);
            let w = angular_fd(&rp, &rm, h);
            [v.x, v.y, v.z, w.x, w.y, w.z]
        })
        .collect()
}

/// Asserts that `analytic(row, column)` matches the finite-difference columns `fd` in their first
/// `rows` rows, to 1e-6 of the largest entry (at least 1e-6).
pub fn assert_close_columns(what: &str, analytic: impl Fn(usize, usize) -> f64, fd: &[[f64; 6]], rows: usize) {
    let scale = fd.iter().flat_map(|c| c.iter().take(rows)).fold(1.0f64, |m, v| m.max(v.abs()));
    for (c, col) in fd.iter().enumerate() {
        for (r, &f) in col.iter().enumerate().take(rows) {
            let a = analytic(r, c);
            assert!((a - f).abs() <= 1e-6 * scale, "{what}: J[{r},{c}] = {a}, finite differences {f}");
        }
    }
}

/// Asserts that the Jacobian of the point `point` on every link matches finite differences of
/// its world position and orientation at `q` (root at `base`).
pub fn assert_link_jacobians_match_fd(model: &Model, q: &[f64], base: &Pose, point: &Point3<f64>) {
    let data = fk(model, q, base);
    for link in 0..model.links().len() {
        let mut j = Matrix6xX::zeros(model.dof());
        data.jacobian_into(model, link, point, &mut j);
        let fd = fd_columns(model, q, |q| {
            let p = fk(model, q, base).link_poses[link];
            (p * point, *p.rotation.to_rotation_matrix().matrix())
        });
        assert_close_columns(&format!("{} link {}", model.name(), model.links()[link].name), |r, c| j[(r, c)], &fd, 6);
    }
}

/// Asserts that the centre-of-mass Jacobian matches finite differences of the centre of mass at
/// `q` (root at `base`); the model must have mass.
pub fn assert_com_jacobian_matches_fd(model: &Model, q: &[f64], base: &Pose) {
    let mut jc = Matrix3xX::zeros(model.dof());
    fk(model, q, base).com_jacobian_into(model, &mut jc);
    let fd = fd_columns(model, q, |q| (fk(model, q, base).com(model).unwrap(), Matrix3::identity()));
    assert_close_columns(&format!("{} CoM", model.name()), |r, c| jc[(r, c)], &fd, 3);
}

/// The Franka Emika Panda arm from its published modified D-H parameters and joint limits
/// (Franka Control Interface documentation), flange frame `panda_link8`.
pub fn panda() -> Model {
    use mikp_core::model::dh::{Convention, DhEffector, DhRow};
    use mikp_core::model::{Inertial, Limits, Link};
    use std::f64::consts::FRAC_PI_2;
    let rows = [
        (0.0, 0.0, 0.333, -2.8973, 2.8973),
        (0.0, -FRAC_PI_2, 0.0, -1.7628, 1.7628),
        (0.0, FRAC_PI_2, 0.316, -2.8973, 2.8973),
        (0.0825, FRAC_PI_2, 0.0, -3.0718, -0.0698),
        (-0.0825, -FRAC_PI_2, 0.384, -2.8973, 2.8973),
        (0.0, FRAC_PI_2, 0.0, -0.0175, 3.7525),
        (0.088, FRAC_PI_2, 0.0, -2.8973, 2.8973),
    ];
    let rows = rows
        .iter()
        .enumerate()
        .map(|(i, &(a, alpha, d, lo, hi))| DhRow {
            joint: format!("panda_joint{}", i + 1),
            link: format!("panda_link{}", i + 1),
            a,
            alpha,
            d,
            theta_offset: 0.0,
            sign: 1.0,
            limits: Limits::position(lo, hi),
            inertial: Inertial::point(1.0, Vector3::new(0.0, 0.0, 0.05)),
            mimic: None,
        })
        .collect();
    let flange = DhEffector { link: "panda_link8".into(), pose: Pose::translation(0.0, 0.0, 0.107), contacts: vec![] };
    let root = Link::new("panda_link0", Inertial::point(1.0, Vector3::zeros()));
    let robot = one_chain("panda", root, Convention::Modified, rows, Some(flange), false);
    Model::from_dh(&robot).unwrap()
}

/// A planar arm of links `lengths` rotating about z (standard D-H, `a` = the lengths), limits
/// `[-limit, limit]`, a unit point mass at each joint, effector frame `tip`.
pub fn planar(lengths: &[f64], limit: f64) -> Model {
    use mikp_core::model::dh::{Convention, DhEffector, DhRow};
    use mikp_core::model::{Inertial, Limits, Link};
    let rows = lengths
        .iter()
        .enumerate()
        .map(|(i, &a)| DhRow {
            joint: format!("j{}", i + 1),
            link: format!("l{}", i + 1),
            a,
            alpha: 0.0,
            d: 0.0,
            theta_offset: 0.0,
            sign: 1.0,
            limits: Limits::position(-limit, limit),
            inertial: Inertial::point(1.0, Vector3::zeros()),
            mimic: None,
        })
        .collect();
    let tip = DhEffector { link: "tip".into(), pose: Pose::identity(), contacts: vec![] };
    Model::from_dh(&one_chain(
        "planar",
        Link::new("base", Inertial::massless()),
        Convention::Standard,
        rows,
        Some(tip),
        false,
    ))
    .unwrap()
}

/// A D-H robot of one chain `arm` hanging from a `root` link, in the given convention.
pub fn one_chain(
    name: &str,
    root: mikp_core::model::Link,
    convention: mikp_core::model::dh::Convention,
    rows: Vec<mikp_core::model::dh::DhRow>,
    effector: Option<mikp_core::model::dh::DhEffector>,
    align_link_frames: bool,
) -> mikp_core::model::dh::DhRobot {
    use mikp_core::model::dh::{DhChain, DhRobot};
    let chain = DhChain {
        name: "arm".into(),
        parent_link: root.name.clone(),
        base: Pose::identity(),
        rows,
        rotation: Pose::identity(),
        effector,
    };
    DhRobot { name: name.into(), root, convention, chains: vec![chain], align_link_frames }
}

/// The URDF of a chain `l0 - l1 - ... - l<joints>` of revolute joints 1 mm apart, alternating
/// about y and z, limits [-1, 1], 10 g per moving link.
pub fn chain_urdf(joints: usize) -> String {
    use std::fmt::Write;
    let mut urdf = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for i in 1..=joints {
        let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
        let _ = write!(
            urdf,
            "<link name=\"l{i}\"><inertial><mass value=\"0.01\"/><inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial></link>\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.001\"/>\
             <axis xyz=\"{axis}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1
        );
    }
    urdf += "</robot>";
    urdf
}
