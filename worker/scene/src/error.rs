//! The errors of the scene vocabulary: an unusable scene file, an unusable camera.

/// Why a scene file is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The text is not a scene file.
    #[error("scene `{name}` is not valid JSON for a scene: {message}")]
    Json {
        /// The scene's file or name.
        name: String,
        /// serde's message (with line and column).
        message: String,
    },
    /// A reference to something the scene does not have, or a bad value.
    #[error("scene `{scene}`: {message}")]
    Invalid {
        /// The scene's name.
        scene: String,
        /// What is wrong, naming the entry.
        message: String,
    },
}

/// Why a camera cannot be used (a zero-sized image, a degenerate eye, target or up, bad
/// clipping distances, field of view or intrinsics). The renderer reports it as an invalid
/// scene.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct CameraError {
    /// What is wrong, as a sentence.
    pub reason: String,
}

impl CameraError {
    /// A camera error with the given reason.
    pub(crate) fn new(reason: impl Into<String>) -> CameraError {
        CameraError { reason: reason.into() }
    }
}
