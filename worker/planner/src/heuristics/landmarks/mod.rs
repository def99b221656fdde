//! Landmarks: facts (or small disjunctions) that every plan makes true, found by
//! back-chaining from the goal ([`rhw`]) and through the transition graphs of the
//! variables mutex groups give ([`dtg`]), ordered greedy-necessarily, naturally and reasonably
//! ([`reasonable`]) in a [`graph::LandmarkGraph`], and counted on the way to a state by
//! LAMA's heuristic ([`count::LandmarkCount`]).

pub mod count;
mod dtg;
pub mod graph;
mod reasonable;
mod rhw;

pub use count::LandmarkCount;
