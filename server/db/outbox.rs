//! The outbox of messages for the plant's MQTT broker (docs/integration.md). A cell's messages are
//! written by the group-commit writer (`batch`) in the transaction of the run event they tell of, so
//! a message exists exactly when its event does, whatever the broker is doing; the
//! publisher (`plant::publisher`) reads them in id order and deletes each once the broker
//! has acknowledged it. Nothing here waits for the broker.

use serde_json::Value;
use sqlx::FromRow;

use super::Db;

/// A message to publish, as the cell makes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outgoing {
    pub topic: String,
    /// A JSON object; the publisher adds its `"id"`.
    pub payload: Value,
    /// Kept by the broker as the topic's last value (the cell's state).
    pub retain: bool,
}

/// A message waiting in the outbox.
#[derive(Debug, Clone, FromRow)]
pub struct OutboxRow {
    pub id: i64,
    pub topic: String,
    pub payload: String,
    pub retain: bool,
}

impl OutboxRow {
    /// The payload as sent: the stored object with the message's id first, so a consumer
    /// can drop a message it has seen (a broker outage may deliver one twice).
    pub fn message(&self) -> Vec<u8> {
        let mut object = serde_json::Map::new();
        object.insert("id".into(), Value::from(self.id));
        if let Ok(Value::Object(fields)) = serde_json::from_str::<Value>(&self.payload) {
            object.extend(fields);
        }
        Value::Object(object).to_string().into_bytes()
    }
}

/// Writes messages inside a transaction of the pool's (a call for help's), in order; the
/// run events' messages are the writer's (`batch`).
pub(super) async fn insert_all(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
    messages: &[Outgoing],
    at: i64,
) -> Result<(), sqlx::Error> {
    for message in messages {
        sqlx::query(
            "INSERT INTO mqtt_outbox (topic, payload, retain, created_at) VALUES (?, ?, ?, ?)",
        )
        .bind(&message.topic)
        .bind(message.payload.to_string())
        .bind(message.retain)
        .bind(at)
        .execute(&mut **tx)
        .await?;
    }
    Ok(())
}

impl Db {
    /// Up to `limit` messages after id `after`, oldest first.
    pub async fn outbox_after(
        &self,
        after: i64,
        limit: i64,
    ) -> Result<Vec<OutboxRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT id, topic, payload, retain FROM mqtt_outbox WHERE id > ? ORDER BY id LIMIT ?",
        )
        .bind(after)
        .bind(limit)
        .fetch_all(&self.pool)
        .await
    }

    /// Forgets messages the broker has acknowledged.
    pub async fn outbox_acknowledged(&self, ids: &[i64]) -> Result<(), sqlx::Error> {
        if ids.is_empty() {
            return Ok(());
        }
        let mut query =
            sqlx::QueryBuilder::<sqlx::Sqlite>::new("DELETE FROM mqtt_outbox WHERE id IN (");
        let mut list = query.separated(", ");
        for id in ids {
            list.push_bind(*id);
        }
        query.push(")");
        query.build().persistent(false).execute(&self.pool).await?;
        Ok(())
    }

    /// How many messages wait for the broker.
    pub async fn outbox_waiting(&self) -> Result<i64, sqlx::Error> {
        let (n,): (i64,) = sqlx::query_as("SELECT COUNT(*) FROM mqtt_outbox")
            .fetch_one(&self.pool)
            .await?;
        Ok(n)
    }

    /// Wakes the publisher when a commit put messages in the outbox.
    pub fn outbox_signal(&self) -> std::sync::Arc<tokio::sync::Notify> {
        self.writer.outbox_signal()
    }
}
