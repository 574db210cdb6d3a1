//! Kinematic models from URDF files: the joints from the model's root link to each of its
//! end links (a Panda has one, the TCP; a human model has a hand per arm). Only what
//! reachability and static torques need is read: joint origins, axes and limits. Pure: it
//! takes text, not paths.

use std::collections::HashMap;

use super::math::{Pose, Rot, Vec3, norm, unit};

/// A kinematic model: one chain per end link.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub chains: Vec<Chain>,
}

/// The moving joints from the root to one end link, with the fixed offsets between them.
#[derive(Clone, Debug)]
pub struct Chain {
    /// The end link, e.g. `right_hand`.
    pub end: String,
    pub joints: Vec<Joint>,
    /// From the last moving joint's frame to the end link.
    pub tip: Pose,
}

#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    /// From the previous joint's frame (or the root) to this joint's frame at zero angle.
    pub origin: Pose,
    /// Unit axis of rotation in this joint's frame.
    pub axis: Vec3,
    pub lower: f64,
    pub upper: f64,
}

impl Chain {
    /// The farthest the end can be from the first joint: the sum of the offsets along it.
    pub fn reach(&self) -> f64 {
        self.joints
            .iter()
            .skip(1)
            .map(|j| norm(j.origin.translation))
            .sum::<f64>()
            + norm(self.tip.translation)
    }
}

/// A URDF that cannot be used, with the line it is on when there is one.
#[derive(Debug, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub(crate) struct UrdfError {
    pub line: Option<u32>,
    pub message: String,
}

struct RawJoint {
    name: String,
    parent: String,
    child: String,
    origin: Pose,
    axis: Vec3,
    /// None for a fixed joint.
    limits: Option<(f64, f64)>,
}

/// Reads a URDF's kinematics.
pub(crate) fn read(text: &str) -> Result<Model, UrdfError> {
    let doc = roxmltree::Document::parse(text).map_err(|err| UrdfError {
        line: Some(err.pos().row),
        message: err.to_string(),
    })?;
    let line_of = |node: roxmltree::Node| doc.text_pos_at(node.range().start).row;
    let fail = |node: roxmltree::Node, message: String| UrdfError {
        line: Some(line_of(node)),
        message,
    };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(fail(robot, "the root element must be <robot>".into()));
    }
    let name = robot.attribute("name").unwrap_or("model").to_string();
    let links: Vec<&str> = robot
        .children()
        .filter(|n| n.has_tag_name("link"))
        .map(|n| {
            n.attribute("name")
                .ok_or_else(|| fail(n, "a <link> has no name".into()))
        })
        .collect::<Result<_, _>>()?;
    let mut joints = Vec::new();
    for node in robot.children().filter(|n| n.has_tag_name("joint")) {
        let jname = node
            .attribute("name")
            .ok_or_else(|| fail(node, "a <joint> has no name".into()))?;
        let kind = node.attribute("type").unwrap_or("");
        let link_of = |tag: &str| {
            node.children()
                .find(|n| n.has_tag_name(tag))
                .and_then(|n| n.attribute("link"))
                .filter(|l| links.contains(l))
                .map(str::to_string)
                .ok_or_else(|| {
                    fail(
                        node,
                        format!("joint {jname}: <{tag} link=...> names no link of the model"),
                    )
                })
        };
        let mut origin = Pose::IDENTITY;
        if let Some(o) = node.children().find(|n| n.has_tag_name("origin")) {
            let xyz = triple(o.attribute("xyz"), [0.0; 3])
                .map_err(|m| fail(o, format!("joint {jname}: origin xyz {m}")))?;
            let rpy = triple(o.attribute("rpy"), [0.0; 3])
                .map_err(|m| fail(o, format!("joint {jname}: origin rpy {m}")))?;
            origin = Pose::new(xyz, Rot::from_rpy(rpy));
        }
        let axis = match node.children().find(|n| n.has_tag_name("axis")) {
            Some(a) => triple(a.attribute("xyz"), [1.0, 0.0, 0.0])
                .map_err(|m| fail(a, format!("joint {jname}: axis {m}")))?,
            None => [1.0, 0.0, 0.0],
        };
        let limits = match kind {
            "fixed" => None,
            "continuous" => Some((-std::f64::consts::PI, std::f64::consts::PI)),
            "revolute" => {
                let limit = node
                    .children()
                    .find(|n| n.has_tag_name("limit"))
                    .ok_or_else(|| {
                        fail(
                            node,
                            format!(
                                "joint {jname}: a revolute joint needs <limit lower=... upper=...>"
                            ),
                        )
                    })?;
                let bound = |key: &str| {
                    limit
                        .attribute(key)
                        .and_then(|v| v.trim().parse::<f64>().ok())
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            fail(
                                limit,
                                format!("joint {jname}: limit {key} must be a finite number"),
                            )
                        })
                };
                let (lower, upper) = (bound("lower")?, bound("upper")?);
                if lower > upper {
                    return Err(fail(
                        limit,
                        format!("joint {jname}: limit lower is above upper"),
                    ));
                }
                Some((lower, upper))
            }
            other => {
                return Err(fail(
                    node,
                    format!(
                        "joint {jname}: type {other:?} is not supported (revolute, continuous or fixed)"
                    ),
                ));
            }
        };
        if limits.is_some() && norm(axis) < 1e-9 {
            return Err(fail(node, format!("joint {jname}: the axis is zero")));
        }
        joints.push(RawJoint {
            name: jname.to_string(),
            parent: link_of("parent")?,
            child: link_of("child")?,
            origin,
            axis: if limits.is_some() { unit(axis) } else { axis },
            limits,
        });
    }
    chains(name, &links, &joints)
}

