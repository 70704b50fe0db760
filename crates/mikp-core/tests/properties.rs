//! Properties over random models, configurations and targets (proptest), each checked
//! independently of the solver: a successful solve is sound by fresh forward kinematics (targets,
//! supports, joint limits, stability margin by a hull computed here), every answer is within the
//! limits, a seed gives bit-identical answers on any thread count, Jacobians match finite
//! differences, and the support polygon's margin agrees with a point-in-polygon test written here.
//!
//! The case counts are modest so the file runs in seconds; `PROPTEST_CASES=N` runs N cases of
//! every property instead.

mod common;

use common::{assert_com_jacobian_matches_fd, assert_link_jacobians_match_fd, fk};
use mikp_core::math::Pose;
use mikp_core::model::{Inertial, JointKind, JointSpec, Limits, Link, Mimic};
use mikp_core::problem::{Mask, Select, SolveOptions, Spec, Support, Target};
use mikp_core::solve::{Method, Solution, solve};
use mikp_core::stability::{PolygonShape, SupportPolygon};
use mikp_core::{Model, models};
use nalgebra::{Point3, Vector2, Vector3};
use proptest::prelude::*;
use proptest::sample::Index;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// At most this many joints in a random model.
const MAX_JOINTS: usize = 7;
/// Entries of a drawn configuration: enough for the NAO.
const MAX_DOF: usize = 24;

/// `cases` cases, or `PROPTEST_CASES` when set.
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases);
    // A failure found is kept as a named regression test beside the code it concerns, not in a
    // side file.
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

fn vec3(r: f64) -> impl Strategy<Value = Vector3<f64>> {
    [-r..r, -r..r, -r..r].prop_map(Vector3::from)
}

/// A rigid transform within `r` [m] of the origin.
fn pose(r: f64) -> impl Strategy<Value = Pose> {
    (vec3(r), vec3(PI)).prop_map(|(t, w)| Pose::new(t, w))
}

/// One random joint: kind, frame in the parent link, axis, range, whether it mimics an earlier
/// joint, and its child link's point mass.
#[derive(Debug, Clone)]
struct JointDraw {
    /// Which earlier link is the parent (in a tree).
    parent: Index,
    kind: JointKind,
    origin: Pose,
    axis: Vector3<f64>,
    /// The range below and above 0 (scaled by 0.1 for prismatic joints).
    range: (f64, f64),
    /// Leader choice among the earlier independent joints, multiplier, offset.
    mimic: Option<(Index, f64, f64)>,
    mass: f64,
    com: Vector3<f64>,
}

fn joint() -> impl Strategy<Value = JointDraw> {
    let kind = prop_oneof![
        4 => Just(JointKind::Revolute),
        2 => Just(JointKind::Prismatic),
        1 => Just(JointKind::Continuous),
        1 => Just(JointKind::Fixed),
    ];
    (
        any::<Index>(),
        kind,
        pose(0.3),
        vec3(1.0).prop_filter("a non-zero axis", |a| a.norm() > 0.1),
        (0.05f64..3.0, 0.05f64..3.0),
        prop::option::weighted(0.2, (any::<Index>(), -2.0f64..2.0, -0.2f64..0.2)),
        0.0f64..2.0,
        vec3(0.1),
    )
        .prop_map(|(parent, kind, origin, axis, range, mimic, mass, com)| JointDraw {
            parent,
            kind,
            origin,
            axis,
            range,
            mimic,
            mass,
            com,
        })
}

