//! Operator expertise estimated from logged runs: the rule that promotes or demotes an
//! operator's level for a job, with the evidence behind each change. Pure: the caller
//! gives the operator's runs of the job and the time of the last change of level.
//!
//! The rule, all of its numbers settings:
//! - **Promote** from L to L+1 (up to the highest level the job uses) after the last
//!   `promote_after` runs at level L since the last change all finished, with no failure
//!   reported on the operator's own tasks, and each with the operator's median task time
//!   within `tolerance` of nominal (actual / nominal <= 1 + tolerance).
//! - **Demote** from L to L-1 (not below 1) when `demote_failures` of the last
//!   `demote_window` runs since the last change had failures on the operator's tasks, or
//!   when the operator has not run the job for `stale_days`.
//! - Only runs *after* the last change count, whoever made it: a supervisor's override is
//!   never undone by the evidence it overrode, only by fresh runs that meet the rule again.

use serde::Serialize;

#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub promote_after: usize,
    pub tolerance: f64,
    pub demote_failures: usize,
    pub demote_window: usize,
    pub stale_days: f64,
}

impl Default for Rule {
    fn default() -> Rule {
        Rule {
            promote_after: 5,
            tolerance: 0.20,
            demote_failures: 2,
            demote_window: 3,
            stale_days: 90.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Finished,
    Blocked,
    Aborted,
}

/// One logged run of the job by the operator.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    pub run: i64,
    /// When the run ended, in seconds (any epoch, the same as `now` and `since`).
    pub at: f64,
    pub level: u32,
    pub outcome: Outcome,
    /// Failures reported on the operator's own tasks.
    pub operator_failures: u32,
    /// Median over the operator's tasks of actual / nominal duration; `None` when the
    /// operator did none of their tasks (with a nominal time) in the run.
    pub time_ratio: Option<f64>,
}

/// What the rule weighs of a run's executions of the operator's tasks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// Failures reported on the operator's own tasks.
    pub operator_failures: u32,
    /// Median over the operator's tasks done of actual / nominal duration; `None` if none.
    pub time_ratio: Option<f64>,
}

/// One execution of an operator's task, as the rule weighs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attempt {
    Failed,
    /// Done in `actual` seconds; a task with no nominal time gives no ratio.
    Done {
        actual: f64,
        nominal: f64,
    },
    /// Cancelled or still running: not weighed.
    Neither,
}

impl Figures {
    /// The figures of a run from the operator's executions in it.
    pub fn of(attempts: impl IntoIterator<Item = Attempt>) -> Figures {
        let mut failures: u32 = 0;
        let mut ratios = Vec::new();
        for attempt in attempts {
            match attempt {
                Attempt::Failed => failures = failures.saturating_add(1),
                Attempt::Done { actual, nominal } if nominal > 0.0 => {
                    ratios.push(actual / nominal);
                }
                _ => {}
            }
        }
        Figures {
            operator_failures: failures,
            time_ratio: median(&mut ratios),
        }
    }
}

/// The median of some numbers (the mean of the middle two for an even count).
pub fn median(values: &mut [f64]) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(values[n / 2]),
        _ => Some((values[n / 2 - 1] + values[n / 2]) / 2.0),
    }
}

/// A change of level, with its reason and the runs it rests on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    pub from: u32,
    pub to: u32,
    pub reason: String,
    pub evidence: Vec<i64>,
}

