//! Collision geometry and distance queries on parry3d (f64): the robot's volume, obstacles,
//! which link pairs are checked, signed distances with witness points, and the collision
//! constraints `d_ij(q) >= margin` of the solver.
//!
//! - [`CollisionModel`]: one convex shape per URDF `<collision>` element (boxes, spheres,
//!   cylinders and capsules as they are, meshes as their convex hull, see
//!   [`crate::model::mesh`], or as the parts of their convex decomposition, see
//!   [`decompose`]), grouped by link, and the link pairs checked ([`pairs`]). A model
//!   builds it once, on first use ([`Model::collision`]).
//! - [`Obstacle`]: a fixed shape in the world (box, sphere, capsule, cylinder, convex hull of
//!   vertices, half-space).
//! - [`CollisionModel::self_distances`] and [`CollisionModel::obstacle_distances`]: the signed
//!   distance (negative: penetration depth) of every checked pair closer than a cutoff, with
//!   world witness points, after a broad phase on world bounding boxes, so that far pairs cost
//!   one box test.
//! - [`CollisionConstraint`]: the inequality rows of the solver.
//! - [`Simplification`]: bounding capsules or spheres in place of the shapes, for speed
//!   ([`Model::with_simplified_collision`]).

mod constraint;
pub mod decompose;
mod hull;
mod obstacle;
pub mod pairs;
pub mod simplify;

pub use constraint::CollisionConstraint;
pub use decompose::Decomposition;
pub use obstacle::{Obstacle, ObstacleShape};
pub use simplify::Simplification;

use crate::math::Pose;
use crate::model::{Model, Shape};
use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::shape::SharedShape;
use std::ops::Range;

/// parry's pose of a nalgebra pose.
pub(crate) fn to_parry(pose: &Pose) -> parry3d_f64::math::Pose {
    let (t, r) = (pose.translation.vector, pose.rotation);
    parry3d_f64::math::Pose::from_parts(
        parry3d_f64::math::Vector::new(t.x, t.y, t.z),
        parry3d_f64::math::Rot3::from_xyzw(r.i, r.j, r.k, r.w),
    )
}

fn to_point(v: parry3d_f64::math::Vector) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

/// parry's convex shape for a URDF primitive in its own frame (a cylinder's and a capsule's
/// axis is z; parry's cylinder is along y, so it is turned), with the pose correction to apply
/// after the shape's origin. `None` for a mesh without a loaded hull.
pub(crate) fn convex_shape(shape: &Shape) -> Option<(SharedShape, Pose)> {
    use nalgebra::{UnitQuaternion, Vector3 as V};
    let identity = Pose::identity();
    Some(match shape {
        Shape::Box { size } => (SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0), identity),
        Shape::Sphere { radius } => (SharedShape::ball(*radius), identity),
        Shape::Capsule { radius, length } => (SharedShape::capsule_z(length / 2.0, *radius), identity),
        Shape::Cylinder { radius, length } => {
            let y_to_z = UnitQuaternion::from_axis_angle(&V::x_axis(), std::f64::consts::FRAC_PI_2);
            (SharedShape::cylinder(length / 2.0, *radius), Pose::from_parts(nalgebra::Translation3::identity(), y_to_z))
        }
        Shape::Mesh { hull, .. } => (SharedShape::convex_hull(&to_vectors(hull))?, identity),
    })
}

/// parry's vectors of nalgebra points.
pub(crate) fn to_vectors(points: &[Point3<f64>]) -> Vec<parry3d_f64::math::Vector> {
    points.iter().map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z)).collect()
}

/// One convex shape fixed to a link.
#[derive(Clone)]
struct Body {
    link: usize,
    /// Pose of the shape in the link frame.
    origin: Pose,
    shape: SharedShape,
    /// The shape's box in its own frame: its world box is this box turned, not a pass over
    /// a hull's vertices.
    local_box: Aabb,
    /// A hull's fast support function (see [`hull`]), `None` for the primitives.
    hull: Option<hull::Hull>,
}

impl Body {
    fn new(link: usize, origin: Pose, shape: SharedShape) -> Self {
        let hull = shape.as_convex_polyhedron().map(hull::Hull::new);
        Body { link, origin, local_box: shape.compute_local_aabb(), shape, hull }
    }

    fn solid(&self) -> Solid<'_> {
        Solid { shape: &self.shape, hull: self.hull.as_ref() }
    }
}

