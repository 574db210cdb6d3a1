//! The runs as a supervisor reviews them: filtered and paginated lists with the names of
//! their cell, job and operator, one run with its timed event log, and an operator's ended
//! runs of a job for the expertise rule. Read-only; the runs are written in [`super::runs`].

use sqlx::{FromRow, QueryBuilder, Sqlite};

use super::Db;
use super::states::RunOutcome;
use crate::core::policy::Policy;
use crate::core::scheduler::Setup;

/// Which runs a list shows. `outcome` is a stored outcome: a blocked run is an open one
/// whose log leaves it blocked, which only a replay can tell.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunQuery {
    pub cell: Option<i64>,
    pub job: Option<i64>,
    pub operator: Option<i64>,
    pub outcome: Option<RunOutcome>,
    /// Started at or after, ms.
    pub from: Option<i64>,
    /// Started before, ms.
    pub until: Option<i64>,
    /// Built for the work order of this number (docs/plant.md).
    pub order: Option<String>,
    /// Built the product of this serial number.
    pub serial: Option<String>,
}

/// A run with the names a reader needs.
#[derive(Debug, Clone, FromRow, PartialEq)]
pub struct ReviewRow {
    pub id: i64,
    pub cell_id: i64,
    pub cell: String,
    pub job_id: i64,
    pub job: String,
    pub job_version_id: i64,
    pub version: i64,
    pub operator_id: i64,
    pub operator: String,
    pub level: i64,
    /// JSON array of actor ids.
    pub absent: String,
    pub started_at: i64,
    pub ended_at: Option<i64>,
    pub outcome: RunOutcome,
    pub reason: Option<String>,
    pub policy: Policy,
    /// JSON object, see `Timings`.
    pub timings: String,
    /// The expertise rule's figures, stored when the run ended (none for an open run or
    /// one that ended before they were stored).
    pub operator_failures: Option<i64>,
    pub time_ratio: Option<f64>,
    /// The work order it was built for (docs/plant.md).
    pub order_id: Option<i64>,
}

impl ReviewRow {
    /// How the run was started, to replay it.
    pub fn setup(&self) -> Setup {
        super::runs::setup(self.level, &self.absent, self.policy, &self.timings)
    }
}

/// An ended run as the expertise rule reads it: what it weighs, without the names and the
/// set-up a review needs (the rule reads these at every run's start and end).
#[derive(Debug, Clone, FromRow, PartialEq)]
pub struct RuleRow {
    pub id: i64,
    pub level: i64,
    pub started_at: i64,
    pub ended_at: Option<i64>,
    pub outcome: RunOutcome,
    /// As in [`ReviewRow`].
    pub operator_failures: Option<i64>,
    pub time_ratio: Option<f64>,
}

impl From<&ReviewRow> for RuleRow {
    fn from(row: &ReviewRow) -> RuleRow {
        RuleRow {
            id: row.id,
            level: row.level,
            started_at: row.started_at,
            ended_at: row.ended_at,
            outcome: row.outcome,
            operator_failures: row.operator_failures,
            time_ratio: row.time_ratio,
        }
    }
}

const SELECT: &str = "SELECT r.id, r.cell_id, c.name AS cell, v.job_id, j.name AS job,
        r.job_version_id, v.version, r.operator_id, o.name AS operator, r.level, r.absent,
        r.started_at, r.ended_at, r.outcome, r.reason, r.policy, r.timings,
        r.operator_failures, r.time_ratio, r.order_id
    FROM runs r
    JOIN cells c ON c.id = r.cell_id
    JOIN job_versions v ON v.id = r.job_version_id
    JOIN jobs j ON j.id = v.job_id
    JOIN operators o ON o.id = r.operator_id
    WHERE 1 = 1";

