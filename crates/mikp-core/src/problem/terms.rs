//! The terms of a Multiple IKP (seed section 4.1.2): targets (points on links that must reach
//! world poses) and supports (links that stay where they are), with the mask of the error
//! components an equation constrains. Plain data: they name links, and are resolved against a
//! model when a [`crate::solve::Problem`] is built.

use crate::math::Pose;
use nalgebra::{Point3, Vector3};

/// Which of the six error components an equation constrains: world-axis position x, y, z,
/// then rotation about world x, y, z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mask(pub [bool; 6]);

impl Mask {
    /// Position only.
    pub const POSITION: Mask = Mask([true, true, true, false, false, false]);
    /// Full pose.
    pub const FULL: Mask = Mask([true; 6]);

    /// Number of constrained components.
    pub fn count(&self) -> usize {
        self.0.iter().filter(|&&b| b).count()
    }
}

/// A point on a link that must reach a world pose.
#[derive(Debug, Clone)]
pub struct Target {
    /// Link name.
    pub link: String,
    /// The point (and frame) on the link, in the link frame.
    pub offset: Pose,
    /// The goal pose in the world (only its position counts with [`Mask::POSITION`]).
    pub pose: Pose,
    /// Constrained components.
    pub mask: Mask,
    /// Scale of the equation's rows (> 0) in the weighted least squares.
    pub weight: f64,
    /// Priority level, 0 the highest (seed Algorithm 3). Supports always come first.
    pub priority: u32,
    /// A contact reached at the goal (seed section 8.2, "an additional support on the
    /// buttocks at the sitting posture"): the target's link, placed where its goal puts it,
    /// is one more support of the stability region, the final posture's (default false). It
    /// holds nothing during the solve (it is not a support equation: the link moves to its
    /// goal); the GCoM is kept inside the region of the supports and these contacts together.
    /// With a goal that leaves the rotation free, the link is placed in its orientation of
    /// `q0`, and each given contact point off the target's own point is one more position
    /// equation (named `target i (link) contact k`), so that the points do land where the
    /// region has them (two points on a seat keep the pelvis level, as sitting does).
    pub contact: bool,
    /// The contact points of [`Target::contact`] in the link frame; `None` takes the model's
    /// own or the link's collision primitives, as a [`Support`] does.
    pub contacts: Option<Vec<Point3<f64>>>,
}

impl Target {
    /// The default weight.
    pub const DEFAULT_WEIGHT: f64 = 1.0;
    /// The default priority level (the highest; stability defaults to -1, before it).
    pub const DEFAULT_PRIORITY: u32 = 0;

    /// The full pose `pose` for the origin of `link`.
    pub fn pose(link: impl Into<String>, pose: Pose) -> Self {
        Target {
            link: link.into(),
            offset: Pose::identity(),
            pose,
            mask: Mask::FULL,
            weight: Self::DEFAULT_WEIGHT,
            priority: Self::DEFAULT_PRIORITY,
            contact: false,
            contacts: None,
        }
    }

    /// The target as a contact reached at its goal, with these contact points (`None`: the
    /// link's own; see [`Target::contact`]).
    ///
    /// ```
    /// use mikp_core::problem::{Spec, Stability, Support, Target, ConstraintSpec};
    /// let nao = mikp_core::models::nao();
    /// let hip = Target::position("LHip", nalgebra::Vector3::new(-0.04, 0.05, -0.05)).as_contact(Some(vec![nalgebra::Point3::origin()]));
    /// let spec = Spec::new(vec![hip]).supports(vec![Support::new("l_sole"), Support::new("r_sole")]).constraint(ConstraintSpec::Stability(Stability::new(0.01)));
    /// let problem = spec.build(&nao).unwrap();
    /// // The region reaches back to the hip's goal, behind the feet.
    /// assert!(problem.stability().unwrap().polygon.signed_distance(&nalgebra::Vector2::new(-0.035, 0.0)) > 0.0);
    /// ```
    #[must_use]
    pub fn as_contact(mut self, contacts: Option<Vec<Point3<f64>>>) -> Self {
        self.contact = true;
        self.contacts = contacts;
        self
    }

    /// The position `xyz` for the origin of `link`.
    pub fn position(link: impl Into<String>, xyz: Vector3<f64>) -> Self {
        Target {
            pose: Pose::translation(xyz.x, xyz.y, xyz.z),
            mask: Mask::POSITION,
            ..Target::pose(link, Pose::identity())
        }
    }
}

/// A link that stays where it is at `q0` (a foot on the floor, a hand on a table).
#[derive(Debug, Clone)]
pub struct Support {
    /// Link name.
    pub link: String,
    /// The support frame in the link frame.
    pub offset: Pose,
    /// Contact points in the link frame for the support polygon; `None` takes the model's own
    /// or the link's collision primitives ([`crate::stability::contacts`]).
    pub contacts: Option<Vec<Point3<f64>>>,
    /// Contact normals in the link frame for the friction model
    /// ([`crate::stability::equilibrium`]), pointing into the robot: one for every contact, or
    /// one per point of `contacts`; `None` takes the support frame's `z` axis.
    pub normals: Option<Vec<Vector3<f64>>>,
    /// Friction coefficient of this support's contacts; `None` takes the stability
    /// constraint's `mu`.
    pub mu: Option<f64>,
}

impl Support {
    /// The origin frame of `link`.
    pub fn new(link: impl Into<String>) -> Self {
        Support { link: link.into(), offset: Pose::identity(), contacts: None, normals: None, mu: None }
    }
}
