//! `/operators/{operator}`: an operator's history per job (runs, median cycle time, failures,
//! functional delay), their level over time as a small server-made SVG plot with the reason
//! of every change, and the supervisor's override form (`POST /operators/{operator}/override`),
//! which writes its audit row like the rule does. The operator list and the engineer's level
//! form are the workbench's, not this module's.

use askama::Template;
use axum::extract::{Form, State};
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use super::{percent, seconds};
use crate::auth::role::Role;
use crate::core::status::RunStatus;
use crate::db::audit::{Action, Record};
use crate::db::levels::{LevelChangeRow, NewLevelChange, RULE};
use crate::db::now_ms;
use crate::db::review::RunQuery;
use crate::export::Markup;
use crate::export::markup::{D1, Svg};
use crate::floor::clock::PlantClock;
use crate::review::history::{self, median};
use crate::review::levels::top_level;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::OperatorId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get(
            "/operators/{operator}",
            Rule::Role(Role::Supervisor),
            operator,
        )
        .post(
            "/operators/{operator}/override",
            Rule::Role(Role::Supervisor),
            override_level,
        )
}

pub(crate) struct ChangeLine {
    pub at: String,
    pub from: i64,
    pub to: i64,
    pub who: String,
    pub reason: String,
    pub runs: Vec<i64>,
}

pub(crate) struct JobHistory {
    pub job_id: i64,
    pub job: String,
    pub level: u32,
    pub top: u32,
    pub runs: usize,
    pub finished: usize,
    pub median_cycle: String,
    pub failures: usize,
    pub operator_failures: u32,
    pub median_f_del: String,
    pub plot: Markup,
    pub changes: Vec<ChangeLine>,
}

#[derive(Template)]
#[template(path = "operator.html")]
struct OperatorPage {
    id: i64,
    name: String,
    jobs: Vec<JobHistory>,
}

async fn operator(State(state): State<AppState>, id: OperatorId) -> Result<Html<String>, WebError> {
    let number = id.0;
    let person = state
        .db
        .operator(number)
        .await?
        .ok_or_else(|| id.missing())?;
    let changes = state.db.level_changes(number).await?;
    let mut jobs = Vec::new();
    for job in state.db.jobs().await? {
        let query = RunQuery {
            operator: Some(number),
            job: Some(job.id),
            ..RunQuery::default()
        };
        let mut reviews = Vec::new();
        for row in state.db.review_runs(&query, None).await? {
            reviews.push(history::review_row(&state.db, row).await?);
        }
        let mine: Vec<&LevelChangeRow> = changes.iter().filter(|c| c.job_id == job.id).collect();
        let level = state.db.level(number, job.id).await?;
        let top = top_level(&state.db, job.id).await?;
        let finished: Vec<_> = reviews
            .iter()
            .filter(|r| r.status == RunStatus::Finished)
            .collect();
        let mut cycles: Vec<f64> = finished.iter().map(|r| r.fluency.makespan).collect();
        let mut delays: Vec<f64> = finished.iter().map(|r| r.fluency.f_del).collect();
        let first = reviews.iter().map(|r| r.row.started_at).min();
        jobs.push(JobHistory {
            job_id: job.id,
            job: job.name,
            level,
            top,
            runs: reviews.len(),
            finished: finished.len(),
            median_cycle: median(&mut cycles).map_or_else(|| "—".to_string(), seconds),
            failures: reviews.iter().map(|r| r.fluency.failures).sum(),
            operator_failures: reviews
                .iter()
                .filter_map(|r| r.record())
                .map(|r| r.operator_failures)
                .sum(),
            median_f_del: median(&mut delays).map_or_else(|| "—".to_string(), percent),
            plot: level_plot(&state.clock, &mine, level, top, first, now_ms()),
            changes: mine
                .iter()
                .map(|c| ChangeLine {
                    at: state.clock.moment(c.at),
                    from: c.old_level,
                    to: c.new_level,
                    who: c.who.clone(),
                    reason: c.reason.clone(),
                    runs: evidence_runs(&c.evidence),
                })
                .collect(),
        });
    }
    let page = OperatorPage {
        id: person.id,
        name: person.name,
        jobs,
    };
    Ok(Html(page.render()?))
}

fn evidence_runs(evidence: &str) -> Vec<i64> {
    serde_json::from_str::<serde_json::Value>(evidence)
        .ok()
        .and_then(|v| v.get("runs").cloned())
        .and_then(|runs| serde_json::from_value(runs).ok())
        .unwrap_or_default()
}

