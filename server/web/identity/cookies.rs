//! The two cookies: a person's session and a station's device credential. Both hold a
//! random token only, are HttpOnly (no script reads them) and SameSite=Lax (another site's
//! page cannot post with them), and `Secure` when the server is told browsers reach it over
//! HTTPS. The session cookie lives as long as the browser; the station's for years, as
//! it is the device's enrolment, ended by revoking it on `/cells`.

/// A person's sign-in session.
pub(crate) const SESSION: &str = "tandem_session";
/// An enrolled station's credential.
pub(crate) const STATION: &str = "tandem_station";

/// Ten years: a station stays enrolled until revoked.
const STATION_MAX_AGE_S: u64 = 10 * 365 * 24 * 3600;

/// The value of cookie `name` in a request's `Cookie` headers.
pub(crate) fn find<'a>(headers: impl IntoIterator<Item = &'a str>, name: &str) -> Option<&'a str> {
    headers
        .into_iter()
        .flat_map(|h| h.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v.trim().trim_matches('"'))
}

/// The `Set-Cookie` value that stores `token` under `name`.
pub(crate) fn set(name: &str, token: &str, secure: bool) -> String {
    let max_age = if name == STATION {
        format!("; Max-Age={STATION_MAX_AGE_S}")
    } else {
        String::new()
    };
    let secure = if secure { "; Secure" } else { "" };
    format!("{name}={token}; Path=/; HttpOnly; SameSite=Lax{max_age}{secure}")
}

/// The `Set-Cookie` value that removes cookie `name`.
pub(crate) fn clear(name: &str, secure: bool) -> String {
    let secure = if secure { "; Secure" } else { "" };
    format!("{name}=; Path=/; HttpOnly; SameSite=Lax; Max-Age=0{secure}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cookie_is_found_by_name_among_others_and_headers() {
        let headers = [
            "theme=dark; tandem_session=abc_DEF-123",
            "tandem_station=xyz",
        ];
        assert_eq!(find(headers, SESSION), Some("abc_DEF-123"));
        assert_eq!(find(headers, STATION), Some("xyz"));
        assert_eq!(find(headers, "missing"), None);
        assert_eq!(find(["xtandem_session=1"], SESSION), None);
    }

    #[test]
    fn the_cookies_are_http_only_same_site_and_secure_only_when_told() {
        let plain = set(SESSION, "t", false);
        assert_eq!(plain, "tandem_session=t; Path=/; HttpOnly; SameSite=Lax");
        assert!(set(SESSION, "t", true).ends_with("; Secure"));
        assert!(set(STATION, "t", false).contains("Max-Age=315360000"));
        assert!(clear(SESSION, false).contains("Max-Age=0"));
    }
}
