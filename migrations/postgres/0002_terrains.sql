CREATE TABLE terrains (
    seq BIGSERIAL NOT NULL,
    id TEXT PRIMARY KEY,
    meta TEXT NOT NULL,
    file BYTEA NOT NULL,
    file_bytes BIGINT NOT NULL,
    created_at TEXT NOT NULL
);
CREATE INDEX terrains_seq ON terrains (seq);
