//! The support polygon: contact points projected on the plane normal to gravity, their convex
//! hull, and where a point lies relative to it.

use super::gravity_direction;
use crate::error::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use parry2d_f64::math::Vector as PlanePoint;
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{ConvexPolygon, Segment};
use parry2d_f64::transformation::convex_hull;

/// What the hull of the projected contacts is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolygonShape {
    /// A proper polygon with an interior (three or more non-collinear contacts).
    Polygon,
    /// All contacts on one line: a segment, no interior.
    Segment,
    /// All contacts at one point.
    Point,
}

/// The convex support polygon in plane coordinates.
///
/// The plane is normal to gravity `g`; its coordinates `(x, y)` are along `u` and `v` with
/// `u x v = -g` (up), so that counter-clockwise is as seen from above. For the default gravity
/// `-z`, `u` and `v` are the world `x` and `y` axes.
#[derive(Debug, Clone)]
pub struct SupportPolygon {
    /// Unit gravity direction.
    pub gravity: Unit<Vector3<f64>>,
    /// First plane axis.
    pub u: Vector3<f64>,
    /// Second plane axis.
    pub v: Vector3<f64>,
    /// Hull vertices, counter-clockwise (one or two for a degenerate hull).
    pub vertices: Vec<Vector2<f64>>,
    /// Polygon, segment or point.
    pub shape: PolygonShape,
    /// parry's polygon for a proper polygon: the edge normals and the distance queries.
    convex: Option<ConvexPolygon>,
}

/// Contacts all within this distance \[m\] of one point make a point hull, all within it of a
/// line a segment.
const MERGE: f64 = 1e-9;

/// The largest contact coordinate \[m\] a polygon takes (in magnitude, along either plane
/// axis). Within it, differences of points and their squares stay finite, so every length and
/// direction of the hull is a number; beyond it [`SupportPolygon::new`] refuses the point.
pub const MAX_CONTACT_COORDINATE: f64 = 1e100;

impl SupportPolygon {
    /// The polygon of `points` (world) under `gravity`. Errors when there is no point, a point
    /// is not finite or lies beyond [`MAX_CONTACT_COORDINATE`] in the plane, or the gravity is
    /// zero or not finite.
    pub fn new(points: &[Point3<f64>], gravity: Vector3<f64>) -> Result<Self> {
        let gravity = gravity_direction(gravity)?;
        let (u, v) = plane_axes(&gravity);
        let mut flat: Vec<Vector2<f64>> = Vec::with_capacity(points.len());
        for p in points {
            if p.coords.iter().any(|c| !c.is_finite()) {
                return Err(Error::NonFinite { what: "contact point".into(), value: f64::NAN });
            }
            let x = Vector2::new(p.coords.dot(&u), p.coords.dot(&v));
            if !(x.amax() <= MAX_CONTACT_COORDINATE) {
                return Err(Error::bad_argument(
                    "contacts",
                    format!(
                        "point ({:e}, {:e}, {:e}) lies beyond {MAX_CONTACT_COORDINATE:e} m, where a polygon's lengths overflow",
                        p.x, p.y, p.z
                    ),
                ));
            }
            flat.push(x);
        }
        if flat.is_empty() {
            return Err(Error::bad_argument("contacts", "must hold at least one point for a support polygon"));
        }
        let (vertices, shape, convex) = hull(&flat);
        Ok(SupportPolygon { gravity, u, v, vertices, shape, convex })
    }

    /// The plane coordinates of a world point (its ground projection, Eq. 6.15-6.16).
    pub fn project(&self, p: &Point3<f64>) -> Vector2<f64> {
        Vector2::new(p.coords.dot(&self.u), p.coords.dot(&self.v))
    }

