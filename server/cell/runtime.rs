//! The task that owns one cell: it handles the cell's commands one at a time, asks the core
//! what an event means, commits the event to the log, and only then tells the screen and the
//! robots. At start it rebuilds the cell's last run by replaying its log. Robot connections
//! are handled in [`super::robots`], the operator side in [`super::operator`]. Besides its
//! commands it keeps one timer: the next end of a robot's grace period, which the core's
//! [`Presence`] asks for (`robots` works the timer out and handles its end).

use std::collections::HashMap;

use tokio::sync::{mpsc, watch};

use super::live::LiveRun;
use super::{CellError, CellHandle, CellSettings, Command, view};
use crate::core::job::ActorKind;
use crate::core::policy::Policy;
use crate::core::presence::Presence;
use crate::core::scheduler::Event;
use crate::db::help_calls::HelpCallRow;
use crate::db::{Db, events, now_ms};
use crate::plant::messages::RunTag;
use crate::protocol::{RunView, Snapshot, ToRobot};
use crate::review::levels;

/// A connected robot.
pub(super) struct Link {
    pub conn: u64,
    pub tx: mpsc::UnboundedSender<ToRobot>,
}

pub(super) struct Cell {
    pub id: i64,
    pub name: String,
    pub db: Db,
    pub settings: CellSettings,
    /// The robot actors of the cell.
    pub robots: Vec<String>,
    pub links: HashMap<String, Link>,
    pub live: Option<LiveRun>,
    /// The grace periods of the robots away with a goal of the live run running.
    pub presence: Presence,
    /// Goal id -> last feedback.
    pub progress: HashMap<String, f64>,
    /// The station connection that confirms steps.
    pub confirmer: Option<super::confirmer::Confirmer>,
    /// Robot -> the title of the task it lost when its grace ran out, until it is back.
    pub lost: HashMap<String, String>,
    /// The supervisors told that the live run waits for one (empty while it does not).
    pub told: Vec<String>,
    pub snapshot: watch::Sender<Snapshot>,
    /// What the plant's messages name of the live run (docs/plant.md).
    pub tag: Option<RunTag>,
    /// The cell's call for help not yet resolved.
    pub help: Option<HelpCallRow>,
}

/// Loads a cell, rebuilds its last run and starts its task.
pub(crate) async fn spawn(
    db: Db,
    settings: CellSettings,
    id: i64,
) -> Result<CellHandle, sqlx::Error> {
    let (tx, rx) = mpsc::channel(256);
    let (snapshot, watcher) = watch::channel(Snapshot::default());
    let presence = Presence::new(settings.robot_grace.as_secs_f64());
    let mut cell = Cell {
        id,
        name: String::new(),
        db,
        settings,
        robots: Vec::new(),
        links: HashMap::new(),
        live: None,
        presence,
        progress: HashMap::new(),
        told: Vec::new(),
        lost: HashMap::new(),
        confirmer: None,
        snapshot,
        tag: None,
        help: None,
    };
    cell.reload().await?;
    cell.restore().await?;
    cell.help = cell.db.open_help_call(id).await?;
    cell.publish();
    tokio::spawn(cell.serve(rx));
    Ok(CellHandle {
        id,
        tx,
        snapshot: watcher,
    })
}

impl Cell {
    async fn serve(mut self, mut rx: mpsc::Receiver<Command>) {
        loop {
            let deadline = self.grace_deadline();
            tokio::select! {
                command = rx.recv() => match command {
                    Some(command) => self.handle(command).await,
                    None => break,
                },
                () = super::robots::sleep_until(deadline) => self.grace_over().await,
            }
            self.publish();
        }
    }

    /// Reads the cell's name and robots (changed on `/cells`). A robot taken out stays
    /// connected until it goes; it gets no new goals once no job of the cell names it.
    async fn reload(&mut self) -> Result<(), sqlx::Error> {
        if let Some(row) = self.db.cell(self.id).await? {
            self.name = row.name;
        }
        self.robots = self
            .db
            .cell_actors(self.id)
            .await?
            .into_iter()
            .filter(|a| a.kind == ActorKind::Robot)
            .map(|a| a.actor)
            .collect();
        Ok(())
    }

