//! The real `tandem serve` binary as a child process: the one cargo built for the tests, or
//! the one `TANDEM_BIN` names (the soak runs a release build). Started on a port and a
//! database of the caller's, waited for, killed with SIGKILL (also when dropped, so a
//! failing test leaves nothing behind); its memory and open files read from /proc. The
//! restart tests, the crash loop and the soak share it.

use std::process::{Child, Command, Stdio};
use std::time::Duration;

use tandem::db::Db;

use super::WAIT;

/// The `tandem` binary the harness runs.
pub fn binary() -> String {
    std::env::var("TANDEM_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_tandem").to_string())
}

/// A running `tandem serve`.
pub struct Server {
    child: Child,
    pub port: u16,
    pub database: String,
}

impl Server {
    /// `tandem serve` on 127.0.0.1:`port` and `database`, with `args` besides.
    pub fn start(port: u16, database: &str, args: &[&str]) -> Server {
        let child = Command::new(binary())
            .args(["serve", "--bind", &format!("127.0.0.1:{port}")])
            .args(["--database", database])
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("tandem serve starts");
        Server {
            child,
            port,
            database: database.to_string(),
        }
    }

    /// Waits until the server takes connections (it has migrated and seeded its database
    /// by then; a second process opening it meanwhile would race it).
    pub async fn ready(&self) {
        let deadline = tokio::time::Instant::now() + WAIT;
        while tokio::net::TcpStream::connect(("127.0.0.1", self.port))
            .await
            .is_err()
        {
            assert!(
                tokio::time::Instant::now() < deadline,
                "the server did not start"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Waits until the server is up; then its database, opened beside it.
    pub async fn ready_db(&self) -> Db {
        self.ready().await;
        Db::open(&self.database).await.expect("the database opens")
    }

    /// SIGKILL (on Unix): no shutdown, no flushing, as a crash or a power cut of the process.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// The server's resident memory in KiB, from /proc (Linux).
    pub fn rss_kib(&self) -> Option<u64> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).ok()?;
        let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
        line.split_whitespace().nth(1)?.parse().ok()
    }

    /// The server's open file descriptors, from /proc (Linux).
    pub fn open_fds(&self) -> Option<usize> {
        let fds = std::fs::read_dir(format!("/proc/{}/fd", self.child.id())).ok()?;
        Some(fds.count())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}
