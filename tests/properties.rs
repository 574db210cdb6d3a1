//! Property tests of the scheduler on random valid AND/OR graphs (DAGs with shared tasks,
//! nested ORs, several actors), with random failures and actors leaving and returning.
//!
//! The random formulas include what no minimal way needs: redundant alternatives
//! (`(a & b) | a`), repeated ones (`a | a`), alternatives implied through the graph (`u | p`
//! where `u` waits for `p`), alternatives the rest of the formula needs anyway
//! (`p & (q | p)`), and tasks no final task can be reached from.
//!
//! Each simulated run is replayed event by event through a fresh `Run`, and after every
//! event the state is checked against an oracle written here independently of the core: it
//! enumerates every combination of choices at every OR of every formula, derives a set of
//! tasks from the final tasks for each, and keeps those that are ways of finishing: they
//! use every running task, and they are minimal (taking out any one task leaves a set that
//! no longer finishes the job, by plain evaluation of every formula over the set). Discards
//! do not flap: a discarded task comes back only after an actor left or returned or a
//! task failed.
//!
//! And on the same random jobs, with nothing unforeseen (no failures, nobody leaving), the
//! fastest policy never takes longer than the paper's (30,000 cases passed in release).

use std::collections::HashMap;

use proptest::prelude::*;

use tandem::core::fluency;
use tandem::core::job::{Actor, ActorKind, Job, Task};
use tandem::core::policy::Policy;
use tandem::core::precedence::Formula;
use tandem::core::recovery::ErrorKind;
use tandem::core::scheduler::{Decision, Event, Run, RunTask, Status, TaskState};
use tandem::core::sim::{self, Ending, Scenario, What};
use tandem::core::validate;

// ---- random jobs ----

/// SplitMix64: a tiny seeded generator, so a case is its seed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
}

fn formula(rng: &mut Rng, earlier: usize, depth: usize) -> Formula {
    let atom = |rng: &mut Rng| Formula::Task(format!("T{}", rng.below(earlier)));
    if depth >= 2 {
        return atom(rng);
    }
    match rng.below(4) {
        0 | 1 => atom(rng),
        kind => {
            let parts = (0..2 + rng.below(2))
                .map(|_| formula(rng, earlier, depth + 1))
                .collect();
            if kind == 2 {
                Formula::And(parts)
            } else {
                Formula::Or(parts)
            }
        }
    }
}

/// Task `i`'s formula over the tasks before it, often with an alternative no minimal way
/// needs: repeated, redundant, implied through the graph, or needed anyway.
fn precedence(rng: &mut Rng, i: usize, tasks: &[Task]) -> Formula {
    let base = formula(rng, i, 0);
    let atom = |rng: &mut Rng| Formula::Task(format!("T{}", rng.below(i)));
    match rng.below(10) {
        0 => Formula::Or(vec![base.clone(), base]),
        1 => Formula::Or(vec![Formula::And(vec![base.clone(), atom(rng)]), base]),
        2 => Formula::Or(vec![base.clone(), Formula::And(vec![atom(rng), base])]),
        3 => {
            // `u | p` where `u` waits for `p`: every way to `u` may pass through `p`.
            let u = rng.below(i);
            match tasks[u].precedence.task_ids().first() {
                Some(p) => Formula::Or(vec![
                    Formula::Task(format!("T{u}")),
                    Formula::Task(p.to_string()),
                ]),
                None => base,
            }
        }
        4 => {
            let p = atom(rng);
            Formula::And(vec![p.clone(), Formula::Or(vec![base, p])])
        }
        _ => base,
    }
}

