//! Work orders and the serial numbers runs build (docs/plant.md): orders created all or
//! nothing with their audit rows, listed with how much of them is built, cancelled; whether
//! a serial was built or is being built; the runs that built a serial, for its trace.

use sqlx::FromRow;

use super::audit::{self, Action, Author};
use super::states::VersionStatus;
use super::{Db, now_ms};
use crate::plant::orders::{NewOrder, OrderState};

/// An order with its job and how far it is.
#[derive(Debug, Clone, FromRow, PartialEq, serde::Serialize)]
pub struct OrderRow {
    pub id: i64,
    pub number: String,
    pub job_id: i64,
    pub job: String,
    pub version: i64,
    pub job_version_id: i64,
    /// Released, or retired since the order was made (then it takes no more runs).
    #[serde(skip)]
    pub version_status: VersionStatus,
    pub quantity: i64,
    pub due: Option<String>,
    pub rework: bool,
    pub created_at: i64,
    pub created_by: String,
    pub cancelled_at: Option<i64>,
    /// Finished runs of the order: products built.
    pub built: i64,
    /// Runs started for it, whatever their outcome.
    pub runs: i64,
}

impl OrderRow {
    pub fn state(&self) -> OrderState {
        OrderState::of(
            self.cancelled_at.is_some(),
            self.built,
            self.quantity,
            self.runs,
        )
    }
}

/// The query of orders with their job and progress, with the rest appended.
macro_rules! order_sql {
    ($rest:literal) => {
        concat!(
            "SELECT o.id, o.number, v.job_id, j.name AS job, v.version,
        o.job_version_id, v.status AS version_status, o.quantity, o.due, o.rework, o.created_at, o.created_by,
        o.cancelled_at,
        (SELECT COUNT(*) FROM runs r WHERE r.order_id = o.id AND r.outcome = 'finished')
            AS built,
        (SELECT COUNT(*) FROM runs r WHERE r.order_id = o.id) AS runs
    FROM work_orders o
    JOIN job_versions v ON v.id = o.job_version_id
    JOIN jobs j ON j.id = v.job_id ",
            $rest
        )
    };
}

/// A run that has a serial.
#[derive(Debug, Clone, FromRow, PartialEq)]
pub struct SerialRun {
    pub run: i64,
    pub cell_id: i64,
    pub order: Option<String>,
}

