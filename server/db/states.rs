//! The states the database stores as text, as types: a run's outcome, an execution's
//! outcome and its failure kind, a job version's status, and the core's actor kinds and
//! policies. Each reads and writes exactly the words of its column's CHECK constraint (the
//! migrations), so a row never holds an unchecked string and the core needs no sqlx.

use std::fmt;

use serde::Serialize;
use sqlx::Sqlite;
use sqlx::encode::IsNull;
use sqlx::error::BoxDynError;
use sqlx::sqlite::{SqliteArgumentsBuffer, SqliteTypeInfo, SqliteValueRef};

use crate::core::job::ActorKind;
use crate::core::policy::Policy;
use crate::core::recovery::ErrorKind;
use crate::core::status::RunStatus;

/// How a run stands in `runs.outcome`: open until it finishes or is aborted. Whether an
/// open run is blocked only a replay of its log can tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, sqlx::Type)]
#[sqlx(rename_all = "lowercase")]
pub enum RunOutcome {
    Open,
    Finished,
    Aborted,
}

impl RunOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            RunOutcome::Open => "open",
            RunOutcome::Finished => "finished",
            RunOutcome::Aborted => "aborted",
        }
    }
}

impl fmt::Display for RunOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<RunStatus> for RunOutcome {
    fn from(status: RunStatus) -> RunOutcome {
        match status {
            RunStatus::Running | RunStatus::Blocked | RunStatus::WaitingForSupervisor => {
                RunOutcome::Open
            }
            RunStatus::Finished => RunOutcome::Finished,
            RunStatus::Aborted => RunOutcome::Aborted,
        }
    }
}

/// How one dispatch of a task went, in `task_executions.outcome`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, sqlx::Type)]
#[serde(rename_all = "lowercase")]
#[sqlx(rename_all = "lowercase")]
pub enum ExecutionOutcome {
    Running,
    Done,
    Failed,
    /// The run was aborted while it ran.
    Cancelled,
}

impl ExecutionOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            ExecutionOutcome::Running => "running",
            ExecutionOutcome::Done => "done",
            ExecutionOutcome::Failed => "failed",
            ExecutionOutcome::Cancelled => "cancelled",
        }
    }
}

impl fmt::Display for ExecutionOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The kind a failed execution was reported with, in `task_executions.error`: unspecified
/// when the report gave none and escalation decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, sqlx::Type)]
#[serde(rename_all = "kebab-case")]
#[sqlx(rename_all = "kebab-case")]
pub enum FailureKind {
    Restorable,
    NonRestorable,
    Unspecified,
}

impl From<Option<ErrorKind>> for FailureKind {
    fn from(error: Option<ErrorKind>) -> FailureKind {
        match error {
            Some(ErrorKind::Restorable) => FailureKind::Restorable,
            Some(ErrorKind::NonRestorable) => FailureKind::NonRestorable,
            None => FailureKind::Unspecified,
        }
    }
}

impl FailureKind {
    pub fn as_str(self) -> &'static str {
        match self {
            FailureKind::Restorable => "restorable",
            FailureKind::NonRestorable => "non-restorable",
            FailureKind::Unspecified => "unspecified",
        }
    }
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A job version in `job_versions.status`: an editable draft, released (what cells run,
/// never changed again) or retired (no longer started).
#[derive(Debug, Clone, Copy, PartialEq, Eq, sqlx::Type)]
#[sqlx(rename_all = "lowercase")]
pub enum VersionStatus {
    Draft,
    Released,
    Retired,
}

impl VersionStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            VersionStatus::Draft => "draft",
            VersionStatus::Released => "released",
            VersionStatus::Retired => "retired",
        }
    }
}

impl fmt::Display for VersionStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A core enum stored as the name it gives itself (`name`), read back with `parse`.
macro_rules! text_column {
    ($ty:ty, $name:expr, $parse:expr) => {
        impl sqlx::Type<Sqlite> for $ty {
            fn type_info() -> SqliteTypeInfo {
                <str as sqlx::Type<Sqlite>>::type_info()
            }
        }

        impl sqlx::Encode<'_, Sqlite> for $ty {
            fn encode_by_ref(
                &self,
                buf: &mut SqliteArgumentsBuffer,
            ) -> Result<IsNull, BoxDynError> {
                <&str as sqlx::Encode<Sqlite>>::encode($name(*self), buf)
            }
        }

        impl<'r> sqlx::Decode<'r, Sqlite> for $ty {
            fn decode(value: SqliteValueRef<'r>) -> Result<Self, BoxDynError> {
                let text = <&str as sqlx::Decode<Sqlite>>::decode(value)?;
                $parse(text).ok_or_else(|| format!("'{text}' is not a {}", stringify!($ty)).into())
            }
        }
    };
}

text_column!(ActorKind, ActorKind::as_str, ActorKind::named);
text_column!(Policy, Policy::name, Policy::named);

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn every_state_is_stored_as_the_word_its_column_allows() {
        let db = crate::db::Db::open("sqlite::memory:")
            .await
            .expect("a database");
        let pool = db.pool();
        let (outcome, execution, failure, version, kind, policy): (
            String,
            String,
            String,
            String,
            String,
            String,
        ) = sqlx::query_as("SELECT ?, ?, ?, ?, ?, ?")
            .bind(RunOutcome::Finished)
            .bind(ExecutionOutcome::Cancelled)
            .bind(FailureKind::NonRestorable)
            .bind(VersionStatus::Retired)
            .bind(ActorKind::Robot)
            .bind(Policy::Fastest)
            .fetch_one(pool)
            .await
            .expect("bound");
        assert_eq!(
            [outcome, execution, failure, version, kind, policy],
            [
                "finished",
                "cancelled",
                "non-restorable",
                "retired",
                "robot",
                "fastest"
            ]
        );
        let (read,): (Policy,) = sqlx::query_as("SELECT 'paper'")
            .fetch_one(pool)
            .await
            .expect("read");
        assert_eq!(read, Policy::Paper);
        let wrong: Result<(ActorKind,), _> =
            sqlx::query_as("SELECT 'cyborg'").fetch_one(pool).await;
        assert!(wrong.is_err(), "an unknown kind is refused, not guessed");
    }
}
