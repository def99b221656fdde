//! Finding a planted, time-warped, noisy segment; degenerate and invalid inputs.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use dtw::{DtwError, Sample, Sequence, Weights, relative_to, subsequence_dtw, transform_sample};
use scene::{Pose, quat_from_axis_angle};
use test_support::{planted_workload, synthetic_workload};

const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

fn at(x: f32) -> Sample {
    Sample { position_m: [x, 0.0, 0.0], rotation_xyzw: IDENTITY, gripper: 1.0 }
}

/// The matched interval lies within 5 % of the segment length of the planted one, for
/// segments at the start, in the middle and at the end of the demonstration, and queries
/// sampled slower and faster than the demonstration.
#[test]
fn recovers_planted_segments_at_start_middle_and_end() {
    let n_demo = 2_500;
    for seed in 1..=4u64 {
        for segment_len in [120usize, 300] {
            for segment_start in [0, n_demo / 2 - segment_len / 2, n_demo - segment_len] {
                for n_query in [segment_len * 3 / 5, segment_len * 7 / 5] {
                    let w = planted_workload(n_demo, segment_start, segment_len, n_query, seed);
                    let m = subsequence_dtw(&w.demo, &w.query, &Weights::default()).unwrap();
                    let tolerance = segment_len / 20;
                    let case = format!(
                        "seed {seed}, segment {}..={}, query {n_query}: matched {}..={}",
                        w.segment_start, w.segment_end, m.start, m.end
                    );
                    assert!(m.start.abs_diff(w.segment_start) <= tolerance, "{case}");
                    assert!(m.end.abs_diff(w.segment_end) <= tolerance, "{case}");
                }
            }
        }
    }
}

/// The generator and the matcher use exactly rounded operations only, so these digests are
/// the same natively and in wasm (`tests/web.rs` checks the same numbers).
#[test]
fn synthetic_workload_and_match_are_bit_for_bit_reproducible() {
    let (demo, query) = synthetic_workload(3_000, 120, 42);
    let m = subsequence_dtw(&demo, &query, &Weights::default()).unwrap();
    assert_eq!(digest(&demo), 0x7570_96ee_6360_92e5);
    assert_eq!(digest(&query), 0xa620_3169_e708_1771);
    assert_eq!((m.start, m.end, m.cost.to_bits()), (1359, 1507, 0x3e46_6716));
}

