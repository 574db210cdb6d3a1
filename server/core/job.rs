//! The job model: a collaborative job as engineers define it (actors, tasks with precedence
//! formulas, recovery templates). Plain data; reading files lives in `jobfile`, the rules a
//! valid job obeys in `validate`.

use serde::{Deserialize, Serialize};

use super::precedence::Formula;
use super::serial::SerialRule;

/// One collaborative cycle: the tasks of one product assembled, and who may do them.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub name: String,
    pub description: Option<String>,
    pub actors: Vec<Actor>,
    /// In definition order: the order decides ties in the scheduler.
    pub tasks: Vec<Task>,
    pub recovery_tasks: Vec<RecoveryTemplate>,
    /// Whether each product gets a serial number before the first step (docs/plant.md).
    pub serial: SerialRule,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Actor {
    pub id: String,
    pub kind: ActorKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActorKind {
    Human,
    Robot,
}

impl ActorKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ActorKind::Human => "human",
            ActorKind::Robot => "robot",
        }
    }

    /// The kind a word names ("human" or "robot"); `None` for anything else.
    pub fn named(name: &str) -> Option<ActorKind> {
        [ActorKind::Human, ActorKind::Robot]
            .into_iter()
            .find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for ActorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    pub id: String,
    pub description: String,
    /// What the operator sees; `None` shows the description.
    pub instruction: Option<String>,
    /// An image shown with the instruction, a path under static/.
    pub image: Option<String>,
    pub actor: String,
    pub precedence: Formula,
    /// Minimum operator expertise level; ignored for robot tasks.
    pub level: u32,
    /// Nominal seconds.
    pub duration: f64,
    pub is_final: bool,
    /// Restorable tries before a failure counts as non-restorable.
    pub retries: u32,
    pub robot: Option<RobotCommand>,
    pub on_failure: OnFailure,
}

impl Task {
    /// A task with the defaults of the job file format.
    pub fn new(id: &str, description: &str, actor: &str) -> Task {
        Task {
            id: id.to_string(),
            description: description.to_string(),
            instruction: None,
            image: None,
            actor: actor.to_string(),
            precedence: Formula::True,
            level: 1,
            duration: 1.0,
            is_final: false,
            retries: 1,
            robot: None,
            on_failure: OnFailure::default(),
        }
    }

    /// The text the operator is shown.
    pub fn instruction_text(&self) -> &str {
        self.instruction.as_deref().unwrap_or(&self.description)
    }
}

/// The skill a robot runs for a task and its parameters, passed to the robot as JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotCommand {
    pub skill: String,
    #[serde(flatten)]
    pub params: serde_json::Map<String, serde_json::Value>,
}

/// Recovery templates a task names; `None` takes the defaults of docs/scheduling.md, recovery.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OnFailure {
    pub restore: Option<Vec<String>>,
    pub correct: Option<Vec<String>>,
}

/// A task template that recovery paths are made of.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveryTemplate {
    pub id: String,
    pub description: String,
    pub instruction: Option<String>,
    pub actor: String,
    pub duration: f64,
    pub robot: Option<RobotCommand>,
}

impl Job {
    pub fn actor(&self, id: &str) -> Option<&Actor> {
        self.actors.iter().find(|a| a.id == id)
    }

    pub fn task(&self, id: &str) -> Option<&Task> {
        self.tasks.iter().find(|t| t.id == id)
    }

    pub fn template(&self, id: &str) -> Option<&RecoveryTemplate> {
        self.recovery_tasks.iter().find(|t| t.id == id)
    }

    /// The first human actor: who gets the default recovery instructions.
    pub(crate) fn first_human(&self) -> Option<&Actor> {
        self.actors.iter().find(|a| a.kind == ActorKind::Human)
    }

    /// The highest level the job asks of an operator: of its human tasks (1 if none).
    pub(crate) fn top_level(&self) -> u32 {
        self.tasks
            .iter()
            .filter(|t| {
                self.actor(&t.actor)
                    .is_some_and(|a| a.kind == ActorKind::Human)
            })
            .map(|t| t.level)
            .max()
            .unwrap_or(1)
    }
}
