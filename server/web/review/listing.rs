//! The run filters every list shares (cell, job, operator, outcome, date range, work order,
//! serial number, page), read
//! from a query string with a message naming the field that is wrong, and one page of run
//! summaries: each run with its makespan, failures, recovery paths, level and metrics.

use serde::{Deserialize, Serialize};

use crate::core::policy::Policy;
use crate::core::status::{InstructionKind, RunStatus};
use crate::db::Db;
use crate::db::review::RunQuery;
use crate::floor::clock::PlantClock;
use crate::review::history::{self, RunReview};
use crate::web::error::WebError;

pub(crate) const PAGE_SIZE: i64 = 25;

/// The query string as typed; every field optional and checked by [`Filters::parse`].
#[derive(Debug, Clone, Default, Deserialize)]
pub(crate) struct FilterParams {
    pub cell: Option<String>,
    pub job: Option<String>,
    pub operator: Option<String>,
    pub outcome: Option<String>,
    pub from: Option<String>,
    pub to: Option<String>,
    pub order: Option<String>,
    pub serial: Option<String>,
    pub page: Option<String>,
}

/// The filters, checked.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Filters {
    pub query: RunQuery,
    pub status: Option<RunStatus>,
    pub page: i64,
    /// As typed, to fill the form again.
    pub params: Echo,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Echo {
    pub cell: String,
    pub job: String,
    pub operator: String,
    pub outcome: String,
    pub from: String,
    pub to: String,
    pub order: String,
    pub serial: String,
}

fn given(value: &Option<String>) -> Option<&str> {
    value.as_deref().map(str::trim).filter(|v| !v.is_empty())
}

fn id(field: &str, value: &Option<String>) -> Result<Option<i64>, WebError> {
    given(value)
        .map(|v| {
            v.parse::<i64>().map_err(|_| {
                WebError::BadRequest(format!("The {field} filter must be a number, not '{v}'."))
            })
        })
        .transpose()
}

/// The days of a `from` and `to` filter in the plant (both optional, `to` included), as
/// `[from, until)` in ms; a field that is no date is named.
pub(crate) fn day_range(
    clock: &PlantClock,
    from: Option<&str>,
    to: Option<&str>,
) -> Result<(Option<i64>, Option<i64>), WebError> {
    let day = |field: &str, value: Option<&str>| {
        value
            .map(str::trim)
            .filter(|v| !v.is_empty())
            .map(|v| {
                clock.parse_day(v).ok_or_else(|| {
                    WebError::BadRequest(format!(
                        "The '{field}' date must be a day written YYYY-MM-DD, not '{v}'."
                    ))
                })
            })
            .transpose()
    };
    let from = day("from", from)?.map(|(from, _)| from);
    let until = day("to", to)?.map(|(_, until)| until);
    if let (Some(from), Some(until)) = (from, until) {
        if until <= from {
            return Err(WebError::BadRequest(
                "The 'to' date is before the 'from' date.".to_string(),
            ));
        }
    }
    Ok((from, until))
}

impl Filters {
    pub(crate) fn parse(clock: &PlantClock, p: &FilterParams) -> Result<Filters, WebError> {
        let status = match given(&p.outcome) {
            None => None,
            Some(v) => Some(RunStatus::named(v).ok_or_else(|| {
                let [first @ .., last] = RunStatus::ALL.map(RunStatus::as_str);
                WebError::BadRequest(format!(
                    "The outcome filter must be one of {} or {last}, not '{v}'.",
                    first.join(", ")
                ))
            })?),
        };
        let (from, until) = day_range(clock, p.from.as_deref(), p.to.as_deref())?;
        let page = match given(&p.page) {
            None => 1,
            Some(v) => v.parse::<i64>().ok().filter(|n| *n >= 1).ok_or_else(|| {
                WebError::BadRequest(format!("The page must be a number from 1, not '{v}'."))
            })?,
        };
        let echo = |v: &Option<String>| given(v).unwrap_or_default().to_string();
        Ok(Filters {
            query: RunQuery {
                cell: id("cell", &p.cell)?,
                job: id("job", &p.job)?,
                operator: id("operator", &p.operator)?,
                outcome: status.map(Into::into),
                from,
                until,
                order: given(&p.order).map(str::to_string),
                serial: given(&p.serial).map(str::to_string),
            },
            status,
            page,
            params: Echo {
                cell: echo(&p.cell),
                job: echo(&p.job),
                operator: echo(&p.operator),
                outcome: echo(&p.outcome),
                from: echo(&p.from),
                to: echo(&p.to),
                order: echo(&p.order),
                serial: echo(&p.serial),
            },
        })
    }