/// A model of the drawn joints below a 1 kg root `l0`: joint `j{i}` carries link `l{i}`, whose
/// parent is `l{i-1}` (`serial`) or a random earlier link (a tree).
fn build(draws: &[JointDraw], serial: bool) -> Model {
    let mut links = vec![Link::new("l0", Inertial::point(1.0, Vector3::zeros()))];
    let mut specs: Vec<JointSpec> = Vec::new();
    for (i, d) in draws.iter().enumerate() {
        let parent = if serial { i } else { d.parent.index(i + 1) };
        let scale = if d.kind == JointKind::Prismatic { 0.1 } else { 1.0 };
        let leaders: Vec<&str> =
            specs.iter().filter(|s| s.kind.is_movable() && s.mimic.is_none()).map(|s| s.name.as_str()).collect();
        let mimic = d.mimic.filter(|_| d.kind.is_movable() && !leaders.is_empty()).map(|(k, multiplier, offset)| {
            Mimic { leader: leaders[k.index(leaders.len())].to_string(), multiplier, offset }
        });
        // A follower's own limits would narrow its leader's (or leave it no value); unbounded
        // ones keep the drawn ranges of the independent joints.
        let limits =
            if mimic.is_some() { Limits::default() } else { Limits::position(-d.range.0 * scale, d.range.1 * scale) };
        links.push(Link::new(format!("l{}", i + 1), Inertial::point(d.mass, d.com)));
        specs.push(JointSpec {
            name: format!("j{}", i + 1),
            kind: d.kind,
            parent: format!("l{parent}"),
            child: format!("l{}", i + 1),
            origin: d.origin,
            axis: d.axis,
            limits,
            mimic,
        });
    }
    Model::new("random", links, specs).expect("the drawn joints form a valid tree")
}

/// The configuration at `fractions` of each joint's range ([-pi, pi] where a limit is
/// infinite); fractions outside [0, 1] give values outside the limits.
fn configuration(model: &Model, fractions: &[f64]) -> Vec<f64> {
    let bound = |v: f64, fallback: f64| if v.is_finite() { v } else { fallback };
    model
        .lower()
        .iter()
        .zip(model.upper())
        .zip(fractions)
        .map(|((&lo, &hi), f)| {
            let (lo, hi) = (bound(lo, -PI), bound(hi, PI));
            lo + f * (hi - lo)
        })
        .collect()
}

fn fractions(lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(lo..hi, MAX_DOF)
}

fn method() -> impl Strategy<Value = Method> {
    prop::sample::select(Method::all().collect::<Vec<_>>())
}

fn select() -> impl Strategy<Value = Select> {
    prop::sample::select(vec![Select::First, Select::MinChange, Select::MinResidual])
}

/// A target on a link, to be placed: the point on the link, its mask, weight and priority.
#[derive(Debug, Clone)]
struct TargetDraw {
    link: Index,
    offset: Pose,
    mask: Mask,
    weight: f64,
    priority: u32,
}

fn target() -> impl Strategy<Value = TargetDraw> {
    let mask = prop_oneof![
        Just(Mask::POSITION),
        Just(Mask::FULL),
        prop::array::uniform6(any::<bool>()).prop_filter("constrains something", |m| m.contains(&true)).prop_map(Mask),
    ];
    (any::<Index>(), pose(0.1), mask, 0.5f64..2.0, 0u32..3)
        .prop_map(|(link, offset, mask, weight, priority)| TargetDraw { link, offset, mask, weight, priority })
}

/// The world pose `offset` on `link` has in `data`.
fn point_pose(model: &Model, data: &mikp_core::KinematicsData, link: &str, offset: &Pose) -> Pose {
    data.link_poses[model.link_id(link).unwrap()] * offset
}

/// Position [m] and rotation [rad] error norms of `target` at `data`, over its constrained
/// world-axis components.
fn target_error(model: &Model, data: &mikp_core::KinematicsData, target: &Target) -> (f64, f64) {
    let pose = point_pose(model, data, &target.link, &target.offset);
    let dp = target.pose.translation.vector - pose.translation.vector;
    let dr = (target.pose.rotation * pose.rotation.inverse()).scaled_axis();
    let m = target.mask.0;
    let norm =
        |v: Vector3<f64>, first: usize| (0..3).filter(|&i| m[first + i]).map(|i| v[i] * v[i]).sum::<f64>().sqrt();
    (norm(dp, 0), norm(dr, 3))
}

