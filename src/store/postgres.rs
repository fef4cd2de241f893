//! PostgreSQL profile store, for several replicas sharing one registry.
//!
//! tokio-postgres behind a deadpool pool, driven by a small runtime of the
//! store's own: the `ProfileStore` calls block (the HTTP layer already runs
//! them on blocking threads). Every call is bounded by a timeout, so an
//! unreachable database answers `Unavailable` (503) instead of hanging, and
//! the pool reconnects by itself when the database returns.

use super::{ProfileRecord, ProfileStore, StoreError, TerrainRecord, new_id, now_rfc3339};
use deadpool_postgres::{Manager, ManagerConfig, Pool, RecyclingMethod, Runtime};
use std::time::Duration;
use tokio_postgres::NoTls;
use tokio_postgres::error::SqlState;

/// Schema migrations, versioned in `migrations/postgres/`, applied in order
/// at start-up under an advisory lock (replicas may start together).
const MIGRATIONS: &[(i32, &str)] =
    &[(1, include_str!("../../migrations/postgres/0001_profiles.sql")), (2, include_str!("../../migrations/postgres/0002_terrains.sql"))];

/// How long one store call may take before it counts as an outage.
const CALL_TIMEOUT: Duration = Duration::from_secs(3);

/// Profiles in a PostgreSQL database.
pub struct PostgresStore {
    rt: Option<tokio::runtime::Runtime>,
    pool: Pool,
}

impl std::fmt::Debug for PostgresStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PostgresStore").finish_non_exhaustive()
    }
}

impl Drop for PostgresStore {
    fn drop(&mut self) {
        // Dropping a runtime inside another one's async context panics;
        // shutting it down in the background is allowed anywhere.
        if let Some(rt) = self.rt.take() {
            rt.shutdown_background();
        }
    }
}

fn unavailable(e: impl std::fmt::Display) -> StoreError {
    StoreError::Unavailable(e.to_string())
}

fn db_error(e: tokio_postgres::Error, name: &str) -> StoreError {
    if e.code() == Some(&SqlState::UNIQUE_VIOLATION) { StoreError::DuplicateName(name.into()) } else { unavailable(e) }
}

fn record(r: &tokio_postgres::Row) -> ProfileRecord {
    ProfileRecord {
        id: r.get(0),
        name: r.get(1),
        body: r.get(2),
        version: r.get::<_, i64>(3) as u64,
        created_at: r.get(4),
        updated_at: r.get(5),
    }
}

const COLUMNS: &str = "id, name, body, version, created_at, updated_at";

impl PostgresStore {
    /// Connect to `url` (`postgres://user:pass@host:port/db`) and apply the
    /// migrations. Fails when the database cannot be reached at start-up.
    pub fn connect(url: &str) -> Result<Self, StoreError> {
        let mut cfg: tokio_postgres::Config = url.parse().map_err(|e| unavailable(format!("bad database URL: {e}")))?;
        cfg.connect_timeout(Duration::from_secs(2));
        let mgr = Manager::from_config(cfg, NoTls, ManagerConfig { recycling_method: RecyclingMethod::Verified });
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("pg-store")
            .enable_all()
            .build()
            .map_err(unavailable)?;
        let pool = {
            let _guard = rt.enter();
            Pool::builder(mgr)
                .max_size(16)
                .runtime(Runtime::Tokio1)
                .wait_timeout(Some(CALL_TIMEOUT))
                .create_timeout(Some(Duration::from_secs(2)))
                .recycle_timeout(Some(Duration::from_secs(2)))
                .build()
                .map_err(unavailable)?
        };
        let store = PostgresStore { rt: Some(rt), pool };
        store.run(Self::migrate(store.pool.clone()))?;
        Ok(store)
    }

