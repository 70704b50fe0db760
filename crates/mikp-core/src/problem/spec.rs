//! [`Spec`]: the whole question of a solve, owned by the core. Targets, supports, constraints,
//! the start, the base pose and the solve options, with their defaults defined here once.
//! Every entry point (Rust's [`Spec::solve`] and [`Spec::solve_batch`], the planner's steps,
//! the Python bindings, the CLI) builds its problem through [`Spec::build`]
//! (in [`crate::solve`]), so none can drop part of the question.

use super::options::SolveOptions;
use super::terms::{Support, Target};
use crate::constraints::{Constraint, OBJECTIVE_PRIORITY, STABILITY_PRIORITY};
use crate::error::{Error, Result};
use crate::math::Pose;
use nalgebra::Vector3;
use std::sync::Arc;

/// Which region the GCoM must stay inside.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StabilityModel {
    /// The seed's support polygon (section 6.4): the contacts projected along gravity, their
    /// convex hull. Right for feet flat on one level floor with enough friction.
    #[default]
    Projected,
    /// Static equilibrium with friction (beyond the seed): the region of CoM positions that
    /// contact forces inside the contacts' friction pyramids hold
    /// ([`crate::stability::equilibrium`]); for hands on walls, feet on slopes.
    Friction,
}

impl StabilityModel {
    /// The model named `name` (`"projected"` or `"friction"`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "projected" => Ok(StabilityModel::Projected),
            "friction" => Ok(StabilityModel::Friction),
            _ => Err(Error::bad_argument("model", format!("must be 'projected' or 'friction', got '{name}'"))),
        }
    }

    /// The model's name.
    pub fn name(&self) -> &'static str {
        match self {
            StabilityModel::Projected => "projected",
            StabilityModel::Friction => "friction",
        }
    }
}

/// Whole-body static stability (seed section 6.4): the GCoM at least `margin` inside the
/// support polygon of the problem's supports, their contacts taken at `q0` and projected along
/// `gravity`; or, with [`StabilityModel::Friction`], inside their static-equilibrium region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Required signed distance of the GCoM to the polygon's boundary \[m\] (default 0.01;
    /// negative values allow the GCoM that far outside).
    pub margin: f64,
    /// Gravity in the world; only its direction counts (default `-z`).
    pub gravity: Vector3<f64>,
    /// Priority level (default [`STABILITY_PRIORITY`], before the targets).
    pub priority: i64,
    /// The region (default [`StabilityModel::Projected`], the seed's).
    pub model: StabilityModel,
    /// Friction coefficient of the contacts whose support gives none (friction model; default
    /// [`crate::stability::equilibrium::DEFAULT_MU`]).
    pub mu: f64,
    /// Edges of the linearised friction pyramids (friction model; default
    /// [`crate::stability::equilibrium::DEFAULT_SIDES`]).
    pub sides: usize,
}

impl Stability {
    /// The default margin \[m\].
    pub const DEFAULT_MARGIN: f64 = 0.01;

    /// Stability with `margin` \[m\] and the other defaults.
    ///
    /// ```
    /// use mikp_core::nalgebra::Vector3;
    /// let s = mikp_core::problem::Stability::new(0.02).with_gravity(Vector3::new(0.0, 0.0, -9.81)).with_priority(-2);
    /// assert_eq!((s.margin, s.priority), (0.02, -2));
    /// ```
    pub fn new(margin: f64) -> Self {
        Stability { margin, ..Stability::default() }
    }

    /// Sets the gravity vector (only its direction counts).
    #[must_use]
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// Sets the priority level.
    #[must_use]
    pub fn with_priority(mut self, priority: i64) -> Self {
        self.priority = priority;
        self
    }

    /// Sets the friction model with coefficient `mu`.
    #[must_use]
    pub fn with_friction(mut self, mu: f64) -> Self {
        self.model = StabilityModel::Friction;
        self.mu = mu;
        self
    }

    /// Checks the values: a finite margin, a finite non-zero gravity, a finite `mu >= 0`,
    /// 3 to 256 sides.
    pub fn validate(&self) -> Result<()> {
        if !self.margin.is_finite() {
            return Err(Error::bad_argument("margin", format!("must be finite, got {}", self.margin)));
        }
        crate::stability::equilibrium::check_mu(self.mu, "mu")?;
        crate::stability::equilibrium::check_sides(self.sides)?;
        crate::stability::gravity_direction(self.gravity).map(|_| ())
    }
}

