//! The operator side of a cell: starting a run (who, which job, at what level, with which
//! robots present), the operator's Done and problem reports (counted once per instruction)
//! and aborting a run.

use super::CellError;
use super::live::LiveRun;
use super::runtime::{Cell, thinking};
use crate::core::job::ActorKind;
use crate::core::policy::Policy;
use crate::core::presence::Presence;
use crate::core::recovery::ErrorKind;
use crate::core::scheduler::{Event, Run, Setup};
use crate::core::timings::Timings;
use crate::db::jobs::CellJobRow;
use crate::db::now_ms;
use crate::db::runs::NewRun;
use crate::plant::messages::RunTag;
use crate::protocol::ToRobot;
use crate::review::levels::{self, Standing};

impl Cell {
    pub(super) async fn start_run(
        &mut self,
        operator: i64,
        job_id: i64,
        order: Option<String>,
        serial: Option<String>,
    ) -> Result<(), CellError> {
        if self.live.as_ref().is_some_and(LiveRun::is_open) {
            return Err(CellError::AlreadyRunning);
        }
        let CellJobRow { job: row, offered } = self
            .db
            .cell_job(self.id, job_id)
            .await?
            .ok_or(CellError::NoJob(job_id))?;
        if !offered {
            return Err(CellError::NotOffered(row.name));
        }
        let person = self
            .db
            .operator(operator)
            .await?
            .ok_or(CellError::NoOperator(operator))?;
        // A work order names its job version; a run without one takes the newest released.
        let order = self.order_for(job_id, order.as_deref()).await?;
        let (version_id, version) = order.as_ref().map_or((row.version_id, row.version), |o| {
            (o.job_version_id, o.version)
        });
        let job = self
            .db
            .job_version(version_id)
            .await?
            .ok_or(CellError::UnreadableJob(job_id))?;
        let serial = self
            .serial_for(&job, order.as_ref(), serial.as_deref())
            .await?;
        // A long pause may have cost a level (docs/expertise.md). The job read is the newest
        // released version, whose top level the rule needs.
        let standing = Standing {
            operator,
            job: job_id,
            level: self.db.level(operator, job_id).await?,
            top: job.top_level(),
        };
        let level = match levels::before_run(&self.db, &self.settings.rule, standing, now_ms())
            .await
        {
            Ok(change) => change.map_or(standing.level, |c| c.to),
            Err(err) => {
                tracing::error!(%err, operator, job = job_id, "the level could not be re-estimated");
                standing.level
            }
        };
        let absent: Vec<String> = job
            .actors
            .iter()
            .filter(|a| a.kind == ActorKind::Robot && !self.links.contains_key(&a.id))
            .map(|a| a.id.clone())
            .collect();
        let policy = self.db.cell_policy(self.id).await?;
        // Only the cost-aware policy plans with times; the paper's needs none.
        let timings = match policy {
            Policy::Paper => Timings::nominal(),
            Policy::Fastest => self.db.logged_timings(self.id, job_id, &job).await?,
        };
        let setup = Setup {
            level,
            absent,
            policy,
            timings,
        };
        let start = (job, setup);
        let tasks = start.0.tasks.len();
        let (run, first) = thinking(policy, tasks, &start, |(job, setup)| {
            Run::start_with(job, setup.clone())
        })
        .await?;
        let (job, setup) = start;
        let new = NewRun {
            cell: self.id,
            job_version: version_id,
            operator,
            setup,
            at: now_ms(),
            order: order.as_ref().map(|o| o.id),
            serial: serial.clone(),
        };
        let tag = self.run_tag(&job, version, order.as_ref(), serial, &person.name, new.at);
        let dispatched = first.clone();
        let opening = self.opening(&tag);
        let id = self
            .db
            .create_run_with(&new, move |id| {
                opening(id, LiveRun::first_started(id, &dispatched))
            })
            .await?;
        self.tag = Some(RunTag { run: id, ..tag });
        let (live, started) = LiveRun::new(id, job, job_id, person.name, run, new.at, &first);
        tracing::info!(
            cell = self.id,
            run = id,
            job = %live.job.name,
            level,
            policy = policy.name(),
            logged = live.run.timings().logged(),
            "run started"
        );
        self.live = Some(live);
        self.presence = Presence::new(self.settings.robot_grace.as_secs_f64());
        self.progress.clear();
        self.lost.clear();
        self.send_goals(&started);
        Ok(())
    }

    pub(super) async fn operator_report(
        &mut self,
        instruction_id: &str,
        error: Option<ErrorKind>,
        note: Option<String>,
    ) -> Result<(), CellError> {
        let live = self.live.as_ref().ok_or(CellError::NoRun)?;
        if live.ended.contains(instruction_id) {
            return Ok(()); // already counted: a double press or a resend after reconnect
        }
        let task = live
            .running_task(instruction_id)
            .filter(|t| {
                live.run.task(t).is_some_and(|rt| {
                    live.job
                        .actor(&rt.task.actor)
                        .is_some_and(|a| a.kind == ActorKind::Human)
                })
            })
            .ok_or_else(|| CellError::NotCurrent(instruction_id.to_string()))?
            .to_string();
        let event = match error {
            None => Event::Done { task },
            Some(kind) => Event::Failed {
                task,
                error: Some(kind),
            },
        };
        self.apply(event, note).await
    }

    /// A level set by hand reaches the open run of that operator on that job: a run blocked
    /// for want of the level resumes, a lowered level holds back the tasks above it.
    pub(super) async fn level_set(&mut self, operator: i64, job: i64, level: u32) {
        let Some(live) = self
            .live
            .as_ref()
            .filter(|l| l.is_open() && l.job_id == job)
        else {
            return;
        };
        let run = live.id;
        match self.db.last_run(self.id).await {
            Ok(Some(row)) if row.id == run && row.operator_id == operator => {}
            Ok(_) => return,
            Err(err) => {
                tracing::error!(cell = self.id, run, %err, "the run's operator cannot be read");
                return;
            }
        }
        if let Err(err) = self.apply(Event::LevelChanged { level }, None).await {
            tracing::error!(cell = self.id, run, %err, "the new level could not be applied");
        }
    }

    pub(super) async fn abort(&mut self, reason: String) -> Result<(), CellError> {
        let reason = reason.trim().to_string();
        if reason.is_empty() {
            return Err(CellError::NoReason);
        }
        let goals = self.robot_goals();
        self.apply(Event::Abort { reason }, None).await?;
        for (actor, goal_id) in goals {
            if let Some(link) = self.links.get(&actor) {
                let _ = link.tx.send(ToRobot::Cancel { goal_id });
            }
        }
        Ok(())
    }
}