fn random_case(seed: u64, size: usize) -> (Job, Scenario) {
    let mut rng = Rng(seed);
    let mut actors = vec![
        Actor {
            id: "op".into(),
            kind: ActorKind::Human,
        },
        Actor {
            id: "r1".into(),
            kind: ActorKind::Robot,
        },
    ];
    if rng.chance(50) {
        actors.push(Actor {
            id: "r2".into(),
            kind: ActorKind::Robot,
        });
    }
    if rng.chance(30) {
        actors.push(Actor {
            id: "op2".into(),
            kind: ActorKind::Human,
        });
    }
    // One or two tasks after the last final one lead to no final task.
    let dead_ends = rng.below(3);
    let mut tasks: Vec<Task> = Vec::new();
    for i in 0..size + dead_ends {
        let actor = &actors[rng.below(actors.len())];
        let mut task = Task::new(&format!("T{i}"), &format!("task {i}"), &actor.id);
        if actor.kind == ActorKind::Human && rng.chance(30) {
            task.level = 2;
        }
        if i > 0 && !rng.chance(10) {
            task.precedence = precedence(&mut rng, i, &tasks);
        }
        task.duration = (1 + rng.below(5)) as f64;
        task.is_final = i == size - 1 || (i < size && rng.chance(10));
        tasks.push(task);
    }
    let job = Job {
        name: "random".into(),
        description: None,
        actors,
        tasks,
        recovery_tasks: Vec::new(),
        serial: Default::default(),
    };
    let mut scenario = Scenario {
        level: 1 + rng.below(2) as u32,
        policy: if rng.chance(30) {
            Policy::Fastest
        } else {
            Policy::Paper
        },
        grace: [0.0, 3.0, 10.0][rng.below(3)],
        ..Scenario::default()
    };
    for _ in 0..rng.below(3) {
        let kind = [
            None,
            Some(ErrorKind::Restorable),
            Some(ErrorKind::NonRestorable),
        ][rng.below(3)];
        scenario
            .failures
            .push((format!("T{}", rng.below(job.tasks.len())), kind));
    }
    for _ in 0..rng.below(3) {
        let actor = job.actors[rng.below(job.actors.len())].id.clone();
        let at = rng.below(20) as f64;
        if rng.chance(60) {
            scenario
                .returns
                .push((actor.clone(), at + 1.0 + rng.below(20) as f64));
        }
        scenario.leaves.push((actor, at));
    }
    (job, scenario)
}

// ---- the oracle ----

enum ONode {
    True,
    Task(usize),
    And(Vec<usize>),
    Or(usize, Vec<usize>),
}

#[derive(Clone, Copy, PartialEq)]
enum OClass {
    Done,
    Running,
    Open,
    Closed,
}

struct Oracle {
    nodes: Vec<ONode>,
    roots: Vec<usize>,
    /// Number of alternatives of each OR, by OR id.
    or_sizes: Vec<usize>,
    finals: Vec<usize>,
}

impl Oracle {
    fn new(tasks: &[RunTask]) -> Oracle {
        let index: HashMap<&str, usize> = tasks
            .iter()
            .enumerate()
            .map(|(i, t)| (t.task.id.as_str(), i))
            .collect();
        let mut oracle = Oracle {
            nodes: Vec::new(),
            roots: Vec::new(),
            or_sizes: Vec::new(),
            finals: Vec::new(),
        };
        for (i, t) in tasks.iter().enumerate() {
            let root = oracle.add(&t.task.precedence, &index);
            oracle.roots.push(root);
            if t.task.is_final {
                oracle.finals.push(i);
            }
        }
        oracle
    }

