//! What the loads of one session share: the counters of exact-mode Lua calls and the caches
//! plugins keep between loads (the Kirchhoff table cache, for one). A [`Shared`] lives in the
//! session (`app::Session`, or one `load::load`), never in a static, so two sessions in one
//! process — tests, a batch worker, `lustre watch` — count and cache apart.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Exact-mode Lua calls made by one session's functions, and the limit failures among them.
#[derive(Debug, Default)]
pub struct ExactCounters {
    calls: AtomicU64,
    failures: Mutex<Vec<String>>,
}

impl ExactCounters {
    /// How many exact-mode calls have been made so far.
    pub fn calls(&self) -> u64 {
        self.calls.load(Ordering::Relaxed)
    }

    /// Counts one call.
    pub fn count_call(&self) {
        self.calls.fetch_add(1, Ordering::Relaxed);
    }

    /// Records a function that went over the time or memory limit, with the message.
    pub fn record_failure(&self, message: String) {
        self.failures
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(message);
    }

    /// Takes the failure messages recorded since the last call.
    pub fn take_failures(&self) -> Vec<String> {
        std::mem::take(&mut *self.failures.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

type Resource = Arc<dyn Any + Send + Sync>;

/// Session-scoped state handed to every load (cheap to clone: it is a pair of handles).
#[derive(Clone, Default)]
pub struct Shared {
    /// The exact-mode call counters.
    pub exact: Arc<ExactCounters>,
    resources: Arc<Mutex<HashMap<TypeId, Resource>>>,
}

impl Shared {
    /// Fresh state: no calls, empty caches.
    pub fn new() -> Shared {
        Shared::default()
    }

    /// The session's value of type `T` (a plugin's cache), created with `T::default()` on first
    /// use. The parameter layer does not know the types; each plugin names its own.
    pub fn resource<T: Any + Send + Sync + Default>(&self) -> Arc<T> {
        let mut map = self.resources.lock().unwrap_or_else(|e| e.into_inner());
        let r = map
            .entry(TypeId::of::<T>())
            .or_insert_with(|| Arc::new(T::default()) as Resource)
            .clone();
        r.downcast::<T>()
            .unwrap_or_else(|_| unreachable!("resources are keyed by their TypeId"))
    }
}

impl std::fmt::Debug for Shared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Shared")
            .field("exact", &self.exact)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Count(AtomicU64);

    #[test]
    fn resources_are_per_type_and_per_session() {
        let a = Shared::new();
        let b = Shared::new();
        a.resource::<Count>().0.fetch_add(3, Ordering::Relaxed);
        assert_eq!(a.resource::<Count>().0.load(Ordering::Relaxed), 3);
        assert_eq!(a.clone().resource::<Count>().0.load(Ordering::Relaxed), 3);
        assert_eq!(b.resource::<Count>().0.load(Ordering::Relaxed), 0);
        assert!(a.resource::<Vec<u8>>().is_empty());
    }

    #[test]
    fn failures_are_taken_once() {
        let c = ExactCounters::default();
        c.count_call();
        c.count_call();
        c.record_failure("over the limit".into());
        assert_eq!(c.calls(), 2);
        assert_eq!(c.take_failures(), vec!["over the limit".to_string()]);
        assert!(c.take_failures().is_empty());
    }
}
