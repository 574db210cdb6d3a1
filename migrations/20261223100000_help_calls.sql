-- Calls for help from a station (docs/floor.md): raised by the operator signed in there,
-- acknowledged by a supervisor ("help is coming") and resolved. A cell has at most one call
-- not yet resolved. The three times are what /shifts counts response times from.
CREATE TABLE help_calls (
    id INTEGER PRIMARY KEY,
    cell_id INTEGER NOT NULL REFERENCES cells(id),
    -- The cell's run when the call was raised, if it had one going.
    run_id INTEGER REFERENCES runs(id),
    reason TEXT NOT NULL CHECK (reason IN ('material', 'quality', 'robot', 'safety', 'other')),
    note TEXT,
    raised_at INTEGER NOT NULL,
    -- The operator's name as the station showed it.
    raised_by TEXT NOT NULL,
    acknowledged_at INTEGER,
    -- The supervisor's account name.
    acknowledged_by TEXT,
    resolved_at INTEGER,
    resolved_by TEXT,
    CHECK (acknowledged_at IS NULL OR acknowledged_at >= raised_at),
    CHECK (resolved_at IS NULL OR resolved_at >= raised_at)
);

CREATE UNIQUE INDEX help_calls_open ON help_calls (cell_id) WHERE resolved_at IS NULL;
CREATE INDEX help_calls_raised ON help_calls (raised_at);