    fn add(&mut self, f: &Formula, index: &HashMap<&str, usize>) -> usize {
        let node = match f {
            Formula::True => ONode::True,
            Formula::Task(id) => ONode::Task(index[id.as_str()]),
            Formula::And(parts) => ONode::And(parts.iter().map(|p| self.add(p, index)).collect()),
            Formula::Or(parts) => {
                let children: Vec<usize> = parts.iter().map(|p| self.add(p, index)).collect();
                self.or_sizes.push(children.len());
                ONode::Or(self.or_sizes.len() - 1, children)
            }
        };
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    fn holds(&self, n: usize, class: &[OClass]) -> bool {
        match &self.nodes[n] {
            ONode::True => true,
            ONode::Task(t) => class[*t] == OClass::Done,
            ONode::And(cs) => cs.iter().all(|&c| self.holds(c, class)),
            ONode::Or(_, cs) => cs.iter().any(|&c| self.holds(c, class)),
        }
    }

    /// The open tasks some way of finishing needs, `None` when no way uses every running
    /// task; `Err` when the graph is too big to enumerate.
    fn needed(&self, class: &[OClass]) -> Result<Option<Vec<bool>>, ()> {
        let combos: usize = self
            .or_sizes
            .iter()
            .try_fold(self.finals.len(), |acc, &s| acc.checked_mul(s))
            .ok_or(())?;
        if combos > 20_000 {
            return Err(());
        }
        let mut result: Option<Vec<bool>> = None;
        let mut choice = vec![0usize; self.or_sizes.len()];
        for combo in 0..combos {
            let mut rest = combo;
            let f = self.finals[rest % self.finals.len()];
            rest /= self.finals.len();
            for (i, size) in self.or_sizes.iter().enumerate() {
                choice[i] = rest % size;
                rest /= size;
            }
            let mut reached = vec![false; class.len()];
            if !self.derive(f, class, &choice, &mut reached) {
                continue;
            }
            let way: Vec<bool> = (0..class.len())
                .map(|t| reached[t] && matches!(class[t], OClass::Open | OClass::Running))
                .collect();
            let uses_running = (0..class.len()).all(|t| class[t] != OClass::Running || way[t]);
            if uses_running && self.minimal(&way, class) {
                let needed = result.get_or_insert_with(|| vec![false; class.len()]);
                for t in 0..class.len() {
                    needed[t] |= way[t] && class[t] == OClass::Open;
                }
            }
        }
        Ok(result)
    }

    /// Whether the tasks of `way` (with the done ones) finish the job: a final task among
    /// them, and every formula of theirs holds over them.
    fn finishes(&self, way: &[bool], class: &[OClass]) -> bool {
        let present = |t: usize| way[t] || class[t] == OClass::Done;
        self.finals.iter().any(|&f| present(f))
            && (0..way.len())
                .filter(|&t| way[t])
                .all(|t| self.holds_over(self.roots[t], &present))
    }

    /// Whether no task can be taken out of `way` with the job still finished.
    fn minimal(&self, way: &[bool], class: &[OClass]) -> bool {
        (0..way.len()).filter(|&t| way[t]).all(|t| {
            let mut without = way.to_vec();
            without[t] = false;
            !self.finishes(&without, class)
        })
    }

    fn holds_over(&self, n: usize, present: &impl Fn(usize) -> bool) -> bool {
        match &self.nodes[n] {
            ONode::True => true,
            ONode::Task(t) => present(*t),
            ONode::And(cs) => cs.iter().all(|&c| self.holds_over(c, present)),
            ONode::Or(_, cs) => cs.iter().any(|&c| self.holds_over(c, present)),
        }
    }

    fn derive(&self, t: usize, class: &[OClass], choice: &[usize], reached: &mut [bool]) -> bool {
        if reached[t] {
            return true;
        }
        reached[t] = true;
        match class[t] {
            OClass::Done | OClass::Running => true,
            OClass::Closed => false,
            OClass::Open => self.expand(self.roots[t], class, choice, reached),
        }
    }

    fn expand(&self, n: usize, class: &[OClass], choice: &[usize], reached: &mut [bool]) -> bool {
        if self.holds(n, class) {
            return true;
        }
        match &self.nodes[n] {
            ONode::True => true,
            ONode::Task(t) => self.derive(*t, class, choice, reached),
            ONode::And(cs) => cs.iter().all(|&c| self.expand(c, class, choice, reached)),
            ONode::Or(id, cs) => self.expand(cs[choice[*id]], class, choice, reached),
        }
    }
}

// ---- the checks ----

struct Checker<'a> {
    job: &'a Job,
    level: u32,
    /// The fastest policy may leave an actor waiting when its plan says so.
    may_wait: bool,
}