/// Position [m] and rotation [rad] distance between two poses.
fn pose_gap(a: &Pose, b: &Pose) -> (f64, f64) {
    ((a.translation.vector - b.translation.vector).norm(), (a.rotation * b.rotation.inverse()).angle())
}

/// What an answer must satisfy, checked with fresh forward kinematics.
struct Expectation<'a> {
    model: &'a Model,
    targets: &'a [Target],
    /// Supports with their world poses at `q0`; the first one anchors the base.
    supports: &'a [(usize, Pose)],
    /// Without supports: the fixed base pose.
    base: Pose,
    tol: f64,
}

impl Expectation<'_> {
    /// Checks `sol`: within the limits always; the anchor support where it was at `q0` (it fixes
    /// the base), the fixed base unmoved; reported residual = the recomputed one; `success`
    /// exactly when every target and further support is within `tol` by fresh FK and
    /// `extra_violation` (how far a constraint checked by the caller is from holding) is 0.
    fn check(&self, sol: &Solution, extra_violation: f64) -> Result<(), TestCaseError> {
        let model = self.model;
        prop_assert_eq!(sol.q.len(), model.dof());
        for (i, ((&v, &lo), &hi)) in sol.q.iter().zip(model.lower()).zip(model.upper()).enumerate() {
            prop_assert!(v >= lo && v <= hi, "joint {} = {} outside [{}, {}]", i, v, lo, hi);
        }
        let data = fk(model, &sol.q, &sol.base_pose);
        let mut errors: Vec<(f64, f64)> = Vec::new();
        match self.supports.split_first() {
            Some(((anchor, world), others)) => {
                let (dp, dr) = pose_gap(&data.link_poses[*anchor], world);
                prop_assert!(dp < 1e-9 && dr < 1e-9, "the anchor moved by {} m, {} rad", dp, dr);
                errors.extend(others.iter().map(|(link, world)| pose_gap(&data.link_poses[*link], world)));
            }
            None => prop_assert_eq!(sol.base_pose, self.base),
        }
        errors.extend(self.targets.iter().map(|t| target_error(model, &data, t)));
        let residual = errors.iter().map(|(p, r)| p * p + r * r).sum::<f64>().sqrt();
        prop_assert!(
            (sol.residual - residual).abs() <= 1e-9 * (1.0 + residual),
            "reported residual {} vs recomputed {}",
            sol.residual,
            residual
        );
        let worst = errors.iter().map(|&(p, r)| p.max(r)).fold(extra_violation.max(0.0), f64::max);
        // Rounding slack between the solver's check and this one, far below any real error.
        let slack = 1e-9 * self.tol + 1e-12;
        if sol.success {
            prop_assert!(worst <= self.tol + slack, "success, but an equation is off by {} > {}", worst, self.tol);
        } else {
            prop_assert!(worst > self.tol - slack, "failure, but every equation holds ({} <= {})", worst, self.tol);
        }
        prop_assert_eq!(sol.success, sol.status == mikp_core::solve::Status::Converged);
        Ok(())
    }
}

/// Targets placed from the draws at the configuration `q_goal` (reachable), or at random poses.
/// With an anchoring support `(link, world)`, the goal configuration's base is the one that
/// keeps the support at `world`.
fn place_targets(
    model: &Model,
    draws: &[TargetDraw],
    q_goal: &[f64],
    base: &Pose,
    anchor: Option<(usize, &Pose)>,
    random_goals: Option<&[Pose]>,
) -> Vec<Target> {
    let at_origin = fk(model, q_goal, &Pose::identity());
    let base = match anchor {
        Some((link, world)) => world * at_origin.link_poses[link].inverse(),
        None => *base,
    };
    let data = fk(model, q_goal, &base);
    draws
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let link = model.links()[d.link.index(model.links().len())].name.clone();
            let pose = match random_goals {
                Some(goals) => goals[k % goals.len()],
                None => point_pose(model, &data, &link, &d.offset),
            };
            Target {
                link,
                offset: d.offset,
                pose,
                mask: d.mask,
                weight: d.weight,
                priority: d.priority,
                contact: false,
                contacts: None,
            }
        })
        .collect()
}

