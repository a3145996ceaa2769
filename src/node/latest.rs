//! A one-place mailbox between the DDS thread and the inference thread: the newest frame wins.
//! A frame that arrives while another waits replaces it (and is counted as a drop), so the
//! queue is never longer than one and the DDS thread never blocks on inference.

use std::sync::{Condvar, Mutex, PoisonError};

#[derive(Debug)]
pub struct LatestSlot<T> {
    state: Mutex<Slot<T>>,
    ready: Condvar,
}

/// What the mailbox holds: the waiting value, and whether the producer has closed it.
#[derive(Debug)]
struct Slot<T> {
    waiting: Option<T>,
    closed: bool,
}

impl<T> Default for LatestSlot<T> {
    fn default() -> Self {
        LatestSlot { state: Mutex::new(Slot { waiting: None, closed: false }), ready: Condvar::new() }
    }
}

impl<T> LatestSlot<T> {
    /// Leaves `value` for the consumer; returns whether it replaced one not yet taken.
    pub fn put(&self, value: T) -> bool {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        let replaced = state.waiting.replace(value).is_some();
        self.ready.notify_one();
        replaced
    }

    /// Waits for a value; `None` once the slot is closed and empty.
    pub fn take(&self) -> Option<T> {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        loop {
            if let Some(v) = state.waiting.take() {
                return Some(v);
            }
            if state.closed {
                return None;
            }
            state = self.ready.wait(state).unwrap_or_else(PoisonError::into_inner);
        }
    }

    /// Wakes the consumer for good: it takes what is left, then gets `None`.
    pub fn close(&self) {
        self.state.lock().unwrap_or_else(PoisonError::into_inner).closed = true;
        self.ready.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn the_newest_value_wins_and_replacements_are_reported() {
        let slot = LatestSlot::default();
        assert!(!slot.put(1));
        assert!(slot.put(2), "2 replaced 1, which was never taken");
        assert_eq!(slot.take(), Some(2));
        assert!(!slot.put(3));
        slot.close();
        assert_eq!((slot.take(), slot.take()), (Some(3), None));
    }

    #[test]
    fn a_waiting_consumer_is_woken_by_put_and_by_close() {
        let slot = Arc::new(LatestSlot::default());
        let consumer = {
            let slot = slot.clone();
            std::thread::spawn(move || std::iter::from_fn(|| slot.take()).collect::<Vec<u32>>())
        };
        // Producer far faster than the consumer: the consumer sees an increasing subsequence
        // that ends with the last value, and never more than was put.
        for v in 0..10_000 {
            slot.put(v);
        }
        slot.close();
        let seen = consumer.join().unwrap();
        assert_eq!(seen.last(), Some(&9_999));
        assert!(seen.windows(2).all(|w| w[0] < w[1]));
    }
}
