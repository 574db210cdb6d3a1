//! The run simulator: a discrete-event simulation of a run through the same scheduler the
//! server uses. A task's result arrives at its dispatch time plus its expected duration
//! (nominal, or the scenario's logged timings); injected failures, leaves and returns come
//! from the scenario. An actor that leaves mid-task keeps working, as a robot driver does,
//! and has the server's grace period ([`Presence`]) to come back and report before the task
//! fails. Pure: it returns the trace, the caller prints it.

use std::collections::{BTreeMap, HashMap, VecDeque};

use serde::Serialize;

use super::fluency::Execution;
use super::job::{ActorKind, Job};
use super::policy::Policy;
use super::presence::Presence;
use super::recovery::{ErrorKind, RecoveryKind};
use super::replay::ready_at;
use super::scheduler::{Decision, Event, Run, RunError, Setup, Status};
use super::timings::Timings;

/// What to simulate.
#[derive(Debug, Clone, Default)]
pub struct Scenario {
    pub level: u32,
    /// Which ready task goes first.
    pub policy: Policy,
    /// How long tasks take; nominal durations unless given.
    pub timings: Timings,
    pub without: Vec<String>,
    /// Each entry fails the next attempt of that task; `None` lets escalation decide.
    pub failures: Vec<(String, Option<ErrorKind>)>,
    pub leaves: Vec<(String, f64)>,
    pub returns: Vec<(String, f64)>,
    /// Seconds an actor that left mid-task may take to come back before the task fails
    /// (restorable); 0 fails it as the actor leaves.
    pub grace: f64,
}

impl Scenario {
    /// How the simulated run starts.
    pub fn setup(&self) -> Setup {
        Setup {
            level: self.level,
            absent: self.without.clone(),
            policy: self.policy,
            timings: self.timings.clone(),
        }
    }
}

/// One line of the trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceEvent {
    pub t: f64,
    #[serde(flatten)]
    pub what: What,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "lowercase")]