    /// The filters as a query string (without the page), for links and exports.
    pub(crate) fn query_string(&self) -> String {
        let e = &self.params;
        [
            ("cell", &e.cell),
            ("job", &e.job),
            ("operator", &e.operator),
            ("outcome", &e.outcome),
            ("from", &e.from),
            ("to", &e.to),
            ("order", &e.order),
            ("serial", &e.serial),
        ]
        .iter()
        .filter(|(_, v)| !v.is_empty())
        .map(|(k, v)| format!("{k}={}", encode(v)))
        .collect::<Vec<_>>()
        .join("&")
    }
}

fn encode(value: &str) -> String {
    value
        .bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' => (b as char).to_string(),
            _ => format!("%{b:02X}"),
        })
        .collect()
}

/// One run in a list, in the words of the exports (docs/review.md names each field).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub(crate) struct RunSummary {
    pub run: i64,
    pub cell: String,
    pub job: String,
    pub job_version: i64,
    pub operator: String,
    pub operator_id: i64,
    pub level: i64,
    /// Merged when the operator got a merged instruction, else step.
    pub instructions: InstructionKind,
    /// How ready tasks were picked.
    pub policy: Policy,
    pub outcome: RunStatus,
    pub reason: Option<String>,
    pub started_at: String,
    pub ended_at: Option<String>,
    pub makespan_s: f64,
    pub tasks: usize,
    pub failures: usize,
    pub recoveries: usize,
    pub h_idle: f64,
    pub r_idle: f64,
    pub c_act: f64,
    pub f_del: f64,
}

impl RunSummary {
    pub(crate) fn of(review: &RunReview, clock: &PlantClock) -> RunSummary {
        let (row, m) = (&review.row, &review.fluency);
        let round = |x: f64| (x * 10_000.0).round() / 10_000.0;
        RunSummary {
            run: row.id,
            cell: row.cell.clone(),
            job: row.job.clone(),
            job_version: row.version,
            operator: row.operator.clone(),
            operator_id: row.operator_id,
            level: row.level,
            instructions: review.instructions,
            policy: row.policy,
            outcome: review.status,
            reason: review.reason.clone(),
            started_at: clock.moment(row.started_at),
            ended_at: row.ended_at.map(|at| clock.moment(at)),
            makespan_s: round(m.makespan),
            tasks: m.tasks,
            failures: m.failures,
            recoveries: review.recoveries,
            h_idle: round(m.h_idle),
            r_idle: round(m.r_idle),
            c_act: round(m.c_act),
            f_del: round(m.f_del),
        }
    }
}

/// A page of runs (or all of them, for the exports).
pub(crate) struct Listing {
    pub runs: Vec<RunReview>,
    pub total: i64,
}

/// The runs `filters` select, newest first: one page, or all when `all`.
pub(crate) async fn list(db: &Db, filters: &Filters, all: bool) -> Result<Listing, WebError> {
    let offset = (filters.page - 1).saturating_mul(PAGE_SIZE);
    match filters.status {
        // Blocked or running is the open runs a replay says so of: few, one per cell at most.
        Some(status) if status.is_open() => {
            let mut runs = Vec::new();
            for row in db.review_runs(&filters.query, None).await? {
                let review = history::review_row(db, row).await?;
                if review.status == status {
                    runs.push(review);
                }
            }
            let total = runs.len() as i64;
            if !all {
                runs = runs
                    .into_iter()
                    .skip(usize::try_from(offset).unwrap_or(usize::MAX))
                    .take(PAGE_SIZE as usize)
                    .collect();
            }
            Ok(Listing { runs, total })
        }
        _ => {
            let total = db.count_runs(&filters.query).await?;
            let page = (!all).then_some((PAGE_SIZE, offset));
            let mut runs = Vec::new();
            for row in db.review_runs(&filters.query, page).await? {
                runs.push(history::review_row(db, row).await?);
            }
            Ok(Listing { runs, total })
        }
    }
}