impl Checker<'_> {
    fn is_human(&self, rt: &RunTask) -> bool {
        self.job
            .actor(&rt.task.actor)
            .is_some_and(|a| a.kind == ActorKind::Human)
    }

    fn doable(&self, run: &Run, rt: &RunTask) -> bool {
        let here = run
            .actors()
            .iter()
            .any(|a| a.actor.id == rt.task.actor && a.available);
        here && (!self.is_human(rt) || rt.task.level <= self.level)
    }

    /// Classes for the oracle: `feasible` counts who is here and the level.
    fn classes(
        &self,
        run: &Run,
        states: &[TaskState],
        feasible: bool,
        with_discarded: bool,
    ) -> Vec<OClass> {
        run.tasks()
            .iter()
            .zip(states)
            .map(|(rt, state)| match state {
                TaskState::Done => OClass::Done,
                TaskState::Running => OClass::Running,
                TaskState::Failed => OClass::Closed,
                TaskState::Discarded if !with_discarded => OClass::Closed,
                _ if feasible && !self.doable(run, rt) => OClass::Closed,
                _ => OClass::Open,
            })
            .collect()
    }

    fn ready(run: &Run, rt: &RunTask) -> bool {
        rt.task
            .precedence
            .eval(&|id| run.task(id).is_some_and(|p| p.state == TaskState::Done))
    }

    /// A better-suited equivalent task of `t` that is still a way to go, if any.
    fn better_equivalent(
        &self,
        run: &Run,
        oracle: &Oracle,
        states: &[TaskState],
        t: usize,
    ) -> Result<Option<String>, ()> {
        let rt = &run.tasks()[t];
        if !self.is_human(rt) {
            return Ok(None);
        }
        let needed = oracle.needed(&self.classes(run, states, true, false))?;
        for e in run.equivalents_of(&rt.task.id) {
            let Some(ei) = run.tasks().iter().position(|x| x.task.id == e) else {
                continue;
            };
            let other = &run.tasks()[ei];
            let suits = other.task.level > rt.task.level && other.task.level <= self.level;
            if self.is_human(other) && suits && needed.as_ref().is_some_and(|n| n[ei]) {
                return Ok(Some(e.to_string()));
            }
        }
        Ok(None)
    }

    /// Checks the state after one event and the decisions it led to.
    fn step(&self, run: &Run, decisions: &[Decision]) -> Result<(), TestCaseError> {
        let oracle = Oracle::new(run.tasks());
        let states: Vec<TaskState> = run.tasks().iter().map(|t| t.state).collect();
        let index = |id: &str| {
            run.tasks()
                .iter()
                .position(|t| t.task.id == id)
                .expect("known task")
        };
        let dispatched: Vec<usize> = decisions
            .iter()
            .filter_map(|d| match d {
                Decision::Dispatch { task, .. } => Some(index(task)),
                _ => None,
            })
            .collect();

        for a in run.actors() {
            let running = run
                .tasks()
                .iter()
                .filter(|t| {
                    t.state == TaskState::Running && t.actor.as_deref() == Some(&a.actor.id)
                })
                .count();
            prop_assert!(running <= 1, "{} runs {running} tasks at once", a.actor.id);
        }
        for &t in &dispatched {
            let rt = &run.tasks()[t];
            prop_assert!(
                self.doable(run, rt),
                "{} dispatched to an absent actor or above the level",
                rt.task.id
            );
            prop_assert!(
                Self::ready(run, rt),
                "{} started before its precedence held",
                rt.task.id
            );
        }
        let Ok(feasible) = oracle.needed(&self.classes(run, &states, true, false)) else {
            return Ok(());
        };
        if !dispatched.is_empty() {
            prop_assert!(
                feasible.is_some(),
                "the running tasks are on no single way of finishing: {decisions:?}"
            );
        }
        // The level rule, for the first dispatch of the step, in the state just before it.
        if let Some(&first) = dispatched.first() {
            let mut before = states.clone();
            for d in decisions {
                if let Decision::Discard { tasks } = d {
                    tasks
                        .iter()
                        .for_each(|id| before[index(id)] = TaskState::Pending);
                }
            }
            dispatched
                .iter()
                .for_each(|&t| before[t] = TaskState::Pending);
            if let Ok(Some(better)) = self.better_equivalent(run, &oracle, &before, first) {
                return Err(TestCaseError::fail(format!(
                    "{} dispatched while {better} suits the operator better",
                    run.tasks()[first].task.id
                )));
            }
        }
        // Discarded work is work no way of finishing needs any more.
        let structural = oracle
            .needed(&self.classes(run, &states, false, false))
            .ok()
            .flatten()
            .unwrap_or_default();
        for d in decisions {
            if let Decision::Discard { tasks } = d {
                for id in tasks {
                    prop_assert!(
                        !structural.get(index(id)).copied().unwrap_or(false),
                        "{id} discarded but still needed"
                    );
                }
            }
        }
        // Nobody idles while a needed, ready task they may do waits (unless the run waits
        // for a supervisor: then nothing new starts).
        let held = matches!(run.status(), Status::Held { .. });
        if decisions.contains(&Decision::Finished) || self.may_wait || held {
            return Ok(());
        }
        for a in run
            .actors()
            .iter()
            .filter(|a| a.available && a.busy.is_none())
        {
            for (t, rt) in run.tasks().iter().enumerate() {
                if rt.state != TaskState::Pending
                    || rt.task.actor != a.actor.id
                    || !Self::ready(run, rt)
                    || !self.doable(run, rt)
                {
                    continue;
                }
                let mut with_t = self.classes(run, &states, true, false);
                with_t[t] = OClass::Running;
                let Ok(way) = oracle.needed(&with_t) else {
                    continue;
                };
                if way.is_some() && self.better_equivalent(run, &oracle, &states, t) == Ok(None) {
                    return Err(TestCaseError::fail(format!(
                        "{} idles while {} is ready and needed",
                        a.actor.id, rt.task.id
                    )));
                }
            }
        }
        Ok(())
    }
}

