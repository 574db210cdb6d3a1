//! The robot side of a cell: connections coming and going (an actor joining or leaving the
//! run), goals sent and sent again after a reconnect, and the goal messages coming back.
//! A goal whose robot left becomes a restorable failure when the grace period the core's
//! `Presence` keeps ends (the one timer the cell's task sleeps on, worked out here),
//! unless the robot returns and reports first. Reports are matched by goal id, so a result
//! that comes twice counts once, and a result for a goal never given is refused.

use std::time::Duration;

use tokio::sync::mpsc;
use tokio::time::Instant;

use super::CellError;
use super::runtime::{Cell, Link};
use crate::auth::secret::token_hash;
use crate::core::recovery::ErrorKind;
use crate::core::scheduler::Event;
use crate::db::now_ms;
use crate::db::runs::Started;
use crate::protocol::{FromRobot, GoalStatus, RobotError, ToRobot};

impl Cell {
    pub(super) async fn robot_hello(
        &mut self,
        actor: String,
        token: Option<String>,
        skills: Option<Vec<String>>,
        conn: u64,
        tx: mpsc::UnboundedSender<ToRobot>,
    ) -> Result<(), CellError> {
        if !self.robots.contains(&actor) {
            return Err(CellError::NotARobot {
                actor,
                cell: self.id,
                robots: self.robots.clone(),
            });
        }
        // Read at each hello, so a new token holds from the next connection on. A robot
        // never given one may connect only in a demo cell (docs/security.md).
        let credential = self.db.robot_credential(self.id, &actor).await?;
        let expected = credential.as_ref().and_then(|c| c.token_hash.clone());
        match (expected, token) {
            (None, _) if credential.is_some_and(|c| c.demo) => {}
            (None, _) => {
                return Err(CellError::NoToken {
                    actor,
                    cell: self.id,
                });
            }
            (Some(_), None) => return Err(CellError::TokenMissing(actor)),
            (Some(expected), Some(given)) if token_hash(&given) != expected => {
                tracing::warn!(cell = self.id, %actor, "a robot gave a wrong token");
                return Err(CellError::WrongToken(actor));
            }
            (Some(_), Some(_)) => {}
        }
        if let Some(skills) = skills {
            self.db.set_robot_skills(self.id, &actor, &skills).await?;
        }
        let _ = tx.send(ToRobot::Welcome {
            actor: actor.clone(),
            cell: self.id,
        });
        if self
            .links
            .insert(actor.clone(), Link { conn, tx })
            .is_some()
        {
            tracing::warn!(cell = self.id, %actor, "a second connection took over the robot");
        }
        tracing::info!(cell = self.id, %actor, "robot connected");
        self.presence.back(&actor);
        self.lost.remove(&actor);
        let away = self.live.as_ref().is_some_and(|l| {
            l.is_open()
                && l.run
                    .actors()
                    .iter()
                    .any(|a| a.actor.id == actor && !a.available)
        });
        if away {
            if let Err(err) = self
                .apply(
                    Event::ActorJoined {
                        actor: actor.clone(),
                    },
                    None,
                )
                .await
            {
                tracing::error!(cell = self.id, %actor, %err, "the robot's return was not logged");
            }
        }
        // Goals still open are sent again, under the same id: the robot may have them.
        let goals: Vec<Started> = self
            .robot_goals()
            .into_iter()
            .filter(|(a, _)| *a == actor)
            .filter_map(|(a, goal)| {
                let task = self.live.as_ref()?.running_task(&goal)?.to_string();
                Some(Started {
                    instruction_id: goal,
                    task,
                    actor: a,
                })
            })
            .collect();
        self.send_goals(&goals);
        Ok(())
    }

    pub(super) async fn robot_gone(&mut self, actor: &str, conn: u64) {
        if self.links.get(actor).is_none_or(|l| l.conn != conn) {
            return; // an older connection, already replaced
        }
        self.links.remove(actor);
        tracing::warn!(cell = self.id, %actor, "robot disconnected");
        self.robot_left(actor).await;
    }

    /// The robot is away: the run learns it left, and its running goal gets the grace
    /// period.
    pub(super) async fn robot_left(&mut self, actor: &str) {
        if self.counts_as_here(actor) {
            let left = Event::ActorLeft {
                actor: actor.to_string(),
            };
            if let Err(err) = self.apply(left, None).await {
                tracing::error!(cell = self.id, %actor, %err, "the robot's leaving was not logged");
            }
        }
    }

    /// A new token was made for `actor`: the connection made with the old one is told why
    /// and closed (dropping its sender ends it), and the robot is missing.
    pub(super) fn new_token(&mut self, actor: &str) {
        if let Some(link) = self.links.remove(actor) {
            let message = format!("a new token was made for {actor}: connect again with it");
            let _ = link.tx.send(ToRobot::Error { message });
            tracing::info!(cell = self.id, %actor, "a new token closed the robot's connection");
            self.robot_dropped(actor);
        }
    }

    /// The server dropped the robot's connection (it restarted, or made the robot a new
    /// token): a robot the run counts as here is missing, with the grace period to come
    /// back before the run learns it left; one the run knew was away gets its whole grace
    /// again, from now.
    pub(super) fn robot_dropped(&mut self, actor: &str) {
        let here = self.counts_as_here(actor);
        let Some(live) = &self.live else { return };
        let now = live.seconds(now_ms());
        if here {
            self.presence.missing(&live.run, actor, now);
        } else {
            self.presence.left(&live.run, actor, now);
        }
    }