    /// Edges as `(start vertex, inward unit normal)` of the half-planes whose intersection is
    /// the polygon; for a degenerate hull, the half-planes that meet only on it (so that a
    /// positive distance from all of them is impossible).
    pub fn half_planes(&self) -> Vec<(Vector2<f64>, Vector2<f64>)> {
        let vs = &self.vertices;
        match (&self.convex, self.shape) {
            (Some(convex), _) => vs.iter().zip(convex.normals()).map(|(a, n)| (*a, -Vector2::new(n.x, n.y))).collect(),
            (None, PolygonShape::Segment) => {
                let (a, b) = (vs[0], vs[1]);
                // The ends are distinct (farther apart than MERGE).
                let d = crate::math::unit_direction(&(b - a)).map_or(Vector2::x(), |u| u.into_inner());
                let n = Vector2::new(-d.y, d.x);
                vec![(a, n), (a, -n), (a, d), (b, -d)]
            }
            (None, _) => {
                let a = vs[0];
                [Vector2::x(), -Vector2::x(), Vector2::y(), -Vector2::y()].into_iter().map(|n| (a, n)).collect()
            }
        }
    }

    /// Signed distance of the plane point `p` to the hull boundary: positive inside (the
    /// distance to the nearest edge line, exact from the edge normals), negative outside (minus
    /// the distance to the nearest edge segment), zero on the boundary. A degenerate hull has no inside: the
    /// result is never positive. (parry's own distance inside a polygon is an EPA estimate,
    /// which is off by the sagitta on round outlines of many vertices.)
    pub fn signed_distance(&self, p: &Vector2<f64>) -> f64 {
        let vs = &self.vertices;
        let at = PlanePoint::new(p.x, p.y);
        match (&self.convex, self.shape) {
            (Some(convex), _) => {
                let inside = vs
                    .iter()
                    .zip(convex.normals())
                    .map(|(a, n)| -(n.x * (p.x - a.x) + n.y * (p.y - a.y)))
                    .fold(f64::INFINITY, f64::min);
                if inside >= 0.0 {
                    inside
                } else {
                    // The nearest edge, each in closed form (parry's polygon query iterates, and
                    // was 2.6e-9 m off on a sliver 1.2e-7 m wide that the property test drew).
                    let edge = |i: usize| {
                        let (a, b) = (vs[i], vs[(i + 1) % vs.len()]);
                        Segment::new(PlanePoint::new(a.x, a.y), PlanePoint::new(b.x, b.y))
                            .distance_to_local_point(at, true)
                    };
                    -(0..vs.len()).map(edge).fold(f64::INFINITY, f64::min)
                }
            }
            // parry asserts a segment's squared length is not zero, which ends 1e-170 apart (or
            // at coordinates so small that they are subnormal) break: then it is a point.
            (None, PolygonShape::Segment) if (vs[1] - vs[0]).norm_squared() == 0.0 => -(p - vs[0]).norm(),
            (None, PolygonShape::Segment) => {
                -Segment::new(PlanePoint::new(vs[0].x, vs[0].y), PlanePoint::new(vs[1].x, vs[1].y))
                    .distance_to_local_point(at, true)
            }
            (None, _) => -(p - vs[0]).norm(),
        }
    }

    /// The seed's inside test (Eq. 6.32-6.33): with `s_i` the sign of the cross product of edge
    /// `i` and the vector from its start to `p`, the point is inside when `n - |sum s_i| = 0`,
    /// i.e. every sign is the same and none is zero. A point on the boundary is unstable; a
    /// degenerate hull contains nothing.
    pub fn contains_seed(&self, p: &Vector2<f64>) -> bool {
        let vs = &self.vertices;
        if self.shape != PolygonShape::Polygon {
            return false;
        }
        let n = vs.len() as i64;
        let sum: i64 = (0..vs.len())
            .map(|i| {
                let (a, b) = (vs[i], vs[(i + 1) % vs.len()]);
                let cross = (b - a).perp(&(p - a));
                if cross > 0.0 {
                    1
                } else if cross < 0.0 {
                    -1
                } else {
                    0
                }
            })
            .sum();
        n - sum.abs() == 0
    }

