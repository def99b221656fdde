//! Why Λ refuses a step: the physical reason as data (which object, which place, what holds
//! it, by how much it is misaligned), displayed in words a language model can act on.
//! Run records, feedback texts and tests hold these words, so they are fixed.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::action::ACTIONS;

/// How a held object that is still fixed in a mount is freed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unfix {
    /// It sits in a tube: pull it out.
    PullOut,
    /// It is screwed on a thread (or any other mount): unscrew it.
    Unscrew,
}

impl std::fmt::Display for Unfix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Unfix::PullOut => "pull it out",
            Unfix::Unscrew => "unscrew it",
        })
    }
}

/// The kind of place an action's argument must name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaceRole {
    /// `place`'s destination: a surface or a container.
    Support,
    /// `insert`'s destination.
    Tube,
    /// `screw`'s destination.
    Thread,
    /// `pour`'s destination.
    Port,
}

impl std::fmt::Display for PlaceRole {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PlaceRole::Support => "a place to put things on",
            PlaceRole::Tube => "a tube",
            PlaceRole::Thread => "a threaded mount",
            PlaceRole::Port => "a port to pour into",
        })
    }
}

/// Why a step cannot be carried out in the world's current state. Names are the scene's
/// (or, for a name the scene does not know, the step's).
///
/// **Serialised as its message.** Executions and failures are serialised in run records
/// and `pddl-art exec --json`, which have always held the refusal's words: a refusal
/// serialises as the string its `Display` gives, and reads back as [`Refusal::Recorded`]
/// holding that string. For the same reason refusals compare by their message, so that a
/// refusal read back from a record equals the one that was recorded.
#[derive(Clone, Debug, thiserror::Error)]
pub enum Refusal {
    /// The step's text is not `(action arg ...)` (plans that arrive as text).
    #[error("the step is not `(action arg ...)`")]
    NotAStep(#[source] pddl::GroundAtomError),
    /// The robot has no such action.
    #[error("the robot has no action `{action}` (it can: {})", action_names())]
    NoSuchAction {
        /// The step's action.
        action: String,
    },
    /// The action takes another number of arguments.
    #[error("`{action}` takes {takes} argument{}, but {given} {} given", plural(.takes), was_were(.given))]
    Arity {
        /// The action.
        action: String,
        /// Its arity.
        takes: usize,
        /// The step's number of arguments.
        given: usize,
    },
    /// No object or place has this name.
    #[error("there is no `{name}` in the scene (known: {})", .known.join(", "))]
    NoSuchThing {
        /// The name in the step.
        name: String,
        /// The scene's objects, then its places.
        known: Vec<String>,
    },
    /// The action needs an object but the step names a place.
    #[error("`{place}` is a place, not an object the gripper can hold")]
    PlaceNotObject {
        /// The place.
        place: String,
    },
    /// The action needs a place of some kind but the step names an object.
    #[error("`{object}` is an object, not {role}")]
    ObjectNotPlace {
        /// The object.
        object: String,
        /// The kind of place needed.
        role: PlaceRole,
    },
    /// The object is in a container whose door is closed.
    #[error("`{object}` is inside `{container}`, whose door is closed: open it first")]
    InsideClosedContainer {
        /// The object.
        object: String,
        /// Its container.
        container: String,
    },
    /// The gripper holds another object than the one named.
    #[error("the gripper holds `{held}`, not `{object}`")]
    HoldsOther {
        /// What it holds.
        held: String,
        /// The object named.
        object: String,
    },
    /// The gripper holds a door's handle, not the object named.
    #[error("the gripper holds a door handle, not `{object}`")]
    HoldsHandleNot {
        /// The object named.
        object: String,
    },
    /// The gripper does not hold the object named.
    #[error("the gripper does not hold `{object}`: grasp it first")]
    NotHeld {
        /// The object named.
        object: String,
    },
    /// The action needs an empty gripper, and it holds an object.
    #[error("the gripper already holds `{held}`: release or place it first")]
    GripperFull {
        /// What it holds.
        held: String,
    },
    /// The action needs an empty gripper, and it holds a door's handle.
    #[error("the gripper holds a door handle")]
    HoldsHandle,
    /// The held object is still fixed in a mount, so it cannot travel.
    #[error("the gripper holds `{object}`, which is still fixed in `{mount}`: {unfix} first")]
    StillFixed {
        /// The held object.
        object: String,
        /// The mount that holds it.
        mount: String,
        /// How to free it.
        unfix: Unfix,
    },
    /// `move_to` an object the gripper already holds.
    #[error("the gripper already holds `{object}`")]
    AlreadyHeld {
        /// The object.
        object: String,
    },
    /// A container with a door in the scene file has no door in the world (a bug).
    #[error("door missing")]
    DoorMissing {
        /// The container.
        container: String,
    },
    /// The gripper is not at the object's pre-grasp or grasp pose.
    #[error("the gripper is not at `{object}`: move to it first")]
    NotAtObject {
        /// The object.
        object: String,
    },
    /// `place` into a container whose door is closed.
    #[error("the door of `{container}` is closed: open it first")]
    DoorClosed {
        /// The container.
        container: String,
    },
    /// `place` on a place that is neither a surface nor a container.
    #[error("`{place}` is not a surface or container to put things on")]
    NotASupport {
        /// The place.
        place: String,
    },
    /// No free spot for the object on the place.
    #[error("there is no free room on `{place}` for `{object}`")]
    NoRoom {
        /// The place.
        place: String,
        /// The object.
        object: String,
    },
    /// `pull_out` of an object that is not a dipstick.
    #[error("`{object}` is not something that is pulled out of a tube")]
    NotPulledOut {
        /// The object.
        object: String,
    },
    /// `pull_out` of a dipstick that is not mounted.
    #[error("`{object}` is not in its tube")]
    NotInItsTube {
        /// The object.
        object: String,
    },
    /// `pull_out` of an object mounted on something that is not a tube.
    #[error("`{object}` is not in a tube")]
    NotInATube {
        /// The object.
        object: String,
    },
    /// `insert` into a place that is not a tube.
    #[error("`{place}` is not a tube")]
    NotATube {
        /// The place.
        place: String,
    },
    /// `insert` of an object the tube does not accept.
    #[error("`{object}` does not fit in `{place}`")]
    DoesNotFitIn {
        /// The object.
        object: String,
        /// The tube.
        place: String,
    },
    /// `insert` of an object that is already mounted.
    #[error("`{object}` is already in its tube")]
    AlreadyInTube {
        /// The object.
        object: String,
    },
    /// `insert` into a tube that holds something.
    #[error("`{place}` already holds `{occupant}`")]
    TubeOccupied {
        /// The tube.
        place: String,
        /// What is in it.
        occupant: String,
    },
    /// `insert` of an object held at an angle to the tube's axis.
    #[error(
        "`{object}` is not aligned with `{place}`: it is held {:.0}° off the tube's axis (grasp it upright)",
        .off_rad.to_degrees()
    )]
    Misaligned {
        /// The object.
        object: String,
        /// The tube.
        place: String,
        /// The angle between the object's and the seated orientation, radians.
        off_rad: f32,
    },
    /// `inspect` of an object still mounted.
    #[error("`{object}` is still in `{place}`: pull it out first")]
    StillIn {
        /// The object.
        object: String,
        /// Its mount.
        place: String,
    },
    /// `inspect` in a scene without an inspection zone.
    #[error("there is nowhere to inspect things in this scene")]
    NoInspectZone,
    /// `unscrew` of an object without a thread.
    #[error("`{object}` has no thread to unscrew")]
    NotThreaded {
        /// The object.
        object: String,
    },
    /// `unscrew` of a threaded object that is not mounted.
    #[error("`{object}` is not screwed on anything")]
    NotScrewedOn {
        /// The object.
        object: String,
    },
    /// `unscrew` of an object mounted on something that is not a thread.
    #[error("`{object}` is not on a thread")]
    NotOnAThread {
        /// The object.
        object: String,
    },
    /// `screw` onto a place without a thread.
    #[error("`{place}` has no thread")]
    NoThread {
        /// The place.
        place: String,
    },
    /// `screw` of an object the thread does not accept.
    #[error("`{object}` does not fit on `{place}`")]
    DoesNotFitOn {
        /// The object.
        object: String,
        /// The thread.
        place: String,
    },
    /// `screw` of an object that is already mounted.
    #[error("`{object}` is already screwed on")]
    AlreadyScrewedOn {
        /// The object.
        object: String,
    },
    /// `screw` onto a thread that has something on it.
    #[error("`{place}` already has `{occupant}` on it: unscrew that first")]
    ThreadOccupied {
        /// The thread.
        place: String,
        /// What is on it.
        occupant: String,
    },
    /// `pour` from an object that is not a container.
    #[error("`{object}` holds nothing to pour")]
    NothingToPour {
        /// The object.
        object: String,
    },
    /// `pour` into a place that is not an oil port.
    #[error("`{place}` is not an oil port")]
    NotAnOilPort {
        /// The place.
        place: String,
    },
    /// `pour` into a port that is closed.
    #[error("`{place}` is closed by `{cap}`: unscrew it first")]
    PortClosed {
        /// The port.
        place: String,
        /// What closes it.
        cap: String,
    },
    /// `pour` from an empty container.
    #[error("`{object}` is empty")]
    Empty {
        /// The container.
        object: String,
    },
    /// `open` or `close` of something without a door (an object or a place).
    #[error("`{name}` has no door")]
    NoDoor {
        /// Its name.
        name: String,
    },
    /// `open` of an open door.
    #[error("`{container}` is already open")]
    AlreadyOpen {
        /// The container.
        container: String,
    },
    /// `close` of a closed door.
    #[error("`{container}` is already closed")]
    AlreadyClosed {
        /// The container.
        container: String,
    },
    /// The gripper is not at the door's handle.
    #[error("the gripper is not at the door of `{container}`: move to it first")]
    NotAtDoor {
        /// The container.
        container: String,
    },
    /// A refusal read back from a record: its message only.
    #[error("{0}")]
    Recorded(String),
}

