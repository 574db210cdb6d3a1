//! The soak (docs/reliability.md; not in CI: `scripts/soak.sh`): `SOAK_CELLS` cells
//! (default 100), each with the simulated Panda and a scripted station signed in by link and
//! badge, working runs of the reference job for `SOAK_MINUTES` minutes (default 10). It
//! prints runs, events, errors, the server's RSS and open file descriptors at the start,
//! every minute and after the stations and robots have gone, and the station's time from
//! Done to the next instruction (p50/p99 of the minute; after: of the whole soak), split
//! into the server's answer and the wait for the robot; then checks the log as the crash
//! loop does.

use std::time::{Duration, Instant};

use crate::common::durability::Durability;
use crate::common::enrolment;
use crate::common::free_port;
use crate::common::people::give_badge;
use crate::common::server::Server;
use crate::common::station::{Mode, Script, Station, Tally};
use tandem::core::job::ActorKind;
use tandem::db::Db;
use tandem::panda::{self, PandaSettings};
use tokio::sync::watch;

fn setting(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The demo, and cells 2..=`cells` like its Cell 1 (demo cells: their Pandas need no
/// token), made before the server starts.
async fn plant(database: &str, cells: i64) {
    let db = Db::open(database).await.expect("the database");
    db.seed_demo_if_empty().await.expect("the demo");
    let jobs: Vec<i64> = db
        .jobs()
        .await
        .expect("jobs")
        .iter()
        .map(|j| j.id)
        .collect();
    for n in 2..=cells {
        let cell = db
            .add_cell(&format!("Soak cell {n}"))
            .await
            .expect("a cell");
        db.mark_demo_cell(cell).await.expect("a demo cell");
        db.add_cell_actor(cell, "operator", ActorKind::Human, "Operator station")
            .await
            .expect("the operator");
        db.add_cell_actor(cell, "panda", ActorKind::Robot, "Franka Panda")
            .await
            .expect("the panda");
        db.set_offered_jobs(cell, &jobs).await.expect("the jobs");
    }
}

/// The value at quantile `q` of `samples` (ms), 0 when there are none.
fn quantile(samples: &[f64], q: f64) -> f64 {
    let mut sorted = samples.to_vec();
    sorted.sort_by(f64::total_cmp);
    let at = ((q * sorted.len() as f64).ceil() as usize).saturating_sub(1);
    sorted.get(at).copied().unwrap_or(0.0)
}

/// One line of figures: `tallies` are the stations' since the start, `before` the same a
/// while ago (the latencies are those since then).
async fn report(
    when: &str,
    (server, db): (&Server, &Db),
    tallies: &[Tally],
    before: &[Tally],
    began: Instant,
) {
    let runs: usize = tallies.iter().map(|t| t.runs_finished.len()).sum();
    let errors: usize = tallies.iter().map(|t| t.errors.len()).sum();
    let events = db.events_logged().await.expect("the events");
    let since = |pick: fn(&Tally) -> &Vec<f64>| -> Vec<f64> {
        let skip = |n: usize| before.get(n).map_or(0, |t| pick(t).len());
        let each = tallies.iter().enumerate();
        each.flat_map(|(n, t)| pick(t)[skip(n)..].to_vec())
            .collect()
    };
    let server_ms = since(|t| &t.server_ms);
    let robot_ms = since(|t| &t.robot_ms);
    println!(
        "soak {when:>6} {:>5.0} s: runs finished {runs}, events {events}, errors {errors}, \
         RSS {} KiB, open fds {}; Done to next instruction ({} samples): server p50 {:.1} ms \
         p99 {:.1} ms, robot p50 {:.1} ms p99 {:.1} ms",
        began.elapsed().as_secs_f64(),
        server.rss_kib().unwrap_or(0),
        server.open_fds().unwrap_or(0),
        server_ms.len(),
        quantile(&server_ms, 0.5),
        quantile(&server_ms, 0.99),
        quantile(&robot_ms, 0.5),
        quantile(&robot_ms, 0.99),
    );
}

#[tokio::test(flavor = "multi_thread")]
#[ignore = "minutes long, not in CI: scripts/soak.sh runs it"]
async fn many_cells_for_minutes_stay_flat_and_lose_nothing() {
    let cells = setting("SOAK_CELLS", 100) as i64;
    let minutes = setting("SOAK_MINUTES", 10);
    let think = Duration::from_millis(setting("SOAK_THINK_MS", 500));
    let dir = tempfile::tempdir().expect("a temp dir");
    let database = format!("sqlite://{}", dir.path().join("tandem.db").display());
    plant(&database, cells).await;
    let port = free_port();
    let address = ([127, 0, 0, 1], port).into();
    let server = Server::start(port, &database, &[]);
    let db = server.ready_db().await;
    let jobs = db.jobs().await.expect("jobs");
    let job = jobs
        .iter()
        .find(|j| j.name == "Connector box")
        .expect("the job");
    let began = Instant::now();
    report("start", (&server, &db), &[], &[], began).await;

    let (mode, told) = watch::channel(Mode::Work);
    let (mut pandas, mut working, mut tallies) = (Vec::new(), Vec::new(), Vec::new());
    for cell in 1..=cells {
        pandas.push(tokio::spawn(panda::run(PandaSettings {
            url: format!("ws://{address}"),
            cell,
            speed: 0.05,
            seed: cell as u64,
            ..PandaSettings::default()
        })));
        let badge = give_badge(&db, &format!("Soak Operator {cell}")).await;
        let cookie = enrolment::sign_in(&db, address, cell, &badge).await;
        let script = Script {
            job: job.id,
            think,
            problem_every: 11,
        };
        let station = Station::new(address, cell, cookie, script);
        tallies.push(station.tally.clone());
        working.push(tokio::spawn(station.work(told.clone())));
    }
    let read = |tallies: &[std::sync::Arc<std::sync::Mutex<Tally>>]| -> Vec<Tally> {
        tallies
            .iter()
            .map(|t| t.lock().unwrap_or_else(|e| e.into_inner()).clone())
            .collect()
    };
    let mut before = Vec::new();
    for minute in 1..=minutes {
        tokio::time::sleep_until((began + Duration::from_secs(60 * minute)).into()).await;
        let now = read(&tallies);
        let when = format!("min {minute}");
        report(&when, (&server, &db), &now, &before, began).await;
        before = now;
    }
    let _ = mode.send(Mode::Finish);
    for station in working {
        let _ = tokio::time::timeout(Duration::from_secs(120), station).await;
    }
    for panda in pandas {
        panda.abort();
    }
    tokio::time::sleep(Duration::from_secs(2)).await;
    let tallies = read(&tallies);
    // After: the latencies of the whole soak.
    report("after", (&server, &db), &tallies, &[], began).await;
    let accepted: Vec<_> = tallies.iter().flat_map(|t| t.accepted.clone()).collect();
    let all: Vec<i64> = (1..=cells).collect();
    let durability = Durability::read(&db, &all, &accepted).await;
    let errors: Vec<&String> = tallies.iter().flat_map(|t| &t.errors).collect();
    println!("soak: {durability}\nstation errors: {errors:?}");
    assert!(durability.problems.is_empty() && errors.is_empty());
}
