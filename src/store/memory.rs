//! In-memory profile store.

use super::{ProfileRecord, ProfileStore, StoreError, TerrainRecord, new_id, now_rfc3339};
use std::sync::{Arc, Mutex};

/// Profiles and terrains in vectors behind mutexes: for tests and throwaway servers.
#[derive(Debug, Default)]
pub struct MemoryStore {
    records: Mutex<Vec<ProfileRecord>>,
    terrains: Mutex<Vec<(TerrainRecord, Arc<Vec<u8>>)>>,
}

impl MemoryStore {
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<ProfileRecord>> {
        // A panic while holding the lock cannot leave a record half-written
        // (every write is one assignment), so a poisoned lock is still sound.
        self.records.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn terrains(&self) -> std::sync::MutexGuard<'_, Vec<(TerrainRecord, Arc<Vec<u8>>)>> {
        self.terrains.lock().unwrap_or_else(|e| e.into_inner())
    }
}

fn check_version(r: &ProfileRecord, if_match: Option<u64>) -> Result<(), StoreError> {
    match if_match {
        Some(v) if v != r.version => Err(StoreError::VersionMismatch { current: r.version }),
        _ => Ok(()),
    }
}

impl ProfileStore for MemoryStore {
    fn create(&self, name: &str, body: &str) -> Result<ProfileRecord, StoreError> {
        let mut recs = self.lock();
        if recs.iter().any(|r| r.name == name) {
            return Err(StoreError::DuplicateName(name.into()));
        }
        let now = now_rfc3339();
        let r = ProfileRecord { id: new_id(), name: name.into(), body: body.into(), version: 1, created_at: now.clone(), updated_at: now };
        recs.push(r.clone());
        Ok(r)
    }

    fn list(&self) -> Result<Vec<ProfileRecord>, StoreError> {
        Ok(self.lock().clone())
    }

    fn get(&self, id: &str) -> Result<Option<ProfileRecord>, StoreError> {
        Ok(self.lock().iter().find(|r| r.id == id).cloned())
    }

    fn try_get(&self, id: &str) -> Option<Result<Option<ProfileRecord>, StoreError>> {
        Some(self.get(id))
    }

    fn replace(&self, id: &str, name: &str, body: &str, if_match: Option<u64>) -> Result<ProfileRecord, StoreError> {
        let mut recs = self.lock();
        let i = recs.iter().position(|r| r.id == id).ok_or(StoreError::NotFound)?;
        check_version(&recs[i], if_match)?;
        if recs.iter().any(|r| r.name == name && r.id != id) {
            return Err(StoreError::DuplicateName(name.into()));
        }
        let r = &mut recs[i];
        *r = ProfileRecord { name: name.into(), body: body.into(), version: r.version + 1, updated_at: now_rfc3339(), ..r.clone() };
        Ok(r.clone())
    }

    fn delete(&self, id: &str, if_match: Option<u64>) -> Result<(), StoreError> {
        let mut recs = self.lock();
        let i = recs.iter().position(|r| r.id == id).ok_or(StoreError::NotFound)?;
        check_version(&recs[i], if_match)?;
        recs.remove(i);
        Ok(())
    }

    fn ping(&self) -> Result<(), StoreError> {
        Ok(())
    }

    fn create_terrain(&self, meta: &str, file: &[u8]) -> Result<TerrainRecord, StoreError> {
        let r = TerrainRecord { id: new_id(), meta: meta.into(), file_bytes: file.len() as u64, created_at: now_rfc3339() };
        self.terrains().push((r.clone(), Arc::new(file.to_vec())));
        Ok(r)
    }

    fn list_terrains(&self) -> Result<Vec<TerrainRecord>, StoreError> {
        Ok(self.terrains().iter().map(|(r, _)| r.clone()).collect())
    }

    fn get_terrain(&self, id: &str) -> Result<Option<TerrainRecord>, StoreError> {
        Ok(self.terrains().iter().find(|(r, _)| r.id == id).map(|(r, _)| r.clone()))
    }

    fn terrain_file(&self, id: &str) -> Result<Option<Vec<u8>>, StoreError> {
        let file = self.terrains().iter().find(|(r, _)| r.id == id).map(|(_, f)| f.clone());
        Ok(file.map(|f| f.as_ref().clone()))
    }

    fn delete_terrain(&self, id: &str) -> Result<(), StoreError> {
        let mut all = self.terrains();
        let i = all.iter().position(|(r, _)| r.id == id).ok_or(StoreError::NotFound)?;
        all.remove(i);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn behaves_like_a_store() {
        super::super::suite::run(&super::MemoryStore::default());
    }

    #[test]
    fn always_reads_at_once() {
        use super::ProfileStore;
        let s = super::MemoryStore::default();
        let a = s.create("a", "{}").unwrap();
        assert_eq!(s.try_get(&a.id), Some(Ok(Some(a))));
        assert_eq!(s.try_get("missing"), Some(Ok(None)));
    }
}
