//! The online scheduler (docs/scheduling.md: the loop, the level rule): a run's state, and
//! what it decides on each event. Deterministic: the same job, start and events give the
//! same decisions, so a run can be rebuilt by replaying its log.

use std::collections::HashMap;
use std::sync::Arc;

use thiserror::Error;

use super::analysis;
use super::graph::{Graph, TaskIx};
use super::hold::{self, Resume};
use super::job::{Actor, ActorKind, Job, RecoveryTemplate, Task};
use super::policy::{self, Policy, Situation};
use super::readiness::Readiness;
use super::recovery::{self, ErrorKind, RecoveryKind};
use super::timings::Timings;
use super::ways::{Class, Ways};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskState {
    Pending,
    Running,
    Done,
    Failed,
    Discarded,
}

/// A task as the run knows it: the job's task (or an inserted recovery task) and its state.
/// The task is shared: a run is cloned at every event (`cell::live`), its tasks' texts need
/// not be; a recovery that changes one (`recovery`) changes its own copy.
#[derive(Debug, Clone)]
pub struct RunTask {
    pub task: Arc<Task>,
    pub state: TaskState,
    /// The actor running it, while it runs.
    pub actor: Option<String>,
    pub failures: u32,
    /// For an inserted recovery task: the failed task and the kind of path.
    pub recovery_of: Option<(String, RecoveryKind)>,
}

#[derive(Debug, Clone)]
pub struct ActorState {
    pub actor: Actor,
    pub available: bool,
    /// The task it is running.
    pub busy: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    Running,
    Blocked(String),
    /// Waiting for a supervisor to resume `task` (core::hold), for `reason`.
    Held {
        task: String,
        reason: String,
    },
    Finished,
    Aborted(String),
}

/// Something that happened in the cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    Done {
        task: String,
    },
    Failed {
        task: String,
        error: Option<ErrorKind>,
    },
    ActorLeft {
        actor: String,
    },
    ActorJoined {
        actor: String,
    },
    LevelChanged {
        level: u32,
    },
    Abort {
        reason: String,
    },
    /// A supervisor resumes the run held on `task`.
    Resume {
        task: String,
        how: Resume,
    },
}

/// What the scheduler decided; the shell persists it and tells the actors.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    Dispatch {
        task: String,
        actor: String,
    },
    Discard {
        tasks: Vec<String>,
    },
    /// Discarded tasks brought back because the chosen path can no longer finish.
    Reinstate {
        tasks: Vec<String>,
    },
    Recovery {
        task: String,
        kind: RecoveryKind,
        inserted: Vec<String>,
    },
    Blocked {
        reason: String,
    },
    /// The run waits for a supervisor to resume `task`.
    Held {
        task: String,
        reason: String,
    },
    Finished,
    Aborted {
        reason: String,
    },
}

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum RunError {
    #[error("unknown task '{0}'")]
    UnknownTask(String),
    #[error("unknown actor '{0}'")]
    UnknownActor(String),
    #[error("task '{0}' is not running")]
    NotRunning(String),
    #[error("the run has ended")]
    Ended,
    #[error("the run is not waiting for a supervisor on '{0}'")]
    NotHeld(String),
}

/// How a run starts: the operator's level, the actors away, how ready tasks are picked and
/// how long tasks are expected to take.
#[derive(Debug, Clone, Default)]
pub struct Setup {
    pub level: u32,
    pub absent: Vec<String>,
    pub policy: Policy,
    pub timings: Timings,
}

#[derive(Debug, Clone)]
pub struct Run {
    tasks: Vec<RunTask>,
    actors: Vec<ActorState>,
    level: u32,
    templates: Vec<RecoveryTemplate>,
    operator: Option<String>,
    status: Status,
    /// Shared, so a decision can hold ways over it while it changes the run.
    graph: Arc<Graph>,
    /// The tasks' precedences as written, to see which may start.
    readiness: Readiness,
    equivalents: Vec<Vec<TaskIx>>,
    index: HashMap<String, TaskIx>,
    policy: Policy,
    /// How long tasks are expected to take; only the `Fastest` policy reads it.
    timings: Timings,
    /// Seconds on the shell's clock, as last told; only the `Fastest` policy reads it.
    clock: f64,
    /// When each running task started, on that clock.
    started: HashMap<String, f64>,
}

