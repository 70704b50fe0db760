//! Many configurations at once, in parallel (rayon), one [`KinematicsData`] per worker.

use super::KinematicsData;
use crate::error::Result;
use crate::math::Pose;
use crate::model::Model;
use nalgebra::{Matrix6xX, Point3};
use rayon::prelude::*;

/// Runs `f` on every configuration (rows of `qs`, `dof` values each), writing `width` values per
/// configuration into the returned vector.
fn for_each_configuration(
    model: &Model,
    qs: &[f64],
    base: &Pose,
    width: usize,
    f: impl Fn(&mut KinematicsData, &mut [f64]) + Sync,
) -> Result<Vec<f64>> {
    let dof = model.dof();
    if dof == 0 || qs.len() % dof != 0 {
        return Err(crate::Error::DimensionMismatch {
            what: "qs".into(),
            expected: format!("rows of {dof} values (dof)"),
            found: format!("{} values", qs.len()),
        });
    }
    qs.chunks(dof).try_for_each(|q| model.check_configuration(q))?;
    let rows = (qs.len() / dof) as u128;
    let mut out = crate::buffer::filled("qs (the batch's results)", rows * width as u128, 0.0)?;
    out.par_chunks_mut(width).zip(qs.par_chunks(dof)).for_each_init(
        || KinematicsData::new(model),
        |data, (dst, q)| {
            data.update_unchecked(model, q, base);
            f(data, dst);
        },
    );
    Ok(out)
}

/// World poses of the frame `offset` on `link` (in the link frame) for each configuration:
/// row-major 4x4 matrices, 16 values per configuration.
pub fn link_pose_batch(model: &Model, qs: &[f64], base: &Pose, link: usize, offset: &Pose) -> Result<Vec<f64>> {
    for_each_configuration(model, qs, base, 16, |data, dst| {
        dst.copy_from_slice(&crate::math::pose_to_row_major(&(data.link_poses[link] * offset)));
    })
}

/// Jacobians of `point` on `link` for each configuration: 6 x dof row-major, `6 dof` values per
/// configuration.
pub fn jacobian_batch(model: &Model, qs: &[f64], base: &Pose, link: usize, point: &Point3<f64>) -> Result<Vec<f64>> {
    let dof = model.dof();
    for_each_configuration(model, qs, base, 6 * dof, |data, dst| {
        let mut j = Matrix6xX::zeros(dof);
        data.jacobian_into(model, link, point, &mut j);
        for r in 0..6 {
            for c in 0..dof {
                dst[r * dof + c] = j[(r, c)];
            }
        }
    })
}

/// Whole-body centres of mass for each configuration, 3 values per configuration (NaN for a
/// massless robot).
pub fn com_batch(model: &Model, qs: &[f64], base: &Pose) -> Result<Vec<f64>> {
    for_each_configuration(model, qs, base, 3, |data, dst| {
        let c = data.com(model).map_or([f64::NAN; 3], |p| [p.x, p.y, p.z]);
        dst.copy_from_slice(&c);
    })
}
