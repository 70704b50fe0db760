//! Simplified collision geometry for speed: every convex shape replaced by a capsule or a
//! sphere that contains it, so that a simplified distance never exceeds the exact one (the
//! simplification is conservative; how much it gives away is measured in `docs/collision.md`).
//!
//! - Capsules: the axis is the principal axis of the shape's points (box corners, a mesh's
//!   hull vertices; a cylinder's and a capsule's own axis), the radius the largest distance of
//!   a point from that axis, and the segment the shortest one whose end caps still hold every
//!   point.
//! - Spheres: the smallest ball about the centre of the points' bounding box that holds them
//!   (a sphere stays itself).

use crate::error::{Error, Result};
use crate::math::Pose;
use crate::model::{Geometry, Model, Shape};
use nalgebra::{Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

/// How [`Model::with_simplified_collision`] replaces the collision shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simplification {
    /// One bounding capsule per shape.
    Capsules,
    /// One bounding sphere per shape.
    Spheres,
}

impl Simplification {
    /// The simplification called `name` (`"capsules"` or `"spheres"`), or
    /// [`Error::BadArgument`].
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "capsules" => Ok(Simplification::Capsules),
            "spheres" => Ok(Simplification::Spheres),
            _ => Err(Error::bad_argument("collision", format!("must be 'capsules' or 'spheres', got {name:?}"))),
        }
    }
}

/// Points whose convex hull is a shape (in the shape frame), and the shape's own axis when it
/// has one.
type Outline = (Vec<Point3<f64>>, Option<Vector3<f64>>);

/// The [`Outline`] of `shape`; `None` for a sphere or a capsule, which stay what they are for
/// capsules, and for a mesh without a hull.
fn outline(shape: &Shape) -> Option<Outline> {
    match shape {
        Shape::Box { size } => {
            let h = size / 2.0;
            let corners = (0..8)
                .map(|k| {
                    let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
                })
                .collect();
            Some((corners, None))
        }
        Shape::Cylinder { radius, length } => {
            // The rim at both ends (every point of a cylinder is within `radius` of its axis).
            let rim = (0..16).flat_map(|k| {
                let a = k as f64 * std::f64::consts::PI / 8.0;
                [-0.5, 0.5].map(|z| Point3::new(radius * a.cos(), radius * a.sin(), z * length))
            });
            Some((rim.collect(), Some(Vector3::z())))
        }
        Shape::Mesh { hull, .. } if !hull.is_empty() => Some((hull.clone(), None)),
        Shape::Sphere { .. } | Shape::Capsule { .. } | Shape::Mesh { .. } => None,
    }
}

/// The bounding capsule of `points` along `axis` (the principal axis when `None`): its pose
/// (z along the axis) and the capsule.
fn bounding_capsule(points: &[Point3<f64>], axis: Option<Vector3<f64>>) -> (Pose, Shape) {
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n;
    let axis = axis.unwrap_or_else(|| {
        let spread = points.iter().fold(Matrix3::zeros(), |s, p| s + (p.coords - mean) * (p.coords - mean).transpose());
        let eig = spread.symmetric_eigen();
        let k = eig.eigenvalues.imax();
        eig.eigenvectors.column(k).into_owned()
    });
    let along: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let v = p.coords - mean;
            let t = v.dot(&axis);
            (t, (v - axis * t).norm())
        })
        .collect();
    let radius = along.iter().map(|&(_, r)| r).fold(0.0, f64::max).max(1e-9);
    let cap = |r: f64| (radius * radius - r * r).max(0.0).sqrt();
    let t0 = along.iter().map(|&(t, r)| t + cap(r)).fold(f64::INFINITY, f64::min);
    let t1 = along.iter().map(|&(t, r)| t - cap(r)).fold(f64::NEG_INFINITY, f64::max);
    // t0 > t1: one ball at any t between them holds every point (see the module docs).
    let (t0, t1) = if t0 > t1 { ((t0 + t1) / 2.0, (t0 + t1) / 2.0) } else { (t0, t1) };
    let centre = mean + axis * (t0 + t1) / 2.0;
    let turn = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    (Pose::from_parts(Translation3::from(centre), turn), Shape::Capsule { radius, length: t1 - t0 })
}

