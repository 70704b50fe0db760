//! The support polygon: contact points projected on the plane normal to gravity, their convex
//! hull, and where a point lies relative to it.

use super::gravity_direction;
use crate::error::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};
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
}

/// Points closer than this \[m\] count as one.
const MERGE: f64 = 1e-9;

impl SupportPolygon {
    /// The polygon of `points` (world) under `gravity`. Errors when there is no point or the
    /// gravity is zero or not finite.
    pub fn new(points: &[Point3<f64>], gravity: Vector3<f64>) -> Result<Self> {
        let gravity = gravity_direction(gravity)?;
        let up = -gravity.into_inner();
        // u: the world axis least aligned with gravity, projected on the plane.
        let axis = [Vector3::x(), Vector3::y(), Vector3::z()]
            .into_iter()
            .min_by(|a, b| a.dot(&up).abs().total_cmp(&b.dot(&up).abs()))
            .expect("three axes");
        let u = (axis - up * axis.dot(&up)).normalize();
        let v = up.cross(&u);
        let mut flat: Vec<Vector2<f64>> = Vec::with_capacity(points.len());
        for p in points {
            if p.coords.iter().any(|c| !c.is_finite()) {
                return Err(Error::NonFinite { what: "contact point".into(), value: f64::NAN });
            }
            let q = Vector2::new(p.coords.dot(&u), p.coords.dot(&v));
            if !flat.iter().any(|f| (f - q).norm() < MERGE) {
                flat.push(q);
            }
        }
        if flat.is_empty() {
            return Err(Error::InvalidArgument("the support polygon needs at least one contact point".into()));
        }
        let (vertices, shape) = hull(&flat);
        Ok(SupportPolygon { gravity, u, v, vertices, shape })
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
        match self.shape {
            PolygonShape::Polygon => (0..vs.len())
                .map(|i| {
                    let (a, b) = (vs[i], vs[(i + 1) % vs.len()]);
                    let d = direction(b - a);
                    (a, Vector2::new(-d.y, d.x))
                })
                .collect(),
            PolygonShape::Segment => {
                let (a, b) = (vs[0], vs[1]);
                let d = direction(b - a);
                let n = Vector2::new(-d.y, d.x);
                vec![(a, n), (a, -n), (a, d), (b, -d)]
            }
            PolygonShape::Point => {
                let a = vs[0];
                [Vector2::x(), -Vector2::x(), Vector2::y(), -Vector2::y()].into_iter().map(|n| (a, n)).collect()
            }
        }
    }

    /// Signed distance of the plane point `p` to the hull boundary: positive inside (the
    /// distance to the nearest edge), negative outside (minus the distance to the hull), zero on
    /// the boundary. A degenerate hull has no inside: the result is never positive.
    pub fn signed_distance(&self, p: &Vector2<f64>) -> f64 {
        let vs = &self.vertices;
        let outside = || -> f64 {
            match vs.len() {
                1 => (p - vs[0]).norm(),
                n => (0..n).map(|i| segment_distance(p, &vs[i], &vs[(i + 1) % n])).fold(f64::INFINITY, f64::min),
            }
        };
        if self.shape != PolygonShape::Polygon {
            return -outside();
        }
        let inside = self.half_planes().iter().map(|(a, n)| n.dot(&(p - a))).fold(f64::INFINITY, f64::min);
        if inside >= 0.0 { inside } else { -outside() }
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

    /// Area of the polygon [m^2] (zero when degenerate).
    pub fn area(&self) -> f64 {
        let vs = &self.vertices;
        (0..vs.len()).map(|i| vs[i].perp(&vs[(i + 1) % vs.len()])).sum::<f64>() / 2.0
    }
}

fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// The unit direction of a non-zero plane vector, scaled by its largest component first so that
/// contact points far apart (1e200 m) do not overflow the norm into a zero "direction".
fn direction(v: Vector2<f64>) -> Vector2<f64> {
    (v / v.amax()).normalize()
}

/// The hull of distinct points: parry for a proper polygon, by hand when all points are
/// collinear (where parry has no 2-D answer).
fn hull(points: &[Vector2<f64>]) -> (Vec<Vector2<f64>>, PolygonShape) {
    if points.len() == 1 {
        return (points.to_vec(), PolygonShape::Point);
    }
    // Farthest pair along the principal direction decides collinearity.
    let a = points[0];
    let far = points.iter().copied().max_by(|p, q| (p - a).norm().total_cmp(&(q - a).norm())).expect("two points");
    let d = direction(far - a);
    let spread = points.iter().map(|p| d.perp(&(p - a)).abs()).fold(0.0, f64::max);
    if spread < MERGE {
        let key = |p: &Vector2<f64>| d.dot(&(p - a));
        let lo = points.iter().copied().min_by(|p, q| key(p).total_cmp(&key(q))).expect("points");
        let hi = points.iter().copied().max_by(|p, q| key(p).total_cmp(&key(q))).expect("points");
        return (vec![lo, hi], PolygonShape::Segment);
    }
    let input: Vec<parry2d_f64::math::Vector2> =
        points.iter().map(|p| parry2d_f64::math::Vector2::new(p.x, p.y)).collect();
    let mut out: Vec<Vector2<f64>> = convex_hull(&input).into_iter().map(|p| Vector2::new(p.x, p.y)).collect();
    // parry returns counter-clockwise; make sure (the signed area is positive).
    let area: f64 = (0..out.len()).map(|i| out[i].perp(&out[(i + 1) % out.len()])).sum();
    if area < 0.0 {
        out.reverse();
    }
    // parry keeps points in the middle of an edge (two feet side by side have collinear toes):
    // drop every vertex within MERGE of the line through its neighbours, as for a segment.
    while out.len() > 3 {
        let n = out.len();
        let on_edge = |i: usize| {
            let (a, b, c) = (out[(i + n - 1) % n], out[i], out[(i + 1) % n]);
            direction(c - a).perp(&(b - a)).abs() < MERGE
        };
        match (0..n).find(|&i| on_edge(i)) {
            Some(i) => out.remove(i),
            None => break,
        };
    }
    (out, PolygonShape::Polygon)
}

#[cfg(test)]
mod tests {
    use super::*;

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