    async fn migrate(pool: Pool) -> Result<(), StoreError> {
        let mut client = pool.get().await.map_err(unavailable)?;
        let tx = client.transaction().await.map_err(unavailable)?;
        tx.execute("SELECT pg_advisory_xact_lock(7421009)", &[]).await.map_err(unavailable)?;
        tx.batch_execute(
            "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, applied_at TIMESTAMPTZ NOT NULL DEFAULT now())",
        )
        .await
        .map_err(unavailable)?;
        for (version, sql) in MIGRATIONS {
            let done = tx.query_opt("SELECT 1 FROM schema_migrations WHERE version = $1", &[version]).await.map_err(unavailable)?;
            if done.is_none() {
                tx.batch_execute(sql).await.map_err(unavailable)?;
                tx.execute("INSERT INTO schema_migrations (version) VALUES ($1)", &[version]).await.map_err(unavailable)?;
            }
        }
        tx.commit().await.map_err(unavailable)
    }

    fn run<T>(&self, fut: impl std::future::Future<Output = Result<T, StoreError>>) -> Result<T, StoreError> {
        let rt = self.rt.as_ref().expect("runtime lives as long as the store");
        rt.block_on(async {
            tokio::time::timeout(CALL_TIMEOUT, fut).await.unwrap_or_else(|_| Err(unavailable("the database did not answer in time")))
        })
    }
}

impl ProfileStore for PostgresStore {
    fn create(&self, name: &str, body: &str) -> Result<ProfileRecord, StoreError> {
        let now = now_rfc3339();
        let r = ProfileRecord { id: new_id(), name: name.into(), body: body.into(), version: 1, created_at: now.clone(), updated_at: now };
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            c.execute(
                "INSERT INTO profiles (id, name, body, version, created_at, updated_at) VALUES ($1, $2, $3, $4, $5, $6)",
                &[&r.id, &r.name, &r.body, &(r.version as i64), &r.created_at, &r.updated_at],
            )
            .await
            .map_err(|e| db_error(e, name))?;
            Ok(r.clone())
        })
    }

    fn list(&self) -> Result<Vec<ProfileRecord>, StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            let rows = c.query(&format!("SELECT {COLUMNS} FROM profiles ORDER BY seq"), &[]).await.map_err(unavailable)?;
            Ok(rows.iter().map(record).collect())
        })
    }

    fn get(&self, id: &str) -> Result<Option<ProfileRecord>, StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            let row = c.query_opt(&format!("SELECT {COLUMNS} FROM profiles WHERE id = $1"), &[&id]).await.map_err(unavailable)?;
            Ok(row.as_ref().map(record))
        })
    }

    fn replace(&self, id: &str, name: &str, body: &str, if_match: Option<u64>) -> Result<ProfileRecord, StoreError> {
        self.run(async {
            let mut c = self.pool.get().await.map_err(unavailable)?;
            let tx = c.transaction().await.map_err(unavailable)?;
            // FOR UPDATE serialises concurrent writers: the second sees the
            // first's version and gets 412 when it named the old one.
            let row =
                tx.query_opt(&format!("SELECT {COLUMNS} FROM profiles WHERE id = $1 FOR UPDATE"), &[&id]).await.map_err(unavailable)?;
            let old = row.as_ref().map(record).ok_or(StoreError::NotFound)?;
            if if_match.is_some_and(|v| v != old.version) {
                return Err(StoreError::VersionMismatch { current: old.version });
            }
            let new = ProfileRecord { name: name.into(), body: body.into(), version: old.version + 1, updated_at: now_rfc3339(), ..old };
            tx.execute(
                "UPDATE profiles SET name = $2, body = $3, version = $4, updated_at = $5 WHERE id = $1",
                &[&id, &new.name, &new.body, &(new.version as i64), &new.updated_at],
            )
            .await
            .map_err(|e| db_error(e, name))?;
            tx.commit().await.map_err(unavailable)?;
            Ok(new)
        })
    }

    fn delete(&self, id: &str, if_match: Option<u64>) -> Result<(), StoreError> {
        self.run(async {
            let mut c = self.pool.get().await.map_err(unavailable)?;
            let tx = c.transaction().await.map_err(unavailable)?;
            let row = tx.query_opt("SELECT version FROM profiles WHERE id = $1 FOR UPDATE", &[&id]).await.map_err(unavailable)?;
            let version = row.map(|r| r.get::<_, i64>(0) as u64).ok_or(StoreError::NotFound)?;
            if if_match.is_some_and(|v| v != version) {
                return Err(StoreError::VersionMismatch { current: version });
            }
            tx.execute("DELETE FROM profiles WHERE id = $1", &[&id]).await.map_err(unavailable)?;
            tx.commit().await.map_err(unavailable)
        })
    }

    fn ping(&self) -> Result<(), StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            c.execute("SELECT 1", &[]).await.map_err(unavailable)?;
            Ok(())
        })
    }

    fn create_terrain(&self, meta: &str, file: &[u8]) -> Result<TerrainRecord, StoreError> {
        let r = TerrainRecord { id: new_id(), meta: meta.into(), file_bytes: file.len() as u64, created_at: now_rfc3339() };
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            c.execute(
                "INSERT INTO terrains (id, meta, file, file_bytes, created_at) VALUES ($1, $2, $3, $4, $5)",
                &[&r.id, &r.meta, &file, &(r.file_bytes as i64), &r.created_at],
            )
            .await
            .map_err(unavailable)?;
            Ok(r.clone())
        })
    }

    fn list_terrains(&self) -> Result<Vec<TerrainRecord>, StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            let rows = c.query("SELECT id, meta, file_bytes, created_at FROM terrains ORDER BY seq", &[]).await.map_err(unavailable)?;
            Ok(rows.iter().map(terrain_record).collect())
        })
    }

    fn get_terrain(&self, id: &str) -> Result<Option<TerrainRecord>, StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            let row =
                c.query_opt("SELECT id, meta, file_bytes, created_at FROM terrains WHERE id = $1", &[&id]).await.map_err(unavailable)?;
            Ok(row.as_ref().map(terrain_record))
        })
    }

    fn terrain_file(&self, id: &str) -> Result<Option<Vec<u8>>, StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            let row = c.query_opt("SELECT file FROM terrains WHERE id = $1", &[&id]).await.map_err(unavailable)?;
            Ok(row.map(|r| r.get(0)))
        })
    }

    fn delete_terrain(&self, id: &str) -> Result<(), StoreError> {
        self.run(async {
            let c = self.pool.get().await.map_err(unavailable)?;
            let n = c.execute("DELETE FROM terrains WHERE id = $1", &[&id]).await.map_err(unavailable)?;
            if n == 0 { Err(StoreError::NotFound) } else { Ok(()) }
        })
    }
}

