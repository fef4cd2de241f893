//! Shared state of the handlers: configuration, the profile store, the
//! metrics and the two planner lanes.

use super::ServiceConfig;
use super::telemetry::Metrics;
use crate::api::error::ApiError;
use crate::budget::Budget;
use crate::store::{ProfileRecord, ProfileStore, StoreError};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tokio::sync::Semaphore;

/// Which planner lane a job queues in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lane {
    /// Cheap plans (grid methods on ordinary ROIs): `planner_threads` slots.
    Interactive,
    /// Baselines, big plans and batches: `expensive_threads` slots, so that
    /// they never hold the slots a ground-control UI's cheap plans need.
    Expensive,
}

/// Whether the wait for a lane's slot counts against a job's deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Queue {
    /// It does: a single request is answered within its deadline, queued
    /// or not.
    Counted,
    /// It does not: a batch's items queue behind each other by design, so
    /// each one's deadline starts when it gets its slot. The wait still
    /// ends when the item is abandoned.
    Free,
}

/// Shared state of the handlers.
#[derive(Clone)]
pub struct AppState {
    pub(super) store: Arc<dyn ProfileStore>,
    pub(super) cfg: Arc<ServiceConfig>,
    interactive: Arc<Semaphore>,
    expensive: Arc<Semaphore>,
    pub(super) metrics: Arc<Metrics>,
    stopping: Arc<AtomicBool>,
    /// Decoded terrain grids.
    pub(super) grids: Arc<super::grids::GridCache>,
}

impl AppState {
    /// State over `store` with `cfg`.
    pub fn new(store: Arc<dyn ProfileStore>, cfg: ServiceConfig) -> Self {
        let interactive = Arc::new(Semaphore::new(cfg.planner_threads.max(1)));
        let expensive = Arc::new(Semaphore::new(cfg.expensive_threads.max(1)));
        let stopping = Arc::new(AtomicBool::new(false));
        let grids = Arc::default();
        AppState { store, cfg: Arc::new(cfg), interactive, expensive, metrics: Arc::new(Metrics::default()), stopping, grids }
    }

    /// From now on `/readyz` answers 503, so that load balancers stop
    /// sending new requests here; every other route is served as before
    /// until the server itself stops (`stepstare serve` calls this on
    /// SIGTERM, then waits `--shutdown-delay-ms`).
    pub fn begin_shutdown(&self) {
        self.stopping.store(true, Ordering::Relaxed);
    }

    /// Whether [`AppState::begin_shutdown`] was called.
    pub(super) fn shutting_down(&self) -> bool {
        self.stopping.load(Ordering::Relaxed)
    }

    /// Run blocking store work off the reactor, counting unreachable-store errors.
    pub(super) async fn store<T: Send + 'static>(
        &self,
        f: impl FnOnce(&dyn ProfileStore) -> Result<T, StoreError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let store = self.store.clone();
        let r = tokio::task::spawn_blocking(move || f(store.as_ref()))
            .await
            .map_err(|e| ApiError::Internal(format!("a store worker failed: {e}")))?;
        r.map_err(|e| self.store_error(e))
    }

    /// The stored profile record `id`: read at once where the store can
    /// ([`ProfileStore::try_get`]), else off the reactor like every other
    /// store call.
    pub(super) async fn profile_record(&self, id: &str) -> Result<Option<ProfileRecord>, ApiError> {
        match self.store.try_get(id) {
            Some(r) => r.map_err(|e| self.store_error(e)),
            None => {
                let key = id.to_string();
                self.store(move |s| s.get(&key)).await
            }
        }
    }

    fn store_error(&self, e: StoreError) -> ApiError {
        if matches!(e, StoreError::Unavailable(_)) {
            self.metrics.store_error();
        }
        ApiError::from(e)
    }

    /// Run planner work `f` on a blocking thread in `lane`, within the plan
    /// deadline (504 after it), counting the wait for the lane's slot or
    /// not as `queue` says.
    ///
    /// The lane's permit moves into the blocking job and is released when
    /// the job ends, not when this future is dropped, so no more than the
    /// lane's slots ever run at once. The job's [`Budget`] ends at the
    /// deadline and is cancelled when this future is dropped (a timed-out or
    /// disconnected request), so abandoned work stops at its next check.
    pub(super) async fn plan<T: Send + 'static>(
        &self,
        lane: Lane,
        queue: Queue,
        f: impl FnOnce(&Budget) -> T + Send + 'static,
    ) -> Result<T, ApiError> {
        let slots = match lane {
            Lane::Interactive => &self.interactive,
            Lane::Expensive => &self.expensive,
        };
        let closed = || ApiError::Internal("the planner pool is closed".into());
        let (permit, deadline) = match queue {
            Queue::Counted => {
                let deadline = tokio::time::Instant::now() + self.cfg.plan_deadline;
                match tokio::time::timeout_at(deadline, slots.clone().acquire_owned()).await {
                    Ok(p) => (p.map_err(|_| closed())?, deadline),
                    Err(_) => return Err(self.timed_out()),
                }
            }
            Queue::Free => {
                let p = slots.clone().acquire_owned().await.map_err(|_| closed())?;
                (p, tokio::time::Instant::now() + self.cfg.plan_deadline)
            }
        };
        let (budget, _cancel_on_drop) = Budget::until(deadline.into_std()).guarded();
        let job = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            f(&budget)
        });
        match tokio::time::timeout_at(deadline, job).await {
            Ok(Ok(v)) => Ok(v),
            Ok(Err(e)) => Err(ApiError::Internal(format!("a planner failed: {e}"))),
            Err(_) => Err(self.timed_out()),
        }
    }

    /// The problem of planning that ran out of time, saying what to do.
    pub(super) fn timed_out(&self) -> ApiError {
        ApiError::Timeout(format!(
            "planning did not finish within {} ms (90 % of --request-timeout-ms, STEPSTARE_REQUEST_TIMEOUT_MS): raise that, \
             or ask for less (a smaller ROI, a cheaper method, fewer cells); a batch gives each item this deadline",
            self.cfg.plan_deadline.as_millis()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    /// A job that ignores its budget keeps its lane's slot until it ends,
    /// even after its request has timed out: the next job in the lane waits
    /// (and here times out too) instead of running beside it.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_permit_is_held_until_the_job_ends() {
        let cfg = ServiceConfig { plan_deadline: Duration::from_millis(150), expensive_threads: 1, ..ServiceConfig::default() };
        let state = AppState::new(Arc::new(crate::store::MemoryStore::default()), cfg);
        let stubborn = state.plan(Lane::Expensive, Queue::Counted, |_| std::thread::sleep(Duration::from_millis(600))).await;
        assert!(matches!(stubborn, Err(ApiError::Timeout(_))));
        let next = state.plan(Lane::Expensive, Queue::Counted, |_| ()).await;
        assert!(matches!(next, Err(ApiError::Timeout(_))), "the slot was free while the first job still ran: {next:?}");
        // The other lane is not held up by it.
        assert!(state.plan(Lane::Interactive, Queue::Counted, |_| ()).await.is_ok());
        // Once the first job has ended the slot is free again.
        tokio::time::sleep(Duration::from_millis(500)).await;
        assert!(state.plan(Lane::Expensive, Queue::Counted, |_| ()).await.is_ok());
    }
}
