//! A [`Problem`]: a [`Spec`] resolved against a model (seed section 4.1.2), ready to be
//! evaluated at any configuration ([`super::assembly`]).
//!
//! # Formulation
//! Without supports the root sits at `base_pose` and every target equation is the world pose
//! of its point. With supports the reference frame is free: the first support is the anchor
//! and stays at its world pose at `q0`, which fixes the implied base pose
//! `B(q) = W_anchor * A(q)^-1` (`A` the anchor's pose in the root frame, [`Anchor::base`]).
//! Every target's pose relative to the anchor must equal the goal's (the seed's Eq. 4.3 for the
//! pair (anchor, target)), and every further support's pose relative to the anchor must stay
//! what it was at `q0` (the kinematic loops closed by several supports). The seed writes one
//! equation per (support, target) pair; given the support-loop equations those are implied, so
//! the anchored form has the same solutions with fewer, better conditioned rows.

use super::assembly::Evaluation;
use crate::collision::CollisionConstraint;
use crate::constraints::{Constraint, ConstraintKind, JointChange, PostureRegularization};
use crate::error::{Error, Result};
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::Model;
use crate::problem::{ConstraintSpec, Mask, Objective, Spec, Stability, Support, Target};
use crate::stability::{ComCentring, PlacedSupport, StabilityConstraint, SupportPolygon};
use nalgebra::{Point3, Vector2, Vector3};
use std::sync::Arc;

/// One pose equation of the problem, resolved against the model.
#[derive(Debug, Clone)]
pub(crate) struct Equation {
    pub(crate) link: usize,
    pub(crate) offset: Pose,
    /// World goal (targets) or world pose at q0 (supports).
    pub(crate) goal: Pose,
    pub(crate) mask: Mask,
    pub(crate) weight: f64,
    /// Priority key (supports: `i64::MIN`).
    priority: i64,
    /// Priority group index (rank of the key).
    pub(crate) group: usize,
    /// First row in the stacked residual.
    pub(crate) row: usize,
    /// Which support or target of the spec it is.
    pub(crate) origin: EquationOf,
}

/// What an equation stands for: the support or the target at this index of the spec's lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EquationOf {
    Support(usize),
    Target(usize),
    /// Contact point `k` of a goal contact ([`Target::contact`]) of target `i`: `(i, k)`.
    Contact(usize, usize),
}

/// A constraint of the problem with its place in the stacked system.
#[derive(Debug, Clone)]
pub(crate) struct Placed {
    pub(crate) constraint: Arc<dyn Constraint>,
    pub(crate) group: usize,
    pub(crate) row: usize,
}

/// The support that anchors the base: its link, its frame on the link, and that frame's world
/// pose (kept from `q0`).
#[derive(Debug, Clone, Copy)]
pub struct Anchor {
    /// The support's link.
    pub link: usize,
    /// The support frame in the link frame.
    pub offset: Pose,
    /// The support frame's world pose.
    pub world: Pose,
}

impl Anchor {
    /// The implied base pose `B = W_anchor (A offset)^-1`, from `link_in_root`, the anchor
    /// link's pose with the root at the identity. The one place the implied base is computed.
    pub fn base(&self, link_in_root: &Pose) -> Pose {
        self.world * (link_in_root * self.offset).inverse()
    }

    /// The implied base pose at `q`, computing the root-to-anchor path in `data`.
    pub fn base_at(&self, model: &Model, q: &[f64], data: &mut KinematicsData) -> Pose {
        data.update_path_unchecked(model, q, &Pose::identity(), self.link);
        self.base(&data.link_poses[self.link])
    }
}

/// A validated Multiple IKP, ready to be evaluated at any configuration. Built by
/// [`Spec::build`].
#[derive(Debug, Clone)]
pub struct Problem<'m> {
    pub(crate) model: &'m Model,
    pub(crate) equations: Vec<Equation>,
    pub(crate) constraints: Vec<Placed>,
    /// The first support.
    pub(crate) anchor: Option<Anchor>,
    /// Every support as placed at `q0`, then the targets' goal contacts ([`Target::contact`])
    /// as placed at their goals.
    supports: Vec<PlacedSupport>,
    pub(crate) base_pose: Pose,
    pub(crate) q0: Vec<f64>,
    pub(crate) rows: usize,
    /// Number of priority groups.
    pub(crate) groups: usize,
    /// The stability constraint, kept for the margin report.
    stability: Option<Arc<StabilityConstraint>>,
    /// The collision constraints, kept for the distance report.
    collisions: Vec<Arc<CollisionConstraint>>,
    /// Joint bounds of this problem inside the model's limits (a tracker's per-frame motion),
    /// or `None` for the model's limits.
    bounds: Option<Arc<(Vec<f64>, Vec<f64>)>>,
}

