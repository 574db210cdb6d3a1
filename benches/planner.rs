//! `cargo bench --bench planner [-- --seeds N --baseline-timeout SECONDS]`: the same
//! side-by-side run as `tandem plan bench`, our planner against the paper's textbook A* on
//! seeded instances of every target case, printing medians, nodes expanded and the ratio.

use std::time::Duration;

use tandem::planner::bench::{report, standard_cases};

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
    } else {
        // `cargo test --all-targets` runs benches without `--bench`: a smoke run only.
        print!(
            "{}",
            report(&standard_cases()[..1], 1, Some(Duration::from_secs(5)))
        );
    }
}
