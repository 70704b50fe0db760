//! SRDF (the Semantic Robot Description Format of MoveIt): the parts mikp uses.
//!
//! An SRDF file sits beside a URDF and names what the URDF cannot say. mikp reads two of its
//! elements and ignores the rest (groups, end effectors, virtual and passive joints):
//! - `<group_state name=".." group=".."><joint name=".." value=".."/>..</group_state>`, named
//!   postures, which become the model's posture library ([`Model::with_srdf`]);
//! - `<disable_collisions link1=".." link2=".." reason=".."/>`, pairs of links that need no
//!   collision check, kept on the model ([`Model::disabled_collisions`]).

use super::Model;
use crate::error::{Error, Result};
use std::path::Path;

/// A named posture of an SRDF `<group_state>`: values for some joints.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupState {
    /// The state's name (`half_sitting`, `ready`, ...).
    pub name: String,
    /// The group it belongs to.
    pub group: String,
    /// `(joint name, value)` in file order; a multi-valued joint (a free flyer) keeps its
    /// first value only and is not a joint of the model anyway.
    pub joints: Vec<(String, f64)>,
}

/// A pair of links whose collisions are not checked, with the reason the file gives
/// (`Adjacent`, `Never`, `Default`, ...).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DisabledPair {
    /// The first link's name.
    pub link1: String,
    /// The second link's name.
    pub link2: String,
    /// The file's `reason` attribute (empty when absent).
    pub reason: String,
}

/// What mikp reads from an SRDF file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Srdf {
    /// Every `<group_state>`, in file order.
    pub group_states: Vec<GroupState>,
    /// Every `<disable_collisions>`, in file order.
    pub disabled_collisions: Vec<DisabledPair>,
}

impl Srdf {
    /// Reads an SRDF file ([`Error::Io`] naming it when it cannot be read).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Srdf> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let text = String::from_utf8(bytes)
            .map_err(|e| Error::model(path.display().to_string(), format!("SRDF is not UTF-8: {e}")))?;
        Srdf::parse(&text)
    }

    /// Parses SRDF text. Malformed XML, a `group_state` joint without a numeric `value`, or a
    /// `disable_collisions` without both links is an [`Error::Model`] naming the element.
    ///
    /// ```
    /// let srdf = mikp_core::model::Srdf::parse(r#"<robot name="r">
    ///   <group_state name="home" group="arm"><joint name="j" value="0.5"/></group_state>
    ///   <disable_collisions link1="a" link2="b" reason="Adjacent"/>
    /// </robot>"#).unwrap();
    /// assert_eq!(srdf.group_states[0].joints, vec![("j".to_string(), 0.5)]);
    /// assert_eq!(srdf.disabled_collisions[0].reason, "Adjacent");
    /// ```
    pub fn parse(text: &str) -> Result<Srdf> {
        use quick_xml::events::Event;
        let mut reader = quick_xml::Reader::from_str(text);
        let mut srdf = Srdf::default();
        let mut state: Option<GroupState> = None;
        loop {
            let position = reader.buffer_position();
            let event = reader
                .read_event()
                .map_err(|e| Error::model("SRDF", format!("malformed XML at byte {position}: {e}")))?;
            let (element, closes) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) => {
                    if e.name().as_ref() == b"group_state" {
                        srdf.group_states.extend(state.take());
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let attribute = |key: &str| -> Result<Option<String>> {
                match element.try_get_attribute(key) {
                    Ok(Some(a)) => a
                        .unescape_value()
                        .map(|v| Some(v.into_owned()))
                        .map_err(|e| Error::model("SRDF", format!("attribute '{key}': {e}"))),
                    Ok(None) => Ok(None),
                    Err(e) => Err(Error::model("SRDF", format!("attribute '{key}': {e}"))),
                }
            };
            let required = |key: &str, what: &str| -> Result<String> {
                attribute(key)?.ok_or_else(|| Error::model(what, format!("has no '{key}' attribute")))
            };
            match element.name().as_ref() {
                b"group_state" => {
                    let name = required("name", "SRDF <group_state>")?;
                    let group = attribute("group")?.unwrap_or_default();
                    let new = GroupState { name, group, joints: Vec::new() };
                    if closes {
                        srdf.group_states.push(new);
                    } else {
                        state = Some(new);
                    }
                }
                b"joint" => {
                    if let Some(state) = state.as_mut() {
                        let what = format!("SRDF <group_state name=\"{}\">", state.name);
                        let joint = required("name", &what)?;
                        let value = required("value", &what)?;
                        let first = value.split_whitespace().next().unwrap_or("");
                        let value = first.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                            Error::model(&what, format!("joint '{joint}' has value '{value}', not a finite number"))
                        })?;
                        state.joints.push((joint, value));
                    }
                }
                b"disable_collisions" => {
                    let what = "SRDF <disable_collisions>";
                    srdf.disabled_collisions.push(DisabledPair {
                        link1: required("link1", what)?,
                        link2: required("link2", what)?,
                        reason: attribute("reason")?.unwrap_or_default(),
                    });
                }
                _ => {}
            }
        }
        Ok(srdf)
    }
}

