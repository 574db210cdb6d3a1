//! `tandem robots token --cell N --actor ID`: makes a robot's new token, prints it once and
//! stores only its hash; the previous token stops working at the robot's next hello.
//! Exit codes: 0 printed, 1 no such cell or robot, 2 the database cannot be opened.

use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::Database;
use crate::auth::secret::{new_token, token_hash};
use crate::core::job::ActorKind;
use crate::db::Db;
use crate::db::audit::Author;

#[derive(Args, Debug)]
pub(super) struct RobotsArgs {
    #[command(flatten)]
    database: Database,
    #[command(subcommand)]
    command: RobotsCommand,
}

#[derive(Subcommand, Debug)]
enum RobotsCommand {
    /// Make a new token for a robot of a cell (the old one stops working).
    Token {
        #[arg(long)]
        cell: i64,
        /// The robot's actor id, as the cell's jobs name it.
        #[arg(long)]
        actor: String,
    },
}

pub(super) fn run(args: &RobotsArgs) -> ExitCode {
    super::with_db(&args.database, |db, _| async move {
        robots(&db, &args.command).await
    })
}

async fn robots(db: &Db, command: &RobotsCommand) -> Result<String, String> {
    let RobotsCommand::Token { cell, actor } = command;
    let name = cell_name(db, *cell).await?;
    let token = new_token();
    let set = db
        .set_robot_token(*cell, actor, &token_hash(&token), &Author::command_line())
        .await
        .map_err(|e| e.to_string())?;
    if !set {
        let robots: Vec<String> = db
            .cell_actors(*cell)
            .await
            .map_err(|e| e.to_string())?
            .into_iter()
            .filter(|a| a.kind == ActorKind::Robot)
            .map(|a| a.actor)
            .collect();
        return Err(format!(
            "{name} has no robot '{actor}'; its robots: {}",
            if robots.is_empty() {
                "none".to_string()
            } else {
                robots.join(", ")
            }
        ));
    }
    Ok(format!(
        "New token for robot '{actor}' of {name} (shown only now; the previous one no longer works):\n{token}\nGive it to the robot driver, e.g. `tandem panda --cell {cell} --actor {actor} --token {token}` or TANDEM_ROBOT_TOKEN.\n"
    ))
}

/// The name of a cell, or a message that there is none.
pub(super) async fn cell_name(db: &Db, cell: i64) -> Result<String, String> {
    let cells = db.cells().await.map_err(|e| e.to_string())?;
    cells
        .into_iter()
        .find(|c| c.id == cell)
        .map(|c| c.name)
        .ok_or_else(|| format!("--cell: there is no cell {cell}"))
}
