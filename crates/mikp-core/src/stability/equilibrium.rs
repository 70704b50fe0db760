//! Static equilibrium with friction (beyond the seed): the region of centre-of-mass positions,
//! in the plane normal to gravity, at which contact forces inside the contacts' friction cones
//! balance gravity (Bretl & Lall 2008, "Testing static equilibrium for legged robots").
//!
//! For contacts `p_i` with unit normals `n_i` (pointing into the robot) and friction
//! coefficients `mu_i`, a CoM `c` is in equilibrium when forces `f_i` exist with
//!
//! - `sum f_i = -m g` and `sum (p_i - o) x f_i + (c - o) x m g = 0` (Newton-Euler, static),
//! - `f_i` in the cone `|f_t| <= mu_i f_n`, linearised as the inscribed pyramid of `sides`
//!   edges `n_i + mu_i (cos a_k t1_i + sin a_k t2_i)`, `a_k = 2 pi k / sides` (the pyramid lies
//!   inside the exact cone, so the region is conservative: every point of it is also in
//!   equilibrium under the exact cones).
//!
//! Only the CoM's two coordinates across gravity enter, and the region does not depend on the
//! mass (the cones are scale-invariant): the forces are solved for unit weight. With `o` the
//! contacts' centroid, the region is clipped to the square of half-width [`REGION_EXTENT`]
//! about `o` (contacts that pinch, such as hands pushing on opposite walls, make it unbounded).
//!
//! Iterative projection (Bretl-Lall): the region is the projection of a polytope of forces and
//! CoM, so it is a convex polygon; an LP in direction `d` gives the region's support point
//! `argmax d . c`. Starting from three directions, every edge of the inner polygon is tried in
//! its outward normal: a point beyond it is inserted as a vertex, otherwise the edge is on the
//! region's boundary. It ends with the exact polygon (to [`EDGE_TOL`]) after about two LPs per
//! vertex. The LPs share one feasible set, so the private `simplex` module runs phase 1 once and
//! warm-starts every direction from the last optimum.
//!
//! The result is a [`SupportPolygon`] in the same plane coordinates as the projected hull, so
//! its signed distance (the margin), its inside test and its half-planes (the constraint rows)
//! are those of the seed's polygon.

use super::simplex::{LpFailure, Simplex};
use super::{MAX_CONTACT_COORDINATE, SupportPolygon, gravity_direction, plane_axes};
use crate::error::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};

/// Default number of edges of a linearised friction pyramid.
pub const DEFAULT_SIDES: usize = 8;

/// Default friction coefficient of a contact whose support gives none.
pub const DEFAULT_MU: f64 = 0.7;

/// Half-width \[m\] of the square about the contacts' centroid that clips the region.
pub const REGION_EXTENT: f64 = 10.0;

/// A support point farther than this \[m\] beyond an edge of the inner polygon is a new vertex;
/// nearer, the edge is on the region's boundary.
pub const EDGE_TOL: f64 = 1e-9;

/// The most vertices the iteration adds (the region of a few contacts has far fewer; the
/// polygon at the cap is an inner approximation, still conservative).
const MAX_VERTICES: usize = 512;

/// The most force columns (contacts times sides) a region takes.
pub const MAX_FORCE_COLUMNS: usize = 1 << 16;

/// A contact point with its friction cone, in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionContact {
    /// The point \[m\].
    pub point: Point3<f64>,
    /// The normal, pointing from the environment into the robot (the direction of a pure
    /// pushing force); any non-zero length.
    pub normal: Vector3<f64>,
    /// Friction coefficient (`>= 0`; 0 is a frictionless contact).
    pub mu: f64,
}

/// Why a set of contacts has no equilibrium region.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EmptyRegion {
    /// No forces inside the friction cones balance gravity at any CoM (for example every
    /// normal horizontal without enough friction, or pointing down).
    NoEquilibrium,
    /// The LPs stalled (numerical trouble on a nearly degenerate contact set).
    Numerical,
}

