//! Subsequence dynamic time warping: cost weights, the matcher and the [`Match`] it returns.
//!
//! Cells are indexed `(i, j)`: demo sample `i` against query sample `j`. With `c(i, j)` the
//! cell cost ([`Weights::cost`]), the accumulated cost is
//!
//! ```text
//! D(i, 0) = c(i, 0)                                   (the match may start anywhere)
//! D(i, j) = c(i, j) + min(D(i-1, j-1), D(i-1, j), D(i, j-1))   for j ≥ 1,
//! ```
//!
//! where cells with `i < 0` are `+∞`, and the match ends at `argmin_i D(i, M-1)` (the match
//! may end anywhere). Every path is monotone with steps (1, 1), (1, 0) and (0, 1).
//!
//! **Ties.** Among predecessors the diagonal wins, then `(i-1, j)` (the demo advances), then
//! `(i, j-1)` (the query advances); at `j = 0` a path always starts afresh at `i`. Among
//! equally cheap ends the smallest demo index wins. Both passes and the path use exactly
//! these rules, and the same floating-point operations in the same order, so the recovered
//! path sums (start to end) to the reported cost bit for bit.
//!
//! **Cost.** The first pass keeps one row of `D` plus, per cell, the demo index where its
//! best path starts, so `start` and `end` come out in `O(N·M)` time and `O(M)` memory. It
//! sweeps the demonstration in strips of [`STRIP_ROWS`] rows skewed into a wavefront (at
//! step `t`, row `k` of the strip computes column `t − k`): the cells of a step do not depend
//! on each other, so their `min`/`+` chains overlap instead of each cell waiting for its left
//! neighbour, and the cell costs of a step are one short vector per sample field (the query
//! is stored pre-skewed for that, see `QueryLanes`). The second pass re-runs the same
//! recurrence on the window `[start, end]` only, storing a 2-bit direction per cell
//! (`window·M/4` bytes), and traces the path back. Restricted to the window, the cells of the
//! first pass's optimal path keep their values and every other cell can only get dearer, so
//! the second pass retraces the same path.

use scene::quat_normalize;

use crate::error::{DtwError, Sequence};
use crate::sample::Sample;

/// Largest magnitude accepted for any sample value (position in metres, quaternion
/// component, gripper); with [`MAX_WEIGHT`] it keeps every accumulated cost finite.
pub const MAX_ABS_VALUE: f32 = 1e9;

/// Largest accepted weight.
pub const MAX_WEIGHT: f32 = 1e9;

/// Demo rows the first pass advances together as one wavefront (see the module
/// documentation); 8 measured fastest with SSE2 (4 and 16 were slower) natively, 16 with
/// wasm SIMD128 (twice as fast as 8, and 32 was slower). Results do not depend on it.
#[cfg(not(target_arch = "wasm32"))]
pub const STRIP_ROWS: usize = 8;
/// Demo rows the first pass advances together as one wavefront (see the module
/// documentation); 8 measured fastest with SSE2 (4 and 16 were slower) natively, 16 with
/// wasm SIMD128 (twice as fast as 8, and 32 was slower). Results do not depend on it.
#[cfg(target_arch = "wasm32")]
pub const STRIP_ROWS: usize = 16;

/// Weights of the per-cell cost, which is in metres-equivalent units:
///
/// `position_per_m · |p_demo − p_query| + rotation · (1 − |q_demo · q_query|)
///  + gripper · |g_demo − g_query|`.
///
/// The rotation term `1 − |q₁·q₂| = 1 − cos(θ/2)` for the angle `θ` between orientations:
/// it is 0 for equal orientations, 1 for a half turn, grows monotonically with `θ`, treats
/// `q` and `−q` as the same rotation, and costs one dot product per cell (no `acos`).
/// Quaternions are normalised first. The weights are folded into the samples before the
/// sweep (`|w·p₁ − w·p₂|`, `w − |(w·q₁)·q₂|`), which equals the formula up to rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Cost per metre of position difference.
    pub position_per_m: f32,
    /// Cost of a half-turn orientation difference (the rotation term is at most 1).
    pub rotation: f32,
    /// Cost of a fully open gripper against a closed one.
    pub gripper: f32,
}