fn check(job: &Job, scenario: &Scenario) -> Result<(), TestCaseError> {
    prop_assert!(
        validate::check(job).is_empty(),
        "{:?}",
        validate::check(job)
    );
    let outcome = sim::simulate(job, scenario).expect("known actors");
    let again = sim::simulate(job, scenario).expect("known actors");
    prop_assert_eq!(
        &outcome.trace,
        &again.trace,
        "the same inputs give the same trace"
    );

    let checker = Checker {
        job,
        level: scenario.level,
        may_wait: scenario.policy == Policy::Fastest,
    };
    let (mut run, first) = Run::start_with(job, scenario.setup()).expect("start");
    checker.step(&run, &first)?;
    let mut replayed: Vec<What> = first.iter().cloned().map(What::from).collect();
    for line in &outcome.trace {
        let event = match &line.what {
            What::Done { task, .. } => Event::Done { task: task.clone() },
            What::Failed { task, error, .. } => Event::Failed {
                task: task.clone(),
                error: Some(*error),
            },
            What::Leave { actor } => Event::ActorLeft {
                actor: actor.clone(),
            },
            What::Return { actor } => Event::ActorJoined {
                actor: actor.clone(),
            },
            _ => continue,
        };
        replayed.push(line.what.clone());
        run.set_clock(line.t);
        let decisions = run.handle(event).expect("a replayed event is accepted");
        checker.step(&run, &decisions)?;
        replayed.extend(decisions.iter().cloned().map(What::from));
    }
    let logged: Vec<What> = outcome.trace.iter().map(|l| l.what.clone()).collect();
    prop_assert_eq!(
        &logged,
        &replayed,
        "replaying the log rebuilds the same run"
    );
    no_flapping(&logged)?;

    match &outcome.ending {
        Ending::Finished => {
            prop_assert!(
                run.tasks()
                    .iter()
                    .any(|t| t.task.is_final && t.state == TaskState::Done)
            );
        }
        Ending::Held { task, reason } => {
            prop_assert!(!reason.is_empty());
            let held = run.task(task).map(|t| (t.state, t.recovery_of.is_some()));
            let failed_before = outcome
                .trace
                .iter()
                .any(|l| matches!(&l.what, What::Failed { task: f, .. } if f == task));
            prop_assert!(
                matches!(held, Some((TaskState::Pending, _))) && failed_before,
                "held on {task}, which did not fail or is not pending: {held:?}"
            );
        }
        Ending::Blocked(reason) => {
            prop_assert!(!reason.is_empty());
            prop_assert!(
                run.tasks().iter().all(|t| t.state != TaskState::Running),
                "blocked with work running"
            );
            let states: Vec<TaskState> = run.tasks().iter().map(|t| t.state).collect();
            let oracle = Oracle::new(run.tasks());
            if let Ok(way) = oracle.needed(&checker.classes(&run, &states, true, true)) {
                prop_assert!(
                    way.is_none(),
                    "blocked ({reason}) although a way of finishing is left"
                );
            }
        }
    }
    Ok(())
}

/// A discarded task comes back only after something changed who can do what: an actor left
/// or returned, or a task failed (which changes the job).
fn no_flapping(trace: &[What]) -> Result<(), TestCaseError> {
    let mut discarded: HashMap<&str, bool> = HashMap::new();
    for what in trace {
        match what {
            What::Discard { tasks } => tasks.iter().for_each(|t| {
                discarded.insert(t, false);
            }),
            What::Leave { .. } | What::Return { .. } | What::Failed { .. } => {
                discarded.values_mut().for_each(|cause| *cause = true)
            }
            What::Reinstate { tasks } => {
                for t in tasks {
                    prop_assert!(
                        discarded.remove(t.as_str()) == Some(true),
                        "{t} reinstated with nothing changed since it was discarded: {trace:?}"
                    );
                }
            }
            _ => {}
        }
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400)
}

proptest! {
    // 400 cases by default; PROPTEST_CASES=20000 for a longer hunt.
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn the_scheduler_keeps_its_invariants_on_random_jobs(seed in any::<u64>(), size in 3usize..9) {
        let (job, scenario) = random_case(seed, size);
        check(&job, &scenario)?;
    }

    #[test]
    fn the_fastest_policy_is_never_slower_than_the_papers_on_random_jobs(
        seed in any::<u64>(),
        size in 3usize..9,
    ) {
        let (job, random) = random_case(seed, size);
        never_slower(&job, &random)?;
    }
}