/// Andrew's monotone chain: the strictly convex hull of `points`, counter-clockwise (one point
/// for coincident points, two for collinear ones).
fn monotone_chain(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let turn = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::new();
    for pass in [pts.clone(), pts.iter().rev().copied().collect()] {
        let start = hull.len();
        for p in pass {
            while hull.len() >= start + 2 && turn(&hull[hull.len() - 2], &hull[hull.len() - 1], &p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop(); // each half ends where the other begins
    }
    hull
}

/// Signed distance of `p` to the boundary of the counter-clockwise convex `hull`: inside (every
/// edge turns left towards `p`) the distance to the nearest edge line, outside minus the
/// distance to the nearest edge; a point or segment hull has no inside.
fn hull_signed_distance(hull: &[Vector2<f64>], p: &Vector2<f64>) -> f64 {
    let segment = |a: &Vector2<f64>, b: &Vector2<f64>| {
        let ab = b - a;
        let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (p - (a + ab * t)).norm()
    };
    let n = hull.len();
    let edges = || (0..n).map(|i| (&hull[i], &hull[(i + 1) % n]));
    let outside = edges().map(|(a, b)| segment(a, b)).fold(f64::INFINITY, f64::min);
    if n < 3 || edges().any(|(a, b)| (b - a).perp(&(p - a)) < 0.0) {
        return -outside;
    }
    edges().map(|(a, b)| (b - a).perp(&(p - a)) / (b - a).norm()).fold(f64::INFINITY, f64::min)
}

/// The margin of `sol` recomputed here: the signed distance of a fresh CoM (projected along
/// -z) to the [`monotone_chain`] hull of the world `contacts`; the reported margin and verdict
/// must agree with it.
fn independent_margin(model: &Model, contacts: &[Point3<f64>], sol: &Solution) -> Result<f64, TestCaseError> {
    let hull = monotone_chain(&contacts.iter().map(|p| p.xy().coords).collect::<Vec<_>>());
    let com = fk(model, &sol.q, &sol.base_pose).com(model).expect("the models have mass");
    let independent = hull_signed_distance(&hull, &com.xy().coords);
    let reported = sol.margin.expect("a stability solve reports its margin");
    prop_assert!((reported - independent).abs() < 1e-9, "reported margin {} vs independent {}", reported, independent);
    if independent.abs() > 1e-9 {
        prop_assert_eq!(sol.stable, Some(independent > 0.0));
    }
    Ok(independent)
}

proptest! {
    #![proptest_config(config(96))]

    /// On random trees, with or without an anchoring support (and then perhaps a stability margin
    /// over random contact points), every method: success means every target holds by fresh FK,
    /// the support stayed and the margin recomputed here holds; failure means one of them does
    /// not; the answer is always within the limits (even from a start outside them).
    #[test]
    fn solves_on_random_trees_are_sound_and_within_limits(
        draws in prop::collection::vec(joint(), 1..=MAX_JOINTS),
        target_draws in prop::collection::vec(target(), 1..=3),
        goal_fractions in fractions(0.0, 1.0),
        start_fractions in fractions(-0.2, 1.2),
        base in pose(1.0),
        support in prop::option::of(any::<Index>()),
        stability in prop::option::of((prop::collection::vec(vec3(0.3), 1..6), -0.1f64..0.1)),
        random_goals in prop::option::weighted(0.25, prop::collection::vec(pose(1.0), 1..=3)),
        method in method(),
        select in select(),
        restarts in 0usize..3,
        seed in any::<u64>(),
        log_tol in -8.0f64..-3.0,
    ) {
        let model = build(&draws, false);
        let q0 = configuration(&model, &start_fractions);
        let support = support.map(|i| model.links()[i.index(model.links().len())].name.clone());
        let contacts = stability.as_ref().map(|(points, _)| points.iter().map(|p| Point3::from(*p)).collect());
        let supports: Vec<Support> =
            support.iter().map(|link| Support { contacts: contacts.clone(), ..Support::new(link) }).collect();
        let start = fk(&model, &q0, &base);
        let worlds: Vec<(usize, Pose)> =
            supports.iter().map(|s| model.link_id(&s.link).unwrap()).map(|l| (l, start.link_poses[l])).collect();
        let anchor = worlds.first().map(|(l, w)| (*l, w));
        let q_goal = configuration(&model, &goal_fractions);
        let targets = place_targets(&model, &target_draws, &q_goal, &base, anchor, random_goals.as_deref());
        let mut spec = Spec::from_parts(&targets, &supports, &q0, &base);
        let margin = stability.as_ref().filter(|_| support.is_some()).map(|(_, m)| *m);
        if let Some(m) = margin {
            spec = spec.stability(m, -Vector3::z());
        }
        let problem = spec.build(&model).unwrap();
        let tol = 10f64.powf(log_tol);
        let opts = SolveOptions { method, select, restarts, seed, tolerance: tol, ..SolveOptions::default() };
        let sol = solve(&problem, &opts).unwrap();
        let violation = match (margin, &supports[..]) {
            (Some(m), [s]) => {
                let world = &start.link_poses[model.link_id(&s.link).unwrap()];
                let contacts: Vec<Point3<f64>> = s.contacts.iter().flatten().map(|c| world * c).collect();
                m - independent_margin(&model, &contacts, &sol)?
            }
            _ => 0.0,
        };
        Expectation { model: &model, targets: &targets, supports: &worlds, base, tol }.check(&sol, violation)?;
    }
}

/// A 2-D point: continuous in [-1, 1]^2, or on a coarse grid (so that duplicates and collinear
/// triples occur).
fn plane_point() -> impl Strategy<Value = Vector2<f64>> {
    prop_oneof![
        [-1.0f64..1.0, -1.0f64..1.0].prop_map(Vector2::from),
        [-4i32..=4, -4i32..=4].prop_map(|[x, y]| Vector2::new(f64::from(x), f64::from(y)) / 4.0),
    ]
}

proptest! {
    #![proptest_config(config(512))]

    /// For random contact points (any height, any gravity direction), the polygon's vertices are
    /// the strictly convex counter-clockwise hull computed here, and the margin of a random
    /// point has the sign and size of the distance computed here; the seed's verdict agrees.
    #[test]
    fn polygon_margin_agrees_with_an_independent_hull(
        points in prop::collection::vec((plane_point(), -1.0f64..1.0), 1..12),
        query in plane_point(),
        gravity in vec3(1.0).prop_filter("a gravity direction", |g| g.norm() > 0.1),
        scale in 0.1f64..10.0,
    ) {
        // Plane axes of our own: e1, e2 with e1 x e2 = up.
        let up = -gravity.normalize();
        let e1 = up.cross(&if up.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() }).normalize();
        let e2 = up.cross(&e1);
        let world = |p: &Vector2<f64>, h: f64| Point3::from((e1 * p.x + e2 * p.y) * scale + up * h);
        let mine = |w: &Vector3<f64>| Vector2::new(w.dot(&e1), w.dot(&e2)) / scale;
        let flat: Vec<Vector2<f64>> = points.iter().map(|(p, _)| *p).collect();
        let poly = SupportPolygon::new(&points.iter().map(|(p, h)| world(p, *h)).collect::<Vec<_>>(), gravity).unwrap();
        prop_assert!((poly.u.cross(&poly.v) - up).norm() < 1e-12, "u x v is up");
        let hull = monotone_chain(&flat);
        let expected_shape = match hull.len() {
            1 => PolygonShape::Point,
            2 => PolygonShape::Segment,
            _ => PolygonShape::Polygon,
        };
        prop_assert_eq!(poly.shape, expected_shape);
        // The vertices in our coordinates: the same set as our hull, counter-clockwise.
        let vertices: Vec<Vector2<f64>> = poly.vertices.iter().map(|v| mine(&(poly.u * v.x + poly.v * v.y))).collect();
        prop_assert_eq!(vertices.len(), hull.len(), "vertices {:?}, hull {:?}", vertices, hull);
        for v in &vertices {
            prop_assert!(hull.iter().any(|h| (h - v).norm() < 1e-9), "vertex {:?} is not on the hull {:?}", v, hull);
        }
        if poly.shape == PolygonShape::Polygon {
            let n = vertices.len();
            for i in 0..n {
                let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
                prop_assert!((b - a).perp(&(c - b)) > 0.0, "vertices {:?} do not turn left at {}", vertices, i + 1);
            }
        }
        let p = poly.project(&world(&query, 0.3));
        let margin = poly.signed_distance(&p);
        let independent = hull_signed_distance(&hull, &query) * scale;
        prop_assert!((margin - independent).abs() <= 1e-9 * scale, "margin {} vs independent {}", margin, independent);
        if independent.abs() > 1e-9 * scale {
            prop_assert_eq!(margin > 0.0, independent > 0.0);
            prop_assert_eq!(poly.contains_seed(&p), independent > 0.0);
        }
    }
}

/// The NAO's sole contact points (link frame) placed at `q` in the world, with the root at `base`.
fn sole_contacts(nao: &Model, q: &[f64], base: &Pose) -> Vec<Point3<f64>> {
    let data = fk(nao, q, base);
    ["l_sole", "r_sole"]
        .iter()
        .map(|s| nao.link_id(s).unwrap())
        .flat_map(|l| nao.links()[l].contacts.iter().map(|c| data.link_poses[l] * c).collect::<Vec<_>>())
        .collect()
}

proptest! {
    #![proptest_config(config(24))]

    /// The NAO on both feet reaching with a hand under a stability margin (negative ones too):
    /// success means the hand is there, the feet did not move and the margin, recomputed from
    /// the soles' contacts with the hull here and a fresh CoM, is at least the one asked for.
    #[test]
    fn nao_stable_reaches_are_sound(
        hand in prop::sample::select(vec!["r_gripper", "l_gripper"]),
        reach in vec3(0.1),
        noise in prop::collection::vec(-0.1f64..0.1, MAX_DOF),
        margin in -0.02f64..0.03,
        method in method(),
        restarts in 0usize..2,
        seed in any::<u64>(),
    ) {
        let nao = models::nao();
        let stand = &nao.postures().iter().find(|(n, _)| n == "stand").unwrap().1;
        let q0: Vec<f64> = stand.iter().zip(&noise).zip(nao.lower().iter().zip(nao.upper()))
            .map(|((q, dq), (&lo, &hi))| (q + dq).clamp(lo, hi)).collect();
        let base = Pose::identity();
        let start = fk(&nao, &q0, &base);
        let goal = point_pose(&nao, &start, hand, &Pose::identity()).translation.vector + reach;
        let targets = [Target::position(hand, goal)];
        let supports = [Support::new("l_sole"), Support::new("r_sole")];
        let worlds: Vec<(usize, Pose)> =
            supports.iter().map(|s| nao.link_id(&s.link).unwrap()).map(|l| (l, start.link_poses[l])).collect();
        let problem = Spec::from_parts(&targets, &supports, &q0, &base).stability(margin, -Vector3::z()).build(&nao).unwrap();
        let opts = SolveOptions { method, restarts, seed, ..SolveOptions::default() };
        let sol = solve(&problem, &opts).unwrap();
        let independent = independent_margin(&nao, &sole_contacts(&nao, &q0, &base), &sol)?;
        let expectation = Expectation { model: &nao, targets: &targets, supports: &worlds, base, tol: opts.tolerance };
        expectation.check(&sol, margin - independent)?;
    }
}

/// Thread pools of 1, 2 and 3 threads.
fn pools() -> &'static [rayon::ThreadPool] {
    static POOLS: OnceLock<Vec<rayon::ThreadPool>> = OnceLock::new();
    POOLS.get_or_init(|| {
        (1..=3).map(|n| rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("a thread pool")).collect()
    })
}

