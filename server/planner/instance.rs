//! The instance file (docs/planner.md, the instance file): its JSON model, written and
//! read, and the refusals validation gives (`view` validates). It owns no search.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::problem::Problem;
use super::view::InstanceView;

/// A planning problem as it travels in JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    pub agents: Vec<String>,
    pub nodes: Vec<NodeSpec>,
    pub root: String,
    pub actions: Vec<ActionSpec>,
    /// Time each named agent is busy until (`makespan` only); others are free at 0.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub release: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub id: String,
    pub parts: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpec {
    pub id: String,
    pub output: String,
    pub inputs: Vec<String>,
    /// Seconds per agent; `null` (or a missing agent) means it cannot do the action.
    pub cost: BTreeMap<String, Option<f64>>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub handover: BTreeMap<String, f64>,
}

#[derive(Debug, Error, PartialEq)]
pub enum InstanceError {
    #[error("not a valid instance file: {0}")]
    Json(String),
    #[error("the instance has no agents")]
    NoAgents,
    #[error("the instance has {0} agents; the planner handles at most 64")]
    TooManyAgents(usize),
    #[error("agent {0:?} is listed twice")]
    DuplicateAgent(String),
    #[error("node {0:?} is listed twice")]
    DuplicateNode(String),
    #[error("node {0:?} has no parts")]
    EmptyNode(String),
    #[error("action {0:?} is listed twice")]
    DuplicateAction(String),
    #[error("the root {0:?} is not a known node")]
    UnknownRoot(String),
    #[error("action {action:?} names unknown node {node:?}")]
    UnknownNode { action: String, node: String },
    #[error("action {action:?} names unknown agent {agent:?}")]
    UnknownAgent { action: String, agent: String },
    #[error("release time names unknown agent {0:?}")]
    UnknownReleaseAgent(String),
    #[error("action {action:?} produces atomic node {node:?}, which exists from the start")]
    AtomicOutput { action: String, node: String },
    #[error("action {0:?} has no inputs")]
    NoInputs(String),
    #[error("action {action:?} gives agent {agent:?} a negative time")]
    NegativeTime { action: String, agent: String },
    #[error(
        "action {action:?} gives agent {agent:?} a hand-over of 0 seconds; a hand-over takes time, leave it out if there is none"
    )]
    InstantHandover { action: String, agent: String },
    #[error("agent {0:?} has a negative release time")]
    NegativeRelease(String),
    #[error("node {0:?} is part of a cycle")]
    Cycle(String),
    #[error("there is no way to build the root {root:?} with finite cost: {culprit:?} {why}")]
    NoFiniteWay {
        root: String,
        /// The first subassembly, from the root down, that nothing can make.
        culprit: String,
        why: &'static str,
    },
}

impl Instance {
    pub fn from_json(text: &str) -> Result<Instance, InstanceError> {
        serde_json::from_str(text).map_err(|e| InstanceError::Json(e.to_string()))
    }

    pub fn to_json(&self) -> String {
        // Serializing plain strings, vectors and maps of numbers cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks the instance and builds the indexed problem the searches use.
    pub fn validate(&self) -> Result<Problem, InstanceError> {
        InstanceView::of(self).validate()
    }

    /// Reads and validates an instance file's text in one go, without an [`Instance`]
    /// between: what `tandem plan` does with a file of tens of thousands of actions.
    pub fn problem_from_json(text: &str) -> Result<Problem, InstanceError> {
        InstanceView::from_json(text)?.validate()
    }
}
