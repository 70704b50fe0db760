//! Collision meshes: finding the files a URDF names and reading their vertices, kept as the
//! vertices of their convex hull (the collision checks use the hull, see [`crate::collision`]).
//!
//! Files are found as ROS tools find them, and as the Python viewer finds visuals:
//! `package://pkg/rest` in the URDF's ancestor directories named `pkg`, then in
//! `ROS_PACKAGE_PATH` (an entry named `pkg`, or containing `pkg`); `file://` and absolute paths as
//! they are; other names relative to the URDF's directory. STL (binary or ASCII), OBJ and
//! COLLADA are read; of a COLLADA file only the vertex positions of its geometries count, scaled
//! by its `<unit meter>` and turned from its `<up_axis>` to z up as ROS viewers (and the Python
//! viewer) do; its scene's node transforms are not applied.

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

/// The vertices of a mesh file (STL, OBJ or COLLADA, by extension) \[file units\]: those of
/// [`read_triangles`], or of a COLLADA file's positions.
pub fn read_vertices(path: &Path) -> Result<Vec<Point3<f64>>> {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match extension.as_str() {
        "stl" | "obj" => read_triangles(path).map(|(points, _)| points),
        "dae" => {
            let text =
                std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
            collada_vertices(&text).map_err(|why| {
                Error::bad_argument(&path.display().to_string(), format!("is not a readable COLLADA file: {why}"))
            })
        }
        _ => Err(Error::bad_argument(
            &path.display().to_string(),
            "has a mesh format mikp does not read for collisions (STL, OBJ and COLLADA are read)",
        )),
    }
}

/// A mesh's vertices and its triangles (indices into the vertices).
pub type TriangleMesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The vertices and triangles (indices into the vertices) of an STL or OBJ mesh file \[file
/// units\], for a convex decomposition; a COLLADA file or another format is
/// [`Error::BadArgument`] (their collision shape stays the hull of [`read_vertices`]).
pub fn read_triangles(path: &Path) -> Result<TriangleMesh> {
    let io = |source: std::io::Error| Error::Io { path: path.to_path_buf(), source };
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match extension.as_str() {
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(io)?;
            let mesh = stl_io::read_stl(&mut file).map_err(io)?;
            let points = mesh.vertices.iter().map(|v| Point3::new(v[0].into(), v[1].into(), v[2].into())).collect();
            Ok((points, mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect()))
        }
        "obj" => {
            let options = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
            let (models, _) = tobj::load_obj(path, &options).map_err(|e| {
                Error::bad_argument(&path.display().to_string(), format!("is not a readable OBJ file: {e}"))
            })?;
            let (mut points, mut triangles) = (Vec::new(), Vec::new());
            for m in &models {
                let first = points.len() as u32;
                points.extend(
                    m.mesh.positions.chunks_exact(3).map(|p| Point3::new(p[0].into(), p[1].into(), p[2].into())),
                );
                triangles.extend(m.mesh.indices.chunks_exact(3).map(|t| [first + t[0], first + t[1], first + t[2]]));
            }
            Ok((points, triangles))
        }
        _ => Err(Error::bad_argument(
            &path.display().to_string(),
            "has no triangles mikp reads (STL and OBJ are read; a COLLADA mesh keeps its hull)",
        )),
    }
}

