//! Joints: how a child link moves relative to its parent.

use crate::math::Pose;
use nalgebra::{Unit, UnitQuaternion, Vector3};

/// The kinds of joint mikp represents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis, within position limits.
    Prismatic,
    /// No motion: the child is rigidly attached to the parent.
    Fixed,
}

impl JointKind {
    /// Whether the joint moves (revolute, continuous or prismatic).
    pub fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

/// Position, velocity and effort limits of a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Lowest position [rad or m]; `-inf` for continuous joints.
    pub lower: f64,
    /// Highest position [rad or m]; `+inf` for continuous joints.
    pub upper: f64,
    /// Largest speed [rad/s or m/s]; `+inf` when unknown.
    pub velocity: f64,
    /// Largest effort [N m or N]; `+inf` when unknown.
    pub effort: f64,
}

impl Default for Limits {
    /// No limits at all.
    fn default() -> Self {
        Limits { lower: f64::NEG_INFINITY, upper: f64::INFINITY, velocity: f64::INFINITY, effort: f64::INFINITY }
    }
}

impl Limits {
    /// Position limits `[lower, upper]` with unknown velocity and effort limits.
    pub fn position(lower: f64, upper: f64) -> Self {
        Limits { lower, upper, ..Limits::default() }
    }
}

/// A joint that follows another: `q = multiplier * q_leader + offset` (URDF `<mimic>`), like the
/// NAO's RHipYawPitch, which shares one motor with LHipYawPitch.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// Name of the joint that is followed (it must be a movable joint that is not a mimic).
    pub leader: String,
    /// Factor on the leader's value.
    pub multiplier: f64,
    /// Added to the scaled value [rad or m].
    pub offset: f64,
}

/// A joint as given to [`crate::Model::new`].
///
/// The child link frame is `parent frame * origin * motion(q)`, where `motion` is a rotation
/// about `axis` by `q` (revolute, continuous), a translation along `axis` by `q` (prismatic) or
/// the identity (fixed). `axis` is expressed in the joint frame (= the child link frame), as in URDF.
#[derive(Debug, Clone)]
pub struct JointSpec {
    /// Unique joint name.
    pub name: String,
    /// Kind of motion.
    pub kind: JointKind,
    /// Name of the parent link.
    pub parent: String,
    /// Name of the child link.
    pub child: String,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Pose,
    /// Axis of motion in the joint frame (normalised on build; must not be zero for movable joints).
    pub axis: Vector3<f64>,
    /// Limits; position limits are ignored (set to +-inf) for continuous joints.
    pub limits: Limits,
    /// `Some` when this joint follows another.
    pub mimic: Option<Mimic>,
}

/// A joint of a built [`crate::Model`].
#[derive(Debug, Clone)]
pub struct Joint {
    /// Unique joint name.
    pub name: String,
    /// Kind of motion.
    pub kind: JointKind,
    /// Index of the parent link in [`crate::Model::links`].
    pub parent: usize,
    /// Index of the child link in [`crate::Model::links`].
    pub child: usize,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Pose,
    /// Unit axis of motion in the joint (child link) frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (continuous joints have infinite position limits; a mimic leader's are narrowed
    /// so that its followers stay within theirs).
    pub limits: Limits,
    /// How the joint's value is obtained from the configuration vector `q`.
    pub coordinate: Coordinate,
}

/// Where a joint's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coordinate {
    /// A fixed joint: no value.
    None,
    /// An independent joint: `q[index]`.
    Index(usize),
    /// A mimic joint: `multiplier * q[index] + offset`.
    Mimic {
        /// Index of the leader's value in `q`.
        index: usize,
        /// Factor on the leader's value.
        multiplier: f64,
        /// Added to the scaled value.
        offset: f64,
    },
}

impl Joint {
    /// The joint's value for configuration `q` (0 for fixed joints).
    #[inline]
    pub fn value(&self, q: &[f64]) -> f64 {
        match self.coordinate {
            Coordinate::None => 0.0,
            Coordinate::Index(i) => q[i],
            Coordinate::Mimic { index, multiplier, offset } => multiplier * q[index] + offset,
        }
    }

    /// `(index in q, d value / d q[index])` for movable joints, `None` for fixed ones.
    #[inline]
    pub fn column(&self) -> Option<(usize, f64)> {
        match self.coordinate {
            Coordinate::None => None,
            Coordinate::Index(i) => Some((i, 1.0)),
            Coordinate::Mimic { index, multiplier, .. } => Some((index, multiplier)),
        }
    }

    /// The motion of the joint for value `value`: the child frame in the joint frame.
    #[inline]
    pub fn motion(&self, value: f64) -> Pose {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => {
                Pose::from_parts(nalgebra::Translation3::identity(), UnitQuaternion::from_axis_angle(&self.axis, value))
            }
            JointKind::Prismatic => Pose::translation(self.axis.x * value, self.axis.y * value, self.axis.z * value),
            JointKind::Fixed => Pose::identity(),
        }
    }

    /// The child frame in the parent frame for value `value`: `origin * motion(value)`
    /// (seed Eq. 4.1's per-joint factor), without the products by identity parts (a revolute
    /// joint keeps the origin's translation; a prismatic one its rotation; a fixed one is its
    /// origin). Forward kinematics runs this once per joint.
    #[inline]
    pub fn placement(&self, value: f64) -> Pose {
        let origin = &self.origin;
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Pose::from_parts(
                origin.translation,
                origin.rotation * UnitQuaternion::from_axis_angle(&self.axis, value),
            ),
            JointKind::Prismatic => Pose::from_parts(
                (origin.translation.vector + origin.rotation * (self.axis.into_inner() * value)).into(),
                origin.rotation,
            ),
            JointKind::Fixed => *origin,
        }
    }
}