/// A [`Problem`] without its model: what an owner of the model (a tracker, which holds it in
/// an `Arc`) keeps between calls so that it does not build the problem again, and attaches
/// again to that same model with [`Detached::attach`]. The fields are [`Problem`]'s (both
/// conversions destructure every field, so a field added to one must be added to the other).
#[derive(Debug, Clone)]
pub(crate) struct Detached {
    equations: Vec<Equation>,
    constraints: Vec<Placed>,
    anchor: Option<Anchor>,
    supports: Vec<PlacedSupport>,
    base_pose: Pose,
    q0: Vec<f64>,
    rows: usize,
    groups: usize,
    stability: Option<Arc<StabilityConstraint>>,
    collisions: Vec<Arc<CollisionConstraint>>,
    bounds: Option<Arc<(Vec<f64>, Vec<f64>)>>,
}

impl Detached {
    /// The problem again, on `model`, which must be the model it was built on.
    pub(crate) fn attach(self, model: &Model) -> Problem<'_> {
        let Detached {
            equations,
            constraints,
            anchor,
            supports,
            base_pose,
            q0,
            rows,
            groups,
            stability,
            collisions,
            bounds,
        } = self;
        Problem {
            model,
            equations,
            constraints,
            anchor,
            supports,
            base_pose,
            q0,
            rows,
            groups,
            stability,
            collisions,
            bounds,
        }
    }
}

fn check_pose(pose: &Pose, what: impl Fn() -> String) -> Result<()> {
    let m = pose.to_homogeneous();
    match m.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(Error::NonFinite { what: what(), value: *v }),
        None => Ok(()),
    }
}

/// Factor of the double-precision unit roundoff that the evaluation of a pose equation may
/// accumulate (a few dozen rounded products and sums per link): a coordinate `x` resolves to
/// about `x * ROUNDOFF_FACTOR * f64::EPSILON`.
const ROUNDOFF_FACTOR: f64 = 1024.0;

/// Refuses a coordinate too large for `tol` to mean anything in double precision: at `|x|`
/// metres, rounding alone is about `|x| * 1024 * 2.2e-16`, so a success at `tol` could hide a
/// support that moved millimetres.
fn check_magnitude(value: f64, what: impl Fn() -> String, tol: f64) -> Result<()> {
    let limit = tol / (ROUNDOFF_FACTOR * f64::EPSILON);
    if value.abs() > limit {
        return Err(Error::bad_argument(
            &what(),
            format!(
                "has a coordinate of {value:e} m, beyond the {limit:.1e} m that double precision resolves to the \
                 tolerance {tol:e} (move the world origin closer, or raise tol)"
            ),
        ));
    }
    Ok(())
}

fn check_translation(pose: &Pose, what: impl Fn() -> String, tol: f64) -> Result<()> {
    pose.translation.vector.iter().try_for_each(|&v| check_magnitude(v, &what, tol))
}

impl Target {
    /// Checks what needs no model: a finite rigid goal and offset, a positive finite weight.
    pub fn validate(&self) -> Result<()> {
        check_pose(&self.pose, || format!("pose of target '{}'", self.link))?;
        check_pose(&self.offset, || format!("offset of target '{}'", self.link))?;
        if !(self.weight.is_finite() && self.weight > 0.0) {
            return Err(Error::bad_argument(
                &format!("weight of target '{}'", self.link),
                format!("must be positive and finite, got {}", self.weight),
            ));
        }
        if !self.mask.0.iter().any(|&b| b) {
            return Err(Error::bad_argument(
                &format!("mask of target '{}'", self.link),
                "constrains nothing: at least one component must be on",
            ));
        }
        if let Some(contacts) = &self.contacts {
            let what = || format!("contacts of target '{}'", self.link);
            if contacts.is_empty() {
                return Err(Error::bad_argument(&what(), "must hold at least one point"));
            }
            if let Some(v) = contacts.iter().flat_map(|p| p.coords.iter()).find(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: what(), value: *v });
            }
        }
        Ok(())
    }
}