fn action_names() -> String {
    ACTIONS.iter().map(|(n, _)| *n).collect::<Vec<&str>>().join(", ")
}

fn plural(n: &usize) -> &'static str {
    if *n == 1 { "" } else { "s" }
}

fn was_were(n: &usize) -> &'static str {
    if *n == 1 { "was" } else { "were" }
}

impl PartialEq for Refusal {
    /// Refusals are equal when their messages are (see the type's documentation).
    fn eq(&self, other: &Refusal) -> bool {
        self.to_string() == other.to_string()
    }
}

impl Eq for Refusal {}

impl Serialize for Refusal {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for Refusal {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Refusal, D::Error> {
        String::deserialize(deserializer).map(Refusal::Recorded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_say_the_physical_reason_in_words() {
        let r = Refusal::Misaligned {
            object: "dipstick".into(),
            place: "dipstick_tube".into(),
            off_rad: 1.2,
        };
        assert_eq!(
            r.to_string(),
            "`dipstick` is not aligned with `dipstick_tube`: it is held 69° off the tube's axis (grasp it upright)"
        );
        let r = Refusal::StillFixed {
            object: "cap".into(),
            mount: "oil_port".into(),
            unfix: Unfix::Unscrew,
        };
        assert_eq!(
            r.to_string(),
            "the gripper holds `cap`, which is still fixed in `oil_port`: unscrew it first"
        );
        let r = Refusal::Arity { action: "grasp".into(), takes: 1, given: 2 };
        assert_eq!(r.to_string(), "`grasp` takes 1 argument, but 2 were given");
        let r = Refusal::Arity { action: "pour".into(), takes: 2, given: 1 };
        assert_eq!(r.to_string(), "`pour` takes 2 arguments, but 1 was given");
        let r = Refusal::ObjectNotPlace { object: "cap".into(), role: PlaceRole::Port };
        assert_eq!(r.to_string(), "`cap` is an object, not a port to pour into");
        let r = Refusal::NoSuchThing { name: "spoon".into(), known: vec!["a".into(), "b".into()] };
        assert_eq!(r.to_string(), "there is no `spoon` in the scene (known: a, b)");
    }

    #[test]
    fn a_refusal_serialises_as_its_message_and_reads_back_equal() {
        let r = Refusal::PortClosed { place: "oil_port".into(), cap: "cap".into() };
        let json = serde_json::to_string(&r).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(json, "\"`oil_port` is closed by `cap`: unscrew it first\"");
        let back: Refusal = serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, Refusal::Recorded(r.to_string()));
        assert_eq!(back, r);
        assert_eq!(back.to_string(), r.to_string());
        assert_ne!(back, Refusal::NoInspectZone);
    }
}
