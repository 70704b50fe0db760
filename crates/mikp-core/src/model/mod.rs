//! The robot model: an immutable kinematic tree of links and joints.
//!
//! A [`Model`] is built once (from URDF, from D-H tables, or from [`Link`] and [`JointSpec`] parts with
//! [`Model::new`]), validated, and then shared read-only (`Send + Sync`) by every computation.
//! Configurations are plain `&[f64]` slices in [`Model::joint_names`] order, one value per
//! independent movable joint; mimic joints take their value from their leader.

mod chain;
pub mod dh;
mod joint;
mod link;
pub mod mesh;
mod srdf;
mod urdf;

pub use joint::{Coordinate, Joint, JointKind, JointSpec, Limits, Mimic};
pub use link::{Geometry, Inertial, Link, Shape};
pub use srdf::{DisabledPair, GroupState, Srdf};

use crate::error::{Error, Result, close_matches};
use crate::math::unit_direction;
use nalgebra::Vector3;
use std::collections::HashMap;

/// The largest joint value (rad or m, in magnitude) a model represents. Beyond it FK stops
/// being a number (the axis-angle norm of 1.3e154 overflows, a translation of 1e308 adds up to
/// infinity): [`Model::new`] refuses finite limits beyond it, and
/// [`Model::check_configuration`] refuses configurations that would give any joint, mimic
/// followers included, a larger value.
pub const MAX_JOINT_VALUE: f64 = 1e100;

/// A validated kinematic tree.
#[derive(Debug, Clone)]
pub struct Model {
    name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    root: usize,
    /// Joints in depth-first order from the root: every joint comes after its parent link's joint.
    order: Vec<usize>,
    /// For each configuration index, the joint it drives.
    active: Vec<usize>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Number of joints between the root and each link.
    depth: Vec<usize>,
    chains: Vec<Chain>,
    postures: Vec<(String, Vec<f64>)>,
    link_index: HashMap<String, usize>,
    joint_index: HashMap<String, usize>,
    /// What was accepted but looks wrong (see [`Model::warnings`]).
    warnings: Vec<String>,
    /// For each configuration index, the values that keep the joint and its mimic followers
    /// within [`MAX_JOINT_VALUE`].
    range: Vec<(f64, f64)>,
    /// The largest link mass (1 for a massless model): the CoM sums masses divided by it, so
    /// that mass times position cannot overflow.
    mass_scale: f64,
    /// Link pairs an SRDF exempts from collision checks (see [`Model::disabled_collisions`]).
    disabled_collisions: Vec<(usize, usize)>,
    /// Other names users know links by (see [`Model::with_link_aliases`]): alias, link index.
    link_aliases: Vec<(String, usize)>,
    /// The collision model, built on first use ([`Model::collision`]).
    collision: std::sync::OnceLock<std::sync::Arc<crate::collision::CollisionModel>>,
}

fn check_finite(element: &str, what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(Error::model(element, format!("{what} is not finite ({v})"))),
        None => Ok(()),
    }
}

/// Checks a collision shape given through [`Model::with_collision_geometry`]: sizes finite and
/// positive (a capsule's length may be 0, a ball), a mesh with its hull loaded.
fn check_collision_shape(shape: &Shape, link: &str) -> Result<()> {
    let (sizes, zero_ok): (Vec<f64>, Vec<f64>) = match shape {
        Shape::Box { size } => (size.iter().copied().collect(), vec![]),
        Shape::Sphere { radius } => (vec![*radius], vec![]),
        Shape::Cylinder { radius, length } => (vec![*radius, *length], vec![]),
        Shape::Capsule { radius, length } => (vec![*radius], vec![*length]),
        Shape::Mesh { hull, .. } if hull.is_empty() => {
            return Err(Error::bad_argument("collision shape", format!("of link '{link}' is a mesh without a hull")));
        }
        Shape::Mesh { .. } => (vec![], vec![]),
    };
    if sizes.iter().any(|v| !(v.is_finite() && *v > 0.0)) || zero_ok.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(Error::bad_argument(
            "collision shape",
            format!("of link '{link}' must have finite positive sizes, got {shape:?}"),
        ));
    }
    Ok(())
}

