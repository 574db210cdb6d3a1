//! The robot side of a cell: connections coming and going (an actor joining or leaving the
//! run), goals sent and sent again after a reconnect, and the goal messages coming back.
//! A goal whose robot left becomes a restorable failure after the grace period, unless the
//! robot returns and reports first. Reports are matched by goal id, so a result that comes
//! twice counts once, and a result for a goal never given is refused.

use tokio::sync::mpsc;

use super::Command;
use super::runtime::{Cell, Link};
use crate::auth::secret::token_hash;
use crate::core::recovery::ErrorKind;
use crate::core::scheduler::Event;
use crate::db::runs::Started;
use crate::protocol::{FromRobot, GoalStatus, RobotError, ToRobot};

impl Cell {
    pub(super) async fn robot_hello(
        &mut self,
        actor: String,
        token: Option<String>,
        conn: u64,
        tx: mpsc::UnboundedSender<ToRobot>,
    ) -> Result<(), String> {
        if !self.robots.contains(&actor) {
            return Err(format!(
                "'{actor}' is not a robot of cell {}; its robots are: {}",
                self.id,
                self.robots.join(", ")
            ));
        }
        // Read at each hello, so a new token holds from the next connection on. A robot
        // never given one may connect only in a demo cell (docs/security.md).
        let credential = self
            .db
            .robot_credential(self.id, &actor)
            .await
            .map_err(super::runtime::db_error)?;
        let expected = credential.as_ref().and_then(|c| c.token_hash.clone());
        match (expected, token) {
            (None, _) if credential.is_some_and(|c| c.demo) => {}
            (None, _) => {
                return Err(format!(
                    "robot '{actor}' has no token yet: make one with `tandem robots token --cell {} --actor {actor}` or on /cells",
                    self.id
                ));
            }
            (Some(_), None) => return Err(format!("robot '{actor}' needs its token in hello")),
            (Some(expected), Some(given)) if token_hash(&given) != expected => {
                tracing::warn!(cell = self.id, %actor, "a robot gave a wrong token");
                return Err(format!("wrong token for robot '{actor}'"));
            }
            (Some(_), Some(_)) => {}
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
        *self.generation.entry(actor.clone()).or_default() += 1;
        tracing::info!(cell = self.id, %actor, "robot connected");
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

    /// The robot is away: the run learns it left, and its goals get the grace period.
    pub(super) async fn robot_left(&mut self, actor: &str) {
        let generation = {
            let g = self.generation.entry(actor.to_string()).or_default();
            *g += 1;
            *g
        };
        let present = self.live.as_ref().is_some_and(|l| {
            l.is_open()
                && l.run
                    .actors()
                    .iter()
                    .any(|a| a.actor.id == actor && a.available)
        });
        if present {
            let left = Event::ActorLeft {
                actor: actor.to_string(),
            };
            if let Err(err) = self.apply(left, None).await {
                tracing::error!(cell = self.id, %actor, %err, "the robot's leaving was not logged");
            }
        }
        for (_, goal_id) in self.robot_goals().into_iter().filter(|(a, _)| a == actor) {
            let me = self.me.clone();
            let grace = self.settings.robot_grace;
            let actor = actor.to_string();
            tokio::spawn(async move {
                tokio::time::sleep(grace).await;
                if let Some(tx) = me.upgrade() {
                    let _ = tx
                        .send(Command::GraceOver {
                            actor,
                            goal_id,
                            generation,
                        })
                        .await;
                }
            });
        }
    }

    pub(super) async fn grace_over(&mut self, actor: &str, goal_id: &str, generation: u64) {
        if self.generation.get(actor) != Some(&generation) || self.links.contains_key(actor) {
            return; // the robot came back in time
        }
        let Some(task) = self.live.as_ref().and_then(|l| l.running_task(goal_id)) else {
            return;
        };
        let event = Event::Failed {
            task: task.to_string(),
            error: Some(ErrorKind::Restorable),
        };
        let note = Some(format!("{actor} left and did not come back in time"));
        if let Err(err) = self.apply(event, note).await {
            tracing::error!(cell = self.id, %actor, %err, "the lost goal was not logged");
        }
    }

    pub(super) async fn robot_message(
        &mut self,
        actor: &str,
        conn: u64,
        message: FromRobot,
    ) -> Result<(), String> {
        if self.links.get(actor).is_none_or(|l| l.conn != conn) {
            return Err("this connection no longer speaks for the robot".to_string());
        }
        let goal_id = match &message {
            FromRobot::Hello { .. } => return Err("this robot has already said hello".into()),
            FromRobot::Heartbeat => return Ok(()),
            FromRobot::Accepted { goal_id }
            | FromRobot::Rejected { goal_id, .. }
            | FromRobot::Feedback { goal_id, .. }
            | FromRobot::Result { goal_id, .. } => goal_id.clone(),
        };
        let live = self.live.as_ref().ok_or("there is no run in this cell")?;
        if live.ended.contains(&goal_id) {
            return Ok(()); // already counted: a repeated or late report
        }
        let task = live
            .running_task(&goal_id)
            .filter(|t| live.run.task(t).is_some_and(|rt| rt.task.actor == actor))
            .map(str::to_string);
        let Some(task) = task else {
            tracing::warn!(cell = self.id, %actor, %goal_id, "refused a report for a goal not given");
            return Err(format!(
                "goal '{goal_id}' was not given to {actor}; report refused"
            ));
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
