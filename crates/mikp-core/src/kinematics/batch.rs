//! Many configurations at once, in parallel (rayon), one [`KinematicsData`] per worker.
//!
//! Each call has two forms: `*_batch` returns a new vector, `*_batch_into` writes into the
//! caller's buffer (a numpy `out=` array), so a batch need not allocate its results at all.
//! Workers write straight into their rows of the output: nothing is allocated or shared on
//! the per-configuration path beyond each worker's own [`KinematicsData`].

use super::{KinematicsData, row_major_mut};
use crate::error::{Error, Result};
use crate::math::Pose;
use crate::model::Model;
use nalgebra::{Point3, U6};
use rayon::prelude::*;

/// Configurations per rayon task at the least: one configuration costs 1-10 µs, so smaller
/// tasks would spend more on scheduling than on kinematics.
const MIN_ROWS_PER_TASK: usize = 8;

/// The number of configurations in `qs` (rows of `dof` values), after checking each.
fn rows_of(model: &Model, qs: &[f64]) -> Result<usize> {
    let dof = model.dof();
    if dof == 0 || qs.len() % dof != 0 {
        return Err(Error::DimensionMismatch {
            what: "qs".into(),
            expected: format!("rows of {dof} values (dof)"),
            found: format!("{} values", qs.len()),
        });
    }
    qs.chunks(dof).try_for_each(|q| model.check_configuration(q))?;
    Ok(qs.len() / dof)
}

/// Runs `f` on every configuration (rows of `qs`), writing `width` values per configuration
/// into its row of `out` (which must hold `rows * width` values).
fn for_each_configuration_into(
    model: &Model,
    qs: &[f64],
    base: &Pose,
    width: usize,
    out: &mut [f64],
    f: impl Fn(&mut KinematicsData, &mut [f64]) + Sync,
) -> Result<()> {
    let rows = rows_of(model, qs)?;
    if out.len() != rows * width {
        return Err(Error::DimensionMismatch {
            what: "out".into(),
            expected: format!("{} values ({rows} rows of {width})", rows * width),
            found: format!("{} values", out.len()),
        });
    }
    out.par_chunks_mut(width).zip(qs.par_chunks(model.dof())).with_min_len(MIN_ROWS_PER_TASK).for_each_init(
        || KinematicsData::new(model),
        |data, (dst, q)| {
            data.update_unchecked(model, q, base);
            f(data, dst);
        },
    );
    Ok(())
}

/// [`for_each_configuration_into`] into a new vector (allocated fallibly, as a batch's size
/// comes from the caller).
fn for_each_configuration(
    model: &Model,
    qs: &[f64],
    base: &Pose,
    width: usize,
    f: impl Fn(&mut KinematicsData, &mut [f64]) + Sync,
) -> Result<Vec<f64>> {
    let rows = rows_of(model, qs)? as u128;
    let mut out = crate::buffer::filled("qs (the batch's results)", rows * width as u128, 0.0)?;
    for_each_configuration_into(model, qs, base, width, &mut out, f)?;
    Ok(out)
}

/// World poses of the frame `offset` on `link` (in the link frame) for each configuration:
/// row-major 4x4 matrices, 16 values per configuration.
pub fn link_pose_batch(model: &Model, qs: &[f64], base: &Pose, link: usize, offset: &Pose) -> Result<Vec<f64>> {
    for_each_configuration(model, qs, base, 16, pose_row(link, offset))
}

/// [`link_pose_batch`] into `out` (16 values per configuration).
pub fn link_pose_batch_into(
    model: &Model,
    qs: &[f64],
    base: &Pose,
    link: usize,
    offset: &Pose,
    out: &mut [f64],
) -> Result<()> {
    for_each_configuration_into(model, qs, base, 16, out, pose_row(link, offset))
}

fn pose_row(link: usize, offset: &Pose) -> impl Fn(&mut KinematicsData, &mut [f64]) + Sync + '_ {
    move |data, dst| dst.copy_from_slice(&crate::math::pose_to_row_major(&(data.link_poses[link] * offset)))
}

/// Jacobians of `point` on `link` for each configuration: 6 x dof row-major, `6 dof` values per
/// configuration.
pub fn jacobian_batch(model: &Model, qs: &[f64], base: &Pose, link: usize, point: &Point3<f64>) -> Result<Vec<f64>> {
    for_each_configuration(model, qs, base, 6 * model.dof(), jacobian_row(model, link, point))
}

/// [`jacobian_batch`] into `out` (`6 dof` values per configuration).
pub fn jacobian_batch_into(
    model: &Model,
    qs: &[f64],
    base: &Pose,
    link: usize,
    point: &Point3<f64>,
    out: &mut [f64],
) -> Result<()> {
    for_each_configuration_into(model, qs, base, 6 * model.dof(), out, jacobian_row(model, link, point))
}

fn jacobian_row<'a>(
    model: &'a Model,
    link: usize,
    point: &'a Point3<f64>,
) -> impl Fn(&mut KinematicsData, &mut [f64]) + Sync + 'a {
    move |data, dst| data.jacobian_into(model, link, point, &mut row_major_mut(dst, U6, model.dof()))
}

/// Whole-body centres of mass for each configuration, 3 values per configuration (NaN for a
/// massless robot).
pub fn com_batch(model: &Model, qs: &[f64], base: &Pose) -> Result<Vec<f64>> {
    for_each_configuration(model, qs, base, 3, com_row(model))
}

/// [`com_batch`] into `out` (3 values per configuration).
pub fn com_batch_into(model: &Model, qs: &[f64], base: &Pose, out: &mut [f64]) -> Result<()> {
    for_each_configuration_into(model, qs, base, 3, out, com_row(model))
}

fn com_row(model: &Model) -> impl Fn(&mut KinematicsData, &mut [f64]) + Sync + '_ {
    move |data, dst| dst.copy_from_slice(&data.com(model).map_or([f64::NAN; 3], |p| [p.x, p.y, p.z]))
}
