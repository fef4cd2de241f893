//! Profile and terrain persistence behind one trait, with an SQLite implementation (the
//! default, durable), a PostgreSQL one (replicas sharing one registry) and
//! an in-memory one (tests, throwaway servers).
//!
//! The store keeps each profile's JSON body as text; it knows nothing of
//! cameras. Terrains are kept as their uploaded file beside the metadata
//! the API answers with (JSON text), so replicas sharing a database share
//! them too. Every write bumps the record's `version`, which the HTTP layer
//! turns into an `ETag` and checks against `If-Match`.

mod memory;
mod postgres;
mod sqlite;

pub use memory::MemoryStore;
pub use postgres::{PostgresStore, test_database};
pub use sqlite::SqliteStore;

use std::sync::Arc;

/// One stored profile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProfileRecord {
    /// Opaque identifier.
    pub id: String,
    /// Unique name.
    pub name: String,
    /// The profile's JSON body as stored.
    pub body: String,
    /// Starts at 1, +1 on every replace.
    pub version: u64,
    /// RFC 3339 UTC creation time.
    pub created_at: String,
    /// RFC 3339 UTC time of the last write.
    pub updated_at: String,
}

/// One stored terrain (without its file).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TerrainRecord {
    /// Opaque identifier.
    pub id: String,
    /// What the API says of it, JSON text as stored.
    pub meta: String,
    /// The stored file's size.
    pub file_bytes: u64,
    /// RFC 3339 UTC creation time.
    pub created_at: String,
}

/// Why a store call failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StoreError {
    /// Another profile already has this name.
    #[error("a profile named {0:?} already exists")]
    DuplicateName(String),
    /// No profile with this id.
    #[error("no record with this id")]
    NotFound,
    /// `If-Match` named another version.
    #[error("the profile is at version {current}, not the one given")]
    VersionMismatch {
        /// The stored version.
        current: u64,
    },
    /// The database cannot be reached or failed.
    #[error("the profile store is unavailable: {0}")]
    Unavailable(String),
}

/// Profile persistence. Calls block (SQLite does I/O): the HTTP layer runs
/// them off the async reactor, all but [`ProfileStore::try_get`].
pub trait ProfileStore: Send + Sync + 'static {
    /// Store a new profile.
    fn create(&self, name: &str, body: &str) -> Result<ProfileRecord, StoreError>;
    /// Every profile, oldest first.
    fn list(&self) -> Result<Vec<ProfileRecord>, StoreError>;
    /// One profile, if it exists.
    fn get(&self, id: &str) -> Result<Option<ProfileRecord>, StoreError>;
    /// [`ProfileStore::get`] when the store can answer at once, without
    /// waiting on the network or on another caller; `None` otherwise (the
    /// default), and the caller uses `get` off the reactor. Planning by a
    /// stored profile reads it on every request, and a thread hand-off
    /// costs more than a local read.
    fn try_get(&self, _id: &str) -> Option<Result<Option<ProfileRecord>, StoreError>> {
        None
    }
    /// Replace a profile's name and body; with `if_match`, only at that version.
    fn replace(&self, id: &str, name: &str, body: &str, if_match: Option<u64>) -> Result<ProfileRecord, StoreError>;
    /// Delete a profile; with `if_match`, only at that version.
    fn delete(&self, id: &str, if_match: Option<u64>) -> Result<(), StoreError>;
    /// Whether the store answers (readiness).
    fn ping(&self) -> Result<(), StoreError>;
    /// Store a terrain's file and its metadata.
    fn create_terrain(&self, meta: &str, file: &[u8]) -> Result<TerrainRecord, StoreError>;
    /// Every terrain, oldest first, without the files.
    fn list_terrains(&self) -> Result<Vec<TerrainRecord>, StoreError>;
    /// One terrain's record, if it exists.
    fn get_terrain(&self, id: &str) -> Result<Option<TerrainRecord>, StoreError>;
    /// One terrain's file as uploaded, if it exists.
    fn terrain_file(&self, id: &str) -> Result<Option<Vec<u8>>, StoreError>;
    /// Delete a terrain.
    fn delete_terrain(&self, id: &str) -> Result<(), StoreError>;
}

/// Open the store named by a database URL: `sqlite://PATH` (the parent
/// folder is created), `postgres://user:pass@host:port/db` (migrations
/// applied at start-up), or `memory://` for a store that lives as long as
/// the process.
pub fn open(url: &str) -> Result<Arc<dyn ProfileStore>, StoreError> {
    if let Some(path) = url.strip_prefix("sqlite://") {
        return Ok(Arc::new(SqliteStore::open(std::path::Path::new(path))?));
    }
    if url.starts_with("postgres://") || url.starts_with("postgresql://") {
        return Ok(Arc::new(PostgresStore::connect(url)?));
    }
    if url == "memory://" || url == "memory" {
        return Ok(Arc::new(MemoryStore::default()));
    }
    Err(StoreError::Unavailable(format!("unsupported database URL {url:?}: use sqlite://PATH or memory://")))
}