/// Checks a link's mass properties: a negative or non-finite mass, or a non-finite centre of
/// mass or inertia, break the CoM and are errors. A non-physical inertia tensor (not
/// symmetric, or with a clearly negative principal moment) is only a warning pushed on
/// `warnings`: kinematics and the CoM do not use the tensor.
fn check_inertial(element: &str, inertial: &Inertial, warnings: &mut Vec<String>) -> Result<()> {
    let m = inertial.mass;
    if !m.is_finite() {
        return Err(Error::model(element, format!("mass is not finite ({m})")));
    }
    if m < 0.0 {
        return Err(Error::model(element, format!("negative mass {m} kg")));
    }
    check_finite(element, "centre of mass", inertial.com.as_slice())?;
    check_finite(element, "inertia", inertial.inertia.as_slice())?;
    let i = &inertial.inertia;
    let scale = i.abs().max();
    let unused = "mikp does not use the tensor (kinematics and the CoM need only the mass)";
    if (i - i.transpose()).abs().max() > 1e-9 * scale + 1e-15 {
        warnings.push(format!("{element}: inertia tensor is not symmetric; {unused}"));
        return Ok(());
    }
    // A physical inertia tensor is positive semi-definite. Its principal moments also obey the
    // triangle inequality, but real files break that one routinely (PR2, Romeo, ANYmal, Allegro
    // in example-robot-data, all loaded by Pinocchio), so only a clearly negative moment is
    // reported (TIAGo's antennas have one). Tolerance: relative for rounding in CAD exports,
    // with an absolute floor (1e-12 kg m^2) for the numerically zero tensors real files carry.
    let eig = i.symmetric_eigenvalues();
    let tol = 1e-6 * scale + 1e-12;
    if eig.iter().any(|&e| e < -tol) {
        warnings.push(format!(
            "{element}: inertia tensor is not positive semi-definite (principal moments {:?}); {unused}",
            eig.as_slice()
        ));
    }
    Ok(())
}

/// The leader values `q` for which `multiplier * q + offset` lies in `[lo, hi]` (`multiplier`
/// not zero; `+ 0.0` turns a `-0` end into `0`).
fn preimage(multiplier: f64, offset: f64, lo: f64, hi: f64) -> (f64, f64) {
    let (a, b) = ((lo - offset) / multiplier + 0.0, (hi - offset) / multiplier + 0.0);
    if multiplier > 0.0 { (a, b) } else { (b, a) }
}

/// Narrows the limits of joint `leader` so that its mimic follower `follower` (`value =
/// multiplier * q + offset`) stays within its own limits: the follower's range mapped back
/// through the mimic (its ends swap for a negative multiplier), intersected with the
/// leader's. A narrowing is reported on `warnings`; an empty intersection, or a zero multiplier
/// whose constant offset lies outside the follower's limits, is an [`Error::Model`] naming the
/// follower.
fn bound_leader_by_follower(
    joints: &mut [Joint],
    leader: usize,
    follower: usize,
    warnings: &mut Vec<String>,
) -> Result<()> {
    let Coordinate::Mimic { multiplier, offset, .. } = joints[follower].coordinate else {
        return Ok(());
    };
    let (lo, hi) = (joints[follower].limits.lower, joints[follower].limits.upper);
    let element = format!("joint '{}'", joints[follower].name);
    let leader_name = joints[leader].name.clone();
    let mimic = format!("{multiplier} * {leader_name} + {offset}");
    if multiplier == 0.0 {
        return if (lo..=hi).contains(&offset) {
            Ok(())
        } else {
            Err(Error::model(element, format!("its value {mimic} = {offset} is outside its limits [{lo}, {hi}]")))
        };
    }
    let (a, b) = preimage(multiplier, offset, lo, hi);
    let limits = &mut joints[leader].limits;
    let (lower, upper) = (limits.lower.max(a), limits.upper.min(b));
    if lower > upper {
        return Err(Error::model(
            element,
            format!(
                "its limits [{lo}, {hi}] need {leader_name} in [{a}, {b}], outside that joint's limits [{}, {}] (value = {mimic})",
                limits.lower, limits.upper
            ),
        ));
    }
    if lower > limits.lower || upper < limits.upper {
        warnings.push(format!(
            "joint '{leader_name}': limits [{}, {}] narrowed to [{lower}, {upper}] so that its mimic follower {element} (value = {mimic}) stays within its limits [{lo}, {hi}]",
            limits.lower, limits.upper
        ));
        (limits.lower, limits.upper) = (lower, upper);
    }
    Ok(())
}

