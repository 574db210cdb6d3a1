//! The settings of who may do what, with their defaults; `settings::Settings` carries them
//! and reads them from `tandem.toml`, the environment and flags (docs/settings.md).

use std::net::IpAddr;
use std::time::Duration;

use super::idle::IdleSettings;
use super::limiter::Limit;
use super::origin::Origin;

#[derive(Debug, Clone, PartialEq)]
pub struct AccessSettings {
    /// A browser session unused this long has ended (engineers, supervisors, admins).
    pub session_idle: Duration,
    /// An operator signed in at a station is signed out after this long without doing
    /// anything, warned `warn_before` ahead.
    pub station_idle: IdleSettings,
    /// Mark cookies `Secure`: set it when browsers reach the server over HTTPS (a TLS proxy
    /// in front). Off, so stations on a plain-HTTP network keep working.
    pub secure_cookies: bool,
    /// The address browsers reach the server at (`https://tandem.plant.example`), when a
    /// proxy in front rewrites the Host header; the same-origin check and enrolment links
    /// use it.
    pub public_url: Option<Origin>,
    /// The proxy whose `X-Forwarded-For` names the real client; without it the client is
    /// the connection's peer and the header is ignored (anyone could write it).
    pub trusted_proxy: Option<IpAddr>,
    /// How long a one-time station enrolment link works.
    pub enrolment_link: Duration,
    /// Failed password sign-ins allowed per account name, and per client address.
    pub account_limit: Limit,
    pub address_limit: Limit,
    /// Failed badge or PIN sign-ins allowed per station.
    pub station_limit: Limit,
}

const MINUTE: Duration = Duration::from_secs(60);

impl Default for AccessSettings {
    fn default() -> Self {
        AccessSettings {
            session_idle: 120 * MINUTE,
            station_idle: IdleSettings {
                sign_out_after: 10 * MINUTE,
                warn_before: MINUTE,
            },
            secure_cookies: false,
            public_url: None,
            trusted_proxy: None,
            enrolment_link: 15 * MINUTE,
            account_limit: Limit {
                failures: 5,
                window: 15 * MINUTE,
            },
            address_limit: Limit {
                failures: 20,
                window: 15 * MINUTE,
            },
            station_limit: Limit {
                failures: 10,
                window: 15 * MINUTE,
            },
        }
    }
}

/// The client a request comes from: the connection's peer, or, when the peer is the
/// trusted proxy, the address it says it forwarded for (the last entry of
/// `X-Forwarded-For`, the one the proxy itself added).
pub fn client_address(
    peer: IpAddr,
    forwarded_for: Option<&str>,
    trusted: Option<IpAddr>,
) -> IpAddr {
    if trusted != Some(peer) {
        return peer;
    }
    forwarded_for
        .and_then(|list| list.rsplit(',').next())
        .and_then(|last| last.trim().parse().ok())
        .unwrap_or(peer)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_forwarded_address_counts_only_from_the_trusted_proxy() {
        let proxy: IpAddr = "10.0.0.2".parse().unwrap();
        let stranger: IpAddr = "10.0.0.66".parse().unwrap();
        let header = Some("1.2.3.4, 192.168.5.7");
        assert_eq!(
            client_address(proxy, header, Some(proxy)),
            "192.168.5.7".parse::<IpAddr>().unwrap()
        );
        assert_eq!(
            client_address(stranger, header, Some(proxy)),
            stranger,
            "anyone can write the header"
        );
        assert_eq!(client_address(proxy, header, None), proxy);
        assert_eq!(client_address(proxy, Some("garbage"), Some(proxy)), proxy);
    }
}