impl Default for Weights {
    /// `position_per_m = 1`, `rotation = 1`, `gripper = 0.1`. Costs are metres: a half turn
    /// costs as much as 1 m of offset, a quarter turn 0.29 m, 30° only 3.4 cm (the term is
    /// about `θ²/8` for small angles), so tracking jitter in orientation is ignored while the
    /// tens of degrees that tell manipulation phases apart (turning, tilting) count about as
    /// much as a tabletop motion. An open against a closed gripper costs 10 cm per sample:
    /// enough to separate "approach open" from "carry closed" along the same path, without
    /// letting the gripper outweigh the shape of the motion.
    fn default() -> Self {
        Weights { position_per_m: 1.0, rotation: 1.0, gripper: 0.1 }
    }
}

impl Weights {
    /// The cost of matching demo sample `demo` with query sample `query`. Quaternions are
    /// normalised first (see [`quat_normalize`]); the matcher uses exactly this value.
    pub fn cost(&self, demo: &Sample, query: &Sample) -> f32 {
        cell_cost(self.rotation, &prepare_demo(self, demo), &prepare_query(self, query))
    }

    fn is_valid(&self) -> bool {
        [self.position_per_m, self.rotation, self.gripper]
            .iter()
            .all(|w| (0.0..=MAX_WEIGHT).contains(w))
    }
}

/// The best match of a whole query inside a demonstration.
#[derive(Clone, Debug, PartialEq)]
pub struct Match {
    /// First demo index of the matched segment.
    pub start: usize,
    /// Last demo index of the matched segment (inclusive).
    pub end: usize,
    /// Sum of the cell costs along `path`.
    pub cost: f32,
    /// The warping path as `(demo index, query index)` pairs, monotone, from `(start, 0)` to
    /// `(end, M-1)`.
    pub path: Vec<(usize, usize)>,
}

/// Finds the segment of `demo` that `query` matches best under dynamic time warping with an
/// open begin and an open end in the demonstration (the query is matched whole). See the
/// module documentation for the recurrence, the tie rules and the cost: `O(N·M)` time,
/// `O(M)` memory for the search and `window·M/4` bytes for the path.
pub fn subsequence_dtw(
    demo: &[Sample],
    query: &[Sample],
    weights: &Weights,
) -> Result<Match, DtwError> {
    if demo.is_empty() {
        return Err(DtwError::EmptyDemo);
    }
    if query.is_empty() {
        return Err(DtwError::EmptyQuery);
    }
    if !weights.is_valid() {
        return Err(DtwError::InvalidWeights);
    }
    if u32::try_from(demo.len()).is_err() {
        return Err(DtwError::DemoTooLong { len: demo.len() });
    }
    validate(demo, Sequence::Demo)?;
    validate(query, Sequence::Query)?;
    let query = QueryLanes::new(weights, query);
    let (start, end) = search(demo, &query, weights);
    let (path, cost) = trace(demo, start, end, &query, weights);
    // The path starts where the first pass said (see the module documentation); the path is
    // what the caller gets, so it has the last word.
    let path_start = path.first().map_or(start, |&(i, _)| i);
    debug_assert_eq!(path_start, start, "the window pass must retrace the first pass's path");
    Ok(Match { start: path_start, end, cost, path })
}

fn validate(samples: &[Sample], sequence: Sequence) -> Result<(), DtwError> {
    for (index, s) in samples.iter().enumerate() {
        let values = s.position_m.iter().chain(&s.rotation_xyzw).chain([&s.gripper]);
        if values.clone().any(|v| !v.is_finite()) {
            return Err(DtwError::NonFinite { sequence, index });
        }
        if values.clone().any(|v| v.abs() > MAX_ABS_VALUE) {
            return Err(DtwError::OutOfRange { sequence, index });
        }
        let norm_sq: f32 = s.rotation_xyzw.iter().map(|c| c * c).sum();
        if norm_sq <= 1e-12 {
            return Err(DtwError::ZeroRotation { sequence, index });
        }
    }
    Ok(())
}

/// A sample prepared for the cell cost: the fields in the order position x, y, z, quaternion
/// x, y, z, w, gripper, with the quaternion normalised and the weights folded in (position
/// and gripper scaled on both sides, the quaternion scaled by the rotation weight on the demo
/// side only), which saves three multiplications per cell.
type Prepared = [f32; 8];

fn prepare(w: &Weights, s: &Sample, rotation_weight: f32) -> Prepared {
    let ([x, y, z], [qx, qy, qz, qw]) = (s.position_m, quat_normalize(s.rotation_xyzw));
    let (p, r) = (w.position_per_m, rotation_weight);
    [p * x, p * y, p * z, r * qx, r * qy, r * qz, r * qw, w.gripper * s.gripper]
}