/// What the rule says about an operator at `level` for a job whose highest task level is
/// `top_level`, given their runs of it (oldest first), the time of the last change of
/// level and now. `None`: the level stays.
pub(crate) fn assess(
    rule: &Rule,
    level: u32,
    top_level: u32,
    runs: &[RunRecord],
    since: f64,
    now: f64,
) -> Option<Change> {
    let last_run = runs.iter().map(|r| r.at).fold(f64::NEG_INFINITY, f64::max);
    let idle_days = (now - last_run.max(since)) / 86_400.0;
    if level > 1 && idle_days >= rule.stale_days {
        return Some(Change {
            from: level,
            to: level - 1,
            reason: format!(
                "no run of this job for {idle_days:.0} days (the rule demotes after {:.0})",
                rule.stale_days
            ),
            evidence: runs.last().map(|r| vec![r.run]).unwrap_or_default(),
        });
    }
    let fresh: Vec<&RunRecord> = runs.iter().filter(|r| r.at > since).collect();

    let window = &fresh[fresh.len().saturating_sub(rule.demote_window)..];
    let failing: Vec<&RunRecord> = window
        .iter()
        .copied()
        .filter(|r| r.operator_failures > 0)
        .collect();
    if level > 1 && failing.len() >= rule.demote_failures {
        return Some(Change {
            from: level,
            to: level - 1,
            reason: format!(
                "{} of the last {} runs had failures on the operator's tasks (the rule demotes at {})",
                failing.len(),
                window.len(),
                rule.demote_failures
            ),
            evidence: failing.iter().map(|r| r.run).collect(),
        });
    }

    // A run in which the operator did none of their tasks (the robot did them all, say)
    // says nothing of their pace: it is left out, unless it had failures of theirs.
    let weighs = |r: &&RunRecord| r.time_ratio.is_some() || r.operator_failures > 0;
    let at_level: Vec<&RunRecord> = fresh
        .iter()
        .copied()
        .filter(|r| r.level == level)
        .filter(weighs)
        .collect();
    if level >= top_level || at_level.len() < rule.promote_after {
        return None;
    }
    let last = &at_level[at_level.len() - rule.promote_after..];
    let qualifies = |r: &&RunRecord| {
        r.outcome == Outcome::Finished
            && r.operator_failures == 0
            && r.time_ratio
                .is_some_and(|ratio| ratio <= 1.0 + rule.tolerance)
    };
    if !last.iter().all(qualifies) {
        return None;
    }
    let worst = last.iter().filter_map(|r| r.time_ratio).fold(0.0, f64::max);
    Some(Change {
        from: level,
        to: level + 1,
        reason: format!(
            "the last {} runs at level {level} finished with no failure on the operator's tasks, \
             median task time at most {:.0}% of nominal (the rule allows {:.0}%)",
            rule.promote_after,
            worst * 100.0,
            (1.0 + rule.tolerance) * 100.0
        ),
        evidence: last.iter().map(|r| r.run).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good(run: i64, at: f64) -> RunRecord {
        RunRecord {
            run,
            at,
            level: 1,
            outcome: Outcome::Finished,
            operator_failures: 0,
            time_ratio: Some(1.1),
        }
    }

    #[test]
    fn the_figures_count_failures_and_take_the_median_ratio_of_the_tasks_done() {
        let figures = Figures::of([
            Attempt::Done {
                actual: 12.0,
                nominal: 10.0,
            },
            Attempt::Failed,
            Attempt::Done {
                actual: 5.0,
                nominal: 0.0,
            },
            Attempt::Neither,
            Attempt::Done {
                actual: 9.0,
                nominal: 10.0,
            },
        ]);
        assert_eq!(figures.operator_failures, 1);
        let ratio = figures.time_ratio.expect("a ratio");
        assert!((ratio - 1.05).abs() < 1e-12, "{figures:?}");
        assert_eq!(Figures::of([]).time_ratio, None, "nothing done");
    }

    #[test]
    fn an_operator_is_promoted_after_the_fifth_qualifying_run() {
        let rule = Rule::default();
        let runs: Vec<RunRecord> = (1..=5).map(|i| good(i, i as f64)).collect();
        assert_eq!(assess(&rule, 1, 2, &runs[..4], 0.0, 4.0), None);
        let change = assess(&rule, 1, 2, &runs, 0.0, 5.0).expect("promoted");
        assert_eq!((change.from, change.to), (1, 2));
        assert_eq!(change.evidence, [1, 2, 3, 4, 5]);
        assert!(
            change.reason.contains("at most 110% of nominal"),
            "{}",
            change.reason
        );
    }

    #[test]
    fn a_run_with_an_operator_failure_or_too_slow_stops_the_promotion() {
        let rule = Rule::default();
        let mut runs: Vec<RunRecord> = (1..=5).map(|i| good(i, i as f64)).collect();
        runs[2].operator_failures = 1;
        assert_eq!(assess(&rule, 1, 2, &runs, 0.0, 5.0), None);
        runs[2].operator_failures = 0;
        runs[3].time_ratio = Some(1.25);
        assert_eq!(assess(&rule, 1, 2, &runs, 0.0, 5.0), None);
        runs[3].time_ratio = Some(1.2);
        assert!(
            assess(&rule, 1, 2, &runs, 0.0, 5.0).is_some(),
            "within 20% exactly"
        );
    }

    #[test]
    fn a_run_in_which_the_operator_did_none_of_their_tasks_is_no_evidence_either_way() {
        let rule = Rule::default();
        let mut runs: Vec<RunRecord> = (1..=5).map(|i| good(i, i as f64)).collect();
        runs[2].time_ratio = None; // the robot did every task of that run
        assert_eq!(
            assess(&rule, 1, 2, &runs, 0.0, 5.0),
            None,
            "four runs say something of the operator, not five"
        );
        runs.push(good(6, 6.0));
        let change = assess(&rule, 1, 2, &runs, 0.0, 6.0).expect("promoted");
        assert_eq!(change.evidence, [1, 2, 4, 5, 6]);
        runs[5].time_ratio = None;
        runs[5].operator_failures = 1;
        assert_eq!(
            assess(&rule, 1, 2, &runs, 0.0, 6.0),
            None,
            "a failure of theirs still counts"
        );
    }

    #[test]
    fn nobody_is_promoted_past_the_highest_level_the_job_uses() {
        let runs: Vec<RunRecord> = (1..=5)
            .map(|i| RunRecord {
                level: 2,
                ..good(i, i as f64)
            })
            .collect();
        assert_eq!(assess(&Rule::default(), 2, 2, &runs, 0.0, 5.0), None);
    }

    #[test]
    fn repeated_operator_failures_demote() {
        let mut runs: Vec<RunRecord> = (1..=3)
            .map(|i| RunRecord {
                level: 2,
                ..good(i, i as f64)
            })
            .collect();
        runs[0].operator_failures = 1;
        runs[2].operator_failures = 2;
        let change = assess(&Rule::default(), 2, 2, &runs, 0.0, 3.0).expect("demoted");
        assert_eq!((change.to, change.evidence), (1, vec![1, 3]));
        assert_eq!(
            assess(&Rule::default(), 1, 2, &runs, 0.0, 3.0),
            None,
            "not below 1"
        );
    }

    #[test]
    fn a_long_time_without_the_job_demotes() {
        let runs = [RunRecord {
            level: 2,
            ..good(7, 0.0)
        }];
        let change = assess(&Rule::default(), 2, 2, &runs, 0.0, 100.0 * 86_400.0).expect("demoted");
        assert!(
            change.reason.starts_with("no run of this job for 100 days"),
            "{}",
            change.reason
        );
    }

    #[test]
    fn an_override_is_not_undone_by_the_runs_before_it() {
        // Five good runs at level 1, then a supervisor sets level 1 again at t = 10 (say,
        // after a complaint): the same five runs do not promote.
        let runs: Vec<RunRecord> = (1..=5).map(|i| good(i, i as f64)).collect();
        assert_eq!(assess(&Rule::default(), 1, 2, &runs, 10.0, 11.0), None);
        // Two failing runs before a supervisor promotes do not demote afterwards.
        let mut failing: Vec<RunRecord> = (1..=3)
            .map(|i| RunRecord {
                level: 2,
                ..good(i, i as f64)
            })
            .collect();
        failing[0].operator_failures = 1;
        failing[1].operator_failures = 1;
        assert_eq!(assess(&Rule::default(), 2, 2, &failing, 2.5, 3.0), None);
    }
}
