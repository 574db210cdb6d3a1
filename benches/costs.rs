//! `cargo bench --bench costs`: cost tables (docs/capabilities.md), old path and new side by
//! side in one run, with the ratios.
//!
//! - The reference case (docs/capabilities.md, the reference case) with a cold reachability cache, as a first look does,
//!   and a warm one, as the server's next look at the same cell does.
//! - The costliest file within the documented limits (`generate::at_the_limits`), worked
//!   out the old way, on one thread, and the new way, on every core.
//! - The reference table asked while that one is being worked out: the old way it waited
//!   behind the lock the server held over a whole table; the new way it shares the cache
//!   and the cores.
//!
//! Both paths run today's inverse kinematics. `-- --write FILE` writes the file at the
//! limits, to time `tandem plan costs FILE` with it.

#[path = "common/cpu.rs"]
mod cpu;

use std::sync::{Barrier, Mutex};
use std::time::{Duration, Instant};

use tandem::capability::{Capabilities, ReachCache, file, generate, table, table_on};

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

fn read(text: &str) -> Capabilities {
    file::read(text, |name| Err(format!("no model {name}"))).expect("valid")
}

fn seconds(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// Seconds of CPU this process has had, all threads.
fn cpu() -> f64 {
    cpu::seconds("self")
}

/// Runs `f`, and says how long it took on the clock and on the CPU.
fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration, f64) {
    let (start, used) = (Instant::now(), cpu());
    let out = f();
    (out, start.elapsed(), cpu() - used)
}

/// How long `small` takes to answer when asked once `big` has begun, both on one cold
/// cache: the old way each table held one lock throughout on one thread, the new way each
/// uses `threads` threads and no lock.
fn asked_during(big: &Capabilities, small: &Capabilities, old: bool, threads: usize) -> Duration {
    let cache = ReachCache::default();
    let lock = Mutex::new(());
    let begun = Barrier::new(2);
    let work = |cell: &Capabilities, signal: Option<&Barrier>| {
        let _held = old.then(|| lock.lock().expect("not poisoned"));
        if let Some(begun) = signal {
            begun.wait();
        }
        table_on(cell, &cache, if old { 1 } else { threads })
    };
    std::thread::scope(|scope| {
        scope.spawn(|| work(big, Some(&begun)));
        begun.wait();
        let asked = Instant::now();
        work(small, None);
        asked.elapsed()
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--write") {
        let path = args.get(i + 1).expect("--write FILE");
        std::fs::write(path, generate::at_the_limits()).expect("the file written");
        println!("wrote {path}");
        return;
    }
    // `cargo test --all-targets` runs benches without `--bench`: a smoke run only.
    let full = args.iter().any(|a| a == "--bench");
    let runs = if full { 15 } else { 1 };
    let reference = read(include_str!(
        "../examples/aluminium-structure.capabilities.toml"
    ));
    let mut cold = Vec::new();
    let mut warm = Vec::new();
    for _ in 0..runs {
        let cache = ReachCache::default();
        let start = Instant::now();
        let first = table(&reference, &cache);
        cold.push(start.elapsed());
        let start = Instant::now();
        let again = table(&reference, &cache);
        warm.push(start.elapsed());
        assert_eq!(first, again, "the cache changes nothing but the time");
    }
    let (cold, warm) = (median(cold), median(warm));
    println!(
        "reference cost table, {} agents x {} actions, median of {runs}:",
        reference.agents.len(),
        reference.actions.len()
    );
    println!(
        "  cold reachability cache  {:>10.3} ms",
        seconds(cold) * 1e3
    );
    println!(
        "  warm reachability cache  {:>10.3} ms",
        seconds(warm) * 1e3
    );
    println!(
        "  ratio (cold / warm)      {:>10.1}x",
        seconds(cold) / seconds(warm)
    );

    let big = read(&if full {
        generate::at_the_limits()
    } else {
        generate::worst_case(2, 4, 3)
    });
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (alone, one, one_cpu) = timed(|| table_on(&big, &ReachCache::default(), 1));
    let (shared, every, every_cpu) = timed(|| table_on(&big, &ReachCache::default(), threads));
    assert_eq!(alone, shared, "the threads change nothing but the time");
    let waited = asked_during(&big, &reference, true, threads);
    let answered = asked_during(&big, &reference, false, threads);
    println!(
        "\nthe file at the limits, {} agents x {} actions, cold cache, once:",
        big.agents.len(),
        big.actions.len()
    );
    println!(
        "  old: one thread          {:>10.3} s  ({one_cpu:.1} s of CPU)",
        seconds(one)
    );
    println!(
        "  new: {threads} threads            {:>10.3} s  ({every_cpu:.1} s of CPU)",
        seconds(every)
    );
    println!(
        "  ratio (old / new)        {:>10.1}x",
        seconds(one) / seconds(every)
    );
    println!("the reference table asked while that one is worked out:");
    println!("  old: behind the lock     {:>10.3} s", seconds(waited));
    println!("  new: alongside it        {:>10.3} s", seconds(answered));
    println!(
        "  ratio (old / new)        {:>10.1}x",
        seconds(waited) / seconds(answered)
    );
}
