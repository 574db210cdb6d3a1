//! The completion logs as pages: `/runs` (every run newest first, filtered, paginated, each
//! with its figures) and `/runs/{id}` (the Gantt timeline, the metrics with their values,
//! the task executions and the full event log).

use askama::Template;
use axum::Form;
use axum::extract::{Query, State};
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use super::listing::{self, FilterParams, Filters, PAGE_SIZE, RunSummary};
use super::{percent, seconds};
use crate::auth::role::Role;
use crate::cell::Command;
use crate::core::status::RunStatus;
use crate::db::audit::{Action, Record};
use crate::db::states::ExecutionOutcome;
use crate::export::{self, Markup};
use crate::floor::clock::PlantClock;
use crate::review::history::{self, RunReview};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::RunId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/runs", Rule::Role(Role::Supervisor), runs)
        .get("/runs/{run}", Rule::Role(Role::Supervisor), run)
        .post("/runs/{run}/abort", Rule::Role(Role::Supervisor), abort)
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct AbortForm {
    reason: String,
    /// `board`: the form was sent from the board, which it goes back to.
    back: String,
}

/// Where a supervisor's decision on a run goes back to: the board it came from, or the
/// run's page.
pub(crate) fn back_to(run: i64, back: &str) -> Redirect {
    if back == "board" {
        Redirect::to("/board")
    } else {
        Redirect::to(&format!("/runs/{run}"))
    }
}

/// The supervisor's abort (docs/scheduling.md, aborting: a run that needs the job reset):
/// by the signed-in account, with a reason, logged like the station's abort; the station
/// shows it at once.
#[tracing::instrument(skip_all)]
async fn abort(
    State(state): State<AppState>,
    person: Person,
    id: RunId,
    Form(form): Form<AbortForm>,
) -> Result<Response, WebError> {
    let review = find(&state, &id).await?;
    let reason = form.reason.trim();
    if reason.is_empty() {
        return Err(WebError::BadRequest("Say why the run is aborted.".into()));
    }
    let name = &person.0.name;
    let run = review.row.id;
    let open = review.status.is_open();
    let cell = state.cells.get(review.row.cell_id);
    let (true, Some(cell)) = (open, cell) else {
        return Err(WebError::BadRequest(format!(
            "Run {run} is {}; only a running or blocked run can be aborted.",
            review.status
        )));
    };
    let logged = format!("aborted by {name}: {reason}");
    cell.ask(|reply| Command::Abort {
        reason: logged,
        reply,
    })
    .await
    .map_err(|err| WebError::BadRequest(err.to_string()))?;
    // The abort is in the run's own log, committed by the cell; the trail's row follows it.
    let audit = Record::new(&person.author(), Action::RunAborted, format!("run {run}"))
        .with(serde_json::json!({ "run": run, "cell": review.row.cell_id, "reason": reason }));
    state.db.record(&audit).await?;
    Ok(back_to(run, &form.back).into_response())
}

pub(crate) struct Choice {
    pub value: String,
    pub label: String,
}

/// A run's line in the list, written out.
pub(crate) struct RunLine {
    pub s: RunSummary,
    pub makespan: String,
    pub h_idle: String,
    pub r_idle: String,
    pub c_act: String,
    pub f_del: String,
}

impl RunLine {
    fn of(review: &RunReview, clock: &PlantClock) -> RunLine {
        let s = RunSummary::of(review, clock);
        RunLine {
            makespan: seconds(s.makespan_s),
            h_idle: percent(s.h_idle),
            r_idle: percent(s.r_idle),
            c_act: percent(s.c_act),
            f_del: percent(s.f_del),
            s,
        }
    }
}

#[derive(Template)]
#[template(path = "runs.html")]
struct RunsPage {
    lines: Vec<RunLine>,
    total: i64,
    page: i64,
    pages: i64,
    filters: Filters,
    query: String,
    cells: Vec<Choice>,
    jobs: Vec<Choice>,
    operators: Vec<Choice>,
    outcomes: Vec<Choice>,
}