impl Model {
    /// The model with an SRDF's named postures added to its posture library and its disabled
    /// collision pairs recorded.
    ///
    /// A `group_state` gives values to some joints; the others take their [`Model::neutral`]
    /// value. Names of joints the model does not have as independent joints (fixed joints, a
    /// free flyer, mimic followers) and pairs naming links it does not have are skipped and
    /// reported in [`Model::warnings`]; a value outside its joint's limits is clamped to them
    /// and reported too (real files round limits). An SRDF state with the name of an existing
    /// posture replaces it.
    pub fn with_srdf(mut self, srdf: &Srdf) -> Result<Model> {
        for state in &srdf.group_states {
            let mut q = self.neutral();
            for (joint, value) in &state.joints {
                let Some(index) = self.joint_index.get(joint).and_then(|&j| self.active.iter().position(|&a| a == j))
                else {
                    self.warnings
                        .push(format!("SRDF <group_state name=\"{}\">: joint '{joint}' is not an independent joint of the model; skipped", state.name));
                    continue;
                };
                let (lower, upper) = (self.lower[index], self.upper[index]);
                if !(lower..=upper).contains(value) {
                    self.warnings.push(format!(
                        "SRDF <group_state name=\"{}\">: joint '{joint}' value {value} is outside its limits [{lower}, {upper}]; clamped",
                        state.name
                    ));
                }
                q[index] = value.clamp(lower, upper);
            }
            self.check_configuration(&q)?;
            self.postures.retain(|(name, _)| name != &state.name);
            self.postures.push((state.name.clone(), q));
        }
        for pair in &srdf.disabled_collisions {
            match (self.link_index.get(&pair.link1), self.link_index.get(&pair.link2)) {
                (Some(&a), Some(&b)) => self.disabled_collisions.push((a.min(b), a.max(b))),
                _ => self.warnings.push(format!(
                    "SRDF <disable_collisions link1=\"{}\" link2=\"{}\">: a link the model does not have; skipped",
                    pair.link1, pair.link2
                )),
            }
        }
        self.disabled_collisions.sort_unstable();
        self.disabled_collisions.dedup();
        self.collision = std::sync::OnceLock::new(); // its pairs depend on the disabled ones
        Ok(self)
    }

    /// Link pairs `(a, b)` with `a < b` (link indices) whose collisions are not checked, as an
    /// SRDF gave them ([`Model::with_srdf`]); sorted, without duplicates; empty without an SRDF.
    pub fn disabled_collisions(&self) -> &[(usize, usize)] {
        &self.disabled_collisions
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;

    #[test]
    fn states_become_postures_and_pairs_are_kept_by_index() {
        let srdf = Srdf::parse(
            r#"<robot name="r"><group_state name="up" group="g"><joint name="j" value="2"/>
               <joint name="ghost" value="0"/></group_state>
               <disable_collisions link1="b" link2="a" reason="Adjacent"/>
               <disable_collisions link1="a" link2="nowhere"/></robot>"#,
        )
        .unwrap();
        let model = Model::from_urdf_str(URDF).unwrap().with_srdf(&srdf).unwrap();
        assert_eq!(model.postures(), &[("up".to_string(), vec![1.0])]);
        assert_eq!(model.disabled_collisions(), &[(0, 1)]);
        let warnings = model.warnings().join("\n");
        assert!(
            warnings.contains("clamped") && warnings.contains("'ghost'") && warnings.contains("nowhere"),
            "{warnings}"
        );
    }

    #[test]
    fn malformed_files_are_model_errors() {
        for text in [
            "<robot><group_state name=\"s\"><joint name=\"j\" value=\"nan\"/></group_state></robot>",
            "<robot><disable_collisions link1=\"a\"/></robot>",
            "<robot><a></b></robot>",
        ] {
            assert!(matches!(Srdf::parse(text), Err(Error::Model { .. })), "{text}");
        }
    }
}
