//! A job version with its pictures and videos as one download (`job.tar`, see
//! `export::archive`), and an uploaded archive unpacked for the import: the job file is
//! read first, then each picture or video is checked as an upload on `/media` is, and only
//! then are they stored; one refused stores nothing.

use axum::extract::State;
use axum::response::Response;

use super::problem_lines;
use super::read_version;
use super::versions::{download, file_name, find};
use crate::auth::role::Role;
use crate::core::jobfile;
use crate::db::media::NewMedia;
use crate::export::archive;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::media;
use crate::web::paths::{JobId, VersionNo};

pub(crate) fn routes() -> Routes {
    Routes::new().get(
        "/jobs/{job}/versions/{version}/job.tar",
        Rule::Export(Role::Engineer),
        download_archive,
    )
}

async fn download_archive(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (parsed, _) = read_version(&row)?;
    let mut names: Vec<&str> = parsed
        .tasks
        .iter()
        .filter_map(|t| t.image.as_deref())
        .collect();
    names.sort_unstable();
    names.dedup();
    let mut stored = Vec::new();
    for name in names {
        // A name not uploaded (a draft's) is left out; releasing refuses it anyway.
        if let Some((_, bytes)) = state.db.media(name).await? {
            stored.push((name.to_string(), bytes));
        }
    }
    let bytes = archive::write(&row.source, &stored);
    let name = file_name(&row, &parsed.name, "tar");
    Ok(download("application/x-tar", name, bytes))
}

/// The job file of an uploaded archive, with its pictures and videos stored; or the
/// problems, with nothing stored.
pub(super) async fn unpack(
    state: &AppState,
    person: &Person,
    bytes: &[u8],
) -> Result<Result<String, Vec<String>>, WebError> {
    let bundle = match archive::read(bytes, media::MAX_VIDEO as u64) {
        Ok(bundle) => bundle,
        Err(problem) => return Ok(Err(vec![problem])),
    };
    if let Err(problems) = jobfile::read(&bundle.source) {
        return Ok(Err(problem_lines(&problems)));
    }
    let mut checked = Vec::new();
    for (name, bytes) in &bundle.media {
        match media::check(name, bytes) {
            Ok(content_type) => checked.push((name.as_str(), content_type, bytes.as_slice())),
            Err(problem) => return Ok(Err(vec![format!("media/{name}: {problem}")])),
        }
    }
    for (name, content_type, bytes) in checked {
        let media = NewMedia {
            name,
            content_type,
            bytes,
        };
        state.db.put_media(&media, &person.author()).await?;
    }
    Ok(Ok(bundle.source))
}