impl Run {
    /// Starts a run of a valid job for an operator at `level`, with `absent` actors away.
    pub fn start(
        job: &Job,
        level: u32,
        absent: &[String],
    ) -> Result<(Run, Vec<Decision>), RunError> {
        Run::start_with(
            job,
            Setup {
                level,
                absent: absent.to_vec(),
                ..Setup::default()
            },
        )
    }

    /// Starts a run as `setup` says.
    pub fn start_with(job: &Job, setup: Setup) -> Result<(Run, Vec<Decision>), RunError> {
        let Setup {
            level,
            absent,
            policy,
            timings,
        } = setup;
        if let Some(unknown) = absent.iter().find(|a| job.actor(a).is_none()) {
            return Err(RunError::UnknownActor(unknown.clone()));
        }
        let tasks = job
            .tasks
            .iter()
            .map(|task| RunTask {
                task: Arc::new(task.clone()),
                state: TaskState::Pending,
                actor: None,
                failures: 0,
                recovery_of: None,
            })
            .collect();
        let actors = job
            .actors
            .iter()
            .map(|actor| ActorState {
                actor: actor.clone(),
                available: !absent.contains(&actor.id),
                busy: None,
            })
            .collect();
        let mut run = Run {
            tasks,
            actors,
            level,
            templates: job.recovery_tasks.clone(),
            operator: job.first_human().map(|a| a.id.clone()),
            status: Status::Running,
            graph: Arc::new(Graph::build(&[], &[], &[])),
            readiness: Readiness::default(),
            equivalents: Vec::new(),
            index: HashMap::new(),
            policy,
            timings,
            clock: 0.0,
            started: HashMap::new(),
        };
        run.rebuild();
        let mut out = Vec::new();
        run.decide(&mut out);
        Ok((run, out))
    }

    pub fn tasks(&self) -> &[RunTask] {
        &self.tasks
    }

    pub fn actors(&self) -> &[ActorState] {
        &self.actors
    }

    pub fn status(&self) -> &Status {
        &self.status
    }

    pub fn policy(&self) -> Policy {
        self.policy
    }

    pub fn timings(&self) -> &Timings {
        &self.timings
    }

    pub fn level(&self) -> u32 {
        self.level
    }

    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    pub fn task(&self, id: &str) -> Option<&RunTask> {
        self.index.get(id).map(|&t| &self.tasks[t])
    }

    /// The equivalent tasks of a task (docs/scheduling.md, the job and its actors).
    pub fn equivalents_of(&self, id: &str) -> Vec<&str> {
        self.index.get(id).map_or_else(Vec::new, |&t| {
            self.equivalents[t]
                .iter()
                .map(|&e| self.tasks[e].task.id.as_str())
                .collect()
        })
    }

    /// Whether some way of finishing is left with who is here now (discarded work may
    /// come back); the start form asks it of a run started without a robot.
    pub fn can_finish(&self) -> bool {
        let classes = self.classes(true, true);
        Ways::new(&self.graph, &classes).needed().is_some()
    }

    /// How many tasks the way being followed still needs, the running ones included: one
    /// way with who is here now, else (blocked) one of the job's structure. The station's
    /// "step n of m" counts the tasks done and these.
    pub fn steps_left(&self) -> usize {
        [(true, false), (false, true)]
            .into_iter()
            .find_map(|(feasible, with_discarded)| {
                let classes = self.classes(feasible, with_discarded);
                Ways::new(&self.graph, &classes).one_way()
            })
            .map_or(0, |way| way.len())
    }