/// Walks from each end link up to the root, then lays the joints out root first.
fn chains(name: String, links: &[&str], joints: &[RawJoint]) -> Result<Model, UrdfError> {
    let mut into: HashMap<&str, &RawJoint> = HashMap::new();
    for joint in joints {
        if into.insert(&joint.child, joint).is_some() {
            return Err(UrdfError {
                line: None,
                message: format!("link {} is the child of two joints", joint.child),
            });
        }
    }
    let parents: Vec<&str> = joints.iter().map(|j| j.parent.as_str()).collect();
    let ends: Vec<&str> = links
        .iter()
        .copied()
        .filter(|l| into.contains_key(l) && !parents.contains(l))
        .collect();
    let mut chains = Vec::new();
    for end in ends {
        let mut path = Vec::new();
        let mut link = end;
        while let Some(joint) = into.get(link) {
            if path.len() > joints.len() {
                return Err(UrdfError {
                    line: None,
                    message: format!("the joints above link {end} form a cycle"),
                });
            }
            path.push(*joint);
            link = &joint.parent;
        }
        path.reverse();
        let mut pending = Pose::IDENTITY;
        let mut moving = Vec::new();
        for joint in path {
            let origin = pending.then(&joint.origin);
            match joint.limits {
                None => pending = origin,
                Some((lower, upper)) => {
                    moving.push(Joint {
                        name: joint.name.clone(),
                        origin,
                        axis: joint.axis,
                        lower,
                        upper,
                    });
                    pending = Pose::IDENTITY;
                }
            }
        }
        if !moving.is_empty() {
            chains.push(Chain {
                end: end.to_string(),
                joints: moving,
                tip: pending,
            });
        }
    }
    if chains.is_empty() {
        return Err(UrdfError {
            line: None,
            message: format!("model {name} has no moving joint"),
        });
    }
    Ok(Model { name, chains })
}

