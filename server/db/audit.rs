//! The audit trail: every change a person makes, with the signed-in account that made it,
//! written by `record` inside the transaction of the change itself, so no change is stored
//! without its row and no row without its change. Read back filtered for `/audit`.

use sqlx::{FromRow, QueryBuilder, Sqlite, SqliteConnection};

use super::{Db, now_ms};

/// Who made a change: an account, or the server's own command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Author {
    pub account: Option<i64>,
    pub name: String,
}

impl Author {
    pub fn account(id: i64, name: &str) -> Author {
        Author {
            account: Some(id),
            name: name.to_string(),
        }
    }

    /// `tandem users ...`, `tandem stations ...`, `tandem robots ...` run on the server.
    pub fn command_line() -> Author {
        Author {
            account: None,
            name: "command line".to_string(),
        }
    }

    /// The server itself: the demo seed, the in-process Panda's token.
    pub fn server() -> Author {
        Author {
            account: None,
            name: "server".to_string(),
        }
    }
}

/// What was done. The names are what the trail stores and `/audit` filters by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    JobCreated,
    JobImported,
    JobEdited,
    JobReleased,
    VersionRetired,
    LevelSet,
    LevelOverridden,
    RunAborted,
    RunResumed,
    CellCreated,
    CellChanged,
    ActorPut,
    ActorRemoved,
    RobotToken,
    StationEnrolled,
    StationLink,
    StationRevoked,
    AccountCreated,
    AccountRoles,
    AccountPassword,
    AccountDisabled,
    AccountEnabled,
    AccountBadge,
    AccountPin,
    ApiTokenCreated,
    ApiTokenRevoked,
    MediaUploaded,
    OrderCreated,
    OrderCancelled,
    HelpCalled,
    HelpAcknowledged,
    HelpResolved,
}

impl Action {
    pub const ALL: [Action; 32] = [
        Action::JobCreated,
        Action::JobImported,
        Action::JobEdited,
        Action::JobReleased,
        Action::VersionRetired,
        Action::LevelSet,
        Action::LevelOverridden,
        Action::RunAborted,
        Action::RunResumed,
        Action::CellCreated,
        Action::CellChanged,
        Action::ActorPut,
        Action::ActorRemoved,
        Action::RobotToken,
        Action::StationEnrolled,
        Action::StationLink,
        Action::StationRevoked,
        Action::AccountCreated,
        Action::AccountRoles,
        Action::AccountPassword,
        Action::AccountDisabled,
        Action::AccountEnabled,
        Action::AccountBadge,
        Action::AccountPin,
        Action::ApiTokenCreated,
        Action::ApiTokenRevoked,
        Action::MediaUploaded,
        Action::OrderCreated,
        Action::OrderCancelled,
        Action::HelpCalled,
        Action::HelpAcknowledged,
        Action::HelpResolved,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Action::JobCreated => "job created",
            Action::JobImported => "job imported",
            Action::JobEdited => "job edited",
            Action::JobReleased => "job released",
            Action::VersionRetired => "version retired",
            Action::LevelSet => "level set",
            Action::LevelOverridden => "level overridden",
            Action::RunAborted => "run aborted",
            Action::RunResumed => "run resumed",
            Action::CellCreated => "cell created",
            Action::CellChanged => "cell changed",
            Action::ActorPut => "actor added or changed",
            Action::ActorRemoved => "actor removed",
            Action::RobotToken => "robot token made",
            Action::StationEnrolled => "station enrolled",
            Action::StationLink => "station link made",
            Action::StationRevoked => "station revoked",
            Action::AccountCreated => "account created",
            Action::AccountRoles => "roles changed",
            Action::AccountPassword => "password changed",
            Action::AccountDisabled => "account disabled",
            Action::AccountEnabled => "account enabled",
            Action::AccountBadge => "badge set",
            Action::AccountPin => "PIN set",
            Action::ApiTokenCreated => "API token created",
            Action::ApiTokenRevoked => "API token revoked",
            Action::MediaUploaded => "picture or video uploaded",
            Action::OrderCreated => "work order created",
            Action::OrderCancelled => "work order cancelled",
            Action::HelpCalled => "help called",
            Action::HelpAcknowledged => "help acknowledged",
            Action::HelpResolved => "help resolved",
        }
    }

    pub fn named(name: &str) -> Option<Action> {
        Action::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// A change to record: who, what, on what, with what details (a JSON object).
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub by: Author,
    pub action: Action,
    pub subject: String,
    pub details: serde_json::Value,
}

