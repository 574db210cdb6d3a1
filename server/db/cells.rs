//! Cells, their actors, operators and their expertise level per job.

use sqlx::FromRow;

use super::Db;
use crate::core::job::ActorKind;
use crate::core::policy::Policy;

#[derive(Debug, Clone, FromRow)]
pub struct CellRow {
    pub id: i64,
    pub name: String,
    /// A demo cell: a robot never given a token may connect.
    pub demo: bool,
    pub policy: Policy,
}

#[derive(Debug, Clone, FromRow)]
pub struct CellActorRow {
    pub actor: String,
    pub kind: ActorKind,
    pub name: String,
}

#[derive(Debug, Clone, FromRow)]
pub struct OperatorRow {
    pub id: i64,
    pub name: String,
}

impl Db {
    pub async fn cells(&self) -> Result<Vec<CellRow>, sqlx::Error> {
        sqlx::query_as("SELECT id, name, demo, policy FROM cells ORDER BY id")
            .fetch_all(&self.pool)
            .await
    }

    pub async fn cell(&self, id: i64) -> Result<Option<CellRow>, sqlx::Error> {
        sqlx::query_as("SELECT id, name, demo, policy FROM cells WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn add_cell(&self, name: &str) -> Result<i64, sqlx::Error> {
        let (id,): (i64,) = sqlx::query_as("INSERT INTO cells (name) VALUES (?) RETURNING id")
            .bind(name)
            .fetch_one(&self.pool)
            .await?;
        Ok(id)
    }

    pub async fn add_cell_actor(
        &self,
        cell: i64,
        actor: &str,
        kind: ActorKind,
        name: &str,
    ) -> Result<(), sqlx::Error> {
        sqlx::query("INSERT INTO cell_actors (cell_id, actor, kind, name) VALUES (?, ?, ?, ?)")
            .bind(cell)
            .bind(actor)
            .bind(kind)
            .bind(name)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    pub async fn cell_actors(&self, cell: i64) -> Result<Vec<CellActorRow>, sqlx::Error> {
        sqlx::query_as("SELECT actor, kind, name FROM cell_actors WHERE cell_id = ? ORDER BY actor")
            .bind(cell)
            .fetch_all(&self.pool)
            .await
    }

    /// Keeps the skills robot `actor` of `cell` said it has in its hello.
    pub async fn set_robot_skills(
        &self,
        cell: i64,
        actor: &str,
        skills: &[String],
    ) -> Result<(), sqlx::Error> {
        let skills = serde_json::to_string(skills).unwrap_or_else(|_| "[]".into());
        sqlx::query("UPDATE cell_actors SET skills = ? WHERE cell_id = ? AND actor = ?")
            .bind(skills)
            .bind(cell)
            .bind(actor)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Every robot called `actor` that has said its skills: (its cell's name, the skills).
    pub async fn robot_skills(
        &self,
        actor: &str,
    ) -> Result<Vec<(String, Vec<String>)>, sqlx::Error> {
        let rows: Vec<(String, String)> = sqlx::query_as(
            "SELECT c.name, a.skills FROM cell_actors a JOIN cells c ON c.id = a.cell_id
             WHERE a.actor = ? AND a.kind = 'robot' AND a.skills IS NOT NULL ORDER BY c.id",
        )
        .bind(actor)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .into_iter()
            .map(|(cell, skills)| (cell, serde_json::from_str(&skills).unwrap_or_default()))
            .collect())
    }

    pub async fn operators(&self) -> Result<Vec<OperatorRow>, sqlx::Error> {
        sqlx::query_as("SELECT id, name FROM operators ORDER BY id")
            .fetch_all(&self.pool)
            .await
    }

    pub async fn operator(&self, id: i64) -> Result<Option<OperatorRow>, sqlx::Error> {
        sqlx::query_as("SELECT id, name FROM operators WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn operator_named(&self, name: &str) -> Result<Option<OperatorRow>, sqlx::Error> {
        sqlx::query_as("SELECT id, name FROM operators WHERE name = ?")
            .bind(name)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn set_level(&self, operator: i64, job: i64, level: u32) -> Result<(), sqlx::Error> {
        sqlx::query(
            "INSERT INTO operator_levels (operator_id, job_id, level) VALUES (?, ?, ?)
             ON CONFLICT (operator_id, job_id) DO UPDATE SET level = excluded.level",
        )
        .bind(operator)
        .bind(job)
        .bind(i64::from(level))
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    /// The operator's level for a job; 1 when none is recorded.
    pub async fn level(&self, operator: i64, job: i64) -> Result<u32, sqlx::Error> {
        let row: Option<(i64,)> = sqlx::query_as(
            "SELECT level FROM operator_levels WHERE operator_id = ? AND job_id = ?",
        )
        .bind(operator)
        .bind(job)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.map_or(1, |(level,)| u32::try_from(level).unwrap_or(1).max(1)))
    }
}
