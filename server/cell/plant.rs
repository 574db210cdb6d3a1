//! What the plant asks of a cell (docs/plant.md): a run started for a work order checks the
//! order and the product's serial number, and every logged event brings the messages for
//! the plant's broker that tell of it, written with the event (the outbox).

use super::CellError;
use super::live::{LiveRun, Planned};
use super::runtime::Cell;
use crate::core::job::{ActorKind, Job};
use crate::db::orders::OrderRow;
use crate::db::runs::{Opening, Started};
use crate::db::states::VersionStatus;
use crate::plant::messages::{self, RunTag};

impl Cell {
    /// The work order a run is started for, checked: it exists, takes runs, is of `job`.
    pub(super) async fn order_for(
        &self,
        job: i64,
        number: Option<&str>,
    ) -> Result<Option<OrderRow>, CellError> {
        let Some(number) = number.map(str::trim).filter(|n| !n.is_empty()) else {
            return Ok(None);
        };
        let order = self
            .db
            .order_by_number(number)
            .await?
            .ok_or_else(|| CellError::NoOrder(number.to_string()))?;
        if !order.state().takes_runs() {
            return Err(CellError::OrderClosed {
                state: order.state().name(),
                order: order.number,
            });
        }
        if order.version_status == VersionStatus::Retired {
            return Err(CellError::OrderRetired {
                order: order.number,
                version: order.version,
            });
        }
        if order.job_id != job {
            return Err(CellError::OrderOfJob {
                order: order.number,
                job: order.job,
            });
        }
        Ok(Some(order))
    }

    /// The serial number a run is started with: one the job's rule takes, one the order
    /// lists (when it lists them), not built before unless the order is a rework order,
    /// and not being built elsewhere now.
    pub(super) async fn serial_for(
        &self,
        job: &Job,
        order: Option<&OrderRow>,
        serial: Option<&str>,
    ) -> Result<Option<String>, CellError> {
        let Some(serial) = job.serial.accept(serial).map_err(CellError::Serial)? else {
            return Ok(None);
        };
        if let Some(order) = order {
            let listed = self.db.order_serials(order.id).await?;
            if !listed.is_empty() && !listed.contains(&serial) {
                return Err(CellError::SerialNotListed {
                    serial,
                    order: order.number.clone(),
                });
            }
        }
        if let Some(open) = self.db.serial_run(&serial, "open").await? {
            return Err(CellError::SerialInWork {
                serial,
                cell: open.cell_id,
            });
        }
        if !order.is_some_and(|o| o.rework) {
            if let Some(built) = self.db.serial_run(&serial, "finished").await? {
                return Err(CellError::SerialBuilt {
                    serial,
                    run: built.run,
                });
            }
        }
        Ok(Some(serial))
    }

    /// What the run's messages name; its `run` is filled in once the run has an id.
    pub(super) fn run_tag(
        &self,
        job: &Job,
        version: i64,
        order: Option<&OrderRow>,
        serial: Option<String>,
        operator: &str,
        at: i64,
    ) -> RunTag {
        RunTag {
            run: 0,
            cell: self.id,
            job: job.name.clone(),
            version,
            order: order.map(|o| o.number.clone()),
            serial,
            operator: operator.to_string(),
            robots: job
                .actors
                .iter()
                .filter(|a| a.kind == ActorKind::Robot)
                .map(|a| a.id.clone())
                .collect(),
            started_at: at,
        }
    }

    /// What a run's start writes, given its id: its first executions and, with a broker
    /// configured, the messages of the start.
    pub(super) fn opening(
        &self,
        tag: &RunTag,
    ) -> impl Fn(i64, Vec<Started>) -> Opening + Send + Sync + use<> {
        let topics = self.settings.topics.clone();
        let tag = tag.clone();
        move |id, started| {
            let outbox = topics.as_ref().map_or_else(Vec::new, |topics| {
                let tag = RunTag {
                    run: id,
                    ..tag.clone()
                };
                messages::run_started(topics, &tag, &started)
            });
            Opening { started, outbox }
        }
    }

    /// Adds to a planned event the messages that tell the plant of it.
    pub(super) fn tell_plant(&self, before: &LiveRun, planned: &mut Planned) {
        let (Some(topics), Some(tag)) = (&self.settings.topics, &self.tag) else {
            return;
        };
        let who = |instruction: &str| {
            let task = before.running_task(instruction)?;
            let actor = before.run.task(task)?.task.actor.clone();
            Some((task.to_string(), actor))
        };
        let status = planned.next.run.status();
        let (outbox, response) = messages::run_event(
            topics,
            tag,
            &planned.record,
            &planned.decisions,
            before.run.status().kind(),
            (status.kind(), status.reason()),
            &who,
        );
        planned.record.outbox = outbox;
        planned.record.response = response;
    }

    /// The tag of a run rebuilt from its log, so its further events are told too.
    pub(super) async fn restore_tag(&mut self, live: &LiveRun, row: &crate::db::runs::RunRow) {
        let version = match self.db.version_number(row.job_version_id).await {
            Ok(v) => v.unwrap_or(0),
            Err(err) => {
                tracing::error!(%err, run = row.id, "the run's job version cannot be read");
                0
            }
        };
        let order = match row.order_id {
            Some(id) => self.db.order(id).await.ok().flatten(),
            None => None,
        };
        let tag = self.run_tag(
            &live.job,
            version,
            order.as_ref(),
            row.serial.clone(),
            &live.operator,
            row.started_at,
        );
        self.tag = Some(RunTag { run: row.id, ..tag });
    }
}
