//! The messages between the browser page and the engine's Web Worker.
//!
//! The page and the worker are two wasm binaries built together; they speak JSON text
//! (one message per `postMessage`) in the types below. The first message is the page's
//! [`ToWorker::Hello`] with its [`PROTOCOL_VERSION`] and build id; the worker answers
//! [`FromWorker::Ready`] only if both match its own ([`check_hello`]), and otherwise
//! [`FromWorker::Refused`], so a cached stale worker never pairs with a new page.
//!
//! This crate depends on serde and `scene` (drawable data, scalar maths) only: the page links
//! it without the engine (no parser, planner or physics). What the engine produces travels
//! as data: run records and events in their JSON form (the record format the CLI writes),
//! progress as small typed values, and the motions the 3D view draws as [`Tracks`] (poses,
//! never physics).

mod exchange;
mod from_worker;
mod to_worker;
pub mod track;

pub use exchange::{Exchange, ShownMessage, ShownPart};
pub use from_worker::{FailureKind, FromWorker, RunProgress, TaskSummary};
pub use to_worker::{DemoFileBytes, Draft, Picture, RunSource, StartRun, ToWorker};
pub use track::{GoalLiteral, PlanStates, StepSpan, StepState, Track, Tracks};

/// The protocol's version: a message layout change increments it.
pub const PROTOCOL_VERSION: u32 = 3;

/// Why a page's hello was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Mismatch {
    /// The page speaks another protocol version.
    #[error("the page speaks protocol {page} and the worker {worker}: reload the page")]
    Protocol {
        /// The page's version.
        page: u32,
        /// The worker's version.
        worker: u32,
    },
    /// The page and the worker come from different builds.
    #[error(
        "the page is build `{page}` and the worker build `{worker}` (a cached worker?): reload the page"
    )]
    Build {
        /// The page's build id.
        page: String,
        /// The worker's build id.
        worker: String,
    },
}

/// Checks a page's hello against the worker's own build id.
pub fn check_hello(protocol: u32, build: &str, worker_build: &str) -> Result<(), Mismatch> {
    if protocol != PROTOCOL_VERSION {
        return Err(Mismatch::Protocol { page: protocol, worker: PROTOCOL_VERSION });
    }
    if build != worker_build {
        return Err(Mismatch::Build { page: build.to_owned(), worker: worker_build.to_owned() });
    }
    Ok(())
}

/// A message that could not be read, with what was wrong and where (the JSON path).
#[derive(Debug, thiserror::Error)]
#[error("unreadable message: at `{path}`: {error}")]
pub struct DecodeError {
    /// The JSON path of the defect (`.` for the whole message).
    pub path: String,
    /// What was wrong.
    pub error: serde_json::Error,
}

fn decode<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, DecodeError> {
    let mut json = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut json)
        .map_err(|e| DecodeError { path: e.path().to_string(), error: e.into_inner() })?;
    json.end().map_err(|error| DecodeError { path: ".".into(), error })?;
    Ok(value)
}

impl ToWorker {
    /// The page's first message: this protocol's version and the page's build id.
    pub fn hello(build: &str) -> ToWorker {
        ToWorker::Hello { protocol: PROTOCOL_VERSION, build: build.to_owned() }
    }

