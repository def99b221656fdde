//! Writing a demo as files: `demo.json` (pretty), `trajectory.jsonl`, `frames/*.png`.

use crate::files::Files;
use crate::format::{Demo, META_FILE, frame_file};

/// Why a demo cannot be written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WriteError {
    /// Serialising failed (a number that JSON cannot hold).
    #[error("cannot write {file}: {message}")]
    Json {
        /// The file.
        file: String,
        /// serde's message.
        message: String,
    },
}

/// The files of `demo`.
pub fn to_files(demo: &Demo) -> Result<Files, WriteError> {
    let mut files = Files::new();
    let meta = serde_json::to_vec_pretty(&demo.meta)
        .map_err(|e| WriteError::Json { file: META_FILE.into(), message: e.to_string() })?;
    files.insert(META_FILE.into(), meta);
    let mut lines = Vec::new();
    for (k, p) in demo.trajectory.iter().enumerate() {
        serde_json::to_writer(&mut lines, p).map_err(|e| WriteError::Json {
            file: format!("{}:{}", demo.meta.trajectory, k + 1),
            message: e.to_string(),
        })?;
        lines.push(b'\n');
    }
    files.insert(demo.meta.trajectory.clone(), lines);
    for f in &demo.frames {
        files.insert(format!("{}/{}", demo.meta.frames.dir, frame_file(f.index)), f.png.clone());
    }
    Ok(files)
}