impl Db {
    /// Stores every order or none: `Ok(Err(..))` lists, by the order's index in `orders`,
    /// why each refused one was (a number in use, a job without that released version).
    pub async fn create_orders(
        &self,
        orders: &[NewOrder],
        by: &Author,
    ) -> Result<Result<Vec<i64>, Vec<(usize, String)>>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let mut refused = Vec::new();
        let mut ids = Vec::new();
        for (i, order) in orders.iter().enumerate() {
            let version: Option<(i64, i64)> = sqlx::query_as(
                "SELECT v.id, v.version FROM job_versions v JOIN jobs j ON j.id = v.job_id
                 WHERE j.name = ? AND v.status = 'released' AND (? IS NULL OR v.version = ?)
                 ORDER BY v.version DESC LIMIT 1",
            )
            .bind(&order.job)
            .bind(order.version)
            .bind(order.version)
            .fetch_optional(&mut *tx)
            .await?;
            let Some((version_id, version)) = version else {
                let which = order.version.map_or(String::new(), |v| format!(" {v}"));
                refused.push((
                    i,
                    format!("job '{}' has no released version{which}", order.job),
                ));
                continue;
            };
            let taken: Option<(i64,)> =
                sqlx::query_as("SELECT id FROM work_orders WHERE number = ?")
                    .bind(&order.number)
                    .fetch_optional(&mut *tx)
                    .await?;
            if taken.is_some() {
                refused.push((i, format!("order {} exists already", order.number)));
                continue;
            }
            let (id,): (i64,) = sqlx::query_as(
                "INSERT INTO work_orders (number, job_version_id, quantity, due, rework,
                     created_at, created_by)
                 VALUES (?, ?, ?, ?, ?, ?, ?) RETURNING id",
            )
            .bind(&order.number)
            .bind(version_id)
            .bind(order.quantity)
            .bind(&order.due)
            .bind(order.rework)
            .bind(now_ms())
            .bind(&by.name)
            .fetch_one(&mut *tx)
            .await?;
            for (position, serial) in order.serials.iter().enumerate() {
                sqlx::query(
                    "INSERT INTO work_order_serials (order_id, serial, position) VALUES (?, ?, ?)",
                )
                .bind(id)
                .bind(serial)
                .bind(position as i64)
                .execute(&mut *tx)
                .await?;
            }
            let details = serde_json::json!({
                "job": order.job, "version": version, "quantity": order.quantity,
                "due": order.due, "serials": order.serials, "rework": order.rework,
            });
            audit::record(&mut tx, by, Action::OrderCreated, &order.number, details).await?;
            ids.push(id);
        }
        if !refused.is_empty() {
            return Ok(Err(refused)); // the transaction is dropped: nothing is stored
        }
        tx.commit().await?;
        Ok(Ok(ids))
    }

    /// Every order, newest first.
    pub async fn orders(&self) -> Result<Vec<OrderRow>, sqlx::Error> {
        sqlx::query_as(order_sql!("ORDER BY o.id DESC"))
            .fetch_all(&self.pool)
            .await
    }

    pub async fn order_by_number(&self, number: &str) -> Result<Option<OrderRow>, sqlx::Error> {
        sqlx::query_as(order_sql!("WHERE o.number = ?"))
            .bind(number)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn order(&self, id: i64) -> Result<Option<OrderRow>, sqlx::Error> {
        sqlx::query_as(order_sql!("WHERE o.id = ?"))
            .bind(id)
            .fetch_optional(&self.pool)
            .await
    }

    /// The orders a cell's station may start a run for: not cancelled, not done, of a job
    /// the cell offers; oldest due first.
    pub async fn open_orders(&self, cell: i64) -> Result<Vec<OrderRow>, sqlx::Error> {
        let rows: Vec<OrderRow> = sqlx::query_as(order_sql!(
            "WHERE o.cancelled_at IS NULL
                 AND v.job_id IN (SELECT job_id FROM cell_jobs WHERE cell_id = ?)
             ORDER BY o.due IS NULL, o.due, o.id"
        ))
        .bind(cell)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .into_iter()
            .filter(|o| o.state().takes_runs())
            .collect())
    }

    /// The serial numbers an order lists, in its order.
    pub async fn order_serials(&self, order: i64) -> Result<Vec<String>, sqlx::Error> {
        let rows: Vec<(String,)> = sqlx::query_as(
            "SELECT serial FROM work_order_serials WHERE order_id = ? ORDER BY position",
        )
        .bind(order)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows.into_iter().map(|(s,)| s).collect())
    }

    /// Cancels an order that is not cancelled yet; false when it was.
    pub async fn cancel_order(
        &self,
        id: i64,
        number: &str,
        by: &Author,
    ) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let done = sqlx::query(
            "UPDATE work_orders SET cancelled_at = ? WHERE id = ? AND cancelled_at IS NULL",
        )
        .bind(now_ms())
        .bind(id)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if done {
            audit::record(
                &mut tx,
                by,
                Action::OrderCancelled,
                number,
                serde_json::json!({}),
            )
            .await?;
            tx.commit().await?;
        }
        Ok(done)
    }

    /// A run that built `serial` to the end, or is building it now (`outcome` 'open').
    pub async fn serial_run(
        &self,
        serial: &str,
        outcome: &str,
    ) -> Result<Option<SerialRun>, sqlx::Error> {
        sqlx::query_as(
            "SELECT r.id AS run, r.cell_id, o.number AS \"order\" FROM runs r
             LEFT JOIN work_orders o ON o.id = r.order_id
             WHERE r.serial = ? AND r.outcome = ? ORDER BY r.id LIMIT 1",
        )
        .bind(serial)
        .bind(outcome)
        .fetch_optional(&self.pool)
        .await
    }

    /// The number of a job version (for a run rebuilt from its log).
    pub async fn version_number(&self, version: i64) -> Result<Option<i64>, sqlx::Error> {
        let row: Option<(i64,)> = sqlx::query_as("SELECT version FROM job_versions WHERE id = ?")
            .bind(version)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|(v,)| v))
    }

    /// Every run of a serial, oldest first: the product's history.
    pub async fn serial_runs(&self, serial: &str) -> Result<Vec<SerialRun>, sqlx::Error> {
        sqlx::query_as(
            "SELECT r.id AS run, r.cell_id, o.number AS \"order\" FROM runs r
             LEFT JOIN work_orders o ON o.id = r.order_id
             WHERE r.serial = ? ORDER BY r.id",
        )
        .bind(serial)
        .fetch_all(&self.pool)
        .await
    }
}
