//! Loading models from URDF (via urdf-rs).
//!
//! Only the top-level `<link>` and `<joint>` elements are read; `<gazebo>`, `<transmission>`,
//! `<ros2_control>`, `<sensor>`, materials and anything else are skipped silently. Materials are
//! removed before urdf-rs sees the text, because real files carry forms urdf-rs rejects
//! (iCub's empty `<texture/>`) and mikp has no use for them.

use super::{Geometry, Inertial, JointKind, JointSpec, Limits, Link, Mimic, Model, Shape};
use crate::error::{Error, Result};
use crate::math::pose_from_xyz_rpy;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashSet;
use std::path::Path;

impl Model {
    /// Reads a model from a URDF file, with the convex hulls of its collision meshes (see
    /// [`super::mesh`] for how mesh files are found and read; a mesh that cannot be found or read
    /// is a warning in [`Model::warnings`], and its link has no collision shape from it).
    ///
    /// Errors: [`Error::Io`] with the path for a file that cannot be opened or read,
    /// [`Error::Urdf`] for text that is not UTF-8, malformed XML or elements nested more
    /// than 64 deep, [`Error::Model`]
    /// naming the element for everything [`Model::new`] checks and for joint types mikp cannot
    /// represent (planar, floating, spherical).
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Urdf(format!("{}: {e}", path.display())))?;
        let mut model = Model::from_urdf_str(&text)?;
        model.load_collision_meshes(path);
        Ok(model)
    }

    /// Reads a model from URDF text.
    ///
    /// ```
    /// let urdf = r#"<robot name="r">
    ///   <link name="base"/>
    ///   <link name="tool"><inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
    ///   <joint name="j" type="revolute"><parent link="base"/><child link="tool"/>
    ///     <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    ///   <gazebo reference="tool"><material>Gazebo/Red</material></gazebo>
    /// </robot>"#;
    /// let model = mikp_core::Model::from_urdf_str(urdf).unwrap();
    /// assert_eq!(model.dof(), 1);
    /// assert_eq!(model.total_mass(), 0.5);
    /// ```
    pub fn from_urdf_str(text: &str) -> Result<Model> {
        let prepared = prepare(text)?;
        let robot = urdf_rs::read_from_string(&prepared.text).map_err(|e| Error::Urdf(e.to_string()))?;
        let links = robot.links.iter().map(convert_link).collect();
        let joints = robot
            .joints
            .iter()
            .map(|j| convert_joint(j, prepared.limited.contains(&j.name)))
            .collect::<Result<Vec<_>>>()?;
        Model::new(robot.name, links, joints)
    }
}

/// The deepest element nesting accepted. Real descriptions nest about six deep; the URDF
/// parser walks the element tree recursively, so much deeper documents (a fuzzer's 100 000
/// nested tags) would overflow the stack instead of failing.
const MAX_DEPTH: usize = 64;

/// What the pre-pass over the XML gives: the text for urdf-rs and facts urdf-rs loses.
struct Prepared {
    /// The URDF text without `<material>` elements.
    text: String,
    /// Names of the top-level joints that have a `<limit>` element (urdf-rs fills in zeros for
    /// a missing one, which cannot be told apart from `lower="0" upper="0"`).
    limited: HashSet<String>,
}

