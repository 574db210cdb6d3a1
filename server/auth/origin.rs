//! Whether a request comes from a page of this server. A browser sends cookies with a
//! request another site's page makes; SameSite=Lax stops most, and this stops the rest:
//! every state-changing request and every WebSocket upgrade whose `Origin` is foreign (or,
//! without `Origin`, whose `Sec-Fetch-Site` says another site made it) is refused.
//! Requests with neither header do not come from a browser page (robots, scripts, the
//! command line) and pass: they carry no cookie a page could have lent them.
//!
//! The server's own origin is `public_url` when it is set (behind a proxy, where the Host
//! header may be rewritten), else the request's `Host` in the scheme the Origin names.

/// A scheme, host and port, lower-cased, the port always written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    scheme: String,
    host: String,
    port: u16,
}

impl Origin {
    /// An origin (`https://plant.example`) or a URL starting with one; `None` for
    /// anything else, "null" included.
    pub fn parse(text: &str) -> Option<Origin> {
        let (scheme, rest) = text.trim().split_once("://")?;
        let scheme = scheme.to_ascii_lowercase();
        let default = match scheme.as_str() {
            "http" | "ws" => 80,
            "https" | "wss" => 443,
            _ => return None,
        };
        let authority = rest.split(['/', '?', '#']).next()?;
        let (host, port) = split_port(authority, default)?;
        Some(Origin {
            scheme: if default == 80 { "http" } else { "https" }.to_string(),
            host,
            port,
        })
    }

    /// The origin a request to `host` (its Host header) has, in `scheme`.
    fn of_host(scheme: &str, host: &str) -> Option<Origin> {
        let default = if scheme == "https" { 443 } else { 80 };
        let (host, port) = split_port(host, default)?;
        Some(Origin {
            scheme: scheme.to_string(),
            host,
            port,
        })
    }
}

impl std::fmt::Display for Origin {
    /// As written in a link: the port only when it is not the scheme's own.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let default = if self.scheme == "https" { 443 } else { 80 };
        write!(f, "{}://{}", self.scheme, self.host)?;
        if self.port != default {
            write!(f, ":{}", self.port)?;
        }
        Ok(())
    }
}

/// "host:port" or "host" (then `default`), IPv6 in brackets; the host lower-cased.
fn split_port(authority: &str, default: u16) -> Option<(String, u16)> {
    if authority.is_empty() || authority.contains('@') {
        return None;
    }
    let (host, port) = match authority.rfind(':') {
        Some(i) if !authority[i..].contains(']') => {
            (&authority[..i], authority[i + 1..].parse().ok()?)
        }
        _ => (authority, default),
    };
    (!host.is_empty()).then(|| (host.to_ascii_lowercase(), port))
}

/// `Ok` when a state-changing request (or upgrade) with these headers may be served;
/// `Err` says why not, for the 403 page and the log.
pub fn same_origin(
    origin: Option<&str>,
    fetch_site: Option<&str>,
    host: Option<&str>,
    public_url: Option<&Origin>,
) -> Result<(), String> {
    match origin {
        Some(text) => {
            let Some(origin) = Origin::parse(text) else {
                return Err(format!("the request came from the page of '{text}'"));
            };
            let own = match public_url {
                Some(own) => Some(own.clone()),
                None => host.and_then(|h| Origin::of_host(&origin.scheme, h)),
            };
            if own.as_ref() == Some(&origin) {
                Ok(())
            } else {
                Err(format!(
                    "the request came from a page of {}://{}:{}, not of this server",
                    origin.scheme, origin.host, origin.port
                ))
            }
        }
        None => match fetch_site {
            None | Some("same-origin") | Some("none") => Ok(()),
            Some(other) => Err(format!("the browser says a {other} page made the request")),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_page_of_this_server_may_post() {
        let host = Some("127.0.0.1:8080");
        assert!(same_origin(Some("http://127.0.0.1:8080"), None, host, None).is_ok());
        assert!(
            same_origin(
                Some("https://plant.example"),
                None,
                Some("Plant.Example"),
                None
            )
            .is_ok()
        );
        assert!(same_origin(Some("http://[::1]:8080"), None, Some("[::1]:8080"), None).is_ok());
    }

    #[test]
    fn another_sites_page_may_not_even_on_another_port_of_the_same_host() {
        let host = Some("127.0.0.1:8080");
        for foreign in [
            "http://evil.example",
            "http://127.0.0.1:8081",
            "null",
            "file://",
            "http://127.0.0.1:8080@evil.example",
        ] {
            let err = same_origin(Some(foreign), None, host, None).unwrap_err();
            assert!(!err.is_empty(), "{foreign}");
        }
    }

    #[test]
    fn behind_a_proxy_the_public_url_is_the_servers_origin() {
        let public = Origin::parse("https://tandem.plant.example/").unwrap();
        let public = Some(&public);
        let backend = Some("127.0.0.1:8080");
        assert!(same_origin(Some("https://tandem.plant.example"), None, backend, public).is_ok());
        assert!(same_origin(Some("http://127.0.0.1:8080"), None, backend, public).is_err());
    }

    #[test]
    fn without_an_origin_only_a_cross_site_fetch_is_refused() {
        let host = Some("127.0.0.1:8080");
        assert!(
            same_origin(None, None, host, None).is_ok(),
            "a robot or a script"
        );
        assert!(same_origin(None, Some("same-origin"), host, None).is_ok());
        assert!(
            same_origin(None, Some("none"), host, None).is_ok(),
            "typed in the address bar"
        );
        assert!(same_origin(None, Some("cross-site"), host, None).is_err());
        assert!(same_origin(None, Some("same-site"), host, None).is_err());
    }

    #[test]
    fn an_origin_is_written_as_a_link_starts() {
        let public = Origin::parse("HTTPS://Tandem.Plant.example:443/x").unwrap();
        assert_eq!(public.to_string(), "https://tandem.plant.example");
        let lan = Origin::parse("http://10.0.0.5:8080").unwrap();
        assert_eq!(lan.to_string(), "http://10.0.0.5:8080");
    }

    #[test]
    fn a_websocket_origin_is_read_like_a_page_origin() {
        assert_eq!(
            Origin::parse("ws://127.0.0.1:8080/ws/hmi/1"),
            Origin::parse("http://127.0.0.1:8080")
        );
    }
}
