//! A bounded cache of recent `POST /solve` responses.
//!
//! A solve is a pure function of its request (the solvers are deterministic), and a planning
//! dashboard re-posts the same request often — the default task most of all. The cache keys
//! on the request re-serialised from its parsed wire form (so whitespace and field order do
//! not matter) and stores the finished JSON body; a hit costs no solve and no serialisation.
//! A cached body is byte-identical to the first answer, `elapsed_us` included: it reports the
//! solver time of the computation that produced it. Responses say `x-cache: hit` or `miss`.
//! Eviction is first in, first out; the cache holds at most `--cache-entries` responses and
//! `--cache-bytes` bytes of bodies (a body larger than a quarter of that is not cached, so a
//! few huge requests cannot evict everything or grow the process); `--cache-entries 0` turns it
//! off.

use std::collections::{HashMap, VecDeque};
use std::sync::Mutex;

use axum::body::Bytes;

/// The cache (capacity 0: disabled).
#[derive(Debug)]
pub struct ResponseCache {
    capacity: usize,
    max_bytes: usize,
    inner: Mutex<Inner>,
}

#[derive(Debug, Default)]
struct Inner {
    bodies: HashMap<Vec<u8>, Bytes>,
    order: VecDeque<Vec<u8>>,
    bytes: usize,
}

impl ResponseCache {
    /// A cache of at most `capacity` responses and `max_bytes` bytes of keys and bodies.
    pub fn new(capacity: usize, max_bytes: usize) -> Self {
        Self { capacity, max_bytes, inner: Mutex::new(Inner::default()) }
    }

    /// Whether the cache stores anything at all.
    pub fn enabled(&self) -> bool {
        self.capacity > 0 && self.max_bytes > 0
    }

    /// The body cached for `key`.
    pub fn get(&self, key: &[u8]) -> Option<Bytes> {
        if !self.enabled() {
            return None;
        }
        self.inner.lock().ok()?.bodies.get(key).cloned()
    }

    /// Stores `body` for `key`, evicting the oldest entry when full.
    pub fn insert(&self, key: Vec<u8>, body: Bytes) {
        let size = key.len() + body.len();
        if !self.enabled() || size > self.max_bytes / 4 {
            return;
        }
        let Ok(mut inner) = self.inner.lock() else { return };
        if inner.bodies.contains_key(&key) {
            return;
        }
        while inner.order.len() >= self.capacity || inner.bytes + size > self.max_bytes {
            let Some(old) = inner.order.pop_front() else { break };
            if let Some(b) = inner.bodies.remove(&old) {
                inner.bytes -= old.len() + b.len();
            }
        }
        inner.bytes += size;
        inner.order.push_back(key.clone());
        inner.bodies.insert(key, body);
    }

    /// Bytes of keys and bodies held.
    pub fn bytes(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.bytes)
    }

    /// Number of cached responses.
    pub fn len(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.bodies.len())
    }

    /// Whether nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_first_in_first_out() {
        let c = ResponseCache::new(2, 1000);
        c.insert(b"a".to_vec(), Bytes::from_static(b"1"));
        c.insert(b"b".to_vec(), Bytes::from_static(b"2"));
        c.insert(b"c".to_vec(), Bytes::from_static(b"3"));
        assert_eq!(c.len(), 2);
        assert!(c.get(b"a").is_none());
        assert_eq!(c.get(b"c").unwrap(), Bytes::from_static(b"3"));
        let off = ResponseCache::new(0, 1000);
        off.insert(b"a".to_vec(), Bytes::from_static(b"1"));
        assert!(off.get(b"a").is_none() && off.is_empty());
    }

    #[test]
    fn bounded_in_bytes() {
        let c = ResponseCache::new(100, 40);
        // 1 + 9 = 10 bytes each: four fit.
        for k in [b"a", b"b", b"c", b"d", b"e"] {
            c.insert(k.to_vec(), Bytes::from_static(b"123456789"));
        }
        assert_eq!((c.len(), c.bytes()), (4, 40));
        assert!(c.get(b"a").is_none() && c.get(b"e").is_some());
        // Larger than a quarter of the budget: not cached at all.
        c.insert(b"z".to_vec(), Bytes::from_static(b"0123456789"));
        assert!(c.get(b"z").is_none());
    }
}