/// The vertex positions of COLLADA text: every `<float_array>` of a `<source>` that a
/// `<vertices>` element names as its `POSITION`, times `<unit meter>`, turned to z up.
fn collada_vertices(text: &str) -> std::result::Result<Vec<Point3<f64>>, String> {
    use quick_xml::events::Event;
    use std::collections::HashMap;
    let mut reader = quick_xml::Reader::from_str(text);
    let (mut arrays, mut positions) = (HashMap::new(), Vec::new());
    let (mut source, mut in_array, mut in_up) = (None::<String>, false, false);
    let (mut meter, mut up) = (1.0f64, "Y_UP".to_string());
    let attr = |e: &quick_xml::events::BytesStart<'_>, name: &[u8]| -> Option<String> {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == name)
            .map(|a| String::from_utf8_lossy(&a.value).into_owned())
    };
    loop {
        match reader.read_event().map_err(|e| e.to_string())? {
            Event::Start(e) | Event::Empty(e) => match e.local_name().as_ref() {
                b"source" => source = attr(&e, b"id"),
                b"float_array" => in_array = true,
                b"up_axis" => in_up = true,
                b"unit" => meter = attr(&e, b"meter").and_then(|m| m.trim().parse().ok()).unwrap_or(1.0),
                b"input" if attr(&e, b"semantic").as_deref() == Some("POSITION") => {
                    if let Some(id) = attr(&e, b"source") {
                        positions.push(id.trim_start_matches('#').to_string());
                    }
                }
                _ => {}
            },
            Event::Text(t) if in_array || in_up => {
                let text = String::from_utf8_lossy(t.as_ref()).into_owned();
                if in_up {
                    up = text.trim().to_string();
                } else if let Some(id) = &source {
                    let values: Vec<f64> = text.split_whitespace().filter_map(|v| v.parse().ok()).collect();
                    arrays.entry(id.clone()).or_insert_with(Vec::new).extend(values);
                }
            }
            Event::End(e) => match e.local_name().as_ref() {
                b"float_array" => in_array = false,
                b"up_axis" => in_up = false,
                b"source" => source = None,
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    let turn = |x: f64, y: f64, z: f64| match up.as_str() {
        "X_UP" => Point3::new(-y, -z, x),
        "Z_UP" => Point3::new(x, y, z),
        _ => Point3::new(x, -z, y),
    };
    let points: Vec<Point3<f64>> = positions
        .iter()
        .filter_map(|id| arrays.get(id))
        .flat_map(|a| a.chunks_exact(3))
        .map(|c| turn(c[0] * meter, c[1] * meter, c[2] * meter))
        .collect();
    if points.is_empty() { Err("no vertex positions".into()) } else { Ok(points) }
}

/// The vertices of the convex hull of `points` scaled by `scale` (parry's hull), or an error
/// for fewer than four points not all in one plane.
pub fn hull_vertices(points: &[Point3<f64>], scale: &Vector3<f64>) -> Result<Vec<Point3<f64>>> {
    use parry3d_f64::math::Vector;
    let scaled: Vec<Vector> = points.iter().map(|p| Vector::new(p.x * scale.x, p.y * scale.y, p.z * scale.z)).collect();
    if scaled.iter().any(|v| !v.is_finite()) {
        return Err(Error::bad_argument("mesh vertices", "must be finite"));
    }
    let flat = || {
        Error::bad_argument(
            "mesh vertices",
            "have no convex hull with volume (fewer than four points, or all in a plane)",
        )
    };
    let hull: Vec<Point3<f64>> = match parry3d_f64::transformation::try_convex_hull(&scaled) {
        Ok((vertices, _)) if vertices.len() >= 4 => vertices.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect(),
        _ => return Err(flat()),
    };
    // parry also hulls points in a plane (a flat polyhedron): refuse a spread with no thickness.
    let mean = hull.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / hull.len() as f64;
    let spread =
        hull.iter().fold(nalgebra::Matrix3::zeros(), |s, p| s + (p.coords - mean) * (p.coords - mean).transpose());
    let eig = spread.symmetric_eigenvalues();
    if eig.min() <= 1e-12 * eig.max() { Err(flat()) } else { Ok(hull) }
}

impl Model {
    /// Loads the convex hull of every collision mesh of the model read from the URDF at
    /// `urdf`; a mesh that cannot be found or read becomes a warning and keeps no hull.
    pub(crate) fn load_collision_meshes(&mut self, urdf: &Path) {
        for link in &mut self.links {
            for g in &mut link.collisions {
                let Shape::Mesh { filename, scale, hull, .. } = &mut g.shape else { continue };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collada_positions_scaled_and_turned_to_z_up() {
        let dae = r##"<COLLADA><asset><unit meter="0.01"/><up_axis>Y_UP</up_axis></asset>
          <library_geometries><geometry><mesh>
            <source id="m-positions"><float_array id="m-positions-array" count="6">1 2 3 4 5 6</float_array></source>
            <source id="m-normals"><float_array id="m-normals-array" count="3">0 0 1</float_array></source>
            <vertices id="m-vertices"><input semantic="POSITION" source="#m-positions"/></vertices>
          </mesh></geometry></library_geometries></COLLADA>"##;
        let v = collada_vertices(dae).unwrap();
        // y up becomes z up: (x, y, z) -> (x, -z, y); centimetres become metres; normals skipped.
        assert_eq!(v.len(), 2);
        assert!((v[0] - Point3::new(0.01, -0.03, 0.02)).norm() < 1e-15);
        assert!((v[1] - Point3::new(0.04, -0.06, 0.05)).norm() < 1e-15);
        assert!(collada_vertices("<COLLADA/>").is_err());
    }

    #[test]
    fn package_paths_resolve_in_ancestor_directories() {
        let dir = std::env::temp_dir().join(format!("mikp-mesh-{}", std::process::id()));
        let mesh = dir.join("pkg/meshes/a.stl");
        std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
        std::fs::write(&mesh, b"solid a\nendsolid a\n").unwrap();
        let urdf = dir.join("pkg/urdf/r.urdf");
        std::fs::create_dir_all(urdf.parent().unwrap()).unwrap();
        assert_eq!(resolve_mesh_path("package://pkg/meshes/a.stl", &urdf), Some(mesh.clone()));
        assert_eq!(resolve_mesh_path("../meshes/a.stl", &urdf), Some(dir.join("pkg/urdf/../meshes/a.stl")));
        assert_eq!(resolve_mesh_path("package://other/meshes/a.stl", &urdf), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