impl Support {
    /// Checks what needs no model: a finite offset, finite contact points (at least one when
    /// given), finite non-zero normals (one, or one per given contact), a finite `mu >= 0`.
    pub fn validate(&self) -> Result<()> {
        check_pose(&self.offset, || format!("offset of support '{}'", self.link))?;
        if let Some(contacts) = &self.contacts {
            if contacts.is_empty() {
                return Err(Error::bad_argument(
                    &format!("contacts of support '{}'", self.link),
                    "must hold at least one point",
                ));
            }
            if let Some(v) = contacts.iter().flat_map(|p| p.coords.iter()).find(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: format!("contacts of support '{}'", self.link), value: *v });
            }
        }
        if let Some(normals) = &self.normals {
            let what = || format!("normals of support '{}'", self.link);
            let points = self.contacts.as_ref().map_or(1, Vec::len);
            if normals.len() != 1 && normals.len() != points {
                let expected = if points == 1 {
                    "1 normal".to_string()
                } else {
                    format!("1 or {points} normals (one per contact)")
                };
                return Err(Error::DimensionMismatch { what: what(), expected, found: normals.len().to_string() });
            }
            if let Some(v) = normals.iter().flat_map(|n| n.iter()).find(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: what(), value: *v });
            }
            if normals.iter().any(|n| crate::math::unit_direction(n).is_none()) {
                return Err(Error::bad_argument(&what(), "must not hold a zero vector"));
            }
        }
        if let Some(mu) = self.mu {
            crate::stability::equilibrium::check_mu(mu, &format!("mu of support '{}'", self.link))?;
        }
        Ok(())
    }
}

impl Spec {
    /// The start configuration: `q0`, or the model's neutral configuration.
    pub fn start(&self, model: &Model) -> Vec<f64> {
        self.q0.clone().unwrap_or_else(|| model.neutral())
    }

    /// Resolves the spec against `model`: checks every part (options, targets, supports,
    /// constraints, `q0`, the base pose, magnitudes the tolerance can resolve), takes the
    /// supports' world poses at `q0` and binds the constraints to them.
    ///
    /// Errors: unknown links, non-finite or out-of-scale values, bad weights, masks, options or
    /// constraint parameters, a `q0` of the wrong length, stability without supports, contact
    /// points or mass.
    pub fn build<'m>(&self, model: &'m Model) -> Result<Problem<'m>> {
        self.options.validate()?;
        let q0 = self.start(model);
        let mut problem = Problem::new(model, &self.targets, &self.supports, &q0, &self.base_pose)?;
        let tol = self.options.tolerance;
        check_translation(&self.base_pose, || "base_pose".into(), tol)?;
        for t in &self.targets {
            check_translation(&t.pose, || format!("pose of target '{}'", t.link), tol)?;
            check_translation(&t.offset, || format!("offset of target '{}'", t.link), tol)?;
            for p in t.contacts.iter().flatten() {
                p.coords
                    .iter()
                    .try_for_each(|&v| check_magnitude(v, || format!("contacts of target '{}'", t.link), tol))?;
            }
        }
        for s in &self.supports {
            check_translation(&s.offset, || format!("offset of support '{}'", s.link), tol)?;
            for p in s.contacts.iter().flatten() {
                p.coords
                    .iter()
                    .try_for_each(|&v| check_magnitude(v, || format!("contacts of support '{}'", s.link), tol))?;
            }
        }
        for c in &self.constraints {
            c.validate()?;
            if let ConstraintSpec::ComCentring { point: Some(p), .. } = c {
                p.iter().try_for_each(|&v| check_magnitude(v, || "point of ComCentring".into(), tol))?;
            }
            problem = problem.bind(c)?;
        }
        problem.check_buffers()?;
        Ok(problem)
    }
}

impl<'m> Problem<'m> {
    /// A name for each pose equation, in the order of [`Solution::errors`](super::Solution):
    /// `support i (link)` for the further supports (the first anchors the base and has no
    /// equation), then `target i (link)`, `i` the index in the spec's list.
    pub fn equation_names(&self) -> Vec<String> {
        self.equations
            .iter()
            .map(|e| {
                let link = &self.model.links()[e.link].name;
                match e.origin {
                    EquationOf::Support(i) => format!("support {i} ({link})"),
                    EquationOf::Target(i) => format!("target {i} ({link})"),
                    EquationOf::Contact(i, k) => format!("target {i} ({link}) contact {k}"),
                }
            })
            .collect()
    }