/// A convex solid placed for a distance query: its shape and, for a hull, its fast support
/// function.
#[derive(Clone, Copy)]
struct Solid<'s> {
    shape: &'s SharedShape,
    hull: Option<&'s hull::Hull>,
}

/// The support function GJK asks of a solid: its hull's warm-started one, or the primitive's
/// own.
fn support<'w>(warm: &'w Option<hull::Warm<'w>>, solid: Solid<'w>) -> Option<&'w dyn parry3d_f64::shape::SupportMap> {
    match warm {
        Some(w) => Some(w),
        None => solid.shape.as_support_map(),
    }
}

/// parry's contact of two placed solids within `cutoff` (world witness points); a hull against
/// anything but a ball runs GJK (and EPA when they overlap) on the hull's fast support function,
/// the rest goes through parry's dispatcher.
fn contact(
    pos1: &parry3d_f64::math::Pose,
    a: Solid<'_>,
    pos2: &parry3d_f64::math::Pose,
    b: Solid<'_>,
    cutoff: f64,
) -> Option<parry3d_f64::query::Contact> {
    let balls = a.shape.as_ball().is_some() || b.shape.as_ball().is_some();
    let (warm_a, warm_b) = (a.hull.map(hull::Warm::new), b.hull.map(hull::Warm::new));
    match (a.hull.is_some() || b.hull.is_some(), balls, support(&warm_a, a), support(&warm_b, b)) {
        (true, false, Some(s1), Some(s2)) => {
            let mut c =
                parry3d_f64::query::details::contact_support_map_support_map(&pos1.inv_mul(pos2), s1, s2, cutoff)?;
            c.transform_by_mut(pos1, pos2);
            Some(c)
        }
        _ => parry3d_f64::query::contact(pos1, &**a.shape, pos2, &**b.shape, cutoff).ok().flatten(),
    }
}

/// What a distance is measured to: a link of the model or an obstacle (by index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Party {
    /// A link, by index in [`Model::links`].
    Link(usize),
    /// An obstacle, by index in the obstacle list of the query.
    Obstacle(usize),
}

/// The signed distance of two parties and its witness points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// The first party: a link, by index in [`Model::links`].
    pub a: usize,
    /// The second party (a link or an obstacle).
    pub b: Party,
    /// Signed distance \[m\]: positive apart, negative the penetration depth.
    pub distance: f64,
    /// Witness point on `a`, world \[m\].
    pub point_a: Point3<f64>,
    /// Witness point on `b`, world \[m\].
    pub point_b: Point3<f64>,
    /// Unit direction from `a` towards `b` along which the distance grows (world).
    pub normal: Vector3<f64>,
}

/// The world poses and bounding boxes of the bodies at one configuration.
struct Placed {
    poses: Vec<parry3d_f64::math::Pose>,
    boxes: Vec<Aabb>,
}

/// The robot's collision shapes and the link pairs checked for self-collision.
#[derive(Clone)]
pub struct CollisionModel {
    bodies: Vec<Body>,
    /// For each link, its bodies' range in `bodies`.
    link_bodies: Vec<Range<usize>>,
    /// The link pairs checked for self-collision (`a < b`).
    pairs: Vec<(usize, usize)>,
    /// How far apart each pair can get ([`pairs::pair_reach`]), found on first use.
    reach: std::sync::OnceLock<Vec<f64>>,
}

impl std::fmt::Debug for CollisionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionModel").field("bodies", &self.bodies.len()).field("pairs", &self.pairs).finish()
    }
}

impl CollisionModel {
    /// The collision shapes of `model`'s links and its checked pairs (see [`pairs`]).
    /// Prefer [`Model::collision`], which builds it once.
    pub fn new(model: &Model) -> Self {
        let mut bodies = Vec::new();
        let mut link_bodies = Vec::with_capacity(model.links().len());
        for (i, link) in model.links().iter().enumerate() {
            let start = bodies.len();
            for g in &link.collisions {
                match &g.shape {
                    Shape::Mesh { parts, .. } if !parts.is_empty() => {
                        let hulls = parts.iter().filter_map(|part| SharedShape::convex_hull(&to_vectors(part)));
                        bodies.extend(hulls.map(|shape| Body::new(i, g.origin, shape)));
                    }
                    shape => bodies.extend(convex_shape(shape).map(|(shape, fix)| Body::new(i, g.origin * fix, shape))),
                }
            }
            link_bodies.push(start..bodies.len());
        }
        let mut cm = CollisionModel { bodies, link_bodies, pairs: Vec::new(), reach: Default::default() };
        cm.pairs = pairs::checked_pairs(model, &cm);
        cm
    }