    /// The open run counts `actor` as here (it has not logged it leaving).
    fn counts_as_here(&self, actor: &str) -> bool {
        self.live.as_ref().is_some_and(|l| {
            l.is_open()
                && l.run
                    .actors()
                    .iter()
                    .any(|a| a.actor.id == actor && a.available)
        })
    }

    /// When the next grace period ends, on the tokio clock.
    pub(super) fn grace_deadline(&self) -> Option<Instant> {
        let live = self.live.as_ref()?;
        let at = live.moment(self.presence.poll_timeout()?);
        let wait = u64::try_from(at - now_ms()).unwrap_or(0);
        Some(Instant::now() + Duration::from_millis(wait))
    }

    /// A missing robot whose grace has ended is logged as having left; a robot away whose
    /// grace has ended loses its goal: a restorable failure, with a note saying why.
    pub(super) async fn grace_over(&mut self) {
        let Some(live) = &self.live else { return };
        let now = live.seconds(now_ms());
        for actor in self.presence.not_back(now) {
            let left = Event::ActorLeft {
                actor: actor.clone(),
            };
            tracing::warn!(
                cell = self.id,
                %actor,
                "the robot did not connect again in time after the server dropped its connection"
            );
            if let Err(err) = self.apply(left, None).await {
                tracing::error!(cell = self.id, %actor, %err, "the robot's leaving was not logged");
            }
        }
        let Some(live) = &self.live else { return };
        for lapse in self.presence.handle_timeout(&live.run, now) {
            let note = Some(format!(
                "{} left and did not come back in time",
                lapse.actor
            ));
            let title = self.live.as_ref().and_then(|l| l.run.task(&lapse.task));
            if let Some(rt) = title {
                let title = rt.task.description.clone();
                self.lost.insert(lapse.actor.clone(), title);
            }
            if let Err(err) = self.apply(lapse.event(), note).await {
                tracing::error!(cell = self.id, actor = %lapse.actor, %err, "the lost goal was not logged");
            }
        }
    }

    pub(super) async fn robot_message(
        &mut self,
        actor: &str,
        conn: u64,
        message: FromRobot,
    ) -> Result<(), CellError> {
        if self.links.get(actor).is_none_or(|l| l.conn != conn) {
            return Err(CellError::Replaced);
        }
        let goal_id = match &message {
            FromRobot::Hello { .. } => return Err(CellError::AlreadyHello),
            FromRobot::Heartbeat => return Ok(()),
            FromRobot::Accepted { goal_id }
            | FromRobot::Rejected { goal_id, .. }
            | FromRobot::Feedback { goal_id, .. }
            | FromRobot::Result { goal_id, .. } => goal_id.clone(),
        };
        let live = self.live.as_ref().ok_or(CellError::NoRun)?;
        if live.ended.contains(&goal_id) {
            return Ok(()); // already counted: a repeated or late report
        }
        let task = live
            .running_task(&goal_id)
            .filter(|t| live.run.task(t).is_some_and(|rt| rt.task.actor == actor))
            .map(str::to_string);
        let Some(task) = task else {
            tracing::warn!(cell = self.id, %actor, %goal_id, "refused a report for a goal not given");
            return Err(CellError::GoalNotGiven {
                goal: goal_id,
                actor: actor.to_string(),
            });
        };
        match message {
            FromRobot::Accepted { .. } => Ok(()),
            FromRobot::Feedback { progress, .. } => {
                self.progress.insert(goal_id, progress.clamp(0.0, 1.0));
                Ok(())
            }
            FromRobot::Rejected { reason, .. } => {
                self.apply(Event::Failed { task, error: None }, Some(reason))
                    .await
            }
            FromRobot::Result {
                status,
                error,
                message,
                ..
            } => {
                let event = match status {
                    GoalStatus::Succeeded => Event::Done { task },
                    GoalStatus::Aborted => Event::Failed {
                        task,
                        error: error.map(|e| match e {
                            RobotError::Restorable => ErrorKind::Restorable,
                            RobotError::NonRestorable => ErrorKind::NonRestorable,
                        }),
                    },
                };
                self.apply(event, message).await
            }
            FromRobot::Hello { .. } | FromRobot::Heartbeat => Ok(()),
        }
    }

    /// Sends each started robot task to its robot, if connected.
    pub(super) fn send_goals(&self, started: &[Started]) {
        let Some(live) = &self.live else { return };
        for s in started {
            let (Some(link), Some(rt)) = (self.links.get(&s.actor), live.run.task(&s.task)) else {
                continue;
            };
            let (skill, params) = rt.task.robot.as_ref().map_or_else(
                || ("task".to_string(), serde_json::Map::new()),
                |r| (r.skill.clone(), r.params.clone()),
            );
            let _ = link.tx.send(ToRobot::Goal {
                goal_id: s.instruction_id.clone(),
                task: s.task.clone(),
                skill,
                params,
                nominal_duration: Some(rt.task.duration),
            });
        }
    }
}

/// Waits until `deadline`; forever without one.
pub(super) async fn sleep_until(deadline: Option<Instant>) {
    match deadline {
        Some(deadline) => tokio::time::sleep_until(deadline).await,
        None => std::future::pending().await,
    }
}
