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
//!
//! Some checked pairs are a tight fit by design: G1's hip pitch links turn inside its pelvis
//! cover, never more than 3.7 mm from it, and Talos's gripper fingers are never 3 mm apart.
//! No posture keeps such a pair 1 cm apart, so a self-collision margin of 1 cm would make
//! every problem infeasible. [`Model::pair_reach`] finds, over the same samples, how far
//! apart each pair can get; a self-collision constraint keeps the links of a pair that never
//! reaches its margin from touching (margin 0) instead
//! ([`crate::collision::CollisionConstraint::self_collision`]).

use super::CollisionModel;
use crate::kinematics::KinematicsData;
use crate::math::Pose;
use crate::model::{JointKind, Model};
use crate::solve::rng::Stream;

/// Random configurations sampled to find the pairs that never or always collide.
pub const SAMPLES: usize = 2000;
/// The seed of those samples.
pub const SEED: u64 = 0x5EED_C011;

/// How far apart [`Model::pair_reach`] looks for a pair to get \[m\]: a pair found this far apart
/// counts as reaching any margin.
pub const REACH_CAP: f64 = 0.1;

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

/// For every checked pair of `cm` (by index in [`CollisionModel::pairs`]), the largest signed
/// distance of its links over the neutral configuration and the [`SAMPLES`] configurations of
/// [`SEED`], capped at [`REACH_CAP`] \[m\] (a pair stops being measured once it gets that far
/// apart, so the cost is in the tight pairs). `model` is the model `cm` belongs to.
pub(crate) fn pair_reach(model: &Model, cm: &CollisionModel) -> Vec<f64> {
    let mut reach = vec![f64::NEG_INFINITY; cm.pairs().len()];
    let mut open: Vec<usize> = (0..reach.len()).collect();
    let mut data = KinematicsData::new(model);
    let samples = (0..SAMPLES).map(|s| Stream::new(SEED, s as u64).configuration(model.lower(), model.upper()));
    for q in std::iter::once(model.neutral()).chain(samples) {
        if open.is_empty() {
            break;
        }
        data.update_unchecked(model, &q, &Pose::identity());
        let mut near = cm.pair_distances(&data.link_poses, open.iter().copied(), REACH_CAP).into_iter().peekable();
        open.retain(|&k| {
            // Pairs left out of `near` are farther than the cap.
            let d = match near.peek() {
                Some(&(j, p)) if j == k => {
                    near.next();
                    p.distance
                }
                _ => REACH_CAP,
            };
            reach[k] = reach[k].max(d.min(REACH_CAP));
            reach[k] < REACH_CAP
        });
    }
    reach
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::CollisionConstraint;

    /// A 10 cm cube on the base, and a plate on a slider whose travel (-3 to 2 mm) leaves it
    /// between 2 mm inside the cube and 3 mm from it (1 mm at the neutral 0): a tight pair,
    /// never more than 3 mm apart.
    /// The slider's own shape, 1 m up, makes it the plate's nearest shaped ancestor: the plate is
    /// neither adjacent nor rigidly fixed to the base.
    const TIGHT: &str = r#"<robot name="tight">
      <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
      <link name="slider"><collision><origin xyz="0 0 1"/><geometry><sphere radius="0.01"/></geometry></collision></link>
      <link name="plate"><collision><origin xyz="0.056 0 0"/><geometry><box size="0.01 0.1 0.1"/></geometry></collision></link>
      <joint name="slide" type="prismatic"><parent link="base"/><child link="slider"/><axis xyz="1 0 0"/><limit lower="-0.003" upper="0.002" effort="1" velocity="1"/></joint>
      <joint name="fix" type="fixed"><parent link="slider"/><child link="plate"/></joint>
    </robot>"#;

    #[test]
    fn a_pair_never_a_margin_apart_keeps_its_links_from_touching_instead() {
        let model = Model::from_urdf_str(TIGHT).unwrap();
        let (base, plate) = (0, 2);
        // The plate's near face is at x = slide + 0.051, the cube's at 0.05: the gap is slide + 1 mm.
        assert!(model.collision().pairs().contains(&(base, plate)), "{:?}", model.collision().pairs());
        let k = model.collision().pairs().iter().position(|&p| p == (base, plate)).unwrap();
        let reach = model.pair_reach()[k];
        // The largest gap over 2001 configurations of a uniform 5 mm travel: within 0.01 mm of 3 mm.
        assert!((reach - 0.003).abs() < 1e-5, "reach {reach}");
        let row = |margin: f64| CollisionConstraint::self_collision(&model, margin, 0.05, -1, None).row_margin(k);
        assert_eq!(row(0.01), 0.0, "3 mm apart at most: 1 cm cannot be kept");
        assert_eq!(row(0.002), 0.002, "2 mm can be kept");
        assert_eq!(row(-0.001), -0.001, "a negative margin is kept as asked");
    }
}