pub enum What {
    Dispatch {
        task: String,
        actor: String,
    },
    Done {
        task: String,
        actor: String,
    },
    Failed {
        task: String,
        actor: String,
        error: ErrorKind,
    },
    Recovery {
        task: String,
        kind: RecoveryKind,
        inserted: Vec<String>,
    },
    Discard {
        tasks: Vec<String>,
    },
    Reinstate {
        tasks: Vec<String>,
    },
    Leave {
        actor: String,
    },
    Return {
        actor: String,
    },
    Blocked {
        reason: String,
    },
    /// Waiting for a supervisor, who never comes in a simulation.
    Held {
        task: String,
        reason: String,
    },
    Finished,
    Aborted {
        reason: String,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    Finished,
    Blocked(String),
    /// Waiting for a supervisor on a task, for a reason.
    Held {
        task: String,
        reason: String,
    },
}

#[derive(Debug, Clone)]
pub struct Outcome {
    pub trace: Vec<TraceEvent>,
    pub ending: Ending,
    /// Every task execution, for the fluency metrics.
    pub executions: Vec<Execution>,
    /// The run at its end, for its tasks and actors.
    pub run: Run,
}

/// Events waiting on the clock. Ties: results first, then leaves, then returns.
#[derive(Debug, Clone)]
enum Pending {
    Result {
        attempt: u64,
        task: String,
        actor: String,
        fails: Option<Option<ErrorKind>>,
    },
    Leave(String),
    Return(String),
}

/// A safety net against a job that fails forever; real runs stay far below.
const MAX_EVENTS: usize = 100_000;

pub fn simulate(job: &Job, scenario: &Scenario) -> Result<Outcome, RunError> {
    let (run, first) = Run::start_with(job, scenario.setup())?;
    let mut sim = Sim {
        run,
        now: 0.0,
        trace: Vec::new(),
        queue: BTreeMap::new(),
        seq: 0,
        attempts: HashMap::new(),
        failures: HashMap::new(),
        started: HashMap::new(),
        ended: HashMap::new(),
        returned: HashMap::new(),
        executions: Vec::new(),
        presence: Presence::new(scenario.grace),
        held: HashMap::new(),
    };
    for (task, kind) in &scenario.failures {
        sim.failures
            .entry(task.clone())
            .or_default()
            .push_back(*kind);
    }
    for (actor, at) in &scenario.leaves {
        sim.schedule(*at, Pending::Leave(actor.clone()));
    }
    for (actor, at) in &scenario.returns {
        sim.schedule(*at, Pending::Return(actor.clone()));
    }
    sim.apply(first);
    let mut handled = 0;
    loop {
        let next = sim.queue.first_key_value().map(|((at, _, _), _)| at.0);
        // A grace that ends goes before what else happens at that moment, so a grace of 0
        // fails the task as its actor leaves.
        let lapse = sim
            .presence
            .poll_timeout()
            .filter(|due| next.is_none_or(|next| *due <= next));
        let Some(at) = lapse.or(next) else { break };
        handled += 1;
        if handled > MAX_EVENTS || matches!(sim.run.status(), Status::Finished) {
            break;
        }
        sim.now = at;
        sim.run.set_clock(at);
        if lapse.is_some() {
            sim.lapse()?;
        } else if let Some((_, pending)) = sim.queue.pop_first() {
            sim.step(pending)?;
        }
    }
    let ending = match sim.run.status() {
        Status::Finished => Ending::Finished,
        Status::Blocked(reason) => Ending::Blocked(reason.clone()),
        Status::Held { task, reason } => Ending::Held {
            task: task.clone(),
            reason: reason.clone(),
        },
        _ => Ending::Blocked("the run stopped with nothing left to wait for".to_string()),
    };
    Ok(Outcome {
        executions: sim.executions,
        trace: sim.trace,
        ending,
        run: sim.run,
    })
}

/// A time that orders totally (simulated times are finite).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Time(f64);
impl Eq for Time {}
impl PartialOrd for Time {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Time {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

struct Sim {
    run: Run,
    now: f64,
    trace: Vec<TraceEvent>,
    queue: BTreeMap<(Time, u8, u64), Pending>,
    seq: u64,
    /// The current attempt of each running task: results of older attempts are stale.
    attempts: HashMap<String, u64>,
    failures: HashMap<String, VecDeque<Option<ErrorKind>>>,
    /// Start and ready time of each running task; end time of each done task.
    started: HashMap<String, (f64, f64)>,
    ended: HashMap<String, f64>,
    /// When each actor that left came back.
    returned: HashMap<String, f64>,
    executions: Vec<Execution>,
    /// The grace of actors away with a task running.
    presence: Presence,
    /// A result an actor away could not report yet, by actor: it reports when it is back.
    held: HashMap<String, Pending>,
}

impl Sim {
    /// Logs the execution of a task that has just ended.
    fn executed(&mut self, task: &str, actor: &str, failed: bool) {
        let Some((start, ready)) = self.started.remove(task) else {
            return;
        };
        if !failed {
            self.ended.insert(task.to_string(), self.now);
        }
        let kind = self
            .run
            .actors()
            .iter()
            .find(|a| a.actor.id == actor)
            .map_or(ActorKind::Human, |a| a.actor.kind);
        self.executions.push(Execution {
            task: task.to_string(),
            actor: actor.to_string(),
            kind,
            start,
            end: self.now,
            ready,
            available: self.returned.get(actor).copied().unwrap_or(0.0).min(start),
            failed,
        });
    }

    fn schedule(&mut self, at: f64, pending: Pending) {
        let class = match pending {
            Pending::Result { .. } => 0,
            Pending::Leave(_) => 1,
            Pending::Return(_) => 2,
        };
        self.seq += 1;
        self.queue.insert((Time(at), class, self.seq), pending);
    }

    fn log(&mut self, what: What) {
        self.trace.push(TraceEvent { t: self.now, what });
    }

    /// The run handles an event, and the grace periods follow it.
    fn handle(&mut self, event: Event) -> Result<Vec<Decision>, RunError> {
        let decisions = self.run.handle(event.clone())?;
        self.presence.observe(&self.run, &event, self.now);
        Ok(decisions)
    }