fn terrain_record(r: &tokio_postgres::Row) -> TerrainRecord {
    TerrainRecord { id: r.get(0), meta: r.get(1), file_bytes: r.get::<_, i64>(2) as u64, created_at: r.get(3) }
}

/// A fresh, empty database on the server named by `STEPSTARE_TEST_POSTGRES`
/// (an admin URL), for tests; `None` when the variable is unset.
#[doc(hidden)]
pub fn test_database(tag: &str) -> Option<String> {
    let admin = std::env::var("STEPSTARE_TEST_POSTGRES").ok()?;
    let db = format!("stepstare_{tag}_{}_{}", std::process::id(), uuid::Uuid::new_v4().simple());
    // On a thread of its own, so async tests may call it too.
    let (admin2, db2) = (admin.clone(), db.clone());
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
        rt.block_on(async {
            let (client, conn) = tokio_postgres::connect(&admin2, NoTls).await.expect("the test PostgreSQL server answers");
            tokio::spawn(conn);
            client.batch_execute(&format!("CREATE DATABASE {db2}")).await.expect("can create a test database");
        });
    })
    .join()
    .ok()?;
    let base = admin.rsplit_once('/').map_or(admin.as_str(), |(b, _)| b).to_string();
    Some(format!("{base}/{db}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[ignore = "needs PostgreSQL: STEPSTARE_TEST_POSTGRES from .ci/postgres.sh (pg_up)"]
    fn behaves_like_a_store() {
        let url = test_database("suite").expect("STEPSTARE_TEST_POSTGRES is unset: run `source .ci/postgres.sh; pg_up` first");
        let store = PostgresStore::connect(&url).unwrap();
        super::super::suite::run(&store);
        // Migrations are idempotent: a second replica starting on the same database.
        let again = PostgresStore::connect(&url).unwrap();
        assert_eq!(again.list().unwrap().len(), 2);
    }
}