    /// The centroid of the polygon's area (the mean of its vertices when it is degenerate).
    pub fn centroid(&self) -> Vector2<f64> {
        let vs = &self.vertices;
        let area = self.area();
        if self.shape != PolygonShape::Polygon || area <= 0.0 {
            return vs.iter().sum::<Vector2<f64>>() / vs.len() as f64;
        }
        let moment: Vector2<f64> =
            (0..vs.len()).map(|i| (vs[i] + vs[(i + 1) % vs.len()]) * vs[i].perp(&vs[(i + 1) % vs.len()])).sum();
        moment / (6.0 * area)
    }

    /// Area of the polygon [m^2] (zero when degenerate).
    pub fn area(&self) -> f64 {
        let vs = &self.vertices;
        (0..vs.len()).map(|i| vs[i].perp(&vs[(i + 1) % vs.len()])).sum::<f64>() / 2.0
    }
}

/// The plane axes `(u, v)` of a polygon under `gravity` (see [`SupportPolygon`]): `u` is the
/// world axis least aligned with gravity projected on the plane, `v = up x u`.
pub fn plane_axes(gravity: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let up = -gravity.into_inner();
    let axis = [Vector3::x(), Vector3::y(), Vector3::z()]
        .into_iter()
        .min_by(|a, b| a.dot(&up).abs().total_cmp(&b.dot(&up).abs()))
        .expect("three axes");
    let u = (axis - up * axis.dot(&up)).normalize();
    (u, up.cross(&u))
}