impl Record {
    pub fn new(by: &Author, action: Action, subject: impl Into<String>) -> Record {
        Record {
            by: by.clone(),
            action,
            subject: subject.into(),
            details: serde_json::json!({}),
        }
    }

    pub fn with(mut self, details: serde_json::Value) -> Record {
        self.details = details;
        self
    }

    /// Writes the row on `conn`, which holds the change's transaction.
    pub async fn write(&self, conn: &mut SqliteConnection) -> Result<(), sqlx::Error> {
        record(
            conn,
            &self.by,
            self.action,
            &self.subject,
            self.details.clone(),
        )
        .await
    }
}

/// Writes one row of the trail on `conn`, which holds the change's transaction.
pub async fn record(
    conn: &mut SqliteConnection,
    by: &Author,
    action: Action,
    subject: &str,
    details: serde_json::Value,
) -> Result<(), sqlx::Error> {
    sqlx::query(
        "INSERT INTO audit (at, account_id, account_name, action, subject, details)
         VALUES (?, ?, ?, ?, ?, ?)",
    )
    .bind(now_ms())
    .bind(by.account)
    .bind(&by.name)
    .bind(action.name())
    .bind(subject)
    .bind(details.to_string())
    .execute(conn)
    .await?;
    Ok(())
}

#[derive(Debug, Clone, FromRow, PartialEq)]
pub struct AuditRow {
    pub id: i64,
    pub at: i64,
    pub account_id: Option<i64>,
    pub account_name: String,
    pub action: String,
    pub subject: String,
    /// JSON object.
    pub details: String,
}

/// Which rows `/audit` shows; every part optional.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AuditQuery {
    /// The name the row was written with (the account's name then), in any case.
    pub account: Option<String>,
    pub action: Option<Action>,
    /// ms, included.
    pub from: Option<i64>,
    /// ms, excluded.
    pub until: Option<i64>,
}

fn filtered(head: &str, query: &AuditQuery) -> QueryBuilder<Sqlite> {
    let mut sql = QueryBuilder::new(head);
    sql.push(" WHERE 1 = 1");
    if let Some(account) = &query.account {
        sql.push(" AND account_name = ")
            .push_bind(account.clone())
            .push(" COLLATE NOCASE");
    }
    if let Some(action) = query.action {
        sql.push(" AND action = ").push_bind(action.name());
    }
    if let Some(from) = query.from {
        sql.push(" AND at >= ").push_bind(from);
    }
    if let Some(until) = query.until {
        sql.push(" AND at < ").push_bind(until);
    }
    sql
}

impl Db {
    /// Writes a row for a change committed elsewhere (a run's abort, in its event log).
    pub async fn record(&self, audit: &Record) -> Result<(), sqlx::Error> {
        let mut conn = self.pool.acquire().await?;
        audit.write(&mut conn).await
    }

    /// The rows `query` selects, newest first; `page`: (limit, offset), `None` for all.
    pub async fn audit(
        &self,
        query: &AuditQuery,
        page: Option<(i64, i64)>,
    ) -> Result<Vec<AuditRow>, sqlx::Error> {
        let mut sql = filtered(
            "SELECT id, at, account_id, account_name, action, subject, details FROM audit",
            query,
        );
        sql.push(" ORDER BY at DESC, id DESC");
        if let Some((limit, offset)) = page {
            sql.push(" LIMIT ").push_bind(limit);
            sql.push(" OFFSET ").push_bind(offset);
        }
        sql.build_query_as().fetch_all(&self.pool).await
    }

    pub async fn count_audit(&self, query: &AuditQuery) -> Result<i64, sqlx::Error> {
        let (count,): (i64,) = filtered("SELECT COUNT(*) FROM audit", query)
            .build_query_as()
            .fetch_one(&self.pool)
            .await?;
        Ok(count)
    }

    /// The names the trail's rows were written with, for the filter's choice.
    pub async fn audit_names(&self) -> Result<Vec<String>, sqlx::Error> {
        let rows: Vec<(String,)> =
            sqlx::query_as("SELECT DISTINCT account_name FROM audit ORDER BY account_name")
                .fetch_all(&self.pool)
                .await?;
        Ok(rows.into_iter().map(|(n,)| n).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_is_found_again_by_its_name_and_no_two_share_one() {
        for action in Action::ALL {
            assert_eq!(Action::named(action.name()), Some(action));
        }
        let mut names: Vec<_> = Action::ALL.iter().map(|a| a.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Action::ALL.len());
    }
}
