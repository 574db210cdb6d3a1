//! The settings of who may do what (docs/security.md): idle times of sessions and station
//! sign-ins, cookies over TLS, the proxy in front, enrolment links, sign-in limits.

use std::time::Duration;

use super::Key;
use super::values::{count, seconds, yes_or_no};
use crate::auth::origin::Origin;

/// Minutes of at least 1, up to a year.
fn minutes(value: &str) -> Result<Duration, String> {
    match value.parse::<f64>() {
        Ok(n) if n.is_finite() && (1.0..=525_600.0).contains(&n) => {
            Ok(Duration::from_secs_f64(n * 60.0))
        }
        _ => Err(format!(
            "'{value}' is not a number of minutes from 1 to 525600 (a year)"
        )),
    }
}

fn failures(value: &str) -> Result<u32, String> {
    count(value).and_then(|n| u32::try_from(n).map_err(|_| format!("'{value}' is too many")))
}

pub(super) const SESSION_IDLE: Key = Key {
    name: "access.session_idle_min",
    env: "TANDEM_SESSION_IDLE_MIN",
    set: |s, v| {
        s.access.session_idle = minutes(v)?;
        Ok(())
    },
};

pub(super) const STATION_IDLE: Key = Key {
    name: "access.station_idle_s",
    env: "TANDEM_STATION_IDLE_S",
    set: |s, v| {
        s.access.station_idle.sign_out_after = seconds(v, 1.0)?;
        Ok(())
    },
};

pub(super) const STATION_WARNING: Key = Key {
    name: "access.station_warning_s",
    env: "TANDEM_STATION_WARNING_S",
    set: |s, v| {
        s.access.station_idle.warn_before = seconds(v, 0.0)?;
        Ok(())
    },
};

pub(super) const SECURE_COOKIES: Key = Key {
    name: "access.secure_cookies",
    env: "TANDEM_SECURE_COOKIES",
    set: |s, v| {
        s.access.secure_cookies = yes_or_no(v)?;
        Ok(())
    },
};

pub(super) const PUBLIC_URL: Key = Key {
    name: "access.public_url",
    env: "TANDEM_PUBLIC_URL",
    set: |s, v| {
        s.access.public_url = match v {
            "" => None,
            url => Some(Origin::parse(url).ok_or_else(|| {
                format!("'{url}' is not an address like https://tandem.plant.example")
            })?),
        };
        Ok(())
    },
};

pub(super) const TRUSTED_PROXY: Key = Key {
    name: "access.trusted_proxy",
    env: "TANDEM_TRUSTED_PROXY",
    set: |s, v| {
        s.access.trusted_proxy = match v {
            "" => None,
            address => Some(address.parse().map_err(|_| {
                format!("'{address}' is not an IP address (the proxy's, e.g. 127.0.0.1)")
            })?),
        };
        Ok(())
    },
};

pub(super) const ENROLMENT_LINK: Key = Key {
    name: "access.enrolment_link_min",
    env: "TANDEM_ENROLMENT_LINK_MIN",
    set: |s, v| {
        s.access.enrolment_link = minutes(v)?;
        Ok(())
    },
};

pub(super) const ACCOUNT_FAILURES: Key = Key {
    name: "access.account_failures",
    env: "TANDEM_ACCOUNT_FAILURES",
    set: |s, v| {
        s.access.account_limit.failures = failures(v)?;
        Ok(())
    },
};

pub(super) const ADDRESS_FAILURES: Key = Key {
    name: "access.address_failures",
    env: "TANDEM_ADDRESS_FAILURES",
    set: |s, v| {
        s.access.address_limit.failures = failures(v)?;
        Ok(())
    },
};

pub(super) const STATION_FAILURES: Key = Key {
    name: "access.station_failures",
    env: "TANDEM_STATION_FAILURES",
    set: |s, v| {
        s.access.station_limit.failures = failures(v)?;
        Ok(())
    },
};

pub(super) const FAILURE_WINDOW: Key = Key {
    name: "access.failure_window_min",
    env: "TANDEM_FAILURE_WINDOW_MIN",
    set: |s, v| {
        let window = minutes(v)?;
        s.access.account_limit.window = window;
        s.access.address_limit.window = window;
        s.access.station_limit.window = window;
        Ok(())
    },
};