    /// The equations of `targets` and `supports`, with the supports' world poses taken at `q0`
    /// with the root at `base_pose` (with supports, `base_pose` only places the robot at `q0`).
    fn new(model: &'m Model, targets: &[Target], supports: &[Support], q0: &[f64], base_pose: &Pose) -> Result<Self> {
        model.check_configuration(q0)?;
        check_pose(base_pose, || "base_pose".into())?;
        let mut data = KinematicsData::new(model);
        data.update(model, q0, base_pose)?;
        let mut equations = Vec::new();
        let mut placed = Vec::new();
        for (index, s) in supports.iter().enumerate() {
            s.validate()?;
            let link = model.link_id(&s.link)?;
            let goal = data.link_poses[link] * s.offset;
            placed.push(PlacedSupport::new(s, link, data.link_poses[link]));
            equations.push(Equation {
                link,
                offset: s.offset,
                goal,
                mask: Mask::FULL,
                weight: 1.0,
                priority: i64::MIN,
                group: 0,
                row: 0,
                origin: EquationOf::Support(index),
            });
        }
        // The anchor's own equation is an identity: drop it, keep the others as loop closures.
        let anchor = (!equations.is_empty()).then(|| equations.remove(0)).map(|e| Anchor {
            link: e.link,
            offset: e.offset,
            world: e.goal,
        });
        for (index, t) in targets.iter().enumerate() {
            let equation = target_equation(model, index, t)?;
            let mut points = Vec::new();
            if t.contact {
                let contact = goal_contact(t, &equation, &data);
                points = contact_equations(t, index, &equation, &contact);
                placed.push(contact);
            }
            equations.push(equation);
            equations.extend(points);
        }
        let mut problem = Problem {
            model,
            equations,
            constraints: Vec::new(),
            anchor,
            supports: placed,
            base_pose: *base_pose,
            q0: q0.to_vec(),
            rows: 0,
            groups: 1,
            stability: None,
            collisions: Vec::new(),
            bounds: None,
        };
        problem.layout();
        Ok(problem)
    }

    /// Sizes the buffers a [`super::Workspace`] will hold: the stacked Jacobian (rows x dof)
    /// twice (the current and the candidate iterate) and the widest constraint's rows. A problem
    /// whose buffers cannot fit in memory (a posture term on a model of 200,000 joints) is then
    /// an [`Error::Allocation`] here, not an abort when the buffers are made.
    fn check_buffers(&self) -> Result<()> {
        let widest = self.constraints.iter().map(|c| c.constraint.dim()).max().unwrap_or(0) as u128;
        let values = (2 * self.rows as u128 + widest) * self.model.dof() as u128;
        crate::buffer::with_capacity::<f64>("the problem's Jacobians (rows x dof)", values).map(drop)
    }

    /// Binds one constraint specification to the problem's supports and start.
    fn bind(self, spec: &ConstraintSpec) -> Result<Self> {
        let dof = self.model.dof();
        match spec {
            ConstraintSpec::Stability(s) => self.with_stability(s),
            ConstraintSpec::JointChange(o) => {
                let mut c = JointChange::new(dof, o.weight);
                c.priority = o.priority;
                self.with_constraint(Arc::new(c))
            }
            ConstraintSpec::Posture { q, objective } => {
                let mut c = PostureRegularization::new(q.clone(), objective.weight);
                c.priority = objective.priority;
                self.with_constraint(Arc::new(c))
            }
            ConstraintSpec::ComCentring { point, objective } => {
                let c = self.centring(*point, objective)?;
                self.with_constraint(Arc::new(c))
            }
            ConstraintSpec::SelfCollision(c) => {
                let anchor = self.anchor.as_ref().map(|a| a.link);
                let rows = CollisionConstraint::self_collision(self.model, c.margin, c.activation, c.priority, anchor);
                self.with_collision(rows)
            }
            ConstraintSpec::Collision { obstacles, clearance: c } => {
                let anchor = self.anchor.as_ref().map(|a| a.link);
                // The floor is not checked against the supports and the links fixed to them
                // (a shapeless sole frame's foot).
                let supports = (0..self.model.links().len())
                    .filter(|&l| self.supports.iter().any(|s| crate::collision::pairs::rigid(self.model, l, s.link)))
                    .collect();
                let rows = CollisionConstraint::obstacles(
                    self.model,
                    obstacles.clone(),
                    supports,
                    c.margin,
                    c.activation,
                    c.priority,
                    anchor,
                );
                self.with_collision(rows)
            }
            ConstraintSpec::Custom(c) => self.with_constraint(c.clone()),
        }
    }

