-- Who may do what (docs/security.md): accounts with roles, their sign-in sessions, the
-- operators' badges and PINs, enrolled stations, robot credentials, per-account API tokens
-- and the audit trail. Secrets are never stored in plain text: passwords as Argon2 hashes,
-- random tokens as their SHA-256, badges and PINs as HMAC-SHA256 under a server secret.

CREATE TABLE accounts (
    id INTEGER PRIMARY KEY,
    -- The name a person signs in with; two names differing only in case are one name.
    name TEXT NOT NULL UNIQUE COLLATE NOCASE,
    -- Argon2 PHC string; NULL for an account that signs in by badge or PIN only.
    password_hash TEXT,
    created_at INTEGER NOT NULL,
    -- Set when an admin disables the account: it can no longer sign in, and its sessions,
    -- station sign-ins and API tokens stop working at once.
    disabled_at INTEGER
);

CREATE TABLE account_roles (
    account_id INTEGER NOT NULL REFERENCES accounts(id),
    role TEXT NOT NULL CHECK (role IN ('operator', 'engineer', 'supervisor', 'admin')),
    PRIMARY KEY (account_id, role)
);

-- What an operator types at a station to sign in: a badge (a scanner's input) or a PIN, as
-- HMAC-SHA256 under the server's secret. One index over both kinds, so a typed value
-- names one operator whatever it is.
CREATE TABLE sign_in_codes (
    code_hash BLOB NOT NULL PRIMARY KEY,
    account_id INTEGER NOT NULL REFERENCES accounts(id),
    kind TEXT NOT NULL CHECK (kind IN ('badge', 'pin')),
    set_at INTEGER NOT NULL,
    UNIQUE (account_id, kind)
);

-- Secrets the server makes for itself at first start (the key of the badge and PIN hashes).
CREATE TABLE server_secrets (
    name TEXT NOT NULL PRIMARY KEY,
    value BLOB NOT NULL
);

-- An enrolled station: a device credential (a random token in its cookie, hashed here),
-- not a person's session. Revoking deletes the row.
CREATE TABLE stations (
    id INTEGER PRIMARY KEY,
    cell_id INTEGER NOT NULL REFERENCES cells(id),
    token_hash BLOB NOT NULL UNIQUE,
    created_at INTEGER NOT NULL,
    -- Who enrolled it: an account's name, or 'command line'.
    enrolled_by TEXT NOT NULL,
    last_seen_at INTEGER
);

CREATE INDEX stations_cell ON stations (cell_id);

-- A signed-in browser: the cookie holds a random token, this table its SHA-256. A session
-- made at a station (an operator's badge or PIN sign-in) names the station and works only
-- there; it is ended with the station's shorter idle time.
CREATE TABLE sessions (
    token_hash BLOB NOT NULL PRIMARY KEY,
    account_id INTEGER NOT NULL REFERENCES accounts(id),
    station_id INTEGER REFERENCES stations(id) ON DELETE CASCADE,
    created_at INTEGER NOT NULL,
    last_seen_at INTEGER NOT NULL
);

CREATE INDEX sessions_account ON sessions (account_id);

-- A one-time link that enrols the browser opening it (`tandem stations enrol`).
CREATE TABLE station_enrolments (
    code_hash BLOB NOT NULL PRIMARY KEY,
    cell_id INTEGER NOT NULL REFERENCES cells(id),
    created_at INTEGER NOT NULL,
    expires_at INTEGER NOT NULL,
    enrolled_by TEXT NOT NULL
);

-- Robot credentials: the SHA-256 of a random token and when it was made. The plain
-- `token` column of before is moved into these at start, by the server, once (SQLite has
-- no SHA-256), and emptied.
ALTER TABLE cell_actors ADD COLUMN token_hash BLOB;
ALTER TABLE cell_actors ADD COLUMN token_set_at INTEGER;

-- A demo cell lets a robot that was never given a token connect without one. Only the
-- demo seed marks a cell so.
ALTER TABLE cells ADD COLUMN demo INTEGER NOT NULL DEFAULT 0;

-- Read-only API tokens of an account, for a MES or a script: they open /api/ and nothing
-- else.
CREATE TABLE api_tokens (
    id INTEGER PRIMARY KEY,
    account_id INTEGER NOT NULL REFERENCES accounts(id),
    label TEXT NOT NULL,
    token_hash BLOB NOT NULL UNIQUE,
    created_at INTEGER NOT NULL,
    last_used_at INTEGER
);

-- Every change made by a person, written in the transaction of the change it records.
CREATE TABLE audit (
    id INTEGER PRIMARY KEY,
    at INTEGER NOT NULL,
    -- NULL for the command line and the server itself; the name is kept as it was then.
    account_id INTEGER REFERENCES accounts(id),
    account_name TEXT NOT NULL,
    action TEXT NOT NULL,
    subject TEXT NOT NULL,
    -- JSON object.
    details TEXT NOT NULL DEFAULT '{}'
);

CREATE INDEX audit_at ON audit (at);
CREATE INDEX audit_account ON audit (account_id, at);
CREATE INDEX audit_action ON audit (action, at);

-- Operators keep their profile (levels, runs, history hang off `operators.id`) and gain an
-- account of the same name with the role operator and no credentials yet. A name that
-- differs from an earlier operator's only in case gets its id appended, so that no
-- operator is left without an account.
ALTER TABLE operators ADD COLUMN account_id INTEGER REFERENCES accounts(id);
CREATE UNIQUE INDEX operators_account ON operators (account_id);

INSERT INTO accounts (name, created_at)
SELECT CASE
           WHEN EXISTS (SELECT 1 FROM operators e
                        WHERE e.name = o.name COLLATE NOCASE AND e.id < o.id)
           THEN o.name || ' (' || o.id || ')'
           ELSE o.name
       END,
       CAST(strftime('%s', 'now') AS INTEGER) * 1000
FROM operators o ORDER BY o.id;

UPDATE operators SET account_id = (
    SELECT a.id FROM accounts a
    WHERE a.name = operators.name
       OR a.name = operators.name || ' (' || operators.id || ')'
    ORDER BY a.name = operators.name || ' (' || operators.id || ')' DESC
    LIMIT 1
);

INSERT INTO account_roles (account_id, role)
SELECT account_id, 'operator' FROM operators WHERE account_id IS NOT NULL;