    /// The robots of `job` it cannot be finished without (at any level).
    pub fn robots_needed(job: &Job) -> Vec<String> {
        let top = job.top_level();
        job.actors
            .iter()
            .filter(|a| a.kind == ActorKind::Robot)
            .filter(|a| {
                Run::start(job, top, std::slice::from_ref(&a.id))
                    .is_ok_and(|(run, _)| !run.can_finish())
            })
            .map(|a| a.id.clone())
            .collect()
    }

    /// Handles one event and returns the decisions it leads to.
    pub fn handle(&mut self, event: Event) -> Result<Vec<Decision>, RunError> {
        if matches!(self.status, Status::Finished | Status::Aborted(_)) {
            return Err(RunError::Ended);
        }
        let mut out = Vec::new();
        match event {
            Event::Done { task } => {
                let t = self.running(&task)?;
                self.free(t);
                self.tasks[t].state = TaskState::Done;
                if self.tasks[t].task.is_final {
                    self.status = Status::Finished;
                    out.push(Decision::Finished);
                    return Ok(out);
                }
            }
            Event::Failed { task, error } => {
                let t = self.running(&task)?;
                self.free(t);
                self.tasks[t].failures += 1;
                let rt = &self.tasks[t];
                let kind =
                    if error == Some(ErrorKind::NonRestorable) || rt.failures > rt.task.retries {
                        RecoveryKind::Correct
                    } else {
                        RecoveryKind::Restore
                    };
                if hold::holds(rt, kind, &self.actors) {
                    let reason = hold::reason(rt, &self.tasks);
                    self.tasks[t].state = TaskState::Pending;
                    self.status = Status::Held {
                        task: task.clone(),
                        reason: reason.clone(),
                    };
                    out.push(Decision::Held { task, reason });
                    return Ok(out);
                }
                let inserted = recovery::insert(
                    &mut self.tasks,
                    t,
                    kind,
                    &self.templates,
                    self.operator.as_deref(),
                    &self.actors,
                );
                self.rebuild();
                out.push(Decision::Recovery {
                    task,
                    kind,
                    inserted,
                });
            }
            Event::ActorLeft { actor } => self.actor_mut(&actor)?.available = false,
            Event::ActorJoined { actor } => self.actor_mut(&actor)?.available = true,
            Event::LevelChanged { level } => self.level = level,
            Event::Abort { reason } => {
                self.status = Status::Aborted(reason.clone());
                out.push(Decision::Aborted { reason });
                return Ok(out);
            }
            Event::Resume { task, how } => {
                let held = matches!(&self.status, Status::Held { task: h, .. } if *h == task);
                let t = match self.index.get(&task) {
                    Some(&t) if held => t,
                    _ => return Err(RunError::NotHeld(task)),
                };
                self.status = Status::Running;
                if let Resume::DoneByHand { .. } = how {
                    self.tasks[t].state = TaskState::Done;
                    if self.tasks[t].task.is_final {
                        self.status = Status::Finished;
                        out.push(Decision::Finished);
                        return Ok(out);
                    }
                }
            }
        }
        self.decide(&mut out);
        Ok(out)
    }

    fn running(&self, id: &str) -> Result<TaskIx, RunError> {
        let &t = self
            .index
            .get(id)
            .ok_or_else(|| RunError::UnknownTask(id.to_string()))?;
        if self.tasks[t].state != TaskState::Running {
            return Err(RunError::NotRunning(id.to_string()));
        }
        Ok(t)
    }

    fn actor_mut(&mut self, id: &str) -> Result<&mut ActorState, RunError> {
        self.actors
            .iter_mut()
            .find(|a| a.actor.id == id)
            .ok_or_else(|| RunError::UnknownActor(id.to_string()))
    }

    fn free(&mut self, t: TaskIx) {
        if let Some(actor) = self.tasks[t].actor.take() {
            if let Some(a) = self.actors.iter_mut().find(|a| a.actor.id == actor) {
                a.busy = None;
            }
        }
    }