/// A kinematic chain of the tree: a serial run of joints that starts at the root or at a link
/// where the tree branches, and ends at a leaf or at the next branching (seed section 4.1.2: a
/// robot is a set of chains from its reference frame). Used by the per-chain solver (Algorithm 7).
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// The name of the chain's last link.
    pub name: String,
    /// Configuration indices moved by the chain's joints (a mimic joint counts for its leader).
    pub coordinates: Vec<usize>,
}

/// Splits the tree into chains (see [`Chain`]); chains without movable joints are dropped.
fn split_chains(links: &[Link], joints: &[Joint], root: usize) -> Vec<Chain> {
    let mut chains = Vec::new();
    // Each stack entry starts a chain with the joint it names.
    let mut starts: Vec<usize> = links[root].child_joints.iter().rev().copied().collect();
    while let Some(first) = starts.pop() {
        let mut coordinates = Vec::new();
        let mut j = first;
        loop {
            if let Some((c, _)) = joints[j].column() {
                if !coordinates.contains(&c) {
                    coordinates.push(c);
                }
            }
            let children = &links[joints[j].child].child_joints;
            if children.len() == 1 {
                j = children[0];
            } else {
                starts.extend(children.iter().rev());
                break;
            }
        }
        if !coordinates.is_empty() {
            chains.push(Chain { name: links[joints[j].child].name.clone(), coordinates });
        }
    }
    chains
}

/// Renumbers links so that the root comes first and every link follows its parent (the joint
/// depth-first order); returns the links, the joints with renumbered link indices, and the
/// new root index (0).
fn reorder_links(
    links: Vec<Link>,
    mut joints: Vec<Joint>,
    root: usize,
    order: &[usize],
) -> (Vec<Link>, Vec<Joint>, usize) {
    let old_of_new: Vec<usize> = std::iter::once(root).chain(order.iter().map(|&j| joints[j].child)).collect();
    let mut new_of_old = vec![0; links.len()];
    for (new, &old) in old_of_new.iter().enumerate() {
        new_of_old[old] = new;
    }
    for j in &mut joints {
        j.parent = new_of_old[j.parent];
        j.child = new_of_old[j.child];
    }
    let mut slots: Vec<Option<Link>> = links.into_iter().map(Some).collect();
    let links = old_of_new.iter().map(|&old| slots[old].take().expect("each link is placed once")).collect();
    (links, joints, 0)
}