    fn step(&mut self, pending: Pending) -> Result<(), RunError> {
        match pending {
            Pending::Result {
                attempt,
                task,
                actor,
                fails,
            } => {
                if self.attempts.get(&task) != Some(&attempt) {
                    return Ok(()); // its actor left and did not come back in time
                }
                let away = self
                    .run
                    .actors()
                    .iter()
                    .any(|a| a.actor.id == actor && !a.available);
                if away {
                    let result = Pending::Result {
                        attempt,
                        task,
                        actor: actor.clone(),
                        fails,
                    };
                    self.held.insert(actor, result);
                    return Ok(());
                }
                self.attempts.remove(&task);
                self.result(task, actor, fails)
            }
            Pending::Leave(actor) => {
                self.log(What::Leave {
                    actor: actor.clone(),
                });
                let decisions = self.handle(Event::ActorLeft { actor })?;
                self.apply(decisions);
                Ok(())
            }
            Pending::Return(actor) => {
                self.log(What::Return {
                    actor: actor.clone(),
                });
                self.returned.insert(actor.clone(), self.now);
                let decisions = self.handle(Event::ActorJoined {
                    actor: actor.clone(),
                })?;
                self.apply(decisions);
                // Back in time: the result it kept comes now.
                match self.held.remove(&actor) {
                    Some(result) => self.step(result),
                    None => Ok(()),
                }
            }
        }
    }

    /// The actors whose grace has ended lose their task: a restorable failure.
    fn lapse(&mut self) -> Result<(), RunError> {
        for lapse in self.presence.handle_timeout(&self.run, self.now) {
            self.attempts.remove(&lapse.task);
            self.held.remove(&lapse.actor);
            self.result(lapse.task, lapse.actor, Some(Some(ErrorKind::Restorable)))?;
        }
        Ok(())
    }

    fn result(
        &mut self,
        task: String,
        actor: String,
        fails: Option<Option<ErrorKind>>,
    ) -> Result<(), RunError> {
        let decisions = match fails {
            None => {
                self.executed(&task, &actor, false);
                self.log(What::Done {
                    task: task.clone(),
                    actor,
                });
                self.handle(Event::Done { task })?
            }
            Some(error) => {
                self.executed(&task, &actor, true);
                let decisions = self.handle(Event::Failed {
                    task: task.clone(),
                    error,
                })?;
                let error = decisions
                    .iter()
                    .find_map(|d| match d {
                        Decision::Recovery { kind, .. } => Some(kind.error()),
                        _ => None,
                    })
                    // Held for a supervisor: no path says the kind; the report does.
                    .unwrap_or(error.unwrap_or(ErrorKind::Restorable));
                self.log(What::Failed { task, actor, error });
                decisions
            }
        };
        self.apply(decisions);
        Ok(())
    }

    fn apply(&mut self, decisions: Vec<Decision>) {
        for decision in decisions {
            let what = match decision {
                Decision::Dispatch { task, actor } => {
                    let duration = self
                        .run
                        .task(&task)
                        .map_or(0.0, |t| self.run.timings().of(&t.task));
                    let ready = ready_at(
                        &self.run,
                        &task,
                        &|id| self.ended.get(id).copied(),
                        self.now,
                    );
                    self.started.insert(task.clone(), (self.now, ready));
                    let fails = self.failures.get_mut(&task).and_then(VecDeque::pop_front);
                    self.seq += 1;
                    let attempt = self.seq;
                    self.attempts.insert(task.clone(), attempt);
                    let result = Pending::Result {
                        attempt,
                        task: task.clone(),
                        actor: actor.clone(),
                        fails,
                    };
                    self.schedule(self.now + duration, result);
                    What::Dispatch { task, actor }
                }
                other => What::from(other),
            };
            self.log(what);
        }
    }
}

impl From<Decision> for What {
    /// The trace line of a decision.
    fn from(decision: Decision) -> What {
        match decision {
            Decision::Dispatch { task, actor } => What::Dispatch { task, actor },
            Decision::Discard { tasks } => What::Discard { tasks },
            Decision::Reinstate { tasks } => What::Reinstate { tasks },
            Decision::Recovery {
                task,
                kind,
                inserted,
            } => What::Recovery {
                task,
                kind,
                inserted,
            },
            Decision::Blocked { reason } => What::Blocked { reason },
            Decision::Held { task, reason } => What::Held { task, reason },
            Decision::Finished => What::Finished,
            Decision::Aborted { reason } => What::Aborted { reason },
        }
    }
}
