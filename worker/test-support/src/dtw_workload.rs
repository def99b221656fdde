//! Deterministic synthetic trajectories with a planted, time-warped segment, for tests and
//! benchmarks (natively and in wasm; `scene`'s SplitMix64, no `rand`).
//!
//! Only `+ − × ÷ √`, which IEEE 754 rounds exactly, are used (no `sin` or `exp`, whose last
//! bit differs between math libraries), so a seed gives the same bits on every platform.

use scene::{SplitMix64, quat_mul, quat_normalize};

use dtw::Sample;

/// A demonstration and a query that is a time-warped, noisy copy of one of its segments.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantedWorkload {
    /// The long demonstration.
    pub demo: Vec<Sample>,
    /// The copy of `demo[segment_start..=segment_end]`, resampled and noisy.
    pub query: Vec<Sample>,
    /// First demo index of the planted segment.
    pub segment_start: usize,
    /// Last demo index of the planted segment (inclusive).
    pub segment_end: usize,
}

/// A demonstration of `n` samples and a query of `m` samples copied (time-warped, noisy)
/// from a segment of about `1.25·m` demo samples at a seed-dependent place (see
/// [`planted_workload`]). Same arguments, same bits, on every platform.
pub fn synthetic_workload(n: usize, m: usize, seed: u64) -> (Vec<Sample>, Vec<Sample>) {
    let segment_len = (m + m / 4).clamp(1, n.max(1));
    let mut rng = SplitMix64::from_state(seed ^ 0x5eed_0fd7_u64);
    let room = n.saturating_sub(segment_len) + 1;
    let segment_start = (rng.next_u64() % room as u64) as usize;
    let w = planted_workload(n, segment_start, segment_len, m, seed);
    (w.demo, w.query)
}

/// A smooth random demonstration of `n_demo` samples (a few mm and about 0.5° per sample, a
/// gripper that opens and closes now and then) and a query of `n_query` samples copied from
/// `demo[segment_start .. segment_start + segment_len]`: resampled with a speed that varies
/// by ±40 % along the segment, then perturbed by up to 1 mm per axis in position, 0.1° in
/// orientation and 0.01 in gripper. The segment is clamped to fit; an empty demo gives a
/// query copied from a fresh trajectory.
pub fn planted_workload(
    n_demo: usize,
    segment_start: usize,
    segment_len: usize,
    n_query: usize,
    seed: u64,
) -> PlantedWorkload {
    let mut rng = SplitMix64::from_state(seed);
    let demo = smooth_trajectory(n_demo, &mut rng);
    let source = if demo.is_empty() {
        smooth_trajectory(segment_len.max(1), &mut rng)
    } else {
        demo.clone()
    };
    let segment_len = segment_len.clamp(1, source.len());
    let segment_start = segment_start.min(source.len() - segment_len);
    let segment = &source[segment_start..segment_start + segment_len];
    let query = warp(segment, n_query, &mut rng);
    PlantedWorkload { demo, query, segment_start, segment_end: segment_start + segment_len - 1 }
}

/// Steps simulated before a trajectory's first sample (several velocity time constants).
const WARM_UP: usize = 200;

