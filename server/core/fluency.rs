//! The objective fluency metrics of a run (docs/review.md, the fluency metrics, after
//! Hoffman 2019), computed from its task executions. Pure arithmetic on intervals: the caller
//! gives each execution's actor, kind of actor, start, end and the moment its precedence
//! became true.

use std::collections::BTreeMap;

use serde::Serialize;

use super::job::ActorKind;
use super::precedence::Formula;

/// One task execution, on the run's clock (seconds from its first dispatch).
#[derive(Debug, Clone, PartialEq)]
pub struct Execution {
    pub task: String,
    pub actor: String,
    pub kind: ActorKind,
    pub start: f64,
    pub end: f64,
    /// When its precedence became true (at or before `start`).
    pub ready: f64,
    /// Since when its actor was there to do it: the run's start, or the moment it came back
    /// after leaving (at or before `start`). Time away is no waiting.
    pub available: f64,
    pub failed: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fluency {
    /// T: from the first dispatch to the end of the last task.
    pub makespan: f64,
    pub h_idle: f64,
    pub r_idle: f64,
    pub c_act: f64,
    /// Functional delay over all actors, divided by T.
    pub f_del: f64,
    pub per_actor: BTreeMap<String, ActorFigures>,
    pub tasks: usize,
    pub failures: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActorFigures {
    pub busy: f64,
    pub idle: f64,
    /// Seconds waiting, ready to work, for another actor's task.
    pub delay: f64,
    /// `delay` divided by T.
    pub f_del: f64,
}

/// The metrics of a run's executions; all zero for a run with none.
pub fn metrics(executions: &[Execution]) -> Fluency {
    let t0 = executions
        .iter()
        .map(|e| e.start)
        .fold(f64::INFINITY, f64::min);
    let t0 = if t0.is_finite() { t0 } else { 0.0 };
    let makespan = executions.iter().map(|e| e.end - t0).fold(0.0, f64::max);
    let share = |x: f64| if makespan > 0.0 { x / makespan } else { 0.0 };
    let of_kind = |kind: ActorKind| -> Vec<(f64, f64)> {
        union(
            executions
                .iter()
                .filter(|e| e.kind == kind)
                .map(|e| (e.start, e.end))
                .collect(),
        )
    };
    let (human, robot) = (of_kind(ActorKind::Human), of_kind(ActorKind::Robot));

    let mut per_actor = BTreeMap::new();
    let mut by_actor: BTreeMap<&str, Vec<&Execution>> = BTreeMap::new();
    executions
        .iter()
        .for_each(|e| by_actor.entry(e.actor.as_str()).or_default().push(e));
    for (actor, mut list) in by_actor {
        list.sort_by(|a, b| a.start.total_cmp(&b.start));
        let busy = length(&union(list.iter().map(|e| (e.start, e.end)).collect()));
        let delay = waits(&list, t0)
            .iter()
            .fold(0.0, |sum, (from, e)| sum + (e.start - from));
        let figures = ActorFigures {
            busy,
            idle: (makespan - busy).max(0.0),
            delay,
            f_del: share(delay),
        };
        per_actor.insert(actor.to_string(), figures);
    }
    let total_delay = per_actor.values().fold(0.0, |sum, a| sum + a.delay);
    Fluency {
        makespan,
        h_idle: 1.0 - share(length(&human)),
        r_idle: 1.0 - share(length(&robot)),
        c_act: share(length(&intersection(&human, &robot))),
        f_del: share(total_delay),
        per_actor,
        tasks: executions.len(),
        failures: executions.iter().filter(|e| e.failed).count(),
    }
}

/// The stretches one actor waited, ready to work, for another actor's task: before each of
/// its executions (sorted by start) whose task became ready after the actor was free (done
/// with its last task and present), from that moment to the start. F-DEL adds them up; the
/// timeline hatches them.
pub fn waits<'e>(mine: &[&'e Execution], t0: f64) -> Vec<(f64, &'e Execution)> {
    let mut free = t0;
    let mut out = Vec::new();
    for &e in mine {
        free = free.max(e.available);
        if e.ready > free && e.start > free {
            out.push((free, e));
        }
        free = free.max(e.end);
    }
    out
}

/// When a precedence formula became true, given when each task ended (`None`: not yet).
pub(crate) fn ready_time(formula: &Formula, ended: &impl Fn(&str) -> Option<f64>) -> Option<f64> {
    match formula {
        Formula::True => Some(0.0),
        Formula::Task(id) => ended(id),
        Formula::And(parts) => parts
            .iter()
            .map(|p| ready_time(p, ended))
            .try_fold(0.0, |acc, t| t.map(|t| f64::max(acc, t))),
        Formula::Or(parts) => parts
            .iter()
            .filter_map(|p| ready_time(p, ended))
            .reduce(f64::min),
    }
}

