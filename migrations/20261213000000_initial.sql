-- The task database: jobs (every saved version kept), cells and their actors, operators
-- and their levels per job, runs, the append-only event log of each run (from which every
-- run state can be rebuilt) and the task executions derived from it.

CREATE TABLE jobs (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE
);

CREATE TABLE job_versions (
    id INTEGER PRIMARY KEY,
    job_id INTEGER NOT NULL REFERENCES jobs(id),
    version INTEGER NOT NULL,
    -- The job file as saved; the job is read from it again when a run starts or replays.
    source TEXT NOT NULL,
    created_at INTEGER NOT NULL,
    UNIQUE (job_id, version)
);

CREATE TABLE tasks (
    job_version_id INTEGER NOT NULL REFERENCES job_versions(id),
    position INTEGER NOT NULL,
    task TEXT NOT NULL,
    description TEXT NOT NULL,
    instruction TEXT,
    image TEXT,
    actor TEXT NOT NULL,
    precedence TEXT NOT NULL,
    level INTEGER NOT NULL,
    duration REAL NOT NULL,
    is_final INTEGER NOT NULL,
    robot TEXT,
    PRIMARY KEY (job_version_id, task)
);

CREATE TABLE recovery_templates (
    job_version_id INTEGER NOT NULL REFERENCES job_versions(id),
    template TEXT NOT NULL,
    description TEXT NOT NULL,
    instruction TEXT,
    actor TEXT NOT NULL,
    duration REAL NOT NULL,
    robot TEXT,
    PRIMARY KEY (job_version_id, template)
);

CREATE TABLE cells (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL
);

CREATE TABLE cell_actors (
    cell_id INTEGER NOT NULL REFERENCES cells(id),
    actor TEXT NOT NULL,
    kind TEXT NOT NULL CHECK (kind IN ('human', 'robot')),
    name TEXT NOT NULL,
    PRIMARY KEY (cell_id, actor)
);

CREATE TABLE operators (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE
);

CREATE TABLE operator_levels (
    operator_id INTEGER NOT NULL REFERENCES operators(id),
    job_id INTEGER NOT NULL REFERENCES jobs(id),
    level INTEGER NOT NULL CHECK (level >= 1),
    PRIMARY KEY (operator_id, job_id)
);

CREATE TABLE runs (
    id INTEGER PRIMARY KEY,
    cell_id INTEGER NOT NULL REFERENCES cells(id),
    job_version_id INTEGER NOT NULL REFERENCES job_versions(id),
    operator_id INTEGER NOT NULL REFERENCES operators(id),
    level INTEGER NOT NULL,
    -- JSON array of the actor ids absent at the start.
    absent TEXT NOT NULL,
    started_at INTEGER NOT NULL,
    ended_at INTEGER,
    outcome TEXT NOT NULL CHECK (outcome IN ('open', 'finished', 'aborted')),
    reason TEXT
);

CREATE INDEX runs_open ON runs (cell_id, outcome);

CREATE TABLE run_events (
    run_id INTEGER NOT NULL REFERENCES runs(id),
    seq INTEGER NOT NULL,
    at INTEGER NOT NULL,
    -- The event as JSON, replayed through the core scheduler on restart.
    event TEXT NOT NULL,
    PRIMARY KEY (run_id, seq)
);

CREATE TABLE task_executions (
    id INTEGER PRIMARY KEY,
    run_id INTEGER NOT NULL REFERENCES runs(id),
    -- The instruction or goal id given to the actor: one execution per dispatch.
    instruction_id TEXT NOT NULL UNIQUE,
    task TEXT NOT NULL,
    actor TEXT NOT NULL,
    started_at INTEGER NOT NULL,
    ended_at INTEGER,
    outcome TEXT NOT NULL CHECK (outcome IN ('running', 'done', 'failed', 'cancelled')),
    error TEXT,
    note TEXT
);

CREATE INDEX task_executions_run ON task_executions (run_id);
