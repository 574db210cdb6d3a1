//! Enrolled stations: the devices that may drive a cell. A station is a credential of the
//! device (the SHA-256 of the random token in its cookie), made by an admin or engineer
//! on the device, or by opening a one-time link `tandem stations enrol` printed; revoking
//! it deletes the row, and with it the operator's session there.

use sqlx::{AssertSqlSafe, FromRow};

use super::audit::{self, Action, Author};
use super::{Db, now_ms};

#[derive(Debug, Clone, FromRow, PartialEq, Eq)]
pub struct StationRow {
    pub id: i64,
    pub cell_id: i64,
    /// ms.
    pub created_at: i64,
    pub enrolled_by: String,
    pub last_seen_at: Option<i64>,
}

// Joined with constant tails only (`AssertSqlSafe`); every value is bound.
const SELECT: &str = "SELECT id, cell_id, created_at, enrolled_by, last_seen_at FROM stations";

async fn cell_name(conn: &mut sqlx::SqliteConnection, cell: i64) -> Result<String, sqlx::Error> {
    let row: Option<(String,)> = sqlx::query_as("SELECT name FROM cells WHERE id = ?")
        .bind(cell)
        .fetch_optional(&mut *conn)
        .await?;
    Ok(row.map_or_else(|| format!("cell {cell}"), |(n,)| n))
}

impl Db {
    /// Enrols a device as a station of `cell`; the station's id.
    pub async fn enrol_station(
        &self,
        cell: i64,
        token_hash: &[u8],
        by: &Author,
    ) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO stations (cell_id, token_hash, created_at, enrolled_by)
             VALUES (?, ?, ?, ?) RETURNING id",
        )
        .bind(cell)
        .bind(token_hash)
        .bind(now_ms())
        .bind(&by.name)
        .fetch_one(&mut *tx)
        .await?;
        let subject = format!("{} station {id}", cell_name(&mut tx, cell).await?);
        audit::record(
            &mut tx,
            by,
            Action::StationEnrolled,
            &subject,
            serde_json::json!({ "cell": cell }),
        )
        .await?;
        tx.commit().await?;
        Ok(id)
    }

    /// The station a device's token belongs to.
    pub async fn station_by_token(
        &self,
        token_hash: &[u8],
    ) -> Result<Option<StationRow>, sqlx::Error> {
        sqlx::query_as(AssertSqlSafe(format!("{SELECT} WHERE token_hash = ?")))
            .bind(token_hash)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn station(&self, id: i64) -> Result<Option<StationRow>, sqlx::Error> {
        sqlx::query_as(AssertSqlSafe(format!("{SELECT} WHERE id = ?")))
            .bind(id)
            .fetch_optional(&self.pool)
            .await
    }

    /// Every station, by cell.
    pub async fn stations(&self) -> Result<Vec<StationRow>, sqlx::Error> {
        sqlx::query_as(AssertSqlSafe(format!("{SELECT} ORDER BY cell_id, id")))
            .fetch_all(&self.pool)
            .await
    }

    /// The station was used now.
    pub async fn touch_station(&self, id: i64) -> Result<(), sqlx::Error> {
        sqlx::query("UPDATE stations SET last_seen_at = ? WHERE id = ?")
            .bind(now_ms())
            .bind(id)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Revokes a station: the device is no station any more, its operator signed out.
    /// Whether there was one.
    pub async fn revoke_station(&self, id: i64, by: &Author) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let row: Option<(i64,)> =
            sqlx::query_as("DELETE FROM stations WHERE id = ? RETURNING cell_id")
                .bind(id)
                .fetch_optional(&mut *tx)
                .await?;
        let Some((cell,)) = row else {
            return Ok(false);
        };
        let subject = format!("{} station {id}", cell_name(&mut tx, cell).await?);
        audit::record(
            &mut tx,
            by,
            Action::StationRevoked,
            &subject,
            serde_json::json!({ "cell": cell }),
        )
        .await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Stores a one-time enrolment link's code, valid until `expires_at` (ms).
    pub async fn create_enrolment(
        &self,
        cell: i64,
        code_hash: &[u8],
        expires_at: i64,
        by: &Author,
    ) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        sqlx::query(
            "INSERT INTO station_enrolments (code_hash, cell_id, created_at, expires_at, enrolled_by)
             VALUES (?, ?, ?, ?, ?)",
        )
        .bind(code_hash)
        .bind(cell)
        .bind(now_ms())
        .bind(expires_at)
        .bind(&by.name)
        .execute(&mut *tx)
        .await?;
        let subject = cell_name(&mut tx, cell).await?;
        let details = serde_json::json!({ "cell": cell, "expires_at": expires_at });
        audit::record(&mut tx, by, Action::StationLink, &subject, details).await?;
        tx.commit().await
    }

    /// The cell an unexpired, unused link's code enrols a station of.
    pub async fn enrolment(&self, code_hash: &[u8]) -> Result<Option<i64>, sqlx::Error> {
        let row: Option<(i64,)> = sqlx::query_as(
            "SELECT cell_id FROM station_enrolments WHERE code_hash = ? AND expires_at > ?",
        )
        .bind(code_hash)
        .bind(now_ms())
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.map(|(cell,)| cell))
    }

    /// Uses a one-time link: when its code is known and not expired, the code is spent and
    /// the device enrolled (the audit names who made the link). `None` otherwise.
    pub async fn redeem_enrolment(
        &self,
        code_hash: &[u8],
        token_hash: &[u8],
    ) -> Result<Option<StationRow>, sqlx::Error> {
        let now = now_ms();
        let mut tx = self.begin_write().await?;
        sqlx::query("DELETE FROM station_enrolments WHERE expires_at <= ?")
            .bind(now)
            .execute(&mut *tx)
            .await?;
        let link: Option<(i64, String)> = sqlx::query_as(
            "DELETE FROM station_enrolments WHERE code_hash = ? RETURNING cell_id, enrolled_by",
        )
        .bind(code_hash)
        .fetch_optional(&mut *tx)
        .await?;
        let Some((cell, by)) = link else {
            tx.commit().await?;
            return Ok(None);
        };
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO stations (cell_id, token_hash, created_at, enrolled_by)
             VALUES (?, ?, ?, ?) RETURNING id",
        )
        .bind(cell)
        .bind(token_hash)
        .bind(now)
        .bind(format!("{by}, by link"))
        .fetch_one(&mut *tx)
        .await?;
        let subject = format!("{} station {id}", cell_name(&mut tx, cell).await?);
        let author = Author {
            account: None,
            name: by,
        };
        let details = serde_json::json!({ "cell": cell, "by_link": true });
        audit::record(&mut tx, &author, Action::StationEnrolled, &subject, details).await?;
        let row: StationRow = sqlx::query_as(AssertSqlSafe(format!("{SELECT} WHERE id = ?")))
            .bind(id)
            .fetch_one(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Some(row))
    }
}
