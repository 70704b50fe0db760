//! Serial sub-models: the joints on the tree path between two links.

use super::{Coordinate, JointSpec, Link, Mimic, Model};
use crate::error::{Error, Result};

impl Model {
    /// The serial sub-model of the joints on the path from `base_link` down to `tip_link`, in
    /// path order, rooted at `base_link` (which then sits at the world origin unless a base pose
    /// is given), for comparisons with chain solvers such as TRAC-IK.
    ///
    /// The sub-model holds the links on the path with their own mass properties (links that
    /// branch off the path are left out). A mimic joint whose leader is on the path keeps
    /// following it; one whose leader is not becomes an independent joint with its own limits.
    /// `tip_link` must be `base_link` or lie below it in the tree, otherwise
    /// [`Error::BadArgument`].
    ///
    /// ```
    /// let nao = mikp_core::models::nao();
    /// let arm = nao.chain("torso", "l_gripper").unwrap();
    /// assert_eq!(arm.joint_names(), ["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"]);
    /// ```
    pub fn chain(&self, base_link: &str, tip_link: &str) -> Result<Model> {
        let base = self.link_id(base_link)?;
        let tip = self.link_id(tip_link)?;
        let mut path = Vec::new();
        let mut l = tip;
        while l != base {
            let Some(j) = self.links[l].parent_joint else {
                return Err(Error::bad_argument(
                    "tip_link",
                    format!(
                        "'{tip_link}' is not below link '{base_link}' in the kinematic tree; a chain runs from a link down to one of its descendants"
                    ),
                ));
            };
            path.push(j);
            l = self.joints[j].parent;
        }
        path.reverse();
        let on_path = |leader: usize| path.contains(&leader);
        let mut links = vec![strip(&self.links[base])];
        let mut specs = Vec::with_capacity(path.len());
        for &j in &path {
            let joint = &self.joints[j];
            links.push(strip(&self.links[joint.child]));
            let mimic = match joint.coordinate {
                Coordinate::Mimic { index, multiplier, offset } if on_path(self.active[index]) => {
                    Some(Mimic { leader: self.joints[self.active[index]].name.clone(), multiplier, offset })
                }
                _ => None,
            };
            specs.push(JointSpec {
                name: joint.name.clone(),
                kind: joint.kind,
                parent: self.links[joint.parent].name.clone(),
                child: self.links[joint.child].name.clone(),
                origin: joint.origin,
                axis: joint.axis.into_inner(),
                limits: joint.limits,
                mimic,
            });
        }
        Model::new(format!("{}[{base_link}..{tip_link}]", self.name), links, specs)
    }
}

fn strip(link: &Link) -> Link {
    Link {
        name: link.name.clone(),
        inertial: link.inertial.clone(),
        collisions: link.collisions.clone(),
        visuals: link.visuals.clone(),
        contacts: link.contacts.clone(),
        parent_joint: None,
        child_joints: Vec::new(),
    }
}