    /// The message as JSON text.
    pub fn to_json(&self) -> String {
        // Serialising these types cannot fail: every key is a string and no value is a
        // non-finite float the page could not read back (fps is checked by the engine).
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Reads a message.
    pub fn from_json(text: &str) -> Result<ToWorker, DecodeError> {
        decode(text)
    }
}

impl FromWorker {
    /// The message as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Reads a message.
    pub fn from_json(text: &str) -> Result<FromWorker, DecodeError> {
        decode(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hello_of_another_build_or_version_is_refused_with_the_reason() {
        assert_eq!(check_hello(PROTOCOL_VERSION, "b1", "b1"), Ok(()));
        let stale = check_hello(PROTOCOL_VERSION, "b2", "b1").unwrap_err();
        assert_eq!(
            stale.to_string(),
            "the page is build `b2` and the worker build `b1` (a cached worker?): reload the page"
        );
        assert!(matches!(
            check_hello(PROTOCOL_VERSION + 1, "b1", "b1"),
            Err(Mismatch::Protocol { .. })
        ));
    }

    #[test]
    fn messages_round_trip_as_json() {
        let start = ToWorker::Start {
            run: 7,
            request: StartRun::offline(RunSource::Task {
                id: "check-oil".into(),
                seed: 3,
                style: "human".into(),
                fps: 5.0,
            }),
        };
        let text = start.to_json();
        assert!(text.starts_with(r#"{"start":{"run":7,"request":{"source":{"task":{"#), "{text}");
        assert_eq!(ToWorker::from_json(&text).unwrap(), start);
        let upload = ToWorker::Start {
            run: 8,
            request: StartRun {
                source: RunSource::Files {
                    files: vec![DemoFileBytes { path: "demo.json".into(), bytes: vec![0, 1, 255] }],
                },
                ..StartRun::offline(RunSource::Zip { bytes: Vec::new() })
            },
        };
        assert_eq!(ToWorker::from_json(&upload.to_json()).unwrap(), upload);
        let progress =
            FromWorker::Progress { run: 7, progress: RunProgress::Rendering { done: 2, total: 9 } };
        assert_eq!(FromWorker::from_json(&progress.to_json()).unwrap(), progress);
        let rendered =
            ToWorker::Rendered { request: 3, picture: Picture::Png { bytes: vec![137, 80, 78] } };
        let text = rendered.to_json();
        assert_eq!(text, r#"{"rendered":{"request":3,"picture":{"kind":"png","bytes":"iVBO"}}}"#);
        assert_eq!(ToWorker::from_json(&text).unwrap(), rendered);
        let failed = ToWorker::Rendered {
            request: 4,
            picture: Picture::Failed { reason: "no WebGL2".into() },
        };
        assert_eq!(ToWorker::from_json(&failed.to_json()).unwrap(), failed);
    }

    #[test]
    fn tracks_round_trip_as_json() {
        let mut track = Track::builder();
        let cup = scene::Primitive::new(
            scene::Shape::Sphere { radius_m: 0.05 },
            scene::Pose::from_translation([0.1, 0.2, 0.3]),
            [0.9, 0.1, 0.1],
        )
        .with_label("cup");
        track.push(0, 0.0, [0.0; 3], vec![cup.clone()]);
        track.push(2, 0.1, [0.0, 0.0, 0.1], vec![cup]);
        let tracks = FromWorker::Tracks {
            run: 4,
            tracks: Box::new(Tracks {
                camera: scene::Camera::look_at(
                    [2.0, 0.0, 1.0],
                    [0.0; 3],
                    [0.0, 0.0, 1.0],
                    0.8,
                    64,
                    48,
                ),
                demo: Some(track.finish(&[2])),
                execution: None,
                steps: vec![StepSpan {
                    step: "(grasp cup)".into(),
                    demo: Some([0, 1]),
                    execution: None,
                    refused: None,
                }],
                notes: vec!["the run has no plan".into()],
                states: Some(PlanStates {
                    steps: vec![StepState {
                        before: vec!["(free)".into()],
                        added: vec!["(holding cup)".into()],
                        deleted: vec!["(free)".into()],
                        unsatisfied: vec![],
                    }],
                    end: vec!["(holding cup)".into()],
                    goals: vec![GoalLiteral { literal: "(holding cup)".into(), holds: true }],
                }),
            }),
        };
        let text = tracks.to_json();
        assert!(text.starts_with(r#"{"tracks":{"run":4,"tracks":{"camera":"#), "{text}");
        assert!(
            !text.contains("\"execution\""),
            "absent tracks and intervals are left out: {text}"
        );
        assert_eq!(FromWorker::from_json(&text).unwrap(), tracks);
    }

    #[test]
    fn garbage_is_an_error_that_says_where() {
        let err = ToWorker::from_json(r#"{"start":{"run":1,"request":{"source":{"task":{"id":"a","seed":"x","style":"human","fps":5}},"provider":"builtin","method":"pddl-art","rounds":1,"concurrency":1,"seed":0}}}"#)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("unreadable message: at `start.request.source.task.seed`"),
            "{err}"
        );
        assert!(err.contains("invalid type: string \"x\", expected u64"), "{err}");
        assert!(ToWorker::from_json(r#""list_tasks" x"#).is_err());
        assert!(ToWorker::from_json("").is_err());
        assert!(FromWorker::from_json(r#"{"nope":{}}"#).is_err());
    }
}