/// The parts of a solution that must not depend on the run (not the timing nor how many starts
/// ran before the winner was known), bit for bit.
fn fingerprint(sol: &Solution) -> impl PartialEq + std::fmt::Debug + use<> {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let errors: Vec<f64> = sol.errors.iter().flat_map(|&(p, r)| [p, r]).collect();
    let history: Vec<f64> = sol.history.iter().flat_map(|h| [h.residual, h.step]).collect();
    (
        bits(&sol.q),
        bits(sol.base_pose.to_homogeneous().as_slice()),
        (sol.success, sol.status, sol.iterations, sol.start_index, sol.method),
        (sol.residual.to_bits(), bits(&errors), bits(&history), sol.margin.map(f64::to_bits)),
    )
}

proptest! {
    #![proptest_config(config(48))]

    /// The same problem, options and seed give the same answer, bit for bit, run after run and on
    /// pools of 1, 2 or 3 threads (many restarts with few iterations each, so that the answer
    /// often comes from a restart).
    #[test]
    fn a_seed_gives_the_same_answer_on_any_thread_count(
        draws in prop::collection::vec(joint(), 1..=MAX_JOINTS),
        target_draws in prop::collection::vec(target(), 1..=2),
        goal_fractions in fractions(0.0, 1.0),
        start_fractions in fractions(0.0, 1.0),
        method in method(),
        select in select(),
        restarts in 4usize..40,
        max_iterations in 2usize..30,
        seed in any::<u64>(),
    ) {
        let model = build(&draws, false);
        let q0 = configuration(&model, &start_fractions);
        let base = Pose::identity();
        let targets = place_targets(&model, &target_draws, &configuration(&model, &goal_fractions), &base, None, None);
        let problem = Spec::from_parts(&targets, &[], &q0, &base).build(&model).unwrap();
        let opts = SolveOptions { method, select, restarts, seed, max_iterations, ..SolveOptions::default() };
        let reference = fingerprint(&solve(&problem, &opts).unwrap());
        prop_assert_eq!(&fingerprint(&solve(&problem, &opts).unwrap()), &reference, "a second run differs");
        for pool in pools() {
            let sol = pool.install(|| solve(&problem, &opts)).unwrap();
            prop_assert_eq!(&fingerprint(&sol), &reference, "{} threads differ", pool.current_num_threads());
        }
    }
}

proptest! {
    #![proptest_config(config(48))]

    /// Every link's Jacobian (at a random point on it) and the CoM Jacobian match finite
    /// differences of forward kinematics on random serial chains (mimic joints included).
    #[test]
    fn chain_jacobians_match_finite_differences(
        draws in prop::collection::vec(joint(), 1..=MAX_JOINTS),
        at in fractions(0.0, 1.0),
        base in pose(1.0),
        point in vec3(0.2),
    ) {
        let model = build(&draws, true);
        let q = configuration(&model, &at);
        assert_link_jacobians_match_fd(&model, &q, &base, &Point3::from(point));
        assert_com_jacobian_matches_fd(&model, &q, &base);
    }

    /// The same on the built-in NAO at random configurations within its limits.
    #[test]
    fn nao_jacobians_match_finite_differences(at in fractions(0.0, 1.0), base in pose(1.0), point in vec3(0.1)) {
        let nao = models::nao();
        let q = configuration(&nao, &at);
        assert_link_jacobians_match_fd(&nao, &q, &base, &Point3::from(point));
        assert_com_jacobian_matches_fd(&nao, &q, &base);
    }
}
