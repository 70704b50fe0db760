//! Models from Denavit-Hartenberg tables, in the seed's form (Appendix A).
//!
//! A robot is a root link (the reference frame, e.g. the NAO's torso) and a set of chains. Each
//! chain has a fixed base transform from its parent link, rows of D-H parameters
//! `(a, alpha, d, theta offset, joint sign)` with the joint value entering as
//! `theta = sign * q + offset`, and fixed "Rotation" and "End effector" transforms after the
//! last row (seed Eq. 4.1-4.2, Tables A.1-A.5).
//!
//! The seed prints the classic matrix `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)` (section 4.1.2), but
//! its NAO tables only reproduce the robot's geometry when read in the modified (Craig)
//! convention `A = Rx(alpha) Tx(a) Rz(theta) Tz(d)`, as in the NAO kinematics literature they
//! come from; both are supported ([`Convention`]).

use super::{Inertial, JointKind, JointSpec, Limits, Link, Mimic, Model};
use crate::error::{Error, Result};
use crate::math::{Pose, rot_x, rot_z, translation};
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;

/// How a D-H row is turned into a transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// `A = Rz(theta) Tz(d) Tx(a) Rx(alpha)` (the seed's section 4.1.2 matrix).
    Standard,
    /// `A = Rx(alpha) Tx(a) Rz(theta) Tz(d)` (Craig; the convention of the seed's NAO tables).
    Modified,
}

/// One row of a D-H table: a revolute joint and the link it moves.
#[derive(Debug, Clone)]
pub struct DhRow {
    /// Joint name.
    pub joint: String,
    /// Name of the link the joint moves.
    pub link: String,
    /// Link length `a` \[m\].
    pub a: f64,
    /// Link twist `alpha` \[rad\].
    pub alpha: f64,
    /// Link offset `d` \[m\].
    pub d: f64,
    /// Constant added to the joint angle: `theta = sign * q + theta_offset` \[rad\].
    pub theta_offset: f64,
    /// `+1` or `-1`: the direction in which the joint value turns the D-H angle.
    pub sign: f64,
    /// Joint limits (on `q`, not on `theta`).
    pub limits: Limits,
    /// Mass properties of the link, in its link frame (see [`DhRobot::align_link_frames`]).
    pub inertial: Inertial,
    /// `Some` when the joint follows another joint of the robot.
    pub mimic: Option<Mimic>,
}

/// A fixed frame at the end of a chain (the seed's "End effector" row).
#[derive(Debug, Clone)]
pub struct DhEffector {
    /// Name of the effector link (a massless frame).
    pub link: String,
    /// The end-effector transform, applied after the chain's rotation.
    pub pose: Pose,
    /// Contact points in the effector frame \[m\] (for example a foot sole outline).
    pub contacts: Vec<Point3<f64>>,
}

/// One kinematic chain of a D-H robot.
#[derive(Debug, Clone)]
pub struct DhChain {
    /// Chain name (e.g. `LLeg`), used in error messages.
    pub name: String,
    /// The link the chain hangs from (the robot's root unless another chain's link is named).
    pub parent_link: String,
    /// The base transform from the parent link frame to the chain (seed: "Base").
    pub base: Pose,
    /// The joints, from the base outwards.
    pub rows: Vec<DhRow>,
    /// The fixed rotation after the last row (seed: "Rotation").
    pub rotation: Pose,
    /// The frame at the end of the chain (seed: "End effector"), if any.
    pub effector: Option<DhEffector>,
}

/// A robot described by D-H chains from one reference link.
#[derive(Debug, Clone)]
pub struct DhRobot {
    /// Robot name.
    pub name: String,
    /// The reference link (pelvis or torso), with its mass properties.
    pub root: Link,
    /// How rows are read.
    pub convention: Convention,
    /// The chains.
    pub chains: Vec<DhChain>,
    /// When true, every row's link frame is turned (origin kept, on the joint axis) so that at
    /// the zero configuration its axes are parallel to the root frame's: the convention of
    /// Aldebaran's mass tables. Row inertials are then given in these aligned frames. Effector
    /// frames are not turned: they are exactly what the chain's rotation and effector rows say.
    pub align_link_frames: bool,
}

