//! `cargo bench --bench planner [-- --seeds N --baseline-timeout SECONDS]`: the same
//! side-by-side runs as `tandem plan bench`: our planner against the paper's textbook A*
//! on seeded instances of every target case (medians, nodes expanded, the ratio); how
//! close our plan is at short timeouts; and reading strongly connected 10/2 through an
//! instance against the borrowed view.

use std::time::Duration;

use tandem::planner::bench::{
    ANYTIME_TIMEOUTS, anytime_report, reading_report, report, standard_cases,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse::<f64>().ok())
    };
    let seeds = value("--seeds").map_or(5, |s| s as u64);
    let timeout = Duration::from_secs_f64(value("--baseline-timeout").unwrap_or(60.0));
    if args.iter().any(|a| a == "--bench") {
        print!("{}", report(&standard_cases(), seeds, Some(timeout)));
        print!(
            "\n{}",
            anytime_report(&standard_cases(), seeds, &ANYTIME_TIMEOUTS)
        );
        print!("\n{}", reading_report(10, 2, 21));
    } else {
        // `cargo test --all-targets` runs benches without `--bench`: a smoke run only.
        let first = &standard_cases()[..1];
        print!("{}", report(first, 1, Some(Duration::from_secs(5))));
        print!("{}", anytime_report(first, 1, &ANYTIME_TIMEOUTS[..1]));
        print!("{}", reading_report(6, 2, 1));
    }
}
