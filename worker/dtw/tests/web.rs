//! The matcher in a browser (wasm-bindgen-test, headless Chromium).

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use dtw::{DtwError, Sample, Sequence, Weights, subsequence_dtw};
use test_support::{planted_workload, synthetic_workload};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn matches_a_planted_segment() {
    for (segment_start, n_query) in [(0, 90), (900, 200), (1_850, 150)] {
        let w = planted_workload(2_000, segment_start, 150, n_query, 5);
        let m = subsequence_dtw(&w.demo, &w.query, &Weights::default()).unwrap();
        assert!(m.start.abs_diff(w.segment_start) <= 7, "{} vs {}", m.start, w.segment_start);
        assert!(m.end.abs_diff(w.segment_end) <= 7, "{} vs {}", m.end, w.segment_end);
        assert_eq!(m.path.first(), Some(&(m.start, 0)));
        assert_eq!(m.path.last(), Some(&(m.end, n_query - 1)));
    }
}

/// The same numbers as the native test `synthetic_workload_and_match_are_bit_for_bit_reproducible`.
#[wasm_bindgen_test]
fn workload_and_match_are_the_same_bits_as_natively() {
    let (demo, query) = synthetic_workload(3_000, 120, 42);
    let m = subsequence_dtw(&demo, &query, &Weights::default()).unwrap();
    assert_eq!(digest(&demo), 0x7570_96ee_6360_92e5);
    assert_eq!(digest(&query), 0xa620_3169_e708_1771);
    assert_eq!((m.start, m.end, m.cost.to_bits()), (1359, 1507, 0x3e46_6716));
}

#[wasm_bindgen_test]
fn reports_a_nan_sample_by_index() {
    let (mut demo, query) = synthetic_workload(100, 10, 1);
    demo[42].rotation_xyzw[2] = f32::NAN;
    let e = subsequence_dtw(&demo, &query, &Weights::default()).unwrap_err();
    assert_eq!(e, DtwError::NonFinite { sequence: Sequence::Demo, index: 42 });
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