impl Model {
    /// Builds and validates a model from its links and joints.
    ///
    /// Checks: unique link and joint names, every joint's links exist, each link has at most one
    /// parent joint, exactly one root and no cycle, finite origins and non-zero axes, limits with
    /// `lower <= upper` that hold a finite position and are finite only within
    /// ±[`MAX_JOINT_VALUE`], velocity and effort limits that are not negative or NaN, finite
    /// non-negative masses with a finite sum, and mimic joints that follow an existing
    /// independent movable joint with a finite multiplier and an offset within
    /// ±[`MAX_JOINT_VALUE`]. Any failure is an [`Error::Model`] naming the element.
    ///
    /// A mimic follower's limits bound its leader: the leader's limits are narrowed so that
    /// the follower stays within its own (an empty intersection is an error). A narrowing,
    /// and an inertia tensor that is not physical (kinematics and the CoM do not use it), are
    /// recorded in [`Model::warnings`].
    ///
    /// ```
    /// use mikp_core::model::{JointKind, JointSpec, Limits, Link, Inertial, Model};
    /// use nalgebra::Vector3;
    /// let links = vec![Link::new("base", Inertial::massless()), Link::new("arm", Inertial::point(1.0, Vector3::new(0.5, 0.0, 0.0)))];
    /// let joints = vec![JointSpec {
    ///     name: "shoulder".into(), kind: JointKind::Revolute, parent: "base".into(), child: "arm".into(),
    ///     origin: mikp_core::math::Pose::identity(), axis: Vector3::z(), limits: Limits::position(-1.0, 1.0), mimic: None,
    /// }];
    /// let model = Model::new("one-link", links, joints).unwrap();
    /// assert_eq!(model.dof(), 1);
    /// assert_eq!(model.root_link().name, "base");
    /// ```
    pub fn new(name: impl Into<String>, mut links: Vec<Link>, specs: Vec<JointSpec>) -> Result<Model> {
        let mut warnings = Vec::new();
        let mut link_index = HashMap::with_capacity(links.len());
        for (i, l) in links.iter_mut().enumerate() {
            if link_index.insert(l.name.clone(), i).is_some() {
                return Err(Error::model(format!("link '{}'", l.name), "duplicate link name"));
            }
            l.parent_joint = None;
            l.child_joints.clear();
            let element = format!("link '{}'", l.name);
            check_inertial(&element, &l.inertial, &mut warnings)?;
        }
        if links.is_empty() {
            return Err(Error::model("robot", "the model has no link"));
        }
        let total_mass: f64 = links.iter().map(|l| l.inertial.mass).sum();
        if !total_mass.is_finite() {
            return Err(Error::model("robot", "the link masses sum to more than the largest number (1.8e308 kg)"));
        }
        let heaviest = links.iter().map(|l| l.inertial.mass).fold(0.0, f64::max);
        let mass_scale = if heaviest > 0.0 { heaviest } else { 1.0 };
        let mut joint_index = HashMap::with_capacity(specs.len());
        for (i, j) in specs.iter().enumerate() {
            if joint_index.insert(j.name.clone(), i).is_some() {
                return Err(Error::model(format!("joint '{}'", j.name), "duplicate joint name"));
            }
        }
        let mut joints = Vec::with_capacity(specs.len());
        for (ji, s) in specs.iter().enumerate() {
            let element = format!("joint '{}'", s.name);
            let find = |link: &str, role: &str| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| Error::model(&element, format!("{role} link '{link}' does not exist")))
            };
            let parent = find(&s.parent, "parent")?;
            let child = find(&s.child, "child")?;
            if parent == child {
                return Err(Error::model(&element, format!("link '{}' is its own parent", s.parent)));
            }
            if let Some(prev) = links[child].parent_joint {
                return Err(Error::model(
                    &element,
                    format!("link '{}' already has parent joint '{}' (a kinematic loop)", s.child, specs[prev].name),
                ));
            }
            links[child].parent_joint = Some(ji);
            links[parent].child_joints.push(ji);
            check_finite(&element, "origin", s.origin.translation.vector.as_slice())?;
            check_finite(&element, "origin rotation", s.origin.rotation.coords.as_slice())?;
            check_finite(&element, "axis", s.axis.as_slice())?;
            let axis = if s.kind.is_movable() {
                unit_direction(&s.axis).ok_or_else(|| Error::model(&element, "axis is zero"))?
            } else {
                unit_direction(&s.axis).unwrap_or(Vector3::x_axis())
            };
            let mut limits = s.limits;
            if s.kind == JointKind::Continuous {
                limits.lower = f64::NEG_INFINITY;
                limits.upper = f64::INFINITY;
            }
            let named = [
                ("lower", limits.lower),
                ("upper", limits.upper),
                ("velocity", limits.velocity),
                ("effort", limits.effort),
            ];
            if let Some((what, _)) = named.iter().find(|(_, v)| v.is_nan()) {
                return Err(Error::model(&element, format!("{what} limit is NaN")));
            }
            if matches!(s.kind, JointKind::Revolute | JointKind::Prismatic) {
                if limits.lower > limits.upper {
                    return Err(Error::model(
                        &element,
                        format!("lower limit {} is above upper limit {}", limits.lower, limits.upper),
                    ));
                }
                // [inf, inf] or [-inf, -inf]: no position at all (the neutral one would be infinite).
                if limits.lower == f64::INFINITY || limits.upper == f64::NEG_INFINITY {
                    return Err(Error::model(
                        &element,
                        format!("limits [{}, {}] hold no finite position", limits.lower, limits.upper),
                    ));
                }
            }
            if let Some((what, v)) = named[2..].iter().find(|(_, v)| *v < 0.0) {
                return Err(Error::model(&element, format!("{what} limit {v} is negative")));
            }
            if let Some((what, v)) = named[..2].iter().find(|(_, v)| v.is_finite() && v.abs() > MAX_JOINT_VALUE) {
                return Err(Error::model(
                    &element,
                    format!(
                        "{what} limit {v:e} is beyond ±{MAX_JOINT_VALUE:e}, the largest joint value mikp represents"
                    ),
                ));
            }
            joints.push(Joint {
                name: s.name.clone(),
                kind: s.kind,
                parent,
                child,
                origin: s.origin,
                axis,
                limits,
                coordinate: Coordinate::None,
            });
        }
        let roots: Vec<usize> = (0..links.len()).filter(|&i| links[i].parent_joint.is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(Error::model("robot", "every link has a parent: the joints form a cycle"));
            }
            many => {
                let names: Vec<&str> = many.iter().take(5).map(|&i| links[i].name.as_str()).collect();
                return Err(Error::model(
                    "robot",
                    format!("the links do not form one tree: several root links {names:?}"),
                ));
            }
        };
        // Depth-first order from the root; links not reached lie on a cycle.
        let mut order = Vec::with_capacity(joints.len());
        let mut stack: Vec<usize> = links[root].child_joints.iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            order.push(j);
            stack.extend(links[joints[j].child].child_joints.iter().rev());
        }
        if order.len() != joints.len() {
            let reached: std::collections::HashSet<usize> = order.iter().copied().collect();
            let j = (0..joints.len()).find(|j| !reached.contains(j)).expect("an unreached joint exists");
            return Err(Error::model(format!("joint '{}'", joints[j].name), "lies on a kinematic cycle"));
        }
        // Links in depth-first order too (root first), whatever the file's order.
        let (links, mut joints, root) = reorder_links(links, joints, root, &order);
        let link_index: HashMap<String, usize> = links.iter().enumerate().map(|(i, l)| (l.name.clone(), i)).collect();
        // Configuration indices: independent movable joints in depth-first order.
        let mut active = Vec::new();
        for &j in &order {
            if joints[j].kind.is_movable() && specs[j].mimic.is_none() {
                joints[j].coordinate = Coordinate::Index(active.len());
                active.push(j);
            }
        }
        let mut range = vec![(-MAX_JOINT_VALUE, MAX_JOINT_VALUE); active.len()];
        for &j in &order {
            let Some(m) = &specs[j].mimic else { continue };
            let element = format!("joint '{}'", joints[j].name);
            if !joints[j].kind.is_movable() {
                continue; // a fixed joint has nothing to follow
            }
            let leader = *joint_index
                .get(&m.leader)
                .ok_or_else(|| Error::model(&element, format!("mimics joint '{}', which does not exist", m.leader)))?;
            let Coordinate::Index(index) = joints[leader].coordinate else {
                return Err(Error::model(
                    &element,
                    format!("mimics joint '{}', which is fixed or itself a mimic", m.leader),
                ));
            };
            if !m.multiplier.is_finite() || !m.offset.is_finite() {
                return Err(Error::model(&element, "mimic multiplier and offset must be finite"));
            }
            if m.offset.abs() > MAX_JOINT_VALUE {
                return Err(Error::model(
                    &element,
                    format!(
                        "mimic offset {:e} is beyond ±{MAX_JOINT_VALUE:e}, the largest joint value mikp represents",
                        m.offset
                    ),
                ));
            }
            if m.multiplier != 0.0 {
                let (a, b) = preimage(m.multiplier, m.offset, -MAX_JOINT_VALUE, MAX_JOINT_VALUE);
                range[index] = (range[index].0.max(a), range[index].1.min(b));
            }
            joints[j].coordinate = Coordinate::Mimic { index, multiplier: m.multiplier, offset: m.offset };
            bound_leader_by_follower(&mut joints, leader, j, &mut warnings)?;
        }
        // Some value within each joint's limits must keep its followers representable too (only
        // a huge multiplier can break this). The limits themselves stay as they are (a
        // continuous leader keeps infinite ones); the solvers clamp into both.
        for (i, &j) in active.iter().enumerate() {
            let limits = &joints[j].limits;
            if limits.lower.max(range[i].0) > limits.upper.min(range[i].1) {
                return Err(Error::model(
                    format!("joint '{}'", joints[j].name),
                    format!(
                        "its mimic followers take values beyond ±{MAX_JOINT_VALUE:e} at every value within its limits"
                    ),
                ));
            }
        }
        let lower = active.iter().map(|&j| joints[j].limits.lower).collect();
        let upper = active.iter().map(|&j| joints[j].limits.upper).collect();
        let mut depth = vec![0; links.len()];
        for &j in &order {
            depth[joints[j].child] = depth[joints[j].parent] + 1;
        }
        let chains = split_chains(&links, &joints, root);
        Ok(Model {
            name: name.into(),
            links,
            joints,
            root,
            order,
            active,
            lower,
            upper,
            depth,
            chains,
            postures: Vec::new(),
            link_index,
            joint_index,
            warnings,
            disabled_collisions: Vec::new(),
            link_aliases: Vec::new(),
            collision: std::sync::OnceLock::new(),
            range,
            mass_scale,
        })
    }

    /// What the model was built with that looks wrong but does not break what mikp computes,
    /// one message per finding, each starting with the element (`link 'x': ...`): inertia
    /// tensors that are not physical (mikp does not use them), and joint limits narrowed
    /// because a mimic follower's limits bound its leader. Empty for a clean model. The
    /// Python loaders emit each as a `mikp.ModelWarning`.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The cache behind [`Model::collision`].
    pub(crate) fn collision_cache(&self) -> &std::sync::OnceLock<std::sync::Arc<crate::collision::CollisionModel>> {
        &self.collision
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of independent coordinates (the length of a configuration `q`).
    pub fn dof(&self) -> usize {
        self.active.len()
    }

    /// All links; indices are stable for the life of the model.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// All joints, fixed and mimic ones included.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Joint indices in depth-first order from the root (parents before children).
    pub fn joint_order(&self) -> &[usize] {
        &self.order
    }

    /// The root link (the reference frame: pelvis, torso or base).
    pub fn root_link(&self) -> &Link {
        &self.links[self.root]
    }

    /// Index of the root link.
    pub fn root(&self) -> usize {
        self.root
    }

    /// For configuration index `i`, the index of the joint it drives.
    pub fn active_joints(&self) -> &[usize] {
        &self.active
    }

    /// Names of the independent joints, in configuration order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.active.iter().map(|&j| self.joints[j].name.as_str()).collect()
    }

    /// Lower position limits in configuration order (`-inf` for continuous joints).
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper position limits in configuration order (`+inf` for continuous joints).
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Velocity limits in configuration order (`+inf` where unknown).
    pub fn velocity_limits(&self) -> Vec<f64> {
        self.active.iter().map(|&j| self.joints[j].limits.velocity).collect()
    }

    /// Sum of all link masses \[kg\] (always finite: [`Model::new`] refuses more).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertial.mass).sum()
    }

    /// For each configuration index, the values `[lo, hi]` that give the joint and its mimic
    /// followers values within ±[`MAX_JOINT_VALUE`]: ±`MAX_JOINT_VALUE` itself, narrower for a
    /// leader with a huge multiplier. [`Model::check_configuration`] refuses values outside,
    /// and the solvers clamp into it as into the limits.
    pub fn representable(&self) -> &[(f64, f64)] {
        &self.range
    }

    /// The largest link mass \[kg\], or 1 for a massless model: the centre of mass weighs links
    /// by their mass divided by it, which leaves the CoM unchanged and keeps every sum of
    /// mass times position finite.
    pub(crate) fn mass_scale(&self) -> f64 {
        self.mass_scale
    }

    /// The neutral configuration: zeros, clipped into the limits.
    pub fn neutral(&self) -> Vec<f64> {
        self.lower.iter().zip(&self.upper).map(|(&lo, &hi)| 0.0f64.clamp(lo, hi)).collect()
    }

    /// Index of the link called `name`, or [`Error::UnknownLink`] with close matches: first the
    /// links of the aliases closest to `name` (see [`Model::with_link_aliases`]: the built-in
    /// NAO's `RHand` suggests `r_gripper`), then the link names closest to it.
    pub fn link_id(&self, name: &str) -> Result<usize> {
        self.link_index.get(name).copied().ok_or_else(|| {
            // An alias written as is (whatever the case) names its link alone; else the closest.
            let exact: Vec<String> = self
                .link_aliases
                .iter()
                .filter(|(a, _)| a.eq_ignore_ascii_case(name))
                .map(|(a, _)| a.clone())
                .collect();
            let aliases = if exact.is_empty() {
                close_matches(name, self.link_aliases.iter().map(|(a, _)| a.as_str()))
            } else {
                exact
            };
            let mut suggestions: Vec<String> = aliases
                .iter()
                .filter_map(|a| self.link_aliases.iter().find(|(b, _)| b == a))
                .map(|&(_, l)| self.links[l].name.clone())
                .collect();
            suggestions.extend(close_matches(name, self.links.iter().map(|l| l.name.as_str())));
            let mut seen = std::collections::HashSet::new();
            suggestions.retain(|s| seen.insert(s.clone()));
            suggestions.truncate(3);
            Error::UnknownLink { name: name.to_string(), suggestions }
        })
    }

    /// The model with other names for its links (alias, link name), such as a vendor's names
    /// for its effectors. Aliases are hints only: [`Model::link_id`] does not resolve them but
    /// suggests their link when a name is unknown, so every link keeps one name. An alias of a
    /// link the model does not have is [`Error::UnknownLink`]; an alias that is itself a link
    /// name is [`Error::BadArgument`].
    pub fn with_link_aliases<'a>(mut self, aliases: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Model> {
        for (alias, link) in aliases {
            if self.link_index.contains_key(alias) {
                return Err(Error::bad_argument("link alias", format!("'{alias}' is already a link name")));
            }
            let id = self.link_id(link)?;
            self.link_aliases.push((alias.to_string(), id));
        }
        Ok(self)
    }

    /// The model with more collision shapes: each `(link name, shape placed in the link frame)`
    /// is added to that link's collision geometry (after its URDF `<collision>` shapes) and the
    /// checked pairs are computed afresh on next use. An unknown link is
    /// [`Error::UnknownLink`]; a shape with a non-finite or non-positive size, or a mesh
    /// without a loaded hull, is [`Error::BadArgument`].
    pub fn with_collision_geometry<'a>(
        mut self,
        shapes: impl IntoIterator<Item = (&'a str, Geometry)>,
    ) -> Result<Model> {
        for (link, geometry) in shapes {
            let id = self.link_id(link)?;
            check_collision_shape(&geometry.shape, link)?;
            self.links[id].collisions.push(geometry);
        }
        self.collision = std::sync::OnceLock::new();
        Ok(self)
    }

    /// The model with every collision shape replaced by `replace(link index, shape)` (for
    /// [`crate::collision::Simplification`]); the checked pairs are computed afresh on next use.
    pub(crate) fn with_collisions_replaced(mut self, replace: impl Fn(usize, &Geometry) -> Geometry) -> Model {
        for (i, link) in self.links.iter_mut().enumerate() {
            link.collisions = link.collisions.iter().map(|g| replace(i, g)).collect();
        }
        self.collision = std::sync::OnceLock::new();
        self
    }

    /// The value of every movable joint at `q`, mimic followers included (`multiplier *
    /// leader + offset`), as (joint name, value) in joint order: what a library that keeps
    /// mimic joints as coordinates of its own (Pinocchio) needs. `q` must have `dof` values
    /// ([`Error::BadArgument`] otherwise).
    pub fn joint_values(&self, q: &[f64]) -> Result<Vec<(&str, f64)>> {
        if q.len() != self.dof() {
            return Err(Error::bad_argument("q", format!("must have {} values, got {}", self.dof(), q.len())));
        }
        Ok(self.joints.iter().filter(|j| j.kind.is_movable()).map(|j| (j.name.as_str(), j.value(q))).collect())
    }

    /// Index of the joint called `name`, or [`Error::UnknownJoint`] with close matches.
    pub fn joint_id(&self, name: &str) -> Result<usize> {
        self.joint_index.get(name).copied().ok_or_else(|| Error::UnknownJoint {
            name: name.to_string(),
            suggestions: close_matches(name, self.joints.iter().map(|j| j.name.as_str())),
        })
    }

    /// The movable joints between the root and `link`, from the root down.
    pub fn path_from_root(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = link;
        while let Some(j) = self.links[l].parent_joint {
            path.push(j);
            l = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// The model's library of named postures (seed Algorithm 2's CPG library), for start-point
    /// choice.
    pub fn postures(&self) -> &[(String, Vec<f64>)] {
        &self.postures
    }

    /// The named posture `name` of the library, or `None`.
    ///
    /// ```
    /// let nao = mikp_core::models::nao();
    /// assert_eq!(nao.posture("stand").map(<[f64]>::len), Some(nao.dof()));
    /// assert!(nao.posture("fly").is_none());
    /// ```
    pub fn posture(&self, name: &str) -> Option<&[f64]> {
        self.postures.iter().find(|(n, _)| n == name).map(|(_, q)| q.as_slice())
    }

    /// The model with `postures` added to its library. Each must have `dof` finite values
    /// within the limits, otherwise [`Error::BadArgument`] naming it.
    pub fn with_postures(mut self, postures: Vec<(String, Vec<f64>)>) -> Result<Model> {
        for (name, q) in &postures {
            let what = format!("posture '{name}'");
            self.check_configuration(q)
                .map_err(|e| Error::bad_argument(&what, format!("is not a configuration: {e}")))?;
            self.check_within_limits(q, &what)?;
        }
        self.postures.extend(postures);
        Ok(self)
    }

    /// The kinematic chains of the tree (see [`Chain`]), in depth-first order.
    pub fn chains(&self) -> &[Chain] {
        &self.chains
    }

    /// Number of joints between the root and `link`.
    pub fn depth(&self, link: usize) -> usize {
        self.depth[link]
    }

    /// The parent link of `link` (`None` for the root).
    pub fn parent_link(&self, link: usize) -> Option<usize> {
        self.links[link].parent_joint.map(|j| self.joints[j].parent)
    }

    /// The deepest link that is an ancestor of (or equal to) both `a` and `b`.
    pub fn common_ancestor(&self, mut a: usize, mut b: usize) -> usize {
        while self.depth[a] > self.depth[b] {
            a = self.parent_link(a).expect("a deeper link has a parent");
        }
        while self.depth[b] > self.depth[a] {
            b = self.parent_link(b).expect("a deeper link has a parent");
        }
        while a != b {
            a = self.parent_link(a).expect("links of one tree meet at the root");
            b = self.parent_link(b).expect("links of one tree meet at the root");
        }
        a
    }

    /// Checks that every value of the configuration `q` (of length [`Model::dof`]) lies within
    /// its joint's limits: [`Error::JointLimit`] naming `what`, the first joint outside, its
    /// value and its limits.
    pub fn check_within_limits(&self, q: &[f64], what: &str) -> Result<()> {
        match (0..q.len()).find(|&i| q[i] < self.lower[i] || q[i] > self.upper[i]) {
            Some(i) => Err(Error::JointLimit {
                what: what.into(),
                joint: self.joints[self.active[i]].name.clone(),
                value: q[i],
                lower: self.lower[i],
                upper: self.upper[i],
            }),
            None => Ok(()),
        }
    }

    /// Checks that `q` has length [`Model::dof`] and finite values that give no joint, mimic
    /// followers included, a value beyond [`MAX_JOINT_VALUE`] ([`Error::BadArgument`]
    /// naming the joint).
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::DimensionMismatch {
                what: "q".into(),
                expected: format!("{} values (dof)", self.dof()),
                found: format!("{} values", q.len()),
            });
        }
        if let Some(v) = q.iter().find(|v| !v.is_finite()) {
            return Err(Error::NonFinite { what: "q".into(), value: *v });
        }
        match (0..q.len()).find(|&i| q[i] < self.range[i].0 || q[i] > self.range[i].1) {
            Some(i) => Err(Error::bad_argument(
                &format!("q[{i}] (joint '{}')", self.joints[self.active[i]].name),
                format!("= {:e} gives a joint value beyond ±{MAX_JOINT_VALUE:e}, the largest mikp represents", q[i]),
            )),
            None => Ok(()),
        }
    }
}
