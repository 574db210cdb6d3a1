//! A real MQTT broker for the plant tests: Debian's mosquitto (scripts/test.sh installs it),
//! started by the test on a free loopback port, and a subscriber that collects what the
//! broker delivers. The broker keeps its sessions on disk in the test's temp dir, so a
//! subscriber with a persistent session misses nothing across a broker restart, and any
//! message lost there is Tandem's doing.

use std::process::Stdio;
use std::time::Duration;

use rumqttc::{AsyncClient, Event, MqttOptions, Packet, QoS};
use serde_json::Value;
use tempfile::TempDir;
use tokio::process::{Child, Command};
use tokio::sync::mpsc;

use super::{WAIT, free_port};

pub struct Broker {
    pub port: u16,
    dir: TempDir,
    child: Option<Child>,
}

impl Broker {
    /// A broker listening on 127.0.0.1 only, on a free port.
    pub async fn start() -> Broker {
        let dir = tempfile::tempdir().expect("a temp dir");
        // Started as root, mosquitto runs as its own user, which must be able to write its
        // sessions here.
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o777))
            .expect("the broker's folder is writable");
        let mut broker = Broker {
            port: free_port(),
            dir,
            child: None,
        };
        broker.resume().await;
        broker
    }

    pub fn url(&self) -> String {
        format!("mqtt://127.0.0.1:{}", self.port)
    }

    /// Starts it again on the same port, with the sessions it saved.
    pub async fn resume(&mut self) {
        let config = self.dir.path().join("mosquitto.conf");
        let text = format!(
            "listener {} 127.0.0.1\nallow_anonymous true\npersistence true\npersistence_location {}/\n",
            self.port,
            self.dir.path().display()
        );
        std::fs::write(&config, text).expect("the broker's settings are written");
        let child = Command::new("mosquitto")
            .arg("-c")
            .arg(&config)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .kill_on_drop(true)
            .spawn()
            .expect("mosquitto starts (scripts/test.sh installs it)");
        self.child = Some(child);
        let deadline = tokio::time::Instant::now() + WAIT;
        while tokio::net::TcpStream::connect(("127.0.0.1", self.port))
            .await
            .is_err()
        {
            assert!(tokio::time::Instant::now() < deadline, "the broker listens");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Stops it as an operator would (SIGTERM: it saves its sessions) and waits.
    pub async fn stop(&mut self) {
        let Some(mut child) = self.child.take() else {
            return;
        };
        if let Some(pid) = child.id() {
            let _ = std::process::Command::new("kill")
                .arg(pid.to_string())
                .status();
        }
        let _ = tokio::time::timeout(WAIT, child.wait()).await;
    }
}

/// A message as a subscriber got it.
#[derive(Debug, Clone)]
pub struct Received {
    pub topic: String,
    pub retain: bool,
    pub payload: Value,
}

impl Received {
    pub fn kind(&self) -> &str {
        self.payload["kind"].as_str().unwrap_or_default()
    }

    pub fn id(&self) -> i64 {
        self.payload["id"].as_i64().unwrap_or(-1)
    }
}

/// A subscriber to `filter` with a persistent session: it reconnects by itself after a
/// broker restart and gets what was queued for it meanwhile.
pub struct Subscriber {
    rx: mpsc::UnboundedReceiver<Received>,
    task: tokio::task::JoinHandle<()>,
}

impl Subscriber {
    pub async fn connect(broker: &Broker, filter: &str) -> Subscriber {
        Subscriber::connect_as(broker, filter, "test").await
    }

    /// A second subscriber needs a client id of its own.
    pub async fn connect_as(broker: &Broker, filter: &str, name: &str) -> Subscriber {
        let id = format!("{name}-{}", broker.port);
        let mut options = MqttOptions::new(id, "127.0.0.1", broker.port);
        options.set_clean_session(false);
        options.set_keep_alive(Duration::from_secs(5));
        let (client, mut events) = AsyncClient::new(options, 16);
        let (tx, rx) = mpsc::unbounded_channel();
        let (subscribed, is_subscribed) = tokio::sync::oneshot::channel();
        let filter = filter.to_string();
        let task = tokio::spawn(async move {
            let _client = client.clone();
            let mut subscribed = Some(subscribed);
            loop {
                match events.poll().await {
                    Ok(Event::Incoming(Packet::ConnAck(_))) if subscribed.is_some() => {
                        let _ = client.subscribe(&filter, QoS::AtLeastOnce).await;
                    }
                    Ok(Event::Incoming(Packet::SubAck(_))) => {
                        if let Some(s) = subscribed.take() {
                            let _ = s.send(());
                        }
                    }
                    Ok(Event::Incoming(Packet::Publish(p))) => {
                        let payload = serde_json::from_slice(&p.payload).unwrap_or_else(|_| {
                            Value::String(String::from_utf8_lossy(&p.payload).into())
                        });
                        let _ = tx.send(Received {
                            topic: p.topic.clone(),
                            retain: p.retain,
                            payload,
                        });
                    }
                    Ok(_) => {}
                    Err(_) => tokio::time::sleep(Duration::from_millis(50)).await,
                }
            }
        });
        tokio::time::timeout(WAIT, is_subscribed)
            .await
            .expect("the subscription is made in time")
            .expect("the subscriber runs");
        Subscriber { rx, task }
    }

    /// The next message, or `None` after `wait` without one.
    pub async fn next_within(&mut self, wait: Duration) -> Option<Received> {
        tokio::time::timeout(wait, self.rx.recv())
            .await
            .ok()
            .flatten()
    }

    /// Messages until one on a topic ending with `suffix` has arrived (that one included).
    pub async fn until(&mut self, suffix: &str) -> Vec<Received> {
        let mut got = Vec::new();
        loop {
            let message = self
                .next_within(WAIT)
                .await
                .unwrap_or_else(|| panic!("no message on …{suffix} in time; got {got:#?}"));
            let last = message.topic.ends_with(suffix);
            got.push(message);
            if last {
                return got;
            }
        }
    }
}

impl Drop for Subscriber {
    fn drop(&mut self) {
        self.task.abort();
    }
}
