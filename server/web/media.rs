//! The station's pictures and videos: `/media` (engineer) lists them with a preview and
//! takes uploads (PNG, JPEG, WebP pictures up to 5 MB, MP4 or WebM videos up to 20 MB, the
//! kind read from the bytes, not the name), `/media/{name}` serves one to anyone with its
//! ETag (its SHA-256): a browser asks again each time and gets a 304 while it is unchanged.
//! A job file's `image = "name"` refers to one; releasing a version refuses a name not
//! stored here (workbench::release).

use askama::Template;
use axum::extract::{Multipart, Path, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{Html, IntoResponse, Redirect, Response};

use super::error::WebError;
use super::identity::access::Person;
use super::identity::rules::{Routes, Rule};
use super::{AppState, assets};
use crate::auth::role::Role;
use crate::db::media::{MediaRow, NewMedia};

/// The largest picture, and the largest video, in bytes.
const MAX_PICTURE: usize = 5 * 1024 * 1024;
pub(crate) const MAX_VIDEO: usize = 20 * 1024 * 1024;

pub(crate) fn routes() -> Routes {
    let engineer = Rule::Role(Role::Engineer);
    Routes::new()
        .get("/media", engineer, list)
        // Room for the largest video and the form around it.
        .post_upload("/media", engineer, upload, MAX_VIDEO + 64 * 1024)
        .get("/media/{name}", Rule::Public, serve)
}

/// What the bytes of an upload are, by their first bytes.
fn kind_of(bytes: &[u8]) -> Option<(&'static str, usize)> {
    let starts = |magic: &[u8]| bytes.starts_with(magic);
    if starts(b"\x89PNG\r\n\x1a\n") {
        Some(("image/png", MAX_PICTURE))
    } else if starts(b"\xff\xd8\xff") {
        Some(("image/jpeg", MAX_PICTURE))
    } else if starts(b"RIFF") && bytes.get(8..12) == Some(b"WEBP") {
        Some(("image/webp", MAX_PICTURE))
    } else if bytes.get(4..8) == Some(b"ftyp") {
        Some(("video/mp4", MAX_VIDEO))
    } else if starts(b"\x1a\x45\xdf\xa3") {
        Some(("video/webm", MAX_VIDEO))
    } else {
        None
    }
}

/// A name a job file can say: letters, digits, `-`, `_` and `.`, up to 100 characters.
fn checked_name(name: &str) -> Result<&str, String> {
    let name = name.trim();
    let fine = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    if name.is_empty() || name.len() > 100 || !name.chars().all(fine) || name.starts_with('.') {
        return Err(format!(
            "name: '{name}' must be 1 to 100 letters, digits, '-', '_' or '.', not starting with '.'"
        ));
    }
    Ok(name)
}

/// What a picture or video named `name` is (its content type), or what is wrong with it,
/// the field named: as uploaded here, or in a job's archive.
pub(crate) fn check(name: &str, bytes: &[u8]) -> Result<&'static str, String> {
    let name = checked_name(name)?;
    let Some((content_type, limit)) = kind_of(bytes) else {
        return Err(format!(
            "file: '{name}' is not a PNG, JPEG or WebP picture nor an MP4 or WebM video"
        ));
    };
    if bytes.len() > limit {
        let kind = if limit == MAX_VIDEO {
            "video"
        } else {
            "picture"
        };
        return Err(format!(
            "file: '{name}' has {:.1} MB; a {kind} may have up to {} MB",
            bytes.len() as f64 / 1_048_576.0,
            limit / 1_048_576
        ));
    }
    Ok(content_type)
}

#[derive(Template)]
#[template(path = "media.html")]
struct MediaPage {
    media: Vec<MediaRow>,
    problem: String,
}

async fn page(state: &AppState, problem: String, status: StatusCode) -> Result<Response, WebError> {
    let media = state.db.media_list().await?;
    Ok((status, Html(MediaPage { media, problem }.render()?)).into_response())
}

async fn list(State(state): State<AppState>) -> Result<Response, WebError> {
    page(&state, String::new(), StatusCode::OK).await
}

/// An upload: field `file`, stored under its file name or the `name` given.
async fn upload(
    State(state): State<AppState>,
    person: Person,
    mut multipart: Multipart,
) -> Result<Response, WebError> {
    let (mut given, mut file): (String, Option<(String, Vec<u8>)>) = (String::new(), None);
    loop {
        let field = match multipart.next_field().await {
            Ok(Some(field)) => field,
            Ok(None) => break,
            Err(err) => {
                let problem = format!(
                    "file: the upload could not be read ({err}); a picture may have up to 5 MB, a video 20 MB"
                );
                return page(&state, problem, StatusCode::BAD_REQUEST).await;
            }
        };
        let field_name = field.name().unwrap_or_default().to_string();
        let file_name = field.file_name().unwrap_or_default().to_string();
        match (field_name.as_str(), field.bytes().await) {
            ("name", Ok(bytes)) => given = String::from_utf8_lossy(&bytes).into_owned(),
            ("file", Ok(bytes)) if !bytes.is_empty() => file = Some((file_name, bytes.to_vec())),
            (_, Ok(_)) => {}
            (_, Err(err)) => {
                let problem = format!("file: the upload could not be read ({err})");
                return page(&state, problem, StatusCode::BAD_REQUEST).await;
            }
        }
    }
    let Some((file_name, bytes)) = file else {
        let problem = "file: choose a picture or a video to upload".to_string();
        return page(&state, problem, StatusCode::BAD_REQUEST).await;
    };
    let wanted = if given.trim().is_empty() {
        file_name
    } else {
        given
    };
    let name = wanted.trim();
    let content_type = match check(name, &bytes) {
        Ok(content_type) => content_type,
        Err(problem) => return page(&state, problem, StatusCode::BAD_REQUEST).await,
    };
    let media = NewMedia {
        name,
        content_type,
        bytes: &bytes,
    };
    state.db.put_media(&media, &person.author()).await?;
    Ok(Redirect::to("/media").into_response())
}

async fn serve(
    State(state): State<AppState>,
    Path(name): Path<String>,
    headers: HeaderMap,
) -> Result<Response, WebError> {
    let (row, bytes) = state
        .db
        .media(&name)
        .await?
        .ok_or_else(|| WebError::NotFound(format!("There is no picture or video '{name}'.")))?;
    let etag = format!("\"{}\"", row.sha256);
    Ok(assets::revalidated(&headers, etag, row.content_type, bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kind_of_an_upload_is_read_from_its_bytes() {
        assert_eq!(
            kind_of(b"\x89PNG\r\n\x1a\nrest").map(|k| k.0),
            Some("image/png")
        );
        assert_eq!(
            kind_of(b"RIFF\0\0\0\0WEBPVP8 ").map(|k| k.0),
            Some("image/webp")
        );
        assert_eq!(
            kind_of(b"\0\0\0\x18ftypmp42").map(|k| k.0),
            Some("video/mp4")
        );
        assert_eq!(kind_of(b"GIF89a"), None);
        assert_eq!(kind_of(b"<svg onload=alert(1)>"), None);
    }

    #[test]
    fn a_name_is_what_a_job_file_can_say() {
        assert_eq!(
            checked_name(" bracket-on-pins.png "),
            Ok("bracket-on-pins.png")
        );
        for bad in ["", "../etc/passwd", "a b.png", ".hidden", "img/x.png"] {
            assert!(checked_name(bad).is_err(), "{bad}");
        }
    }
}
