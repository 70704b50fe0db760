//! D-H inputs: robots of a few chains whose rows, limits, masses, base, rotation and effector
//! transforms come from the bytes (hostile numbers, bad signs, empty tables, duplicate or
//! dangling names, mimics).

use super::check::exercise;
use super::input::Input;
use mikp_core::Model;
use mikp_core::model::dh::{Convention, DhChain, DhEffector, DhRobot, DhRow};
use mikp_core::model::{Inertial, Limits, Link, Mimic};
use nalgebra::Matrix3;

/// The target: a D-H robot from the bytes, loaded and, when accepted, exercised.
pub fn load(data: &[u8]) -> mikp_core::Result<Model> {
    let robot = generate(&mut Input::new(data));
    let model = Model::from_dh(&robot)?;
    exercise(&model);
    Ok(model)
}

/// A D-H robot from the bytes.
pub fn generate(u: &mut Input<'_>) -> DhRobot {
    let mut links = vec!["root".to_string()];
    let mut joints = Vec::new();
    let root = Link::new("root", inertial(u));
    let convention = if u.flag() { Convention::Modified } else { Convention::Standard };
    let chains = (0..u.below(4)).map(|k| chain(u, k, &mut links, &mut joints)).collect();
    DhRobot { name: "fuzz".into(), root, convention, chains, align_link_frames: u.flag() }
}

fn chain(u: &mut Input<'_>, k: usize, links: &mut Vec<String>, joints: &mut Vec<String>) -> DhChain {
    let parent_link = match u.below(8) {
        0 => "ghost".into(),
        1 | 2 => u.pick(links),
        _ => "root".into(),
    };
    let base = u.pose();
    let mut rows = Vec::new();
    for i in 0..u.below(7) {
        let joint = if u.below(16) == 0 && !joints.is_empty() { u.pick(joints) } else { format!("j{k}_{i}") };
        let link = if u.below(16) == 0 { u.pick(links) } else { format!("l{k}_{i}") };
        let (a, alpha, d, theta_offset) = (u.float(), u.float(), u.float(), u.float());
        let sign = u.pick(&[1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 0.0, f64::NAN, 2.0, -0.5]);
        let limits = if u.flag() {
            let lower = u.range(-3.0, 3.0);
            Limits::position(lower, lower + u.range(0.0, 3.0))
        } else {
            Limits { lower: u.float(), upper: u.float(), velocity: u.float(), effort: u.float() }
        };
        let mimic = (u.below(8) == 0 && !joints.is_empty()).then(|| Mimic {
            leader: u.pick(joints),
            multiplier: u.float(),
            offset: u.float(),
        });
        rows.push(DhRow {
            joint: joint.clone(),
            link: link.clone(),
            a,
            alpha,
            d,
            theta_offset,
            sign,
            limits,
            inertial: inertial(u),
            mimic,
        });
        joints.push(joint);
        links.push(link);
    }
    let rotation = u.pose();
    let effector = u.flag().then(|| {
        let link = format!("e{k}");
        links.push(link.clone());
        DhEffector { link, pose: u.pose(), contacts: (0..u.below(4)).map(|_| u.point()).collect() }
    });
    DhChain { name: format!("c{k}"), parent_link, base, rows, rotation, effector }
}

/// Massless, a point mass, or a mass with a (possibly hostile) diagonal or full inertia.
fn inertial(u: &mut Input<'_>) -> Inertial {
    match u.below(4) {
        0 => Inertial::massless(),
        1 => Inertial::point(u.range(0.0, 2.0), u.vector()),
        _ => {
            let (mass, com) = (u.float(), u.vector());
            let inertia =
                if u.flag() { Matrix3::from_diagonal(&u.vector()) } else { Matrix3::from_fn(|_, _| u.float()) };
            Inertial { mass, com, inertia }
        }
    }
}
