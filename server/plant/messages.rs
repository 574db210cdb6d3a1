//! The messages Tandem publishes to the plant's broker, as docs/integration.md documents them
//! (topics and payloads are a contract with the plant's MES and dashboards: change both
//! together). Built by the cell from what it logs, so every message comes from one logged
//! event; the outbox adds each message's `"id"`. Pure: no clock, no I/O.

use serde_json::{Value, json};

use crate::core::scheduler::Decision;
use crate::core::status::RunStatus;
use crate::db::help_calls::HelpCallRow;
use crate::db::outbox::Outgoing;
use crate::db::runs::{EventRecord, Started};

/// Where the messages go: under the plant's ISA-95 prefix
/// (`{enterprise}/{site}/{area}/{line}`), one branch per cell.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    pub prefix: String,
}

impl Topics {
    /// `{prefix}/cell-{id}/tandem`: the cell's branch.
    pub fn cell(&self, cell: i64) -> String {
        format!("{}/cell-{cell}/tandem", self.prefix)
    }

    /// Run events, in order, on one topic (a broker keeps the order of one topic only).
    pub fn events(&self, cell: i64) -> String {
        format!("{}/run/event", self.cell(cell))
    }

    /// A run's job response when it ends.
    pub fn response(&self, cell: i64) -> String {
        format!("{}/run/response", self.cell(cell))
    }

    /// The cell's state, retained.
    pub fn state(&self, cell: i64) -> String {
        format!("{}/state", self.cell(cell))
    }

    /// The cell's calls for help: raised, acknowledged, resolved (docs/floor.md).
    pub fn help(&self, cell: i64) -> String {
        format!("{}/help", self.cell(cell))
    }

    /// The server's own status, retained: `online`, and the last will's `offline`.
    pub fn server(&self) -> String {
        format!("{}/tandem/status", self.prefix)
    }
}

/// What every message of a run names.
#[derive(Debug, Clone, PartialEq)]
pub struct RunTag {
    /// 0 until the run's row exists: the outbox fills in the start's messages' `"run"`.
    pub run: i64,
    pub cell: i64,
    pub job: String,
    pub version: i64,
    pub order: Option<String>,
    pub serial: Option<String>,
    pub operator: String,
    /// The job's robot actors.
    pub robots: Vec<String>,
    pub started_at: i64,
}

/// The task and actor of an execution, which the cell knows and the log row does not.
pub type Who<'a> = &'a dyn Fn(&str) -> Option<(String, String)>;

impl RunTag {
    fn event(&self, kind: &str, at: i64, fields: Value) -> Value {
        let mut event = json!({
            "kind": kind, "run": self.run, "cell": self.cell, "order": self.order,
            "serial": self.serial, "at": at,
        });
        if let (Some(event), Value::Object(fields)) = (event.as_object_mut(), fields) {
            event.extend(fields);
        }
        event
    }

    fn state(&self, status: RunStatus, at: i64, reason: Option<&str>) -> Value {
        let state = match status {
            RunStatus::Running => "running",
            RunStatus::Blocked => "blocked",
            RunStatus::WaitingForSupervisor => "waiting",
            RunStatus::Finished | RunStatus::Aborted => "idle",
        };
        json!({
            "cell": self.cell, "state": state, "run": self.run, "order": self.order,
            "serial": self.serial, "reason": reason, "at": at,
        })
    }
}

fn dispatched(tag: &RunTag, started: &[Started], at: i64) -> impl Iterator<Item = Value> {
    started.iter().map(move |s| {
        let fields = json!({"task": s.task, "actor": s.actor, "instruction_id": s.instruction_id});
        tag.event("dispatched", at, fields)
    })
}

fn on(topic: String, payload: Value, retain: bool) -> Outgoing {
    Outgoing {
        topic,
        payload,
        retain,
    }
}

