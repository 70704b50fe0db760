//! Criterion benchmarks of forward kinematics, a link Jacobian and the CoM (+ its Jacobian) on a
//! 7-DoF arm (Panda, `panda_link0..panda_link8`), a 32-DoF humanoid (Talos full) and the
//! built-in 23-DoF NAO.
//!
//! The URDFs come from `example-robot-data` (PyPI): set `EXAMPLE_ROBOT_DATA_ROBOTS` to its `robots`
//! folder, or have the Python that `python3` runs import it (`pip install example-robot-data`);
//! without it only the NAO is measured.

use criterion::{Criterion, criterion_group, criterion_main};
use mikp_core::math::Pose;
use mikp_core::{KinematicsData, Model, models};
use nalgebra::{Matrix3xX, Matrix6xX, Point3};
use std::hint::black_box;

mod common;
use common::robots_dir;

fn robots() -> Vec<(String, Model, &'static str)> {
    let mut list = vec![("nao-23dof".to_string(), models::nao(), "r_gripper")];
    match robots_dir() {
        Some(dir) => {
            let panda = Model::from_urdf_file(dir.join("panda_description/urdf/panda.urdf")).unwrap();
            list.push(("panda-7dof".into(), panda.chain("panda_link0", "panda_link8").unwrap(), "panda_link8"));
            let talos = Model::from_urdf_file(dir.join("talos_data/robots/talos_full_v2.urdf")).unwrap();
            list.push((format!("talos-{}dof", talos.dof()), talos, "gripper_left_base_link"));
        }
        None => eprintln!("example-robot-data not found (set EXAMPLE_ROBOT_DATA_ROBOTS): benchmarking the NAO only"),
    }
    list
}

fn kinematics(c: &mut Criterion) {
    for (name, model, tip) in robots() {
        let tip = model.link_id(tip).unwrap();
        let q: Vec<f64> =
            model.lower().iter().zip(model.upper()).map(|(l, u)| 0.3 * l.max(-1.0) + 0.7 * u.min(1.0)).collect();
        let base = Pose::identity();
        let mut data = KinematicsData::new(&model);
        let mut jac = Matrix6xX::zeros(model.dof());
        let mut jcom = Matrix3xX::zeros(model.dof());
        let mut group = c.benchmark_group(name);
        group.bench_function("fk", |b| b.iter(|| data.update(&model, black_box(&q), &base).unwrap()));
        group.bench_function("fk+jacobian", |b| {
            b.iter(|| {
                data.update(&model, black_box(&q), &base).unwrap();
                data.jacobian_into(&model, tip, &Point3::origin(), &mut jac);
            })
        });
        group.bench_function("fk+com", |b| {
            b.iter(|| {
                data.update(&model, black_box(&q), &base).unwrap();
                black_box(data.com(&model));
            })
        });
        group.bench_function("fk+jacobian+com+com_jacobian", |b| {
            b.iter(|| {
                data.update(&model, black_box(&q), &base).unwrap();
                data.jacobian_into(&model, tip, &Point3::origin(), &mut jac);
                black_box(data.com(&model));
                data.com_jacobian_into(&model, &mut jcom);
            })
        });
        group.finish();
    }
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
