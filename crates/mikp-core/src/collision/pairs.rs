//! Which link pairs the self-collision checks look at.
//!
//! Never checked: a link without collision shape, adjacent links (a link and the nearest
//! ancestor that has a shape: links without shape in between, such as frames on fixed
//! joints, do not separate them), and links rigidly attached to each other (only fixed joints
//! between them: their distance never changes, as for Talos's fixed gripper fingers). With an SRDF ([`Model::disabled_collisions`] not empty),
//! its `<disable_collisions>` pairs are skipped and every other pair is checked. Without one,
//! the pairs are sampled as the MoveIt setup assistant does: a pair in collision at the
//! neutral configuration ("default"), in collision at every one of [`SAMPLES`] random
//! configurations ("always") or at none of them ("never") is skipped. The samples come from a
//! fixed seed ([`SEED`]), so the set is the same on every run; the model keeps it
//! ([`Model::collision`]).

use super::CollisionModel;
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::{JointKind, Model};
use crate::solve::rng::Stream;

/// Random configurations sampled to find the pairs that never or always collide.
pub const SAMPLES: usize = 2000;
/// The seed of those samples.
pub const SEED: u64 = 0x5EED_C011;

/// The nearest ancestor of `link` with a collision shape.
fn shaped_parent(model: &Model, cm: &CollisionModel, link: usize) -> Option<usize> {
    let mut l = model.parent_link(link)?;
    while !cm.has_geometry(l) {
        l = model.parent_link(l)?;
    }
    Some(l)
}

/// Whether `a` and `b` are adjacent: one is the other's nearest ancestor with a shape.
pub fn adjacent(model: &Model, cm: &CollisionModel, a: usize, b: usize) -> bool {
    shaped_parent(model, cm, a) == Some(b) || shaped_parent(model, cm, b) == Some(a)
}

/// Whether only fixed joints lie on the tree path between `a` and `b`.
pub fn rigid(model: &Model, a: usize, b: usize) -> bool {
    let common = model.common_ancestor(a, b);
    [a, b].into_iter().all(|mut l| {
        while l != common {
            let Some(j) = model.links()[l].parent_joint else { return true };
            if model.joints()[j].kind != JointKind::Fixed {
                return false;
            }
            l = model.joints()[j].parent;
        }
        true
    })
}

/// The link pairs to check (see the module docs), `(a, b)` with `a < b`, sorted.
pub(crate) fn checked_pairs(model: &Model, cm: &CollisionModel) -> Vec<(usize, usize)> {
    let links = cm.links_with_geometry();
    let mut candidates = Vec::new();
    for (i, &a) in links.iter().enumerate() {
        for &b in &links[i + 1..] {
            if !adjacent(model, cm, a, b) && !rigid(model, a, b) {
                candidates.push((a, b));
            }
        }
    }
    if !model.disabled_collisions().is_empty() {
        candidates.retain(|p| model.disabled_collisions().binary_search(p).is_err());
        return candidates;
    }
    let mut data = KinematicsData::new(model);
    let mut colliding_at = |q: &[f64]| -> Vec<bool> {
        data.update_unchecked(model, q, &Pose::identity());
        let placed = cm.placed_bodies(&data.link_poses);
        candidates.iter().map(|&(a, b)| cm.intersecting(&placed, a, b)).collect()
    };
    let default = colliding_at(&model.neutral());
    let mut hits = vec![0usize; candidates.len()];
    for s in 0..SAMPLES {
        let q = Stream::new(SEED, s as u64).configuration(model.lower(), model.upper());
        for (h, hit) in hits.iter_mut().zip(colliding_at(&q)) {
            *h += usize::from(hit);
        }
    }
    candidates
        .iter()
        .zip(default.iter().zip(&hits))
        .filter(|(_, (d, h))| !**d && **h > 0 && **h < SAMPLES)
        .map(|(&p, _)| p)
        .collect()
}