    /// The GCoM drawn to `point` (world `x`, `y`) or, without one, to the centroid of the
    /// supports' polygon at `q0`, in the plane normal to `-z` (the term's own validation, when
    /// it is added, refuses a massless model).
    fn centring(&self, point: Option<[f64; 2]>, objective: &Objective) -> Result<ComCentring> {
        let gravity = crate::stability::default_gravity();
        let (u, v) = crate::stability::plane_axes(&gravity);
        let centre = match point {
            // For the default gravity the plane axes are the world's x and y.
            Some([x, y]) => Vector2::new(x, y),
            None if self.supports.is_empty() => {
                return Err(Error::bad_argument(
                    "ComCentring",
                    "without a point needs supports: it draws the GCoM to the centroid of their polygon",
                ));
            }
            None => self.support_polygon(gravity.into_inner())?.centroid(),
        };
        Ok(ComCentring { u, v, centre, weight: objective.weight, priority: objective.priority })
    }

    /// Adds collision rows, kept for the distance report.
    fn with_collision(mut self, rows: CollisionConstraint) -> Result<Self> {
        let rows = Arc::new(rows);
        self.collisions.push(rows.clone());
        self.with_constraint(rows)
    }

    /// Adds a constraint or optimisation term (seed section 6.1), after
    /// [`Constraint::validate`] accepts it for this model.
    pub(crate) fn with_constraint(mut self, constraint: Arc<dyn Constraint>) -> Result<Self> {
        constraint.validate(self.model)?;
        self.constraints.push(Placed { constraint, group: 0, row: 0 });
        self.layout();
        Ok(self)
    }

    /// Adds whole-body static stability (seed section 6.4) over the region of the problem's
    /// supports at `q0` under the chosen model (computed once: the supports do not move).
    fn with_stability(mut self, s: &Stability) -> Result<Self> {
        if self.model.total_mass() <= 0.0 {
            return Err(Error::NoMass);
        }
        if self.supports.is_empty() {
            return Err(Error::bad_argument("supports", "are needed for stability: give at least one"));
        }
        let polygon = crate::stability::region_of(self.model, &self.supports, s)?;
        let mut c = StabilityConstraint::new(polygon, s.margin);
        c.priority = s.priority;
        let c = Arc::new(c);
        self.stability = Some(c.clone());
        self.with_constraint(c)
    }

    /// The support polygon of the problem's supports at `q0` (and its targets' goal contacts,
    /// [`Target::contact`]) under `gravity`.
    pub fn support_polygon(&self, gravity: Vector3<f64>) -> Result<SupportPolygon> {
        crate::stability::polygon_of(self.model, &self.supports, gravity)
    }

    /// Assigns priority groups (ranks of the priority keys) and rows.
    fn layout(&mut self) {
        let mut keys: Vec<i64> = self.equations.iter().map(|e| e.priority).collect();
        keys.extend(self.constraints.iter().map(|c| c.constraint.priority()));
        keys.sort_unstable();
        keys.dedup();
        let rank = |k: i64| keys.binary_search(&k).expect("every key is listed");
        let mut row = 0;
        for e in &mut self.equations {
            e.group = rank(e.priority);
            e.row = row;
            row += e.mask.count();
        }
        for c in &mut self.constraints {
            c.group = rank(c.constraint.priority());
            c.row = row;
            row += c.constraint.dim();
        }
        self.rows = row;
        self.groups = keys.len().max(1);
    }

