//! Releasing a draft (the whole job checked, every problem listed, nothing released on a
//! problem) and retiring a released version (cells no longer start it; runs on it keep it).

use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Redirect, Response};

use super::apply::{conflict, page};
use super::edits::OpenedInput;
use super::page::Extras;
use super::{parse_opened, working};
use crate::core::job::{ActorKind, Job};
use crate::core::jobfile;
use crate::core::validate;
use crate::db::audit::{Action, Record};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::paths::{JobId, VersionNo};

pub(crate) async fn release(
    State(state): State<AppState>,
    person: Person,
    JobId(job_id): JobId,
    Form(input): Form<OpenedInput>,
) -> Result<Response, WebError> {
    let w = working(&state, job_id).await?;
    if parse_opened(&input.opened) != Some((w.row.id, w.row.revision)) {
        return conflict(&state, &w, &input.opened, Extras::default()).await;
    }
    if !w.row.is_draft() {
        let extras = Extras {
            release_problems: vec![format!("version {} is already released", w.row.version)],
            ..Extras::default()
        };
        return page(&state, &w, extras, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    // The draft as stored: one saved before a rule of intake existed may still be released.
    let source = w.row.source.clone();
    let (job, mut problems) = state
        .heavy
        .run(move || match jobfile::read_stored(&source) {
            Ok(job) => {
                let problems: Vec<String> = validate::check(&job)
                    .iter()
                    .map(ToString::to_string)
                    .collect();
                (Some(job), problems)
            }
            Err(problems) => (None, problems.iter().map(ToString::to_string).collect()),
        })
        .await?;
    if let Some(job) = &job {
        if job.tasks.is_empty() {
            problems.push("the job has no task yet: add its tasks first".to_string());
        }
        problems.extend(missing_media(&state, job).await?);
        problems.extend(unknown_skills(&state, job).await?);
    }
    if !problems.is_empty() {
        let extras = Extras {
            release_problems: problems,
            ..Extras::default()
        };
        return page(&state, &w, extras, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let audit = Record::new(&person.author(), Action::JobReleased, &w.job.name)
        .with(serde_json::json!({ "job": job_id, "version": w.row.version }));
    if !state.db.release(w.row.id, w.row.revision, &audit).await? {
        let w = working(&state, job_id).await?;
        return conflict(&state, &w, &input.opened, Extras::default()).await;
    }
    // The version page says what was released and offers the next steps.
    let to = format!("/jobs/{job_id}/versions/{}?released=1", w.row.version);
    Ok(Redirect::to(&to).into_response())
}

/// The robot tasks whose skill no robot of their actor's name has said it has (in its
/// hello). A robot that has never connected has said nothing: its tasks are not checked.
async fn unknown_skills(state: &AppState, job: &Job) -> Result<Vec<String>, WebError> {
    let mut problems = Vec::new();
    for actor in job.actors.iter().filter(|a| a.kind == ActorKind::Robot) {
        let robots = state.db.robot_skills(&actor.id).await?;
        if robots.is_empty() {
            continue;
        }
        for task in job.tasks.iter().filter(|t| t.actor == actor.id) {
            let Some(skill) = task.robot.as_ref().map(|r| r.skill.as_str()) else {
                continue;
            };
            if robots
                .iter()
                .any(|(_, skills)| skills.iter().any(|s| s == skill))
            {
                continue;
            }
            let known: Vec<String> = robots
                .iter()
                .map(|(cell, skills)| format!("in {cell}: {}", skills.join(", ")))
                .collect();
            problems.push(format!(
                "{}: no robot '{}' has the skill '{skill}' (its skills {})",
                task.id,
                actor.id,
                known.join("; ")
            ));
        }
    }
    Ok(problems)
}

/// The tasks whose picture or video is not uploaded (`/media`): the station could not
/// show it.
async fn missing_media(state: &AppState, job: &Job) -> Result<Vec<String>, WebError> {
    let named: Vec<&str> = job
        .tasks
        .iter()
        .filter_map(|t| t.image.as_deref())
        .collect();
    let stored = state.db.media_named(&named).await?;
    Ok(job
        .tasks
        .iter()
        .filter_map(|t| Some((t, t.image.as_deref()?)))
        .filter(|(_, image)| !stored.iter().any(|s| s == image))
        .map(|(t, image)| {
            format!(
                "task {}: image '{image}' is not uploaded; upload it on Pictures and videos (/media)",
                t.id
            )
        })
        .collect())
}

/// `POST /jobs/{job}/versions/{version}/retire`: a released version no longer offered to
/// cells.
pub(crate) async fn retire(
    State(state): State<AppState>,
    person: Person,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let row = state
        .db
        .numbered_version(job.0, version.0)
        .await?
        .ok_or_else(|| {
            WebError::NotFound(format!("Job {} has no version {}.", job.0, version.0))
        })?;
    let name = state
        .db
        .job_name(job.0)
        .await?
        .map_or_else(|| format!("job {}", job.0), |j| j.name);
    let audit = Record::new(&person.author(), Action::VersionRetired, name)
        .with(serde_json::json!({ "job": job.0, "version": row.version }));
    state.db.retire(row.id, &audit).await?;
    Ok(Redirect::to(&format!("/jobs/{}/versions/{}", job.0, row.version)).into_response())
}
