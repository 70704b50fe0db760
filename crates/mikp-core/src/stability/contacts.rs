//! Contact points of a support: given by the caller, else the model's own (the NAO's sole
//! outline), else derived from the link's primitive collision shapes.

use crate::error::{Error, Result};
use crate::math::Pose;
use crate::model::{Model, Shape};
use nalgebra::{Point3, Unit, Vector3};

/// Points sampled on each rim of a cylinder.
const RIM: usize = 16;

/// World contact points of `link` at its world pose `pose` under `gravity`.
///
/// `explicit` points (link frame) win; then the link's model contacts; then its collision
/// primitives: a box's 8 corners, a sphere's lowest point along gravity, a cylinder's two rims,
/// a capsule's lowest points of its two end spheres. Meshes are not read. No point
/// at all is an error naming the link.
pub fn world_contacts(
    model: &Model,
    link: usize,
    pose: &Pose,
    explicit: Option<&[Point3<f64>]>,
    gravity: &Unit<Vector3<f64>>,
) -> Result<Vec<Point3<f64>>> {
    let l = &model.links()[link];
    if let Some(points) = explicit.filter(|p| !p.is_empty()) {
        return Ok(points.iter().map(|p| pose * p).collect());
    }
    if !l.contacts.is_empty() {
        return Ok(l.contacts.iter().map(|p| pose * p).collect());
    }
    let g = gravity.into_inner();
    let mut out = Vec::new();
    for c in &l.collisions {
        let frame = pose * c.origin;
        match &c.shape {
            Shape::Box { size } => {
                for i in 0..8 {
                    let s = |bit: usize, half: f64| if i & bit == 0 { -half } else { half };
                    out.push(frame * Point3::new(s(1, size.x / 2.0), s(2, size.y / 2.0), s(4, size.z / 2.0)));
                }
            }
            Shape::Sphere { radius } => out.push(frame * Point3::origin() + g * *radius),
            Shape::Cylinder { radius, length } => {
                for k in 0..RIM {
                    let a = std::f64::consts::TAU * k as f64 / RIM as f64;
                    for z in [-length / 2.0, length / 2.0] {
                        out.push(frame * Point3::new(radius * a.cos(), radius * a.sin(), z));
                    }
                }
            }
            Shape::Capsule { radius, length } => {
                for z in [-length / 2.0, length / 2.0] {
                    out.push(frame * Point3::new(0.0, 0.0, z) + g * *radius);
                }
            }
            Shape::Mesh { .. } => {}
        }
    }
    if out.is_empty() {
        return Err(Error::bad_argument(
            &format!("support '{}'", l.name),
            "has no contact points: the model gives none and the link has no primitive collision shape (box, sphere, cylinder, capsule; meshes are not read); pass contacts= explicitly",
        ));
    }
    Ok(out)
}