/// The ball about the centre of the points' bounding box holding them: pose and sphere.
fn bounding_sphere(points: &[Point3<f64>]) -> (Pose, Shape) {
    let (lo, hi) =
        points.iter().fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
            (lo.inf(&p.coords), hi.sup(&p.coords))
        });
    let centre = (lo + hi) / 2.0;
    let radius = points.iter().map(|p| (p.coords - centre).norm()).fold(0.0, f64::max).max(1e-9);
    (Pose::from_parts(Translation3::from(centre), UnitQuaternion::identity()), Shape::Sphere { radius })
}

/// The simplified shape of `g` (see the module docs).
fn simplify(g: &Geometry, how: Simplification) -> Geometry {
    let placed = |(pose, shape): (Pose, Shape)| Geometry { origin: g.origin * pose, shape };
    match (how, &g.shape) {
        (Simplification::Spheres, Shape::Capsule { radius, length }) => {
            placed((Pose::identity(), Shape::Sphere { radius: radius + length / 2.0 }))
        }
        (_, shape) => match (outline(shape), how) {
            (Some((points, axis)), Simplification::Capsules) => placed(bounding_capsule(&points, axis)),
            (Some((points, _)), Simplification::Spheres) => placed(bounding_sphere(&points)),
            (None, _) => g.clone(),
        },
    }
}

impl Model {
    /// The model with every collision shape replaced by a bounding capsule or sphere (see
    /// [`crate::collision::simplify`]); its checked pairs are computed afresh (an SRDF's
    /// disabled pairs stay disabled).
    ///
    /// ```
    /// use mikp_core::collision::Simplification;
    /// let nao = mikp_core::models::nao().with_simplified_collision(Simplification::Spheres);
    /// assert!(nao.links().iter().flat_map(|l| &l.collisions).all(|g| matches!(g.shape, mikp_core::model::Shape::Sphere { .. })));
    /// ```
    pub fn with_simplified_collision(self, how: Simplification) -> Model {
        self.with_collisions_replaced(|_, g| simplify(g, how))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point of `original` (its frame) is inside `simplified`, a capsule or a sphere.
    fn contains(simplified: &Geometry, original: &Geometry, points: &[Point3<f64>]) -> bool {
        points.iter().all(|p| {
            let local = simplified.origin.inverse() * (original.origin * p);
            let (radius, half) = match simplified.shape {
                Shape::Capsule { radius, length } => (radius, length / 2.0),
                Shape::Sphere { radius } => (radius, 0.0),
                _ => return false,
            };
            let on_axis = Point3::new(0.0, 0.0, local.z.clamp(-half, half));
            (local - on_axis).norm() <= radius + 1e-12
        })
    }

    #[test]
    fn bounding_shapes_hold_the_original_and_are_tight_on_a_long_box() {
        let origin =
            Pose::from_parts(Translation3::new(0.1, -0.2, 0.3), UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1));
        let long = Geometry { origin, shape: Shape::Box { size: Vector3::new(0.1, 0.1, 0.6) } };
        let corners = outline(&long.shape).unwrap().0;
        let capsule = simplify(&long, Simplification::Capsules);
        let sphere = simplify(&long, Simplification::Spheres);
        assert!(contains(&capsule, &long, &corners) && contains(&sphere, &long, &corners));
        let Shape::Capsule { radius, length } = capsule.shape else { panic!("{capsule:?}") };
        // The section's half-diagonal along the box's long axis (every corner on the rim).
        assert!((radius - 0.05 * 2f64.sqrt()).abs() < 1e-9, "{radius}");
        assert!((length - 0.6).abs() < 1e-9, "{length}");
        let Shape::Sphere { radius } = sphere.shape else { panic!("{sphere:?}") };
        assert!((radius - (0.05f64.powi(2) * 2.0 + 0.09).sqrt()).abs() < 1e-9, "{radius}");
        // A cylinder's capsule is along its own axis with its radius and length.
        let cyl = Geometry { origin, shape: Shape::Cylinder { radius: 0.04, length: 0.3 } };
        let Shape::Capsule { radius, length } = simplify(&cyl, Simplification::Capsules).shape else { panic!() };
        assert!((radius - 0.04).abs() < 1e-12 && (length - 0.3).abs() < 1e-12);
        assert!(Simplification::from_name("boxes").is_err());
    }
}
