//! A cost table applied to a job (docs/workbench.md, "A cost table for a job"): each task
//! whose id is an action of the table takes that action's cheapest agent as its actor, the
//! agent being the job's actor of the same id and kind. Pure: the capability file, its
//! table and the job in; the proposed moves, or why there are none.

use super::cost::{AgentKind, Capabilities, Table};
use crate::core::job::{ActorKind, Job};

/// How far a table's actions meet a job's tasks: a task meets the action of its id.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Coverage {
    /// The table's actions that are tasks of the job.
    pub matched: usize,
    pub actions: usize,
    /// The job's tasks the table has no row for, in the job's order.
    pub without_row: Vec<String>,
}

pub(crate) fn coverage(table: &Table, job: &Job) -> Coverage {
    Coverage {
        matched: table
            .rows
            .iter()
            .filter(|row| job.task(&row.action).is_some())
            .count(),
        actions: table.rows.len(),
        without_row: job
            .tasks
            .iter()
            .filter(|task| !table.rows.iter().any(|row| row.action == task.id))
            .map(|task| task.id.clone())
            .collect(),
    }
}

/// A task's actor, changed to its cheapest agent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Move {
    pub task: String,
    pub from: String,
    pub to: String,
}

/// Why a task keeps its actor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kept {
    /// The table has no action of the task's id.
    NoRow,
    /// No agent of the table can do the action.
    NoAgent,
}

impl Kept {
    pub(crate) fn reason(self) -> &'static str {
        match self {
            Kept::NoRow => "no row in the table",
            Kept::NoAgent => "no agent of the table can do it",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Proposal {
    pub coverage: Coverage,
    /// In the job's order; a task whose actor is its cheapest agent already is in neither.
    pub moves: Vec<Move>,
    pub kept: Vec<(String, Kept)>,
}

impl Proposal {
    /// The moves made on `job`. A task moved to a human loses its robot command, which a
    /// human's task may not carry.
    pub(crate) fn apply(&self, job: &mut Job) {
        for change in &self.moves {
            let human = job
                .actor(&change.to)
                .is_some_and(|a| a.kind == ActorKind::Human);
            if let Some(task) = job.tasks.iter_mut().find(|t| t.id == change.task) {
                task.actor = change.to.clone();
                if human {
                    task.robot = None;
                }
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub(crate) enum Refusal {
    #[error(
        "none of the table's {actions} actions is a task of this job: a task takes the row of \
         the action with its id"
    )]
    NoTaskMatches { actions: usize },
    #[error(
        "the table has {rows} rows for action '{action}', a task of this job: give each action \
         its own id"
    )]
    RepeatedAction { action: String, rows: usize },
    #[error(
        "agent '{agent}' of the table is not an actor of this job (its actors: {actors}), and it \
         is the cheapest for {tasks}: add it to the job's actors, or give it the id of one"
    )]
    NotAnActor {
        agent: String,
        actors: String,
        tasks: String,
    },
    #[error("agent '{agent}' is a {table} in the table but a {job} actor of this job")]
    OtherKind {
        agent: String,
        table: ActorKind,
        job: ActorKind,
    },
}