    fn rebuild(&mut self) {
        let ids: Vec<&str> = self.tasks.iter().map(|t| t.task.id.as_str()).collect();
        let formulas: Vec<_> = self.tasks.iter().map(|t| &t.task.precedence).collect();
        let finals: Vec<bool> = self.tasks.iter().map(|t| t.task.is_final).collect();
        self.graph = Arc::new(Graph::build(&ids, &formulas, &finals));
        self.equivalents = analysis::equivalents(&analysis::or_points(&self.graph), ids.len());
        self.index = ids
            .iter()
            .enumerate()
            .map(|(i, id)| (id.to_string(), i))
            .collect();
        self.readiness = Readiness::new(formulas, &self.index);
    }

    fn actor_state(&self, id: &str) -> Option<&ActorState> {
        self.actors.iter().find(|a| a.actor.id == id)
    }

    /// May this task be done now, by who is here and at this level?
    fn doable(&self, t: TaskIx) -> bool {
        let task = &self.tasks[t].task;
        self.actor_state(&task.actor).is_some_and(|a| {
            a.available && (a.actor.kind == ActorKind::Robot || task.level <= self.level)
        })
    }

    /// The classes the ways search sees. `feasible`: only what can be done now counts;
    /// otherwise the job's structure alone. `with_discarded`: discarded tasks may come back.
    fn classes(&self, feasible: bool, with_discarded: bool) -> Vec<Class> {
        (0..self.tasks.len())
            .map(|t| match self.tasks[t].state {
                TaskState::Done => Class::Done,
                TaskState::Running => Class::Running,
                TaskState::Failed => Class::Closed,
                TaskState::Discarded if !with_discarded => Class::Closed,
                TaskState::Pending | TaskState::Discarded => {
                    if !feasible || self.doable(t) {
                        Class::Open
                    } else {
                        Class::Closed
                    }
                }
            })
            .collect()
    }

    fn ready(&self, t: TaskIx) -> bool {
        self.readiness
            .ready(t, &|p| self.tasks[p].state == TaskState::Done)
    }

    /// The level rule: a human task waits while an equivalent task that suits this operator
    /// better (a higher level they have) is still on a way of finishing.
    fn level_allows(&self, t: TaskIx, ways: &Ways) -> bool {
        let task = &self.tasks[t].task;
        let human = |e: TaskIx| {
            self.actor_state(&self.tasks[e].task.actor)
                .is_some_and(|a| a.actor.kind == ActorKind::Human)
        };
        if !human(t) {
            return true;
        }
        task.level <= self.level
            && !self.equivalents[t].iter().any(|&e| {
                let other = &self.tasks[e].task;
                human(e)
                    && other.level > task.level
                    && other.level <= self.level
                    && ways.compatible(e)
            })
    }

    /// The scheduling loop: dispatch in definition order until nothing more can start.
    fn decide(&mut self, out: &mut Vec<Decision>) {
        if matches!(self.status, Status::Held { .. }) {
            return; // nothing new starts until a supervisor resumes the run
        }
        // Within one decision work only starts or is discarded until something comes back,
        // so a task no way can take beside the running ones stays so: one the exact check
        // answered no for (no way, or its budget ran out) is not searched for again at each
        // dispatch (on a dense job such a search costs milliseconds).
        let mut refused = vec![false; self.tasks.len()];
        let graph = Arc::clone(&self.graph);
        // The ways a dispatch found for what it discards: the next step's own when nothing
        // was discarded and every task left can be done now (a big job's ways take
        // milliseconds).
        let mut after_dispatch: Option<Ways> = None;
        loop {
            let classes = self.classes(true, false);
            let ways = match after_dispatch.take() {
                Some(ways) if ways.classes() == classes => ways,
                _ => Ways::new(&graph, &classes),
            }
            .refusing(&refused);
            let Some(needed) = ways.needed() else {
                // Discarded alternatives that can finish the job with who is here come back
                // at once, even while other work runs: an operator whose robot left need not
                // wait for an unrelated task to end before taking over.
                if let Some(back) = self.reinstate() {
                    out.push(Decision::Reinstate { tasks: back });
                    refused.fill(false);
                    continue;
                }
                if self.tasks.iter().any(|t| t.state == TaskState::Running) {
                    return; // wait: running work may still open a way
                }
                self.block(out);
                return;
            };
            let order = self.order(&ways);
            let next = order.into_iter().find(|&t| {
                self.tasks[t].state == TaskState::Pending
                    && needed[t]
                    && self
                        .actor_state(&self.tasks[t].task.actor)
                        .is_some_and(|a| a.available && a.busy.is_none())
                    && self.ready(t)
                    && self.level_allows(t, &ways)
                    && ways.compatible(t)
            });
            let Some(t) = next else {
                if !self.tasks.iter().any(|t| t.state == TaskState::Running) {
                    // No way among the tasks left, although the quick walk saw one: the
                    // discarded tasks a way needs come back before the run blocks.
                    if let Some(back) = self.reinstate() {
                        out.push(Decision::Reinstate { tasks: back });
                        refused.fill(false);
                        continue;
                    }
                    self.block(out);
                }
                return;
            };
            refused = ways.refused();
            after_dispatch = Some(self.dispatch(t, &graph, out));
        }
    }

