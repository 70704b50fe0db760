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
pub use polygon::{PolygonShape, SupportPolygon};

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
        return Err(Error::InvalidArgument(format!("gravity must be finite, got {g:?}")));
    }
    crate::math::unit_direction(&g).ok_or_else(|| Error::InvalidArgument("gravity has zero length".into()))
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

/// The support polygon of `supports` at `q` (root at `base`) under `gravity`.
///
/// Errors: a bad `q` or `base`, unknown links, supports without contact points, no support,
/// zero gravity.
pub fn support_polygon(
    model: &crate::Model,
    q: &[f64],
    base: &crate::math::Pose,
    supports: &[crate::solve::Support],
    gravity: Vector3<f64>,
) -> Result<SupportPolygon> {
    if supports.is_empty() {
        return Err(Error::InvalidArgument("the support polygon needs at least one support".into()));
    }
    crate::solve::Problem::new(model, &[], supports, q, base)?.support_polygon(gravity)
}

/// Analyses the stability of `q` on `supports` (see [`StabilityReport`]).
///
/// Errors: a bad `q` or `base`, unknown links, supports without contact points, no support,
/// zero gravity, a massless robot.
pub fn analyse(
    model: &crate::Model,
    q: &[f64],
    base: &crate::math::Pose,
    supports: &[crate::solve::Support],
    gravity: Vector3<f64>,
) -> Result<StabilityReport> {
    let polygon = support_polygon(model, q, base, supports, gravity)?;
    let mut data = crate::KinematicsData::new(model);
    data.update(model, q, base)?;
    let com = data
        .com(model)
        .ok_or_else(|| Error::InvalidArgument("stability needs mass: the robot's total mass is zero".into()))?;
    let gcom = polygon.project(&com);
    let margin = polygon.signed_distance(&gcom);
    let stable = polygon.contains_seed(&gcom);
    Ok(StabilityReport { polygon, gcom, margin, stable })
}