    /// The links of the targets, in the spec's order.
    pub(crate) fn target_links(&self) -> impl Iterator<Item = usize> + '_ {
        self.equations.iter().filter(|e| matches!(e.origin, EquationOf::Target(_))).map(|e| e.link)
    }

    /// The targets that ask for a whole position: their link, their point in the link frame
    /// and the world goal of that point.
    pub(crate) fn position_targets(&self) -> impl Iterator<Item = (usize, Point3<f64>, Point3<f64>)> + '_ {
        self.equations
            .iter()
            .filter(|e| matches!(e.origin, EquationOf::Target(_)) && e.mask.0[..3].iter().all(|&m| m))
            .map(|e| (e.link, Point3::from(e.offset.translation.vector), Point3::from(e.goal.translation.vector)))
    }

    /// The links of the supports after the anchor (those with a loop-closure equation).
    pub(crate) fn support_links(&self) -> impl Iterator<Item = usize> + '_ {
        self.equations.iter().filter(|e| matches!(e.origin, EquationOf::Support(_))).map(|e| e.link)
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Number of stacked residual rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Whether a support anchors the robot (the base pose is then implied by `q`).
    pub fn is_anchored(&self) -> bool {
        self.anchor.is_some()
    }

    /// Number of priority levels of the targets and constraints (the support loop closures,
    /// always first, not counted).
    pub(crate) fn levels(&self) -> usize {
        let mut keys: Vec<i64> = self.equations.iter().map(|e| e.priority).filter(|&k| k != i64::MIN).collect();
        keys.extend(self.constraints.iter().map(|c| c.constraint.priority()));
        keys.sort_unstable();
        keys.dedup();
        keys.len()
    }

    /// The summed violation beyond `tol` of the requirements that rank above the targets: the
    /// support loop closures and the constraints (0 when all hold).
    pub(crate) fn hard_violation(&self, ev: &Evaluation, tol: f64) -> f64 {
        let loops: f64 = self
            .equations
            .iter()
            .zip(&ev.errors)
            .filter(|(e, _)| e.priority == i64::MIN)
            .map(|(_, (p, r))| (p - tol).max(0.0) + (r - tol).max(0.0))
            .sum();
        loops + ev.violations.iter().map(|v| (v - tol).max(0.0)).sum::<f64>()
    }

    /// Whether priority group `group` holds only optimisation objectives.
    pub(crate) fn group_is_objective(&self, group: usize) -> bool {
        !self.equations.iter().any(|e| e.group == group)
            && self
                .constraints
                .iter()
                .filter(|c| c.group == group)
                .all(|c| c.constraint.kind() == ConstraintKind::Objective)
            && self.constraints.iter().any(|c| c.group == group)
    }

    /// Whether some term is an optimisation objective (the solvers then polish after the
    /// equations are met).
    pub(crate) fn has_objectives(&self) -> bool {
        self.constraints.iter().any(|c| c.constraint.kind() == ConstraintKind::Objective)
    }

    /// The same problem with only the equations and constraints of priority groups
    /// `<= max_group` (seed Algorithm 3's `E_G`).
    pub(crate) fn restricted(&self, max_group: usize) -> Problem<'m> {
        let mut p = self.clone();
        p.equations.retain(|e| e.group <= max_group);
        p.constraints.retain(|c| c.group <= max_group);
        p.layout();
        p
    }

    /// The hard requirements alone: the support loop closures and the equality and inequality
    /// constraints (stability), without the targets and objectives.
    pub(crate) fn hard_part(&self) -> Problem<'m> {
        let mut p = self.clone();
        p.equations.retain(|e| e.priority == i64::MIN);
        p.constraints.retain(|c| c.constraint.kind() != ConstraintKind::Objective);
        p.layout();
        p
    }

    /// The same problem without its collision rows, or `None` when it has none: a start's
    /// first pass (see `multi_start::run_start`), whose answer a fresh check of the whole problem
    /// then accepts or not.
    pub(crate) fn without_collisions(&self) -> Option<Problem<'m>> {
        if self.collisions.is_empty() {
            return None;
        }
        let is_collision =
            |c: &Placed| self.collisions.iter().any(|k| std::ptr::addr_eq(Arc::as_ptr(&c.constraint), Arc::as_ptr(k)));
        let mut p = self.clone();
        p.constraints.retain(|c| !is_collision(c));
        p.collisions.clear();
        p.layout();
        Some(p)
    }

    /// The first priority group with an equation or constraint outside `tol` at `ev` (the last
    /// group when all are met).
    pub(crate) fn first_unmet_group(&self, ev: &Evaluation, tol: f64) -> usize {
        let eqs =
            self.equations.iter().zip(&ev.errors).filter(|(_, (p, r))| *p > tol || *r > tol).map(|(e, _)| e.group);
        let cons = self.constraints.iter().zip(&ev.violations).filter(|(_, v)| **v > tol).map(|(c, _)| c.group);
        eqs.chain(cons).min().unwrap_or(self.groups - 1)
    }

    /// Rows of each equation and constraint as `(first row, row count, group)`.
    pub(crate) fn row_groups(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        let eqs = self.equations.iter().map(|e| (e.row, e.mask.count(), e.group));
        eqs.chain(self.constraints.iter().map(|c| (c.row, c.constraint.dim(), c.group)))
    }

    /// The root's world pose at `q`: implied by the anchoring support (which keeps its pose at
    /// `q0`), or the fixed base pose.
    pub fn base_pose_at(&self, q: &[f64]) -> Pose {
        match &self.anchor {
            Some(anchor) => anchor.base_at(self.model, q, &mut KinematicsData::new(self.model)),
            None => self.base_pose,
        }
    }

    /// The start configuration (where the supports' poses were taken).
    pub fn q0(&self) -> &[f64] {
        &self.q0
    }

    /// The collision constraints (self-collision and obstacles) added.
    pub fn collisions(&self) -> &[Arc<CollisionConstraint>] {
        &self.collisions
    }

    /// The stability constraint, when one was added.
    pub fn stability(&self) -> Option<&StabilityConstraint> {
        self.stability.as_deref()
    }

    /// The anchoring support, when the base is implied by the supports.
    pub fn anchor(&self) -> Option<&Anchor> {
        self.anchor.as_ref()
    }

    /// The smallest signed distance over every pair the problem's collision constraints check,
    /// at `q` with the root at `base` (a fresh check of every pair) \[m\]; `None` without
    /// collision constraints.
    pub fn min_distance(&self, q: &[f64], base: &Pose) -> Option<f64> {
        self.collisions.iter().map(|c| c.min_distance(self.model, q, base)).reduce(f64::min)
    }

    /// The stability report at `q` when the problem has a stability constraint: the signed
    /// distance of the GCoM to the support polygon's boundary \[m\] and the seed's inside verdict.
    pub fn stability_report(&self, q: &[f64], base: &Pose) -> Option<(f64, bool)> {
        self.stability.as_ref()?;
        let mut data = KinematicsData::new(self.model);
        data.update_unchecked(self.model, q, base);
        self.stability_report_of(&mut data)
    }

    /// [`Problem::stability_report`] of the configuration whose kinematics `data` holds.
    pub(crate) fn stability_report_of(&self, data: &mut KinematicsData) -> Option<(f64, bool)> {
        let s = self.stability.as_ref()?;
        let g = s.polygon.project(&data.com(self.model)?);
        Some((s.polygon.signed_distance(&g), s.polygon.contains_seed(&g)))
    }

    /// The lower joint bounds the solvers keep: the problem's own ([`Problem::with_bounds`]) or
    /// the model's limits.
    pub fn lower(&self) -> &[f64] {
        self.bounds.as_ref().map_or(self.model.lower(), |b| &b.0)
    }

    /// The upper joint bounds the solvers keep (see [`Problem::lower`]).
    pub fn upper(&self) -> &[f64] {
        self.bounds.as_ref().map_or(self.model.upper(), |b| &b.1)
    }

    /// The same problem with the joints kept in `[lower, upper]` intersected with the model's
    /// limits, in every iterate, the repair and the restarts (seed Eq. 6.1 with tighter
    /// ranges, e.g. a tracker's `velocity * dt` around the previous frame).
    ///
    /// Errors: bounds of another length than the dof, NaN, or an empty range.
    pub fn with_bounds(mut self, lower: &[f64], upper: &[f64]) -> Result<Self> {
        let dof = self.model.dof();
        for (name, b) in [("lower", lower), ("upper", upper)] {
            if b.len() != dof {
                return Err(Error::bad_argument(name, format!("has {} values, the model has {dof} joints", b.len())));
            }
        }
        let mut bounds = (vec![0.0; dof], vec![0.0; dof]);
        intersect_limits(self.model, |i| (lower[i], upper[i]), &mut bounds)?;
        self.bounds = Some(Arc::new(bounds));
        Ok(self)
    }

    /// The problem without its model (see [`Detached`]).
    pub(crate) fn detach(self) -> Detached {
        let Problem {
            model: _,
            equations,
            constraints,
            anchor,
            supports,
            base_pose,
            q0,
            rows,
            groups,
            stability,
            collisions,
            bounds,
        } = self;
        Detached {
            equations,
            constraints,
            anchor,
            supports,
            base_pose,
            q0,
            rows,
            groups,
            stability,
            collisions,
            bounds,
        }
    }

    /// Keeps the joints within `q ± speed * dt` intersected with the model's limits (a
    /// tracker's frame): [`Problem::with_bounds`] in place, reusing the previous frame's
    /// buffers. `q` and `speed` have the model's length. Errors: an empty range (a `q` far
    /// outside the limits), after which the bounds are partly written and must be set again
    /// before the problem is solved.
    pub(crate) fn set_bounds_around(&mut self, q: &[f64], speed: &[f64], dt: f64) -> Result<()> {
        let dof = self.model.dof();
        let mut bounds = self.bounds.take().unwrap_or_else(|| Arc::new((vec![0.0; dof], vec![0.0; dof])));
        let done =
            intersect_limits(self.model, |i| (q[i] - speed[i] * dt, q[i] + speed[i] * dt), Arc::make_mut(&mut bounds));
        self.bounds = Some(bounds);
        done
    }

    /// Replaces the targets (the supports and constraints stay as bound at the start).
    pub(crate) fn set_targets(&mut self, targets: &[Target], tol: f64) -> Result<()> {
        self.equations.retain(|e| e.priority == i64::MIN);
        for (index, t) in targets.iter().enumerate() {
            check_translation(&t.pose, || format!("pose of target '{}'", t.link), tol)?;
            check_translation(&t.offset, || format!("offset of target '{}'", t.link), tol)?;
            self.equations.push(target_equation(self.model, index, t)?);
        }
        self.layout();
        Ok(())
    }

    /// Replaces the start (what the joint-change term measures from; the supports keep the
    /// world poses they had at the first start).
    pub(crate) fn set_start(&mut self, q: &[f64]) -> Result<()> {
        self.model.check_configuration(q)?;
        self.q0.clear();
        self.q0.extend_from_slice(q);
        Ok(())
    }
}

