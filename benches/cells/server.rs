//! The server under test: a `tandem serve` binary in its own process on a database the
//! benchmark prepared, so that this build and a baseline's (`TANDEM_BIN`, e.g. a build of
//! main before a change) run the same cases side by side, in the same run, on the same disk.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

/// This build's server binary, and the baseline's if `TANDEM_BIN` names one.
pub(crate) fn binaries() -> Vec<(&'static str, String)> {
    let mut binaries = vec![("this", env!("CARGO_BIN_EXE_tandem").to_string())];
    if let Ok(baseline) = std::env::var("TANDEM_BIN") {
        binaries.push(("baseline", baseline));
    }
    binaries
}

/// A running server; killed when dropped.
pub(crate) struct Server {
    child: Child,
    pub address: String,
}

impl Server {
    /// Starts `binary` serving `database` on a free port and waits until it says where.
    pub(crate) fn start(binary: &str, database: &str) -> Server {
        let mut child = Command::new(binary)
            .args(["serve", "--bind", "127.0.0.1:0", "--database", database])
            .env("RUST_LOG", "warn")
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|err| panic!("cannot start {binary}: {err}"));
        let address = serving_address(&mut child);
        Server { child, address }
    }

    pub(crate) fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The CPU time the server has used so far, user and system, in ms (in steps of 10).
    pub(crate) fn cpu_ms(&self) -> f64 {
        crate::cpu::seconds(&self.pid().to_string()) * 1000.0
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Reads the server's stderr up to the line that names its address, then keeps draining it
/// on a thread so that the server never blocks on a full pipe.
fn serving_address(server: &mut Child) -> String {
    let mut lines = BufReader::new(server.stderr.take().expect("the server's stderr")).lines();
    let address = loop {
        let line = lines
            .next()
            .expect("the server says where it serves")
            .expect("a line");
        if let Some(rest) = line.split("http://").nth(1) {
            break rest.trim_end_matches('/').to_string();
        }
    };
    std::thread::spawn(move || lines.for_each(drop));
    address
}
