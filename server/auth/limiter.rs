//! Limits on guessing: failed sign-ins are counted per key (an account name, a client
//! address, a station) in a sliding window; a key with too many failures in the window is
//! refused until the oldest of them leaves it. In memory: a restart forgets, which costs a
//! guesser nothing they could not get by waiting one window.
//!
//! Time is an input (`now`), so the tests step through windows without sleeping. The map
//! is bounded: past `MAX_KEYS` keys, keys with no failure left in the window go, then the
//! stalest, so a flood of made-up names cannot grow it without end.

use std::collections::{HashMap, VecDeque};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const MAX_KEYS: usize = 10_000;

/// How many failures a key may have within how long.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit {
    pub failures: u32,
    pub window: Duration,
}

#[derive(Debug)]
pub struct Limiter {
    limit: Limit,
    keys: Mutex<HashMap<String, VecDeque<Instant>>>,
}

impl Limiter {
    pub fn new(limit: Limit) -> Limiter {
        Limiter {
            limit,
            keys: Mutex::default(),
        }
    }

    /// `Err(wait)` when the key has used up its failures: how long until it may try again.
    pub fn check(&self, key: &str, now: Instant) -> Result<(), Duration> {
        let mut keys = self.lock();
        let Some(failures) = keys.get_mut(key) else {
            return Ok(());
        };
        self.forget_old(failures, now);
        match failures.front() {
            Some(oldest) if failures.len() >= self.limit.failures as usize => {
                Err(self.limit.window.saturating_sub(now - *oldest))
            }
            _ => Ok(()),
        }
    }

    /// Counts a failure of the key.
    pub fn fail(&self, key: &str, now: Instant) {
        let mut keys = self.lock();
        if keys.len() >= MAX_KEYS && !keys.contains_key(key) {
            self.make_room(&mut keys, now);
        }
        let failures = keys.entry(key.to_string()).or_default();
        self.forget_old(failures, now);
        failures.push_back(now);
        // Only the newest `failures` matter for the limit.
        while failures.len() > self.limit.failures as usize {
            failures.pop_front();
        }
    }

    /// Forgets the key's failures (an account's, after it signed in).
    pub fn clear(&self, key: &str) {
        self.lock().remove(key);
    }

    fn forget_old(&self, failures: &mut VecDeque<Instant>, now: Instant) {
        while failures
            .front()
            .is_some_and(|at| now.saturating_duration_since(*at) >= self.limit.window)
        {
            failures.pop_front();
        }
    }

    fn make_room(&self, keys: &mut HashMap<String, VecDeque<Instant>>, now: Instant) {
        let window = self.limit.window;
        keys.retain(|_, f| {
            f.back()
                .is_some_and(|at| now.saturating_duration_since(*at) < window)
        });
        if keys.len() >= MAX_KEYS {
            let stalest = keys
                .iter()
                .min_by_key(|(_, f)| f.back().copied())
                .map(|(k, _)| k.clone());
            if let Some(key) = stalest {
                keys.remove(&key);
            }
        }
    }

    // Each use holds the lock for a few operations on one key and cannot panic inside, so
    // a poisoned lock still holds a whole map.
    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, VecDeque<Instant>>> {
        self.keys.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// "try again in 15 minutes": the wait rounded up to whole minutes.
pub fn minutes(wait: Duration) -> u64 {
    wait.as_secs().div_ceil(60).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: Duration = Duration::from_secs(60);

    fn five_in_fifteen() -> Limiter {
        Limiter::new(Limit {
            failures: 5,
            window: 15 * MIN,
        })
    }

    #[test]
    fn the_fifth_failure_locks_the_key_until_the_first_leaves_the_window() {
        let limiter = five_in_fifteen();
        let t0 = Instant::now();
        for n in 0..5 {
            assert!(limiter.check("nora", t0 + n * MIN).is_ok());
            limiter.fail("nora", t0 + n * MIN);
        }
        let wait = limiter.check("nora", t0 + 5 * MIN).unwrap_err();
        assert_eq!(
            wait,
            10 * MIN,
            "the first failure leaves the window at 15 min"
        );
        assert_eq!(minutes(wait), 10);
        assert!(limiter.check("nora", t0 + 15 * MIN).is_ok());
    }

    #[test]
    fn one_keys_failures_do_not_lock_another() {
        let limiter = five_in_fifteen();
        let t0 = Instant::now();
        for _ in 0..5 {
            limiter.fail("nora", t0);
        }
        assert!(limiter.check("nora", t0).is_err());
        assert!(limiter.check("erik", t0).is_ok());
    }

    #[test]
    fn failures_spread_wider_than_the_window_never_lock() {
        let limiter = five_in_fifteen();
        let t0 = Instant::now();
        for n in 0..50 {
            let now = t0 + n * 4 * MIN;
            assert!(limiter.check("nora", now).is_ok(), "locked at failure {n}");
            limiter.fail("nora", now);
        }
    }

    #[test]
    fn a_cleared_key_starts_again() {
        let limiter = five_in_fifteen();
        let t0 = Instant::now();
        for _ in 0..5 {
            limiter.fail("nora", t0);
        }
        limiter.clear("nora");
        assert!(limiter.check("nora", t0).is_ok());
    }

    #[test]
    fn a_flood_of_names_keeps_the_map_bounded_and_the_newest_failures() {
        let limiter = five_in_fifteen();
        let t0 = Instant::now();
        for n in 0..(MAX_KEYS as u32 + 500) {
            limiter.fail(
                &format!("name {n}"),
                t0 + Duration::from_millis(u64::from(n)),
            );
        }
        assert!(limiter.lock().len() <= MAX_KEYS);
        for _ in 0..5 {
            limiter.fail("nora", t0 + MIN);
        }
        assert!(limiter.check("nora", t0 + MIN).is_err());
    }

    #[test]
    fn a_wait_of_seconds_is_said_as_one_minute() {
        assert_eq!(minutes(Duration::from_secs(5)), 1);
        assert_eq!(minutes(Duration::from_secs(61)), 2);
    }
}
