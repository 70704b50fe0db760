//! Whole-body static stability (seed section 6.4): the ground-projected centre of mass (GCoM,
//! Eq. 6.14-6.16) must lie inside the support polygon, the convex hull of every support's
//! contact points projected on the plane normal to gravity.
//!
//! - [`contacts`]: the contact points of a support, from the caller, the model data (the
//!   NAO's sole outline) or the link's primitive collision shapes.
//! - [`SupportPolygon`]: projection, hull (parry), the signed distance of a point to the hull
//!   boundary (positive inside), and the seed's inside test (Eq. 6.32-6.33) as the verdict.
//! - [`equilibrium`] (beyond the seed): the static-equilibrium region of contacts with normals
//!   and friction (Bretl-Lall iterative projection over linearised friction pyramids, one LP
//!   per direction by the small warm-started simplex of `simplex`), as a [`SupportPolygon`].
//! - [`StabilityConstraint`]: `margin(q) >= m` as linearisable half-plane rows for the solvers.

mod centring;
mod constraint;
pub mod contacts;
pub mod equilibrium;
mod polygon;
mod simplex;

pub use centring::ComCentring;
pub use constraint::StabilityConstraint;
pub use equilibrium::{EmptyRegion, FrictionContact, equilibrium_region};
pub use polygon::{MAX_CONTACT_COORDINATE, PolygonShape, SupportPolygon, plane_axes};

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
    /// Contact normals in the link frame (one for all, or one per contact): the support's, or
    /// its frame's `z` axis.
    pub normals: Vec<Vector3<f64>>,
    /// The support's friction coefficient, if it gives one.
    pub mu: Option<f64>,
}

impl PlacedSupport {
    /// `support` (validated) resolved to `link` at world pose `pose`.
    pub fn new(support: &crate::problem::Support, link: usize, pose: crate::math::Pose) -> Self {
        let normals = support.normals.clone().unwrap_or_else(|| vec![support.offset.rotation * Vector3::z()]);
        PlacedSupport { link, pose, contacts: support.contacts.clone(), normals, mu: support.mu }
    }
}

/// The world contacts of placed supports with their friction cones: every support's world
/// contact points ([`contacts::world_contacts`]), its normals turned to the world, its `mu` or
/// `default_mu`.
pub fn friction_contacts(
    model: &crate::Model,
    supports: &[PlacedSupport],
    gravity: &Unit<Vector3<f64>>,
    default_mu: f64,
) -> Result<Vec<FrictionContact>> {
    let mut out = Vec::new();
    for s in supports {
        let points = contacts::world_contacts(model, s.link, &s.pose, s.contacts.as_deref(), gravity)?;
        if s.normals.len() != 1 && s.normals.len() != points.len() {
            return Err(Error::DimensionMismatch {
                what: format!("normals of support '{}'", model.links()[s.link].name),
                expected: format!("1 or {} (one per contact)", points.len()),
                found: s.normals.len().to_string(),
            });
        }
        let mu = s.mu.unwrap_or(default_mu);
        out.extend(points.iter().enumerate().map(|(i, p)| FrictionContact {
            point: *p,
            normal: s.pose.rotation * s.normals[i.min(s.normals.len() - 1)],
            mu,
        }));
    }
    Ok(out)
}

/// The region the GCoM must stay in under `stability`'s model: the support polygon
/// ([`polygon_of`]) or the static-equilibrium region of the supports' friction contacts
/// ([`equilibrium_region`]), both in the same plane coordinates.
///
/// Errors: those of [`polygon_of`], bad friction parameters, and under the friction model an
/// empty region ([`Error::NoEquilibrium`]).
pub fn region_of(
    model: &crate::Model,
    supports: &[PlacedSupport],
    stability: &crate::problem::Stability,
) -> Result<SupportPolygon> {
    stability.validate()?;
    match stability.model {
        crate::problem::StabilityModel::Projected => polygon_of(model, supports, stability.gravity),
        crate::problem::StabilityModel::Friction => {
            if supports.is_empty() {
                return Err(Error::bad_argument(
                    "supports",
                    "must hold at least one support for an equilibrium region",
                ));
            }
            let g = gravity_direction(stability.gravity)?;
            let contacts = friction_contacts(model, supports, &g, stability.mu)?;
            equilibrium_region(&contacts, stability.gravity, stability.sides)
        }
    }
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
    polygon_of(model, &place(model, q, base, supports)?, gravity)
}

/// The region of `supports` at `q` (root at `base`) under `stability`'s model, gravity and
/// friction ([`region_of`]).
///
/// Errors: those of [`support_polygon`] and [`region_of`].
pub fn support_region(
    model: &crate::Model,
    q: &[f64],
    base: &crate::math::Pose,
    supports: &[crate::problem::Support],
    stability: &crate::problem::Stability,
) -> Result<SupportPolygon> {
    region_of(model, &place(model, q, base, supports)?, stability)
}

/// `supports` validated and placed at `q` with the root at `base`.
fn place(
    model: &crate::Model,
    q: &[f64],
    base: &crate::math::Pose,
    supports: &[crate::problem::Support],
) -> Result<Vec<PlacedSupport>> {
    let mut data = crate::KinematicsData::new(model);
    data.update(model, q, base)?;
    supports
        .iter()
        .map(|s| {
            s.validate()?;
            let link = model.link_id(&s.link)?;
            Ok(PlacedSupport::new(s, link, data.link_poses[link]))
        })
        .collect()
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
