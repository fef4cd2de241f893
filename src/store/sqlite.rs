//! SQLite profile store: WAL journal with `synchronous = FULL`, so a write
//! that was acknowledged survives `kill -9` and power loss.

use super::{ProfileRecord, ProfileStore, StoreError, TerrainRecord, new_id, now_rfc3339};
use rusqlite::{Connection, ErrorCode, OptionalExtension, params};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Mutex;

/// Schema migrations, applied in order; `PRAGMA user_version` records how
/// many have run.
const MIGRATIONS: &[&str] = &[
    "CREATE TABLE profiles (
        id TEXT PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        body TEXT NOT NULL,
        version INTEGER NOT NULL,
        created_at TEXT NOT NULL,
        updated_at TEXT NOT NULL
    );
    CREATE INDEX profiles_created ON profiles (created_at, id);",
    "CREATE TABLE terrains (
        id TEXT PRIMARY KEY,
        meta TEXT NOT NULL,
        file BLOB NOT NULL,
        file_bytes INTEGER NOT NULL,
        created_at TEXT NOT NULL
    );",
];

/// Profiles in one SQLite file. One connection behind a mutex: profile
/// traffic is light, and SQLite serialises writers anyway.
///
/// Reads by id are answered from the records last read, for as long as
/// `PRAGMA data_version` shows no commit by another connection (another
/// process on the same file included) and this one has not written them:
/// a plan by stored profile reads its profile on every request.
#[derive(Debug)]
pub struct SqliteStore {
    conn: Mutex<Db>,
}

/// At most this many records are kept for reads by id (profiles are
/// small: a camera, a gimbal and a name of at most 200 characters).
const RECENT_MAX: usize = 256;

#[derive(Debug)]
struct Db {
    conn: Connection,
    /// The `data_version` the records in `recent` were read under.
    data_version: i64,
    recent: HashMap<String, ProfileRecord>,
}

impl Db {
    /// Profile `id` as stored now: from `recent` unless another connection
    /// has committed since it was read.
    fn get(&mut self, id: &str) -> Result<Option<ProfileRecord>, StoreError> {
        let version: i64 =
            self.conn.prepare_cached("PRAGMA data_version").and_then(|mut st| st.query_row([], |r| r.get(0))).map_err(unavailable)?;
        if version != self.data_version {
            self.recent.clear();
            self.data_version = version;
        }
        if let Some(r) = self.recent.get(id) {
            return Ok(Some(r.clone()));
        }
        let r = current(&self.conn, id)?;
        if let Some(r) = &r {
            if self.recent.len() >= RECENT_MAX {
                self.recent.clear();
            }
            self.recent.insert(id.to_string(), r.clone());
        }
        Ok(r)
    }
}

fn unavailable(e: rusqlite::Error) -> StoreError {
    StoreError::Unavailable(e.to_string())
}

impl SqliteStore {
    /// Open (creating if needed) the database file at `path`, with its parent folder.
    pub fn open(path: &Path) -> Result<Self, StoreError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| StoreError::Unavailable(format!("cannot create {}: {e}", dir.display())))?;
        }
        let conn = Connection::open(path).map_err(unavailable)?;
        Self::init(conn)
    }

    /// A private in-memory database (tests).
    pub fn open_in_memory() -> Result<Self, StoreError> {
        Self::init(Connection::open_in_memory().map_err(unavailable)?)
    }

    fn init(conn: Connection) -> Result<Self, StoreError> {
        conn.busy_timeout(std::time::Duration::from_secs(5)).map_err(unavailable)?;
        conn.pragma_update(None, "journal_mode", "WAL").map_err(unavailable)?;
        conn.pragma_update(None, "synchronous", "FULL").map_err(unavailable)?;
        let done: i64 = conn.pragma_query_value(None, "user_version", |r| r.get(0)).map_err(unavailable)?;
        let done = usize::try_from(done).unwrap_or(0);
        for (i, m) in MIGRATIONS.iter().enumerate().skip(done) {
            conn.execute_batch(&format!("BEGIN; {m}; PRAGMA user_version = {}; COMMIT;", i + 1)).map_err(unavailable)?;
        }
        Ok(SqliteStore { conn: Mutex::new(Db { conn, data_version: i64::MIN, recent: HashMap::new() }) })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Db> {
        // SQLite transactions keep the file consistent whatever the panicking
        // thread was doing, so a poisoned lock is still safe to use.
        self.conn.lock().unwrap_or_else(|e| e.into_inner())
    }
}

fn row(r: &rusqlite::Row<'_>) -> rusqlite::Result<ProfileRecord> {
    Ok(ProfileRecord {
        id: r.get(0)?,
        name: r.get(1)?,
        body: r.get(2)?,
        version: r.get::<_, i64>(3)? as u64,
        created_at: r.get(4)?,
        updated_at: r.get(5)?,
    })
}

/// The columns [`row`] reads, in its order (a macro, so that the queries
/// are literals for the statement cache).
macro_rules! columns {
    () => {
        "id, name, body, version, created_at, updated_at"
    };
}

