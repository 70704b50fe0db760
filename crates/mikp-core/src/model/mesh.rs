//! Collision meshes: finding the files a URDF names and reading their vertices, kept as the
//! vertices of their convex hull (the collision checks use the hull, see [`crate::collision`]).
//!
//! Files are found as ROS tools find them, and as the Python viewer finds visuals:
//! `package://pkg/rest` in the URDF's ancestor directories named `pkg`, then in
//! `ROS_PACKAGE_PATH` (an entry named `pkg`, or containing `pkg`); `file://` and absolute paths as
//! they are; other names relative to the URDF's directory. STL (binary or ASCII) and OBJ are read;
//! other formats (COLLADA) are reported as unsupported.

use super::{Model, Shape};
use crate::error::{Error, Result};
use nalgebra::{Point3, Vector3};
use std::path::{Path, PathBuf};

/// The file a URDF mesh `filename` names, relative to the URDF at `urdf`, or `None` when no
/// candidate exists.
pub fn resolve_mesh_path(filename: &str, urdf: &Path) -> Option<PathBuf> {
    let candidates: Vec<PathBuf> = if let Some(rest) = filename.strip_prefix("package://") {
        let (package, rest) = rest.trim_start_matches('/').split_once('/').unwrap_or((rest, ""));
        let mut roots: Vec<PathBuf> =
            urdf.ancestors().filter(|a| a.file_name().is_some_and(|n| n == package)).map(Path::to_path_buf).collect();
        if let Some(paths) = std::env::var_os("ROS_PACKAGE_PATH") {
            for entry in std::env::split_paths(&paths).filter(|e| !e.as_os_str().is_empty()) {
                roots.push(if entry.file_name().is_some_and(|n| n == package) { entry } else { entry.join(package) });
            }
        }
        roots.into_iter().map(|r| r.join(rest)).collect()
    } else {
        let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
        if path.is_absolute() {
            vec![path.to_path_buf()]
        } else {
            vec![urdf.parent().unwrap_or(Path::new("")).join(path)]
        }
    };
    candidates.into_iter().find(|c| c.is_file())
}

/// The vertices of a mesh file (STL or OBJ, by extension) \[file units\].
pub fn read_vertices(path: &Path) -> Result<Vec<Point3<f64>>> {
    let io = |source: std::io::Error| Error::Io { path: path.to_path_buf(), source };
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match extension.as_str() {
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(io)?;
            let mesh = stl_io::read_stl(&mut file).map_err(io)?;
            Ok(mesh.vertices.iter().map(|v| Point3::new(v[0].into(), v[1].into(), v[2].into())).collect())
        }
        "obj" => {
            let (models, _) = tobj::load_obj(path, &tobj::LoadOptions::default()).map_err(|e| {
                Error::bad_argument(&path.display().to_string(), format!("is not a readable OBJ file: {e}"))
            })?;
            Ok(models
                .iter()
                .flat_map(|m| m.mesh.positions.chunks_exact(3))
                .map(|p| Point3::new(p[0].into(), p[1].into(), p[2].into()))
                .collect())
        }
        _ => Err(Error::bad_argument(
            &path.display().to_string(),
            "has a mesh format mikp does not read for collisions (STL and OBJ are read)",
        )),
    }
}

/// The vertices of the convex hull of `points` scaled by `scale` (parry's hull), or an error
/// for fewer than four points not all in one plane.
pub fn hull_vertices(points: &[Point3<f64>], scale: &Vector3<f64>) -> Result<Vec<Point3<f64>>> {
    use parry3d_f64::math::Vector;
    let scaled: Vec<Vector> = points.iter().map(|p| Vector::new(p.x * scale.x, p.y * scale.y, p.z * scale.z)).collect();
    if scaled.iter().any(|v| !v.is_finite()) {
        return Err(Error::bad_argument("mesh vertices", "must be finite"));
    }
    match parry3d_f64::transformation::try_convex_hull(&scaled) {
        Ok((vertices, _)) if vertices.len() >= 4 => Ok(vertices.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect()),
        _ => Err(Error::bad_argument(
            "mesh vertices",
            "have no convex hull with volume (fewer than four points, or all in a plane)",
        )),
    }
}

impl Model {
    /// Loads the convex hull of every collision mesh of the model read from the URDF at
    /// `urdf`; a mesh that cannot be found or read becomes a warning and keeps no hull.
    pub(crate) fn load_collision_meshes(&mut self, urdf: &Path) {
        for link in &mut self.links {
            for g in &mut link.collisions {
                let Shape::Mesh { filename, scale, hull } = &mut g.shape else { continue };
                let loaded = resolve_mesh_path(filename, urdf)
                    .ok_or_else(|| "was not found".to_string())
                    .and_then(|path| read_vertices(&path).map_err(|e| e.to_string()))
                    .and_then(|points| hull_vertices(&points, scale).map_err(|e| e.to_string()));
                match loaded {
                    Ok(h) => *hull = h,
                    Err(why) => self.warnings.push(format!(
                        "link '{}': collision mesh '{filename}' {why}; the link has no collision shape from it",
                        link.name
                    )),
                }
            }
        }
    }
}