/// A run's start: `started`, a `dispatched` for each first task, the cell's new state.
pub fn run_started(topics: &Topics, tag: &RunTag, started: &[Started]) -> Vec<Outgoing> {
    let at = tag.started_at;
    let head = tag.event(
        "started",
        at,
        json!({"job": tag.job, "version": tag.version, "operator": tag.operator}),
    );
    let events = std::iter::once(head).chain(dispatched(tag, started, at));
    let mut out: Vec<Outgoing> = events
        .map(|e| on(topics.events(tag.cell), e, false))
        .collect();
    let state = tag.state(RunStatus::Running, at, None);
    out.push(on(topics.state(tag.cell), state, true));
    out
}

/// What one logged event tells the plant, in this order: the executions it ended (`done`,
/// `failed`, `cancelled`), recovery paths inserted, tasks dispatched, then `blocked`,
/// `finished` or `aborted`, and the cell's state when it changed. The job response of a run
/// that ended is the second value (the outbox adds its steps).
pub fn run_event(
    topics: &Topics,
    tag: &RunTag,
    record: &EventRecord,
    decisions: &[Decision],
    before: RunStatus,
    after: (RunStatus, Option<&str>),
    who: Who<'_>,
) -> (Vec<Outgoing>, Option<Outgoing>) {
    let at = record.at;
    let mut events = Vec::new();
    for ended in &record.ended {
        let (task, actor) = who(&ended.instruction_id).unwrap_or_default();
        let fields = json!({
            "task": task, "actor": actor, "instruction_id": ended.instruction_id,
            "error": ended.error, "note": ended.note,
        });
        events.push(tag.event(ended.outcome.as_str(), at, fields));
    }
    for decision in decisions {
        if let Decision::Recovery {
            task,
            kind,
            inserted,
        } = decision
        {
            let fields = json!({"task": task, "recovery": kind, "inserted": inserted});
            events.push(tag.event("recovery", at, fields));
        }
    }
    events.extend(dispatched(tag, &record.started, at));
    let (status, reason) = after;
    let end = match status {
        RunStatus::Blocked if before != RunStatus::Blocked => Some("blocked"),
        RunStatus::WaitingForSupervisor if before != RunStatus::WaitingForSupervisor => {
            Some("waiting")
        }
        RunStatus::Finished => Some("finished"),
        RunStatus::Aborted => Some("aborted"),
        _ => None,
    };
    if let Some(kind) = end {
        events.push(tag.event(kind, at, json!({"reason": reason})));
    }
    let mut out: Vec<Outgoing> = events
        .into_iter()
        .map(|e| on(topics.events(tag.cell), e, false))
        .collect();
    if status != before {
        out.push(on(
            topics.state(tag.cell),
            tag.state(status, at, reason),
            true,
        ));
    }
    let response = record.outcome.as_ref().map(|end| {
        let payload = json!({
            "run": tag.run, "cell": tag.cell, "order": tag.order, "serial": tag.serial,
            "job": tag.job, "version": tag.version, "operator": tag.operator,
            "robots": tag.robots, "started_at": tag.started_at, "ended_at": at,
            "outcome": end.outcome.as_str(), "reason": end.reason,
        });
        on(topics.response(tag.cell), payload, false)
    });
    (out, response)
}

/// A step of a call for help (`raised`, `acknowledged` or `resolved`), with the whole call
/// as it stands after it.
pub fn help_call(topics: &Topics, kind: &str, call: &HelpCallRow, at: i64) -> Outgoing {
    let payload = json!({
        "kind": kind, "call": call.id, "cell": call.cell_id, "run": call.run_id,
        "reason": call.reason.name(), "note": call.note, "raised_by": call.raised_by,
        "raised_at": call.raised_at, "acknowledged_by": call.acknowledged_by,
        "acknowledged_at": call.acknowledged_at, "resolved_by": call.resolved_by,
        "resolved_at": call.resolved_at, "at": at,
    });
    on(topics.help(call.cell_id), payload, false)
}
