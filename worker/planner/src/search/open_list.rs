//! Open lists. Contract: `push` files an entry under an integer key; `pop` returns an entry
//! with the smallest key, first-in first-out among equal keys (so search is deterministic).

use std::collections::VecDeque;

/// A bucket queue: one FIFO per key, for small non-negative integer keys.
pub struct BucketQueue<T> {
    buckets: Vec<VecDeque<T>>,
    min: usize,
    len: usize,
}

impl<T> Default for BucketQueue<T> {
    fn default() -> Self {
        BucketQueue { buckets: Vec::new(), min: 0, len: 0 }
    }
}

impl<T> BucketQueue<T> {
    /// Files `item` under `key`.
    pub fn push(&mut self, key: usize, item: T) {
        if key >= self.buckets.len() {
            self.buckets.resize_with(key + 1, VecDeque::new);
        }
        self.buckets[key].push_back(item);
        self.min = self.min.min(key);
        self.len += 1;
    }

    /// Removes an entry with the smallest key.
    pub fn pop(&mut self) -> Option<(usize, T)> {
        if self.len == 0 {
            return None;
        }
        while self.buckets[self.min].is_empty() {
            self.min += 1;
        }
        self.len -= 1;
        let key = self.min;
        self.buckets[key].pop_front().map(|t| (key, t))
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Fast Downward's alternation open list: several queues taken in turn by priority (each pop
/// costs its queue one point; boosting a queue gives it points back).
pub struct Alternation<T> {
    queues: Vec<BucketQueue<T>>,
    priorities: Vec<i64>,
}

impl<T> Alternation<T> {
    /// `n` empty queues.
    pub fn new(n: usize) -> Alternation<T> {
        Alternation {
            queues: (0..n).map(|_| BucketQueue::default()).collect(),
            priorities: vec![0; n],
        }
    }

    /// Files `item` under `key` in queue `q`.
    pub fn push(&mut self, q: usize, key: usize, item: T) {
        self.queues[q].push(key, item);
    }

    /// Gives queue `q` `amount` extra turns.
    pub fn boost(&mut self, q: usize, amount: i64) {
        self.priorities[q] -= amount;
    }

    /// Pops from the non-empty queue with the best priority (lowest index on ties).
    pub fn pop(&mut self) -> Option<(usize, T)> {
        let q = (0..self.queues.len())
            .filter(|&i| !self.queues[i].is_empty())
            .min_by_key(|&i| (self.priorities[i], i))?;
        self.priorities[q] += 1;
        self.queues[q].pop()
    }

    /// Total entries.
    pub fn len(&self) -> usize {
        self.queues.iter().map(BucketQueue::len).sum()
    }

    /// Whether all queues are empty.
    pub fn is_empty(&self) -> bool {
        self.queues.iter().all(BucketQueue::is_empty)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bucket_queue_is_fifo_within_a_key() {
        let mut q = BucketQueue::default();
        q.push(3, 'a');
        q.push(1, 'b');
        q.push(3, 'c');
        q.push(1, 'd');
        let got: Vec<char> = std::iter::from_fn(|| q.pop().map(|(_, c)| c)).collect();
        assert_eq!(got, vec!['b', 'd', 'a', 'c']);
    }

    #[test]
    fn alternation_takes_turns_and_boosts() {
        let mut a = Alternation::new(2);
        for i in 0..4 {
            a.push(0, 0, (0, i));
            a.push(1, 0, (1, i));
        }
        let first: Vec<usize> = (0..4).map(|_| a.pop().unwrap().1.0).collect();
        assert_eq!(first, vec![0, 1, 0, 1]);
        a.boost(1, 10);
        let next: Vec<usize> = (0..2).map(|_| a.pop().unwrap().1.0).collect();
        assert_eq!(next, vec![1, 1]);
    }
}
