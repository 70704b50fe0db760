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
mod urdf;

pub use joint::{Coordinate, Joint, JointKind, JointSpec, Limits, Mimic};
pub use link::{Geometry, Inertial, Link, Shape};

use crate::error::{Error, Result, close_matches};
use nalgebra::{Unit, Vector3};
use std::collections::HashMap;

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
}

fn check_finite(element: &str, what: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(Error::model(element, format!("{what} is not finite ({v})"))),
        None => Ok(()),
    }
}

/// The direction of a finite `axis`, `None` when its length is 1e-12 or less. The axis is scaled
/// by its largest component first, so that a huge one (`1e300 1e300 0`) does not overflow the
/// norm into a zero "unit" vector.
fn unit_axis(axis: &Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    let largest = axis.amax();
    if largest == 0.0 {
        return None;
    }
    let scaled = axis / largest;
    (largest * scaled.norm() > 1e-12).then(|| Unit::new_normalize(scaled))
}

fn check_inertial(element: &str, inertial: &Inertial) -> Result<()> {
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
    if (i - i.transpose()).abs().max() > 1e-9 * scale + 1e-15 {
        return Err(Error::model(element, "inertia tensor is not symmetric"));
    }
    // A physical inertia tensor is positive semi-definite. Its principal moments also obey the
    // triangle inequality, but real files break that one routinely (PR2, Romeo, ANYmal, Allegro
    // in example-robot-data, all loaded by Pinocchio), and kinematics and the CoM do not use the
    // tensor, so only a clearly negative moment is an error. Tolerance: relative for rounding in
    // CAD exports, with an absolute floor (1e-12 kg m^2) for the numerically zero tensors real
    // files carry.
    let eig = i.symmetric_eigenvalues();
    let tol = 1e-6 * scale + 1e-12;
    if eig.iter().any(|&e| e < -tol) {
        return Err(Error::model(
            element,
            format!("inertia tensor is not positive semi-definite (principal moments {:?})", eig.as_slice()),
        ));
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
    /// `lower <= upper` that hold a finite position, non-negative masses and physical inertia
    /// tensors, and mimic joints that follow an existing independent movable joint. Any failure
    /// is an [`Error::Model`] naming the element.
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
        let mut link_index = HashMap::with_capacity(links.len());
        for (i, l) in links.iter_mut().enumerate() {
            if link_index.insert(l.name.clone(), i).is_some() {
                return Err(Error::model(format!("link '{}'", l.name), "duplicate link name"));
            }
            l.parent_joint = None;
            l.child_joints.clear();
            let element = format!("link '{}'", l.name);
            check_inertial(&element, &l.inertial)?;
        }
        if links.is_empty() {
            return Err(Error::model("robot", "the model has no link"));
        }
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
                unit_axis(&s.axis).ok_or_else(|| Error::model(&element, "axis is zero"))?
            } else {
                unit_axis(&s.axis).unwrap_or(Vector3::x_axis())
            };
            let mut limits = s.limits;
            if s.kind == JointKind::Continuous {
                limits.lower = f64::NEG_INFINITY;
                limits.upper = f64::INFINITY;
            }
            let named = [("lower", limits.lower), ("upper", limits.upper), ("velocity", limits.velocity), ("effort", limits.effort)];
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
            joints[j].coordinate = Coordinate::Mimic { index, multiplier: m.multiplier, offset: m.offset };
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
        })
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

    /// Sum of all link masses \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertial.mass).sum()
    }

    /// The neutral configuration: zeros, clipped into the limits.
    pub fn neutral(&self) -> Vec<f64> {
        self.lower.iter().zip(&self.upper).map(|(&lo, &hi)| 0.0f64.clamp(lo, hi)).collect()
    }

    /// Index of the link called `name`, or [`Error::UnknownLink`] with close matches.
    pub fn link_id(&self, name: &str) -> Result<usize> {
        self.link_index.get(name).copied().ok_or_else(|| Error::UnknownLink {
            name: name.to_string(),
            suggestions: close_matches(name, self.links.iter().map(|l| l.name.as_str())),
        })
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

    /// The model with `postures` added to its library. Each must have `dof` finite values
    /// within the limits, otherwise [`Error::InvalidArgument`] naming it.
    pub fn with_postures(mut self, postures: Vec<(String, Vec<f64>)>) -> Result<Model> {
        for (name, q) in &postures {
            self.check_configuration(q).map_err(|e| Error::InvalidArgument(format!("posture '{name}': {e}")))?;
            if let Some(i) = (0..q.len()).find(|&i| q[i] < self.lower[i] || q[i] > self.upper[i]) {
                return Err(Error::InvalidArgument(format!(
                    "posture '{name}': joint '{}' = {} is outside [{}, {}]",
                    self.joints[self.active[i]].name, q[i], self.lower[i], self.upper[i]
                )));
            }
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

    /// Checks that `q` has length [`Model::dof`] and finite values.
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::DimensionMismatch {
                what: "q".into(),
                expected: format!("{} values (dof)", self.dof()),
                found: format!("{} values", q.len()),
            });
        }
        match q.iter().find(|v| !v.is_finite()) {
            Some(v) => Err(Error::NonFinite { what: "q".into(), value: *v }),
            None => Ok(()),
        }
    }
}
