//! Convex decomposition of collision meshes with parry's VHACD: a mesh's convex hull fills its
//! concavities (the space between a thumb and a palm, the inside of a bent link), so a hull
//! distance can be centimetres below the mesh's; a few convex parts follow the mesh closer.
//!
//! [`Model::with_decomposed_meshes`] reads each collision mesh's triangles again (STL or OBJ,
//! [`crate::model::mesh::read_triangles`]), voxelises it at [`Decomposition::resolution`] and
//! splits it into at most [`Decomposition::max_parts`] parts (VHACD), each kept as the exact
//! convex hull of the mesh triangles it holds, grown until every triangle of the mesh lies in
//! a part (so a distance to the parts never exceeds the distance to the mesh). The hull stays
//! the default: what the parts gain
//! in distance and cost in time is measured in `docs/collision.md`.

use crate::error::{Error, Result};
use crate::model::mesh::{read_triangles, resolve_mesh_path};
use crate::model::{Geometry, Model, Shape};
use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};
use std::path::Path;

/// The voxel resolutions accepted: below 8 a part is a few voxels, above 256 the grid holds
/// more than 16 million.
pub const RESOLUTIONS: std::ops::RangeInclusive<u32> = 8..=256;

/// How [`Model::with_decomposed_meshes`] splits a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decomposition {
    /// Most convex parts per mesh.
    pub max_parts: u32,
    /// Voxels along the mesh's longest side (VHACD's resolution).
    pub resolution: u32,
    /// Largest concavity a part may keep, as a fraction of the mesh's size (VHACD's
    /// `concavity`).
    pub concavity: f64,
}

impl Default for Decomposition {
    fn default() -> Self {
        Decomposition { max_parts: 8, resolution: 64, concavity: 0.01 }
    }
}

/// The convex parts (their hull vertices) of the mesh `points`, `triangles` scaled by
/// `scale`; `None` when VHACD finds no part with volume.
pub fn decompose(
    points: &[Point3<f64>],
    triangles: &[[u32; 3]],
    scale: &Vector3<f64>,
    how: &Decomposition,
) -> Option<Vec<Vec<Point3<f64>>>> {
    let scaled: Vec<Point3<f64>> = points.iter().map(|p| Point3::from(p.coords.component_mul(scale))).collect();
    let vectors = super::to_vectors(&scaled);
    let params = VHACDParameters {
        max_convex_hulls: how.max_parts,
        resolution: how.resolution,
        concavity: how.concavity,
        ..VHACDParameters::default()
    };
    let mut parts: Vec<Vec<Vector>> = VHACD::decompose(&params, &vectors, triangles, true)
        .compute_exact_convex_hulls(&vectors, triangles)
        .into_iter()
        .map(|(vertices, _)| vertices)
        .filter(|part| ConvexPolyhedron::from_convex_hull(part).is_some())
        .collect();
    cover(&mut parts, &vectors, triangles);
    let parts: Vec<Vec<Point3<f64>>> = parts
        .iter()
        .filter_map(|part| ConvexPolyhedron::from_convex_hull(part))
        .map(|hull| hull.points().iter().map(|v| Point3::new(v.x, v.y, v.z)).collect())
        .collect();
    (!parts.is_empty()).then_some(parts)
}

/// Grows the parts until every triangle lies in one of them (VHACD's parts, cut along voxels,
/// can leave a sliver of the surface out: 11 mm of a Talos mesh), so that the parts' union
/// holds the mesh surface and a distance to the parts never exceeds the distance to the mesh:
/// a triangle whose three vertices are not inside one part adds them to the part nearest its
/// centroid (a convex part holding the three vertices holds the triangle).
fn cover(parts: &mut [Vec<Vector>], points: &[Vector], triangles: &[[u32; 3]]) {
    let hulls: Vec<ConvexPolyhedron> =
        parts.iter().filter_map(|part| ConvexPolyhedron::from_convex_hull(part)).collect();
    if hulls.len() != parts.len() {
        return;
    }
    let inside = |hull: &ConvexPolyhedron, p: Vector| {
        hull.project_local_point(p, true).is_inside || {
            (hull.project_local_point(p, false).point - p).length() <= 1e-9
        }
    };
    for t in triangles {
        let corners = t.map(|i| points[i as usize]);
        if hulls.iter().any(|h| corners.iter().all(|&p| inside(h, p))) {
            continue;
        }
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let nearest = (0..hulls.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (hulls[k].project_local_point(centroid, true).point - centroid).length();
                d(a).total_cmp(&d(b))
            })
            .expect("at least one part");
        parts[nearest].extend(corners);
    }
}

