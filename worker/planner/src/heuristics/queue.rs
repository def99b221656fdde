//! A monotone priority queue for Dijkstra-like explorations over integer costs.

/// A priority queue for non-negative integer keys that only grow between pops: buckets for
/// small keys, a binary heap for the rest.
#[derive(Default)]
pub struct Queue {
    buckets: Vec<Vec<u32>>,
    heap: std::collections::BinaryHeap<std::cmp::Reverse<(u32, u32)>>,
    min: usize,
    len: usize,
}

const MAX_BUCKET: u32 = 1 << 14;

impl Queue {
    /// Empties the queue.
    pub fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.heap.clear();
        self.min = 0;
        self.len = 0;
    }

    #[inline]
    /// Adds `item` under `key` (at least the last popped key).
    pub fn push(&mut self, key: u32, item: u32) {
        if key < MAX_BUCKET {
            let k = key as usize;
            if k >= self.buckets.len() {
                self.buckets.resize_with(k + 1, Vec::new);
            }
            self.buckets[k].push(item);
            if k < self.min {
                self.min = k;
            }
        } else {
            self.heap.push(std::cmp::Reverse((key, item)));
        }
        self.len += 1;
    }

    #[inline]
    /// Removes an item with the smallest key.
    pub fn pop(&mut self) -> Option<(u32, u32)> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        while self.min < self.buckets.len() {
            if let Some(item) = self.buckets[self.min].pop() {
                return Some((self.min as u32, item));
            }
            self.min += 1;
        }
        self.heap.pop().map(|std::cmp::Reverse(x)| x)
    }
}
