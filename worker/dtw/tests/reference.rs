//! The matcher against a plain full-matrix DTW, and the path against the reported cost.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use dtw::{Match, Sample, Weights, subsequence_dtw};
use proptest::prelude::*;

/// Full N×M subsequence DTW with the documented tie rules, written out plainly.
fn brute_force(demo: &[Sample], query: &[Sample], w: &Weights) -> Match {
    let (n, m) = (demo.len(), query.len());
    let c = |i: usize, j: usize| w.cost(&demo[i], &query[j]);
    let mut d = vec![vec![0.0f32; m]; n];
    for i in 0..n {
        for j in 0..m {
            d[i][j] = if j == 0 {
                c(i, 0)
            } else if i == 0 {
                c(0, j) + d[0][j - 1]
            } else {
                let (diag, up, left) = (d[i - 1][j - 1], d[i - 1][j], d[i][j - 1]);
                let pre = if diag <= up { diag } else { up };
                c(i, j) + if pre <= left { pre } else { left }
            };
        }
    }
    let mut end = 0;
    for i in 1..n {
        if d[i][m - 1] < d[end][m - 1] {
            end = i;
        }
    }
    let (mut i, mut j) = (end, m - 1);
    let mut path = vec![(i, j)];
    while j > 0 {
        if i == 0 {
            j -= 1;
        } else {
            let (diag, up, left) = (d[i - 1][j - 1], d[i - 1][j], d[i][j - 1]);
            let pre = if diag <= up { diag } else { up };
            if pre <= left {
                if diag <= up {
                    (i, j) = (i - 1, j - 1);
                } else {
                    i -= 1;
                }
            } else {
                j -= 1;
            }
        }
        path.push((i, j));
    }
    path.reverse();
    Match { start: i, end, cost: d[end][m - 1], path }
}

/// Sums the cell costs along the path from its first cell, as the recurrence does.
fn path_cost(demo: &[Sample], query: &[Sample], w: &Weights, path: &[(usize, usize)]) -> f32 {
    path.iter().map(|&(i, j)| w.cost(&demo[i], &query[j])).reduce(|acc, c| c + acc).unwrap()
}

fn assert_valid_path(r: &Match, m: usize) {
    assert_eq!(r.path.first(), Some(&(r.start, 0)));
    assert_eq!(r.path.last(), Some(&(r.end, m - 1)));
    for step in r.path.windows(2) {
        let (di, dj) = (step[1].0 - step[0].0, step[1].1 - step[0].1);
        assert!(matches!((di, dj), (1, 1) | (1, 0) | (0, 1)), "bad step {step:?}");
    }
}

/// Trajectories of samples from a few coarse values (many exact ties, which exercise the tie
/// rules) or from continuous ranges.
fn trajectory(max_len: usize) -> impl Strategy<Value = Vec<Sample>> {
    let coarse = (0u8..3, 0u8..2, 0u8..2).prop_map(|(x, turned, open)| Sample {
        position_m: [f32::from(x) * 0.5, 0.0, 0.0],
        rotation_xyzw: if turned == 1 { [0.0, 0.0, 1.0, 0.0] } else { [0.0, 0.0, 0.0, 1.0] },
        gripper: f32::from(open),
    });
    let fine = (
        prop::array::uniform3(-1.0f32..1.0),
        prop::array::uniform4(-1.0f32..1.0)
            .prop_filter("rotation", |q| q.iter().map(|c| c * c).sum::<f32>() > 0.01),
        0.0f32..1.0,
    )
        .prop_map(|(position_m, rotation_xyzw, gripper)| Sample {
            position_m,
            rotation_xyzw,
            gripper,
        });
    prop_oneof![
        prop::collection::vec(coarse, 1..=max_len),
        prop::collection::vec(fine, 1..=max_len),
    ]
}

fn weights() -> impl Strategy<Value = Weights> {
    prop_oneof![
        Just(Weights::default()),
        (0.0f32..3.0, 0.0f32..3.0, 0.0f32..3.0).prop_map(|(position_per_m, rotation, gripper)| {
            Weights { position_per_m, rotation, gripper }
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn equals_full_matrix_reference(
        demo in trajectory(40),
        query in trajectory(12),
        w in weights(),
    ) {
        let fast = subsequence_dtw(&demo, &query, &w).unwrap();
        let slow = brute_force(&demo, &query, &w);
        prop_assert_eq!(fast.start, slow.start);
        prop_assert_eq!(fast.end, slow.end);
        prop_assert_eq!(fast.cost.to_bits(), slow.cost.to_bits());
        prop_assert_eq!(&fast.path, &slow.path);
        assert_valid_path(&fast, query.len());
        prop_assert_eq!(path_cost(&demo, &query, &w, &fast.path).to_bits(), fast.cost.to_bits());
    }
}

#[test]
fn path_cost_equals_reported_cost_on_a_long_workload() {
    for seed in 0..4 {
        let (demo, query) = test_support::synthetic_workload(3_000, 150, seed);
        let w = Weights::default();
        let r = subsequence_dtw(&demo, &query, &w).unwrap();
        assert_valid_path(&r, query.len());
        assert_eq!(path_cost(&demo, &query, &w, &r.path), r.cost);
        let slow = brute_force(&demo, &query, &w);
        assert_eq!((r.start, r.end, r.cost), (slow.start, slow.end, slow.cost));
    }
}