/// The level over time as a step line: from the first run (or change) to now, a dot at
/// each change with its reason as a tooltip.
pub(crate) fn level_plot(
    clock: &PlantClock,
    changes: &[&LevelChangeRow],
    level: u32,
    top: u32,
    first_run: Option<i64>,
    now: i64,
) -> Markup {
    let (w, h, left, pad) = (420.0, 110.0, 34.0, 14.0);
    let start = changes
        .first()
        .map(|c| c.at)
        .into_iter()
        .chain(first_run)
        .min()
        .unwrap_or(now);
    let span = (now - start).max(1) as f64;
    let top = top.max(level).max(2) as f64;
    let x = |t: i64| left + (t - start) as f64 / span * (w - left - pad);
    let y = |l: f64| pad + (top - l) / (top - 1.0).max(1.0) * (h - 2.0 * pad - 12.0);
    let initial = changes.first().map_or(i64::from(level), |c| c.old_level) as f64;
    let mut svg = Svg::new(
        w,
        h,
        &[
            ("class", &"level-plot"),
            ("font-family", &"sans-serif"),
            ("font-size", &11),
        ],
    );
    for l in 1..=top as u32 {
        let ly = D1(y(f64::from(l)));
        svg.element(
            "text",
            &[
                ("x", &4),
                ("y", &D1(y(f64::from(l)) + 4.0)),
                ("fill", &"#666"),
            ],
            format_args!("L{l}"),
        );
        svg.leaf(
            "line",
            &[
                ("x1", &left),
                ("x2", &D1(w - pad)),
                ("y1", &ly),
                ("y2", &ly),
                ("stroke", &"#eee"),
            ],
        );
    }
    let mut points = vec![(x(start), y(initial))];
    let mut current = initial;
    for c in changes {
        let (cx, to) = (x(c.at), c.new_level as f64);
        points.push((cx, y(current)));
        points.push((cx, y(to)));
        current = to;
    }
    points.push((x(now), y(current)));
    let line: Vec<String> = points
        .iter()
        .map(|(px, py)| format!("{px:.1},{py:.1}"))
        .collect();
    svg.leaf(
        "polyline",
        &[
            ("fill", &"none"),
            ("stroke", &"#333"),
            ("stroke-width", &2),
            ("points", &line.join(" ")),
        ],
    );
    for c in changes {
        let colour = if c.who == RULE { "#0a6" } else { "#c60" };
        svg.open(
            "circle",
            &[
                ("class", &"change"),
                ("cx", &D1(x(c.at))),
                ("cy", &D1(y(c.new_level as f64))),
                ("r", &4),
                ("fill", &colour),
            ],
        );
        svg.element(
            "title",
            &[],
            format_args!(
                "{}: {} → {} by {}: {}",
                clock.moment(c.at),
                c.old_level,
                c.new_level,
                c.who,
                c.reason
            ),
        );
        svg.close();
    }
    svg.element(
        "text",
        &[("x", &left), ("y", &D1(h - 4.0)), ("fill", &"#666")],
        clock.day(start),
    );
    svg.element(
        "text",
        &[
            ("x", &D1(w - pad)),
            ("y", &D1(h - 4.0)),
            ("fill", &"#666"),
            ("text-anchor", &"end"),
        ],
        "now",
    );
    svg.finish()
}

#[derive(Debug, Deserialize)]
pub(crate) struct OverrideForm {
    pub job: String,
    pub level: String,
    pub reason: String,
}

/// A supervisor's override, signed by the account that makes it.
async fn override_level(
    State(state): State<AppState>,
    person: Person,
    id: OperatorId,
    Form(form): Form<OverrideForm>,
) -> Result<Response, WebError> {
    let operator = id.0;
    state
        .db
        .operator(operator)
        .await?
        .ok_or_else(|| id.missing())?;
    let job = form
        .job
        .trim()
        .parse::<i64>()
        .map_err(|_| WebError::BadRequest(format!("There is no job '{}'.", form.job)))?;
    if state.db.job(job).await?.is_none() {
        return Err(WebError::BadRequest(format!("There is no job '{job}'.")));
    }
    let top = top_level(&state.db, job).await?;
    let level = form
        .level
        .trim()
        .parse::<u32>()
        .ok()
        .filter(|l| (1..=top).contains(l))
        .ok_or_else(|| {
            WebError::BadRequest(format!(
                "The level must be a number from 1 to {top}, not '{}'.",
                form.level
            ))
        })?;
    let reason = form.reason.trim();
    if reason.is_empty() {
        return Err(WebError::BadRequest(
            "Say why the level is changed.".to_string(),
        ));
    }
    let name = person.0.name.as_str();
    let from = state.db.level(operator, job).await?;
    let profile = state
        .db
        .operator(operator)
        .await?
        .map(|o| o.name)
        .unwrap_or_default();
    let audit =
        Record::new(&person.author(), Action::LevelOverridden, profile).with(serde_json::json!({
            "operator": operator,
            "job": job,
            "from": from,
            "to": level,
            "reason": reason,
        }));
    state
        .db
        .change_level(
            &NewLevelChange {
                operator,
                job,
                from,
                to: level,
                reason: reason.to_string(),
                evidence: serde_json::json!({ "runs": [], "override": true }).to_string(),
                who: name.to_string(),
                at: now_ms(),
            },
            Some(&audit),
        )
        .await?;
    state.cells.level_set(operator, job, level).await;
    tracing::info!(
        operator,
        job,
        from,
        to = level,
        who = name,
        "level overridden"
    );
    Ok(Redirect::to(&format!("/operators/{operator}")).into_response())
}
