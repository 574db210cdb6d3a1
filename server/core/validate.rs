//! The rules a valid job obeys (docs/job-files.md, what makes a job invalid: the checks
//! that keep a job file honest). Every rule reports all its problems, each naming the task
//! and the field, so the job file reader and the web forms can point at the place.

use std::collections::{HashMap, HashSet};
use std::fmt;

use petgraph::algo::tarjan_scc;
use petgraph::graph::DiGraph;

use super::job::{ActorKind, Job};
use super::precedence::is_id_char;

/// One thing wrong with a job, or (a warning) one thing in it that does nothing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Errors make a job invalid; warnings (see `warnings`) never stop a release.
    pub severity: Severity,
    /// The task (or recovery template, or actor) the problem is about.
    pub task: Option<String>,
    /// The field in that task: `id`, `actor`, `precedence`, `level`, ...
    pub field: Option<&'static str>,
    /// The id inside the field that is wrong, when there is one (an unknown task in a formula).
    pub subject: Option<String>,
    /// Which occurrence of `subject` in the field it is about, from 0.
    pub nth: usize,
    /// The other tasks the problem is about (the rest of a cycle, the task a final task
    /// waits for in vain), so that a form editing any of them can show it.
    pub involves: Vec<String>,
    pub message: String,
    /// Line and column in the job file, 1-based, when the job came from a file.
    pub at: Option<(usize, usize)>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

impl Problem {
    pub fn new(task: Option<&str>, field: Option<&'static str>, message: String) -> Problem {
        Problem {
            severity: Severity::Error,
            task: task.map(str::to_string),
            field,
            subject: None,
            nth: 0,
            involves: Vec::new(),
            message,
            at: None,
        }
    }

    /// A warning about the `nth` occurrence (from 0) of `subject` in the field, if given.
    pub fn warning(
        task: &str,
        field: Option<&'static str>,
        subject: Option<(&str, usize)>,
        message: String,
    ) -> Problem {
        let mut problem = Problem::new(Some(task), field, message);
        problem.severity = Severity::Warning;
        if let Some((id, nth)) = subject {
            problem.subject = Some(id.to_string());
            problem.nth = nth;
        }
        problem
    }

    fn about(mut self, subject: &str) -> Problem {
        self.subject = Some(subject.to_string());
        self
    }

    fn involving<'a>(mut self, tasks: impl IntoIterator<Item = &'a str>) -> Problem {
        self.involves = tasks.into_iter().map(str::to_string).collect();
        self
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((line, column)) = self.at {
            write!(f, "{line}:{column}: ")?;
        }
        if self.severity == Severity::Warning {
            f.write_str("warning: ")?;
        }
        if let Some(task) = &self.task {
            write!(f, "{task}: ")?;
        }
        if let Some(field) = self.field {
            write!(f, "{field}: ")?;
        }
        f.write_str(&self.message)
    }
}

/// Checks a job against every rule; an empty list means the job is valid.
pub fn check(job: &Job) -> Vec<Problem> {
    let mut problems = Vec::new();
    check_ids(job, &mut problems);
    check_references(job, &mut problems);
    check_values(job, &mut problems);
    check_graph(job, &mut problems);
    problems
}

fn check_ids(job: &Job, problems: &mut Vec<Problem>) {
    let mut seen: HashSet<&str> = HashSet::new();
    for actor in &job.actors {
        if !seen.insert(&actor.id) {
            problems.push(Problem::new(
                Some(&actor.id),
                Some("id"),
                format!("actor id '{}' is used twice", actor.id),
            ));
        }
    }
    let mut seen: HashSet<&str> = HashSet::new();
    let ids = job.tasks.iter().map(|t| (&t.id, "task")).chain(
        job.recovery_tasks
            .iter()
            .map(|t| (&t.id, "recovery template")),
    );
    for (id, what) in ids {
        if id.is_empty() || !id.chars().all(|c| is_id_char(c) && c != '/') {
            problems.push(Problem::new(
                Some(id),
                Some("id"),
                format!("{what} id '{id}' may only use letters, digits and _ - . :"),
            ));
        }
        if !seen.insert(id) {
            problems.push(Problem::new(
                Some(id),
                Some("id"),
                format!("id '{id}' is used twice"),
            ));
        }
    }
    if job.tasks.is_empty() {
        problems.push(Problem::new(None, None, "the job has no tasks".to_string()));
    }
}