#[tracing::instrument(skip_all)]
async fn runs(
    State(state): State<AppState>,
    Query(params): Query<FilterParams>,
) -> Result<Html<String>, WebError> {
    let filters = Filters::parse(&state.clock, &params)?;
    let listing = listing::list(&state.db, &filters, false).await?;
    let choice = |value: i64, label: String| Choice {
        value: value.to_string(),
        label,
    };
    let cells = state.db.cells().await?;
    let jobs = state.db.jobs().await?;
    let operators = state.db.operators().await?;
    let page = RunsPage {
        lines: listing
            .runs
            .iter()
            .map(|r| RunLine::of(r, &state.clock))
            .collect(),
        total: listing.total,
        page: filters.page,
        pages: ((listing.total + PAGE_SIZE - 1) / PAGE_SIZE).max(1),
        query: filters.query_string(),
        cells: cells.into_iter().map(|c| choice(c.id, c.name)).collect(),
        jobs: jobs.into_iter().map(|j| choice(j.id, j.name)).collect(),
        operators: operators
            .into_iter()
            .map(|o| choice(o.id, o.name))
            .collect(),
        outcomes: RunStatus::ALL
            .into_iter()
            .map(|o| Choice {
                value: o.to_string(),
                label: o.to_string(),
            })
            .collect(),
        filters,
    };
    Ok(Html(page.render()?))
}

pub(crate) struct Metric {
    pub name: &'static str,
    pub value: String,
    pub meaning: &'static str,
}

pub(crate) struct ActorLine {
    pub actor: String,
    pub busy: String,
    pub idle: String,
    pub delay: String,
    pub f_del: String,
}

pub(crate) struct TaskLine {
    pub instruction_id: String,
    pub task: String,
    pub actor: String,
    pub ready: String,
    pub start: String,
    pub end: String,
    pub nominal: String,
    pub outcome: ExecutionOutcome,
    pub recovery: bool,
    pub detail: String,
}

pub(crate) struct EventLine {
    pub seq: i64,
    pub at: String,
    pub event: String,
}

#[derive(Template)]
#[template(path = "run.html")]
struct RunPage {
    line: RunLine,
    gantt: Markup,
    metrics: Vec<Metric>,
    actors: Vec<ActorLine>,
    tasks: Vec<TaskLine>,
    events: Vec<EventLine>,
}

/// The run `id` names, or a 404 naming it.
pub(crate) async fn find(state: &AppState, id: &RunId) -> Result<RunReview, WebError> {
    history::review(&state.db, id.0)
        .await?
        .ok_or_else(|| id.missing())
}

#[tracing::instrument(skip_all)]
async fn run(State(state): State<AppState>, id: RunId) -> Result<Html<String>, WebError> {
    let review = find(&state, &id).await?;
    let m = &review.fluency;
    let metrics = vec![
        Metric {
            name: "Makespan T",
            value: seconds(m.makespan),
            meaning: "first dispatch to the end of the last task",
        },
        Metric {
            name: "H-IDLE",
            value: percent(m.h_idle),
            meaning: "share of T with no human task active",
        },
        Metric {
            name: "R-IDLE",
            value: percent(m.r_idle),
            meaning: "share of T with no robot task active",
        },
        Metric {
            name: "C-ACT",
            value: percent(m.c_act),
            meaning: "share of T with a human and a robot task active together",
        },
        Metric {
            name: "F-DEL",
            value: percent(m.f_del),
            meaning: "time actors waited, ready, for another actor's task, over T",
        },
        Metric {
            name: "Tasks",
            value: m.tasks.to_string(),
            meaning: "task executions that ended",
        },
        Metric {
            name: "Failures",
            value: m.failures.to_string(),
            meaning: "executions that failed",
        },
        Metric {
            name: "Recovery paths",
            value: review.recoveries.to_string(),
            meaning: "paths inserted after failures",
        },
    ];
    let actors = m
        .per_actor
        .iter()
        .map(|(actor, a)| ActorLine {
            actor: actor.clone(),
            busy: seconds(a.busy),
            idle: seconds(a.idle),
            delay: seconds(a.delay),
            f_del: percent(a.f_del),
        })
        .collect();
    let tasks = review
        .tasks
        .iter()
        .map(|t| TaskLine {
            instruction_id: t.instruction_id.clone(),
            task: t.task.clone(),
            actor: t.actor.clone(),
            ready: format!("{:.1}", t.ready),
            start: format!("{:.1}", t.start),
            end: t.end.map_or_else(|| "—".to_string(), |e| format!("{e:.1}")),
            nominal: format!("{:.1}", t.nominal),
            outcome: t.outcome,
            recovery: t.recovery,
            detail: [t.error.map(|e| e.to_string()), t.note.clone()]
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .join(": "),
        })
        .collect();
    let start = review.row.started_at;
    let events = review
        .events
        .iter()
        .map(|e| EventLine {
            seq: e.seq,
            at: format!(
                "{} (+{:.1} s)",
                state.clock.moment(e.at),
                (e.at - start) as f64 / 1000.0
            ),
            event: e.event.clone(),
        })
        .collect();
    let page = RunPage {
        gantt: export::gantt(&review.actors, &review.executions(), 960.0),
        line: RunLine::of(&review, &state.clock),
        metrics,
        actors,
        tasks,
        events,
    };
    Ok(Html(page.render()?))
}
