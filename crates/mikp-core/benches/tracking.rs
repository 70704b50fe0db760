//! Tracker latency per frame on the Unitree G1 (both feet, stability 1 cm, both hands on the
//! trajectory of `bench/tracker_vs_pink.py`): median, p99 and max over `TRACK_FRAMES` frames
//! (default 100,000), each frame timed alone (criterion reports means; a control loop needs
//! the tail). Needs example-robot-data (see `benches/common`); without it, prints a note.

use mikp_core::math::Pose;
use mikp_core::problem::{ConstraintSpec, Spec, Stability, Support, Target};
use mikp_core::tracking::{Tracker, frame_options};
use mikp_core::{KinematicsData, Model};
use nalgebra::Vector3;
use std::sync::Arc;
use std::time::Instant;

mod common;

const DT: f64 = 0.01;

/// Frame `k` of the hand trajectory: a 4 cm circle at 0.5 Hz, a 1.2 m reach every 1000 frames.
fn goal(start: Vector3<f64>, side: f64, k: usize) -> Vector3<f64> {
    let (t, j) = (k as f64 * DT, (k % 1000) as f64);
    let circle =
        0.04 * Vector3::new(0.0, side * (std::f64::consts::PI * t).sin(), (std::f64::consts::PI * t).cos() - 1.0);
    let ramp = ((j - 150.0) / 50.0).clamp(0.0, 1.0) - ((j - 300.0) / 50.0).clamp(0.0, 1.0);
    start + circle + Vector3::new(1.2 * ramp, 0.0, 0.0)
}

fn main() {
    let Some(dir) = common::robots_dir() else {
        println!("tracking bench: example-robot-data not found, skipped");
        return;
    };
    let frames: usize = std::env::var("TRACK_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let g1 = Arc::new(Model::from_urdf_file(dir.join("g1_description/urdf/g1_29dof_rev_1_0.urdf")).unwrap());
    let spec = Spec::default()
        .options(frame_options())
        .supports(vec![Support::new("left_ankle_roll_link"), Support::new("right_ankle_roll_link")])
        .constraint(ConstraintSpec::Stability(Stability::new(0.01)));
    let mut tracker = Tracker::new(g1.clone(), &spec, DT).unwrap();
    let mut data = KinematicsData::new(&g1);
    data.update(&g1, &g1.neutral(), &Pose::identity()).unwrap();
    let hands = ["left_rubber_hand", "right_rubber_hand"];
    let starts: Vec<Vector3<f64>> =
        hands.iter().map(|h| data.link_poses[g1.link_id(h).unwrap()].translation.vector).collect();
    // Per frame: the time [us] and whether it reached its targets.
    let mut frames_us: Vec<(f64, bool)> = Vec::with_capacity(frames);
    for k in 0..frames {
        let targets: Vec<Target> = hands
            .iter()
            .zip(&starts)
            .zip([1.0, -1.0])
            .map(|((h, s), side)| Target::position(*h, goal(*s, side, k)))
            .collect();
        let t0 = Instant::now();
        let sol = tracker.update(&targets).unwrap();
        frames_us.push((t0.elapsed().as_nanos() as f64 / 1e3, sol.success));
    }
    let stats = |pick: &dyn Fn(bool) -> bool| {
        let mut us: Vec<f64> = frames_us.iter().filter(|f| pick(f.1)).map(|f| f.0).collect();
        us.sort_by(f64::total_cmp);
        let at = |p: f64| us.get(((us.len().max(1) - 1) as f64 * p).round() as usize).copied().unwrap_or(f64::NAN);
        format!("{} frames, median {:.1} us, p99 {:.1} us, max {:.1} us", us.len(), at(0.5), at(0.99), at(1.0))
    };
    println!("tracking/g1-feet-stability-two-hands: all {}", stats(&|_| true));
    println!("  reached: {}", stats(&|ok| ok));
    println!("  out of reach: {}", stats(&|ok| !ok));
}
