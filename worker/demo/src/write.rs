//! Writing a demo as files: `demo.json` (pretty), `trajectory.jsonl`, `frames/*.png`. The
//! annotations go into `demo.json` as `source.steps`, the last key of `source`.

use serde::Serialize;

use crate::annotations::Annotations;
use crate::files::Files;
use crate::format::{
    CameraInfo, Demo, FramesInfo, META_FILE, Meta, SourceRecord, TaskInfo, Units, frame_file,
};
use crate::keyframes::Keyframe;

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

/// `demo.json` as the file holds it: [`Meta`], with the annotations in `source`.
#[derive(Serialize)]
struct MetaRecord<'a> {
    format: &'a str,
    version: u32,
    task: &'a TaskInfo,
    tracked_objects: &'a [String],
    articulations: &'a [String],
    units: &'a Units,
    rate_hz: f64,
    camera: &'a CameraInfo,
    trajectory: &'a str,
    frames: &'a FramesInfo,
    keyframes: &'a [Keyframe],
    source: SourceRecord,
}

impl<'a> MetaRecord<'a> {
    fn new(meta: &'a Meta, annotations: &Annotations) -> MetaRecord<'a> {
        MetaRecord {
            format: &meta.format,
            version: meta.version,
            task: &meta.task,
            tracked_objects: &meta.tracked_objects,
            articulations: &meta.articulations,
            units: &meta.units,
            rate_hz: meta.rate_hz,
            camera: &meta.camera,
            trajectory: &meta.trajectory,
            frames: &meta.frames,
            keyframes: &meta.keyframes,
            source: SourceRecord::new(&meta.source, annotations),
        }
    }
}

/// The files of `demo` with its `annotations`.
pub fn to_files(demo: &Demo, annotations: &Annotations) -> Result<Files, WriteError> {
    let mut files = Files::new();
    let meta = serde_json::to_vec_pretty(&MetaRecord::new(&demo.meta, annotations))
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
