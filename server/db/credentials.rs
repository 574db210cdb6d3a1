//! What an account signs in with: its password's hash (a new one ends the account's other
//! sessions) and an operator's badge and PIN, stored as keyed hashes in `sign_in_codes`
//! under one unique index, so a typed value names one operator. Every change writes its
//! audit row in the same transaction.

use sqlx::{AssertSqlSafe, SqliteConnection};

use super::accounts::{Account, AccountError, AccountRow, SELECT, account_name, unique_violation};
use super::audit::{self, Action, Author};
use super::{Db, now_ms};
use crate::auth::credentials::CodeKind;
use crate::auth::role::Role;

impl Db {
    /// The enabled operator whose badge or PIN hashes to `code_hash`.
    pub async fn operator_by_code(&self, code_hash: &[u8]) -> Result<Option<Account>, sqlx::Error> {
        let row: Option<AccountRow> = sqlx::query_as(AssertSqlSafe(format!(
            "{SELECT} JOIN sign_in_codes k ON k.account_id = a.id
             WHERE k.code_hash = ? AND a.disabled_at IS NULL"
        )))
        .bind(code_hash)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row
            .map(|r| r.account().0)
            .filter(|a| a.roles.holds(Role::Operator) && a.operator.is_some()))
    }

    /// Sets a new password hash and ends the account's other sessions (all but `keep`, the
    /// session of the person changing their own password).
    pub async fn set_password(
        &self,
        id: i64,
        hash: &str,
        keep: Option<&[u8]>,
        by: &Author,
    ) -> Result<(), AccountError> {
        let mut tx = self.begin_write().await?;
        let name = account_name(&mut tx, id).await?;
        sqlx::query("UPDATE accounts SET password_hash = ? WHERE id = ?")
            .bind(hash)
            .bind(id)
            .execute(&mut *tx)
            .await?;
        sqlx::query("DELETE FROM sessions WHERE account_id = ? AND token_hash IS NOT ?")
            .bind(id)
            .bind(keep)
            .execute(&mut *tx)
            .await?;
        audit::record(
            &mut tx,
            by,
            Action::AccountPassword,
            &name,
            serde_json::json!({}),
        )
        .await?;
        tx.commit().await?;
        Ok(())
    }

    /// Sets (or with `None` removes) an operator's badge or PIN.
    pub async fn set_code(
        &self,
        id: i64,
        kind: CodeKind,
        hash: Option<&[u8]>,
        by: &Author,
    ) -> Result<(), AccountError> {
        let account = self
            .account(id)
            .await?
            .ok_or(AccountError::NoSuchAccount(id))?;
        if hash.is_some() && !account.roles.holds(Role::Operator) {
            return Err(AccountError::NotAnOperator(kind));
        }
        let mut tx = self.begin_write().await?;
        sqlx::query("DELETE FROM sign_in_codes WHERE account_id = ? AND kind = ?")
            .bind(id)
            .bind(kind.name())
            .execute(&mut *tx)
            .await?;
        if let Some(hash) = hash {
            write_code(&mut tx, id, kind, hash).await?;
        }
        let action = match kind {
            CodeKind::Badge => Action::AccountBadge,
            CodeKind::Pin => Action::AccountPin,
        };
        let details = serde_json::json!({ "removed": hash.is_none() });
        audit::record(&mut tx, by, action, &account.name, details).await?;
        tx.commit().await?;
        Ok(())
    }
}

pub(super) async fn write_code(
    conn: &mut SqliteConnection,
    id: i64,
    kind: CodeKind,
    hash: &[u8],
) -> Result<(), AccountError> {
    let inserted = sqlx::query(
        "INSERT INTO sign_in_codes (code_hash, account_id, kind, set_at) VALUES (?, ?, ?, ?)",
    )
    .bind(hash)
    .bind(id)
    .bind(kind.name())
    .bind(now_ms())
    .execute(&mut *conn)
    .await;
    match inserted {
        Ok(_) => Ok(()),
        Err(err) if unique_violation(&err) => Err(AccountError::CodeTaken(kind)),
        Err(err) => Err(err.into()),
    }
}