impl Model {
    /// The model with every collision mesh it can read again from beside `urdf` (STL, OBJ)
    /// split into convex parts ([`Decomposition`]); the checked pairs are computed afresh (an
    /// SRDF's disabled pairs stay disabled). A mesh that cannot be read or split (a COLLADA
    /// file, a missing file, a flat mesh) keeps its hull, which contains it: the check stays
    /// conservative. A `max_parts` of 0, a `resolution` outside [`RESOLUTIONS`] (the voxel
    /// grid grows with its cube) or a negative concavity is [`Error::BadArgument`].
    pub fn with_decomposed_meshes(self, urdf: &Path, how: &Decomposition) -> Result<Model> {
        if how.max_parts == 0 {
            return Err(Error::bad_argument("max_parts", "must be at least 1"));
        }
        if !RESOLUTIONS.contains(&how.resolution) {
            return Err(Error::bad_argument(
                "resolution",
                format!("must be in {}..={}, got {}", RESOLUTIONS.start(), RESOLUTIONS.end(), how.resolution),
            ));
        }
        if !(how.concavity >= 0.0 && how.concavity.is_finite()) {
            return Err(Error::bad_argument("concavity", format!("must be finite and >= 0, got {}", how.concavity)));
        }
        Ok(self.with_collisions_replaced(|_, g| {
            let Shape::Mesh { filename, scale, hull, .. } = &g.shape else { return g.clone() };
            let parts = resolve_mesh_path(filename, urdf)
                .and_then(|path| read_triangles(&path).ok())
                .and_then(|(points, triangles)| decompose(&points, &triangles, scale, how))
                .unwrap_or_default();
            Geometry {
                origin: g.origin,
                shape: Shape::Mesh { filename: filename.clone(), scale: *scale, hull: hull.clone(), parts },
            }
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An L of two unit boxes as triangles: its hull fills the corner, its parts do not.
    fn l_shape() -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let outline = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        let mut points: Vec<Point3<f64>> = outline.iter().map(|p| Point3::new(p[0], p[1], 0.0)).collect();
        points.extend(outline.iter().map(|p| Point3::new(p[0], p[1], 1.0)));
        // Bottom and top as fans from the inner corner (vertex 3), then the six side walls.
        let mut triangles = Vec::new();
        for k in [4u32, 5, 0, 1] {
            triangles.push([3, (k + 1) % 6, k]);
            triangles.push([9, k + 6, (k + 1) % 6 + 6]);
        }
        for k in 0..6u32 {
            let n = (k + 1) % 6;
            triangles.push([k, n, n + 6]);
            triangles.push([k, n + 6, k + 6]);
        }
        (points, triangles)
    }

    #[test]
    fn parts_stay_within_the_mesh_and_leave_its_corner_empty() {
        let (points, triangles) = l_shape();
        let scale = Vector3::new(0.1, 0.1, 0.1);
        let parts = decompose(&points, &triangles, &scale, &Decomposition::default()).unwrap();
        assert!(parts.len() >= 2, "an L is not convex: {} part(s)", parts.len());
        for p in parts.iter().flatten() {
            // Inside the scaled L's bounding box, and not in its empty corner [1, 2]^2.
            assert!(p.x > -1e-9 && p.x < 0.2 + 1e-9 && p.y > -1e-9 && p.y < 0.2 + 1e-9, "{p}");
            assert!(!(p.x > 0.1 + 1e-3 && p.y > 0.1 + 1e-3), "{p} in the corner");
        }
        // Every vertex of the mesh is in a part (the parts hold the surface).
        let hulls: Vec<_> = parts
            .iter()
            .map(|p| parry3d_f64::shape::SharedShape::convex_hull(&crate::collision::to_vectors(p)).unwrap())
            .collect();
        for p in &points {
            let v = crate::collision::to_vectors(&[Point3::from(p.coords.component_mul(&scale))])[0];
            assert!(hulls.iter().any(|h| h.distance_to_local_point(v, true) <= 1e-9), "{p} outside every part");
        }
        // The corner point (0.15, 0.15, 0.05) is outside every part, inside the hull.
        let corner = parry3d_f64::math::Vector::new(0.15, 0.15, 0.05);
        for part in &parts {
            let shape = parry3d_f64::shape::SharedShape::convex_hull(&crate::collision::to_vectors(part)).unwrap();
            assert!(!shape.contains_local_point(corner));
        }
    }
}
