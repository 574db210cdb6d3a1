//! The publisher: one task that sends the outbox to the plant's broker, oldest first, QoS 1,
//! and deletes each message once the broker has acknowledged it (docs/integration.md). Nothing a
//! cell does waits for it: cells only write the outbox. While the broker is away the
//! messages wait in the database; after a reconnect (or a restart of Tandem) the
//! unacknowledged ones are sent again from the oldest, so every message arrives at least
//! once, in order, and a consumer drops a repeat by its id.
//!
//! Each connection is a fresh rumqttc client and event loop: when one fails, it is dropped
//! with whatever it held, and the next starts again from the outbox, which is the one
//! record of what is still to be sent. The event loop is polled without a pause by a task
//! of its own (a poll cut short by `select!` would drop a connection being made), which
//! hands its events over a channel. The server's status is published retained as
//! `online` on each connection, `offline` when it shuts down, and as the last will.

use std::collections::{HashMap, VecDeque};
use std::time::Duration;

use rumqttc::{AsyncClient, Event, LastWill, MqttOptions, Outgoing, Packet, QoS};
use tokio::sync::{mpsc, watch};

use super::settings::{Broker, MqttSettings};
use crate::db::Db;

/// Messages sent and not yet acknowledged, at most.
const WINDOW: usize = 64;

/// Starts the publisher; it stops when `closing` turns true.
pub fn start(db: Db, settings: MqttSettings, closing: watch::Receiver<bool>) {
    let Some(broker) = settings.broker.clone() else {
        return;
    };
    tokio::spawn(run(db, settings, broker, closing));
}

async fn run(db: Db, settings: MqttSettings, broker: Broker, mut closing: watch::Receiver<bool>) {
    let mut wait = Duration::from_millis(200);
    loop {
        let connection = Connection::new(&db, &settings, &broker);
        match connection.serve(&mut closing).await {
            Ended::Closing => return,
            Ended::Connected => wait = Duration::from_millis(200),
            Ended::Refused => {}
        }
        tokio::select! {
            () = tokio::time::sleep(wait) => {}
            _ = closing.changed() => return,
        }
        wait = (wait * 2).min(settings.retry_max);
    }
}

enum Ended {
    /// The server is shutting down.
    Closing,
    /// The connection worked for a while, then failed.
    Connected,
    /// The broker could not be reached.
    Refused,
}

struct Connection<'a> {
    db: &'a Db,
    broker: &'a Broker,
    client: AsyncClient,
    events: mpsc::Receiver<Result<Event, rumqttc::ConnectionError>>,
    poller: tokio::task::JoinHandle<()>,
    status: String,
    /// Outbox ids handed to the client, waiting for their packet id (`None`: the status).
    queued: VecDeque<Option<i64>>,
    /// Packet id -> outbox id of the messages sent.
    sent: HashMap<u16, i64>,
    /// Acknowledged, not yet deleted from the outbox.
    acked: Vec<i64>,
    /// The newest outbox id handed to the client.
    cursor: i64,
    connected: bool,
}

