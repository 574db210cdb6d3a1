//! Sign-in sessions: a row per signed-in browser, found by the SHA-256 of its cookie's
//! token. The check a request makes is one indexed query that also reads the account, so
//! a disabled account's sessions stop working at once. A session made at a station names
//! it; signing in there ends the station's previous operator's session.

use sqlx::FromRow;

use super::{Db, now_ms};
use crate::auth::role::Roles;

/// Who a session (or an API token) speaks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Signed {
    pub account: i64,
    pub name: String,
    pub roles: Roles,
    /// The account's operator profile, if any.
    pub operator: Option<i64>,
    /// The station the session was made at, for an operator's badge or PIN sign-in.
    pub station: Option<i64>,
    /// ms.
    pub last_seen_at: i64,
}

#[derive(FromRow)]
struct SignedRow {
    account_id: i64,
    name: String,
    roles: Option<String>,
    operator_id: Option<i64>,
    station_id: Option<i64>,
    last_seen_at: i64,
}

impl From<SignedRow> for Signed {
    fn from(row: SignedRow) -> Signed {
        Signed {
            account: row.account_id,
            name: row.name,
            roles: Roles::from_list(row.roles.as_deref().unwrap_or_default()),
            operator: row.operator_id,
            station: row.station_id,
            last_seen_at: row.last_seen_at,
        }
    }
}

/// A session's account, by the token's hash. The hash is bound as `+?`: SQLite's planner
/// looks at a value bound to a bare `col = ?` (is it 0 or 1?) and so marks the statement to
/// be prepared again whenever a text or blob is bound there, which made this query parsed
/// and planned anew at every station action (a fifth of the server's CPU at saturation,
/// `perf`). The unary plus hides the value from that guess; the primary key still finds
/// the row.
pub(super) const SESSION: &str = "SELECT s.account_id, a.name, s.station_id, s.last_seen_at,
        (SELECT group_concat(role) FROM account_roles r WHERE r.account_id = a.id) AS roles,
        (SELECT o.id FROM operators o WHERE o.account_id = a.id) AS operator_id
    FROM sessions s JOIN accounts a ON a.id = s.account_id
    WHERE s.token_hash = +? AND a.disabled_at IS NULL";

impl Db {
    /// Stores a new session. At a station it replaces whoever was signed in there.
    pub async fn create_session(
        &self,
        token_hash: &[u8],
        account: i64,
        station: Option<i64>,
    ) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        if let Some(station) = station {
            sqlx::query("DELETE FROM sessions WHERE station_id = ?")
                .bind(station)
                .execute(&mut *tx)
                .await?;
        }
        let now = now_ms();
        sqlx::query(
            "INSERT INTO sessions (token_hash, account_id, station_id, created_at, last_seen_at)
             VALUES (?, ?, ?, ?, ?)",
        )
        .bind(token_hash)
        .bind(account)
        .bind(station)
        .bind(now)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        tx.commit().await
    }

    /// The enabled account a session speaks for; `None` for no session or a disabled
    /// account. Whether it is still fresh is the caller's to judge by `last_seen_at`.
    pub async fn session(&self, token_hash: &[u8]) -> Result<Option<Signed>, sqlx::Error> {
        let row: Option<SignedRow> = sqlx::query_as(SESSION)
            .bind(token_hash)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(Signed::from))
    }

    /// The session was used now: written with the writer's next commit, not waited for
    /// (a write of its own on the pool would take SQLite's lock from the event log's
    /// writer, and its commit would hold up whoever awaited it).
    pub fn touch_session(&self, token_hash: &[u8]) {
        self.writer.touch(token_hash.to_vec(), now_ms());
    }

    /// Signing out, or a session found stale.
    pub async fn end_session(&self, token_hash: &[u8]) -> Result<(), sqlx::Error> {
        sqlx::query("DELETE FROM sessions WHERE token_hash = ?")
            .bind(token_hash)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Forgets sessions unused since the cut-offs (ms): `web` for browsers, `station` for
    /// operators at stations. Returns how many went.
    pub async fn purge_sessions(&self, web: i64, station: i64) -> Result<u64, sqlx::Error> {
        let done = sqlx::query(
            "DELETE FROM sessions WHERE (station_id IS NULL AND last_seen_at < ?)
                OR (station_id IS NOT NULL AND last_seen_at < ?)",
        )
        .bind(web)
        .bind(station)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }
}