fn is_unique_violation(e: &rusqlite::Error) -> bool {
    matches!(e, rusqlite::Error::SqliteFailure(f, _) if f.code == ErrorCode::ConstraintViolation)
}

fn current(conn: &Connection, id: &str) -> Result<Option<ProfileRecord>, StoreError> {
    let mut st = conn.prepare_cached(concat!("SELECT ", columns!(), " FROM profiles WHERE id = ?1")).map_err(unavailable)?;
    st.query_row(params![id], row).optional().map_err(unavailable)
}

impl ProfileStore for SqliteStore {
    fn create(&self, name: &str, body: &str) -> Result<ProfileRecord, StoreError> {
        let now = now_rfc3339();
        let r = ProfileRecord { id: new_id(), name: name.into(), body: body.into(), version: 1, created_at: now.clone(), updated_at: now };
        let db = self.lock();
        db.conn
            .execute(
                "INSERT INTO profiles (id, name, body, version, created_at, updated_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
                params![r.id, r.name, r.body, r.version as i64, r.created_at, r.updated_at],
            )
            .map_err(|e| if is_unique_violation(&e) { StoreError::DuplicateName(name.into()) } else { unavailable(e) })?;
        Ok(r)
    }

    fn list(&self) -> Result<Vec<ProfileRecord>, StoreError> {
        let db = self.lock();
        let mut st =
            db.conn.prepare_cached(concat!("SELECT ", columns!(), " FROM profiles ORDER BY created_at, rowid")).map_err(unavailable)?;
        let rows = st.query_map([], row).map_err(unavailable)?;
        rows.collect::<Result<_, _>>().map_err(unavailable)
    }

    fn get(&self, id: &str) -> Result<Option<ProfileRecord>, StoreError> {
        self.lock().get(id)
    }

    /// A read of one row by key (from the records last read, or the page
    /// cache), when no other call of this process holds the connection (a
    /// write's fsync would): in WAL mode readers do not wait for writers.
    fn try_get(&self, id: &str) -> Option<Result<Option<ProfileRecord>, StoreError>> {
        let mut db = match self.conn.try_lock() {
            Ok(c) => c,
            Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => return None,
        };
        Some(db.get(id))
    }

    fn replace(&self, id: &str, name: &str, body: &str, if_match: Option<u64>) -> Result<ProfileRecord, StoreError> {
        let mut db = self.lock();
        // This connection's own commits leave `data_version` as it was.
        db.recent.remove(id);
        let tx = db.conn.transaction().map_err(unavailable)?;
        let old = current(&tx, id)?.ok_or(StoreError::NotFound)?;
        if if_match.is_some_and(|v| v != old.version) {
            return Err(StoreError::VersionMismatch { current: old.version });
        }
        let new = ProfileRecord { name: name.into(), body: body.into(), version: old.version + 1, updated_at: now_rfc3339(), ..old };
        tx.execute(
            "UPDATE profiles SET name = ?2, body = ?3, version = ?4, updated_at = ?5 WHERE id = ?1",
            params![id, new.name, new.body, new.version as i64, new.updated_at],
        )
        .map_err(|e| if is_unique_violation(&e) { StoreError::DuplicateName(name.into()) } else { unavailable(e) })?;
        tx.commit().map_err(unavailable)?;
        Ok(new)
    }

    fn delete(&self, id: &str, if_match: Option<u64>) -> Result<(), StoreError> {
        let mut db = self.lock();
        db.recent.remove(id);
        let tx = db.conn.transaction().map_err(unavailable)?;
        let old = current(&tx, id)?.ok_or(StoreError::NotFound)?;
        if if_match.is_some_and(|v| v != old.version) {
            return Err(StoreError::VersionMismatch { current: old.version });
        }
        tx.execute("DELETE FROM profiles WHERE id = ?1", params![id]).map_err(unavailable)?;
        tx.commit().map_err(unavailable)
    }

    fn ping(&self) -> Result<(), StoreError> {
        self.lock().conn.query_row("SELECT 1", [], |_| Ok(())).map_err(unavailable)
    }

    fn create_terrain(&self, meta: &str, file: &[u8]) -> Result<TerrainRecord, StoreError> {
        let r = TerrainRecord { id: new_id(), meta: meta.into(), file_bytes: file.len() as u64, created_at: now_rfc3339() };
        self.lock()
            .conn
            .execute(
                "INSERT INTO terrains (id, meta, file, file_bytes, created_at) VALUES (?1, ?2, ?3, ?4, ?5)",
                params![r.id, r.meta, file, r.file_bytes as i64, r.created_at],
            )
            .map_err(unavailable)?;
        Ok(r)
    }

    fn list_terrains(&self) -> Result<Vec<TerrainRecord>, StoreError> {
        let db = self.lock();
        let mut st = db
            .conn
            .prepare_cached("SELECT id, meta, file_bytes, created_at FROM terrains ORDER BY created_at, rowid")
            .map_err(unavailable)?;
        let rows = st.query_map([], terrain_row).map_err(unavailable)?;
        rows.collect::<Result<_, _>>().map_err(unavailable)
    }

