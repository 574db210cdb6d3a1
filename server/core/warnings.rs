//! The warnings of a job check (docs/scheduling.md, ways of finishing): every alternative no minimal way
//! of finishing needs, and every task no final task can be reached from, each saying why,
//! in the engineer's words. They never make a job invalid: the scheduler simply never
//! gives that work (`minimal` takes it out of the graph). Placing them in the file is the
//! job-file reader's part.

use super::job::Job;
use super::minimal::{self, DeadWhy, Why};
use super::precedence::Formula;
use super::validate::Problem;

/// The warnings about a valid job, in definition order.
pub(crate) fn of(job: &Job) -> Vec<Problem> {
    let ids: Vec<&str> = job.tasks.iter().map(|t| t.id.as_str()).collect();
    let formulas: Vec<&Formula> = job.tasks.iter().map(|t| &t.precedence).collect();
    let finals: Vec<bool> = job.tasks.iter().map(|t| t.is_final).collect();
    let reduced = minimal::reduce(&ids, &formulas, &finals);
    let mut warnings = Vec::new();
    for r in &reduced.redundant {
        let task = &job.tasks[r.task];
        let alternative = quoted(&r.alternative);
        let message = match &r.why {
            Why::Repeated => {
                format!("the alternative {alternative} is written twice; it is one alternative")
            }
            Why::Suffices(other) => format!(
                "the alternative {alternative} is never needed: {} alone suffices",
                quoted(other)
            ),
            Why::Anyway(other) => format!(
                "the alternative {alternative} is never needed: {0} suffices, and the formula needs {0} anyway",
                quoted(other)
            ),
            Why::Through(other) => format!(
                "the alternative {alternative} is never needed: {0} alone suffices, since every way to {alternative} passes through {0}",
                quoted(other)
            ),
        };
        let atoms = task.precedence.task_ids();
        let first = atoms.get(r.first_atom).copied();
        let subject = first.map(|id| {
            let before = atoms[..r.first_atom].iter().filter(|&&a| a == id).count();
            (id, before)
        });
        warnings.push(Problem::warning(
            &task.id,
            Some("precedence"),
            subject,
            message,
        ));
    }
    for dead in &reduced.dead_ends {
        let message = match &dead.why {
            DeadWhy::Unused => {
                "leads to no final task: no task waits for it and it is not final, so it is never given"
                    .to_string()
            }
            DeadWhy::AfterFinal(first) => format!(
                "is final, but every way to it passes through {}, which finishes the job first, so it is never given",
                ids[*first]
            ),
            DeadWhy::Waiters(waiters) => {
                let reasons: Vec<String> = waiters
                    .iter()
                    .map(|&(w, leads_nowhere)| {
                        if leads_nowhere {
                            format!("{} waits for it but leads to none itself", ids[w])
                        } else {
                            format!(
                                "{} waits for it only in an alternative that is never needed",
                                ids[w]
                            )
                        }
                    })
                    .collect();
                format!(
                    "leads to no final task, so it is never given: {}",
                    reasons.join("; ")
                )
            }
        };
        warnings.push(Problem::warning(ids[dead.task], None, None, message));
    }
    warnings
}

/// A formula as a message quotes it: in parentheses when it has parts.
fn quoted(f: &Formula) -> String {
    match f {
        Formula::And(_) | Formula::Or(_) => format!("({f})"),
        _ => f.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::job::{Actor, ActorKind, Task};

    fn job(tasks: &[(&str, &str, bool)]) -> Job {
        Job {
            name: "warned".into(),
            description: None,
            actors: vec![Actor {
                id: "op".into(),
                kind: ActorKind::Human,
            }],
            tasks: tasks
                .iter()
                .map(|&(id, precedence, is_final)| {
                    let mut task = Task::new(id, id, "op");
                    task.precedence = Formula::parse(precedence).unwrap();
                    task.is_final = is_final;
                    task
                })
                .collect(),
            recovery_tasks: Vec::new(),
            serial: Default::default(),
        }
    }

    fn messages(job: &Job) -> Vec<String> {
        of(job).iter().map(ToString::to_string).collect()
    }

    #[test]
    fn a_redundant_alternative_is_warned_about_with_the_alternative_that_suffices() {
        let j = job(&[
            ("k3", "", false),
            ("k5", "", false),
            ("k6", "(k5 & k3) | k5", true),
        ]);
        assert_eq!(
            messages(&j),
            [
                "warning: k6: precedence: the alternative (k5 & k3) is never needed: k5 alone suffices",
                "warning: k3: leads to no final task, so it is never given: k6 waits for it only in an alternative that is never needed",
            ]
        );
    }

    #[test]
    fn an_implied_alternative_and_the_tasks_only_it_needed_are_warned_about() {
        let j = job(&[
            ("k6", "", false),
            ("k8", "", false),
            ("k10", "k8 & k6", false),
            ("k11", "k10 | k6", true),
        ]);
        assert_eq!(
            messages(&j),
            [
                "warning: k11: precedence: the alternative k10 is never needed: k6 alone suffices, since every way to k10 passes through k6",
                "warning: k8: leads to no final task, so it is never given: k10 waits for it but leads to none itself",
                "warning: k10: leads to no final task, so it is never given: k11 waits for it only in an alternative that is never needed",
            ]
        );
    }

    #[test]
    fn a_repeated_alternative_an_alternative_needed_anyway_and_a_later_final_are_warned_about() {
        let j = job(&[
            ("k0", "", false),
            ("k1", "k0 | k0", true),
            ("k2", "k0 & (k1 | k0)", false),
            ("k3", "k1", true),
            ("k4", "k2", false),
        ]);
        assert_eq!(
            messages(&j),
            [
                "warning: k1: precedence: the alternative k0 is written twice; it is one alternative",
                "warning: k2: precedence: the alternative k1 is never needed: k0 suffices, and the formula needs k0 anyway",
                "warning: k2: leads to no final task, so it is never given: k4 waits for it but leads to none itself",
                "warning: k3: is final, but every way to it passes through k1, which finishes the job first, so it is never given",
                "warning: k4: leads to no final task: no task waits for it and it is not final, so it is never given",
            ]
        );
    }

    #[test]
    fn the_reference_jobs_have_nothing_to_warn_about() {
        for text in [
            include_str!("../../examples/connector-box.toml"),
            include_str!("../../examples/connector-box-x2.toml"),
            include_str!("../../examples/connector-box-x2-manual.toml"),
            include_str!("../../examples/gearbox-cover.toml"),
        ] {
            let job = crate::core::jobfile::read(text).unwrap();
            assert_eq!(messages(&job), Vec::<String>::new(), "{}", job.name);
        }
    }
}
