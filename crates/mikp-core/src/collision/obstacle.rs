//! Obstacles: fixed convex shapes (or a half-space) in the world.

use super::convex_shape;
use crate::error::{Error, Result};
use crate::math::{Pose, unit_direction};
use crate::model::Shape;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;

/// The shape of an obstacle, in its own frame (URDF conventions: full box sides, cylinder and
/// capsule along z with their full length).
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleShape {
    /// A box of full side lengths `size` \[m\].
    Box {
        /// Side lengths along x, y, z \[m\].
        size: Vector3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// A capsule along z.
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Length of the cylindrical part \[m\].
        length: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// The convex hull of these vertices \[m\].
    Convex {
        /// At least four vertices, not all in a plane.
        vertices: Vec<Point3<f64>>,
    },
    /// The solid `normal . x <= offset` of the world (the free side is `normal . x >= offset`):
    /// the floor is `normal = z, offset = 0`. Its pose is ignored (it is given in the world).
    HalfSpace {
        /// Normal pointing to the free side (normalised when the obstacle is made).
        normal: Vector3<f64>,
        /// Offset along the normal \[m\].
        offset: f64,
    },
}

/// An obstacle: a shape at a fixed world pose, with an optional name for reports. Make it with
/// [`Obstacle::new`], which checks it and builds its parry shape once.
#[derive(Clone)]
pub struct Obstacle {
    /// Name used in distance reports (`obstacle i` when `None`).
    pub name: Option<String>,
    /// The shape in the obstacle frame.
    pub shape: ObstacleShape,
    /// The obstacle frame in the world (for a half-space: the frame its plane passes through).
    pub pose: Pose,
    parry: SharedShape,
    /// The parry shape's world pose (`pose` with the turn of parry's y-axis cylinder).
    placement: Pose,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .field("shape", &self.shape)
            .field("pose", &self.pose)
            .finish()
    }
}

fn positive(what: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::bad_argument(what, format!("must be positive and finite, got {v}")))
    }
}

impl Obstacle {
    /// The obstacle `shape` at `pose`. Errors ([`Error::BadArgument`]): a size, radius or length
    /// that is not positive and finite (a capsule's length may be 0), vertices that are not
    /// finite or have no hull with volume, a zero or non-finite half-space normal or offset,
    /// a non-finite pose.
    pub fn new(shape: ObstacleShape, pose: Pose, name: Option<String>) -> Result<Obstacle> {
        if pose.to_homogeneous().iter().any(|v| !v.is_finite()) {
            return Err(Error::bad_argument("pose", "must be finite"));
        }
        let mut pose = pose;
        let (parry, shape) = match shape {
            ObstacleShape::Box { size } => {
                size.iter().try_for_each(|&s| positive("size", s))?;
                (convex_shape(&Shape::Box { size }), ObstacleShape::Box { size })
            }
            ObstacleShape::Sphere { radius } => {
                positive("radius", radius)?;
                (convex_shape(&Shape::Sphere { radius }), shape)
            }
            ObstacleShape::Capsule { radius, length } => {
                positive("radius", radius)?;
                if !(length.is_finite() && length >= 0.0) {
                    return Err(Error::bad_argument("length", format!("must be finite and >= 0, got {length}")));
                }
                (convex_shape(&Shape::Capsule { radius, length }), shape)
            }
            ObstacleShape::Cylinder { radius, length } => {
                positive("radius", radius)?;
                positive("length", length)?;
                (convex_shape(&Shape::Cylinder { radius, length }), shape)
            }
            ObstacleShape::Convex { vertices } => {
                let hull = crate::model::mesh::hull_vertices(&vertices, &Vector3::repeat(1.0)).map_err(|_| {
                    Error::bad_argument(
                        "vertices",
                        "must be finite, with a hull of volume (at least four points not all in a plane)",
                    )
                })?;
                (
                    convex_shape(&Shape::Mesh {
                        filename: String::new(),
                        scale: Vector3::repeat(1.0),
                        hull,
                        parts: Vec::new(),
                    }),
                    ObstacleShape::Convex { vertices },
                )
            }
            ObstacleShape::HalfSpace { normal, offset } => {
                let n = unit_direction(&normal)
                    .ok_or_else(|| Error::bad_argument("normal", "must be finite and non-zero"))?;
                if !offset.is_finite() {
                    return Err(Error::bad_argument("offset", format!("must be finite, got {offset}")));
                }
                // parry's half-space is `n . x <= 0` in its frame: put that frame on the plane.
                pose = Pose::from_parts(Translation3::from(n.into_inner() * offset), UnitQuaternion::identity());
                let v = parry3d_f64::math::Vector::new(n.x, n.y, n.z);
                (
                    Some((SharedShape::halfspace(v), Pose::identity())),
                    ObstacleShape::HalfSpace { normal: n.into_inner(), offset },
                )
            }
        };
        let (parry, fix) = parry.ok_or_else(|| Error::bad_argument("vertices", "have no convex hull with volume"))?;
        Ok(Obstacle { name, shape, pose, parry, placement: pose * fix })
    }

    /// The parry shape.
    pub(crate) fn shape(&self) -> &SharedShape {
        &self.parry
    }

    /// The parry shape's world pose.
    pub(crate) fn placement(&self) -> &Pose {
        &self.placement
    }

    /// Whether it is a half-space (the floor, never checked against supports).
    pub fn is_half_space(&self) -> bool {
        matches!(self.shape, ObstacleShape::HalfSpace { .. })
    }

    /// The name in reports: its own, or `obstacle {index}`.
    pub fn label(&self, index: usize) -> String {
        self.name.clone().unwrap_or_else(|| format!("obstacle {index}"))
    }
}
