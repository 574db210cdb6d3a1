//! A plan: which agent does which action when, and the one implementation of "is this plan
//! valid" and "what does it cost" under each objective, shared by the searches, the command
//! line and the tests. It owns no search.

use std::collections::BTreeMap;

use serde::Serialize;
use thiserror::Error;

use super::Objective;
use super::assignment::Assignment;
use super::problem::Problem;

/// One agent busy with one action over `[start, end]`. A hand-over is its own entry:
/// the helping agent, busy from the action's start for the hand-over's length.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub action: usize,
    pub agent: usize,
    pub start: f64,
    pub end: f64,
    /// For a hand-over entry: the agent the part is handed to, who then does the action.
    pub hands_to: Option<usize>,
}

/// A plan, entries ordered by start time then action.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    pub entries: Vec<Entry>,
}

#[derive(Debug, Error, PartialEq)]
pub enum PlanError {
    #[error("the plan never builds the root {0:?}")]
    RootMissing(String),
    #[error("subassembly {0:?} is built more than once")]
    BuiltTwice(String),
    #[error("action {action:?} uses {input:?}, which is never built")]
    InputMissing { action: String, input: String },
    #[error("action {action:?} starts before its input {input:?} is finished")]
    InputLate { action: String, input: String },
    #[error("agent {agent:?} does {first:?} and {second:?} at once")]
    Overlap {
        agent: String,
        first: String,
        second: String,
    },
    #[error("agent {agent:?} starts {action:?} before its release time")]
    BeforeRelease { agent: String, action: String },
    #[error("agent {agent:?} cannot do action {action:?}, or not for that long")]
    WrongTime { agent: String, action: String },
    #[error("action {0:?} lacks the hand-over its agent needs, or has a wrong one")]
    HandOver(String),
}

/// JSON face of an entry, as `tandem plan` prints it.
#[derive(Serialize)]
pub struct EntryJson<'a> {
    pub action: &'a str,
    pub agent: &'a str,
    pub start: f64,
    pub end: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hands_to: Option<&'a str>,
}

impl Plan {
    /// Adds an assignment started at `start`: the doer's entry and, with a hand-over, the
    /// helper's. Returns how long the doer is busy (0 if it cannot do the action).
    pub fn push_action(&mut self, problem: &Problem, assignment: Assignment, start: f64) -> f64 {
        let (action, agent) = (assignment.action as usize, usize::from(assignment.agent));
        let Some(effort) = problem.effort(action, agent) else {
            return 0.0;
        };
        let end = start + effort.duration;
        self.entries.push(Entry {
            action,
            agent,
            start,
            end,
            hands_to: None,
        });
        if let (Some(helper), Some(len)) = (assignment.helper, effort.handover) {
            let helper = usize::from(helper);
            let end = start + len;
            self.entries.push(Entry {
                action,
                agent: helper,
                start,
                end,
                hands_to: Some(agent),
            });
        }
        effort.duration
    }

    /// Sorts entries into the canonical order: start, then action, doer before helper.
    pub fn sorted(mut self) -> Plan {
        self.entries.sort_by(|a, b| {
            a.start
                .total_cmp(&b.start)
                .then(a.action.cmp(&b.action))
                .then(a.hands_to.is_some().cmp(&b.hands_to.is_some()))
                .then(a.agent.cmp(&b.agent))
        });
        self
    }

    pub fn to_json<'a>(&'a self, problem: &'a Problem) -> Vec<EntryJson<'a>> {
        self.entries
            .iter()
            .map(|e| EntryJson {
                action: &problem.actions[e.action].id,
                agent: &problem.agents[e.agent],
                start: e.start,
                end: e.end,
                hands_to: e.hands_to.map(|w| problem.agents[w].as_str()),
            })
            .collect()
    }

    /// The plan's cost: `makespan` the last end; `total` the agent-seconds of all entries;
    /// `step-max` the sum over steps (entries sharing a start time) of their longest entry.
    pub fn cost(&self, objective: Objective) -> f64 {
        // Folds from 0.0: std's sum of no floats is -0.0, which an empty plan would print.
        match objective {
            Objective::Makespan => self.entries.iter().map(|e| e.end).fold(0.0, f64::max),
            Objective::Total => self
                .entries
                .iter()
                .map(|e| e.end - e.start)
                .fold(0.0, |a, b| a + b),
            Objective::StepMax => {
                let mut steps: BTreeMap<u64, f64> = BTreeMap::new();
                for e in &self.entries {
                    let longest = steps.entry(e.start.to_bits()).or_insert(0.0);
                    *longest = longest.max(e.end - e.start);
                }
                steps.values().fold(0.0, |a, b| a + b)
            }
        }
    }