impl std::fmt::Display for EmptyRegion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EmptyRegion::NoEquilibrium => {
                "no contact forces inside the friction cones balance gravity, at any centre of mass"
            }
            EmptyRegion::Numerical => "the equilibrium LPs stalled on a nearly degenerate contact set",
        })
    }
}

/// The friction pyramid's edges at one contact: `n + mu (cos a_k t1 + sin a_k t2)`.
fn pyramid(normal: &Unit<Vector3<f64>>, mu: f64, sides: usize) -> impl Iterator<Item = Vector3<f64>> + '_ {
    let (t1, t2) = plane_axes(&-*normal);
    (0..sides).map(move |k| {
        let a = std::f64::consts::TAU * k as f64 / sides as f64;
        normal.into_inner() + mu * (a.cos() * t1 + a.sin() * t2)
    })
}

/// A friction coefficient must be finite and `>= 0`; `what` names it in the error.
pub fn check_mu(mu: f64, what: &str) -> Result<()> {
    if mu.is_finite() && mu >= 0.0 {
        Ok(())
    } else {
        Err(Error::bad_argument(what, format!("must be finite and >= 0, got {mu}")))
    }
}

/// A pyramid has 3 to 256 sides.
pub fn check_sides(sides: usize) -> Result<()> {
    if (3..=256).contains(&sides) {
        Ok(())
    } else {
        Err(Error::bad_argument("sides", format!("must be from 3 to 256, got {sides}")))
    }
}

fn check(contacts: &[FrictionContact], sides: usize) -> Result<Vec<Unit<Vector3<f64>>>> {
    if contacts.is_empty() {
        return Err(Error::bad_argument("contacts", "must hold at least one contact for an equilibrium region"));
    }
    check_sides(sides)?;
    if contacts.len().saturating_mul(sides) > MAX_FORCE_COLUMNS {
        return Err(Error::bad_argument(
            "contacts",
            format!("{} contacts of {sides} sides exceed {MAX_FORCE_COLUMNS} force columns", contacts.len()),
        ));
    }
    contacts
        .iter()
        .map(|c| {
            if let Some(v) = c.point.iter().chain(c.normal.iter()).find(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: "contact point or normal".into(), value: *v });
            }
            if c.point.coords.amax() > MAX_CONTACT_COORDINATE {
                return Err(Error::bad_argument(
                    "contacts",
                    format!("point {:?} lies beyond {MAX_CONTACT_COORDINATE:e} m", c.point),
                ));
            }
            check_mu(c.mu, "mu")?;
            crate::math::unit_direction(&c.normal).ok_or_else(|| Error::bad_argument("normals", "must not be zero"))
        })
        .collect()
}

