//! Contact points of a support: given by the caller, else the model's own (the NAO's sole
//! outline), else derived from the link's collision shapes (or, for a link without shapes
//! such as a sole frame, from those of the links fixed to it).

use crate::error::{Error, Result};
use crate::math::Pose;
use crate::model::{JointKind, Model, Shape};
use nalgebra::{Point3, Unit, Vector3};

/// Points sampled on each rim of a cylinder.
const RIM: usize = 16;

/// A mesh's contact points are its hull vertices within this distance \[m\] of its lowest
/// one along gravity: the outline of a sole.
pub const SOLE_BAND: f64 = 0.005;

/// `link` and the links fixed to it (through fixed joints only, up or down the tree), with
/// their poses in `link`'s frame.
fn rigid_group(model: &Model, link: usize) -> Vec<(usize, Pose)> {
    let mut out = vec![(link, Pose::identity())];
    let mut k = 0;
    while k < out.len() {
        let (l, pose) = out[k];
        for j in model.joints().iter().filter(|j| j.kind == JointKind::Fixed) {
            let next = if j.parent == l {
                (j.child, pose * j.origin)
            } else if j.child == l {
                (j.parent, pose * j.origin.inverse())
            } else {
                continue;
            };
            if out.iter().all(|(m, _)| *m != next.0) {
                out.push(next);
            }
        }
        k += 1;
    }
    out
}

/// World contact points of `link` at its world pose `pose` under `gravity`.
///
/// `explicit` points (link frame) win; then the link's model contacts; then its collision
/// shapes: a box's 8 corners, a sphere's lowest point along gravity, a cylinder's two rims,
/// a capsule's lowest points of its two end spheres, a mesh's hull vertices within
/// [`SOLE_BAND`] of its lowest one. A link without shapes (a sole frame) takes the shapes of
/// the links fixed to it. No point at all is an error naming the link.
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
    let group = rigid_group(model, link);
    let shaped = if l.collisions.is_empty() { &group[..] } else { &group[..1] };
    let shapes = shaped.iter().flat_map(|(m, rel)| model.links()[*m].collisions.iter().map(move |c| (rel, c)));
    for (rel, c) in shapes {
        let frame = pose * rel * c.origin;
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
            Shape::Mesh { hull, .. } => {
                let world: Vec<Point3<f64>> = hull.iter().map(|p| frame * p).collect();
                let lowest = world.iter().map(|p| g.dot(&p.coords)).fold(f64::NEG_INFINITY, f64::max);
                out.extend(world.into_iter().filter(|p| g.dot(&p.coords) >= lowest - SOLE_BAND));
            }
        }
    }
    if out.is_empty() {
        return Err(Error::bad_argument(
            &format!("support '{}'", l.name),
            "has no contact points: the model gives none and neither the link nor a link fixed to it has a collision shape (a mesh counts once loaded from its file); pass contacts= explicitly",
        ));
    }
    Ok(out)
}
