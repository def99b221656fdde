//! States as packed bit sets, stored once each in a registry that hands out dense ids.

use super::packing::StatePacker;
use crate::task::{FactId, Operator, Task};

/// Sets the derived facts of `state` from its basic facts: all false, then the rules
/// stratum by stratum, each stratum to a fixpoint.
pub fn evaluate_axioms(task: &Task, state: &mut [u64]) {
    if task.axioms.is_empty() {
        return;
    }
    for ax in &task.axioms {
        clear(state, ax.head);
    }
    let mut start = 0;
    while start < task.axioms.len() {
        let stratum = task.axioms[start].stratum;
        let end = task.axioms[start..]
            .iter()
            .position(|a| a.stratum != stratum)
            .map_or(task.axioms.len(), |k| start + k);
        let rules = &task.axioms[start..end];
        loop {
            let mut changed = false;
            for ax in rules {
                if !holds(state, ax.head)
                    && ax.pos.iter().all(|&f| holds(state, f))
                    && ax.neg.iter().all(|&f| !holds(state, f))
                {
                    set(state, ax.head);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        start = end;
    }
}

/// Writes into `out` the state that applying `op` in `state` leads to, derived facts
/// included ([`apply`], then [`evaluate_axioms`]).
pub fn successor(task: &Task, op: &Operator, state: &[u64], out: &mut Vec<u64>) {
    apply(op, state, out);
    evaluate_axioms(task, out);
}

/// A registered state's index.
pub type StateId = u32;

/// Whether `fact` is true in `state`.
#[inline]
pub fn holds(state: &[u64], fact: FactId) -> bool {
    state[(fact >> 6) as usize] >> (fact & 63) & 1 == 1
}

#[inline]
fn set(state: &mut [u64], fact: FactId) {
    state[(fact >> 6) as usize] |= 1 << (fact & 63);
}

#[inline]
fn clear(state: &mut [u64], fact: FactId) {
    state[(fact >> 6) as usize] &= !(1 << (fact & 63));
}

/// Number of 64-bit words for a state of `n_facts` facts.
pub fn words_for(n_facts: usize) -> usize {
    n_facts.div_ceil(64).max(1)
}

/// The packed initial state of a task.
pub fn initial_state(task: &Task) -> Vec<u64> {
    let mut s = vec![0u64; words_for(task.n_facts())];
    for &f in &task.init {
        set(&mut s, f);
    }
    evaluate_axioms(task, &mut s);
    s
}

/// Whether an operator's precondition holds in `state`.
#[inline]
pub fn applicable(op: &Operator, state: &[u64]) -> bool {
    op.pre_pos.iter().all(|&f| holds(state, f)) && op.pre_neg.iter().all(|&f| !holds(state, f))
}

/// Whether the goal holds in `state`.
pub fn is_goal(task: &Task, state: &[u64]) -> bool {
    !task.goal_false
        && task.goal_pos.iter().all(|&f| holds(state, f))
        && task.goal_neg.iter().all(|&f| !holds(state, f))
}

/// Writes into `out` the state that applying `op` in `state` leads to: conditional effects
/// are evaluated in `state`, then all deletes, then all adds. Derived facts are left as they
/// were: [`successor`] updates them too.
pub fn apply(op: &Operator, state: &[u64], out: &mut Vec<u64>) {
    out.clear();
    out.extend_from_slice(state);
    if op.cond.is_empty() {
        for &f in &op.del {
            clear(out, f);
        }
        for &f in &op.add {
            set(out, f);
        }
        return;
    }
    let fired: Vec<bool> = op
        .cond
        .iter()
        .map(|c| {
            c.cond_pos.iter().all(|&f| holds(state, f))
                && c.cond_neg.iter().all(|&f| !holds(state, f))
        })
        .collect();
    for &f in &op.del {
        clear(out, f);
    }
    for (c, &on) in op.cond.iter().zip(&fired) {
        if on {
            for &f in &c.del {
                clear(out, f);
            }
        }
    }
    for &f in &op.add {
        set(out, f);
    }
    for (c, &on) in op.cond.iter().zip(&fired) {
        if on {
            for &f in &c.add {
                set(out, f);
            }
        }
    }
}

/// Every state seen, stored once, with dense ids in order of registration; packed
/// ([`StatePacker`]) when the registry is made with the task's variables.
pub struct StateRegistry {
    /// Words of a stored state.
    words: usize,
    packer: Option<StatePacker>,
    data: Vec<u64>,
    /// Open-addressing table of `id + 1` (0 is empty).
    table: Vec<u32>,
    len: usize,
    /// A packed state, between calls.
    scratch: Vec<u64>,
}

impl StateRegistry {
    /// A registry for states of `words` words, stored as they are.
    pub fn new(words: usize) -> StateRegistry {
        StateRegistry {
            words,
            packer: None,
            data: Vec::new(),
            table: vec![0; 1024],
            len: 0,
            scratch: Vec::new(),
        }
    }

    /// A registry for states of `n_facts` facts, stored packed by `variables` (disjoint
    /// sets of mutex facts) when that saves space.
    pub fn packed(n_facts: usize, variables: &[Vec<FactId>]) -> StateRegistry {
        let mut r = StateRegistry::new(words_for(n_facts));
        if let Some(p) = StatePacker::new(n_facts, variables) {
            r.words = p.packed_words();
            r.packer = Some(p);
        }
        r
    }

    /// Number of registered states.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no state is registered.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Bytes used (for memory limits).
    pub fn bytes(&self) -> usize {
        self.data.capacity() * 8 + self.table.capacity() * 4
    }

    /// Words each state takes in the registry.
    pub fn stored_words(&self) -> usize {
        self.words
    }

    /// Writes the state with id `id` into `out`.
    #[inline]
    pub fn state(&self, id: StateId, out: &mut Vec<u64>) {
        let stored = self.stored(id);
        match &self.packer {
            Some(p) => p.unpack(stored, out),
            None => {
                out.clear();
                out.extend_from_slice(stored);
            }
        }
    }

    #[inline]
    fn stored(&self, id: StateId) -> &[u64] {
        let start = id as usize * self.words;
        &self.data[start..start + self.words]
    }

    fn hash(state: &[u64]) -> u64 {
        let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
        for &w in state {
            h = (h ^ w).wrapping_mul(0xff51_afd7_ed55_8ccd);
            h ^= h >> 32;
        }
        h
    }

    /// Registers `state` if it is new. Returns its id and whether it was new.
    pub fn insert(&mut self, state: &[u64]) -> (StateId, bool) {
        let mut key = std::mem::take(&mut self.scratch);
        if let Some(p) = &self.packer
            && p.pack(state, &mut key).is_err()
        {
            // Two facts of one variable hold: the variables are no mutex groups for this
            // task. Store states as they are from now on.
            self.unpack_all();
        }
        if self.packer.is_none() {
            key.clear();
            key.extend_from_slice(state);
        }
        let found = self.insert_stored(&key);
        self.scratch = key;
        found
    }

    fn insert_stored(&mut self, key: &[u64]) -> (StateId, bool) {
        if (self.len + 1) * 4 > self.table.len() * 3 {
            self.grow();
        }
        let mask = self.table.len() - 1;
        let mut slot = Self::hash(key) as usize & mask;
        loop {
            let entry = self.table[slot];
            if entry == 0 {
                let id = self.len as StateId;
                self.data.extend_from_slice(key);
                self.table[slot] = id + 1;
                self.len += 1;
                return (id, true);
            }
            if self.stored(entry - 1) == key {
                return (entry - 1, false);
            }
            slot = (slot + 1) & mask;
        }
    }

    /// The id of `state`, if registered.
    pub fn find(&self, state: &[u64]) -> Option<StateId> {
        let mut key = Vec::new();
        let key: &[u64] = match &self.packer {
            Some(p) => {
                p.pack(state, &mut key).ok()?;
                &key
            }
            None => state,
        };
        let mask = self.table.len() - 1;
        let mut slot = Self::hash(key) as usize & mask;
        loop {
            let entry = self.table[slot];
            if entry == 0 {
                return None;
            }
            if self.stored(entry - 1) == key {
                return Some(entry - 1);
            }
            slot = (slot + 1) & mask;
        }
    }

    /// Stores every state unpacked and stops packing.
    fn unpack_all(&mut self) {
        let Some(p) = self.packer.take() else { return };
        let mut data = Vec::new();
        let mut one = Vec::new();
        for id in 0..self.len {
            let start = id * self.words;
            p.unpack(&self.data[start..start + self.words], &mut one);
            data.extend_from_slice(&one);
        }
        self.words = p.fact_words();
        self.data = data;
        self.rehash(self.table.len());
    }

    fn grow(&mut self) {
        self.rehash(self.table.len() * 2);
    }

    fn rehash(&mut self, new_len: usize) {
        let mut table = vec![0u32; new_len];
        let mask = new_len - 1;
        for id in 0..self.len {
            let mut slot = Self::hash(self.stored(id as StateId)) as usize & mask;
            while table[slot] != 0 {
                slot = (slot + 1) & mask;
            }
            table[slot] = id as u32 + 1;
        }
        self.table = table;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_dedupes_and_grows() {
        let mut r = StateRegistry::new(2);
        for i in 0..5000u64 {
            let (id, new) = r.insert(&[i, i * 7]);
            assert!(new);
            assert_eq!(id as u64, i);
        }
        for i in 0..5000u64 {
            assert_eq!(r.insert(&[i, i * 7]), (i as u32, false));
            assert_eq!(r.find(&[i, i * 7]), Some(i as u32));
        }
        assert_eq!(r.find(&[1, 1]), None);
        assert_eq!(r.len(), 5000);
    }

    #[test]
    fn a_packed_registry_gives_back_what_it_was_given() {
        // 200 facts (4 words): 0..100 and 100..190 are two variables, 190..200 bits.
        let vars: Vec<Vec<FactId>> = vec![(0..100).collect(), (100..190).collect()];
        let mut r = StateRegistry::packed(200, &vars);
        assert_eq!(r.stored_words(), 1); // 7 + 7 + 10 bits
        let state = |a: Option<u32>, b: Option<u32>, bits: u32| {
            let mut s = vec![0u64; 4];
            for f in a
                .into_iter()
                .chain(b)
                .chain((0..10).filter(|k| bits >> k & 1 == 1).map(|k| 190 + k))
            {
                set(&mut s, f);
            }
            s
        };
        let mut out = Vec::new();
        let mut ids = Vec::new();
        for (k, (a, b, bits)) in [
            (None, None, 0),
            (Some(5), None, 1),
            (Some(99), Some(189), 1023),
            (None, Some(100), 512),
        ]
        .into_iter()
        .enumerate()
        {
            let s = state(a, b, bits);
            assert_eq!(r.insert(&s), (k as StateId, true));
            ids.push(s);
        }
        for (k, s) in ids.iter().enumerate() {
            r.state(k as StateId, &mut out);
            assert_eq!(&out, s);
            assert_eq!(r.insert(s), (k as StateId, false));
        }
        // Two facts of one variable: the registry stops packing and loses nothing.
        let two = state(Some(1), Some(100), 0);
        let mut both = two.clone();
        set(&mut both, 2);
        assert_eq!(r.insert(&both), (4, true));
        assert_eq!(r.stored_words(), 4);
        for (k, s) in ids.iter().chain([&both]).enumerate() {
            r.state(k as StateId, &mut out);
            assert_eq!(&out, s);
            assert_eq!(r.find(s), Some(k as StateId));
        }
    }
}