impl Model {
    /// Builds a model from D-H chains (seed Appendix A form).
    ///
    /// Each row becomes a revolute joint moving the row's link; the chain's rotation and
    /// effector become a fixed joint to the effector link. Errors as for [`Model::new`], plus
    /// [`Error::Model`] for a sign other than +-1 or a non-finite parameter.
    pub fn from_dh(robot: &DhRobot) -> Result<Model> {
        let mut links = vec![robot.root.clone()];
        let mut specs = Vec::new();
        let mut is_effector = Vec::new();
        for chain in &robot.chains {
            let mut parent = chain.parent_link.clone();
            // The constant transform between the current link frame and the next joint frame.
            let mut pending = chain.base;
            for row in &chain.rows {
                let element = format!("joint '{}' (chain {})", row.joint, chain.name);
                for (v, what) in [(row.a, "a"), (row.alpha, "alpha"), (row.d, "d"), (row.theta_offset, "theta offset")]
                {
                    if !v.is_finite() {
                        return Err(Error::model(&element, format!("D-H parameter {what} is not finite ({v})")));
                    }
                }
                if row.sign != 1.0 && row.sign != -1.0 {
                    return Err(Error::model(&element, format!("joint sign must be +1 or -1, got {}", row.sign)));
                }
                let (origin, trailing) = match robot.convention {
                    Convention::Modified => (
                        pending
                            * rot_x(row.alpha)
                            * translation(row.a, 0.0, 0.0)
                            * rot_z(row.theta_offset)
                            * translation(0.0, 0.0, row.d),
                        Pose::identity(),
                    ),
                    Convention::Standard => (
                        pending,
                        rot_z(row.theta_offset)
                            * translation(0.0, 0.0, row.d)
                            * translation(row.a, 0.0, 0.0)
                            * rot_x(row.alpha),
                    ),
                };
                specs.push(JointSpec {
                    name: row.joint.clone(),
                    kind: JointKind::Revolute,
                    parent: parent.clone(),
                    child: row.link.clone(),
                    origin,
                    axis: Vector3::z() * row.sign,
                    limits: row.limits,
                    mimic: row.mimic.clone(),
                });
                links.push(Link::new(row.link.clone(), row.inertial.clone()));
                is_effector.push(false);
                pending = trailing;
                parent = row.link.clone();
            }
            if let Some(eff) = &chain.effector {
                specs.push(JointSpec {
                    name: format!("{}_fixed", eff.link),
                    kind: JointKind::Fixed,
                    parent,
                    child: eff.link.clone(),
                    origin: pending * chain.rotation * eff.pose,
                    axis: Vector3::z(),
                    limits: Limits::default(),
                    mimic: None,
                });
                let mut link = Link::new(eff.link.clone(), Inertial::massless());
                link.contacts = eff.contacts.clone();
                links.push(link);
                is_effector.push(true);
            }
        }
        if robot.align_link_frames {
            align_frames(&robot.root.name, &mut specs, &is_effector);
        }
        Model::new(robot.name.clone(), links, specs)
    }
}

/// Turns each non-effector link frame so that its axes are parallel to the root's at q = 0.
/// With `F` the turn of a link (new frame = old frame * F): its parent joint's origin becomes
/// `origin * F` and axis `F^-1 axis`, and its child joints' origins become `F^-1 * origin`.
fn align_frames(root: &str, specs: &mut [JointSpec], is_effector: &[bool]) {
    // Zero-configuration world rotation of every link, in joint order (parents come first
    // within a chain; chains hanging from other chains are listed after them).
    let mut world: HashMap<String, Pose> = HashMap::from([(root.to_string(), Pose::identity())]);
    let mut turn: HashMap<String, Pose> = HashMap::new();
    for (s, &eff) in specs.iter().zip(is_effector) {
        let parent = world.get(&s.parent).copied().unwrap_or_else(Pose::identity);
        let w = parent * s.origin;
        world.insert(s.child.clone(), w);
        if !eff {
            turn.insert(s.child.clone(), Pose::from_parts(Default::default(), w.rotation.inverse()));
        }
    }
    for s in specs.iter_mut() {
        if let Some(f) = turn.get(&s.child) {
            s.origin *= *f;
            s.axis = f.rotation.inverse() * s.axis;
        }
        if let Some(f) = turn.get(&s.parent) {
            s.origin = f.inverse() * s.origin;
        }
    }
}
