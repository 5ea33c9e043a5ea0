//! A bounded, thread-safe memo of per-design work (modes, 3-D scalings) shared by the sweep's
//! workers. Bounded so that memory stays flat in the number of designs: a Latin hypercube or
//! Sobol sweep over structural fields never repeats a structure, and a grid sweep repeats each
//! one in runs or in cycles shorter than the capacity.

use std::collections::{HashMap, VecDeque};
use std::hash::Hash;
use std::sync::{Arc, Mutex, MutexGuard};

/// Entries kept by a [`BoundedCache`] (a bar chain with its modes is ~26 kB at n = 200).
pub(crate) const CACHE_CAPACITY: usize = 512;

/// The values by key, and the keys in insertion order.
type Entries<K, V> = (HashMap<K, Arc<V>>, VecDeque<K>);

/// A memo of at most [`CACHE_CAPACITY`] values, evicting the oldest entry first.
pub(crate) struct BoundedCache<K, V> {
    inner: Mutex<Entries<K, V>>,
}

impl<K: Hash + Eq + Clone, V> Default for BoundedCache<K, V> {
    fn default() -> Self {
        BoundedCache { inner: Mutex::new((HashMap::new(), VecDeque::new())) }
    }
}

impl<K: Hash + Eq + Clone, V> BoundedCache<K, V> {
    /// The value for `key`, computed by `make` (outside the lock) when absent.
    pub(crate) fn get_or_try_insert<E>(&self, key: K, make: impl FnOnce() -> Result<V, E>) -> Result<Arc<V>, E> {
        if let Some(hit) = self.lock().0.get(&key) {
            return Ok(hit.clone());
        }
        let value = Arc::new(make()?);
        let mut guard = self.lock();
        let (map, order) = &mut *guard;
        if map.insert(key.clone(), value.clone()).is_none() {
            order.push_back(key);
            while order.len() > CACHE_CAPACITY {
                if let Some(old) = order.pop_front() {
                    map.remove(&old);
                }
            }
        }
        Ok(value)
    }

    /// Number of entries held.
    #[cfg(test)]
    fn len(&self) -> usize {
        self.lock().0.len()
    }

    fn lock(&self) -> MutexGuard<'_, Entries<K, V>> {
        self.inner.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_at_most_its_capacity_and_keeps_the_newest() {
        let cache: BoundedCache<usize, usize> = BoundedCache::default();
        for i in 0..3 * CACHE_CAPACITY {
            let v = cache.get_or_try_insert(i, || Ok::<_, ()>(i * 2)).unwrap();
            assert_eq!(*v, i * 2);
        }
        assert_eq!(cache.len(), CACHE_CAPACITY);
        let mut computed = false;
        let last = 3 * CACHE_CAPACITY - 1;
        cache.get_or_try_insert(last, || { computed = true; Ok::<_, ()>(0) }).unwrap();
        assert!(!computed, "the newest entry is still cached");
        cache.get_or_try_insert(0, || { computed = true; Ok::<_, ()>(0) }).unwrap();
        assert!(computed, "the oldest entry was evicted");
    }
}
