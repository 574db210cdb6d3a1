//! The live cell under load, beside its floor and, when asked, a baseline. Each case runs 1
//! or 100 cells of the server binary (in its own process, `server`), each with an enrolled
//! station (the operator signed in) and a robot with its token, that answer every
//! instruction and goal after a think time (0: at once, a simulated Panda at infinite
//! speed), and measures the latency from a report being sent (an operator's Done or a
//! robot's result) to the station showing it done (the snapshot of the commit that holds
//! it, which carries the next instruction), p50 and p99, the run events committed per
//! second, and the server's CPU time per report. Every event is committed to SQLite (WAL,
//! synchronous FULL) before it is told. Right before each case the floor is measured on the
//! same disk (`floor`: one durable commit of one row), and the case's figures are printed
//! as ratios to it. With `TANDEM_BIN` naming a baseline's binary (a build of main before a
//! change), each case runs on it too, right after this build's, and the ratios between the
//! two are printed.
//!
//! The `board` case keeps the supervisor's board open over its WebSocket (docs/floor.md,
//! `board`) and measures how far behind the station it shows each step. `memory` measures
//! what an idle station connection costs the server.
//!
//! `[TANDEM_BIN=...] cargo bench --bench cells [-- CASE...]` (cases: one, saturated,
//! in-step, spread, realistic, board, memory; all by default) prints the figures with the
//! load average; under `cargo test` it runs one short cell and a few connections as a
//! smoke test.

mod board;
#[path = "../common/cpu.rs"]
mod cpu;
mod drive;
mod floor;
mod memory;
mod server;

use drive::{Pace, Think};

/// A case: `cells` cells, `runs` runs of the reference job each, paced as `pace` says,
/// with the board open or not.
struct Case {
    name: &'static str,
    cells: usize,
    runs: usize,
    pace: Pace,
    board: bool,
}

// Think time 0 is a closed loop at saturation: every cell answers at once, so latency there
// is mostly queueing behind the other 99 cells. With think time the load is paced, like
// people and robots; a fixed one keeps the 100 cells in step (their reports come in bursts
// of 100), a spread one lets them drift apart as cells in a shop do. `realistic` is a shop's
// pace in real time: an operator takes 2-10 s a step, the robot 3-8 s (one run, under a
// minute).
const CASES: &[Case] = &[
    Case {
        name: "one",
        cells: 1,
        runs: 30,
        pace: Pace::both(Think(0, 0)),
        board: false,
    },
    Case {
        name: "saturated",
        cells: 100,
        runs: 3,
        pace: Pace::both(Think(0, 0)),
        board: false,
    },
    Case {
        name: "in-step",
        cells: 100,
        runs: 3,
        pace: Pace::both(Think(100, 100)),
        board: false,
    },
    Case {
        name: "spread",
        cells: 100,
        runs: 3,
        pace: Pace::both(Think(50, 150)),
        board: false,
    },
    Case {
        name: "realistic",
        cells: 100,
        runs: 1,
        pace: Pace {
            operator: Think(2_000, 10_000),
            robot: Think(3_000, 8_000),
        },
        board: false,
    },
    Case {
        name: "board",
        cells: 100,
        runs: 3,
        pace: Pace::both(Think(50, 150)),
        board: true,
    },
];

/// Commits timed for the floor before each case.
const FLOOR_COMMITS: usize = 300;

/// Idle station connections opened for `memory`.
const STATIONS: usize = 3_000;

fn main() {
    let benching = std::env::args().any(|a| a == "--bench");
    let chosen: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let wanted = |name: &str| chosen.is_empty() || chosen.iter().any(|c| c == name);
    let runtime = tokio::runtime::Runtime::new().expect("a runtime");
    let dir = tempfile::tempdir().expect("a temp dir");
    for case in CASES.iter().filter(|c| wanted(c.name)) {
        let (runs, commits) = if benching {
            (case.runs, FLOOR_COMMITS)
        } else if case.name == "one" {
            (1, 10)
        } else {
            continue;
        };
        let load = load_average();
        let floor = runtime.block_on(floor::commits(dir.path(), commits));
        let (floor50, floor99) = (percentile(&floor, 0.50), percentile(&floor, 0.99));
        println!(
            "{:<9} floor p50 {floor50:.2} ms, p99 {floor99:.2} ms; load {load}",
            case.name
        );
        let mut measured = Vec::new();
        for (build, binary) in server::binaries() {
            let figures = runtime.block_on(drive::measure(
                dir.path(),
                &binary,
                (case.cells, runs),
                case.pace,
                case.board,
            ));
            let (p50, p99) = (
                percentile(&figures.latencies, 0.50),
                percentile(&figures.latencies, 0.99),
            );
            let rate = figures.events as f64 / figures.seconds;
            let cpu = figures.server_cpu_ms / figures.latencies.len().max(1) as f64;
            println!(
                "{:<9} {build:<8} {:>3} cell(s) x {runs} runs, think {}: {} reports, p50 {p50:.2} ms ({:.1}x floor), p99 {p99:.2} ms ({:.1}x floor), max {:.2} ms, {rate:.0} events/s, server CPU {cpu:.3} ms a report; load {}",
                case.name,
                case.cells,
                case.pace,
                figures.latencies.len(),
                p50 / floor50,
                p99 / floor99,
                percentile(&figures.latencies, 1.0),
                load_average(),
            );
            if let Some(board) = figures.board {
                println!(
                    "{:<9} {build:<8} the board: {} of {} steps shown, {:.0}% of the cells' last states; behind the station p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
                    case.name,
                    board.lags.len(),
                    board.steps,
                    board.last_shown * 100.0,
                    percentile(&board.lags, 0.50),
                    percentile(&board.lags, 0.99),
                    percentile(&board.lags, 1.0),
                );
            }
            measured.push((p50, p99, rate, cpu));
        }
        if let [(p50, p99, rate, cpu), (b50, b99, brate, bcpu)] = measured[..] {
            println!(
                "{:<9} this / baseline: p50 {:.2}x, p99 {:.2}x, events/s {:.2}x, server CPU a report {:.2}x",
                case.name,
                p50 / b50,
                p99 / b99,
                rate / brate,
                cpu / bcpu,
            );
        }
    }
    if wanted("memory") {
        let connections = if benching { STATIONS } else { 20 };
        for (build, binary) in server::binaries() {
            let load = load_average();
            let resident =
                runtime.block_on(memory::idle_stations(dir.path(), &binary, connections));
            println!(
                "memory    {build:<8} {connections} idle station connections: {:.1} KB each ({} -> {} KB resident); load {load}",
                resident.per_connection_kb(),
                resident.before_kb,
                resident.after_kb,
            );
        }
    }
}

/// The value at `p` (0 to 1) of sorted figures.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[rank.min(sorted.len() - 1)]
}

/// The machine's load average over the last minute, as /proc/loadavg gives it.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}