/// Writes `range(i)` intersected with the model's limits into `out` for every joint `i`.
/// Errors: a NaN bound or an empty range.
fn intersect_limits(model: &Model, range: impl Fn(usize) -> (f64, f64), out: &mut (Vec<f64>, Vec<f64>)) -> Result<()> {
    let (m_lo, m_hi) = (model.lower(), model.upper());
    for i in 0..model.dof() {
        let (lower, upper) = range(i);
        (out.0[i], out.1[i]) = (lower.max(m_lo[i]), upper.min(m_hi[i]));
        if lower.is_nan() || upper.is_nan() || out.0[i] > out.1[i] {
            return Err(Error::bad_argument(
                "bounds",
                format!("joint {i}: [{lower}, {upper}] is empty within the model's limits"),
            ));
        }
    }
    Ok(())
}

/// Target `t` (of `equation`) as the support it becomes at its goal ([`Target::contact`]): its
/// link placed where the goal puts the offset frame, in the goal's orientation when the mask
/// constrains all of it, else in the link's orientation at `q0` (whose kinematics `data` holds).
fn goal_contact(t: &Target, equation: &Equation, data: &KinematicsData) -> PlacedSupport {
    let rotation = if t.mask.0[3..].iter().all(|&on| on) {
        t.pose.rotation * t.offset.rotation.inverse()
    } else {
        data.link_poses[equation.link].rotation
    };
    let origin = t.pose.translation.vector - rotation * t.offset.translation.vector;
    let pose = Pose::from_parts(origin.into(), rotation);
    let support = Support { contacts: t.contacts.clone(), ..Support::new(t.link.clone()) };
    PlacedSupport::new(&support, equation.link, pose)
}