/// What the table proposes for `job`: every refusal at once, or the moves and the tasks
/// that keep their actor. `cell` is the file the table was worked out from.
pub(crate) fn propose(
    cell: &Capabilities,
    table: &Table,
    job: &Job,
) -> Result<Proposal, Vec<Refusal>> {
    let coverage = coverage(table, job);
    if coverage.matched == 0 {
        return Err(vec![Refusal::NoTaskMatches {
            actions: coverage.actions,
        }]);
    }
    let mut refusals = Vec::new();
    let (mut moves, mut kept) = (Vec::new(), Vec::new());
    // Per agent, the tasks it is the cheapest for.
    let mut wanted: Vec<Vec<&str>> = vec![Vec::new(); cell.agents.len()];
    for task in &job.tasks {
        let rows: Vec<_> = table.rows.iter().filter(|r| r.action == task.id).collect();
        match rows[..] {
            [] => kept.push((task.id.clone(), Kept::NoRow)),
            [row] => match row.agent {
                None => kept.push((task.id.clone(), Kept::NoAgent)),
                Some(agent) => {
                    wanted[agent].push(&task.id);
                    if cell.agents[agent].id != task.actor {
                        moves.push(Move {
                            task: task.id.clone(),
                            from: task.actor.clone(),
                            to: cell.agents[agent].id.clone(),
                        });
                    }
                }
            },
            _ => refusals.push(Refusal::RepeatedAction {
                action: task.id.clone(),
                rows: rows.len(),
            }),
        }
    }
    for (agent, tasks) in cell.agents.iter().zip(&wanted) {
        if tasks.is_empty() {
            continue;
        }
        let kind = match agent.kind {
            AgentKind::Human => ActorKind::Human,
            AgentKind::Robot => ActorKind::Robot,
        };
        match job.actor(&agent.id) {
            None => refusals.push(Refusal::NotAnActor {
                agent: agent.id.clone(),
                actors: job
                    .actors
                    .iter()
                    .map(|a| a.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                tasks: tasks.join(", "),
            }),
            Some(actor) if actor.kind != kind => refusals.push(Refusal::OtherKind {
                agent: agent.id.clone(),
                table: kind,
                job: actor.kind,
            }),
            Some(_) => {}
        }
    }
    if refusals.is_empty() {
        Ok(Proposal {
            coverage,
            moves,
            kept,
        })
    } else {
        Err(refusals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::cost::{Entry, Row};
    use crate::capability::file;
    use crate::core::job::{Actor, RobotCommand, Task};

    const CELL: &str = include_str!("../../examples/aluminium-structure.capabilities.toml");

    /// The reference cell, and a table whose rows name `rows`' actions and cheapest agents
    /// (the indices are costly to work out and play no part here).
    fn cell_and_table(rows: &[(&str, Option<usize>)]) -> (Capabilities, Table) {
        let cell = file::read(CELL, |name| Err(name.into())).expect("the reference cell");
        let free = Entry {
            complexity: 0.0,
            dexterity: 1.0,
            effort: Some(0.0),
            cost: 0.0,
        };
        let table = Table {
            agents: cell.agents.iter().map(|a| a.id.clone()).collect(),
            rows: rows
                .iter()
                .map(|(action, agent)| Row {
                    action: action.to_string(),
                    entries: vec![free.clone(); cell.agents.len()],
                    agent: *agent,
                })
                .collect(),
        };
        (cell, table)
    }

    /// A job of the operator and the Panda whose tasks are `tasks` (id, actor).
    fn job(tasks: &[(&str, &str)]) -> Job {
        Job {
            name: "Aluminium structure".into(),
            description: None,
            actors: vec![
                Actor {
                    id: "operator".into(),
                    kind: ActorKind::Human,
                },
                Actor {
                    id: "panda".into(),
                    kind: ActorKind::Robot,
                },
            ],
            tasks: tasks
                .iter()
                .map(|(id, actor)| Task::new(id, "A task", actor))
                .collect(),
            recovery_tasks: Vec::new(),
            serial: Default::default(),
        }
    }

    const PANDA: Option<usize> = Some(0);
    const OPERATOR: Option<usize> = Some(1);

    #[test]
    fn each_task_with_a_row_takes_its_cheapest_agent_and_the_others_keep_theirs() {
        let (cell, table) = cell_and_table(&[
            ("place-sp", PANDA),
            ("align-cj", OPERATOR),
            ("screw-cj", None),
            ("not-a-task", PANDA),
        ]);
        let job = job(&[
            ("start", "operator"),
            ("place-sp", "operator"),
            ("align-cj", "operator"),
            ("screw-cj", "panda"),
        ]);
        let proposal = propose(&cell, &table, &job).expect("a proposal");
        assert_eq!(
            proposal.coverage,
            Coverage {
                matched: 3,
                actions: 4,
                without_row: vec!["start".into()],
            }
        );
        assert_eq!(
            proposal.moves,
            [Move {
                task: "place-sp".into(),
                from: "operator".into(),
                to: "panda".into(),
            }],
            "align-cj has its cheapest agent already"
        );
        assert_eq!(
            proposal.kept,
            [
                ("start".to_string(), Kept::NoRow),
                ("screw-cj".to_string(), Kept::NoAgent),
            ]
        );
    }

    #[test]
    fn a_task_moved_to_a_human_loses_its_robot_command_and_one_moved_to_a_robot_keeps_its_level() {
        let (cell, table) = cell_and_table(&[("hold-cj", OPERATOR), ("place-lp", PANDA)]);
        let mut job = job(&[("hold-cj", "panda"), ("place-lp", "operator")]);
        job.tasks[0].robot = Some(RobotCommand {
            skill: "hold".into(),
            params: Default::default(),
        });
        job.tasks[1].level = 2;
        let proposal = propose(&cell, &table, &job).expect("a proposal");
        proposal.apply(&mut job);
        assert_eq!(
            (job.tasks[0].actor.as_str(), &job.tasks[0].robot),
            ("operator", &None)
        );
        assert_eq!(
            (job.tasks[1].actor.as_str(), job.tasks[1].level),
            ("panda", 2)
        );
    }

    #[test]
    fn a_job_with_no_task_of_the_tables_actions_is_refused() {
        let (cell, table) = cell_and_table(&[("place-sp", PANDA), ("align-cj", OPERATOR)]);
        let refused = propose(&cell, &table, &job(&[("K1", "operator")]));
        assert_eq!(refused, Err(vec![Refusal::NoTaskMatches { actions: 2 }]));
    }

    #[test]
    fn an_agent_that_would_take_a_task_must_be_an_actor_of_the_job_of_the_same_kind() {
        let (mut cell, table) = cell_and_table(&[("place-sp", PANDA), ("align-cj", OPERATOR)]);
        cell.agents[0].id = "ur5".into();
        cell.agents[1].kind = AgentKind::Robot;
        let refused = propose(
            &cell,
            &table,
            &job(&[("place-sp", "operator"), ("align-cj", "operator")]),
        )
        .expect_err("refused");
        let said: Vec<String> = refused.iter().map(ToString::to_string).collect();
        assert_eq!(
            said,
            [
                "agent 'ur5' of the table is not an actor of this job (its actors: operator, \
                 panda), and it is the cheapest for place-sp: add it to the job's actors, or \
                 give it the id of one",
                "agent 'operator' is a robot in the table but a human actor of this job",
            ]
        );
        let (mut cell, table) = cell_and_table(&[("align-cj", OPERATOR)]);
        cell.agents[0].id = "ur5".into();
        assert!(
            propose(&cell, &table, &job(&[("align-cj", "panda")])).is_ok(),
            "an agent that takes no task is not asked about"
        );
    }

    #[test]
    fn an_action_listed_twice_for_a_task_is_refused_by_name() {
        let (cell, table) = cell_and_table(&[("hold-cj", PANDA), ("hold-cj", OPERATOR)]);
        let refused = propose(&cell, &table, &job(&[("hold-cj", "operator")]));
        assert_eq!(
            refused,
            Err(vec![Refusal::RepeatedAction {
                action: "hold-cj".into(),
                rows: 2,
            }])
        );
    }
}