pub(crate) fn now_rfc3339() -> String {
    time::OffsetDateTime::now_utc().format(&time::format_description::well_known::Rfc3339).unwrap_or_else(|_| "1970-01-01T00:00:00Z".into())
}

pub(crate) fn new_id() -> String {
    uuid::Uuid::new_v4().simple().to_string()
}

#[cfg(test)]
pub(crate) mod suite {
    //! One behaviour suite, run against every implementation.
    use super::*;

    pub fn run(store: &dyn ProfileStore) {
        store.ping().unwrap();
        assert!(store.list().unwrap().is_empty());
        let a = store.create("a", r#"{"x":1}"#).unwrap();
        assert_eq!((a.name.as_str(), a.body.as_str(), a.version), ("a", r#"{"x":1}"#, 1));
        assert_eq!(a.created_at, a.updated_at);
        assert_eq!(store.create("a", "{}"), Err(StoreError::DuplicateName("a".into())));
        let b = store.create("b", "{}").unwrap();
        assert_ne!(a.id, b.id);
        let ids: Vec<String> = store.list().unwrap().into_iter().map(|r| r.id).collect();
        assert_eq!(ids, vec![a.id.clone(), b.id.clone()]);
        assert_eq!(store.get(&a.id).unwrap(), Some(a.clone()));
        assert_eq!(store.get("missing").unwrap(), None);
        // An answer at once, where the store gives one, is `get`'s.
        let at_once = |id: &str| store.try_get(id).map(Result::unwrap);
        assert!(at_once(&a.id).is_none_or(|r| r == Some(a.clone())));
        assert!(at_once("missing").is_none_or(|r| r.is_none()));
        // Replace: version bumps, stale If-Match refused, renaming onto another name refused.
        let a2 = store.replace(&a.id, "a2", r#"{"x":2}"#, Some(1)).unwrap();
        assert_eq!((a2.version, a2.name.as_str(), a2.created_at.as_str()), (2, "a2", a.created_at.as_str()));
        assert_eq!(store.replace(&a.id, "a3", "{}", Some(1)), Err(StoreError::VersionMismatch { current: 2 }));
        assert_eq!(store.replace(&a.id, "b", "{}", None), Err(StoreError::DuplicateName("b".into())));
        assert_eq!(store.replace("missing", "z", "{}", None), Err(StoreError::NotFound));
        assert_eq!(store.get(&a.id).unwrap(), Some(a2.clone()));
        assert!(at_once(&a.id).is_none_or(|r| r == Some(a2.clone())));
        // Delete.
        assert_eq!(store.delete(&a.id, Some(1)), Err(StoreError::VersionMismatch { current: 2 }));
        store.delete(&a.id, Some(2)).unwrap();
        assert_eq!(store.delete(&a.id, None), Err(StoreError::NotFound));
        assert_eq!(store.get(&a.id).unwrap(), None);
        assert!(at_once(&a.id).is_none_or(|r| r.is_none()));
        // The freed name can be taken again.
        store.create("a2", "{}").unwrap();
        assert_eq!(store.list().unwrap().len(), 2);
        terrains(store);
    }

    fn terrains(store: &dyn ProfileStore) {
        assert!(store.list_terrains().unwrap().is_empty());
        let file: Vec<u8> = (0..=255u8).cycle().take(70_000).collect();
        let t = store.create_terrain(r#"{"size":[2,2]}"#, &file).unwrap();
        assert_eq!((t.meta.as_str(), t.file_bytes), (r#"{"size":[2,2]}"#, 70_000));
        let u = store.create_terrain("{}", b"II*\0").unwrap();
        assert_ne!(t.id, u.id);
        let ids: Vec<String> = store.list_terrains().unwrap().into_iter().map(|r| r.id).collect();
        assert_eq!(ids, vec![t.id.clone(), u.id.clone()]);
        assert_eq!(store.get_terrain(&t.id).unwrap(), Some(t.clone()));
        assert_eq!(store.terrain_file(&t.id).unwrap(), Some(file));
        assert_eq!(store.get_terrain("missing").unwrap(), None);
        assert_eq!(store.terrain_file("missing").unwrap(), None);
        store.delete_terrain(&t.id).unwrap();
        assert_eq!(store.delete_terrain(&t.id), Err(StoreError::NotFound));
        assert_eq!(store.get_terrain(&t.id).unwrap(), None);
        assert_eq!(store.terrain_file(&t.id).unwrap(), None);
        assert_eq!(store.list_terrains().unwrap(), vec![u]);
        // Profiles are untouched by terrains.
        assert_eq!(store.list().unwrap().len(), 2);
    }
}
