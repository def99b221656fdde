//! Compact states (as Fast Downward packs its finite-domain variables): a variable from a
//! mutex group of `n` facts takes `ceil(log2(n + 1))` bits instead of `n` (its value is
//! which fact holds, or none), and a fact in no variable takes one bit. A variable's bits
//! never straddle two words. The registry stores states packed; the search works on
//! unpacked ones.

use crate::task::FactId;

/// Where a fact's information is in a packed state.
#[derive(Clone, Copy, Debug)]
enum Slot {
    /// The fact is value `value` (1-based) of the variable at `word`, bits `mask << shift`.
    Value { word: u32, shift: u8, value: u32, mask: u64 },
    /// The fact is the bit `shift` of `word` by itself.
    Bit { word: u32, shift: u8 },
}

/// A variable's place: its facts (value `i + 1` is `facts[i]`, 0 is none), word and shift.
#[derive(Clone, Debug)]
struct Field {
    facts: Vec<FactId>,
    word: u32,
    shift: u8,
    mask: u64,
}

/// Packs and unpacks the states of one task.
#[derive(Clone, Debug)]
pub struct StatePacker {
    slots: Vec<Slot>,
    fields: Vec<Field>,
    /// Facts stored as single bits, with their word and shift.
    bits: Vec<(FactId, u32, u8)>,
    /// Words of a packed state.
    packed_words: usize,
    /// Words of an unpacked state.
    fact_words: usize,
}

/// Why a state cannot be packed: two facts of one variable hold (the variables are not
/// mutex for it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotMutex;

impl StatePacker {
    /// A packer for states of `n_facts` facts with `variables` (disjoint sets of mutex
    /// facts); `None` when packing would save no word.
    pub fn new(n_facts: usize, variables: &[Vec<FactId>]) -> Option<StatePacker> {
        let fact_words = super::state::words_for(n_facts);
        let mut slots: Vec<Option<Slot>> = vec![None; n_facts];
        let mut fields = Vec::new();
        // Bit allocation, widest first, each in the first word with room (first fit).
        let mut used: Vec<u8> = Vec::new();
        let place = |width: u8, used: &mut Vec<u8>| -> (u32, u8) {
            let w = used.iter().position(|&u| u as u32 + width as u32 <= 64).unwrap_or_else(|| {
                used.push(0);
                used.len() - 1
            });
            let shift = used[w];
            used[w] += width;
            (w as u32, shift)
        };
        let mut order: Vec<&Vec<FactId>> = variables.iter().filter(|v| v.len() >= 2).collect();
        order.sort_by_key(|v| std::cmp::Reverse(v.len()));
        for facts in order {
            let width = (usize::BITS - facts.len().leading_zeros()) as u8; // bits for len + 1 values
            if width > 32 || facts.iter().any(|&f| f as usize >= n_facts) {
                continue;
            }
            let (word, shift) = place(width, &mut used);
            let mask = (1u64 << width) - 1;
            for (i, &f) in facts.iter().enumerate() {
                slots[f as usize] = Some(Slot::Value { word, shift, value: i as u32 + 1, mask });
            }
            fields.push(Field { facts: facts.clone(), word, shift, mask });
        }
        let mut bits = Vec::new();
        for (f, slot) in slots.iter_mut().enumerate() {
            if slot.is_none() {
                let (word, shift) = place(1, &mut used);
                *slot = Some(Slot::Bit { word, shift });
                bits.push((f as FactId, word, shift));
            }
        }
        let packed_words = used.len().max(1);
        if packed_words >= fact_words {
            return None;
        }
        let slots =
            slots.into_iter().map(|s| s.unwrap_or(Slot::Bit { word: 0, shift: 0 })).collect();
        Some(StatePacker { slots, fields, bits, packed_words, fact_words })
    }

    /// Words of a packed state.
    pub fn packed_words(&self) -> usize {
        self.packed_words
    }

    /// Words of an unpacked state.
    pub fn fact_words(&self) -> usize {
        self.fact_words
    }

    /// Writes `state` (a fact bit set) packed into `out`.
    pub fn pack(&self, state: &[u64], out: &mut Vec<u64>) -> Result<(), NotMutex> {
        out.clear();
        out.resize(self.packed_words, 0);
        for (w, &word) in state.iter().enumerate() {
            let mut b = word;
            while b != 0 {
                let f = w * 64 + b.trailing_zeros() as usize;
                b &= b - 1;
                match self.slots.get(f) {
                    Some(&Slot::Value { word, shift, value, mask }) => {
                        let cell = &mut out[word as usize];
                        if (*cell >> shift) & mask != 0 {
                            return Err(NotMutex);
                        }
                        *cell |= u64::from(value) << shift;
                    }
                    Some(&Slot::Bit { word, shift }) => out[word as usize] |= 1 << shift,
                    None => {}
                }
            }
        }
        Ok(())
    }

    /// Writes the fact bit set of `packed` into `out`.
    pub fn unpack(&self, packed: &[u64], out: &mut Vec<u64>) {
        out.clear();
        out.resize(self.fact_words, 0);
        for field in &self.fields {
            let v = (packed[field.word as usize] >> field.shift) & field.mask;
            if v != 0
                && let Some(&f) = field.facts.get(v as usize - 1)
            {
                out[(f >> 6) as usize] |= 1 << (f & 63);
            }
        }
        for &(f, word, shift) in &self.bits {
            if packed[word as usize] >> shift & 1 == 1 {
                out[(f >> 6) as usize] |= 1 << (f & 63);
            }
        }
    }
}