fn prepare_demo(w: &Weights, s: &Sample) -> Prepared {
    prepare(w, s, w.rotation)
}

fn prepare_query(w: &Weights, s: &Sample) -> Prepared {
    prepare(w, s, 1.0)
}

/// The cell cost of a prepared demo sample `a` and query sample `b`:
/// `|Δp| + (rotation − |q_a·q_b|)⁺ + |Δg|` with the weights folded in. Every caller goes
/// through this one function, so all of them compute the same bits.
#[inline(always)]
fn cell_cost(rotation_weight: f32, a: &Prepared, b: &Prepared) -> f32 {
    let (dx, dy, dz) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    let position = (dx * dx + dy * dy + dz * dz).sqrt();
    let dot = a[3] * b[3] + a[4] * b[4] + a[5] * b[5] + a[6] * b[6];
    let rotation = rotation_weight - dot.abs();
    // Rounding can push |q_a·q_b| a hair above 1; a branch-free clamp keeps the cost ≥ +0.
    let rotation = if rotation > 0.0 { rotation } else { 0.0 };
    position + rotation + (a[7] - b[7]).abs()
}

/// The query laid out for the wavefront: `steps[t][f][k]` is field `f` (of [`Prepared`]) of
/// query sample `t − k`, the sample lane `k` meets at step `t` (zero outside the query). Each
/// field of a step is a contiguous vector over the lanes, so the cost loop is plain vertical
/// SIMD with no gathers and no bounds checks. It holds `(M + STRIP_ROWS − 1) · 8 · STRIP_ROWS`
/// values, `O(M)`.
struct QueryLanes {
    m: usize,
    steps: Vec<[[f32; STRIP_ROWS]; 8]>,
}

impl QueryLanes {
    fn new(w: &Weights, query: &[Sample]) -> Self {
        let prepared: Vec<Prepared> = query.iter().map(|s| prepare_query(w, s)).collect();
        let steps = (0..query.len() + STRIP_ROWS - 1)
            .map(|t| {
                let lane = |k: usize| t.checked_sub(k).and_then(|j| prepared.get(j));
                std::array::from_fn(|f| std::array::from_fn(|k| lane(k).map_or(0.0, |b| b[f])))
            })
            .collect();
        QueryLanes { m: query.len(), steps }
    }

    fn len(&self) -> usize {
        self.m
    }

    /// Prepared query sample `j` (lane 0 meets it at step `j`).
    fn sample(&self, j: usize) -> Option<Prepared> {
        let step = self.steps.get(j).filter(|_| j < self.m)?;
        Some(std::array::from_fn(|f| step[f][0]))
    }

    /// Writes the skewed cell costs of a strip: `out[t][k] = c(strip[k], t − k)` for every
    /// wavefront step `t` (lanes outside the query get a finite cost no caller reads). A strip
    /// shorter than `STRIP_ROWS` is padded with its last sample, whose lanes callers ignore.
    fn cost_strip(&self, w: &Weights, strip: &[Sample], out: &mut [[f32; STRIP_ROWS]]) {
        let Some(last) = strip.last() else { return };
        let lanes: [Prepared; STRIP_ROWS] =
            std::array::from_fn(|k| prepare_demo(w, strip.get(k).unwrap_or(last)));
        let demo: [[f32; STRIP_ROWS]; 8] =
            std::array::from_fn(|f| std::array::from_fn(|k| lanes[k][f]));
        for (step, cells) in self.steps.iter().zip(out.iter_mut()) {
            for (k, cell) in cells.iter_mut().enumerate() {
                let a = std::array::from_fn(|f| demo[f][k]);
                let b = std::array::from_fn(|f| step[f][k]);
                *cell = cell_cost(w.rotation, &a, &b);
            }
        }
    }
}

/// One row of accumulated costs and, per cell, the demo index where its best path starts.
#[derive(Clone)]
struct Row {
    cost: Vec<f32>,
    start: Vec<u32>,
}

