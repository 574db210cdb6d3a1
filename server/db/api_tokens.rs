//! Per-account API tokens, for a MES or a script: read-only, they open the `/api/` exports
//! and nothing else. Stored as SHA-256; shown once when made; revoked by deleting the row.
//! A disabled account's tokens stop working with it.

use sqlx::FromRow;

use super::audit::{self, Action, Author};
use super::sessions::Signed;
use super::{Db, now_ms};
use crate::auth::role::Roles;

#[derive(Debug, Clone, FromRow, PartialEq, Eq)]
pub struct ApiTokenRow {
    pub id: i64,
    pub label: String,
    /// ms.
    pub created_at: i64,
    pub last_used_at: Option<i64>,
}

#[derive(FromRow)]
struct TokenOwner {
    token: i64,
    account: i64,
    name: String,
    roles: Option<String>,
    operator: Option<i64>,
}

impl Db {
    /// Stores a new token's hash for an account; its id.
    pub async fn create_api_token(
        &self,
        account: i64,
        account_name: &str,
        label: &str,
        hash: &[u8],
        by: &Author,
    ) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO api_tokens (account_id, label, token_hash, created_at)
             VALUES (?, ?, ?, ?) RETURNING id",
        )
        .bind(account)
        .bind(label)
        .bind(hash)
        .bind(now_ms())
        .fetch_one(&mut *tx)
        .await?;
        let details = serde_json::json!({ "token": id, "label": label });
        audit::record(&mut tx, by, Action::ApiTokenCreated, account_name, details).await?;
        tx.commit().await?;
        Ok(id)
    }

    pub async fn api_tokens(&self, account: i64) -> Result<Vec<ApiTokenRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT id, label, created_at, last_used_at FROM api_tokens
             WHERE account_id = ? ORDER BY id",
        )
        .bind(account)
        .fetch_all(&self.pool)
        .await
    }

    /// Revokes one of an account's tokens; whether it had it.
    pub async fn revoke_api_token(
        &self,
        account: i64,
        account_name: &str,
        id: i64,
        by: &Author,
    ) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let label: Option<(String,)> = sqlx::query_as(
            "DELETE FROM api_tokens WHERE id = ? AND account_id = ? RETURNING label",
        )
        .bind(id)
        .bind(account)
        .fetch_optional(&mut *tx)
        .await?;
        let Some((label,)) = label else {
            return Ok(false);
        };
        let details = serde_json::json!({ "token": id, "label": label });
        audit::record(&mut tx, by, Action::ApiTokenRevoked, account_name, details).await?;
        tx.commit().await?;
        Ok(true)
    }

    /// The enabled account a bearer token speaks for; marks the token used.
    pub async fn api_token_account(&self, hash: &[u8]) -> Result<Option<Signed>, sqlx::Error> {
        let row: Option<TokenOwner> = sqlx::query_as(
            "SELECT t.id AS token, a.id AS account, a.name,
                (SELECT group_concat(role) FROM account_roles r WHERE r.account_id = a.id)
                    AS roles,
                (SELECT o.id FROM operators o WHERE o.account_id = a.id) AS operator
             FROM api_tokens t JOIN accounts a ON a.id = t.account_id
             WHERE t.token_hash = ? AND a.disabled_at IS NULL",
        )
        .bind(hash)
        .fetch_optional(&self.pool)
        .await?;
        let Some(owner) = row else {
            return Ok(None);
        };
        let now = now_ms();
        sqlx::query("UPDATE api_tokens SET last_used_at = ? WHERE id = ?")
            .bind(now)
            .bind(owner.token)
            .execute(&self.pool)
            .await?;
        Ok(Some(Signed {
            account: owner.account,
            name: owner.name,
            roles: Roles::from_list(owner.roles.as_deref().unwrap_or_default()),
            operator: owner.operator,
            station: None,
            last_seen_at: now,
        }))
    }
}
