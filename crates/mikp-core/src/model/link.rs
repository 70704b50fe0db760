//! Links: rigid bodies with mass, collision primitives and contact points.

use crate::math::Pose;
use nalgebra::{Matrix3, Point3, Vector3};

/// Mass properties of a link, in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Mass \[kg\] (zero for a massless link).
    pub mass: f64,
    /// Centre of mass in the link frame \[m\].
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in link-frame axes [kg m^2].
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// A massless body.
    pub fn massless() -> Self {
        Inertial { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
    }

    /// A point mass `mass` at `com` (zero inertia).
    pub fn point(mass: f64, com: Vector3<f64>) -> Self {
        Inertial { mass, com, inertia: Matrix3::zeros() }
    }
}

impl Default for Inertial {
    fn default() -> Self {
        Inertial::massless()
    }
}

/// A primitive collision shape, centred at its own frame (URDF conventions: a cylinder's axis is z).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box with these full side lengths \[m\].
    Box {
        /// Side lengths along x, y, z \[m\].
        size: Vector3<f64>,
    },
    /// A sphere \[m\].
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// A cylinder along z \[m\].
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length along z \[m\].
        length: f64,
    },
    /// A capsule along z \[m\].
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Length of the cylindrical part along z \[m\].
        length: f64,
    },
    /// A mesh file. Collision meshes are loaded by [`crate::Model::from_urdf_file`], which keeps
    /// only the vertices of their convex hull (the collision checks use the hull, or a convex
    /// decomposition made on demand); visual meshes are never loaded.
    Mesh {
        /// The file name as written in the URDF.
        filename: String,
        /// Scale factors along x, y, z.
        scale: Vector3<f64>,
        /// The vertices of the mesh's convex hull in the shape frame, scaled \[m\]; empty when the
        /// mesh was not loaded (a visual, a model read from text, a file not found).
        hull: Vec<Point3<f64>>,
        /// The vertices of each convex part of the mesh's decomposition in the shape frame,
        /// scaled \[m\] ([`crate::Model::with_decomposed_meshes`]); empty for the hull alone.
        /// The collision checks use the parts when there are, the other uses (support
        /// contacts, simplified shapes) the hull.
        parts: Vec<Vec<Point3<f64>>>,
    },
}

/// A shape placed in a link frame (a URDF `<collision>` or `<visual>` element).
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Pose of the shape frame in the link frame.
    pub origin: Pose,
    /// The shape.
    pub shape: Shape,
}

/// A link (rigid body) of a model.
#[derive(Debug, Clone, Default)]
pub struct Link {
    /// Unique link name.
    pub name: String,
    /// Mass properties (massless when the URDF has no `<inertial>`).
    pub inertial: Inertial,
    /// Collision shapes, in the link frame (their primitives give contact points).
    pub collisions: Vec<Geometry>,
    /// Visual shapes, in the link frame (only drawn, never used in computations).
    pub visuals: Vec<Geometry>,
    /// Contact points in the link frame \[m\] that the model data provides (for example the NAO's
    /// sole outline); empty when none are known.
    pub contacts: Vec<Point3<f64>>,
    /// Index of the joint whose child this link is; `None` for the root (set on build).
    pub parent_joint: Option<usize>,
    /// Indices of the joints whose parent this link is (set on build).
    pub child_joints: Vec<usize>,
}

impl Link {
    /// A link with this name and mass properties, no collision shapes and no contacts.
    pub fn new(name: impl Into<String>, inertial: Inertial) -> Self {
        Link { name: name.into(), inertial, ..Link::default() }
    }
}
