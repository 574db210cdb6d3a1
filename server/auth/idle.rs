//! A station's inactivity clock: an operator signed in at a station who does nothing for
//! the idle time is signed out, with a warning shown for the last part of it. Activity is
//! anything the operator does at the station, and being given new work (a wait for the
//! robot is not the operator idling). Time is an input, quinn-proto style: the owner asks
//! `poll_timeout` when to wake, and tells `handle_timeout` that the time has come, so the
//! clock behaves the same in the tests as in the server.

use std::time::{Duration, Instant};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IdleSettings {
    /// How long an operator may do nothing before being signed out.
    pub sign_out_after: Duration,
    /// How long before that the station shows the warning.
    pub warn_before: Duration,
}

/// What the clock says at a timeout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Idle {
    /// Show the warning: the operator is signed out in `left` unless they do something.
    Warn { left: Duration },
    /// Sign the operator out now.
    SignOut,
}

#[derive(Debug, Clone)]
pub struct IdleClock {
    settings: IdleSettings,
    last: Instant,
    warned: bool,
    over: bool,
}

impl IdleClock {
    /// A clock for an operator last active at `last`.
    pub fn new(settings: IdleSettings, last: Instant) -> IdleClock {
        IdleClock {
            settings,
            last,
            warned: false,
            over: false,
        }
    }

    /// The operator did something (or was given work): the clock starts again, and a
    /// warning showing goes away.
    pub fn activity(&mut self, now: Instant) {
        if !self.over {
            self.last = self.last.max(now);
            self.warned = false;
        }
    }

    fn sign_out_at(&self) -> Instant {
        self.last + self.settings.sign_out_after
    }

    fn warn_at(&self) -> Instant {
        self.sign_out_at()
            .checked_sub(self.settings.warn_before)
            .unwrap_or(self.last)
            .max(self.last)
    }

    /// When to call `handle_timeout` next; `None` once signed out.
    pub fn poll_timeout(&self) -> Option<Instant> {
        match (self.over, self.warned) {
            (true, _) => None,
            (false, false) => Some(self.warn_at()),
            (false, true) => Some(self.sign_out_at()),
        }
    }

    /// What happens at `now`, if anything.
    pub fn handle_timeout(&mut self, now: Instant) -> Option<Idle> {
        if self.over {
            return None;
        }
        if now >= self.sign_out_at() {
            self.over = true;
            return Some(Idle::SignOut);
        }
        if !self.warned && now >= self.warn_at() {
            self.warned = true;
            return Some(Idle::Warn {
                left: self.sign_out_at() - now,
            });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Duration = Duration::from_secs(1);

    fn clock(t0: Instant) -> IdleClock {
        IdleClock::new(
            IdleSettings {
                sign_out_after: 300 * S,
                warn_before: 60 * S,
            },
            t0,
        )
    }

    #[test]
    fn an_operator_doing_nothing_is_warned_a_minute_before_and_then_signed_out() {
        let t0 = Instant::now();
        let mut idle = clock(t0);
        assert_eq!(idle.poll_timeout(), Some(t0 + 240 * S));
        assert_eq!(idle.handle_timeout(t0 + 239 * S), None);
        assert_eq!(
            idle.handle_timeout(t0 + 240 * S),
            Some(Idle::Warn { left: 60 * S })
        );
        assert_eq!(idle.poll_timeout(), Some(t0 + 300 * S));
        assert_eq!(idle.handle_timeout(t0 + 300 * S), Some(Idle::SignOut));
        assert_eq!(idle.poll_timeout(), None);
        assert_eq!(idle.handle_timeout(t0 + 400 * S), None);
    }

    #[test]
    fn doing_something_during_the_warning_keeps_the_operator_signed_in() {
        let t0 = Instant::now();
        let mut idle = clock(t0);
        assert!(matches!(
            idle.handle_timeout(t0 + 250 * S),
            Some(Idle::Warn { .. })
        ));
        idle.activity(t0 + 280 * S);
        assert_eq!(idle.handle_timeout(t0 + 300 * S), None);
        assert_eq!(idle.poll_timeout(), Some(t0 + 520 * S));
    }

    #[test]
    fn a_late_wake_up_signs_out_at_once_without_a_warning_first() {
        let t0 = Instant::now();
        let mut idle = clock(t0);
        assert_eq!(idle.handle_timeout(t0 + 900 * S), Some(Idle::SignOut));
    }

    #[test]
    fn activity_after_signing_out_does_not_sign_back_in() {
        let t0 = Instant::now();
        let mut idle = clock(t0);
        idle.handle_timeout(t0 + 300 * S);
        idle.activity(t0 + 301 * S);
        assert_eq!(idle.poll_timeout(), None);
    }

    #[test]
    fn a_warning_longer_than_the_idle_time_starts_at_the_last_activity() {
        let t0 = Instant::now();
        let idle = IdleClock::new(
            IdleSettings {
                sign_out_after: 30 * S,
                warn_before: 60 * S,
            },
            t0,
        );
        assert_eq!(idle.poll_timeout(), Some(t0));
    }
}