/// The equations that put the given contact points of a goal contact where its region has them,
/// when the target's goal leaves the link's rotation free (so the points would otherwise land
/// anywhere around the goal): one position equation per point off the target's own point, at
/// the target's priority. Two points on a seat fix the pelvis' roll and yaw, as sitting does.
fn contact_equations(t: &Target, index: usize, target: &Equation, contact: &PlacedSupport) -> Vec<Equation> {
    if t.mask.0[3..].iter().all(|&on| on) {
        return Vec::new();
    }
    let own = t.offset.translation.vector;
    let points = t.contacts.iter().flatten().enumerate().filter(|(_, p)| (p.coords - own).norm() > 1e-9);
    points
        .map(|(k, p)| Equation {
            offset: Pose::translation(p.x, p.y, p.z),
            goal: Pose::from_parts(
                nalgebra::Translation3::from((contact.pose * p).coords),
                nalgebra::UnitQuaternion::identity(),
            ),
            mask: Mask::POSITION,
            origin: EquationOf::Contact(index, k),
            ..target.clone()
        })
        .collect()
}

/// The equation of target `index`: its link's offset point and frame to its goal (seed Eq. 4.6).
fn target_equation(model: &Model, index: usize, t: &Target) -> Result<Equation> {
    t.validate()?;
    Ok(Equation {
        link: model.link_id(&t.link)?,
        offset: t.offset,
        goal: t.pose,
        mask: t.mask,
        weight: t.weight,
        priority: i64::from(t.priority),
        group: 0,
        row: 0,
        origin: EquationOf::Target(index),
    })
}
