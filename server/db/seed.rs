//! The demo on an empty database: the example jobs (released), "Cell 1" offering them
//! with an operator slot and a Panda (a demo cell, where a robot without a token may
//! connect), and its people: an admin, an engineer and a supervisor with random passwords,
//! and a novice (level 1) and an expert (level 2) operator with random badges and PINs.
//! Nothing ships a known password: what the seed made is printed once, in the server's log.
//! A database where someone already made an account is no demo: it is not seeded.

use super::Db;
use super::audit::Author;
use crate::auth::new_account::AccountFields;
use crate::auth::secret::random_text;
use crate::core::job::ActorKind;
use crate::core::jobfile;

const EXAMPLES: [(&str, &str); 4] = [
    (
        "connector-box.toml",
        include_str!("../../examples/connector-box.toml"),
    ),
    (
        "connector-box-x2.toml",
        include_str!("../../examples/connector-box-x2.toml"),
    ),
    (
        "connector-box-x2-manual.toml",
        include_str!("../../examples/connector-box-x2-manual.toml"),
    ),
    (
        "gearbox-cover.toml",
        include_str!("../../examples/gearbox-cover.toml"),
    ),
];

/// The demo's people who sign in with a password: name, role.
const STAFF: [(&str, &str); 3] = [
    ("Ada Admin", "admin"),
    ("Emil Engineer", "engineer"),
    ("Sara Supervisor", "supervisor"),
];

/// The demo's operators: name, level on every job.
const OPERATORS: [(&str, u32); 2] = [("Nora Novice", 1), ("Erik Expert", 2)];

/// How a demo account signs in, for the log at first start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DemoAccount {
    pub name: String,
    pub role: String,
    pub password: Option<String>,
    pub badge: Option<String>,
    pub pin: Option<String>,
}

impl std::fmt::Display for DemoAccount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.name, self.role)?;
        if let Some(password) = &self.password {
            write!(f, ": password {password}")?;
        }
        if let (Some(badge), Some(pin)) = (&self.badge, &self.pin) {
            write!(f, ": badge {badge}, PIN {pin}")?;
        }
        Ok(())
    }
}

/// A password a person can type from the log: four groups of four, about 82 bits.
fn demo_password() -> String {
    let text = random_text(16, b"abcdefghijkmnpqrstuvwxyz23456789");
    let groups: Vec<&str> = (0..4).map(|i| &text[i * 4..i * 4 + 4]).collect();
    groups.join("-")
}

#[derive(Debug, thiserror::Error)]
pub enum SeedError {
    #[error(transparent)]
    Database(#[from] sqlx::Error),
    #[error("a demo account cannot be made: {0}")]
    Account(String),
}

impl Db {
    /// Seeds the demo when the database has neither a cell nor an account yet; returns the
    /// accounts it made with their credentials (empty when it seeded nothing).
    pub async fn seed_demo_if_empty(&self) -> Result<Vec<DemoAccount>, SeedError> {
        if !self.cells().await?.is_empty() || !self.accounts().await?.is_empty() {
            return Ok(Vec::new());
        }
        for (name, source) in EXAMPLES {
            match jobfile::read(source) {
                Ok(job) => {
                    self.save_job(source, &job).await?;
                }
                Err(problems) => {
                    tracing::error!(file = name, ?problems, "an example job is not valid");
                }
            }
        }
        let cell = self.add_cell("Cell 1").await?;
        self.mark_demo_cell(cell).await?;
        self.add_cell_actor(cell, "operator", ActorKind::Human, "Operator station")
            .await?;
        self.add_cell_actor(cell, "panda", ActorKind::Robot, "Franka Panda")
            .await?;
        let offered: Vec<i64> = self.jobs().await?.iter().map(|j| j.id).collect();
        self.set_offered_jobs(cell, &offered).await?;
        let mut made = Vec::new();
        for (name, role) in STAFF {
            made.push(DemoAccount {
                name: name.to_string(),
                role: role.to_string(),
                password: Some(demo_password()),
                badge: None,
                pin: None,
            });
        }
        let mut pins: Vec<String> = Vec::new();
        for (name, _) in OPERATORS {
            let mut pin = random_text(6, b"0123456789");
            while pins.contains(&pin) {
                pin = random_text(6, b"0123456789");
            }
            pins.push(pin.clone());
            made.push(DemoAccount {
                name: name.to_string(),
                role: "operator".to_string(),
                password: None,
                badge: Some(random_text(10, b"0123456789")),
                pin: Some(pin),
            });
        }
        let key = self.sign_in_key().await?;
        for account in &made {
            let fields = AccountFields {
                name: account.name.clone(),
                roles: vec![account.role.clone()],
                password: account.password.clone(),
                badge: account.badge.clone(),
                pin: account.pin.clone(),
            };
            let new = fields
                .read(&key)
                .await
                .map_err(|p| SeedError::Account(p.join("; ")))?;
            self.add_account(&new, &Author::server())
                .await
                .map_err(|e| SeedError::Account(e.to_string()))?;
        }
        for (name, level) in OPERATORS {
            let operator = self
                .account_named(name)
                .await?
                .and_then(|(a, _)| a.operator)
                .ok_or_else(|| SeedError::Account(format!("{name} has no operator profile")))?;
            for job in self.jobs().await? {
                self.set_level(operator, job.id, level).await?;
            }
        }
        Ok(made)
    }
}