    /// The link pairs checked for self-collision, `(a, b)` link indices with `a < b`.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// Whether link `link` has a collision shape.
    pub fn has_geometry(&self, link: usize) -> bool {
        !self.link_bodies[link].is_empty()
    }

    /// The radius about `link`'s origin of a ball holding all its shapes \[m\] (0 without
    /// shapes).
    pub fn link_radius(&self, link: usize) -> f64 {
        self.link_bodies[link]
            .clone()
            .map(|i| {
                let b = &self.bodies[i];
                let sphere = b.shape.compute_local_bounding_sphere();
                let c = sphere.center();
                (b.origin * Point3::new(c.x, c.y, c.z)).coords.norm() + sphere.radius()
            })
            .fold(0.0, f64::max)
    }

    /// Indices of the links with a collision shape.
    pub fn links_with_geometry(&self) -> Vec<usize> {
        (0..self.link_bodies.len()).filter(|&l| self.has_geometry(l)).collect()
    }

    fn place(&self, link_poses: &[Pose]) -> Placed {
        let poses: Vec<_> = self.bodies.iter().map(|b| to_parry(&(link_poses[b.link] * b.origin))).collect();
        let boxes = self.bodies.iter().zip(&poses).map(|(b, p)| b.local_box.transform_by(p)).collect();
        Placed { poses, boxes }
    }

    /// The closest pair of bodies between `a`'s bodies and the solids `others` (pose, solid,
    /// box), if closer than `cutoff`.
    fn closest<'s>(
        &self,
        placed: &Placed,
        a: usize,
        others: impl Iterator<Item = (parry3d_f64::math::Pose, Solid<'s>, Aabb)> + Clone,
        b: Party,
        cutoff: f64,
    ) -> Option<Proximity> {
        let mut best: Option<Proximity> = None;
        let cutoff = cutoff.clamp(0.0, 1e100);
        for i in self.link_bodies[a].clone() {
            let reach = placed.boxes[i].loosened(cutoff);
            for (pose, solid, bbox) in others.clone() {
                if !reach.intersects(&bbox) {
                    continue;
                }
                let Some(c) = contact(&placed.poses[i], self.bodies[i].solid(), &pose, solid, cutoff) else {
                    continue;
                };
                // The distance along the normal between the witness points: parry's own `dist`
                // is off for a ball deep in a half-space (0.31: -0.15 for a 5 cm penetration).
                let dist = (c.point2 - c.point1).dot(c.normal1);
                if dist <= cutoff && best.is_none_or(|p| dist < p.distance) {
                    best = Some(Proximity {
                        a,
                        b,
                        distance: dist,
                        point_a: to_point(c.point1),
                        point_b: to_point(c.point2),
                        normal: Vector3::new(c.normal1.x, c.normal1.y, c.normal1.z),
                    });
                }
            }
        }
        best
    }

    /// The signed distance of link `a` to the plane `normal . x = offset` (obstacle `k`, the
    /// solid on the side opposite `normal`), if below `cutoff`: the lowest support point of
    /// each body along `normal`, exact for convex shapes. (parry 0.31's half-space contact
    /// gives wrong witness points for shapes turned in the world.)
    fn to_plane(
        &self,
        placed: &Placed,
        a: usize,
        normal: &Vector3<f64>,
        offset: f64,
        k: usize,
        cutoff: f64,
    ) -> Option<Proximity> {
        let down = parry3d_f64::math::Vector::new(-normal.x, -normal.y, -normal.z);
        let mut best: Option<Proximity> = None;
        for i in self.link_bodies[a].clone() {
            let shape = &self.bodies[i].shape;
            let low = match shape.as_support_map() {
                Some(s) => to_point(s.support_point(&placed.poses[i], down)),
                None => continue,
            };
            let distance = normal.dot(&low.coords) - offset;
            if distance <= cutoff && best.is_none_or(|p| distance < p.distance) {
                best = Some(Proximity {
                    a,
                    b: Party::Obstacle(k),
                    distance,
                    point_a: low,
                    point_b: low - normal * distance,
                    normal: -normal,
                });
            }
        }
        best
    }

