//! Decoded terrain grids, kept in memory for the plans on them: a
//! least-recently-used set bounded by `--terrain-cache-mb`, filled from
//! the store on a plan's first use of a terrain and emptied of a terrain
//! when it is deleted. Every replica keeps its own.

use super::state::AppState;
use crate::api::error::ApiError;
use crate::terrain::{DemLimits, HeightGrid};
use std::sync::{Arc, Mutex};

/// The cache: most recently used last, with the bytes it holds.
#[derive(Debug, Default)]
pub struct GridCache {
    entries: Mutex<Vec<(String, Arc<HeightGrid>)>>,
}

impl GridCache {
    fn get(&self, id: &str) -> Option<Arc<HeightGrid>> {
        let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        let at = e.iter().position(|(k, _)| k == id)?;
        let hit = e.remove(at);
        let grid = Arc::clone(&hit.1);
        e.push(hit);
        Some(grid)
    }

    /// Keep `grid`, dropping the least recently used until all fit in
    /// `budget` bytes (a grid that alone is larger is not kept).
    fn put(&self, id: &str, grid: &Arc<HeightGrid>, budget: usize) {
        let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        e.retain(|(k, _)| k != id);
        if grid.bytes() > budget {
            return;
        }
        e.push((id.to_string(), Arc::clone(grid)));
        while e.iter().map(|(_, g)| g.bytes()).sum::<usize>() > budget {
            e.remove(0);
        }
    }

    /// Forget terrain `id`.
    pub fn remove(&self, id: &str) {
        self.entries.lock().unwrap_or_else(|p| p.into_inner()).retain(|(k, _)| k != id);
    }

    /// Bytes held.
    #[cfg(test)]
    fn bytes(&self) -> usize {
        self.entries.lock().unwrap_or_else(|p| p.into_inner()).iter().map(|(_, g)| g.bytes()).sum()
    }
}

/// The decoded grid of stored terrain `id`: from the cache, else read from
/// the store and decoded off the reactor.
pub async fn grid(state: &AppState, id: &str) -> Result<Arc<HeightGrid>, ApiError> {
    if let Some(g) = state.grids.get(id) {
        return Ok(g);
    }
    let key = id.to_string();
    let file = state
        .store(move |s| s.terrain_file(&key))
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no stored terrain with id {id:?} (terrain.terrain_id)")))?;
    let limits = DemLimits { max_grid_bytes: state.cfg.terrain_cache_bytes as u64, ..DemLimits::default() };
    let grid = tokio::task::spawn_blocking(move || {
        let dem = crate::terrain::decode(&file, limits).map_err(|e| e.to_string())?;
        HeightGrid::from_dem(&dem).map_err(|e| e.to_string())
    })
    .await
    .map_err(|e| ApiError::Internal(format!("the terrain reader failed: {e}")))?
    .map_err(|e| ApiError::Internal(format!("stored terrain {id} no longer decodes: {e}")))?;
    let grid = Arc::new(grid);
    state.grids.put(id, &grid, state.cfg.terrain_cache_bytes);
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Arc<HeightGrid> {
        Arc::new(HeightGrid::new([0.0, 0.0], [1.0, 1.0], &vec![vec![1.0; n]; n]).unwrap())
    }

    #[test]
    fn keeps_the_recently_used_within_its_bytes() {
        // Each 10 × 10 grid holds 400 bytes: two fit in 1000, three do not.
        let c = GridCache::default();
        c.put("a", &grid(10), 1000);
        c.put("b", &grid(10), 1000);
        assert_eq!(c.bytes(), 800);
        // A grid larger than the whole budget is not kept, and evicts nothing.
        c.put("big", &grid(20), 1000);
        assert!(c.get("big").is_none());
        assert_eq!(c.bytes(), 800);
        // "a" used after "b": a third grid evicts "b".
        assert!(c.get("a").is_some());
        c.put("c", &grid(10), 1000);
        assert!(c.get("b").is_none() && c.get("a").is_some() && c.get("c").is_some());
        assert_eq!(c.bytes(), 800);
        c.remove("a");
        assert!(c.get("a").is_none());
        assert_eq!(c.bytes(), 400);
    }
}
