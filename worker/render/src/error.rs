//! The errors of building a renderer, drawing a scene and encoding images.

/// Why a scene could not be drawn or an image not be encoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RenderError {
    /// The scene cannot be drawn as given (bad camera, degenerate pose, negative size).
    #[error("invalid scene: {reason}")]
    InvalidScene {
        /// What is wrong, as a sentence.
        reason: String,
    },
    /// No graphics adapter is available (natively: install Mesa's lavapipe, the Debian
    /// package `mesa-vulkan-drivers`, or set `WGPU_BACKEND=gl` with llvmpipe).
    #[error("no graphics adapter: {reason}")]
    NoAdapter {
        /// What wgpu reported.
        reason: String,
    },
    /// The adapter refused to create a device.
    #[error("cannot create a graphics device: {reason}")]
    RequestDevice {
        /// What wgpu reported.
        reason: String,
    },
    /// The GPU reported an error (validation, out of memory, lost device) while drawing.
    #[error("GPU error: {reason}")]
    Gpu {
        /// What wgpu reported.
        reason: String,
    },
    /// Reading the rendered pixels back failed.
    #[error("cannot read the image back: {reason}")]
    Readback {
        /// What went wrong.
        reason: String,
    },
    /// Encoding or decoding a PNG failed.
    #[error("PNG error: {reason}")]
    Png {
        /// What the png crate reported.
        reason: String,
    },
    /// The canvas cannot be used (browser only).
    #[error("canvas error: {reason}")]
    Canvas {
        /// What went wrong.
        reason: String,
    },
}

impl From<scene::CameraError> for RenderError {
    /// A camera that cannot be used makes the scene invalid.
    fn from(e: scene::CameraError) -> RenderError {
        RenderError::InvalidScene { reason: e.reason }
    }
}

impl RenderError {
    /// An [`RenderError::InvalidScene`] with the given reason.
    pub(crate) fn invalid(reason: impl Into<String>) -> RenderError {
        RenderError::InvalidScene { reason: reason.into() }
    }
}