    async fn handle(&mut self, command: Command) {
        match command {
            Command::Reload => {
                if let Err(err) = self.reload().await {
                    tracing::error!(cell = self.id, %err, "the cell's settings cannot be read");
                }
            }
            Command::StartRun {
                operator,
                job,
                order,
                serial,
                reply,
            } => {
                let asked = self.start_run(operator, job, order, serial).await;
                let _ = reply.send(asked);
            }
            Command::Done {
                instruction_id,
                reply,
            } => {
                let _ = reply.send(self.operator_report(&instruction_id, None, None).await);
            }
            Command::Problem {
                instruction_id,
                retry,
                note,
                reply,
            } => {
                let error = if retry {
                    crate::core::recovery::ErrorKind::Restorable
                } else {
                    crate::core::recovery::ErrorKind::NonRestorable
                };
                let answer = self
                    .operator_report(&instruction_id, Some(error), note)
                    .await;
                let _ = reply.send(answer);
            }
            Command::Abort { reason, reply } => {
                let _ = reply.send(self.abort(reason).await);
            }
            Command::Claim {
                station,
                conn,
                reply,
            } => {
                let _ = reply.send(self.claim(station, conn));
            }
            Command::Release { conn } => self.release(conn),
            Command::Resume { run, how, reply } => {
                let _ = reply.send(self.resume(run, how).await);
            }
            Command::CallHelp {
                by,
                reason,
                note,
                reply,
            } => {
                let _ = reply.send(self.call_help(by, reason, note).await);
            }
            Command::AnswerHelp {
                call,
                step,
                by,
                reply,
            } => {
                let _ = reply.send(self.answer_help(call, step, by).await);
            }
            Command::LevelSet {
                operator,
                job,
                level,
            } => self.level_set(operator, job, level).await,
            Command::RobotHello {
                actor,
                token,
                skills,
                conn,
                tx,
                reply,
            } => {
                let _ = reply.send(self.robot_hello(actor, token, skills, conn, tx).await);
            }
            Command::RobotMessage {
                actor,
                conn,
                message,
                reply,
            } => {
                let _ = reply.send(self.robot_message(&actor, conn, message).await);
            }
            Command::RobotGone { actor, conn } => self.robot_gone(&actor, conn).await,
            Command::NewToken { actor } => self.new_token(&actor),
        }
    }

    /// Rebuilds the cell's last run from the log. Robots are not connected yet: each gets
    /// the grace period to come back before an open run learns it left (a restart is no
    /// robot's leaving), and one the log has away gets its whole grace again.
    async fn restore(&mut self) -> Result<(), sqlx::Error> {
        let Some(row) = self.db.last_run(self.id).await? else {
            return Ok(());
        };
        let Some(job) = self.db.job_version(row.job_version_id).await? else {
            tracing::error!(run = row.id, "the job version of the run cannot be read");
            return Ok(());
        };
        let job_id = self.job_id_of(row.job_version_id).await?;
        let operator = self.operator_name(row.operator_id).await?;
        let mut events = Vec::new();
        for e in self.db.run_events(row.id).await? {
            match events::decode(&e.event) {
                Ok(event) => events.push((e.at, event)),
                Err(err) => {
                    tracing::error!(run = row.id, seq = e.seq, %err, "a logged event cannot be read");
                    return Ok(());
                }
            }
        }
        let setup = row.setup();
        match LiveRun::replay(row.id, job, job_id, operator, setup, row.started_at, events) {
            Ok(live) => {
                tracing::info!(
                    cell = self.id,
                    run = row.id,
                    events = live.seq,
                    "run rebuilt from its log"
                );
                self.restore_tag(&live, &row).await;
                self.live = Some(live);
                self.tell_supervisors().await;
            }
            Err(err) => tracing::error!(run = row.id, %err, "the run cannot be replayed"),
        }
        for robot in self.robots.clone() {
            self.robot_dropped(&robot);
        }
        Ok(())
    }

    async fn job_id_of(&self, version: i64) -> Result<i64, sqlx::Error> {
        Ok(self.db.job_of_version(version).await?.unwrap_or(0))
    }

    async fn operator_name(&self, id: i64) -> Result<String, sqlx::Error> {
        Ok(self
            .db
            .operator(id)
            .await?
            .map_or_else(|| format!("operator {id}"), |o| o.name))
    }

