//! What the page asks of the worker.

use serde::{Deserialize, Serialize};

/// A message from the page to the worker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ToWorker {
    /// The first message: the page's protocol version and build id.
    Hello {
        /// [`crate::PROTOCOL_VERSION`] as the page knows it.
        protocol: u32,
        /// The page's build id.
        build: String,
    },
    /// List the built-in tasks.
    ListTasks,
    /// Start a run; its messages carry `run`.
    Start {
        /// The page's id for this run.
        run: u64,
        /// What to run.
        request: StartRun,
    },
    /// Stop the run `run` at its next check (a search that does not yield is ended by the
    /// page restarting the worker).
    Cancel {
        /// The run.
        run: u64,
    },
    /// The 3D view's tracks of a finished run opened from its record (a shared run, a record
    /// file): the worker loads `source` (a built-in task is recorded again from its seed)
    /// and answers [`crate::FromWorker::Tracks`] with `run`, or `Failed`.
    TracksOf {
        /// The page's id for this request.
        run: u64,
        /// The run record, as `pddl-art run` writes it.
        record: serde_json::Value,
        /// Where its demonstration comes from.
        source: RunSource,
    },
    /// The picture a [`crate::FromWorker::Render`] asked for (the page holds the GPU).
    Rendered {
        /// The request's id.
        request: u64,
        /// The PNG, or why there is none.
        picture: Picture,
    },
}

/// A picture the page rendered for the worker.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Picture {
    /// The PNG.
    Png {
        /// Its bytes.
        #[serde(with = "base64_bytes")]
        bytes: Vec<u8>,
    },
    /// It could not be rendered.
    Failed {
        /// Why, in words.
        reason: String,
    },
}

/// One run's inputs, as the CLI's `run` takes them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartRun {
    /// Where the demonstration comes from.
    pub source: RunSource,
    /// A provider spec, as `--provider` takes it (`builtin`, `builtin-mistakes`,
    /// `openai/gpt-4o`, ...).
    pub provider: String,
    /// A method name, as `--method` takes it.
    pub method: String,
    /// Correction rounds per check.
    pub rounds: u32,
    /// Predicate questions in flight at once.
    pub concurrency: u32,
    /// Seeds the simulated mistakes.
    pub seed: u64,
    /// The user's own draft, checked and corrected instead of a generated one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_from: Option<Draft>,
}

impl StartRun {
    /// The offline default: the built-in provider, PDDL-ART, one round, four at once.
    pub fn offline(source: RunSource) -> StartRun {
        StartRun {
            source,
            provider: "builtin".into(),
            method: "pddl-art".into(),
            rounds: 1,
            concurrency: 4,
            seed: 0,
            start_from: None,
        }
    }
}

/// A domain and problem the user brings.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Draft {
    /// The domain's text.
    pub domain: String,
    /// The problem's text.
    pub problem: String,
}

/// Where a run's demonstration comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunSource {
    /// A built-in task, its expert recorded in the worker.
    Task {
        /// The task's id.
        id: String,
        /// The style's seed.
        seed: u64,
        /// The style (`human`, `exact`).
        style: String,
        /// Frames per second.
        fps: f64,
    },
    /// The files of a dropped demo folder.
    Files {
        /// Each file with its path inside the folder.
        files: Vec<DemoFileBytes>,
    },
    /// A dropped `.zip` of a demo.
    Zip {
        /// The archive.
        #[serde(with = "base64_bytes")]
        bytes: Vec<u8>,
    },
}

/// One file of an uploaded demo.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DemoFileBytes {
    /// The path inside the demo folder (`demo.json`, `frames/000000.png`).
    pub path: String,
    /// The file's bytes.
    #[serde(with = "base64_bytes")]
    pub bytes: Vec<u8>,
}

/// Bytes as standard base64 text (JSON has no bytes).
pub(crate) mod base64_bytes {
    use base64::Engine;
    use base64::engine::general_purpose::STANDARD;
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&STANDARD.encode(bytes))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        let text = String::deserialize(d)?;
        STANDARD.decode(text.as_bytes()).map_err(|e| D::Error::custom(format!("not base64: {e}")))
    }
}
