//! The cost of each agent for each action (capabilities.md section 3) and the table an
//! engineer reviews: c(w, a) = bT T + bD |ln D| + bV |ln(1 - V)|, worked out along the
//! actions in their planned order, each going to its cheapest agent, whose fatigue carries
//! into its next action while the others rest for that action's time.

use serde::{Deserialize, Serialize};

use super::effort::{Endurance, Fatigue};
use super::kinematics::{Arm, static_torques};
use super::math::{Pose, Vec3};
use super::reach::ReachCache;
use super::urdf::Model;

const GRAVITY: f64 = 9.81;

/// The taxonomy of assembly skills.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Skill {
    Align,
    Pickup,
    Insert,
    Slide,
    Retract,
    Transport,
    Place,
    ToolAction,
    Drill,
    Hold,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Primitive {
    Move,
    Grasp,
    ApplyForce,
}

impl Skill {
    pub fn primitives(self) -> &'static [Primitive] {
        use Primitive::*;
        match self {
            Skill::Align | Skill::Insert | Skill::Retract | Skill::Transport => &[Move],
            Skill::Pickup => &[Move, Grasp],
            Skill::Slide | Skill::ToolAction => &[Move, ApplyForce],
            Skill::Place => &[Grasp, Move],
            Skill::Drill => &[ApplyForce],
            Skill::Hold => &[Grasp, ApplyForce],
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AgentKind {
    Human,
    Robot,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Weights {
    pub complexity: f64,
    pub dexterity: f64,
    pub effort: f64,
}

impl Default for Weights {
    fn default() -> Weights {
        Weights {
            complexity: 1.0,
            dexterity: 1.0,
            effort: 1.0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Agent {
    pub id: String,
    pub kind: AgentKind,
    pub skills: Vec<Skill>,
    pub model: Model,
    /// Where the model's root stands in the cell.
    pub base: Pose,
    pub endurance: Endurance,
    pub weights: Weights,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Action {
    pub id: String,
    pub skill: Skill,
    /// Where it is done (cell frame, metres).
    pub position: Vec3,
    /// Where its part is taken from, for an action that fetches one: the agent must reach
    /// both, so D is the lesser of the two.
    pub from: Option<Vec3>,
    /// Kilograms carried or held.
    pub load: f64,
    /// Seconds, set by production.
    pub time: f64,
}

/// The agents of a cell and the actions of a job, in their planned order.
#[derive(Clone, Debug)]
pub struct Capabilities {
    pub agents: Vec<Agent>,
    pub actions: Vec<Action>,
}

/// One agent's indices for one action.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Entry {
    /// T: 0, or infinite when the agent lacks the skill.
    pub complexity: f64,
    /// D in [0, 1].
    pub dexterity: f64,
    /// V in [0, 1) after doing the action with the fatigue carried so far; None when the
    /// agent cannot do it at all (no skill, or out of reach).
    pub effort: Option<f64>,
    /// Infinite when the agent cannot do the action.
    pub cost: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub action: String,
    /// One per agent, in the agents' order.
    pub entries: Vec<Entry>,
    /// The cheapest agent (the first of equals); None when no agent can do the action.
    pub agent: Option<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    pub agents: Vec<String>,
    pub rows: Vec<Row>,
}

/// The cost table, allocating along the way.
pub fn table(capabilities: &Capabilities, cache: &mut ReachCache) -> Table {
    let mut fatigue: Vec<Fatigue> = capabilities
        .agents
        .iter()
        .map(|agent| Fatigue::rested(agent.model.chains.iter().map(|c| c.joints.len())))
        .collect();
    let mut rows = Vec::with_capacity(capabilities.actions.len());
    for action in &capabilities.actions {
        let mut after = fatigue.clone();
        let entries: Vec<Entry> = capabilities
            .agents
            .iter()
            .zip(&mut after)
            .map(|(agent, state)| entry(agent, action, state, cache))
            .collect();
        let agent = entries
            .iter()
            .enumerate()
            .filter(|(_, e)| e.cost.is_finite())
            .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
            .map(|(i, _)| i);
        for (i, (state, agent_spec)) in fatigue.iter_mut().zip(&capabilities.agents).enumerate() {
            if Some(i) == agent {
                *state = after[i].clone();
            } else {
                state.rest(&agent_spec.endurance, action.time);
            }
        }
        rows.push(Row {
            action: action.id.clone(),
            entries,
            agent,
        });
    }
    Table {
        agents: capabilities.agents.iter().map(|a| a.id.clone()).collect(),
        rows,
    }
}

/// An agent's indices for an action; `fatigue` becomes the agent's fatigue had it done it.
fn entry(agent: &Agent, action: &Action, fatigue: &mut Fatigue, cache: &mut ReachCache) -> Entry {
    let complexity = if agent.skills.contains(&action.skill) {
        0.0
    } else {
        f64::INFINITY
    };
    let reach = cache.reach(&agent.model, &agent.base, action.position);
    let dexterity = match action.from {
        Some(from) => reach
            .dexterity
            .min(cache.reach(&agent.model, &agent.base, from).dexterity),
        None => reach.dexterity,
    };
    if complexity.is_infinite() || dexterity == 0.0 {
        return Entry {
            complexity,
            dexterity,
            effort: None,
            cost: f64::INFINITY,
        };
    }
    // The load's weight at the tool, in the posture that holds it at the action's position.
    let torques = match &reach.posture {
        Some(q) => {
            let arm = Arm {
                chain: &agent.model.chains[reach.chain],
                base: agent.base,
            };
            static_torques(&arm.frames(q), [0.0, 0.0, -action.load * GRAVITY])
        }
        None => vec![0.0; agent.model.chains[reach.chain].joints.len()],
    };
    fatigue.work(&agent.endurance, reach.chain, &torques, action.time);
    let effort = fatigue.index(reach.chain);
    let w = agent.weights;
    Entry {
        complexity,
        dexterity,
        effort: Some(effort),
        cost: w.complexity * complexity
            + w.dexterity * dexterity.ln().abs()
            + w.effort * (1.0 - effort).ln().abs(),
    }
}
