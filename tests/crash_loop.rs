//! The crash loop (docs/reliability.md): the real `tandem serve` killed with SIGKILL at
//! random moments while a scripted station (signed in by link and badge) works runs of the
//! reference job with the simulated Panda; after each restart both connect again and go on.
//! Afterwards every run is finished or can go on, every press the station saw taken is in
//! the log, nothing is doubled, and SQLite's integrity check is ok. The suite kills it 10
//! times; `scripts/crash-loop.sh` runs the ignored test with `CRASH_KILLS` (default 200).

use std::time::{Duration, Instant};

use crate::common::durability::Durability;
use crate::common::enrolment;
use crate::common::free_port;
use crate::common::people::give_badge;
use crate::common::server::Server;
use crate::common::station::{Mode, Script, Station};
use tandem::panda::{self, Dice, PandaSettings};
use tokio::sync::watch;

/// What a crash loop did and found.
struct CrashLoop {
    kills: usize,
    durability: Durability,
    reconnects: usize,
    presses: usize,
    errors: Vec<String>,
    took: Duration,
}

impl std::fmt::Display for CrashLoop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "crash loop: {} SIGKILLs in {:.0} s; station reconnects {}, presses taken {}, \
             errors {} {:?}\n{}",
            self.kills,
            self.took.as_secs_f64(),
            self.reconnects,
            self.presses,
            self.errors.len(),
            self.errors,
            self.durability
        )
    }
}

/// Kills the server `kills` times, each at a random moment up to 1.5 s after it came up
/// (moments drawn from `seed`), then lets the station finish the run under way.
async fn crash_loop(kills: usize, seed: u64) -> CrashLoop {
    let began = Instant::now();
    let dir = tempfile::tempdir().expect("a temp dir");
    let database = format!("sqlite://{}", dir.path().join("tandem.db").display());
    let port = free_port();
    let address = ([127, 0, 0, 1], port).into();
    let mut server = Server::start(port, &database, &[]);
    let db = server.ready_db().await;
    let badge = give_badge(&db, "Crash Loop Operator").await;
    let cookie = enrolment::sign_in(&db, address, 1, &badge).await;
    let jobs = db.jobs().await.expect("jobs");
    let job = jobs
        .iter()
        .find(|j| j.name == "Connector box")
        .expect("the job");
    let panda = tokio::spawn(panda::run(PandaSettings {
        url: format!("ws://{address}"),
        speed: 0.02,
        heartbeat: Duration::from_secs(1),
        seed,
        ..PandaSettings::default()
    }));
    let script = Script {
        job: job.id,
        think: Duration::ZERO,
        problem_every: 7,
    };
    let station = Station::new(address, 1, cookie, script);
    let tally = station.tally.clone();
    let (mode, told) = watch::channel(Mode::Work);
    let working = tokio::spawn(station.work(told));
    let mut dice = Dice::new(seed);
    for _ in 0..kills {
        tokio::time::sleep(Duration::from_secs_f64(1.5 * dice.unit())).await;
        server.kill();
        server = Server::start(port, &database, &[]);
        server.ready().await;
    }
    let _ = mode.send(Mode::Finish);
    let finished = tokio::time::timeout(Duration::from_secs(60), working).await;
    panda.abort();
    assert!(finished.is_ok(), "the station did not finish its last run");
    let tally = tally.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let durability = Durability::read(&db, &[1], &tally.accepted).await;
    CrashLoop {
        kills,
        durability,
        reconnects: tally.reconnects,
        presses: tally.accepted.len(),
        errors: tally.errors,
        took: began.elapsed(),
    }
}

/// The seed of the moments: `CRASH_SEED`, or the clock's (printed, to run it again).
fn seed() -> u64 {
    std::env::var("CRASH_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(1, |d| d.as_nanos() as u64)
        })
}

fn holds(report: &CrashLoop) {
    let d = &report.durability;
    assert!(d.problems.is_empty(), "{report}");
    assert!(report.errors.is_empty(), "{report}");
    assert_eq!((d.runs_open, d.runs_aborted), (0, 0), "{report}");
    assert!(d.runs_finished >= 1 && d.confirmations > 0, "{report}");
    assert!(report.reconnects >= 1, "{report}");
}

#[tokio::test]
async fn ten_sigkills_at_random_moments_lose_no_confirmed_press_and_double_nothing() {
    let seed = seed();
    let report = crash_loop(10, seed).await;
    println!("seed {seed}: {report}");
    holds(&report);
}

/// `scripts/crash-loop.sh`: `CRASH_KILLS` kills (default 200).
#[tokio::test]
#[ignore = "minutes long: scripts/crash-loop.sh runs it"]
async fn many_sigkills_at_random_moments_lose_no_confirmed_press_and_double_nothing() {
    let kills = std::env::var("CRASH_KILLS")
        .ok()
        .and_then(|k| k.parse().ok())
        .unwrap_or(200);
    let seed = seed();
    let report = crash_loop(kills, seed).await;
    println!("seed {seed}: {report}");
    holds(&report);
}