fn filtered(head: &str, query: &RunQuery) -> QueryBuilder<Sqlite> {
    let mut sql = QueryBuilder::new(head);
    if let Some(cell) = query.cell {
        sql.push(" AND r.cell_id = ").push_bind(cell);
    }
    if let Some(job) = query.job {
        sql.push(" AND v.job_id = ").push_bind(job);
    }
    if let Some(operator) = query.operator {
        sql.push(" AND r.operator_id = ").push_bind(operator);
    }
    if let Some(outcome) = query.outcome {
        sql.push(" AND r.outcome = ").push_bind(outcome);
    }
    if let Some(from) = query.from {
        sql.push(" AND r.started_at >= ").push_bind(from);
    }
    if let Some(until) = query.until {
        sql.push(" AND r.started_at < ").push_bind(until);
    }
    if let Some(order) = &query.order {
        sql.push(" AND r.order_id = (SELECT id FROM work_orders WHERE number = ")
            .push_bind(order.clone())
            .push(")");
    }
    if let Some(serial) = &query.serial {
        sql.push(" AND r.serial = ").push_bind(serial.clone());
    }
    sql
}

impl Db {
    /// The runs `query` selects, newest first; `page`: (limit, offset), `None` for all.
    pub async fn review_runs(
        &self,
        query: &RunQuery,
        page: Option<(i64, i64)>,
    ) -> Result<Vec<ReviewRow>, sqlx::Error> {
        let mut sql = filtered(SELECT, query);
        sql.push(" ORDER BY r.started_at DESC, r.id DESC");
        if let Some((limit, offset)) = page {
            sql.push(" LIMIT ").push_bind(limit);
            sql.push(" OFFSET ").push_bind(offset);
        }
        sql.build_query_as().fetch_all(&self.pool).await
    }

    /// How many runs `query` selects.
    pub async fn count_runs(&self, query: &RunQuery) -> Result<i64, sqlx::Error> {
        let head = "SELECT COUNT(*) FROM runs r JOIN job_versions v ON v.id = r.job_version_id
            WHERE 1 = 1";
        let (count,): (i64,) = filtered(head, query)
            .build_query_as()
            .fetch_one(&self.pool)
            .await?;
        Ok(count)
    }

    pub async fn review_run(&self, id: i64) -> Result<Option<ReviewRow>, sqlx::Error> {
        let mut sql = QueryBuilder::new(SELECT);
        // `+?`: see `sessions::SESSION` (every run's end asks this).
        sql.push(" AND r.id = +").push_bind(id);
        sql.build_query_as().fetch_optional(&self.pool).await
    }

    /// An operator's ended runs of a job that ended after `after` (ms), oldest first, at
    /// most the newest `limit` of them.
    pub async fn ended_runs(
        &self,
        operator: i64,
        job: i64,
        after: i64,
        limit: i64,
    ) -> Result<Vec<RuleRow>, sqlx::Error> {
        let mut sql = QueryBuilder::new(
            "SELECT r.id, r.level, r.started_at, r.ended_at, r.outcome, r.operator_failures,
                r.time_ratio
            FROM runs r JOIN job_versions v ON v.id = r.job_version_id WHERE 1 = 1",
        );
        // `+?`: see `sessions::SESSION`, the same planner's guess at a bound value.
        sql.push(" AND r.operator_id = +").push_bind(operator);
        sql.push(" AND v.job_id = +").push_bind(job);
        sql.push(" AND r.outcome IN ('finished', 'aborted') AND r.ended_at > ")
            .push_bind(after);
        // The limit is written into the text, not bound: SQLite plans a bound LIMIT for its
        // value and plans the statement again whenever it changes to or from 0 or 1, and
        // the rule asks for 1 before a run and more after one, so this five-way join was
        // planned anew at every run's start and end (14% of the server's CPU with 100
        // cells at saturation). Two texts, each prepared once.
        sql.push(" ORDER BY r.ended_at DESC, r.id DESC LIMIT ")
            .push(limit);
        let mut rows: Vec<RuleRow> = sql.build_query_as().fetch_all(&self.pool).await?;
        rows.reverse();
        Ok(rows)
    }
}