/// Sorted, disjoint intervals covering the same time.
fn union(mut intervals: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (s, e) in intervals {
        match out.last_mut() {
            Some(last) if s <= last.1 => last.1 = last.1.max(e),
            _ => out.push((s, e)),
        }
    }
    out
}

fn intersection(a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let (s, e) = (a[i].0.max(b[j].0), a[i].1.min(b[j].1));
        if s < e {
            out.push((s, e));
        }
        if a[i].1 < b[j].1 { i += 1 } else { j += 1 }
    }
    out
}

fn length(intervals: &[(f64, f64)]) -> f64 {
    intervals.iter().fold(0.0, |sum, (s, e)| sum + (e - s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        task: &str,
        actor: &str,
        kind: ActorKind,
        start: f64,
        end: f64,
        ready: f64,
    ) -> Execution {
        Execution {
            task: task.into(),
            actor: actor.into(),
            kind,
            start,
            end,
            ready,
            available: 0.0,
            failed: false,
        }
    }

    /// A hand-made log, each figure below worked out by hand: the operator places a casing
    /// (0-4) while the robot waits for it; the robot fails once (4-6) and retries (6-10)
    /// while the operator waits; a helper's task overlaps the operator's; the robot waits
    /// for the operator again.
    #[test]
    fn the_metrics_of_a_hand_made_log() {
        use ActorKind::{Human, Robot};
        let mut failed = run("R1", "panda", Robot, 4.0, 6.0, 4.0);
        failed.failed = true;
        let log = vec![
            run("H1", "operator", Human, 0.0, 4.0, 0.0),
            failed,
            run("R1", "panda", Robot, 6.0, 10.0, 4.0),
            // Waits from 4 for R1 (ready at 10): 6 s of functional delay.
            run("H2", "operator", Human, 10.0, 14.0, 10.0),
            // Overlaps H2; the helper waited from the start (0) until it was ready: 12 s.
            run("H3", "helper", Human, 12.0, 16.0, 12.0),
            // The robot was free at 10, H2 ended at 14: waits 4 s.
            run("R2", "panda", Robot, 14.0, 20.0, 14.0),
        ];
        let m = metrics(&log);
        assert_eq!(m.makespan, 20.0);
        // Humans busy 0-4 and 10-16: 10 of 20.
        assert!((m.h_idle - 0.5).abs() < 1e-12, "{m:?}");
        // Robot busy 4-10 and 14-20: 12 of 20.
        assert!((m.r_idle - 0.4).abs() < 1e-12);
        // Both busy 14-16: 2 of 20.
        assert!((m.c_act - 0.1).abs() < 1e-12);
        assert_eq!(m.per_actor["operator"].delay, 6.0);
        // 0-4 waiting for the casing, 10-14 waiting for H2; not after its own failure.
        assert_eq!(m.per_actor["panda"].delay, 8.0);
        assert_eq!(m.per_actor["helper"].delay, 12.0);
        // Delays pile up past 1: (6 + 8 + 12) / 20.
        assert!((m.f_del - 1.3).abs() < 1e-12, "{}", m.f_del);
        assert_eq!((m.tasks, m.failures), (6, 1));
        assert_eq!(m.per_actor["panda"].busy, 12.0);
        assert_eq!(m.per_actor["panda"].idle, 8.0);
    }

    #[test]
    fn time_away_is_no_waiting() {
        use ActorKind::{Human, Robot};
        // The robot's task was ready at 2, but the robot was away from 1 until 9.
        let mut back = run("R1", "panda", Robot, 11.0, 15.0, 2.0);
        back.available = 9.0;
        let log = vec![run("H1", "operator", Human, 0.0, 2.0, 0.0), back.clone()];
        // Back at 9 and free, it started at 11 (its own start-up, not another's task).
        assert_eq!(metrics(&log).per_actor["panda"].delay, 0.0);
        // Had it been there all along, it would have waited from 2 to 11.
        back.available = 0.0;
        let log = vec![run("H1", "operator", Human, 0.0, 2.0, 0.0), back];
        assert_eq!(metrics(&log).per_actor["panda"].delay, 11.0);
    }

    #[test]
    fn an_empty_run_has_zero_metrics() {
        let m = metrics(&[]);
        assert_eq!((m.makespan, m.c_act, m.f_del), (0.0, 0.0, 0.0));
    }

    #[test]
    fn a_formula_becomes_true_at_its_earliest_complete_alternative() {
        let f = Formula::parse("(A & B) | C").unwrap();
        let ended = |id: &str| match id {
            "A" => Some(3.0),
            "B" => Some(7.0),
            "C" => Some(5.0),
            _ => None,
        };
        assert_eq!(ready_time(&f, &ended), Some(5.0));
        assert_eq!(ready_time(&Formula::parse("A & D").unwrap(), &ended), None);
    }
}
