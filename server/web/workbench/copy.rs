//! `POST /jobs/{job}/versions/{version}/copy`: a new job made from any version of a job,
//! under a new name (field `name`), as the new job's first draft. The version copied is
//! left as it is; a name that is taken or invalid is refused next to the field.

use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::Response;
use serde::Deserialize;

use super::versions::{VersionExtras, find, version_response};
use super::{read_version, to_job_page};
use crate::auth::role::Role;
use crate::core::intake::name_problem;
use crate::core::jobfile;
use crate::db::audit::{Action, Record};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::{JobId, VersionNo};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .post(
            "/jobs/{job}/versions/{version}/copy",
            Rule::Role(Role::Engineer),
            copy,
        )
        .form_page(
            "/jobs/{job}/versions/{version}/copy",
            Rule::Role(Role::Engineer),
            "/jobs/{job}/versions/{version}#copy-form",
        )
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct CopyInput {
    name: String,
}

async fn copy(
    State(state): State<AppState>,
    person: Person,
    job: JobId,
    version: VersionNo,
    Form(input): Form<CopyInput>,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let name = input.name.trim().to_string();
    let problem = match name_problem(&name) {
        _ if name.is_empty() => Some("give the new job a name".to_string()),
        _ if state.db.job_named(&name).await?.is_some() => {
            Some(format!("there is already a job named '{name}'"))
        }
        problem => problem,
    };
    let refuse = |copy_error: String| {
        let extras = VersionExtras {
            copy_name: name.clone(),
            copy_error,
            ..VersionExtras::default()
        };
        version_response(
            &state,
            (&job, &version),
            extras,
            StatusCode::UNPROCESSABLE_ENTITY,
        )
    };
    if let Some(problem) = problem {
        return refuse(format!("name: {problem}")).await;
    }
    let (mut copied, _) = read_version(&row)?;
    let from = format!("{} version {}", copied.name, row.version);
    copied.name = name.clone();
    let audit = Record::new(&person.author(), Action::JobCreated, &name)
        .with(serde_json::json!({ "copied_from": from }));
    match state
        .db
        .create_job(&jobfile::write(&copied), &copied, &audit)
        .await?
    {
        Some(id) => Ok(to_job_page(id)),
        None => refuse(format!("name: there is already a job named '{name}'")).await,
    }
}
