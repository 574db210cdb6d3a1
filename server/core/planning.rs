//! A job as a planning instance (docs/planner.md, the instance file), so the team-level
//! planner serves the cell: each task a node, each alternative of its precedence an action
//! producing it, done by the task's actor in the task's duration. Also the rest of a
//! running job (docs/scheduling.md, the policy): done tasks exist from the start, running
//! tasks are ready when their actor is free again, absent actors and tasks above the level
//! cannot be planned.

use std::collections::BTreeMap;

use super::job::{Job, Task};
use crate::planner::instance::{ActionSpec, Instance, NodeSpec};

/// A task has at most this many alternatives in an instance (their disjunctive form).
const MAX_ALTERNATIVES: usize = 64;

/// The node every task with no precedence waits for.
const START: &str = "start";
/// The node finished by any final task, when there are several.
const FINISHED: &str = "finished";

/// How far a run has come, for planning the rest of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Progress {
    /// Not started (or not needed any more): planned from scratch.
    Open,
    Done,
    /// Running, this many seconds still to go.
    Running(f64),
    /// Failed or discarded: no way through it.
    Closed,
}

/// Who can do what now: `None` when the task cannot be planned now (actor absent, or above
/// the operator's level); otherwise its duration for its actor.
pub(crate) type Durations<'a> = &'a dyn Fn(&Task) -> Option<f64>;

/// The whole job, from scratch, with nominal durations; refused, naming the first task,
/// when a precedence has more alternatives than an instance takes.
pub(crate) fn instance(job: &Job) -> Result<Instance, String> {
    if let Some(task) = job
        .tasks
        .iter()
        .find(|t| t.precedence.alternatives(MAX_ALTERNATIVES).is_none())
    {
        return Err(format!(
            "{}: precedence: written out as an OR of ANDs it has more than \
             {MAX_ALTERNATIVES} alternatives; a planning instance takes at most \
             {MAX_ALTERNATIVES} per task",
            task.id
        ));
    }
    let open = vec![Progress::Open; job.tasks.len()];
    let agents: Vec<String> = job.actors.iter().map(|a| a.id.clone()).collect();
    Ok(remaining(&agents, &job.tasks, &open, &|t: &Task| {
        Some(t.duration)
    }))
}

/// The rest of a run: `tasks` (the job's, with inserted recovery tasks) in `progress`, for
/// the team of `agents` (the job's actors).
pub(crate) fn remaining(
    agents: &[String],
    tasks: &[Task],
    progress: &[Progress],
    durations: Durations<'_>,
) -> Instance {
    let mut nodes = vec![NodeSpec {
        id: START.into(),
        parts: vec![START.into()],
    }];
    let mut actions = Vec::new();
    let mut release = BTreeMap::new();
    let only = |actor: &str, seconds: Option<f64>| -> BTreeMap<String, Option<f64>> {
        agents
            .iter()
            .map(|a| (a.clone(), if a == actor { seconds } else { None }))
            .collect()
    };
    for (task, progress) in tasks.iter().zip(progress) {
        let parts = match progress {
            // Done: one part, so it exists from the start.
            Progress::Done => vec![task.id.clone()],
            _ => vec![task.id.clone(), START.into()],
        };
        nodes.push(NodeSpec {
            id: task.id.clone(),
            parts,
        });
        match progress {
            Progress::Done | Progress::Closed => {}
            Progress::Running(left) => {
                // Ready once its actor is free again: the actor is released then.
                release.insert(task.actor.clone(), left.max(0.0));
                actions.push(ActionSpec {
                    id: task.id.clone(),
                    output: task.id.clone(),
                    inputs: vec![START.into()],
                    cost: only(&task.actor, Some(0.0)),
                    handover: BTreeMap::new(),
                });
            }
            Progress::Open => {
                let alternatives = task
                    .precedence
                    .alternatives(MAX_ALTERNATIVES)
                    .unwrap_or_default();
                let many = alternatives.len() > 1;
                for (i, set) in alternatives.into_iter().enumerate() {
                    let inputs = if set.is_empty() {
                        vec![START.into()]
                    } else {
                        set
                    };
                    actions.push(ActionSpec {
                        id: if many {
                            format!("{}#{}", task.id, i + 1)
                        } else {
                            task.id.clone()
                        },
                        output: task.id.clone(),
                        inputs,
                        cost: only(&task.actor, durations(task)),
                        handover: BTreeMap::new(),
                    });
                }
            }
        }
    }
    let finals: Vec<&Task> = tasks.iter().filter(|t| t.is_final).collect();
    let root = match finals.as_slice() {
        [single] => single.id.clone(),
        _ => {
            nodes.push(NodeSpec {
                id: FINISHED.into(),
                parts: vec![FINISHED.into(), START.into()],
            });
            for f in &finals {
                actions.push(ActionSpec {
                    id: format!("{FINISHED}#{}", f.id),
                    output: FINISHED.into(),
                    inputs: vec![f.id.clone()],
                    cost: agents.iter().map(|a| (a.clone(), Some(0.0))).collect(),
                    handover: BTreeMap::new(),
                });
            }
            FINISHED.into()
        }
    };
    Instance {
        agents: agents.to_vec(),
        nodes,
        root,
        actions,
        release,
    }
}

