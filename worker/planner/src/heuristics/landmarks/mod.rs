//! Landmarks: facts (or small disjunctions) that every plan makes true, found by
//! back-chaining from the goal ([`rhw`]), ordered greedy-necessarily and reasonably
//! ([`reasonable`]) in a [`graph::LandmarkGraph`], and counted on the way to a state by
//! LAMA's heuristic ([`count::LandmarkCount`]).

pub mod count;
pub mod graph;
mod reasonable;
mod rhw;

pub use count::LandmarkCount;
