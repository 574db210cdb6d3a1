//! The demo on an empty database: the example jobs (released), "Cell 1" offering them
//! with an operator slot and a Panda, a novice (level 1) and an expert (level 2).

use super::Db;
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

impl Db {
    /// Seeds the demo when the database has no cell yet; returns whether it did.
    pub async fn seed_demo_if_empty(&self) -> Result<bool, sqlx::Error> {
        if !self.cells().await?.is_empty() {
            return Ok(false);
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
        self.add_cell_actor(cell, "operator", ActorKind::Human, "Operator station")
            .await?;
        self.add_cell_actor(cell, "panda", ActorKind::Robot, "Franka Panda")
            .await?;
        let offered: Vec<i64> = self.jobs().await?.iter().map(|j| j.id).collect();
        self.set_offered_jobs(cell, &offered).await?;
        let novice = self.add_operator("Nora Novice").await?;
        let expert = self.add_operator("Erik Expert").await?;
        for job in self.jobs().await? {
            self.set_level(novice, job.id, 1).await?;
            self.set_level(expert, job.id, 2).await?;
        }
        Ok(true)
    }
}
