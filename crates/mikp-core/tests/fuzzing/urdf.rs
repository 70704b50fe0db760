//! URDF inputs: raw bytes as text, and mostly-valid URDF text generated from the bytes (random
//! trees, every joint type, hostile numbers, missing parents, cycles, duplicate names) so that
//! the fuzzer gets past the XML parser.

use super::check::exercise;
use super::input::Input;
use mikp_core::Model;
use std::fmt::Write;

/// The raw target: the bytes (lossily) as URDF text.
pub fn raw(data: &[u8]) -> mikp_core::Result<Model> {
    load(&String::from_utf8_lossy(data))
}

/// The structured target: URDF text generated from the bytes.
pub fn structured(data: &[u8]) -> mikp_core::Result<Model> {
    load(&generate(&mut Input::new(data)))
}

/// Loads URDF text and, when it is accepted, exercises the model.
pub fn load(text: &str) -> mikp_core::Result<Model> {
    let model = Model::from_urdf_str(text)?;
    exercise(&model);
    Ok(model)
}

const JOINT_TYPES: [&str; 12] = [
    "revolute",
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "revolute",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "bogus",
    "",
];

/// A URDF document from the bytes.
pub fn generate(u: &mut Input<'_>) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"fuzz\"");
    s += u.pick(&["", " version=\"1.0\"", " version=\"1.2\"", " version=\"2.x\""]);
    s += ">\n";
    let links = 1 + u.below(8);
    for i in 0..links {
        link(u, i, links, &mut s);
    }
    for i in 0..u.below(links + 2) {
        joint(u, i, links, &mut s);
    }
    if u.below(8) == 0 {
        s += "<material name=\"m\"><color rgba=\"1 0 0 1\"/></material>\n";
    }
    s += "</robot>\n";
    s
}

/// `prefix{i}` mostly; sometimes another index (a duplicate or a dangling name), empty, or
/// characters that need escaping.
fn name(u: &mut Input<'_>, prefix: &str, i: usize, n: usize) -> String {
    match u.below(16) {
        0 => format!("{prefix}{}", u.below(n + 1)),
        1 => String::new(),
        2 => "ghost".into(),
        3 => "a &amp; &lt;b&gt; &quot;c&quot;".into(),
        _ => format!("{prefix}{i}"),
    }
}

/// A number as URDF text: mostly a float (Debug form: `NaN`, `inf`, `1e300`), sometimes a
/// token the parser must reject or read specially.
fn number(u: &mut Input<'_>) -> String {
    match u.below(24) {
        0 => u.pick(&["nan", "-inf", "infinity", "1e999", "", "x", "0x10", "+1", ".5", "1_0"]).into(),
        _ => format!("{:?}", u.float()),
    }
}

/// Three numbers, sometimes one, two or four.
fn triple(u: &mut Input<'_>) -> String {
    let count = match u.below(16) {
        0 => 1 + u.below(4),
        _ => 3,
    };
    (0..count).map(|_| number(u)).collect::<Vec<_>>().join(" ")
}

fn origin(u: &mut Input<'_>, s: &mut String) {
    match u.below(4) {
        0 => {}
        1 => *s += "<origin/>",
        _ => {
            let _ = write!(s, "<origin xyz=\"{}\" rpy=\"{}\"/>", triple(u), triple(u));
        }
    }
}

fn geometry(u: &mut Input<'_>, s: &mut String) {
    *s += "<geometry>";
    let _ = match u.below(6) {
        0 => write!(s, "<box size=\"{}\"/>", triple(u)),
        1 => write!(s, "<sphere radius=\"{}\"/>", number(u)),
        2 => write!(s, "<cylinder radius=\"{}\" length=\"{}\"/>", number(u), number(u)),
        3 => write!(s, "<capsule radius=\"{}\" length=\"{}\"/>", number(u), number(u)),
        4 => write!(s, "<mesh filename=\"package://m.stl\" scale=\"{}\"/>", triple(u)),
        _ => Ok(()),
    };
    *s += "</geometry>";
}

fn link(u: &mut Input<'_>, i: usize, n: usize, s: &mut String) {
    let _ = write!(s, "<link name=\"{}\">", name(u, "l", i, n));
    if u.flag() {
        *s += "<inertial>";
        origin(u, s);
        let _ = write!(s, "<mass value=\"{}\"/>", number(u));
        let diagonal = u.flag();
        let moment = |u: &mut Input<'_>, on_diagonal: bool| {
            if on_diagonal || !diagonal { number(u) } else { "0".to_string() }
        };
        let _ = write!(
            s,
            "<inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
            moment(u, true),
            moment(u, false),
            moment(u, false),
            moment(u, true),
            moment(u, false),
            moment(u, true)
        );
        *s += "</inertial>";
    }
    for _ in 0..u.below(3) {
        *s += "<collision>";
        origin(u, s);
        geometry(u, s);
        *s += "</collision>";
    }
    if u.below(4) == 0 {
        *s += "<visual>";
        geometry(u, s);
        *s += "<material name=\"red\"><color rgba=\"1 0 0 1\"/></material></visual>";
    }
    *s += "</link>\n";
}

fn joint(u: &mut Input<'_>, i: usize, links: usize, s: &mut String) {
    // Mostly a tree: joint i moves link i + 1 and hangs from an earlier link.
    let child = if u.below(8) == 0 { u.below(links) } else { i + 1 };
    let parent = if u.below(8) == 0 { u.below(links) } else { u.below(child.max(1)) };
    let kind = JOINT_TYPES[if u.below(4) == 0 { u.below(JOINT_TYPES.len()) } else { u.below(5) }];
    let _ = write!(s, "<joint name=\"{}\" type=\"{kind}\">", name(u, "j", i, links));
    let _ =
        write!(s, "<parent link=\"{}\"/><child link=\"{}\"/>", name(u, "l", parent, links), name(u, "l", child, links));
    origin(u, s);
    if u.below(4) != 0 {
        let axis = match u.below(4) {
            0 => triple(u),
            _ => u.pick(&["1 0 0", "0 1 0", "0 0 1", "0 0 -1", "0 0 0", "1e300 1e300 0", "1e-300 0 0"]).into(),
        };
        let _ = write!(s, "<axis xyz=\"{axis}\"/>");
    }
    if u.below(4) != 0 {
        *s += "<limit";
        for attr in ["lower", "upper", "effort", "velocity"] {
            if u.below(6) != 0 {
                let v = if u.flag() { number(u) } else { format!("{:?}", u.range(-3.0, 3.0)) };
                let _ = write!(s, " {attr}=\"{v}\"");
            }
        }
        *s += "/>";
    }
    if u.below(6) == 0 {
        let leader = u.below(links + 1);
        let _ = write!(s, "<mimic joint=\"{}\"", name(u, "j", leader, links));
        if u.flag() {
            let _ = write!(s, " multiplier=\"{}\"", number(u));
        }
        if u.flag() {
            let _ = write!(s, " offset=\"{}\"", number(u));
        }
        *s += "/>";
    }
    if u.below(8) == 0 {
        let _ = write!(s, "<dynamics damping=\"{}\" friction=\"{}\"/>", number(u), number(u));
    }
    *s += "</joint>\n";
}