/// The first pass: the demo window `[start, end]` of the best match, without its path.
fn search(demo: &[Sample], query: &QueryLanes, w: &Weights) -> (usize, usize) {
    let m = query.len();
    let mut above = Row { cost: vec![f32::INFINITY; m], start: vec![0; m] };
    let mut below = above.clone();
    let mut costs = vec![[0.0f32; STRIP_ROWS]; m + STRIP_ROWS - 1];
    let (mut best_cost, mut best) = (f32::INFINITY, (0u32, 0usize));
    for (strip_idx, strip) in demo.chunks(STRIP_ROWS).enumerate() {
        let first_row = strip_idx * STRIP_ROWS;
        query.cost_strip(w, strip, &mut costs);
        // Lossless: the caller checked that the demo length fits in u32.
        let ends = advance(&above, &mut below, &costs, first_row as u32);
        std::mem::swap(&mut above, &mut below);
        for (k, &(cost, start)) in ends.iter().take(strip.len()).enumerate() {
            if cost < best_cost {
                best_cost = cost;
                best = (start, first_row + k);
            }
        }
    }
    (best.0 as usize, best.1)
}

/// The wavefront of a strip of `K` demo rows: lane `k` is demo row `first + k`; at step `t`
/// it computes its cell in query column `t − k`.
struct Wavefront<const K: usize> {
    /// Each lane's latest cell (its left neighbour at the next step).
    left: [f32; K],
    left_start: [u32; K],
    /// Each lane's latest upper neighbour (its diagonal neighbour at the next step).
    diag: [f32; K],
    diag_start: [u32; K],
}

/// Computes the `K` demo rows after `above` (the accumulated costs of demo row `first − 1`)
/// from their skewed cell costs (`costs[t][k]` is row `k`, column `t − k`), writes the last of
/// them to `below`, and returns the cost and start of the last query cell of each row.
///
/// The rows are skewed into a wavefront: at step `t`, row `k` computes column `t − k`, whose
/// upper neighbours row `k − 1` computed at steps `t − 1` and `t − 2`. The `K` cells of a step
/// are independent and uniform, so they run as SIMD lanes. Values are chosen with
/// `if a < b { a } else { b }` (a `min`), starts with `<=`, which picks the documented winner
/// of a tie; both agree on the value because costs are never NaN or −0.
fn advance<const K: usize>(
    above: &Row,
    below: &mut Row,
    costs: &[[f32; K]],
    first: u32,
) -> [(f32, u32); K] {
    let m = above.cost.len();
    let mut wave = Wavefront {
        left: [f32::INFINITY; K],
        left_start: [0; K],
        diag: [f32::INFINITY; K],
        diag_start: [0; K],
    };
    let n_steps = m + K - 1;
    // Steps where some lane is outside the grid (or starts its row) go through the checked
    // step; the steady state in between, where every lane is inside, is unchecked.
    for t in 0..K.min(n_steps) {
        checked_step(&mut wave, above, below, costs, t, first);
    }
    let ups = above.cost.iter().zip(&above.start).skip(K);
    let outputs = below.cost.iter_mut().zip(below.start.iter_mut()).skip(1);
    for ((cost, (&up0, &up0_start)), (out, out_start)) in costs.iter().skip(K).zip(ups).zip(outputs)
    {
        let up: [f32; K] = std::array::from_fn(|k| if k == 0 { up0 } else { wave.left[k - 1] });
        let up_start: [u32; K] =
            std::array::from_fn(|k| if k == 0 { up0_start } else { wave.left_start[k - 1] });
        for k in 0..K {
            wave.cell(k, cost[k], up[k], up_start[k]);
        }
        (*out, *out_start) = (wave.left[K - 1], wave.left_start[K - 1]);
    }
    for t in K.max(m)..n_steps {
        checked_step(&mut wave, above, below, costs, t, first);
    }
    std::array::from_fn(|k| (wave.left[k], wave.left_start[k]))
}

/// One wavefront step for lanes that may lie outside the grid or start their row.
fn checked_step<const K: usize>(
    wave: &mut Wavefront<K>,
    above: &Row,
    below: &mut Row,
    costs: &[[f32; K]],
    t: usize,
    first: u32,
) {
    let m = above.cost.len();
    let up0 = (
        above.cost.get(t).copied().unwrap_or(f32::INFINITY),
        above.start.get(t).copied().unwrap_or(0),
    );
    let Some(cost) = costs.get(t) else { return };
    for k in (0..K).rev() {
        let Some(j) = t.checked_sub(k).filter(|&j| j < m) else { continue };
        let (up, up_start) = if k == 0 { up0 } else { (wave.left[k - 1], wave.left_start[k - 1]) };
        if j == 0 {
            // Column 0: the row starts a fresh path.
            wave.left[k] = cost[k];
            wave.left_start[k] = first.saturating_add(k as u32);
            (wave.diag[k], wave.diag_start[k]) = (up, up_start);
        } else {
            wave.cell(k, cost[k], up, up_start);
        }
        if k == K - 1
            && let (Some(out), Some(out_start)) = (below.cost.get_mut(j), below.start.get_mut(j))
        {
            (*out, *out_start) = (wave.left[k], wave.left_start[k]);
        }
    }
}