    /// Checks the plan against the problem: the root built, each subassembly at most once,
    /// inputs finished before use, times matching the agents' costs and hand-overs, no
    /// agent doing two things at once, and no agent starting before its release.
    /// Release times bind only under `makespan`, whose clock is the cell's.
    pub fn check(&self, problem: &Problem, objective: Objective) -> Result<(), PlanError> {
        let name = |a: usize| problem.actions[a].id.clone();
        let node = |v: usize| problem.subassemblies[v].id.clone();
        let mut finished: Vec<Option<f64>> = vec![None; problem.subassemblies.len()];
        let doers: Vec<&Entry> = self
            .entries
            .iter()
            .filter(|e| e.hands_to.is_none())
            .collect();
        for e in &doers {
            let out = problem.actions[e.action].output;
            if finished[out].replace(e.end).is_some() {
                return Err(PlanError::BuiltTwice(node(out)));
            }
        }
        if finished[problem.root].is_none() {
            return Err(PlanError::RootMissing(node(problem.root)));
        }
        for e in &doers {
            let effort = problem
                .effort(e.action, e.agent)
                .filter(|eff| (e.end - e.start - eff.duration).abs() < 1e-9)
                .ok_or_else(|| PlanError::WrongTime {
                    agent: problem.agents[e.agent].clone(),
                    action: name(e.action),
                })?;
            let helpers = self
                .entries
                .iter()
                .filter(|h| h.action == e.action && h.hands_to == Some(e.agent))
                .collect::<Vec<_>>();
            let handover_ok = match (effort.handover, helpers.as_slice()) {
                (None, []) => true,
                (Some(len), [h]) => {
                    h.agent != e.agent && h.start == e.start && (h.end - h.start - len).abs() < 1e-9
                }
                _ => false,
            };
            if !handover_ok {
                return Err(PlanError::HandOver(name(e.action)));
            }
            for &input in &problem.actions[e.action].inputs {
                if problem.is_atomic(input) {
                    continue;
                }
                match finished[input] {
                    None => {
                        return Err(PlanError::InputMissing {
                            action: name(e.action),
                            input: node(input),
                        });
                    }
                    Some(end) if end > e.start + 1e-9 => {
                        return Err(PlanError::InputLate {
                            action: name(e.action),
                            input: node(input),
                        });
                    }
                    Some(_) => {}
                }
            }
        }
        if self.entries.iter().any(|h| {
            h.hands_to
                .is_some_and(|to| !doers.iter().any(|d| d.action == h.action && d.agent == to))
        }) {
            let stray = self.entries.iter().find(|h| h.hands_to.is_some());
            return Err(PlanError::HandOver(
                stray.map(|h| name(h.action)).unwrap_or_default(),
            ));
        }
        self.check_agents(problem, objective == Objective::Makespan)
    }

    fn check_agents(&self, problem: &Problem, release: bool) -> Result<(), PlanError> {
        for (w, agent) in problem.agents.iter().enumerate() {
            let mut busy: Vec<&Entry> = self.entries.iter().filter(|e| e.agent == w).collect();
            // By start, then end: an action of cost 0 may end the instant the next starts.
            busy.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.end.total_cmp(&b.end)));
            let released = |e: &&&Entry| !release || e.start + 1e-9 >= problem.release[w];
            if let Some(first) = busy.first().filter(|e| !released(e)) {
                return Err(PlanError::BeforeRelease {
                    agent: agent.clone(),
                    action: problem.actions[first.action].id.clone(),
                });
            }
            for pair in busy.windows(2) {
                if pair[1].start + 1e-9 < pair[0].end {
                    return Err(PlanError::Overlap {
                        agent: agent.clone(),
                        first: problem.actions[pair[0].action].id.clone(),
                        second: problem.actions[pair[1].action].id.clone(),
                    });
                }
            }
        }
        Ok(())
    }
}