/// The URDF text with every `<material>` element (top-level or inside a `<visual>`) removed,
/// and the joints that carry a `<limit>`; malformed XML is reported with its byte position, and
/// nesting deeper than [`MAX_DEPTH`] refused.
fn prepare(text: &str) -> Result<Prepared> {
    use quick_xml::events::{BytesStart, Event};
    let mut reader = quick_xml::Reader::from_str(text);
    let mut writer = quick_xml::Writer::new(Vec::with_capacity(text.len()));
    let malformed = |reader: &quick_xml::Reader<&[u8]>, e: &dyn std::fmt::Display| {
        Error::Urdf(format!("malformed XML near byte {}: {e}", reader.error_position()))
    };
    let name = |e: &BytesStart<'_>| -> Option<String> {
        e.try_get_attribute("name").ok().flatten().and_then(|a| a.unescape_value().ok()).map(|v| v.into_owned())
    };
    let mut limited = HashSet::new();
    // The top-level joint being read (a `<joint>` directly under `<robot>`; `<transmission>`
    // has `<joint>` elements too, one level deeper).
    let mut joint: Option<String> = None;
    let mut depth = 0usize;
    loop {
        let event = reader.read_event().map_err(|e| malformed(&reader, &e))?;
        match event {
            Event::Eof => break,
            Event::Start(ref e) if e.local_name().as_ref() == b"material" => {
                reader.read_to_end(e.name()).map_err(|e| malformed(&reader, &e))?;
            }
            Event::Empty(ref e) if e.local_name().as_ref() == b"material" => {}
            other => {
                match &other {
                    Event::Start(_) if depth == MAX_DEPTH => {
                        return Err(Error::Urdf(format!(
                            "elements nest deeper than {MAX_DEPTH} levels near byte {}",
                            reader.buffer_position()
                        )));
                    }
                    Event::Start(e) | Event::Empty(e) => {
                        let local = e.local_name();
                        if depth == 1 && local.as_ref() == b"joint" {
                            joint = name(e);
                        } else if depth == 2 && local.as_ref() == b"limit" {
                            limited.extend(joint.clone());
                        }
                        if matches!(other, Event::Start(_)) {
                            depth += 1;
                        }
                    }
                    Event::End(_) => {
                        depth = depth.saturating_sub(1);
                        if depth == 1 {
                            joint = None;
                        }
                    }
                    _ => {}
                }
                writer.write_event(other).map_err(|e| Error::Urdf(e.to_string()))?;
            }
        }
    }
    let text = String::from_utf8(writer.into_inner()).map_err(|e| Error::Urdf(e.to_string()))?;
    Ok(Prepared { text, limited })
}

fn convert_link(l: &urdf_rs::Link) -> Link {
    let i = &l.inertial;
    let origin = pose_from_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0);
    let t = &i.inertia;
    let local = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let r = origin.rotation.to_rotation_matrix();
    let inertial = Inertial { mass: i.mass.value, com: origin.translation.vector, inertia: r * local * r.transpose() };
    let collisions = l.collision.iter().map(|c| geometry(&c.origin, &c.geometry)).collect();
    let visuals = l.visual.iter().map(|v| geometry(&v.origin, &v.geometry)).collect();
    Link { name: l.name.clone(), inertial, collisions, visuals, ..Link::default() }
}

fn geometry(origin: &urdf_rs::Pose, geometry: &urdf_rs::Geometry) -> Geometry {
    let shape = match geometry {
        urdf_rs::Geometry::Box { size } => Shape::Box { size: Vector3::from(size.0) },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder { radius: *radius, length: *length },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule { radius: *radius, length: *length },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = Vector3::from(scale.map(|s| s.0).unwrap_or([1.0; 3]));
            Shape::Mesh { filename: filename.clone(), scale, hull: Vec::new(), parts: Vec::new() }
        }
    };
    Geometry { origin: pose_from_xyz_rpy(origin.xyz.0, origin.rpy.0), shape }
}

/// The core's joint for a URDF joint; `limited` says whether it has a `<limit>` element.
fn convert_joint(j: &urdf_rs::Joint, limited: bool) -> Result<JointSpec> {
    let element = format!("joint '{}'", j.name);
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => {
            return Err(Error::model(
                element,
                format!("joint type '{other:?}' is not supported (mikp represents revolute, continuous, prismatic and fixed joints)")
                    .to_lowercase(),
            ));
        }
    };
    if matches!(kind, JointKind::Revolute | JointKind::Prismatic) && !limited {
        // As in urdfdom (and so Pinocchio): a revolute or prismatic joint must say its range.
        return Err(Error::model(element, "a revolute or prismatic joint needs a <limit> element (as in urdfdom)"));
    }
    let lim = &j.limit;
    // Zero means "unknown" in real files; negative or NaN values are left for `Model::new` to
    // refuse.
    let inf_if_zero = |v: f64| if v == 0.0 { f64::INFINITY } else { v };
    let limits = Limits {
        lower: lim.lower,
        upper: lim.upper,
        velocity: inf_if_zero(lim.velocity),
        effort: inf_if_zero(lim.effort),
    };
    Ok(JointSpec {
        name: j.name.clone(),
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        origin: pose_from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0),
        axis: Vector3::from(j.axis.xyz.0),
        limits,
        mimic: j.mimic.as_ref().map(|m| Mimic {
            leader: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        }),
    })
}