/// The static-equilibrium CoM region of `contacts` under `gravity` with `sides`-edged
/// friction pyramids (see the module documentation), as a polygon in the plane coordinates of
/// [`SupportPolygon`].
///
/// Errors: no contact, `sides` outside 3..=256, too many columns, non-finite or far points,
/// zero normals, a negative or non-finite `mu`, zero gravity; an empty region is
/// [`Error::NoEquilibrium`] with its reason. A region of no area (one contact, contacts on a
/// line without friction) is a segment or point polygon, which contains nothing.
pub fn equilibrium_region(contacts: &[FrictionContact], gravity: Vector3<f64>, sides: usize) -> Result<SupportPolygon> {
    let normals = check(contacts, sides)?;
    let g = gravity_direction(gravity)?;
    let up = -g.into_inner();
    let (u, v) = plane_axes(&g);
    let o = contacts.iter().map(|c| c.point.coords).sum::<Vector3<f64>>() / contacts.len() as f64;
    let forces = contacts.len() * sides;
    let (x, cols) = (forces, forces + 4);
    let r = REGION_EXTENT;
    // Rows: force (3), torque about o (3), the clipping square's upper bounds (2).
    let mut a = vec![0.0; 8 * cols];
    for (i, (c, n)) in contacts.iter().zip(&normals).enumerate() {
        let arm = c.point.coords - o;
        for (k, e) in pyramid(n, c.mu, sides).enumerate() {
            let t = arm.cross(&e);
            for d in 0..3 {
                a[d * cols + i * sides + k] = e[d];
                a[(3 + d) * cols + i * sides + k] = t[d];
            }
        }
    }
    // The CoM offset (x' - R) u + (y' - R) v from o, with x', y' in [0, 2R]: its moment of the
    // unit weight -up is (x' - R) v - (y' - R) u.
    for d in 0..3 {
        a[(3 + d) * cols + x] = v[d];
        a[(3 + d) * cols + x + 1] = -u[d];
    }
    a[6 * cols + x] = 1.0;
    a[6 * cols + x + 2] = 1.0;
    a[7 * cols + x + 1] = 1.0;
    a[7 * cols + x + 3] = 1.0;
    let rv = r * (v - u);
    let b = [up.x, up.y, up.z, rv.x, rv.y, rv.z, 2.0 * r, 2.0 * r];
    let mut lp = Simplex::feasible(&a, &b, cols).map_err(|f| Error::NoEquilibrium(empty(f)))?;
    let mut cost = vec![0.0; cols];
    let mut support = |d: Vector2<f64>| -> Result<Vector2<f64>> {
        cost[x] = -d.x;
        cost[x + 1] = -d.y;
        lp.minimise(&cost).map_err(|f| Error::NoEquilibrium(empty(f)))?;
        Ok(Vector2::new(lp.value(x) - r, lp.value(x + 1) - r))
    };
    // The inner polygon, counter-clockwise, with whether each edge (to the next) is final.
    let mut ring: Vec<(Vector2<f64>, bool)> = Vec::new();
    for k in 0..3 {
        let a = std::f64::consts::TAU * k as f64 / 3.0;
        let p = support(Vector2::new(a.cos(), a.sin()))?;
        if ring.iter().all(|(q, _)| (p - q).norm() > EDGE_TOL) {
            ring.push((p, false));
        }
    }
    while ring.len() > 1 && ring.len() < MAX_VERTICES {
        let Some(i) = ring.iter().position(|(_, done)| !done) else { break };
        let (a, b) = (ring[i].0, ring[(i + 1) % ring.len()].0);
        let Some(along) = crate::math::unit_direction(&(b - a)) else {
            ring[i].1 = true;
            continue;
        };
        let outward = Vector2::new(along.y, -along.x);
        let p = support(outward)?;
        if outward.dot(&(p - a)) > EDGE_TOL {
            ring.insert(i + 1, (p, false));
        } else {
            ring[i].1 = true;
        }
    }
    let centre = Vector2::new(o.dot(&u), o.dot(&v));
    let points: Vec<Point3<f64>> =
        ring.iter().map(|(p, _)| Point3::from(u * (centre.x + p.x) + v * (centre.y + p.y))).collect();
    SupportPolygon::new(&points, gravity)
}

