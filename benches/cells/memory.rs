//! Memory per idle station connection: the server binary (this build's or a baseline's, see
//! `server`) in its own process, its resident memory read from /proc before and after
//! `connections` station screens of an enrolled station (nobody signed in) connect to its
//! cell, get their first snapshot, and stay connected doing nothing.

use std::time::Duration;

use futures_util::StreamExt;
use tandem::auth::secret::{new_token, token_hash};
use tandem::db::Db;
use tandem::db::audit::Author;
use tandem::panda::client_config;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use crate::server::Server;

/// What the connections cost: resident memory before and after, KB.
pub(crate) struct Resident {
    pub before_kb: u64,
    pub after_kb: u64,
    pub connections: usize,
}

impl Resident {
    pub(crate) fn per_connection_kb(&self) -> f64 {
        (self.after_kb.saturating_sub(self.before_kb)) as f64 / self.connections as f64
    }
}

pub(crate) async fn idle_stations(
    dir: &std::path::Path,
    binary: &str,
    connections: usize,
) -> Resident {
    let path = dir.join("memory.db");
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
    }
    let database = format!("sqlite://{}", path.display());
    let db = Db::open(&database).await.expect("the database");
    db.seed_demo_if_empty().await.expect("the demo");
    let device = new_token();
    db.enrol_station(1, &token_hash(&device), &Author::command_line())
        .await
        .expect("a station");
    drop(db);
    let cookie = format!("tandem_station={device}");
    let server = Server::start(binary, &database);
    let url = format!("ws://{}/ws/hmi/1", server.address);
    let mut open = Vec::with_capacity(connections + 1);
    // One first, so that what every connection shares (buffers, the route) is counted before.
    open.push(station(&url, &cookie).await);
    tokio::time::sleep(Duration::from_millis(300)).await;
    let before_kb = resident_kb(server.pid());
    for _ in 0..connections {
        open.push(station(&url, &cookie).await);
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let after_kb = resident_kb(server.pid());
    drop(open);
    Resident {
        before_kb,
        after_kb,
        connections,
    }
}

type Station =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// A station screen connected and holding its first snapshot.
async fn station(url: &str, cookie: &str) -> Station {
    let mut request = url.into_client_request().expect("a request");
    request
        .headers_mut()
        .insert("cookie", cookie.parse().expect("a cookie"));
    let (mut socket, _) =
        tokio_tungstenite::connect_async_with_config(request, Some(client_config()), true)
            .await
            .expect("a station connects");
    socket
        .next()
        .await
        .expect("a first snapshot")
        .expect("a frame");
    socket
}

fn resident_kb(pid: u32) -> u64 {
    let status =
        std::fs::read_to_string(format!("/proc/{pid}/status")).expect("the server's status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in the server's status")
}
