//! Why a run could not be started or finished; each kind has its exit code at the CLI.

/// Why a run could not be started or finished.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The request is wrong (an unknown task or method, a combination that cannot run).
    #[error("{0}")]
    Usage(String),
    /// A file the request names holds the wrong thing (a run record, scripted fixtures).
    #[error("{0}")]
    BadInput(String),
    /// The demo has defects (each with its file, line and JSON path).
    #[error("{0}")]
    Demo(#[from] demo::DemoError),
    /// The demo's zip archive is unusable.
    #[error("{0}")]
    Archive(String),
    /// Frames are needed and cannot be rendered.
    #[error("{0}")]
    Render(String),
    /// Recording the task's expert failed (a bug in pddl-art's data).
    #[error(transparent)]
    Record(#[from] record::RecordError),
    /// The run was cancelled before the pipeline started (a cancelled pipeline ends with its
    /// record, which says so).
    #[error("the run was cancelled")]
    Cancelled,
}
