//! Whole-body static stability (seed section 6.4): the ground-projected centre of mass (GCoM,
//! Eq. 6.14-6.16) must lie inside the support polygon, the convex hull of every support's
//! contact points projected on the plane normal to gravity.
//!
//! - [`contacts`]: the contact points of a support, from the caller, the model data (the
//!   NAO's sole outline) or the link's primitive collision shapes.
//! - [`SupportPolygon`]: projection, hull (parry), the signed distance of a point to the hull
//!   boundary (positive inside), and the seed's inside test (Eq. 6.32-6.33) as the verdict.
//! - [`StabilityConstraint`]: `margin(q) >= m` as linearisable half-plane rows for the solvers.

mod constraint;
pub mod contacts;
mod polygon;

pub use constraint::StabilityConstraint;
pub use polygon::{MAX_CONTACT_COORDINATE, PolygonShape, SupportPolygon};

use crate::error::{Error, Result};
use nalgebra::{Unit, Vector3};

/// The default gravity direction: `-z`.
pub fn default_gravity() -> Unit<Vector3<f64>> {
    -Vector3::z_axis()
}

/// A finite gravity vector longer than 1e-12 as a unit direction, without overflow for huge
/// components (see [`crate::math::unit_direction`]).
pub fn gravity_direction(g: Vector3<f64>) -> Result<Unit<Vector3<f64>>> {
    if g.iter().any(|v| !v.is_finite()) {
        return Err(Error::bad_argument("gravity", format!("must be finite, got {g:?}")));
    }
    crate::math::unit_direction(&g).ok_or_else(|| Error::bad_argument("gravity", "has zero length"))
}

/// Stability of one posture: the support polygon of `supports` at `q` (root at `base`), the
/// GCoM in its plane coordinates, its signed distance to the boundary \[m\] (positive inside) and
/// the seed's inside verdict.
#[derive(Debug, Clone)]
pub struct StabilityReport {
    /// The support polygon.
    pub polygon: SupportPolygon,
    /// The ground-projected centre of mass, in the polygon's plane coordinates.
    pub gcom: nalgebra::Vector2<f64>,
    /// Signed distance of the GCoM to the hull boundary \[m\].
    pub margin: f64,
    /// The seed's inside test (Eq. 6.32-6.33).
    pub stable: bool,
}

/// A support resolved against a model at one configuration: its link, the link's world pose
/// and the caller's contact points (link frame), if any.
#[derive(Debug, Clone)]
pub struct PlacedSupport {
    /// The support's link.
    pub link: usize,
    /// The link's world pose.
    pub pose: crate::math::Pose,
    /// Contact points in the link frame; `None` takes the model's or the link's primitives
    /// ([`contacts::world_contacts`]).
    pub contacts: Option<Vec<nalgebra::Point3<f64>>>,
}

/// The support polygon of placed supports under `gravity`: every support's world contact
/// points, projected on the plane normal to gravity, and their convex hull.
///
/// Errors: no support, a support without contact points, zero or non-finite gravity.
pub fn polygon_of(model: &crate::Model, supports: &[PlacedSupport], gravity: Vector3<f64>) -> Result<SupportPolygon> {
    if supports.is_empty() {
        return Err(Error::bad_argument("supports", "must hold at least one support for a support polygon"));
    }
    let g = gravity_direction(gravity)?;
    let mut points = Vec::new();
    for s in supports {
        points.extend(contacts::world_contacts(model, s.link, &s.pose, s.contacts.as_deref(), &g)?);
    }
    SupportPolygon::new(&points, gravity)
}

/// The support polygon of `supports` at `q` (root at `base`) under `gravity`.
///
/// Errors: a bad `q` or `base`, unknown links, supports without contact points, no support,
/// zero gravity.
pub fn support_polygon(
    model: &crate::Model,
    q: &[f64],
    base: &crate::math::Pose,
    supports: &[crate::problem::Support],
    gravity: Vector3<f64>,
) -> Result<SupportPolygon> {
    let mut data = crate::KinematicsData::new(model);
    data.update(model, q, base)?;
    let placed = supports
        .iter()
        .map(|s| {
            s.validate()?;
            let link = model.link_id(&s.link)?;
            Ok(PlacedSupport { link, pose: data.link_poses[link], contacts: s.contacts.clone() })
        })
        .collect::<Result<Vec<_>>>()?;
    polygon_of(model, &placed, gravity)
}

/// Analyses the stability of `q` on `supports` (see [`StabilityReport`]).
///
/// Errors: a bad `q` or `base`, unknown links, supports without contact points, no support,
/// zero gravity, a massless robot.
pub fn analyse(
    model: &crate::Model,
    q: &[f64],
    base: &crate::math::Pose,
    supports: &[crate::problem::Support],
    gravity: Vector3<f64>,
) -> Result<StabilityReport> {
    let polygon = support_polygon(model, q, base, supports, gravity)?;
    let mut data = crate::KinematicsData::new(model);
    data.update(model, q, base)?;
    let com = data.com(model).ok_or(Error::NoMass)?;
    let gcom = polygon.project(&com);
    let margin = polygon.signed_distance(&gcom);
    let stable = polygon.contains_seed(&gcom);
    Ok(StabilityReport { polygon, gcom, margin, stable })
}