/// The task an action of an instance made here does (`None` for the finishing actions).
pub(crate) fn task_of(action: &str) -> Option<&str> {
    if action.starts_with(FINISHED) && action.contains('#') {
        return None;
    }
    Some(action.split('#').next().unwrap_or(action))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::precedence::Formula;
    use crate::planner::{self, Objective, Options};

    fn ids(job: &Job) -> Vec<String> {
        job.actors.iter().map(|a| a.id.clone()).collect()
    }

    fn reference() -> Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap()
    }

    #[test]
    fn the_reference_job_is_an_instance_with_a_node_per_task_and_an_action_per_alternative() {
        let job = reference();
        let instance = instance(&job).unwrap();
        assert_eq!(instance.nodes.len(), 1 + job.tasks.len());
        // T10, T14 and T15 have two alternatives each.
        assert_eq!(instance.actions.len(), job.tasks.len() + 3);
        assert_eq!(instance.root, "T15");
        let problem = instance.validate().expect("a valid instance");
        assert_eq!(problem.agents, ["operator", "panda"]);
    }

    #[test]
    fn the_planner_finds_the_quickest_way_through_the_reference_job() {
        let problem = instance(&reference()).unwrap().validate().unwrap();
        let outcome = planner::solve(&problem, Objective::Makespan, Options::default());
        assert!(outcome.optimal);
        // T1 2 + T2 8 + robot T3..T6 22 + expert wiring T14 12 + T15 3 = 47 s.
        assert_eq!(outcome.cost, Some(47.0));
    }

    #[test]
    fn a_task_with_more_alternatives_than_an_instance_takes_is_refused_by_name() {
        let mut job = reference();
        let pairs: Vec<String> = (0..7)
            .map(|i| format!("(T{} | T{})", 2 * i + 1, 2 * i + 2))
            .collect();
        job.tasks[14].precedence = Formula::parse(&pairs.join(" & ")).unwrap();
        let refused = instance(&job).unwrap_err();
        assert!(
            refused
                .starts_with("T15: precedence: written out as an OR of ANDs it has more than 64"),
            "{refused}"
        );
    }

    #[test]
    fn the_rest_of_a_run_plans_around_the_absent_robot() {
        let job = reference();
        let mut progress = vec![Progress::Open; job.tasks.len()];
        progress[0] = Progress::Done;
        progress[1] = Progress::Done;
        let level1 = |t: &Task| (t.actor != "panda" && t.level <= 1).then_some(t.duration);
        let problem = remaining(&ids(&job), &job.tasks, &progress, &level1)
            .validate()
            .unwrap();
        let outcome = planner::solve(&problem, Objective::Makespan, Options::default());
        // T7..T9 30 s, T10..T13 20 s, T15 3 s.
        assert_eq!(outcome.cost, Some(53.0));
        assert_eq!(task_of("T10#2"), Some("T10"));
        assert_eq!(task_of("finished#T15"), None);
    }

    #[test]
    fn a_running_task_holds_its_actor_until_it_ends() {
        let job = reference();
        let mut progress = vec![Progress::Open; job.tasks.len()];
        progress[0] = Progress::Done;
        progress[1] = Progress::Running(3.0);
        let instance = remaining(&ids(&job), &job.tasks, &progress, &|t: &Task| {
            Some(t.duration)
        });
        assert_eq!(instance.release.get("operator"), Some(&3.0));
        let problem = instance.validate().expect("a valid instance");
        let outcome = planner::solve(&problem, Objective::Makespan, Options::default());
        assert!(outcome.optimal);
        // T2 ends at 3 (an action of cost 0 once the operator is released), robot T3..T6
        // 22 s, expert wiring T14 12 s, T15 3 s: 3 + 22 + 12 + 3 = 40 s. Nothing is quicker:
        // everything waits for T2, the connectors take 22 s at best (30 s by hand), the
        // wiring 12 s at best (20 s one by one), then T15.
        assert_eq!(outcome.cost, Some(40.0));
        assert_eq!(outcome.plan.check(&problem, Objective::Makespan), Ok(()));
    }
}