    /// Logs an event, then makes it the state, then sends the robots their new goals.
    pub(super) async fn apply(
        &mut self,
        event: Event,
        note: Option<String>,
    ) -> Result<(), CellError> {
        let live = self.live.as_ref().ok_or(CellError::NoRun)?;
        let at = now_ms();
        let taken = event.clone();
        let tasks = live.run.tasks().len();
        let mut planned = thinking(live.run.policy(), tasks, live, move |live| {
            live.plan(event, note, at)
        })
        .await?;
        self.tell_plant(live, &mut planned);
        self.db.append_event(&planned.record).await?;
        tracing::info!(
            cell = self.id,
            run = planned.record.run,
            seq = planned.record.seq,
            event = %planned.record.event,
            decisions = ?planned.decisions,
            "run event"
        );
        self.presence
            .observe(&planned.next.run, &taken, planned.next.seconds(at));
        self.live = Some(planned.next);
        self.send_goals(&planned.record.started);
        self.tell_supervisors().await;
        let running: Vec<&String> = self.live.iter().flat_map(|l| l.running.values()).collect();
        let keep: std::collections::HashSet<String> = running.into_iter().cloned().collect();
        self.progress.retain(|goal, _| keep.contains(goal));
        if planned.record.outcome.is_some() {
            // The run ended: the station hears it at once, then the operator's level for the
            // job is re-estimated before the cell takes its next command, so the next run
            // starts at the new level.
            self.publish();
            let run = planned.record.run;
            if let Err(err) = levels::after_run(&self.db, &self.settings.rule, run, now_ms()).await
            {
                tracing::error!(%err, run, "the level could not be re-estimated");
            }
        }
        Ok(())
    }

    /// The running goals of robots: (actor, goal id).
    pub(super) fn robot_goals(&self) -> Vec<(String, String)> {
        let Some(live) = &self.live else {
            return Vec::new();
        };
        live.running
            .iter()
            .filter_map(|(task, goal)| {
                let actor = live.run.task(task)?.task.actor.clone();
                self.robots.contains(&actor).then(|| (actor, goal.clone()))
            })
            .collect()
    }

    fn publish(&self) {
        let live = self.live.as_ref();
        let next = Snapshot {
            cell: self.id,
            cell_name: self.name.clone(),
            robots: self
                .robots
                .iter()
                .map(|r| {
                    let link = view::RobotLink {
                        connected: self.links.contains_key(r),
                        grace_left: live
                            .and_then(|l| Some(self.presence.grace_ends(r)? - l.seconds(now_ms()))),
                        lost: self.lost.get(r).map(String::as_str),
                        progress: &self.progress,
                    };
                    view::robot_view(live, r, link)
                })
                .collect(),
            run: live.map(|live| {
                let tag = self.tag.as_ref().filter(|t| t.run == live.id);
                RunView {
                    order: tag.and_then(|t| t.order.clone()),
                    serial: tag.and_then(|t| t.serial.clone()),
                    ..view::run_view(live, &self.told)
                }
            }),
            confirmer: self.confirmer.map(|c| c.conn),
            help: self.help.as_ref().map(view::help_view),
        };
        self.snapshot.send_if_modified(|now| {
            let changed = *now != next;
            if changed {
                *now = next;
            }
            changed
        });
    }
}

/// Jobs up to this many tasks are decided in place by the paper's rule.
const DECIDED_IN_PLACE: usize = 100;

/// Runs `work` (a scheduler decision on a job of `tasks` tasks) and returns its answer. The
/// cost-aware policy asks the planner, which may think for a tenth of a second, and a big
/// job's ways take milliseconds a decision (a dense job of 2,000 tasks, tens of them): that
/// is done on a blocking thread, on a copy of `subject`, so that the other cells' tasks
/// keep running meanwhile. The paper's rule on a job of up to `DECIDED_IN_PLACE` tasks
/// decides in microseconds, in place, with no copy.
pub(super) async fn thinking<S: Clone + Send + 'static, T: Send + 'static>(
    policy: Policy,
    tasks: usize,
    subject: &S,
    work: impl FnOnce(&S) -> T + Send + 'static,
) -> T {
    if policy == Policy::Paper && tasks <= DECIDED_IN_PLACE {
        return work(subject);
    }
    let subject = subject.clone();
    match tokio::task::spawn_blocking(move || work(&subject)).await {
        Ok(answer) => answer,
        Err(err) => std::panic::resume_unwind(err.into_panic()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The thread a decision was worked out on.
    async fn thread_of(policy: Policy, tasks: usize) -> std::thread::ThreadId {
        thinking(policy, tasks, &(), |_| std::thread::current().id()).await
    }

    #[tokio::test]
    async fn a_big_jobs_decision_leaves_the_cells_thread_and_a_small_ones_does_not() {
        let here = std::thread::current().id();
        assert_eq!(thread_of(Policy::Paper, DECIDED_IN_PLACE).await, here);
        assert_ne!(thread_of(Policy::Paper, DECIDED_IN_PLACE + 1).await, here);
        assert_ne!(thread_of(Policy::Fastest, 3).await, here);
    }
}