    /// Every checked self-collision pair (by index in [`CollisionModel::pairs`]) whose signed
    /// distance at the world link poses `link_poses` is below `cutoff` (`f64::INFINITY` for
    /// all), with its proximity: for links of several shapes, the closest pair of shapes.
    pub fn self_distances(&self, link_poses: &[Pose], cutoff: f64) -> Vec<(usize, Proximity)> {
        self.pair_distances(link_poses, 0..self.pairs.len(), cutoff)
    }

    /// [`CollisionModel::self_distances`] over the checked pairs `which` only (indices in
    /// [`CollisionModel::pairs`]).
    pub fn pair_distances(
        &self,
        link_poses: &[Pose],
        which: impl IntoIterator<Item = usize>,
        cutoff: f64,
    ) -> Vec<(usize, Proximity)> {
        let placed = self.place(link_poses);
        let mut out = Vec::new();
        for k in which {
            let (a, b) = self.pairs[k];
            let others =
                self.link_bodies[b].clone().map(|j| (placed.poses[j], self.bodies[j].solid(), placed.boxes[j]));
            if let Some(p) = self.closest(&placed, a, others, Party::Link(b), cutoff) {
                out.push((k, p));
            }
        }
        out
    }

    /// For every link with a collision shape (in index order) and every obstacle, the pairs
    /// closer than `cutoff`, as `(link, obstacle, proximity)`; half-spaces are not checked
    /// against the links in `floor_exempt` (supports standing on the floor).
    pub fn obstacle_distances(
        &self,
        link_poses: &[Pose],
        obstacles: &[Obstacle],
        floor_exempt: &[usize],
        cutoff: f64,
    ) -> Vec<(usize, usize, Proximity)> {
        let placed = self.place(link_poses);
        let world: Vec<_> = obstacles.iter().map(|o| (to_parry(o.placement()), o.shape())).collect();
        let boxes: Vec<_> = world.iter().map(|(p, s)| s.compute_aabb(p)).collect();
        let mut out = Vec::new();
        for a in self.links_with_geometry() {
            for (k, o) in obstacles.iter().enumerate() {
                if o.is_half_space() && floor_exempt.contains(&a) {
                    continue;
                }
                let found = match o.shape {
                    ObstacleShape::HalfSpace { normal, offset } => {
                        self.to_plane(&placed, a, &normal, offset, k, cutoff)
                    }
                    _ => {
                        let solid = Solid { shape: world[k].1, hull: None };
                        let other = std::iter::once((world[k].0, solid, boxes[k]));
                        self.closest(&placed, a, other, Party::Obstacle(k), cutoff)
                    }
                };
                if let Some(p) = found {
                    out.push((a, k, p));
                }
            }
        }
        out
    }

    /// Whether two links' shapes intersect at `link_poses` (the pair sampling's test).
    pub(crate) fn intersecting(&self, placed: &[(parry3d_f64::math::Pose, Aabb)], a: usize, b: usize) -> bool {
        self.link_bodies[a].clone().any(|i| {
            self.link_bodies[b].clone().any(|j| {
                placed[i].1.intersects(&placed[j].1)
                    && parry3d_f64::query::intersection_test(
                        &placed[i].0,
                        &*self.bodies[i].shape,
                        &placed[j].0,
                        &*self.bodies[j].shape,
                    )
                    .is_ok_and(|hit| hit.intersecting)
            })
        })
    }

    /// The world pose and box of every body at `link_poses` (for [`CollisionModel::intersecting`]).
    pub(crate) fn placed_bodies(&self, link_poses: &[Pose]) -> Vec<(parry3d_f64::math::Pose, Aabb)> {
        let p = self.place(link_poses);
        p.poses.into_iter().zip(p.boxes).collect()
    }
}

impl Model {
    /// The model's collision shapes and checked pairs, built on first use and kept (the pair
    /// sampling of a model without SRDF takes a moment).
    pub fn collision(&self) -> &std::sync::Arc<CollisionModel> {
        self.collision_cache().get_or_init(|| std::sync::Arc::new(CollisionModel::new(self)))
    }

