//! Criterion benchmarks of the static-equilibrium region with friction (issue 18): the scene of
//! `bench/equilibrium_vs_pypoman.py` (two 0.2 x 0.1 m soles of four contacts each, normal +z; a
//! hand on a wall at x = 0.6 m, normal -x; a hand on a 30-degree slope; mu = 0.7), its region
//! with 4- and 8-sided pyramids, and the membership test and margin of a CoM in that region.
//! The core alone, without the Python call that the script's numbers include.

use criterion::{Criterion, criterion_group, criterion_main};
use mikp_core::stability::{FrictionContact, equilibrium_region};
use nalgebra::{Point3, Vector2, Vector3};
use std::hint::black_box;

fn scene() -> Vec<FrictionContact> {
    let mut contacts = Vec::new();
    for y in [-0.1, 0.1] {
        for (dx, dy) in [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)] {
            contacts.push(FrictionContact { point: Point3::new(dx, y + dy, 0.0), normal: Vector3::z(), mu: 0.7 });
        }
    }
    contacts.push(FrictionContact { point: Point3::new(0.6, 0.2, 1.0), normal: -Vector3::x(), mu: 0.7 });
    let slope = 30f64.to_radians();
    contacts.push(FrictionContact {
        point: Point3::new(0.4, -0.3, 0.7),
        normal: Vector3::new(-slope.sin(), 0.0, slope.cos()),
        mu: 0.7,
    });
    contacts
}

fn equilibrium(c: &mut Criterion) {
    let contacts = scene();
    let gravity = -Vector3::z();
    let mut group = c.benchmark_group("equilibrium");
    for sides in [4, 8] {
        group.bench_function(format!("region, {sides}-sided pyramids"), |b| {
            b.iter(|| equilibrium_region(black_box(&contacts), gravity, sides).unwrap())
        });
    }
    let region = equilibrium_region(&contacts, gravity, 8).unwrap();
    let com = Vector2::new(0.15, 0.0);
    assert!(region.contains_seed(&com), "the bench's CoM is inside the region");
    group.bench_function("membership (seed's inside test)", |b| b.iter(|| region.contains_seed(black_box(&com))));
    group.bench_function("margin (signed distance)", |b| b.iter(|| region.signed_distance(black_box(&com))));
    group.finish();
}

criterion_group!(benches, equilibrium);
criterion_main!(benches);
