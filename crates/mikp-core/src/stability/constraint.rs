//! `margin(q) >= m` as constraint rows: one half-plane per hull edge,
//! `n_e . (GCoM(q) - a_e) - m >= 0`, with Jacobian `n_e^T [u v]^T J_com(q)`. For `m >= 0`, when
//! every row holds, the GCoM is at least `m` inside the polygon (for a convex polygon the distance
//! to the boundary is the smallest edge distance). For `m < 0` the rows also admit the corners of
//! the mitred offset, farther than `-m` from the polygon, so whether the constraint holds is
//! measured by the signed distance itself ([`Constraint::violation`]).

use super::SupportPolygon;
use crate::constraints::{Constraint, ConstraintInput, ConstraintKind, STABILITY_PRIORITY};

/// The stability constraint of a solve: the polygon of its supports and the required margin.
#[derive(Debug, Clone)]
pub struct StabilityConstraint {
    /// The support polygon (fixed: the supports do not move during a solve).
    pub polygon: SupportPolygon,
    /// Required signed distance of the GCoM to the hull boundary \[m\].
    pub margin: f64,
    /// Priority (default [`STABILITY_PRIORITY`]).
    pub priority: i64,
    half_planes: Vec<(nalgebra::Vector2<f64>, nalgebra::Vector2<f64>)>,
}

impl StabilityConstraint {
    /// The constraint `margin(q) >= margin` over `polygon`.
    pub fn new(polygon: SupportPolygon, margin: f64) -> Self {
        let half_planes = polygon.half_planes();
        StabilityConstraint { polygon, margin, priority: STABILITY_PRIORITY, half_planes }
    }
}

impl Constraint for StabilityConstraint {
    fn name(&self) -> &str {
        "stability"
    }
    fn kind(&self) -> ConstraintKind {
        ConstraintKind::Inequality
    }
    fn priority(&self) -> i64 {
        self.priority
    }
    fn dim(&self) -> usize {
        self.half_planes.len()
    }
    fn needs_com(&self) -> bool {
        true
    }
    /// Active within 1 mm of the bound, held 0.5 mm inside it.
    fn activation(&self) -> f64 {
        1e-3
    }
    /// `margin - signed distance` of the GCoM itself: the rows agree with it inside the polygon,
    /// but outside it their half-planes reach beyond the polygon's rounded offset at the vertices
    /// (and a degenerate polygon's four form a rectangle around it), so with a negative margin
    /// every row may hold while the GCoM is farther out than allowed.
    fn violation(&self, input: &ConstraintInput<'_>, _: &[f64]) -> f64 {
        let com = input.com.expect("stability asks for the CoM");
        self.margin - self.polygon.signed_distance(&self.polygon.project(&com))
    }
    fn evaluate(&self, input: &ConstraintInput<'_>, value: &mut [f64], jacobian: &mut [f64]) {
        let (com, jc) = (input.com.expect("stability asks for the CoM"), input.com_jacobian.expect("and its Jacobian"));
        let g = self.polygon.project(&com);
        let n = input.q.len();
        for (k, (a, normal)) in self.half_planes.iter().enumerate() {
            value[k] = normal.dot(&(g - a)) - self.margin;
            // d/dq of n . (u . c, v . c) = (n_x u + n_y v)^T J_com.
            let w = self.polygon.u * normal.x + self.polygon.v * normal.y;
            for c in 0..n {
                jacobian[k * n + c] = w.x * jc[(0, c)] + w.y * jc[(1, c)] + w.z * jc[(2, c)];
            }
        }
    }
}