fn check_references(job: &Job, problems: &mut Vec<Problem>) {
    let known_actors = || {
        job.actors
            .iter()
            .map(|a| a.id.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let actors = job
        .tasks
        .iter()
        .map(|t| (&t.id, &t.actor, t.robot.is_some()))
        .chain(
            job.recovery_tasks
                .iter()
                .map(|t| (&t.id, &t.actor, t.robot.is_some())),
        );
    for (id, actor, has_robot) in actors {
        match job.actor(actor) {
            None => problems.push(
                Problem::new(
                    Some(id),
                    Some("actor"),
                    format!(
                        "unknown actor '{actor}' (the job's actors: {})",
                        known_actors()
                    ),
                )
                .about(actor),
            ),
            Some(a) if a.kind == ActorKind::Human && has_robot => problems.push(Problem::new(
                Some(id),
                Some("robot"),
                format!("a robot command on a task for '{actor}', who is human"),
            )),
            Some(_) => {}
        }
    }
    let task_ids: HashSet<&str> = job.tasks.iter().map(|t| t.id.as_str()).collect();
    for task in &job.tasks {
        for id in task.precedence.task_ids() {
            if !task_ids.contains(id) {
                problems.push(
                    Problem::new(
                        Some(&task.id),
                        Some("precedence"),
                        format!("unknown task '{id}'"),
                    )
                    .about(id),
                );
            }
        }
        let named = [
            ("on_failure", "restore", &task.on_failure.restore),
            ("on_failure", "correct", &task.on_failure.correct),
        ];
        for (field, kind, list) in named {
            // A path of no tasks would leave the failed task neither retried nor passed.
            if list.as_ref().is_some_and(Vec::is_empty) {
                problems.push(Problem::new(
                    Some(&task.id),
                    Some(field),
                    format!("{kind} = [] names no template; leave {kind} out for the default path"),
                ));
            }
            for template in list.iter().flatten() {
                if job.template(template).is_none() {
                    problems.push(
                        Problem::new(
                            Some(&task.id),
                            Some(field),
                            format!("unknown recovery template '{template}'"),
                        )
                        .about(template),
                    );
                }
            }
        }
    }
}

fn check_values(job: &Job, problems: &mut Vec<Problem>) {
    for task in &job.tasks {
        if task.level < 1 {
            problems.push(Problem::new(
                Some(&task.id),
                Some("level"),
                format!("level {} is below 1", task.level),
            ));
        }
    }
    let durations = job
        .tasks
        .iter()
        .map(|t| (&t.id, t.duration))
        .chain(job.recovery_tasks.iter().map(|t| (&t.id, t.duration)));
    for (id, duration) in durations {
        if !(duration.is_finite() && duration >= 0.0) {
            problems.push(Problem::new(
                Some(id),
                Some("duration"),
                format!("duration {duration} is not a number of seconds >= 0"),
            ));
        }
    }
    if !job.tasks.is_empty() && !job.tasks.iter().any(|t| t.is_final) {
        problems.push(Problem::new(
            None,
            None,
            "no task is final: mark the task that finishes the job with final = true".into(),
        ));
    }
}

/// Cycles, and final tasks that can never become ready.
fn check_graph(job: &Job, problems: &mut Vec<Problem>) {
    let index: HashMap<&str, usize> = job
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    let mut graph = DiGraph::<usize, ()>::new();
    let nodes: Vec<_> = (0..job.tasks.len()).map(|i| graph.add_node(i)).collect();
    for (i, task) in job.tasks.iter().enumerate() {
        for id in task.precedence.task_ids() {
            if let Some(&p) = index.get(id) {
                graph.update_edge(nodes[p], nodes[i], ());
            }
        }
    }
    let mut in_cycle = vec![false; job.tasks.len()];
    let mut cycles: Vec<Vec<usize>> = tarjan_scc(&graph)
        .into_iter()
        .filter(|scc| scc.len() > 1 || graph.contains_edge(scc[0], scc[0]))
        .map(|scc| {
            let mut members: Vec<usize> = scc.iter().map(|n| graph[*n]).collect();
            members.sort_unstable();
            members
        })
        .collect();
    cycles.sort();
    for cycle in &cycles {
        cycle.iter().for_each(|&i| in_cycle[i] = true);
        let names: Vec<&str> = cycle.iter().map(|&i| job.tasks[i].id.as_str()).collect();
        problems.push(
            Problem::new(
                Some(names[0]),
                Some("precedence"),
                format!("precedence cycle through {}", names.join(", ")),
            )
            .involving(names[1..].iter().copied()),
        );
    }

    // A task can become ready when its formula can hold over tasks that can be done; a
    // fixpoint, since cyclic tasks never can.
    let mut doable = vec![false; job.tasks.len()];
    loop {
        let mut changed = false;
        for (i, task) in job.tasks.iter().enumerate() {
            if !doable[i] && !in_cycle[i] {
                let holds = |id: &str| index.get(id).is_some_and(|&p| doable[p]);
                if task.precedence.eval(&holds) {
                    doable[i] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    for (i, task) in job.tasks.iter().enumerate() {
        if !task.is_final || doable[i] {
            continue;
        }
        // An unknown id is reported on its own; only a known blocker says more.
        let ids = task.precedence.task_ids();
        if ids.iter().any(|id| !index.contains_key(id)) {
            continue;
        }
        let blocker = ids
            .into_iter()
            .find(|id| index.get(id).is_some_and(|&p| !doable[p]))
            .unwrap_or(task.id.as_str());
        problems.push(
            Problem::new(
                Some(&task.id),
                Some("precedence"),
                format!(
                    "final task can never become ready: it waits for {blocker}, which can never be done"
                ),
            )
            .involving([blocker].into_iter().filter(|b| *b != task.id)),
        );
    }
}
