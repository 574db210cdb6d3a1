//! `tandem users add|list|disable|enable|password`: accounts from the command line, for
//! first start (an empty database gets its first admin without a browser) and for
//! operations. Passwords are read from standard input, never from an argument that `ps`
//! would show. Exit codes: 0 done, 1 bad input (named), 2 the database cannot be opened.

use std::io::BufRead;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::Database;
use crate::auth::credentials::{Password, hash_password};
use crate::auth::new_account::AccountFields;
use crate::auth::role::Role;
use crate::db::Db;
use crate::db::accounts::{Account, AccountError};
use crate::db::audit::Author;

#[derive(Args, Debug)]
pub(super) struct UsersArgs {
    #[command(flatten)]
    database: Database,
    #[command(subcommand)]
    command: UsersCommand,
}

#[derive(Subcommand, Debug)]
enum UsersCommand {
    /// Add an account.
    Add {
        /// The name the person signs in with.
        name: String,
        /// operator, engineer, supervisor or admin (repeat for several).
        #[arg(long = "role", value_name = "ROLE", required = true, value_parser = Role::parse)]
        roles: Vec<Role>,
        /// Read the password from the first line of standard input.
        #[arg(long)]
        password_stdin: bool,
        /// An operator's badge, as the scanner types it.
        #[arg(long)]
        badge: Option<String>,
        /// An operator's PIN (4 to 12 digits).
        #[arg(long)]
        pin: Option<String>,
    },
    /// List every account with its roles and how it signs in.
    List,
    /// Disable an account: it can no longer sign in, and its sessions end at once.
    Disable { name: String },
    /// Enable a disabled account again.
    Enable { name: String },
    /// Set a new password (read from standard input); the account's sessions end.
    Password {
        name: String,
        /// Read the password from the first line of standard input.
        #[arg(long, required = true)]
        password_stdin: bool,
    },
}

pub(super) fn run(args: &UsersArgs) -> ExitCode {
    super::with_db(&args.database, |db, _| async move {
        users(&db, &args.command).await
    })
}

async fn users(db: &Db, command: &UsersCommand) -> Result<String, String> {
    match command {
        UsersCommand::Add {
            name,
            roles,
            password_stdin,
            badge,
            pin,
        } => {
            let password = if *password_stdin {
                Some(read_password()?)
            } else {
                None
            };
            let fields = AccountFields {
                name: name.clone(),
                roles: roles.iter().map(|r| r.name().to_string()).collect(),
                password,
                badge: badge.clone(),
                pin: pin.clone(),
            };
            let key = db.sign_in_key().await.map_err(|e| e.to_string())?;
            let new = fields.read(&key).await.map_err(|p| p.join("\n"))?;
            let id = db
                .add_account(&new, &Author::command_line())
                .await
                .map_err(|e| e.to_string())?;
            let account = db.account(id).await.map_err(|e| e.to_string())?;
            let mut out = format!("added {}\n", account.as_ref().map(line).unwrap_or_default());
            let signs_in_by_password = roles.iter().any(|r| *r != Role::Operator);
            if signs_in_by_password && !*password_stdin {
                out += &format!(
                    "'{name}' has no password yet: set one with `tandem users password '{name}' --password-stdin`\n"
                );
            }
            Ok(out)
        }
        UsersCommand::List => {
            let accounts = db.accounts().await.map_err(|e| e.to_string())?;
            if accounts.is_empty() {
                return Ok("no accounts yet: add the first admin with `tandem users add NAME --role admin --password-stdin`\n".into());
            }
            Ok(accounts.iter().map(|a| line(a) + "\n").collect())
        }
        UsersCommand::Disable { name } => {
            let account = named(db, name).await?;
            db.set_disabled(account.id, true, &Author::command_line())
                .await
                .map_err(|e| e.to_string())?;
            Ok(format!(
                "disabled '{}': its sessions have ended\n",
                account.name
            ))
        }
        UsersCommand::Enable { name } => {
            let account = named(db, name).await?;
            db.set_disabled(account.id, false, &Author::command_line())
                .await
                .map_err(|e| e.to_string())?;
            Ok(format!("enabled '{}'\n", account.name))
        }
        UsersCommand::Password { name, .. } => {
            let account = named(db, name).await?;
            let password = Password::parse(&read_password()?)?;
            let hash = hash_password(&password).await.map_err(|e| e.to_string())?;
            db.set_password(account.id, &hash, None, &Author::command_line())
                .await
                .map_err(|e| e.to_string())?;
            Ok(format!(
                "set a new password for '{}': its sessions have ended\n",
                account.name
            ))
        }
    }
}

async fn named(db: &Db, name: &str) -> Result<Account, String> {
    db.account_named(name)
        .await
        .map_err(|e| e.to_string())?
        .map(|(a, _)| a)
        .ok_or_else(|| AccountError::NoSuchName(name.to_string()).to_string())
}

/// "Nora Novice: operator; signs in by badge, PIN" and so on.
fn line(account: &Account) -> String {
    let mut by = Vec::new();
    if account.has_password {
        by.push("password");
    }
    if account.has_badge {
        by.push("badge");
    }
    if account.has_pin {
        by.push("PIN");
    }
    let by = if by.is_empty() {
        "cannot sign in yet".to_string()
    } else {
        format!("signs in by {}", by.join(", "))
    };
    let disabled = if account.disabled { " (disabled)" } else { "" };
    format!(
        "{}: {}; {by}{disabled}",
        account.name,
        account.roles.names()
    )
}

/// The first line of standard input, without its line end.
fn read_password() -> Result<String, String> {
    let mut line = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut line)
        .map_err(|e| format!("password: cannot read standard input: {e}"))?;
    let password = line.trim_end_matches(['\n', '\r']).to_string();
    Password::parse(&password)?;
    Ok(password)
}