fn empty(f: LpFailure) -> EmptyRegion {
    match f {
        LpFailure::Infeasible => EmptyRegion::NoEquilibrium,
        // The clipping square bounds every direction: unbounded is numerical too.
        LpFailure::Unbounded | LpFailure::Stalled => EmptyRegion::Numerical,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor(points: &[(f64, f64, f64)], mu: f64) -> Vec<FrictionContact> {
        points
            .iter()
            .map(|&(x, y, z)| FrictionContact { point: Point3::new(x, y, z), normal: Vector3::z(), mu })
            .collect()
    }

    #[test]
    fn coplanar_horizontal_contacts_give_their_hull_for_any_friction() {
        let pts = [(0.0, 0.0, 0.1), (0.3, 0.0, 0.1), (0.3, 0.2, 0.1), (0.0, 0.2, 0.1), (0.1, 0.1, 0.1)];
        let hull =
            SupportPolygon::new(&floor(&pts, 0.0).iter().map(|c| c.point).collect::<Vec<_>>(), -Vector3::z()).unwrap();
        for mu in [0.0, 0.3, 10.0] {
            let region = equilibrium_region(&floor(&pts, mu), -Vector3::z(), DEFAULT_SIDES).unwrap();
            assert_eq!(region.vertices.len(), 4, "{mu}: {:?}", region.vertices);
            for a in &region.vertices {
                assert!(hull.vertices.iter().any(|b| (a - b).norm() < 1e-9), "{mu}: {a} not a hull vertex");
            }
        }
    }

    #[test]
    fn a_hand_on_a_wall_moves_the_region_toward_it_only_with_friction() {
        // Feet on the floor over x in [0, 0.2], a hand on a wall at x = 0.8 pushing back (-x).
        let mut c = floor(&[(0.0, -0.1, 0.0), (0.2, -0.1, 0.0), (0.2, 0.1, 0.0), (0.0, 0.1, 0.0)], 0.7);
        let hand = FrictionContact { point: Point3::new(0.8, 0.0, 1.2), normal: -Vector3::x(), mu: 0.7 };
        c.push(hand);
        let region = equilibrium_region(&c, -Vector3::z(), DEFAULT_SIDES).unwrap();
        let far = region.vertices.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
        assert!(far > 0.3, "friction on the wall holds a CoM beyond the feet: {far}");
        c.iter_mut().for_each(|c| c.mu = 0.0);
        let region = equilibrium_region(&c, -Vector3::z(), DEFAULT_SIDES).unwrap();
        let far = region.vertices.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
        assert!((far - 0.2).abs() < 1e-9, "a frictionless wall only pushes: {far}");
    }

    #[test]
    fn empty_and_degenerate_contact_sets() {
        let down = [FrictionContact { point: Point3::origin(), normal: -Vector3::z(), mu: 0.5 }];
        assert!(matches!(
            equilibrium_region(&down, -Vector3::z(), 4),
            Err(Error::NoEquilibrium(EmptyRegion::NoEquilibrium))
        ));
        let wall = [FrictionContact { point: Point3::origin(), normal: Vector3::x(), mu: 0.5 }];
        assert!(matches!(equilibrium_region(&wall, -Vector3::z(), 4), Err(Error::NoEquilibrium(_))));
        let one = equilibrium_region(&floor(&[(0.5, 0.5, 0.0)], 0.7), -Vector3::z(), 4).unwrap();
        assert_eq!(one.shape, super::super::PolygonShape::Point);
        assert!((one.vertices[0] - Vector2::new(0.5, 0.5)).norm() < 1e-9);
        assert!(!one.contains_seed(&Vector2::new(0.5, 0.5)));
        for bad in [f64::NAN, -0.1, f64::INFINITY] {
            assert!(equilibrium_region(&floor(&[(0.0, 0.0, 0.0)], bad), -Vector3::z(), 4).is_err());
        }
        let zero = [FrictionContact { point: Point3::origin(), normal: Vector3::zeros(), mu: 0.5 }];
        assert!(equilibrium_region(&zero, -Vector3::z(), 4).is_err());
        assert!(equilibrium_region(&[], -Vector3::z(), 4).is_err());
        assert!(equilibrium_region(&floor(&[(0.0, 0.0, 0.0)], 0.5), -Vector3::z(), 2).is_err());
        assert!(equilibrium_region(&floor(&[(0.0, 0.0, 0.0)], 0.5), Vector3::zeros(), 4).is_err());
    }

    #[test]
    fn opposite_walls_pinch_an_unbounded_region_clipped_to_the_square() {
        let c = [
            FrictionContact { point: Point3::new(-0.5, 0.0, 1.0), normal: Vector3::x(), mu: 1.0 },
            FrictionContact { point: Point3::new(0.5, 0.0, 1.0), normal: -Vector3::x(), mu: 1.0 },
            FrictionContact { point: Point3::new(-0.5, 0.0, 0.0), normal: Vector3::x(), mu: 1.0 },
            FrictionContact { point: Point3::new(0.5, 0.0, 0.0), normal: -Vector3::x(), mu: 1.0 },
        ];
        let region = equilibrium_region(&c, -Vector3::z(), 4).unwrap();
        let reach = region.vertices.iter().map(|p| p.amax()).fold(0.0, f64::max);
        assert!((reach - REGION_EXTENT).abs() < 1e-6, "{:?}", region.vertices);
    }
}