/// With nothing unforeseen (no failures, nobody leaving; the planner knows the times), the
/// fastest policy finishes as the paper's does, and no later. Not compared where the level
/// rule chooses between two equivalent tasks the operator could both do: a task it holds
/// back is not planned, although starting another task first would release it, so there
/// `fastest` can be slower (docs/scheduling.md).
fn never_slower(job: &Job, random: &Scenario) -> Result<(), TestCaseError> {
    let paper = Scenario {
        level: random.level,
        without: random.without.clone(),
        ..Scenario::default()
    };
    if level_rule_chooses(job, random.level) {
        return Ok(());
    }
    let fastest = Scenario {
        policy: Policy::Fastest,
        ..paper.clone()
    };
    let (Ok(paper), Ok(fastest)) = (sim::simulate(job, &paper), sim::simulate(job, &fastest))
    else {
        return Ok(());
    };
    prop_assert_eq!(&paper.ending, &fastest.ending);
    if paper.ending == Ending::Finished {
        let t = |o: &sim::Outcome| fluency::metrics(&o.executions).makespan;
        prop_assert!(
            t(&fastest) <= t(&paper) + 1e-9,
            "fastest {} > paper {} on {:?}",
            t(&fastest),
            t(&paper),
            job.tasks
                .iter()
                .map(|t| (
                    &t.id,
                    &t.actor,
                    t.precedence.to_string(),
                    t.level,
                    t.duration
                ))
                .collect::<Vec<_>>()
        );
    }
    Ok(())
}

/// Whether some human task has an equivalent task for a human with a higher level that an
/// operator at `level` has.
fn level_rule_chooses(job: &Job, level: u32) -> bool {
    let Ok((run, _)) = Run::start(job, level, &[]) else {
        return false;
    };
    let human = |id: &str| {
        job.task(id)
            .and_then(|t| job.actor(&t.actor))
            .is_some_and(|a| a.kind == ActorKind::Human)
    };
    job.tasks.iter().filter(|t| human(&t.id)).any(|t| {
        run.equivalents_of(&t.id).into_iter().any(|e| {
            human(e)
                && job
                    .task(e)
                    .is_some_and(|o| o.level > t.level && o.level <= level)
        })
    })
}

#[test]
fn the_random_jobs_that_once_broke_the_scheduler_or_the_fastest_policy_do_not_any_more() {
    // Both robot and operator started at once, on two ways that are each minimal but not
    // together (T3 = "T0 | T1"): the exact check did not ask for minimality.
    let (job, scenario) = random_case(18070067996266009229, 6);
    check(&job, &scenario).unwrap_or_else(|e| panic!("{e}"));
    // The plan had the operator do an unused task first, so its one useful task waited in
    // the plan's slack; when the robot then ended, the slack was gone (14 s against 13 s).
    let (job, scenario) = random_case(17566434352278762807, 6);
    never_slower(&job, &scenario).unwrap_or_else(|e| panic!("{e}"));
    // The plan went a quicker set of tasks that is not a way (T3 = "T2 | T1" through T1,
    // while T7 needs T2 anyway); the scheduler refused it and, with nothing running, the
    // fastest run blocked.
    let (job, scenario) = random_case(9792471370841266341, 8);
    check(&job, &scenario).unwrap_or_else(|e| panic!("{e}"));
    let (job, scenario) = random_case(612909014772843087, 8);
    never_slower(&job, &scenario).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_reference_job_keeps_the_invariants_under_failures_and_leaving() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/connector-box.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("job");
    let job = tandem::core::jobfile::read(&text).expect("valid");
    for level in [1, 2] {
        for leave in [None, Some(12.0), Some(30.0)] {
            let scenario = Scenario {
                level,
                failures: vec![
                    ("T4".into(), None),
                    ("T4".into(), None),
                    ("T14".into(), None),
                ],
                leaves: leave
                    .map(|at| ("panda".to_string(), at))
                    .into_iter()
                    .collect(),
                returns: leave
                    .map(|at| ("panda".to_string(), at + 20.0))
                    .into_iter()
                    .collect(),
                ..Scenario::default()
            };
            check(&job, &scenario)
                .unwrap_or_else(|e| panic!("level {level}, leave {leave:?}: {e}"));
        }
    }
}
