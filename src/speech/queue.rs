//! The order in which utterances are spoken: interrupting ones first, then by priority, then
//! by arrival.

/// A priority queue of utterances that can report positions and remove entries.
#[derive(Debug)]
pub struct UtteranceQueue<T> {
    items: Vec<Entry<T>>,
    next_seq: u64,
}

#[derive(Debug)]
struct Entry<T> {
    id: u64,
    interrupt: bool,
    priority: i32,
    seq: u64,
    item: T,
}

impl<T> Default for UtteranceQueue<T> {
    fn default() -> Self {
        UtteranceQueue { items: Vec::new(), next_seq: 0 }
    }
}

impl<T> UtteranceQueue<T> {
    fn key(e: &Entry<T>) -> (bool, i32, std::cmp::Reverse<u64>) {
        (e.interrupt, e.priority, std::cmp::Reverse(e.seq))
    }

    pub fn push(&mut self, id: u64, priority: i32, interrupt: bool, item: T) {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.items.push(Entry { id, interrupt, priority, seq, item });
        // Keep the next one last, so that pop is O(1) and positions are a scan.
        self.items.sort_by_key(|e| Self::key(e));
    }

    /// The utterance to speak next.
    pub fn pop(&mut self) -> Option<(u64, T)> {
        self.items.pop().map(|e| (e.id, e.item))
    }

    /// How many utterances would be spoken before `id`.
    pub fn ahead_of(&self, id: u64) -> Option<usize> {
        let idx = self.items.iter().position(|e| e.id == id)?;
        Some(self.items.len() - 1 - idx)
    }

    /// Removes a queued utterance.
    pub fn remove(&mut self, id: u64) -> Option<T> {
        let idx = self.items.iter().position(|e| e.id == id)?;
        Some(self.items.remove(idx).item)
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    pub fn ids(&self) -> impl Iterator<Item = u64> + '_ {
        self.items.iter().map(|e| e.id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_interrupt_priority_arrival() {
        let mut q = UtteranceQueue::default();
        q.push(1, 0, false, "a");
        q.push(2, 5, false, "b");
        q.push(3, 0, false, "c");
        q.push(4, -1, true, "d");
        q.push(5, 5, false, "e");
        assert_eq!(q.ahead_of(4), Some(0));
        assert_eq!(q.ahead_of(3), Some(4));
        let order: Vec<u64> = std::iter::from_fn(|| q.pop().map(|(id, _)| id)).collect();
        assert_eq!(order, vec![4, 2, 5, 1, 3]);
    }

    #[test]
    fn remove_queued() {
        let mut q = UtteranceQueue::default();
        q.push(1, 0, false, ());
        q.push(2, 0, false, ());
        assert!(q.remove(1).is_some());
        assert!(q.remove(1).is_none());
        assert_eq!(q.pop().map(|p| p.0), Some(2));
        assert!(q.is_empty());
    }
}