fn triple(value: Option<&str>, default: Vec3) -> Result<Vec3, String> {
    let Some(value) = value else {
        return Ok(default);
    };
    let numbers: Vec<f64> = value
        .split_whitespace()
        .map(|s| match s.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("{s:?} is not a finite number")),
        })
        .collect::<Result<_, _>>()?;
    <[f64; 3]>::try_from(numbers).map_err(|_| format!("{value:?} must be three numbers"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::file::built_in;

    fn shipped(name: &str) -> Model {
        read(built_in(name).expect("built in")).expect("the shipped model reads")
    }

    #[test]
    fn the_shipped_models_have_their_arms() {
        let panda = shipped("panda");
        assert_eq!(panda.chains.len(), 1);
        assert_eq!(panda.chains[0].end, "panda_hand_tcp");
        assert_eq!(panda.chains[0].joints.len(), 7);
        let human = shipped("human-arm");
        let ends: Vec<&str> = human.chains.iter().map(|c| c.end.as_str()).collect();
        assert_eq!(ends, ["right_hand", "left_hand"]);
        assert!(human.chains.iter().all(|c| c.joints.len() == 7));
        // Upper arm, forearm and palm.
        assert!((human.chains[0].reach() - 0.64).abs() < 1e-9);
    }

    fn problem(text: &str) -> String {
        read(text).expect_err("refused").to_string()
    }

    #[test]
    fn a_broken_model_is_refused_naming_the_joint_and_line() {
        let head = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n";
        let no_limit = format!(
            "{head}<joint name=\"j1\" type=\"revolute\">\n<parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>"
        );
        assert_eq!(
            problem(&no_limit),
            "line 4: joint j1: a revolute joint needs <limit lower=... upper=...>"
        );
        let unknown_link = format!(
            "{head}<joint name=\"j1\" type=\"fixed\">\n<parent link=\"a\"/><child link=\"c\"/></joint>\n</robot>"
        );
        assert!(problem(&unknown_link).contains("joint j1: <child link=...> names no link"));
        let slider = format!(
            "{head}<joint name=\"j1\" type=\"prismatic\">\n<parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>"
        );
        assert!(problem(&slider).contains("joint j1: type \"prismatic\" is not supported"));
        let bad_axis = format!(
            "{head}<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/>\n<axis xyz=\"0 1\"/></joint>\n</robot>"
        );
        assert_eq!(
            problem(&bad_axis),
            "line 5: joint j1: axis \"0 1\" must be three numbers"
        );
        assert!(problem("<robot>\n<link name=\"a\">\n</robot>").starts_with("line 3"));
        let nan = bad_axis.replace("0 1\"", "0 nan 1\"");
        assert_eq!(
            problem(&nan),
            "line 5: joint j1: axis \"nan\" is not a finite number"
        );
        let rigid = format!("{head}</robot>");
        assert_eq!(problem(&rigid), "model r has no moving joint");
    }
}

#[cfg(test)]
mod mangled {
    use proptest::prelude::*;

    use super::read;
    use crate::capability::file::built_in;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        /// A URDF with a stretch cut out or replaced reads or is refused with a message;
        /// a model that reads has unit axes and ordered limits on every moving joint.
        #[test]
        fn a_mangled_model_is_read_or_refused(
            human in any::<bool>(),
            at in 0usize..6000,
            cut in 0usize..40,
            piece in prop_oneof![Just(String::new()), Just("\"".to_string()), Just("<".to_string()), "[ -~]{0,10}"],
        ) {
            let text = built_in(if human { "human-arm" } else { "panda" }).expect("built in");
            let start = at.min(text.len());
            let end = (start + cut).min(text.len());
            let mangled = format!("{}{piece}{}", &text[..start], &text[end..]);
            match read(&mangled) {
                Ok(model) => {
                    for joint in model.chains.iter().flat_map(|c| &c.joints) {
                        let length = joint.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
                        prop_assert!((length - 1.0).abs() < 1e-9, "{}", joint.name);
                        prop_assert!(joint.lower <= joint.upper, "{}", joint.name);
                    }
                }
                Err(err) => prop_assert!(!err.message.is_empty()),
            }
        }
    }
}