impl<const K: usize> Wavefront<K> {
    /// Lane `k`'s next cell from its cost and upper neighbour (the diagonal and left ones
    /// are in the wavefront).
    #[inline(always)]
    fn cell(&mut self, k: usize, cost: f32, up: f32, up_start: u32) {
        let (diag, diag_start) = (self.diag[k], self.diag_start[k]);
        let (left, left_start) = (self.left[k], self.left_start[k]);
        let pre = if diag < up { diag } else { up };
        let pre_start = if diag <= up { diag_start } else { up_start };
        let best = if pre < left { pre } else { left };
        self.left_start[k] = if pre <= left { pre_start } else { left_start };
        self.left[k] = cost + best;
        (self.diag[k], self.diag_start[k]) = (up, up_start);
    }
}

/// Direction codes of the second pass, two bits per cell.
const FRESH: u8 = 0;
const DIAG: u8 = 1;
const UP: u8 = 2;
const LEFT: u8 = 3;

/// The second pass: re-runs the recurrence on demo rows `[start, end]` (cells above `start`
/// count as `+∞`) keeping 2-bit directions, then traces the path back from `(end, M-1)`.
/// Returns the path and its cost summed from its first cell.
fn trace(
    demo: &[Sample],
    start: usize,
    end: usize,
    query: &QueryLanes,
    w: &Weights,
) -> (Vec<(usize, usize)>, f32) {
    let m = query.len();
    let window = demo.get(start..=end).unwrap_or_default();
    let bytes_per_row = m.div_ceil(4);
    let mut dirs = vec![FRESH; window.len() * bytes_per_row];
    let mut above = vec![f32::INFINITY; m];
    let mut cur = vec![0.0f32; m];
    let mut costs = vec![[0.0f32; STRIP_ROWS]; m + STRIP_ROWS - 1];
    let mut dir_rows = dirs.chunks_exact_mut(bytes_per_row);
    for strip in window.chunks(STRIP_ROWS) {
        query.cost_strip(w, strip, &mut costs);
        for (k, dir_row) in (0..strip.len()).zip(dir_rows.by_ref()) {
            cur[0] = costs[k][k];
            for j in 1..m {
                let (diag, up, left) = (above[j - 1], above[j], cur[j - 1]);
                let (pre, pre_dir) = if diag <= up { (diag, DIAG) } else { (up, UP) };
                let (best, dir) = if pre <= left { (pre, pre_dir) } else { (left, LEFT) };
                cur[j] = costs[j + k][k] + best;
                dir_row[j / 4] |= dir << (2 * (j % 4));
            }
            std::mem::swap(&mut above, &mut cur);
        }
    }
    let mut path = Vec::with_capacity(window.len() + m);
    let (mut r, mut j) = (window.len().saturating_sub(1), m.saturating_sub(1));
    loop {
        path.push((start + r, j));
        let dir = dirs.get(r * bytes_per_row + j / 4).map_or(FRESH, |b| (b >> (2 * (j % 4))) & 3);
        match dir {
            DIAG if r > 0 && j > 0 => (r, j) = (r - 1, j - 1),
            UP if r > 0 => r -= 1,
            LEFT if j > 0 => j -= 1,
            _ => break,
        }
    }
    path.reverse();
    let mut cost = 0.0f32;
    for (n, &(i, j)) in path.iter().enumerate() {
        let c = query_cost(demo, i, query, j, w);
        cost = if n == 0 { c } else { c + cost };
    }
    (path, cost)
}

/// `c(i, j)` for one cell, from the same prepared values as the strips.
fn query_cost(demo: &[Sample], i: usize, query: &QueryLanes, j: usize, w: &Weights) -> f32 {
    match (demo.get(i), query.sample(j)) {
        (Some(a), Some(b)) => cell_cost(w.rotation, &prepare_demo(w, a), &b),
        _ => f32::INFINITY,
    }
}