fn digest(samples: &[Sample]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for s in samples {
        for v in s.position_m.iter().chain(&s.rotation_xyzw).chain([&s.gripper]) {
            h = (h ^ u64::from(v.to_bits())).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// The same holds after expressing both trajectories relative to a moved object frame.
#[test]
fn recovers_planted_segment_in_an_object_frame() {
    let w = planted_workload(4_000, 1_700, 300, 250, 11);
    let world_from_object = Pose {
        translation_m: [0.4, -0.3, 0.8],
        rotation_xyzw: quat_from_axis_angle([0.2, 1.0, -0.4], 2.1),
    };
    let demo = relative_to(&world_from_object, &w.demo);
    let query = relative_to(&world_from_object, &w.query);
    let m = subsequence_dtw(&demo, &query, &Weights::default()).unwrap();
    assert!(m.start.abs_diff(w.segment_start) <= 15, "{} vs {}", m.start, w.segment_start);
    assert!(m.end.abs_diff(w.segment_end) <= 15, "{} vs {}", m.end, w.segment_end);
}

/// Moving a trajectory rigidly together with its frame leaves the relative trajectory alone.
#[test]
fn relative_trajectory_is_invariant_under_a_common_rigid_motion() {
    let w = planted_workload(200, 0, 10, 10, 3);
    let world_from_object = Pose {
        translation_m: [0.1, 0.2, -0.3],
        rotation_xyzw: quat_from_axis_angle([1.0, 0.0, 1.0], 0.9),
    };
    let moved_from_world = Pose {
        translation_m: [-2.0, 0.5, 1.5],
        rotation_xyzw: quat_from_axis_angle([0.3, -1.0, 0.2], -2.4),
    };
    let before = relative_to(&world_from_object, &w.demo);
    let moved: Vec<Sample> =
        w.demo.iter().map(|s| transform_sample(&moved_from_world, s)).collect();
    let after = relative_to(&moved_from_world.compose(&world_from_object), &moved);
    for (a, b) in before.iter().zip(&after) {
        for k in 0..3 {
            assert!((a.position_m[k] - b.position_m[k]).abs() < 1e-4, "{a:?} vs {b:?}");
        }
        let dot: f32 = a.rotation_xyzw.iter().zip(b.rotation_xyzw).map(|(x, y)| x * y).sum();
        assert!(1.0 - dot.abs() < 1e-5, "{a:?} vs {b:?}");
        assert_eq!(a.gripper, b.gripper);
    }
    // At the frame's own pose the end effector sits at the origin with no rotation.
    let frame = Sample {
        position_m: world_from_object.translation_m,
        rotation_xyzw: world_from_object.rotation_xyzw,
        gripper: 0.0,
    };
    let [origin] = relative_to(&world_from_object, &[frame])[..] else { panic!() };
    assert!(origin.position_m.iter().all(|c| c.abs() < 1e-6));
    assert!((origin.rotation_xyzw[3].abs() - 1.0).abs() < 1e-6);
}

#[test]
fn single_query_sample_matches_the_nearest_demo_sample() {
    let demo: Vec<Sample> = [0.0, 1.0, 0.3, 0.7, 0.31].map(at).to_vec();
    let m = subsequence_dtw(&demo, &[at(0.32)], &Weights::default()).unwrap();
    assert_eq!((m.start, m.end, m.path), (4, 4, vec![(4, 0)]));
    assert!((m.cost - 0.01).abs() < 1e-6);
}

#[test]
fn single_demo_sample_takes_the_whole_query() {
    let query: Vec<Sample> = [0.0, 0.5, 1.0].map(at).to_vec();
    let m = subsequence_dtw(&[at(0.5)], &query, &Weights::default()).unwrap();
    assert_eq!((m.start, m.end), (0, 0));
    assert_eq!(m.path, vec![(0, 0), (0, 1), (0, 2)]);
    assert!((m.cost - 1.0).abs() < 1e-6);
}

#[test]
fn demo_shorter_than_query_is_matched_whole_or_in_part() {
    let demo: Vec<Sample> = [0.0, 1.0].map(at).to_vec();
    let query: Vec<Sample> = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0].map(at).to_vec();
    let m = subsequence_dtw(&demo, &query, &Weights::default()).unwrap();
    assert_eq!((m.start, m.end), (0, 1));
    assert_eq!(m.path.len(), 6);
    assert!((m.cost - 1.2).abs() < 1e-5, "{}", m.cost);
}

#[test]
fn identical_samples_give_a_zero_cost_match_at_the_first_sample() {
    let demo = vec![at(0.25); 50];
    let query = vec![at(0.25); 7];
    let m = subsequence_dtw(&demo, &query, &Weights::default()).unwrap();
    assert_eq!((m.start, m.end, m.cost), (0, 0, 0.0));
    assert_eq!(m.path, (0..7).map(|j| (0, j)).collect::<Vec<_>>());
}

#[test]
fn opposite_quaternions_are_the_same_orientation() {
    let mut flipped = at(0.0);
    flipped.rotation_xyzw = [0.0, 0.0, 0.0, -1.0];
    assert_eq!(Weights::default().cost(&at(0.0), &flipped), 0.0);
    let mut turned = at(0.0);
    turned.rotation_xyzw = [0.0, 0.0, 1.0, 0.0];
    assert!((Weights::default().cost(&at(0.0), &turned) - 1.0).abs() < 1e-6);
}

#[test]
fn invalid_inputs_are_errors_naming_the_sample() {
    let w = Weights::default();
    let good = vec![at(0.0); 10];
    assert_eq!(subsequence_dtw(&[], &good, &w), Err(DtwError::EmptyDemo));
    assert_eq!(subsequence_dtw(&good, &[], &w), Err(DtwError::EmptyQuery));

    let mut bad = good.clone();
    bad[7].position_m[1] = f32::NAN;
    let e = subsequence_dtw(&bad, &good, &w).unwrap_err();
    assert_eq!(e, DtwError::NonFinite { sequence: Sequence::Demo, index: 7 });
    assert_eq!(e.to_string(), "demo sample 7 has a non-finite value");

    let mut bad = good.clone();
    bad[3].gripper = f32::INFINITY;
    let e = subsequence_dtw(&good, &bad, &w).unwrap_err();
    assert_eq!(e, DtwError::NonFinite { sequence: Sequence::Query, index: 3 });

    let mut bad = good.clone();
    bad[2].rotation_xyzw = [0.0; 4];
    let e = subsequence_dtw(&good, &bad, &w).unwrap_err();
    assert_eq!(e, DtwError::ZeroRotation { sequence: Sequence::Query, index: 2 });

    let mut bad = good.clone();
    bad[9].position_m[0] = 3e38;
    let e = subsequence_dtw(&bad, &good, &w).unwrap_err();
    assert_eq!(e, DtwError::OutOfRange { sequence: Sequence::Demo, index: 9 });

    for w in [
        Weights { rotation: -1.0, ..w },
        Weights { gripper: f32::NAN, ..w },
        Weights { position_per_m: f32::INFINITY, ..w },
    ] {
        assert_eq!(subsequence_dtw(&good, &good, &w), Err(DtwError::InvalidWeights));
    }
}

#[test]
fn extreme_but_valid_values_give_finite_costs() {
    let big = dtw::matching::MAX_ABS_VALUE;
    let a = Sample { position_m: [big; 3], rotation_xyzw: [big; 4], gripper: big };
    let b = Sample { position_m: [-big; 3], rotation_xyzw: [-big, big, 1e-3, 0.0], gripper: -big };
    let w = Weights { position_per_m: 1e9, rotation: 1e9, gripper: 1e9 };
    let m = subsequence_dtw(&[a, b, a, b], &[b, a, b, a, b], &w).unwrap();
    assert!(m.cost.is_finite());
}
