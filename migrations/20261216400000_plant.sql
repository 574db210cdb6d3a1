-- Tandem in the plant (docs/plant.md): work orders, the serial number each run builds, and
-- the outbox of messages for the plant's MQTT broker.

-- A work order as the plant (its MES) gives it: its own number, a released job version, how
-- many products, optionally their serial numbers, a due date. Whether it is open, in
-- progress or done follows from its runs; only a cancellation is stored.
CREATE TABLE work_orders (
    id INTEGER PRIMARY KEY,
    -- The plant's id of the order, e.g. '4711'.
    number TEXT NOT NULL UNIQUE,
    job_version_id INTEGER NOT NULL REFERENCES job_versions(id),
    quantity INTEGER NOT NULL CHECK (quantity >= 1),
    -- YYYY-MM-DD.
    due TEXT,
    -- A rework order builds serials again that were already built.
    rework INTEGER NOT NULL DEFAULT 0 CHECK (rework IN (0, 1)),
    created_at INTEGER NOT NULL,
    -- An account's name, or 'command line'.
    created_by TEXT NOT NULL,
    cancelled_at INTEGER
);

-- The serial numbers an order lists, when it lists them: then only these are built for it.
CREATE TABLE work_order_serials (
    order_id INTEGER NOT NULL REFERENCES work_orders(id),
    serial TEXT NOT NULL,
    position INTEGER NOT NULL,
    PRIMARY KEY (order_id, serial)
);

ALTER TABLE runs ADD COLUMN order_id INTEGER REFERENCES work_orders(id);
ALTER TABLE runs ADD COLUMN serial TEXT;

CREATE INDEX runs_order ON runs (order_id);
CREATE INDEX runs_serial ON runs (serial);
-- Two cells cannot build one serial at the same time.
CREATE UNIQUE INDEX runs_serial_open ON runs (serial) WHERE outcome = 'open' AND serial IS NOT NULL;

-- Messages for the broker, written in the same transaction as the run events they tell of;
-- the publisher sends them in id order and deletes each once the broker has acknowledged
-- it. AUTOINCREMENT: an id is never used twice, so consumers can drop a duplicate by it.
CREATE TABLE mqtt_outbox (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    topic TEXT NOT NULL,
    -- A JSON object; the publisher adds the message's "id".
    payload TEXT NOT NULL,
    retain INTEGER NOT NULL CHECK (retain IN (0, 1)),
    created_at INTEGER NOT NULL
);
