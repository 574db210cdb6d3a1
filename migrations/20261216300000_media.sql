-- Pictures and short videos for the station, by name (what a job file's `image` says):
-- the bytes in the database, so a backup of it holds them; the SHA-256 of the bytes is the
-- ETag they are served with.
CREATE TABLE media (
    name TEXT PRIMARY KEY,
    content_type TEXT NOT NULL,
    sha256 TEXT NOT NULL,
    size INTEGER NOT NULL,
    bytes BLOB NOT NULL,
    created_at INTEGER NOT NULL,
    created_by TEXT NOT NULL
);
