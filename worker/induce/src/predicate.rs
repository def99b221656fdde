//! The geometric predicate vocabulary: each predicate's name, arity and geometric meaning
//! (the thresholds are the constants in [`crate::vocabulary`]).

use serde::Serialize;

/// A geometric predicate, evaluated on one trajectory sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Predicate {
    /// `(hand_empty)`: the gripper holds no object (see [`Predicate::Holding`]).
    HandEmpty,
    /// `(holding ?o)`: the gripper closed (opening below 0.45; it counts as open again
    /// above 0.65) with `?o`'s origin within 6 cm of the tool centre point, and `?o` has
    /// stayed within 3 cm of where it was in the gripper's frame since: it moves with the
    /// end effector.
    Holding,
    /// `(at ?x)`: the end effector is lined up with `?x`: `?x`'s reference point (an
    /// object's origin, a door's handle) is the first thing on the tool's approach axis,
    /// within 6 cm of the axis and from 3 cm behind the tool centre point to 50 cm ahead of
    /// it. At most one thing at a time; a held object is normally the first. The approach
    /// axis is the tool-frame axis (`±x`, `±y`, `±z`) that best matches the end effector's
    /// motion in the last 3 cm before each grasp (`+z` if the demonstration has none).
    At,
    /// `(blocks ?a ?b)`: `?a` stands in `?b`'s approach corridor: within 6 cm of the line
    /// along which the gripper came to grasp `?b` (learned from the demonstration, in
    /// `?b`'s frame), 3 to 50 cm in front of `?b`; neither is held.
    Blocks,
    /// `(inspecting ?o)`: `?o` is held and the tool centre point is inside the scene's
    /// inspection zone.
    Inspecting,
    /// `(in_tube ?o ?t)`: tube `?t` takes `?o`, and `?o`'s origin is within 2 cm of the
    /// tube's axis and at most half the tube's depth above its seated position (2 cm of
    /// slack below).
    InTube,
    /// `(fastened ?o ?m)`: threaded mount `?m` takes `?o`, and `?o`'s origin is within 1 cm
    /// of the mount's axis and less than half the thread's travel (pitch times turns) above
    /// its seated position (2 cm of slack below).
    Fastened,
    /// `(on ?o ?s)`: with a scene, `?o` is not held, its origin is above surface `?s`'s
    /// usable area (3 cm of margin) and at most 25 cm above its top. Without a scene, the
    /// same between objects: `?o` is not held, within 5 cm of `?s` horizontally and 1 to
    /// 15 cm above it.
    On,
    /// `(inside ?o ?c)`: `?o` is not held and its origin is inside container `?c`'s interior
    /// box.
    Inside,
    /// `(open ?c)`: container `?c`'s door has turned past 60 % of its opening angle (and
    /// counts as closed again below 40 %); without a scene, past 0.5 rad (closed below
    /// 0.3 rad).
    Open,
    /// `(near ?a ?b)`: without a scene only: neither object is held and their origins are
    /// within 10 cm of each other.
    Near,
    /// `(rests_at ?o ?p)`: learned from the trajectory (no scene geometry): `?o`'s origin is
    /// within 5 mm of where a demonstrated step naming `?p` and an object left that object
    /// (or found it resting), in `?p`'s frame when `?p` is tracked; or, not held, inside
    /// the box (3 cm of margin) of the spots where such steps released things, when they
    /// are spread over several spots.
    RestsAt,
}

impl Predicate {
    /// Every predicate, in a fixed order.
    pub const ALL: [Predicate; 12] = [
        Predicate::HandEmpty,
        Predicate::Holding,
        Predicate::At,
        Predicate::Blocks,
        Predicate::Inspecting,
        Predicate::InTube,
        Predicate::Fastened,
        Predicate::On,
        Predicate::Inside,
        Predicate::Open,
        Predicate::Near,
        Predicate::RestsAt,
    ];

    /// Its PDDL name.
    pub fn name(self) -> &'static str {
        match self {
            Predicate::HandEmpty => "hand_empty",
            Predicate::Holding => "holding",
            Predicate::At => "at",
            Predicate::Blocks => "blocks",
            Predicate::Inspecting => "inspecting",
            Predicate::InTube => "in_tube",
            Predicate::Fastened => "fastened",
            Predicate::On => "on",
            Predicate::Inside => "inside",
            Predicate::Open => "open",
            Predicate::Near => "near",
            Predicate::RestsAt => "rests_at",
        }
    }

    /// Its number of arguments.
    pub fn arity(self) -> usize {
        match self {
            Predicate::HandEmpty => 0,
            Predicate::Holding | Predicate::At | Predicate::Inspecting | Predicate::Open => 1,
            Predicate::Blocks
            | Predicate::InTube
            | Predicate::Fastened
            | Predicate::On
            | Predicate::Inside
            | Predicate::Near
            | Predicate::RestsAt => 2,
        }
    }

    /// What it means, in one line (written beside its declaration in the PDDL).
    pub fn meaning(self) -> &'static str {
        match self {
            Predicate::HandEmpty => "the gripper holds no object",
            Predicate::Holding => "the gripper is closed on ?a and it moves with the end effector",
            Predicate::At => {
                "the end effector is lined up with ?a (first thing on its approach axis)"
            }
            Predicate::Blocks => "?a stands in the corridor the gripper uses to approach ?b",
            Predicate::Inspecting => "?a is held in the inspection zone",
            Predicate::InTube => "?a is inserted in tube ?b",
            Predicate::Fastened => "?a is screwed on mount ?b",
            Predicate::On => "?a rests on ?b",
            Predicate::Inside => "?a is inside container ?b",
            Predicate::Open => "the door of ?a is open",
            Predicate::Near => "?a and ?b are within 10 cm of each other",
            Predicate::RestsAt => "?a is where the demonstrated steps with ?b leave things",
        }
    }

    /// Whether a goal may ask for it: the state of the world rather than the state of the
    /// robot's hand (`at`, `hand_empty`, `holding`, `inspecting`: what the hand did is
    /// remembered by memory atoms instead) or which way objects happen to face (`blocks`).
    pub fn goal_eligible(self) -> bool {
        !matches!(
            self,
            Predicate::At
                | Predicate::HandEmpty
                | Predicate::Holding
                | Predicate::Inspecting
                | Predicate::Blocks
        )
    }
}

impl std::fmt::Display for Predicate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_distinct_and_arities_small() {
        let mut names: Vec<&str> = Predicate::ALL.iter().map(|p| p.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Predicate::ALL.len());
        assert!(Predicate::ALL.iter().all(|p| p.arity() <= 2));
    }
}