    /// Tells the run the time on the shell's clock, in seconds (read by `Fastest`).
    pub fn set_clock(&mut self, now: f64) {
        self.clock = now;
    }

    /// The pending tasks in the order the policy would start them.
    fn order(&self, ways: &Ways) -> Vec<TaskIx> {
        let in_definition_order = (0..self.tasks.len()).collect();
        if self.policy == Policy::Paper {
            return in_definition_order;
        }
        let agents: Vec<String> = self.actors.iter().map(|a| a.actor.id.clone()).collect();
        // The plan goes the minimal ways only: over the formulas as the graph has them.
        let tasks: Vec<Task> = self
            .tasks
            .iter()
            .zip(&self.graph.formulas)
            .map(|(t, formula)| Task {
                precedence: formula.clone(),
                ..Task::clone(&t.task)
            })
            .collect();
        let states: Vec<TaskState> = self.tasks.iter().map(|t| t.state).collect();
        let left = |t: TaskIx| {
            let task = &self.tasks[t].task;
            let since = self.started.get(&task.id).map_or(0.0, |s| self.clock - s);
            (self.timings.of(task) - since).max(0.0)
        };
        // Only what a way of finishing can use now: a plan through more would be refused
        // (a quicker set of tasks that is not minimal is not a way).
        let durations = |t: TaskIx| {
            (self.doable(t) && ways.compatible(t) && self.level_allows(t, ways))
                .then(|| self.timings.of(&self.tasks[t].task))
        };
        let situation = Situation {
            agents: &agents,
            tasks: &tasks,
            states: &states,
            left: &left,
            durations: &durations,
        };
        match policy::start_now(&situation) {
            Some(now) if self.tasks.iter().any(|t| t.state == TaskState::Running) => now,
            // Nothing running: the plan's tasks first, then definition order, so the run
            // never stops for want of what the plan starts.
            Some(mut now) => {
                now.extend(0..self.tasks.len());
                now
            }
            None => in_definition_order,
        }
    }

