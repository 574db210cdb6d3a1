//! Fuzzing on stable Rust, with proptest: every reader of outside input meets documents
//! drawn from its grammar (deep nesting, huge numbers, odd Unicode, long strings, duplicate
//! keys), valid documents mutated, and raw bytes; it must answer each without a panic,
//! without overflowing its stack (that would abort the whole suite) and within
//! [`PER_INPUT`]. The suite runs each target for [`CASES`] inputs; `scripts/fuzz.sh
//! [minutes]` runs them for longer (`FUZZ_SECONDS` per target) and prints the inputs tried.
//!
//! - [`documents`]: the strategies that draw TOML, JSON, XML and FlexHRC documents.
//! - [`readers`]: the job file, the protocols' messages, the planner instance, FlexHRC, the
//!   capability file and URDF readers. [`live`]: the sockets' handlers and the uploads,
//!   against a live server.

mod documents;
mod live;
mod readers;

use std::panic::AssertUnwindSafe;
use std::time::{Duration, Instant};

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, TestCaseError, TestRunner};

/// Inputs per target in the test suite.
pub const CASES: u32 = 96;

/// The longest one input may take, in a debug build: far above any reader's real time, so
/// it catches a reader that hangs or blows up, not a slow machine.
pub const PER_INPUT: Duration = Duration::from_secs(10);

/// Runs `check` on inputs drawn from `strategy`: [`CASES`] of them, or as many as fit in
/// `FUZZ_SECONDS` when that is set. A panic or an input slower than [`PER_INPUT`] fails
/// the target with the smallest input proptest shrinks it to.
pub fn fuzz<S>(target: &str, strategy: S, check: impl Fn(&S::Value))
where
    S: Strategy,
    S::Value: std::fmt::Debug,
{
    let seconds: Option<u64> = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok());
    let deadline = seconds.map(|s| Instant::now() + Duration::from_secs(s));
    let started = Instant::now();
    let mut tried = 0u64;
    let mut runner = TestRunner::new(Config {
        failure_persistence: None,
        ..Config::default()
    });
    loop {
        let mut tree = strategy
            .new_tree(&mut runner)
            .unwrap_or_else(|err| panic!("{target}: no input drawn: {err}"));
        tried += 1;
        if let Err(why) = attempt(&check, &tree.current()) {
            // Shrink to the smallest input that still fails, as proptest would.
            let mut smallest = (tree.current(), why);
            let mut steps = 0;
            let mut more = tree.simplify();
            while more && steps < 1_000 {
                steps += 1;
                more = match attempt(&check, &tree.current()) {
                    Err(why) => {
                        smallest = (tree.current(), why);
                        tree.simplify()
                    }
                    Ok(()) => tree.complicate(),
                };
            }
            let mut input = format!("{:?}", smallest.0);
            if input.len() > 4_000 {
                let cut = (0..=4_000)
                    .rev()
                    .find(|&i| input.is_char_boundary(i))
                    .unwrap_or(0);
                input = format!("{}... ({} bytes in all)", &input[..cut], input.len());
            }
            panic!("{target}: {}\ninput: {input}", smallest.1);
        }
        let done = match deadline {
            Some(deadline) => Instant::now() >= deadline,
            None => tried >= u64::from(CASES),
        };
        if done {
            break;
        }
    }
    println!(
        "fuzz {target}: {tried} inputs in {:.1} s",
        started.elapsed().as_secs_f64()
    );
}

fn attempt<V>(check: &impl Fn(&V), input: &V) -> Result<(), TestCaseError> {
    let start = Instant::now();
    std::panic::catch_unwind(AssertUnwindSafe(|| check(input))).map_err(|panic| {
        let message = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        TestCaseError::fail(format!("panicked: {message}"))
    })?;
    let took = start.elapsed();
    if took > PER_INPUT {
        return Err(TestCaseError::fail(format!("took {took:?}")));
    }
    Ok(())
}