/// The hull of `points` (plane coordinates) in O(n log n): a point when all are within
/// [`MERGE`] of the first, a segment when all are within [`MERGE`] of a line, otherwise parry's
/// convex hull (counter-clockwise) as parry's convex polygon.
///
/// parry keeps points in the middle of an edge (two feet side by side have collinear toes), and
/// `ConvexPolygon::from_convex_hull`'s own pruning is angular (edges within about 1.7e-4 rad
/// merge), which collapses a finely sampled round outline: vertices within [`MERGE`] of the line
/// through their neighbours are dropped here instead, in one pass.
fn hull(points: &[Vector2<f64>]) -> (Vec<Vector2<f64>>, PolygonShape, Option<ConvexPolygon>) {
    let a = points[0];
    let far = points.iter().copied().max_by(|p, q| (p - a).norm().total_cmp(&(q - a).norm())).expect("a point");
    // Coordinates within MAX_CONTACT_COORDINATE keep these norms finite.
    let Some(d) = crate::math::unit_direction(&(far - a)).filter(|_| (far - a).norm() >= MERGE) else {
        return (vec![a], PolygonShape::Point, None);
    };
    let along = |p: &Vector2<f64>| d.dot(&(p - a));
    let segment = || {
        let lo = points.iter().copied().min_by(|p, q| along(p).total_cmp(&along(q))).expect("points");
        let hi = points.iter().copied().max_by(|p, q| along(p).total_cmp(&along(q))).expect("points");
        (vec![lo, hi], PolygonShape::Segment, None)
    };
    let spread = points.iter().map(|p| d.perp(&(p - a)).abs()).fold(0.0, f64::max);
    if spread < MERGE {
        return segment();
    }
    let input: Vec<PlanePoint> = points.iter().map(|p| PlanePoint::new(p.x, p.y)).collect();
    let mut ring: Vec<PlanePoint> = convex_hull(&input);
    // Start at the lowest-then-leftmost vertex, a corner of any hull.
    let lowest = |i: &usize, k: &usize| ring[*i].y.total_cmp(&ring[*k].y).then(ring[*i].x.total_cmp(&ring[*k].x));
    if let Some(first) = (0..ring.len()).min_by(lowest) {
        ring.rotate_left(first);
    }
    let on_line = |a: PlanePoint, b: PlanePoint, c: PlanePoint| {
        let (a, b, c) = (Vector2::new(a.x, a.y), Vector2::new(b.x, b.y), Vector2::new(c.x, c.y));
        crate::math::unit_direction(&(c - a)).is_none_or(|d| d.perp(&(b - a)).abs() < MERGE)
    };
    let mut kept: Vec<PlanePoint> = Vec::with_capacity(ring.len());
    for p in ring {
        while kept.len() >= 2 && on_line(kept[kept.len() - 2], kept[kept.len() - 1], p) {
            kept.pop();
        }
        kept.push(p);
    }
    while kept.len() > 3 && on_line(kept[kept.len() - 2], kept[kept.len() - 1], kept[0]) {
        kept.pop();
    }
    if kept.len() > 3 && on_line(kept[kept.len() - 1], kept[0], kept[1]) {
        kept.remove(0);
    }
    match ConvexPolygon::from_convex_polyline_unmodified(kept) {
        Some(convex) => {
            let vertices = convex.points().iter().map(|p| Vector2::new(p.x, p.y)).collect();
            (vertices, PolygonShape::Polygon, Some(convex))
        }
        // A sliver that rounds to fewer than three corners.
        None => segment(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contacts_beyond_the_largest_coordinate_are_refused_and_those_within_give_finite_hulls() {
        for far in [1e154, 1e300, -2e100] {
            let pts = [Point3::new(far, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, -1.0, 0.0)];
            assert!(matches!(SupportPolygon::new(&pts, -Vector3::z()), Err(Error::BadArgument { .. })), "{far}");
        }
        // At the bound, opposite corners: every difference and square stays finite.
        let m = MAX_CONTACT_COORDINATE;
        let pts = [Point3::new(-m, -m, 0.0), Point3::new(m, -m, 0.0), Point3::new(m, m, 0.0), Point3::new(-m, m, 0.0)];
        let s = SupportPolygon::new(&pts, -Vector3::z()).unwrap();
        assert_eq!(s.vertices.len(), 4);
        assert!(s.half_planes().iter().all(|(_, n)| (n.norm() - 1.0).abs() < 1e-12));
        assert!((s.signed_distance(&Vector2::zeros()) - m).abs() < m * 1e-12);
        assert!((s.signed_distance(&Vector2::new(3.0 * m, 0.0)) + 2.0 * m).abs() < m * 1e-12);
    }

    #[test]
    fn a_segment_of_zero_squared_length_is_measured_as_a_point() {
        // Found by the `sizes` fuzz target: hull() made a segment of two equal ends at 1e154 m
        // (the norm of their difference from another contact overflowed), and parry asserted
        // on its zero squared length.
        let a = Vector2::new(3.7e154, 2.7e154);
        let s = SupportPolygon {
            gravity: -Vector3::z_axis(),
            u: Vector3::x(),
            v: Vector3::y(),
            vertices: vec![a, a],
            shape: PolygonShape::Segment,
            convex: None,
        };
        assert!((s.signed_distance(&(a + Vector2::new(3e153, 4e153))) + 5e153).abs() < 1e140);
        assert!(s.signed_distance(&Vector2::new(f64::INFINITY, 0.0)) <= 0.0);
    }

    fn square() -> SupportPolygon {
        let pts: Vec<Point3<f64>> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)]
            .iter()
            .map(|&(x, y)| Point3::new(x, y, 0.3))
            .collect();
        SupportPolygon::new(&pts, -Vector3::z()).unwrap()
    }

    #[test]
    fn square_hull_distances_and_verdict() {
        let s = square();
        assert_eq!(s.shape, PolygonShape::Polygon);
        assert_eq!(s.vertices.len(), 4, "the interior point is not a vertex");
        assert!((s.area() - 1.0).abs() < 1e-12);
        assert!((s.signed_distance(&Vector2::new(0.5, 0.5)) - 0.5).abs() < 1e-12);
        assert!((s.signed_distance(&Vector2::new(0.5, 0.9)) - 0.1).abs() < 1e-12);
        assert!((s.signed_distance(&Vector2::new(2.0, 0.5)) + 1.0).abs() < 1e-12);
        assert!((s.signed_distance(&Vector2::new(2.0, 2.0)) + 2f64.sqrt()).abs() < 1e-12);
        assert!(s.contains_seed(&Vector2::new(0.2, 0.7)));
        assert!(!s.contains_seed(&Vector2::new(1.0, 0.5)), "on the boundary is unstable");
        assert!(!s.contains_seed(&Vector2::new(1.5, 0.5)));
    }

    #[test]
    fn points_in_the_middle_of_an_edge_are_not_vertices() {
        // Regression (found by the hull property): parry kept the midpoint of the triangle's
        // first edge as a vertex.
        let pts: Vec<Point3<f64>> = [(0.05, 0.0), (0.05, 0.025), (0.05, -0.025), (0.0, 0.0)]
            .iter()
            .map(|&(x, y)| Point3::new(x, y, 0.0))
            .collect();
        let s = SupportPolygon::new(&pts, -Vector3::z()).unwrap();
        assert_eq!(s.vertices.len(), 3, "{:?}", s.vertices);
        assert_eq!(s.half_planes().len(), 3);
        assert!((s.area() - 0.05 * 0.05 / 2.0).abs() < 1e-15);
    }

    #[test]
    fn many_contacts_on_a_circle_build_quickly() {
        // Every point is a hull vertex: an O(n^2) pass over them would take seconds.
        let n = 100_000;
        let pts: Vec<Point3<f64>> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                Point3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let t0 = std::time::Instant::now();
        let s = SupportPolygon::new(&pts, -Vector3::z()).unwrap();
        assert!(t0.elapsed() < std::time::Duration::from_secs(2), "{:?}", t0.elapsed());
        assert_eq!(s.shape, PolygonShape::Polygon);
        assert!((s.area() - std::f64::consts::PI).abs() < 1e-6);
        assert!((s.signed_distance(&Vector2::zeros()) - 1.0).abs() < 1e-6);
        assert!((s.signed_distance(&Vector2::new(2.0, 0.0)) + 1.0).abs() < 1e-6);
    }

    #[test]
    fn degenerate_hulls_have_no_inside() {
        let seg = SupportPolygon::new(
            &[Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.5, 0.0, 0.2)],
            -Vector3::z(),
        )
        .unwrap();
        assert_eq!(seg.shape, PolygonShape::Segment);
        assert_eq!(seg.signed_distance(&Vector2::new(0.5, 0.0)), 0.0);
        assert!((seg.signed_distance(&Vector2::new(0.5, 0.3)) + 0.3).abs() < 1e-12);
        assert!(!seg.contains_seed(&Vector2::new(0.5, 0.0)));
        let pt = SupportPolygon::new(&[Point3::new(1.0, 1.0, 0.0)], -Vector3::z()).unwrap();
        assert_eq!(pt.shape, PolygonShape::Point);
        assert!((pt.signed_distance(&Vector2::new(1.0, 2.0)) + 1.0).abs() < 1e-12);
        assert!(SupportPolygon::new(&[], -Vector3::z()).is_err());
        assert!(SupportPolygon::new(&[Point3::origin()], Vector3::zeros()).is_err());
    }

    #[test]
    fn other_gravity_directions_project_on_their_plane() {
        // Gravity along -x: the plane is y-z, and up x u = ... counter-clockwise seen from +x.
        let pts: Vec<Point3<f64>> =
            [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)].iter().map(|&(y, z)| Point3::new(5.0, y, z)).collect();
        let s = SupportPolygon::new(&pts, -Vector3::x()).unwrap();
        assert!((s.u.cross(&s.v) - Vector3::x()).norm() < 1e-12);
        assert!((s.area() - 0.5).abs() < 1e-12 && s.area() > 0.0);
    }
}