    /// For every checked self-collision pair ([`CollisionModel::pairs`]), the largest distance
    /// of its links found over sampled configurations (those of [`pairs`]), up to
    /// [`pairs::REACH_CAP`] \[m\]: a pair below a margin is never that far apart. Found on
    /// first use (0.2 s for G1, whose tight pairs are measured at every sample) and kept.
    ///
    /// ```
    /// let nao = mikp_core::models::nao();
    /// let reach = nao.pair_reach();
    /// assert_eq!(reach.len(), nao.collision().pairs().len());
    /// assert!(reach.iter().all(|&r| r <= mikp_core::collision::pairs::REACH_CAP));
    /// ```
    pub fn pair_reach(&self) -> &[f64] {
        let cm = self.collision();
        cm.reach.get_or_init(|| pairs::pair_reach(self, cm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::KinematicsData;
    use nalgebra::Translation3;

    const URDF: &str = r#"<robot name="r">
      <link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <link name="mid"/>
      <link name="arm"><collision><origin xyz="0 0 0.5"/><geometry><box size="0.1 0.1 0.2"/></geometry></collision></link>
      <link name="tip"><collision><origin xyz="0 0 0.9"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision></link>
      <joint name="f" type="fixed"><parent link="base"/><child link="mid"/></joint>
      <joint name="j1" type="revolute"><parent link="mid"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
    </robot>"#;

    #[test]
    fn adjacent_links_skip_shapeless_frames_and_far_pair_is_sampled() {
        let model = Model::from_urdf_str(URDF).unwrap();
        let cm = model.collision();
        let (base, arm, tip) = (0, 2, 3);
        assert!(pairs::adjacent(&model, cm, base, arm), "the shapeless 'mid' does not separate them");
        assert!(!pairs::adjacent(&model, cm, base, tip));
        // The tip's cylinder (0.9 m beyond its joint, 1 m out) folds back onto the base sphere
        // near j2 = ±pi: sometimes in collision.
        assert_eq!(cm.pairs(), &[(base, tip)]);
    }

    #[test]
    fn signed_distance_and_witness_points() {
        let model = Model::from_urdf_str(URDF).unwrap();
        let cm = model.collision();
        let mut data = KinematicsData::new(&model);
        data.update(&model, &[0.0, 0.0], &Pose::identity()).unwrap();
        let d = cm.self_distances(&data.link_poses, f64::INFINITY);
        // Cylinder (radius 0.05, length 0.2) centred 1.9 m above the base sphere (radius 0.1).
        assert_eq!(d.len(), 1);
        assert!((d[0].1.distance - (1.8 - 0.1)).abs() < 1e-9, "{:?}", d[0]);
        assert!((d[0].1.point_a.z - 0.1).abs() < 1e-9 && (d[0].1.point_b.z - 1.8).abs() < 1e-9);
        assert!((d[0].1.normal - Vector3::z()).norm() < 1e-9);
        assert!(cm.self_distances(&data.link_poses, 1.5).is_empty(), "beyond the cutoff");
        // A sphere obstacle penetrating the arm's box (box x half side 0.05, sphere radius 0.1 at x = 0.1).
        let ball = Obstacle::new(
            ObstacleShape::Sphere { radius: 0.1 },
            Pose::from_parts(Translation3::new(0.1, 0.0, 0.5), nalgebra::UnitQuaternion::identity()),
            Some("ball".into()),
        )
        .unwrap();
        let floor =
            Obstacle::new(ObstacleShape::HalfSpace { normal: Vector3::z(), offset: -0.05 }, Pose::identity(), None)
                .unwrap();
        let d = cm.obstacle_distances(&data.link_poses, &[ball, floor], &[], f64::INFINITY);
        let get = |l: usize, o: usize| d.iter().find(|x| x.0 == l && x.1 == o).unwrap().2;
        assert!((get(2, 0).distance - (-0.05)).abs() < 1e-6, "{:?}", get(2, 0));
        assert!((get(0, 1).distance - (-0.05)).abs() < 1e-9, "base sphere 5 cm into the floor: {:?}", get(0, 1));
        assert!((get(3, 1).distance - (1.8 + 0.05)).abs() < 1e-9, "cylinder bottom at z = 1.8: {:?}", get(3, 1));
        assert!(
            cm.obstacle_distances(
                &data.link_poses,
                &[Obstacle::new(
                    ObstacleShape::HalfSpace { normal: Vector3::z(), offset: 0.0 },
                    Pose::identity(),
                    None
                )
                .unwrap()],
                &[0],
                1.0
            )
            .iter()
            .all(|x| x.0 != 0),
            "supports are exempt from half-spaces"
        );
    }
}