/// Velocity and angular velocity follow smoothed noise (so the path never repeats), with a
/// weak pull back to the origin; the gripper toggles about every 150 samples and moves
/// 0.05 per sample towards its target.
fn smooth_trajectory(n: usize, rng: &mut SplitMix64) -> Vec<Sample> {
    let mut position_m = [0.0f32; 3];
    let mut velocity_m = [0.0f32; 3];
    let mut rotation_xyzw = [0.0, 0.0, 0.0, 1.0];
    let mut omega_rad = [0.0f32; 3];
    let mut gripper = 1.0f32;
    let mut gripper_target = 1.0f32;
    let mut out = Vec::with_capacity(n);
    // The first WARM_UP steps are not recorded, so the trajectory starts in motion.
    for step in 0..n + WARM_UP {
        if step >= WARM_UP {
            out.push(Sample { position_m, rotation_xyzw, gripper });
        }
        for a in 0..3 {
            velocity_m[a] =
                0.97 * velocity_m[a] + 0.03 * 0.02 * rng.signed_f32() - 1e-4 * position_m[a];
            position_m[a] += velocity_m[a];
            omega_rad[a] = 0.97 * omega_rad[a] + 0.03 * 0.08 * rng.signed_f32();
        }
        rotation_xyzw = quat_normalize(quat_mul(rotation_xyzw, small_rotation(omega_rad)));
        if rng.next_f32() < 1.0 / 150.0 {
            gripper_target = 1.0 - gripper_target;
        }
        gripper += (gripper_target - gripper).clamp(-0.05, 0.05);
    }
    out
}

/// The rotation by the small rotation vector `v` (radians): `[v/2, 1]` normalised, exact to
/// second order.
fn small_rotation(v: [f32; 3]) -> [f32; 4] {
    quat_normalize([0.5 * v[0], 0.5 * v[1], 0.5 * v[2], 1.0])
}

/// A smooth periodic wave in `[-1, 1]` with period 1: two parabolic arches, close to
/// `sin(2π·x)` and made of exact operations only.
fn wave(x: f32) -> f32 {
    let y = 2.0 * (x - x.floor()) - 1.0;
    -4.0 * y * (1.0 - y.abs())
}

/// Resamples `segment` (not empty) to `n` samples with a speed of `1 ± 0.4·wave(·)` along it,
/// endpoints kept, and adds small noise.
fn warp(segment: &[Sample], n: usize, rng: &mut SplitMix64) -> Vec<Sample> {
    let frequency = 0.5 + rng.next_f32();
    let phase = rng.next_f32();
    let mut progress = Vec::with_capacity(n);
    let mut total = 0.0f32;
    for k in 0..n {
        if k > 0 {
            let u = (k as f32 - 0.5) / (n - 1) as f32;
            total += 1.0 + 0.4 * wave(frequency * u + phase);
        }
        progress.push(total);
    }
    let last = (segment.len() - 1) as f32;
    progress
        .iter()
        .map(|&p| {
            let t = if total > 0.0 { p / total * last } else { 0.0 };
            let s = interpolate(segment, t);
            let noise = [rng.signed_f32(), rng.signed_f32(), rng.signed_f32()];
            let twist = [rng.signed_f32(), rng.signed_f32(), rng.signed_f32()].map(|c| 1e-3 * c);
            Sample {
                position_m: std::array::from_fn(|a| s.position_m[a] + 1e-3 * noise[a]),
                rotation_xyzw: quat_normalize(quat_mul(s.rotation_xyzw, small_rotation(twist))),
                gripper: (s.gripper + 0.01 * rng.signed_f32()).clamp(0.0, 1.0),
            }
        })
        .collect()
}

/// `segment` at fractional index `t` (linear in position and gripper, normalised linear in
/// rotation along the shorter arc).
fn interpolate(segment: &[Sample], t: f32) -> Sample {
    let i = (t.floor().max(0.0) as usize).min(segment.len() - 1);
    let (a, b) = (segment[i], segment[(i + 1).min(segment.len() - 1)]);
    let f = (t - i as f32).clamp(0.0, 1.0);
    let lerp = |x: f32, y: f32| x + f * (y - x);
    let dot: f32 = a.rotation_xyzw.iter().zip(b.rotation_xyzw).map(|(x, y)| x * y).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    Sample {
        position_m: std::array::from_fn(|k| lerp(a.position_m[k], b.position_m[k])),
        rotation_xyzw: quat_normalize(std::array::from_fn(|k| {
            lerp(a.rotation_xyzw[k], sign * b.rotation_xyzw[k])
        })),
        gripper: lerp(a.gripper, b.gripper),
    }
}
