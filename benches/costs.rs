//! `cargo bench --bench costs`: the cost table of the reference case (docs/capabilities.md)
//! worked out with a cold reachability cache, as a first look does, and with a
//! warm one, as the server's next look at the same cell does; medians side by side and the
//! ratio. Reachability dominates, which is why it is cached.

use std::time::{Duration, Instant};

use tandem::capability::{ReachCache, file, table};

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

fn main() {
    let text = include_str!("../examples/aluminium-structure.capabilities.toml");
    let capabilities = file::read(text, |name| Err(format!("no model {name}"))).expect("valid");
    // `cargo test --all-targets` runs benches without `--bench`: a smoke run only.
    let runs = if std::env::args().any(|a| a == "--bench") {
        15
    } else {
        1
    };
    let mut cold = Vec::new();
    let mut warm = Vec::new();
    for _ in 0..runs {
        let mut cache = ReachCache::default();
        let start = Instant::now();
        let first = table(&capabilities, &mut cache);
        cold.push(start.elapsed());
        let start = Instant::now();
        let again = table(&capabilities, &mut cache);
        warm.push(start.elapsed());
        assert_eq!(first, again, "the cache changes nothing but the time");
    }
    let (cold, warm) = (median(cold), median(warm));
    println!(
        "reference cost table, {} agents x {} actions, median of {runs}:",
        capabilities.agents.len(),
        capabilities.actions.len()
    );
    println!(
        "  cold reachability cache  {:>10.3} ms",
        cold.as_secs_f64() * 1e3
    );
    println!(
        "  warm reachability cache  {:>10.3} ms",
        warm.as_secs_f64() * 1e3
    );
    println!(
        "  ratio (cold / warm)      {:>10.1}x",
        cold.as_secs_f64() / warm.as_secs_f64()
    );
}
