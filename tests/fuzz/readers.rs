//! The readers of outside input, each fed documents from its grammar, mutated valid ones
//! and raw bytes. A reader may refuse an input (that is its job); it may not panic, hang or
//! overflow its stack.

use proptest::prelude::*;
use tandem::capability::file as capability_file;
use tandem::core::jobfile;
use tandem::planner::flexhrc;
use tandem::planner::instance::Instance;
use tandem::protocol::{self, FromHmi, FromRobot};

use super::documents::{
    flexhrc as flexhrc_graph, json_message, mutated_json, mutated_lines, raw_text, toml_file,
    urdf as urdf_document,
};
use super::fuzz;

const JOB_TOP: &[&str] = &["name", "description"];
const JOB_SECTIONS: &[&str] = &["actors", "tasks", "recovery_tasks"];
const JOB_KEYS: &[&str] = &[
    "id",
    "kind",
    "description",
    "instruction",
    "image",
    "actor",
    "precedence",
    "level",
    "duration",
    "final",
    "retries",
    "robot",
    "skill",
    "on_failure",
    "restore",
    "correct",
];

fn job_file() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => toml_file(JOB_TOP, JOB_SECTIONS, JOB_KEYS),
        2 => mutated_lines(include_str!("../../examples/connector-box.toml")),
        1 => mutated_lines(include_str!("../../examples/gearbox-cover.toml")),
        1 => raw_text(),
    ]
}

#[test]
fn the_job_file_reader_answers_every_document() {
    fuzz("job file", job_file(), |text| {
        let _ = jobfile::read(text);
        let _ = jobfile::read_draft(text);
    });
}

const HMI_TYPES: &[&str] = &["start_run", "done", "problem", "abort", "heartbeat"];
const HMI_FIELDS: &[&str] = &[
    "operator",
    "job",
    "instruction_id",
    "retry",
    "note",
    "reason",
];
const ROBOT_TYPES: &[&str] = &[
    "hello",
    "accepted",
    "rejected",
    "feedback",
    "result",
    "heartbeat",
];
const ROBOT_FIELDS: &[&str] = &[
    "actor", "token", "goal_id", "reason", "progress", "status", "error", "message",
];

pub fn hmi_message() -> impl Strategy<Value = String> {
    prop_oneof![4 => json_message(HMI_TYPES, HMI_FIELDS), 1 => raw_text()]
}

pub fn robot_message() -> impl Strategy<Value = String> {
    prop_oneof![4 => json_message(ROBOT_TYPES, ROBOT_FIELDS), 1 => raw_text()]
}

#[test]
fn both_protocols_message_readers_answer_every_message() {
    fuzz("station message", hmi_message(), |text| {
        let _ = protocol::parse::<FromHmi>(text);
    });
    fuzz("robot message", robot_message(), |text| {
        let _ = protocol::parse::<FromRobot>(text);
    });
}

/// A small valid planner instance, the seed of the mutated ones.
const INSTANCE: &str = r#"{"agents":["panda","operator"],"nodes":[{"id":"box","parts":["casing","lid"]},{"id":"casing","parts":["casing"]},{"id":"lid","parts":["lid"]}],"root":"box","actions":[{"id":"close","output":"box","inputs":["casing","lid"],"cost":{"panda":4.0,"operator":null},"handover":{"operator":1.5}}],"release":{"panda":0.0}}"#;

#[test]
fn the_planner_instance_reader_answers_every_document() {
    let instances = prop_oneof![
        3 => mutated_json(INSTANCE),
        1 => json_message(&["agents"], &["agents", "nodes", "root", "actions", "release", "id", "parts", "output", "inputs", "cost", "handover"]),
        1 => raw_text(),
    ];
    // What `tandem plan` reads (straight from the text, each action resolved as it is
    // read) says what a parsed instance's validation says.
    fuzz("planner instance", instances, |text| {
        let read = Instance::problem_from_json(text).map(|p| format!("{p:?}"));
        match Instance::from_json(text) {
            Ok(instance) => {
                let validated = instance.validate().map(|p| format!("{p:?}"));
                assert_eq!(
                    read.map_err(|e| e.to_string()),
                    validated.map_err(|e| e.to_string())
                );
            }
            Err(_) => assert!(read.is_err(), "{text}"),
        }
    });
}

#[test]
fn the_flexhrc_reader_answers_every_graph_even_one_that_names_itself() {
    let graphs = (flexhrc_graph(), flexhrc_graph());
    fuzz("FlexHRC graph", graphs, |(graph, sub)| {
        let read = |name: &str| match name {
            "graph.txt" => Ok(graph.clone()),
            "sub.txt" => Ok(sub.clone()),
            other => Err(format!("no file {other}")),
        };
        let _ = flexhrc::import("graph.txt", &read);
    });
}

const CAPABILITY_SECTIONS: &[&str] = &["agent", "action"];
const CAPABILITY_KEYS: &[&str] = &[
    "id",
    "kind",
    "model",
    "base",
    "yaw",
    "skills",
    "endurance",
    "skill",
    "from",
    "position",
    "load",
    "time",
];

#[test]
fn the_capability_file_and_urdf_readers_answer_every_document() {
    let files = prop_oneof![
        2 => toml_file(&["x"], CAPABILITY_SECTIONS, CAPABILITY_KEYS),
        2 => mutated_lines(include_str!("../../examples/aluminium-structure.capabilities.toml")),
        1 => raw_text(),
    ];
    fuzz(
        "capability file",
        (files, urdf_document()),
        |(text, model)| {
            let _ = capability_file::read(text, |name| match name {
                "mine.urdf" => Ok(model.clone()),
                other => Err(format!("no file {other}")),
            });
        },
    );
    // The URDF reader is reached as a capability file reaches it: through an agent's model.
    let models = prop_oneof![
        3 => urdf_document(),
        1 => mutated_lines(include_str!("../../server/capability/models/panda.urdf")),
        1 => raw_text(),
    ];
    let agent =
        "[[agent]]\nid = \"arm\"\nkind = \"robot\"\nmodel = \"mine.urdf\"\nskills = [\"place\"]\n";
    fuzz("URDF", models, |model| {
        let _ = capability_file::read(agent, |_| Ok(model.clone()));
    });
}
