//! Where a sign-in sends the browser back to (`/sign-in?next=...`): only a path of this
//! server. Anything else (another site, `//host`, a backslash some browsers read as a
//! slash, a scheme) goes to the start page instead, so a link to our sign-in can never
//! forward a person to a look-alike site.

/// `next` if it is a local path, else "/".
pub fn local_path(next: &str) -> &str {
    let local = next.starts_with('/')
        && !next.starts_with("//")
        && !next.contains('\\')
        && !next.chars().any(char::is_control)
        && next.len() <= 2048;
    if local { next } else { "/" }
}

#[cfg(test)]
mod tests {
    use super::local_path;

    #[test]
    fn a_path_of_this_server_is_kept_with_its_query() {
        assert_eq!(local_path("/jobs/3?try=1"), "/jobs/3?try=1");
        assert_eq!(local_path("/"), "/");
    }

    #[test]
    fn anything_that_could_lead_to_another_site_goes_to_the_start_page() {
        for outside in [
            "https://evil.example/",
            "//evil.example/jobs",
            "/\\evil.example",
            "\\\\evil.example",
            "javascript:alert(1)",
            "jobs",
            "",
            "/jobs\r\nSet-Cookie: x=1",
        ] {
            assert_eq!(local_path(outside), "/", "{outside:?}");
        }
    }
}
