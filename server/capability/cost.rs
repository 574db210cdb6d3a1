//! The cost of each agent for each action (docs/capabilities.md, the indices) and the table an
//! engineer reviews: c(w, a) = bT T + bD |ln D| + bV |ln(1 - V)|, worked out along the
//! actions in their planned order, each going to its cheapest agent, whose fatigue carries
//! into its next action while the others rest for that action's time.

use serde::{Deserialize, Serialize};

use super::effort::{Endurance, Fatigue};
use super::kinematics::{Arm, static_torques};
use super::math::{Pose, Vec3};
use super::reach::{Asked, Reach, ReachCache};
use super::urdf::Model;

const GRAVITY: f64 = 9.81;

/// The taxonomy of assembly skills (docs/capabilities.md, the capability file; an agent has
/// a skill or lacks it, so the primitives each is made of play no part in the cost).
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

/// An entry's figures as the table shows them (the command line's and the page's).
pub struct Shown {
    /// "0" or "inf".
    pub complexity: &'static str,
    /// To two places.
    pub dexterity: String,
    /// To three places; None where V is not defined.
    pub effort: Option<String>,
    /// To three places, or "inf".
    pub cost: String,
}

impl Entry {
    pub fn shown(&self) -> Shown {
        Shown {
            complexity: if self.complexity == 0.0 { "0" } else { "inf" },
            dexterity: format!("{:.2}", self.dexterity),
            effort: self.effort.map(|v| format!("{v:.3}")),
            cost: if self.cost.is_finite() {
                format!("{:.3}", self.cost)
            } else {
                "inf".into()
            },
        }
    }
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

/// The cost table, allocating along the way, with as many threads as the machine has
/// cores for its reachability.
pub fn table(capabilities: &Capabilities, cache: &ReachCache) -> Table {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    table_on(capabilities, cache, cores)
}

/// The cost table, its reachability worked out on `threads` threads: all of it first
/// (nearly all the work, and the same whatever the order), then the fatigue along the
/// actions in their order.
pub fn table_on(capabilities: &Capabilities, cache: &ReachCache, threads: usize) -> Table {
    // Two places per action and agent: the action's position, and where the part is
    // fetched from (the position again when there is none, which is worked out once).
    let asked: Vec<Asked> = capabilities
        .actions
        .iter()
        .flat_map(|action| {
            let fetch = action.from.unwrap_or(action.position);
            capabilities.agents.iter().flat_map(move |agent| {
                [action.position, fetch].map(|place| (&agent.model, &agent.base, place))
            })
        })
        .collect();
    let reached = cache.reach_all(&asked, threads);
    let mut pairs = reached.chunks_exact(2);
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
            .zip(pairs.by_ref().take(capabilities.agents.len()))
            .map(|((agent, state), pair)| entry(agent, action, &pair[0], &pair[1], state))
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

/// An agent's indices for an action, from its reach at the action's position and where it
/// fetches the part; `fatigue` becomes the agent's fatigue had it done it.
fn entry(
    agent: &Agent,
    action: &Action,
    reach: &Reach,
    fetch: &Reach,
    fatigue: &mut Fatigue,
) -> Entry {
    let complexity = if agent.skills.contains(&action.skill) {
        0.0
    } else {
        f64::INFINITY
    };
    let dexterity = reach.dexterity.min(fetch.dexterity);
    if complexity.is_infinite() || dexterity == 0.0 {
        return Entry {
            complexity,
            dexterity,
            effort: None,
            cost: f64::INFINITY,
        };
    }
    // The load's weight at the tool, in the posture that holds it at the action's position.
    // Should the solver miss that one point while reaching the poses around it, the torque
    // is unknown and taken as none (the agent neither tires nor rests the more for it).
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
        // T is 0 here, so bT T adds nothing.
        cost: w.dexterity * dexterity.ln().abs() + w.effort * (1.0 - effort).ln().abs(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::file::{self, built_in, default_endurance};
    use crate::capability::urdf;

    fn panda(id: &str, skills: &[Skill]) -> Agent {
        Agent {
            id: id.into(),
            kind: AgentKind::Robot,
            skills: skills.to_vec(),
            model: urdf::read(built_in("panda").expect("built in")).expect("panda"),
            base: Pose::IDENTITY,
            endurance: default_endurance(AgentKind::Robot),
            weights: Weights::default(),
        }
    }

    fn hold(id: &str, position: Vec3, load: f64) -> Action {
        Action {
            id: id.into(),
            skill: Skill::Hold,
            position,
            from: None,
            load,
            time: 60.0,
        }
    }

    /// Agent `which` of the file at the limits and its first two actions.
    fn sample(which: usize) -> Capabilities {
        let text = crate::capability::generate::at_the_limits();
        let mut cell = file::read(&text, |name| Err(name.into())).expect("within the limits");
        cell.agents = vec![cell.agents.swap_remove(which)];
        cell.actions.truncate(2);
        cell
    }

    #[test]
    fn tables_worked_out_at_once_on_several_threads_and_one_cache_are_those_of_one_thread_alone() {
        let cells = [sample(1), sample(6)];
        let alone = cells
            .each_ref()
            .map(|cell| table_on(cell, &ReachCache::default(), 1));
        let shared = ReachCache::default();
        let together = std::thread::scope(|s| {
            cells
                .each_ref()
                .map(|cell| s.spawn(|| table_on(cell, &shared, 3)))
                .map(|worker| worker.join().expect("no panic"))
        });
        assert_eq!(together, alone);
        assert!(
            alone
                .iter()
                .all(|t| t.rows.iter().all(|r| r.agent.is_some()))
        );
    }

    #[test]
    fn fatigue_carries_over_so_the_next_heavy_hold_goes_to_the_rested_agent() {
        let capabilities = Capabilities {
            agents: vec![panda("a", &[Skill::Hold]), panda("b", &[Skill::Hold])],
            actions: (1..=3)
                .map(|i| hold(&format!("h{i}"), [0.5, 0.0, 0.3], 3.0))
                .collect(),
        };
        let table = table(&capabilities, &ReachCache::default());
        let agents: Vec<Option<usize>> = table.rows.iter().map(|r| r.agent).collect();
        assert_eq!(
            agents[..2],
            [Some(0), Some(1)],
            "the first of equals, then the rested one"
        );
        let first = &table.rows[0].entries;
        assert_eq!(
            first[0], first[1],
            "two identical agents cost the same when rested"
        );
        let tired = table.rows[1].entries[0].effort.expect("a can hold");
        assert!(
            tired > first[0].effort.expect("a can hold"),
            "a is more tired the second time"
        );
        assert!(table.rows[1].entries[0].cost > table.rows[1].entries[1].cost);
    }

    #[test]
    fn a_missing_skill_or_an_unreachable_place_costs_infinity() {
        let capabilities = Capabilities {
            agents: vec![
                panda("holder", &[Skill::Hold]),
                panda("driller", &[Skill::Drill]),
            ],
            actions: vec![
                hold("near", [0.5, 0.0, 0.3], 0.1),
                hold("far", [2.0, 0.0, 0.3], 0.1),
            ],
        };
        let table = table(&capabilities, &ReachCache::default());
        let near = &table.rows[0];
        assert_eq!(near.agent, Some(0));
        assert_eq!(near.entries[1].complexity, f64::INFINITY);
        assert_eq!(near.entries[1].cost, f64::INFINITY);
        assert_eq!(near.entries[1].effort, None);
        assert!(
            near.entries[1].dexterity > 0.5,
            "D is shown even without the skill"
        );
        let far = &table.rows[1];
        assert_eq!(far.agent, None, "nobody reaches two metres out");
        assert_eq!(far.entries[0].dexterity, 0.0);
        assert_eq!(far.entries[0].cost, f64::INFINITY);
    }

    #[test]
    fn the_weights_scale_each_term() {
        let mut heavy = panda("heavy", &[Skill::Hold]);
        heavy.weights = Weights {
            complexity: 1.0,
            dexterity: 2.0,
            effort: 3.0,
        };
        let capabilities = Capabilities {
            agents: vec![panda("plain", &[Skill::Hold]), heavy],
            actions: vec![hold("h", [0.5, 0.0, 0.3], 3.0)],
        };
        let table = table(&capabilities, &ReachCache::default());
        let [plain, heavy] = &table.rows[0].entries[..] else {
            panic!("two entries")
        };
        let d = plain.dexterity.ln().abs();
        let v = (1.0 - plain.effort.expect("holds")).ln().abs();
        assert!(d > 0.0 && v > 0.0);
        assert!((plain.cost - (d + v)).abs() < 1e-12);
        assert!((heavy.cost - (2.0 * d + 3.0 * v)).abs() < 1e-12);
    }
}
