//! The operator side of a cell: starting a run (who, which job, at what level, with which
//! robots present), the operator's Done and problem reports (counted once per instruction)
//! and aborting a run.

use super::levels;
use super::live::LiveRun;
use super::runtime::{Cell, db_error, thinking};
use crate::core::job::ActorKind;
use crate::core::policy::Policy;
use crate::core::recovery::ErrorKind;
use crate::core::scheduler::{Event, Run, Setup};
use crate::core::timings::Timings;
use crate::db::now_ms;
use crate::db::runs::NewRun;
use crate::protocol::ToRobot;

impl Cell {
    pub(super) async fn start_run(&mut self, operator: i64, job_id: i64) -> Result<(), String> {
        if self.live.as_ref().is_some_and(LiveRun::is_open) {
            return Err("a run is already in progress in this cell".to_string());
        }
        let jobs = self.db.jobs().await.map_err(db_error)?;
        let row = jobs
            .into_iter()
            .find(|j| j.id == job_id)
            .ok_or_else(|| format!("there is no job {job_id}"))?;
        let offered = self.db.offered_job_ids(self.id).await.map_err(db_error)?;
        if !offered.contains(&job_id) {
            return Err(format!("{} is not offered in this cell", row.name));
        }
        let person = self
            .db
            .operator(operator)
            .await
            .map_err(db_error)?
            .ok_or_else(|| format!("there is no operator {operator}"))?;
        let job = self
            .db
            .job_version(row.version_id)
            .await
            .map_err(db_error)?
            .ok_or_else(|| format!("job {job_id} cannot be read"))?;
        // A long pause may have cost a level (docs/expertise.md).
        if let Err(err) =
            levels::before_run(&self.db, &self.settings.rule, operator, job_id, now_ms()).await
        {
            tracing::error!(%err, operator, job = job_id, "the level could not be re-estimated");
        }
        let level = self.db.level(operator, job_id).await.map_err(db_error)?;
        let absent: Vec<String> = job
            .actors
            .iter()
            .filter(|a| a.kind == ActorKind::Robot && !self.links.contains_key(&a.id))
            .map(|a| a.id.clone())
            .collect();
        let policy = self.db.cell_policy(self.id).await.map_err(db_error)?;
        // Only the cost-aware policy plans with times; the paper's needs none.
        let timings = match policy {
            Policy::Paper => Timings::nominal(),
            Policy::Fastest => self
                .db
                .logged_timings(self.id, job_id, &job)
                .await
                .map_err(db_error)?,
        };
        let setup = Setup {
            level,
            absent,
            policy,
            timings,
        };
        let start = (job, setup);
        let (run, first) = thinking(policy, &start, |(job, setup)| {
            Run::start_with(job, setup.clone())
        })
        .await
        .map_err(|e| e.to_string())?;
        let (job, setup) = start;
        let new = NewRun {
            cell: self.id,
            job_version: row.version_id,
            operator,
            setup,
            at: now_ms(),
        };
        let dispatched = first.clone();
        let id = self
            .db
            .create_run(&new, move |id| LiveRun::first_started(id, &dispatched))
            .await
            .map_err(db_error)?;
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
        self.progress.clear();
        self.send_goals(&started);
        Ok(())
    }

    pub(super) async fn operator_report(
        &mut self,
        instruction_id: &str,
        error: Option<ErrorKind>,
        note: Option<String>,
    ) -> Result<(), String> {
        let live = self.live.as_ref().ok_or("there is no run in this cell")?;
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
            .ok_or_else(|| format!("instruction '{instruction_id}' is not the current one"))?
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

    pub(super) async fn abort(&mut self, reason: String) -> Result<(), String> {
        let reason = reason.trim().to_string();
        if reason.is_empty() {
            return Err("say why the run is aborted".to_string());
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