    /// Starts `t` and discards what no way needs any more; returns the ways that decided it.
    fn dispatch<'g>(&mut self, t: TaskIx, graph: &'g Graph, out: &mut Vec<Decision>) -> Ways<'g> {
        let actor = self.tasks[t].task.actor.clone();
        self.started
            .insert(self.tasks[t].task.id.clone(), self.clock);
        if let Some(a) = self.actors.iter_mut().find(|a| a.actor.id == actor) {
            a.busy = Some(self.tasks[t].task.id.clone());
        }
        self.tasks[t].state = TaskState::Running;
        self.tasks[t].actor = Some(actor.clone());
        self.status = Status::Running;
        out.push(Decision::Dispatch {
            task: self.tasks[t].task.id.clone(),
            actor,
        });
        // What no way of finishing that uses the running tasks needs any more is discarded,
        // whoever is present: absence alone never discards work.
        let classes = self.classes(false, false);
        let ways = Ways::new(graph, &classes);
        let kept = ways.needed().unwrap_or_default();
        let discarded = self.shift(TaskState::Pending, TaskState::Discarded, |p| {
            !kept.get(p).copied().unwrap_or(false)
        });
        if !discarded.is_empty() {
            out.push(Decision::Discard { tasks: discarded });
        }
        ways
    }

    /// Brings back the discarded tasks that a way of finishing with who is here needs.
    fn reinstate(&mut self) -> Option<Vec<String>> {
        let classes = self.classes(true, true);
        let needed = Ways::new(&self.graph, &classes).needed()?.to_vec();
        let back = self.shift(TaskState::Discarded, TaskState::Pending, |t| needed[t]);
        (!back.is_empty()).then_some(back)
    }

    /// Moves the tasks in state `from` that `pick` picks to state `to`; returns their ids.
    fn shift(
        &mut self,
        from: TaskState,
        to: TaskState,
        pick: impl Fn(TaskIx) -> bool,
    ) -> Vec<String> {
        let mut ids = Vec::new();
        for (t, rt) in self.tasks.iter_mut().enumerate() {
            if rt.state == from && pick(t) {
                rt.state = to;
                ids.push(rt.task.id.clone());
            }
        }
        ids
    }

    fn block(&mut self, out: &mut Vec<Decision>) {
        let reason = self.blocked_reason();
        if self.status != Status::Blocked(reason.clone()) {
            self.status = Status::Blocked(reason.clone());
            out.push(Decision::Blocked { reason });
        }
    }

    /// Why no way is left, in the operator's words: the task every remaining way needs
    /// that cannot be done now (closing it alone leaves no way), else the first task a way
    /// would need that cannot be done now; what to do; that the run goes on by itself.
    fn blocked_reason(&self) -> String {
        let classes = self.classes(false, true);
        let undoable: Vec<TaskIx> = (0..self.tasks.len())
            .filter(|&t| {
                matches!(
                    self.tasks[t].state,
                    TaskState::Pending | TaskState::Discarded
                ) && !self.doable(t)
            })
            .collect();
        let on_every_way = undoable.iter().copied().find(|&t| {
            let mut without = classes.clone();
            without[t] = Class::Closed;
            Ways::new(&self.graph, &without).needed().is_none()
        });
        let structural = Ways::new(&self.graph, &classes)
            .needed()
            .map(<[bool]>::to_vec)
            .unwrap_or_default();
        let first_needed = || {
            undoable
                .iter()
                .copied()
                .find(|&t| structural.get(t).copied().unwrap_or(false))
        };
        if let Some(why) = on_every_way
            .or_else(first_needed)
            .and_then(|t| self.why_not(t))
        {
            return why;
        }
        let failed: Vec<&str> = self
            .tasks
            .iter()
            .filter(|t| t.state == TaskState::Failed)
            .map(|t| t.task.description.as_str())
            .collect();
        if failed.is_empty() {
            "No way to finish the job is left.".to_string()
        } else {
            format!(
                "No way to finish the job is left after “{}” failed.",
                failed.join("”, “")
            )
        }
    }

    /// Why task `t` cannot be done now, and what makes it possible.
    fn why_not(&self, t: TaskIx) -> Option<String> {
        let task = &self.tasks[t].task;
        let a = self.actor_state(&task.actor)?;
        match a.actor.kind {
            ActorKind::Robot if !a.available => Some(format!(
                "“{}” needs the robot {}, which is not connected, and no other way of \
                 finishing the job does without it. Check that the robot is switched on and \
                 connected; the run goes on by itself as soon as it is back.",
                task.description, a.actor.id
            )),
            ActorKind::Human if !a.available => Some(format!(
                "“{}” needs {}, who is not here; the run goes on by itself when they are.",
                task.description, a.actor.id
            )),
            ActorKind::Human if task.level > self.level => Some(format!(
                "“{}” needs level {}; the operator has level {} on this job. A supervisor can \
                 set the level; the run goes on by itself once it is set.",
                task.description, task.level, self.level
            )),
            _ => None,
        }
    }
}
