//! The grace period of an actor that leaves while its task runs (docs/scheduling.md,
//! "An actor that leaves mid-task"): a small state machine beside the scheduler, with time
//! as an input. It learns from the events the run takes when an actor left with a task
//! running, says when its next deadline is ([`Presence::poll_timeout`]), and when that
//! time comes ([`Presence::handle_timeout`]) names the tasks whose actor did not come back
//! in time, each to be failed as restorable. The caller sleeps until the deadline (the cell
//! runtime on the wall clock, the simulator on its own) and logs the failure as an event,
//! so a replay of the log rebuilds the same run. Times are seconds on the run's clock.
//!
//! A connection the server itself dropped (a restart, a new token) is no leaving: the
//! actor is *missing* ([`Presence::missing`]), the run still counts it as here, and only
//! when it has not come back by the end of its grace does the run learn that it left
//! ([`Presence::not_back`]); the task it ran has waited that grace already and fails at
//! once.

use std::collections::BTreeMap;

use super::recovery::ErrorKind;
use super::scheduler::{Event, Run};

/// An actor that was away for its whole grace period while its task ran.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Lapse {
    pub actor: String,
    pub task: String,
}

impl Lapse {
    /// The event that ends the task: a restorable failure, so its restoring path runs and
    /// the task is tried again (by the actor, once it is back, or by an alternative).
    pub(crate) fn event(&self) -> Event {
        Event::Failed {
            task: self.task.clone(),
            error: Some(ErrorKind::Restorable),
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Presence {
    /// Seconds an actor may be away before its running task fails.
    grace: f64,
    /// Each actor away with a task running, and when its grace ends.
    away: BTreeMap<String, f64>,
    /// Each actor the run counts as here whose connection the server dropped, and when
    /// its grace to come back ends.
    missing: BTreeMap<String, f64>,
}

impl Presence {
    /// `grace` is the shell's setting (the server's `--robot-grace`); 0 fails a task the
    /// moment its actor leaves.
    pub(crate) fn new(grace: f64) -> Presence {
        Presence {
            grace: grace.max(0.0),
            away: BTreeMap::new(),
            missing: BTreeMap::new(),
        }
    }

    /// Follows an event the run has just handled at `now`: an actor that left with a task
    /// running starts its grace (unless it was missing: that grace is spent); one that
    /// came back, or whose task ended, is done with it.
    pub(crate) fn observe(&mut self, run: &Run, event: &Event, now: f64) {
        if let Event::ActorLeft { actor } = event {
            if running_task(run, actor).is_some() {
                self.away.entry(actor.clone()).or_insert(now + self.grace);
            }
        }
        self.away
            .retain(|actor, _| running_task(run, actor).is_some());
    }

    /// The server dropped `actor`'s connection at `now` (it restarted, or the actor's token
    /// changed) while the run counts it as here: it has the grace to come back before the
    /// run learns it left. Nothing for a run that has ended.
    pub(crate) fn missing(&mut self, run: &Run, actor: &str, now: f64) {
        if run.status().kind().is_open() {
            self.missing.insert(actor.to_string(), now + self.grace);
        }
    }

    /// `actor` connected again: if it was missing, the run never learns it was gone.
    pub(crate) fn back(&mut self, actor: &str) {
        self.missing.remove(actor);
    }

    /// The missing actors whose grace has ended by `now`, in the order of their ids: the
    /// run is to learn that each left (`Event::ActorLeft`). The task each ran is then due
    /// to fail at once, by [`Presence::handle_timeout`]. Each is named once.
    pub(crate) fn not_back(&mut self, now: f64) -> Vec<String> {
        let ended = take_ended(&mut self.missing, now);
        for (actor, deadline) in &ended {
            self.away.insert(actor.clone(), *deadline);
        }
        ended.into_iter().map(|(actor, _)| actor).collect()
    }

    /// Starts the grace of `actor`, away with a task running, again from `now`: the run
    /// knew it was away when the server restarted, and it gets the whole period to come
    /// back. Nothing for an actor that is here or idle.
    pub(crate) fn left(&mut self, run: &Run, actor: &str, now: f64) {
        if running_task(run, actor).is_some() {
            self.away.insert(actor.to_string(), now + self.grace);
        }
    }

    /// When the grace of `actor` ends, while it is away with a task running.
    pub(crate) fn grace_ends(&self, actor: &str) -> Option<f64> {
        self.away.get(actor).copied()
    }

    /// When the next grace ends, if any actor is away with a task running or missing.
    pub(crate) fn poll_timeout(&self) -> Option<f64> {
        self.away
            .values()
            .chain(self.missing.values())
            .copied()
            .reduce(f64::min)
    }

    /// The graces that have ended by `now`, in the order of the actors' ids: each its
    /// actor's running task, to fail. They are forgotten here, so they are named once.
    pub(crate) fn handle_timeout(&mut self, run: &Run, now: f64) -> Vec<Lapse> {
        take_ended(&mut self.away, now)
            .into_iter()
            .filter_map(|(actor, _)| {
                let task = running_task(run, &actor)?.to_string();
                Some(Lapse { actor, task })
            })
            .collect()
    }
}

/// Takes the actors whose deadline has come by `now` out of `graces`, in the order of
/// their ids, with their deadlines.
fn take_ended(graces: &mut BTreeMap<String, f64>, now: f64) -> Vec<(String, f64)> {
    let ended: Vec<(String, f64)> = graces
        .iter()
        .filter(|(_, deadline)| **deadline <= now)
        .map(|(actor, deadline)| (actor.clone(), *deadline))
        .collect();
    for (actor, _) in &ended {
        graces.remove(actor);
    }
    ended
}

/// The task `actor` is running while it is away, if any (none once the run has ended).
fn running_task<'a>(run: &'a Run, actor: &str) -> Option<&'a str> {
    if !run.status().kind().is_open() {
        return None;
    }
    run.actors()
        .iter()
        .find(|a| a.actor.id == actor && !a.available)
        .and_then(|a| a.busy.as_deref())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::recovery::RecoveryKind;
    use crate::core::scheduler::Decision;

    fn reference() -> crate::core::job::Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).expect("a valid job")
    }

    /// The reference run at level 1 with the robot on T3 (moving home).
    fn robot_on_t3() -> Run {
        let (mut run, _) = Run::start(&reference(), 1, &[]).expect("a start");
        for task in ["T1", "T2"] {
            run.handle(Event::Done { task: task.into() }).expect("done");
        }
        run
    }

    fn handle(run: &mut Run, presence: &mut Presence, event: Event, now: f64) {
        run.handle(event.clone()).expect("handled");
        presence.observe(run, &event, now);
    }

    fn left() -> Event {
        Event::ActorLeft {
            actor: "panda".into(),
        }
    }

    #[test]
    fn a_robot_that_leaves_mid_task_loses_it_when_its_grace_ends() {
        let (mut run, mut presence) = (robot_on_t3(), Presence::new(10.0));
        handle(&mut run, &mut presence, left(), 12.0);
        assert_eq!(presence.poll_timeout(), Some(22.0));
        assert_eq!(presence.grace_ends("panda"), Some(22.0));
        assert!(presence.handle_timeout(&run, 21.9).is_empty());
        let lapses = presence.handle_timeout(&run, 22.0);
        assert_eq!(
            lapses,
            [Lapse {
                actor: "panda".into(),
                task: "T3".into()
            }]
        );
        assert_eq!(presence.poll_timeout(), None, "named once");
        let decisions = run.handle(lapses[0].event()).expect("failed");
        assert!(
            decisions.contains(&Decision::Recovery {
                task: "T3".into(),
                kind: RecoveryKind::Restore,
                inserted: vec!["T3/restore-1/1".into(), "T3/restore-1/2".into()],
            }),
            "a restorable failure: {decisions:?}"
        );
    }

    #[test]
    fn a_robot_back_in_time_keeps_its_task() {
        let (mut run, mut presence) = (robot_on_t3(), Presence::new(10.0));
        handle(&mut run, &mut presence, left(), 12.0);
        let back = Event::ActorJoined {
            actor: "panda".into(),
        };
        handle(&mut run, &mut presence, back, 15.0);
        assert_eq!(presence.poll_timeout(), None);
        assert!(presence.handle_timeout(&run, 30.0).is_empty());
    }

    #[test]
    fn a_task_that_ends_otherwise_has_no_grace_left_to_run_out() {
        let (mut run, mut presence) = (robot_on_t3(), Presence::new(10.0));
        handle(&mut run, &mut presence, left(), 12.0);
        let abort = Event::Abort {
            reason: "safety".into(),
        };
        handle(&mut run, &mut presence, abort, 13.0);
        // The run has ended: nothing is left to fail.
        assert_eq!(presence.poll_timeout(), None);
        assert!(presence.handle_timeout(&run, 30.0).is_empty());
    }

    #[test]
    fn an_idle_robot_that_leaves_has_no_grace() {
        let (mut run, _) = Run::start(&reference(), 1, &[]).expect("a start");
        let mut presence = Presence::new(10.0);
        handle(&mut run, &mut presence, left(), 1.0);
        assert_eq!(presence.poll_timeout(), None);
    }

    #[test]
    fn a_missing_robot_back_in_time_never_left_the_run() {
        let (run, mut presence) = (robot_on_t3(), Presence::new(10.0));
        presence.missing(&run, "panda", 12.0);
        assert_eq!(presence.poll_timeout(), Some(22.0));
        presence.back("panda");
        assert_eq!(presence.poll_timeout(), None);
        assert!(presence.not_back(30.0).is_empty());
    }

    #[test]
    fn a_missing_robot_not_back_in_time_leaves_and_loses_its_task_at_once() {
        let (mut run, mut presence) = (robot_on_t3(), Presence::new(10.0));
        presence.missing(&run, "panda", 12.0);
        assert!(presence.not_back(21.9).is_empty());
        assert!(presence.handle_timeout(&run, 21.9).is_empty());
        assert_eq!(presence.not_back(22.0), ["panda"]);
        handle(&mut run, &mut presence, left(), 22.0);
        assert_eq!(presence.poll_timeout(), Some(22.0), "its grace is spent");
        let lapses = presence.handle_timeout(&run, 22.0);
        assert_eq!(
            lapses,
            [Lapse {
                actor: "panda".into(),
                task: "T3".into()
            }]
        );
        assert_eq!(presence.poll_timeout(), None);
    }

    #[test]
    fn a_restart_gives_an_away_robot_its_whole_grace_again() {
        let (mut run, mut presence) = (robot_on_t3(), Presence::new(10.0));
        handle(&mut run, &mut presence, left(), 12.0);
        presence.left(&run, "panda", 40.0);
        assert_eq!(presence.poll_timeout(), Some(50.0));
    }
}
