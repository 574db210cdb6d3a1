//! Re-estimating an operator's level for a job from their logged runs, with
//! `core::expertise::assess`: after each run ends and before each run starts (when a long
//! pause may cost a level). A change sets the level the next run starts with and writes its
//! audit row, with the runs and figures it rests on. Only runs ended after the last change
//! count (docs/expertise.md), so a supervisor's override is never undone by old evidence.

use serde_json::json;

use super::history;
use crate::core::expertise::{Change, Rule, assess};
use crate::db::Db;
use crate::db::levels::{NewLevelChange, RULE};

/// How many of the newest runs since the last change the rule looks at. It needs the last
/// `promote_after` at the level (or `demote_window` of any); the margin covers runs started
/// at another level before a change that ended after it. Each run's figures are read as
/// stored when it ended; only a run that ended before they were stored is replayed, which
/// is slow (looking at 100 that way stalled 100 busy cells for seconds).
fn runs_looked_at(rule: &Rule) -> i64 {
    let needed = rule.promote_after.max(rule.demote_window) + 10;
    i64::try_from(needed).unwrap_or(i64::MAX)
}

/// An operator's level for a job as it stands, with the highest level the job asks: what
/// the rule starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Standing {
    pub operator: i64,
    pub job: i64,
    pub level: u32,
    /// Nobody is promoted past it.
    pub top: u32,
}

impl Standing {
    /// Reads the operator's level and the job's newest version.
    pub async fn read(db: &Db, operator: i64, job: i64) -> Result<Standing, sqlx::Error> {
        Ok(Standing {
            operator,
            job,
            level: db.level(operator, job).await?,
            top: top_level(db, job).await?,
        })
    }
}

/// Re-estimates the level of the operator of run `run` for its job, after the run ended.
pub async fn after_run(
    db: &Db,
    rule: &Rule,
    run: i64,
    now: i64,
) -> Result<Option<Change>, sqlx::Error> {
    let Some(row) = db.review_run(run).await? else {
        return Ok(None);
    };
    let standing = Standing::read(db, row.operator_id, row.job_id).await?;
    reestimate(db, rule, standing, now, runs_looked_at(rule)).await
}

/// Re-estimates an operator's level for a job before a run starts, from where it stands
/// (the caller has the level and the job at hand). The runs' evidence was weighed when each
/// ended; what can be new now is a long pause, which only the newest run tells, so only it
/// is read.
pub async fn before_run(
    db: &Db,
    rule: &Rule,
    standing: Standing,
    now: i64,
) -> Result<Option<Change>, sqlx::Error> {
    reestimate(db, rule, standing, now, 1).await
}

/// Re-estimates an operator's level for a job at `now` (ms) over the newest `looked_at`
/// runs ended since the last change; writes and returns the change.
async fn reestimate(
    db: &Db,
    rule: &Rule,
    standing: Standing,
    now: i64,
    looked_at: i64,
) -> Result<Option<Change>, sqlx::Error> {
    let Standing {
        operator,
        job,
        level,
        top,
    } = standing;
    let since = db.last_level_change(operator, job).await?;
    let mut records = Vec::new();
    for row in db
        .ended_runs(operator, job, since.unwrap_or(i64::MIN), looked_at)
        .await?
    {
        if let Some(record) = history::rule_record(db, row).await? {
            records.push(record);
        }
    }
    if since.is_none() && records.is_empty() {
        return Ok(None); // a level set by hand at first and never run: nothing to go on
    }
    let since_s = since.map_or(f64::NEG_INFINITY, |ms| ms as f64 / 1000.0);
    let Some(change) = assess(rule, level, top, &records, since_s, now as f64 / 1000.0) else {
        return Ok(None);
    };
    let figures: Vec<_> = records
        .iter()
        .filter(|r| change.evidence.contains(&r.run))
        .map(|r| {
            json!({
                "run": r.run,
                "level": r.level,
                "outcome": r.outcome,
                "operator_failures": r.operator_failures,
                "time_ratio": r.time_ratio.map(|x| (x * 1000.0).round() / 1000.0),
            })
        })
        .collect();
    let evidence = json!({ "runs": change.evidence, "figures": figures });
    db.change_level(
        &NewLevelChange {
            operator,
            job,
            from: change.from,
            to: change.to,
            reason: change.reason.clone(),
            evidence: evidence.to_string(),
            who: RULE.to_string(),
            at: now,
        },
        None,
    )
    .await?;
    tracing::info!(operator, job, from = change.from, to = change.to, reason = %change.reason, "level changed by the rule");
    Ok(Some(change))
}

/// The highest level the newest released version of the job asks of an operator (1 if
/// unknown).
pub(crate) async fn top_level(db: &Db, job: i64) -> Result<u32, sqlx::Error> {
    let Some(row) = db.job(job).await? else {
        return Ok(1);
    };
    Ok(db
        .job_version(row.version_id)
        .await?
        .map_or(1, |job| job.top_level()))
}