impl<'a> Connection<'a> {
    fn new(db: &'a Db, settings: &MqttSettings, broker: &'a Broker) -> Connection<'a> {
        let status = super::messages::Topics {
            prefix: settings.prefix.clone(),
        }
        .server();
        let mut options = MqttOptions::new(&settings.client_id, &broker.host, broker.port);
        options.set_keep_alive(Duration::from_secs(15));
        options.set_last_will(LastWill::new(&status, "offline", QoS::AtLeastOnce, true));
        if let Some(user) = &settings.username {
            options.set_credentials(user, settings.password.clone().unwrap_or_default());
        }
        let (client, mut eventloop) = AsyncClient::new(options, WINDOW + 8);
        let (tx, events) = mpsc::channel(WINDOW);
        let poller = tokio::spawn(async move {
            loop {
                let event = eventloop.poll().await;
                let failed = event.is_err();
                if tx.send(event).await.is_err() || failed {
                    return;
                }
            }
        });
        Connection {
            db,
            broker,
            client,
            events,
            poller,
            status,
            queued: VecDeque::new(),
            sent: HashMap::new(),
            acked: Vec::new(),
            cursor: 0,
            connected: false,
        }
    }

    async fn serve(mut self, closing: &mut watch::Receiver<bool>) -> Ended {
        let signal = self.db.outbox_signal();
        let mut flush = tokio::time::interval(Duration::from_millis(100));
        loop {
            tokio::select! {
                event = self.events.recv() => match event {
                    Some(Ok(event)) => self.handle(event).await,
                    Some(Err(err)) => {
                        self.forget_acked().await;
                        let how = if self.connected { Ended::Connected } else { Ended::Refused };
                        tracing::warn!(broker = %self.broker.host, port = self.broker.port, %err,
                            "the MQTT broker is away; events wait in the outbox");
                        return how;
                    }
                    None => return Ended::Refused,
                },
                () = signal.notified(), if self.connected => self.send_more().await,
                _ = flush.tick() => {
                    self.forget_acked().await;
                    if self.connected {
                        self.send_more().await;
                    }
                }
                _ = closing.changed() => {
                    self.goodbye().await;
                    return Ended::Closing;
                }
            }
        }
    }

    async fn handle(&mut self, event: Event) {
        match event {
            Event::Incoming(Packet::ConnAck(_)) => {
                tracing::info!(broker = %self.broker.host, port = self.broker.port, "connected to the MQTT broker");
                self.connected = true;
                let online =
                    self.client
                        .try_publish(&self.status, QoS::AtLeastOnce, true, "online");
                if online.is_ok() {
                    self.queued.push_back(None);
                }
                self.send_more().await;
            }
            Event::Outgoing(Outgoing::Publish(pkid)) => {
                if let Some(Some(id)) = self.queued.pop_front() {
                    self.sent.insert(pkid, id);
                }
            }
            Event::Incoming(Packet::PubAck(ack)) => {
                if let Some(id) = self.sent.remove(&ack.pkid) {
                    self.acked.push(id);
                }
                if self.acked.len() >= WINDOW / 2 {
                    self.forget_acked().await;
                }
                self.send_more().await;
            }
            _ => {}
        }
    }

    /// Hands the client the next messages, while fewer than `WINDOW` wait for their ack.
    async fn send_more(&mut self) {
        let waiting = self.queued.len() + self.sent.len();
        if waiting >= WINDOW {
            return;
        }
        let rows = match self
            .db
            .outbox_after(self.cursor, (WINDOW - waiting) as i64)
            .await
        {
            Ok(rows) => rows,
            Err(err) => {
                tracing::error!(%err, "the MQTT outbox cannot be read");
                return;
            }
        };
        for row in rows {
            let sent =
                self.client
                    .try_publish(&row.topic, QoS::AtLeastOnce, row.retain, row.message());
            if let Err(err) = sent {
                // The request queue holds WINDOW + 8: full means the loop is behind; the
                // row is sent again from the cursor.
                tracing::warn!(%err, "an MQTT message waits for the next round");
                return;
            }
            self.cursor = row.id;
            self.queued.push_back(Some(row.id));
        }
    }

    async fn forget_acked(&mut self) {
        if self.acked.is_empty() {
            return;
        }
        match self.db.outbox_acknowledged(&self.acked).await {
            Ok(()) => self.acked.clear(),
            // Kept: deleted with the next ones (a message sent again meanwhile is a repeat
            // its id tells).
            Err(err) => tracing::error!(%err, "acknowledged MQTT messages cannot be deleted"),
        }
    }

    /// Says `offline` and disconnects, giving the broker a moment to take both.
    async fn goodbye(&mut self) {
        self.forget_acked().await;
        if !self.connected {
            return;
        }
        let _ = self
            .client
            .try_publish(&self.status, QoS::AtLeastOnce, true, "offline");
        let _ = self.client.try_disconnect();
        let drain = async {
            while let Some(Ok(event)) = self.events.recv().await {
                if let Event::Incoming(Packet::PubAck(ack)) = &event {
                    if let Some(id) = self.sent.remove(&ack.pkid) {
                        self.acked.push(id);
                    }
                }
                if matches!(event, Event::Outgoing(Outgoing::Disconnect)) {
                    break;
                }
            }
        };
        let _ = tokio::time::timeout(Duration::from_secs(1), drain).await;
        self.forget_acked().await;
    }
}

impl Drop for Connection<'_> {
    fn drop(&mut self) {
        self.poller.abort();
    }
}
