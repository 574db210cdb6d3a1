//! `tandem stations enrol --cell N`: prints a one-time link that makes the browser opening
//! it a station of cell N (docs/security.md). The link holds a random code, stored hashed,
//! valid for minutes and for one device. Exit codes: 0 printed, 1 no such cell, 2 the
//! database cannot be opened.

use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::Database;
use crate::auth::secret::{new_token, token_hash};
use crate::db::audit::Author;
use crate::db::{Db, now_ms};
use crate::settings::Settings;

#[derive(Args, Debug)]
pub(super) struct StationsArgs {
    #[command(flatten)]
    database: Database,
    #[command(subcommand)]
    command: StationsCommand,
}

#[derive(Subcommand, Debug)]
enum StationsCommand {
    /// Print a one-time link that enrols the browser opening it as the cell's station.
    Enrol {
        /// The cell.
        #[arg(long)]
        cell: i64,
        /// The server's address as the station's browser reaches it (default: the setting
        /// `access.public_url`, else http:// and `bind`).
        #[arg(long)]
        url: Option<String>,
        /// How long the link is valid (default: the setting `access.enrolment_link_min`).
        #[arg(long)]
        minutes: Option<u32>,
    },
}

pub(super) fn run(args: &StationsArgs) -> ExitCode {
    super::with_db(&args.database, |db, settings| async move {
        stations(&db, &settings, &args.command).await
    })
}

async fn stations(
    db: &Db,
    settings: &Settings,
    command: &StationsCommand,
) -> Result<String, String> {
    let StationsCommand::Enrol { cell, url, minutes } = command;
    let name = super::robots::cell_name(db, *cell).await?;
    let default_minutes = settings.access.enrolment_link.as_secs() / 60;
    let minutes = minutes.map_or(default_minutes, u64::from);
    if minutes == 0 {
        return Err("--minutes: a link must be valid for at least a minute".into());
    }
    let url = match (url, &settings.access.public_url) {
        (Some(url), _) => url.clone(),
        (None, Some(public)) => public.to_string(),
        (None, None) => format!("http://{}", settings.bind),
    };
    let code = new_token();
    let expires = now_ms() + i64::try_from(minutes).unwrap_or(i64::MAX / 120_000) * 60_000;
    db.create_enrolment(*cell, &token_hash(&code), expires, &Author::command_line())
        .await
        .map_err(|e| e.to_string())?;
    Ok(format!(
        "Open this link on the device that is to be {name}'s station, within {minutes} minutes; it works once:\n{}/stations/enrol/{code}\n",
        url.trim_end_matches('/')
    ))
}