impl Default for Stability {
    fn default() -> Self {
        Stability {
            margin: Self::DEFAULT_MARGIN,
            gravity: Vector3::new(0.0, 0.0, -1.0),
            priority: STABILITY_PRIORITY,
            model: StabilityModel::Projected,
            mu: crate::stability::equilibrium::DEFAULT_MU,
            sides: crate::stability::equilibrium::DEFAULT_SIDES,
        }
    }
}

/// How far apart collision constraints keep what they check: every checked pair's signed
/// distance `d(q) >= margin`, measured on the convex collision shapes
/// ([`crate::collision`]); pairs farther than `margin + activation` cost nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// Required distance \[m\] (default 0.01; 0 allows touching, negative values allow that
    /// much penetration).
    pub margin: f64,
    /// Distance beyond the margin within which pairs are measured and linearised \[m\]
    /// (default 0.05): a step rarely moves a link farther than this.
    pub activation: f64,
    /// Priority level (default [`STABILITY_PRIORITY`], before the targets).
    pub priority: i64,
}

impl Clearance {
    /// The default margin \[m\].
    pub const DEFAULT_MARGIN: f64 = 0.01;
    /// The default activation distance \[m\].
    pub const DEFAULT_ACTIVATION: f64 = 0.05;

    /// A clearance of `margin` \[m\] with the other defaults.
    pub fn new(margin: f64) -> Self {
        Clearance { margin, ..Clearance::default() }
    }

    /// Checks the values: a finite margin, a positive finite activation distance.
    pub fn validate(&self) -> Result<()> {
        if !self.margin.is_finite() {
            return Err(Error::bad_argument("margin", format!("must be finite, got {}", self.margin)));
        }
        if !(self.activation.is_finite() && self.activation > 0.0) {
            return Err(Error::bad_argument(
                "activation",
                format!("must be positive and finite, got {}", self.activation),
            ));
        }
        Ok(())
    }
}

impl Default for Clearance {
    fn default() -> Self {
        Clearance { margin: Self::DEFAULT_MARGIN, activation: Self::DEFAULT_ACTIVATION, priority: STABILITY_PRIORITY }
    }
}

/// The weight and priority of an optimisation term (seed Eq. 6.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// Weight `w > 0` of `F = w |r|^2 / 2` (default 1e-3).
    pub weight: f64,
    /// Priority level (default [`OBJECTIVE_PRIORITY`], after every target).
    pub priority: i64,
}

impl Objective {
    /// The default weight.
    pub const DEFAULT_WEIGHT: f64 = 1e-3;

    /// Checks the weight: positive and finite.
    pub fn validate(&self) -> Result<()> {
        if self.weight.is_finite() && self.weight > 0.0 {
            Ok(())
        } else {
            Err(Error::bad_argument("weight", format!("must be positive and finite, got {}", self.weight)))
        }
    }
}

impl Default for Objective {
    fn default() -> Self {
        Objective { weight: Self::DEFAULT_WEIGHT, priority: OBJECTIVE_PRIORITY }
    }
}

/// A constraint or optimisation term of a problem (seed section 6.1), bound to the problem's
/// supports and start when the problem is built. Adding a built-in kind is a variant here plus
/// its arm in [`crate::solve::Problem`]'s builder.
#[derive(Debug, Clone)]
pub enum ConstraintSpec {
    /// Whole-body static stability over the supports' polygon.
    Stability(Stability),
    /// `argmin |q - q0|`: the smallest joint change ([`crate::constraints::JointChange`]).
    JointChange(Objective),
    /// `argmin |q - posture|` ([`crate::constraints::PostureRegularization`]).
    Posture {
        /// The reference posture (dof values).
        q: Vec<f64>,
        /// Its weight and priority.
        objective: Objective,
    },
    /// `argmin |GCoM(q) - point|`: the ground-projected centre of mass (on the plane normal to
    /// `-z`) drawn to `point` (world `x`, `y`), by default the centroid of the supports' polygon
    /// ([`crate::stability::ComCentring`]).
    ComCentring {
        /// The point, or `None` for the centroid of the supports' polygon at `q0`.
        point: Option<[f64; 2]>,
        /// Its weight (default [`crate::stability::ComCentring::DEFAULT_WEIGHT`]) and priority.
        objective: Objective,
    },
    /// No self-collision: every checked link pair of the model
    /// ([`crate::collision::CollisionModel::pairs`]) at least the margin apart.
    SelfCollision(Clearance),
    /// Every link with a collision shape at least the margin from every obstacle (half-spaces,
    /// the floor, not checked against the supports).
    Collision {
        /// The obstacles.
        obstacles: Arc<[crate::collision::Obstacle]>,
        /// The margin and activation distance.
        clearance: Clearance,
    },
    /// Any other [`Constraint`] (validated against the model when the problem is built).
    Custom(Arc<dyn Constraint>),
}