    fn get_terrain(&self, id: &str) -> Result<Option<TerrainRecord>, StoreError> {
        let db = self.lock();
        let mut st = db.conn.prepare_cached("SELECT id, meta, file_bytes, created_at FROM terrains WHERE id = ?1").map_err(unavailable)?;
        st.query_row(params![id], terrain_row).optional().map_err(unavailable)
    }

    fn terrain_file(&self, id: &str) -> Result<Option<Vec<u8>>, StoreError> {
        let db = self.lock();
        let mut st = db.conn.prepare_cached("SELECT file FROM terrains WHERE id = ?1").map_err(unavailable)?;
        st.query_row(params![id], |r| r.get(0)).optional().map_err(unavailable)
    }

    fn delete_terrain(&self, id: &str) -> Result<(), StoreError> {
        let n = self.lock().conn.execute("DELETE FROM terrains WHERE id = ?1", params![id]).map_err(unavailable)?;
        if n == 0 { Err(StoreError::NotFound) } else { Ok(()) }
    }
}

fn terrain_row(r: &rusqlite::Row<'_>) -> rusqlite::Result<TerrainRecord> {
    Ok(TerrainRecord { id: r.get(0)?, meta: r.get(1)?, file_bytes: r.get::<_, i64>(2)? as u64, created_at: r.get(3)? })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn behaves_like_a_store() {
        super::super::suite::run(&SqliteStore::open_in_memory().unwrap());
    }

    /// A free connection answers at once; a held one sends the read off
    /// the reactor.
    #[test]
    fn reads_at_once_unless_the_connection_is_held() {
        let s = SqliteStore::open_in_memory().unwrap();
        let a = s.create("a", "{}").unwrap();
        assert_eq!(s.try_get(&a.id), Some(Ok(Some(a.clone()))));
        let held = s.lock();
        assert_eq!(s.try_get(&a.id), None);
        drop(held);
        assert_eq!(s.try_get("missing"), Some(Ok(None)));
    }

    /// Reads by id come from the records last read only while nothing
    /// changed them: writes by another connection to the same file (as
    /// another process would make) and by this one are seen at once.
    #[test]
    fn remembered_reads_see_every_write() {
        let dir = std::env::temp_dir().join(format!("stepstare-sqlite-recent-{}", std::process::id()));
        let path = dir.join("p.db");
        let (ours, theirs) = (SqliteStore::open(&path).unwrap(), SqliteStore::open(&path).unwrap());
        let a = ours.create("a", r#"{"v":1}"#).unwrap();
        assert_eq!(ours.get(&a.id).unwrap(), Some(a.clone()));
        assert_eq!(ours.lock().recent.len(), 1);
        let a2 = theirs.replace(&a.id, "a", r#"{"v":2}"#, Some(1)).unwrap();
        assert_eq!(ours.get(&a.id).unwrap(), Some(a2.clone()));
        assert_eq!(ours.try_get(&a.id), Some(Ok(Some(a2.clone()))));
        let a3 = ours.replace(&a.id, "a", r#"{"v":3}"#, Some(2)).unwrap();
        assert_eq!(ours.get(&a.id).unwrap(), Some(a3.clone()));
        assert_eq!(theirs.get(&a.id).unwrap(), Some(a3.clone()));
        theirs.delete(&a.id, Some(3)).unwrap();
        assert_eq!(ours.get(&a.id).unwrap(), None);
        let b = ours.create("b", "{}").unwrap();
        assert_eq!(theirs.get(&b.id).unwrap(), Some(b.clone()));
        ours.delete(&b.id, None).unwrap();
        assert_eq!(ours.get(&b.id).unwrap(), None);
        assert_eq!(theirs.get(&b.id).unwrap(), None);
        // Misses are not kept, and the kept records stay few.
        let ids: Vec<String> = (0..RECENT_MAX + 10).map(|i| ours.create(&format!("p{i}"), "{}").unwrap().id).collect();
        for id in &ids {
            assert!(ours.get(id).unwrap().is_some());
            assert_eq!(ours.get(&format!("{id}x")).unwrap(), None);
        }
        assert!(ours.lock().recent.len() <= RECENT_MAX);
        drop((ours, theirs));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn survives_reopening_and_migrates_once() {
        let dir = std::env::temp_dir().join(format!("stepstare-sqlite-{}", std::process::id()));
        let path = dir.join("nested").join("p.db");
        let id = {
            let s = SqliteStore::open(&path).unwrap();
            s.create("kept", r#"{"k":true}"#).unwrap().id
        };
        let s = SqliteStore::open(&path).unwrap();
        let r = s.get(&id).unwrap().unwrap();
        assert_eq!((r.name.as_str(), r.body.as_str()), ("kept", r#"{"k":true}"#));
        let mode: String = s.lock().conn.pragma_query_value(None, "journal_mode", |r| r.get(0)).unwrap();
        let sync: i64 = s.lock().conn.pragma_query_value(None, "synchronous", |r| r.get(0)).unwrap();
        assert_eq!((mode.as_str(), sync), ("wal", 2));
        drop(s);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
