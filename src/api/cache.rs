//! A bounded cache of recent `POST /solve` responses.
//!
//! A solve is a pure function of its request (the solvers are deterministic), and a planning
//! dashboard re-posts the same request often — the default task most of all. The cache keys
//! on the request re-serialised from its parsed wire form (so whitespace and field order do
//! not matter) and stores the finished JSON body; a hit costs no solve and no serialisation.
//! A cached body is byte-identical to the first answer, `elapsed_us` included: it reports the
//! solver time of the computation that produced it. Responses say `x-cache: hit` or `miss`.
//! Eviction is first in, first out; `--cache-entries 0` turns it off.

use std::collections::{HashMap, VecDeque};
use std::sync::Mutex;

use axum::body::Bytes;

/// The cache (capacity 0: disabled).
#[derive(Debug)]
pub struct ResponseCache {
    capacity: usize,
    inner: Mutex<Inner>,
}

#[derive(Debug, Default)]
struct Inner {
    bodies: HashMap<Vec<u8>, Bytes>,
    order: VecDeque<Vec<u8>>,
}

impl ResponseCache {
    /// A cache of at most `capacity` responses.
    pub fn new(capacity: usize) -> Self {
        Self { capacity, inner: Mutex::new(Inner::default()) }
    }

    /// Whether the cache stores anything at all.
    pub fn enabled(&self) -> bool {
        self.capacity > 0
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
        if !self.enabled() {
            return;
        }
        let Ok(mut inner) = self.inner.lock() else { return };
        if inner.bodies.contains_key(&key) {
            return;
        }
        while inner.order.len() >= self.capacity {
            match inner.order.pop_front() {
                Some(old) => {
                    inner.bodies.remove(&old);
                }
                None => break,
            }
        }
        inner.order.push_back(key.clone());
        inner.bodies.insert(key, body);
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
        let c = ResponseCache::new(2);
        c.insert(b"a".to_vec(), Bytes::from_static(b"1"));
        c.insert(b"b".to_vec(), Bytes::from_static(b"2"));
        c.insert(b"c".to_vec(), Bytes::from_static(b"3"));
        assert_eq!(c.len(), 2);
        assert!(c.get(b"a").is_none());
        assert_eq!(c.get(b"c").unwrap(), Bytes::from_static(b"3"));
        let off = ResponseCache::new(0);
        off.insert(b"a".to_vec(), Bytes::from_static(b"1"));
        assert!(off.get(b"a").is_none() && off.is_empty());
    }
}
