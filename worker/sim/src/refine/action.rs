//! The actions Λ knows: a step read once into an [`Action`], its name known and its arity
//! checked.

use super::Step;
use super::refusal::Refusal;

/// The actions Λ knows, with their arities. Tasks name a subset of them as their library.
pub const ACTIONS: &[(&str, usize)] = &[
    ("move_to", 1),
    ("grasp", 1),
    ("release", 1),
    ("place", 2),
    ("pull_out", 1),
    ("insert", 2),
    ("inspect", 1),
    ("unscrew", 1),
    ("screw", 2),
    ("pour", 2),
    ("open", 1),
    ("close", 1),
];

/// A step of one of the [`ACTIONS`], with its arguments named (as written in the step).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action<'a> {
    /// `(move_to target)`: to an object's pre-grasp pose, or to a place.
    MoveTo {
        /// An object or a place.
        target: &'a str,
    },
    /// `(grasp object)`, from its pre-grasp pose.
    Grasp {
        /// The object.
        object: &'a str,
    },
    /// `(release object)`: open the gripper where it is.
    Release {
        /// The held object.
        object: &'a str,
    },
    /// `(place object place)`: on a surface or into a container.
    Place {
        /// The held object.
        object: &'a str,
        /// The surface or container.
        place: &'a str,
    },
    /// `(pull_out object)`: out of its tube.
    PullOut {
        /// The held dipstick.
        object: &'a str,
    },
    /// `(insert object tube)`.
    Insert {
        /// The held object.
        object: &'a str,
        /// The tube.
        tube: &'a str,
    },
    /// `(inspect object)`: turn it in the inspection zone.
    Inspect {
        /// The held object.
        object: &'a str,
    },
    /// `(unscrew object)`: off its thread.
    Unscrew {
        /// The held, threaded object.
        object: &'a str,
    },
    /// `(screw object thread)`.
    Screw {
        /// The held, threaded object.
        object: &'a str,
        /// The thread.
        thread: &'a str,
    },
    /// `(pour object port)`.
    Pour {
        /// The held container.
        object: &'a str,
        /// The oil port.
        port: &'a str,
    },
    /// `(open container)`: its door.
    Open {
        /// The container.
        container: &'a str,
    },
    /// `(close container)`: its door.
    Close {
        /// The container.
        container: &'a str,
    },
}

impl<'a> Action<'a> {
    /// The action of `step`, or why there is none: no such action, or the wrong number of
    /// arguments.
    pub fn parse(step: &'a Step) -> Result<Action<'a>, Refusal> {
        use Action::*;
        let args: Vec<&str> = step.args.iter().map(String::as_str).collect();
        Ok(match (step.name.as_str(), args.as_slice()) {
            ("move_to", &[target]) => MoveTo { target },
            ("grasp", &[object]) => Grasp { object },
            ("release", &[object]) => Release { object },
            ("place", &[object, place]) => Place { object, place },
            ("pull_out", &[object]) => PullOut { object },
            ("insert", &[object, tube]) => Insert { object, tube },
            ("inspect", &[object]) => Inspect { object },
            ("unscrew", &[object]) => Unscrew { object },
            ("screw", &[object, thread]) => Screw { object, thread },
            ("pour", &[object, port]) => Pour { object, port },
            ("open", &[container]) => Open { container },
            ("close", &[container]) => Close { container },
            (name, _) => {
                return Err(match ACTIONS.iter().find(|(n, _)| *n == name) {
                    Some(&(_, takes)) => {
                        Refusal::Arity { action: name.to_string(), takes, given: args.len() }
                    }
                    None => Refusal::NoSuchAction { action: name.to_string() },
                });
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_parses_at_its_arity_and_only_there() {
        let names = ["a", "b", "c"];
        for &(name, arity) in ACTIONS {
            let step = Step::new(name, &names[..arity]);
            assert!(Action::parse(&step).is_ok(), "{step}");
            for wrong in [arity - 1, arity + 1] {
                let step = Step::new(name, &names[..wrong]);
                assert_eq!(
                    Action::parse(&step),
                    Err(Refusal::Arity { action: name.into(), takes: arity, given: wrong }),
                    "{step}"
                );
            }
        }
        let step = Step::new("place", &["milk", "counter"]);
        assert_eq!(Action::parse(&step), Ok(Action::Place { object: "milk", place: "counter" }));
    }

    #[test]
    fn arity_and_unknown_actions_are_refused_in_words() {
        let why = |name: &str, args: &[&str]| {
            Action::parse(&Step::new(name, args)).map(|_| ()).unwrap_err().to_string()
        };
        assert_eq!(why("insert", &["dipstick"]), "`insert` takes 2 arguments, but 1 was given");
        assert_eq!(why("grasp", &[]), "`grasp` takes 1 argument, but 0 were given");
        assert_eq!(why("open", &["a", "b"]), "`open` takes 1 argument, but 2 were given");
        assert_eq!(
            why("fly_to", &["fridge"]),
            "the robot has no action `fly_to` (it can: move_to, grasp, release, place, pull_out, insert, inspect, unscrew, screw, pour, open, close)"
        );
        // Names are matched as written (steps are lowercased when read).
        assert!(why("Grasp", &["milk"]).starts_with("the robot has no action `Grasp`"));
    }
}