impl ConstraintSpec {
    /// Checks what can be checked without a model (margins, gravity, weights, finite values).
    pub fn validate(&self) -> Result<()> {
        match self {
            ConstraintSpec::Stability(s) => s.validate(),
            ConstraintSpec::JointChange(o) => o.validate(),
            ConstraintSpec::Posture { q, objective } => {
                if let Some(v) = q.iter().find(|v| !v.is_finite()) {
                    return Err(Error::NonFinite { what: "posture q".into(), value: *v });
                }
                objective.validate()
            }
            ConstraintSpec::ComCentring { point, objective } => {
                if let Some(v) = point.iter().flatten().find(|v| !v.is_finite()) {
                    return Err(Error::NonFinite { what: "centring point".into(), value: *v });
                }
                objective.validate()
            }
            ConstraintSpec::SelfCollision(c) | ConstraintSpec::Collision { clearance: c, .. } => c.validate(),
            ConstraintSpec::Custom(_) => Ok(()),
        }
    }
}

/// The whole question of a solve. Build it with [`Spec::new`] and the setters (or the public
/// fields), then [`Spec::solve`] it, or [`Spec::build`] the [`crate::solve::Problem`] to
/// evaluate it.
///
/// ```
/// use mikp_core::problem::{ConstraintSpec, Spec, Stability, Support, Target};
/// use nalgebra::Vector3;
///
/// let nao = mikp_core::models::nao();
/// let spec = Spec::new(vec![Target::position("r_gripper", Vector3::new(0.10, -0.10, 0.15))])
///     .supports(vec![Support::new("l_sole"), Support::new("r_sole")])
///     .constraint(ConstraintSpec::Stability(Stability::new(0.01)));
/// let sol = spec.solve(&nao).unwrap();
/// assert!(sol.success && sol.margin.unwrap() >= 0.01 - 1e-6);
/// ```
#[derive(Debug, Clone, Default)]
pub struct Spec {
    /// Points on links that must reach world poses.
    pub targets: Vec<Target>,
    /// Links that stay where they are at `q0`; the first one anchors the base.
    pub supports: Vec<Support>,
    /// Constraints and optimisation terms.
    pub constraints: Vec<ConstraintSpec>,
    /// The start configuration, where the supports' poses are taken (default: the model's
    /// neutral configuration, [`crate::Model::neutral`]).
    pub q0: Option<Vec<f64>>,
    /// The root's world pose at `q0` (default identity; with supports it only places the robot
    /// at `q0`).
    pub base_pose: Pose,
    /// The solver and its options.
    pub options: SolveOptions,
}

impl Spec {
    /// A problem with these targets and every other part at its default.
    pub fn new(targets: Vec<Target>) -> Self {
        Spec { targets, ..Spec::default() }
    }

    /// The problem of `targets` and `supports` from `q0` with the root at `base_pose`, no
    /// constraints and the default options.
    pub fn from_parts(targets: &[Target], supports: &[Support], q0: &[f64], base_pose: &Pose) -> Self {
        Spec {
            targets: targets.to_vec(),
            supports: supports.to_vec(),
            q0: Some(q0.to_vec()),
            base_pose: *base_pose,
            ..Spec::default()
        }
    }

    /// Adds whole-body static stability with `margin` \[m\] under `gravity` (default priority).
    #[must_use]
    pub fn stability(self, margin: f64, gravity: Vector3<f64>) -> Self {
        self.constraint(ConstraintSpec::Stability(Stability { margin, gravity, ..Stability::default() }))
    }

    /// Sets the supports.
    #[must_use]
    pub fn supports(mut self, supports: Vec<Support>) -> Self {
        self.supports = supports;
        self
    }

    /// Adds a constraint or optimisation term.
    #[must_use]
    pub fn constraint(mut self, constraint: ConstraintSpec) -> Self {
        self.constraints.push(constraint);
        self
    }

    /// Sets the start configuration.
    #[must_use]
    pub fn q0(mut self, q0: Vec<f64>) -> Self {
        self.q0 = Some(q0);
        self
    }

    /// Sets the root's world pose at `q0`.
    #[must_use]
    pub fn base_pose(mut self, base_pose: Pose) -> Self {
        self.base_pose = base_pose;
        self
    }

    /// Sets the solve options.
    #[must_use]
    pub fn options(mut self, options: SolveOptions) -> Self {
        self.options = options;
        self
    }
}
