//! Reading a demo: every defect is reported with its file, line (for the trajectory) and JSON
//! path, e.g. `trajectory.jsonl:12: $.objects.cap.xyzw: not a unit quaternion (norm 0.930)`.
//! Nothing here panics on any input.
//!
//! Each file is parsed as JSON, then decoded section by section (each top-level key of
//! `demo.json`, each keyframe, each field of a trajectory line, each object's pose) by serde
//! into the types of `read/wire.rs`, so that a defect in one section does not hide another's. A
//! section's first structural defect (a missing field, a value that is not the object or
//! array the format has there) stops the section and is reported with its path
//! (`serde_path_to_error`); a leaf of the wrong kind is kept for the validation. A typed
//! validation then checks each decoded section in the file's order: its leaves (reported at
//! their paths), units, ranges, unit quaternions and names; and the whole demo: increasing
//! times, frames referenced in order, present and PNG of the camera's size, keyframes and
//! annotated steps within the trajectory.

mod lines;
mod meta;
mod wire;

use std::collections::BTreeMap;

use serde::Deserialize;
use serde_json::{Map, Value};

use crate::annotations::{Annotations, DemoFile};
use crate::files::{Files, under};
use crate::format::{
    CameraInfo, Demo, FORMAT, FRAMES_DIR, Frame, FramesInfo, META_FILE, Meta, PoseRecord,
    TRAJECTORY_FILE, TrajectoryPoint, VERSION, frame_file,
};
use crate::keyframes::keyframes;

use self::lines::Trajectory;
use self::meta::MetaParts;
use self::wire::{Checked, Numbers, PoseWire, kind};

/// At most this many defects are listed (the rest are counted).
const MAX_DEFECTS: usize = 50;
/// How far a quaternion's norm may be from 1.
const UNIT_TOLERANCE: f64 = 1e-3;

/// One thing wrong with a demo.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Defect {
    /// The file, relative to the demo's root.
    pub file: String,
    /// The line (1-based), in JSON Lines files.
    pub line: Option<usize>,
    /// The JSON path (`$.camera.intrinsics.fx`), or empty for the whole file.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for Defect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if !self.path.is_empty() {
            write!(f, ": {}", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Why a demo cannot be used: its defects.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct DemoError {
    /// The defects found (at most 50).
    pub defects: Vec<Defect>,
    /// How many more there were.
    pub more: usize,
}

impl std::fmt::Display for DemoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.defects.len() + self.more;
        write!(f, "the demo has {n} defect{}:", if n == 1 { "" } else { "s" })?;
        for d in &self.defects {
            write!(f, "\n  {d}")?;
        }
        if self.more > 0 {
            write!(f, "\n  ... and {} more", self.more)?;
        }
        Ok(())
    }
}

/// Collects defects for one file (and line).
struct Check<'d> {
    file: String,
    line: Option<usize>,
    defects: &'d mut Vec<Defect>,
}

impl Check<'_> {
    fn bad(&mut self, path: &str, message: impl Into<String>) {
        self.defects.push(Defect {
            file: self.file.clone(),
            line: self.line,
            path: path.to_string(),
            message: message.into(),
        });
    }

    /// Decodes the section `v` (at `path`) as `T`, or reports its first defect where it is.
    fn decode<'v, T: Deserialize<'v>>(&mut self, v: &'v Value, path: &str) -> Option<T> {
        match serde_path_to_error::deserialize(v) {
            Ok(t) => Some(t),
            Err(e) => {
                let mut at = path.to_string();
                for segment in e.path() {
                    match segment {
                        serde_path_to_error::Segment::Seq { index } => at += &format!("[{index}]"),
                        serde_path_to_error::Segment::Map { key }
                        | serde_path_to_error::Segment::Enum { variant: key } => {
                            at += &format!(".{key}");
                        }
                        serde_path_to_error::Segment::Unknown => at += ".?",
                    }
                }
                self.bad(&at, e.inner().to_string());
                None
            }
        }
    }

    /// The value of a leaf at `path`, or its defect reported there.
    fn leaf<T>(&mut self, leaf: Checked<T>, path: &str) -> Option<T> {
        match leaf.0 {
            Ok(t) => Some(t),
            Err(message) => {
                self.bad(path, message);
                None
            }
        }
    }

    /// The numbers of an array at `path`, or the defect of each one that is not a number.
    fn numbers<const N: usize>(&mut self, numbers: Numbers<N>, path: &str) -> Option<[f64; N]> {
        let mut out = [0.0; N];
        let mut ok = true;
        for (k, (x, to)) in numbers.0.into_iter().zip(&mut out).enumerate() {
            match self.leaf(Checked(x), &format!("{path}[{k}]")) {
                Some(x) => *to = x,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// A decoded pose (at `path`): its numbers, and a quaternion of unit norm.
    fn pose(&mut self, pose: PoseWire, path: &str) -> Option<PoseRecord> {
        let xyz = self.numbers(pose.xyz_m, &format!("{path}.xyz_m"));
        let q = self.numbers(pose.xyzw, &format!("{path}.xyzw"));
        if let Some(q) = q {
            let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > UNIT_TOLERANCE {
                self.bad(
                    &format!("{path}.xyzw"),
                    format!("not a unit quaternion (norm {norm:.3})"),
                );
                return None;
            }
        }
        Some(PoseRecord { xyz_m: xyz?, xyzw: q? })
    }

    /// `v` as the object whose keys are sections.
    fn object<'v>(&mut self, v: &'v Value, path: &str) -> Option<&'v Map<String, Value>> {
        match v {
            Value::Object(m) => Some(m),
            other => {
                self.bad(path, format!("is {}, expected an object", kind(other)));
                None
            }
        }
    }

    /// The section `key` of the object at `path`, which must be there.
    fn required<'v>(
        &mut self,
        m: &'v Map<String, Value>,
        path: &str,
        key: &str,
    ) -> Option<&'v Value> {
        let v = m.get(key);
        if v.is_none() {
            self.bad(path, format!("missing field `{key}`"));
        }
        v
    }

    /// Whether `name` (at `path`) is a name; a defect if not.
    fn is_name(&mut self, name: &str, path: &str) -> bool {
        let ok =
            !name.is_empty() && !name.chars().any(|c| c.is_whitespace() || c == '(' || c == ')');
        if !ok {
            self.bad(path, format!("`{name}` is not a name (no spaces or parentheses, not empty)"));
        }
        ok
    }
}

/// The file `bytes` as JSON, or a defect that says where it is not.
fn json(bytes: &[u8], c: &mut Check<'_>) -> Option<Value> {
    match serde_json::from_slice::<Value>(bytes) {
        Ok(v) => Some(v),
        Err(e) => {
            let hint = if e.is_syntax() {
                " (NaN and Infinity are not JSON; every number must be finite)"
            } else {
                ""
            };
            let line = c.line.unwrap_or(e.line());
            c.defects.push(Defect {
                file: c.file.clone(),
                line: Some(line),
                path: String::new(),
                message: format!("not valid JSON: {e}{hint}"),
            });
            None
        }
    }
}

fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
    const SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    if bytes.len() < 24 || &bytes[..8] != SIGNATURE || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    Some((w, h))
}

/// Reads and validates a demo from its files: the demo and, apart, its annotations.
pub fn read_demo(files: &Files) -> Result<DemoFile, DemoError> {
    let mut defects = Vec::new();
    let demo = read_into(files, &mut defects);
    match demo {
        Some(d) if defects.is_empty() => Ok(d),
        _ => {
            let more = defects.len().saturating_sub(MAX_DEFECTS);
            defects.truncate(MAX_DEFECTS);
            if defects.is_empty() {
                defects.push(Defect {
                    file: META_FILE.into(),
                    line: None,
                    path: String::new(),
                    message: "unusable".into(),
                });
            }
            Err(DemoError { defects, more })
        }
    }
}

/// Files over the demo format's limits, as defects (the edges check sizes before reading;
/// files that arrive in memory are held to the same limits before anything is parsed).
fn oversized(files: &Files, defects: &mut Vec<Defect>) {
    use crate::archive::{MAX_FILE_BYTES, MAX_UNPACKED_BYTES};
    let mut total: u64 = 0;
    for (name, bytes) in files {
        let size = bytes.len() as u64;
        total = total.saturating_add(size);
        if size > MAX_FILE_BYTES {
            defects.push(Defect {
                file: name.clone(),
                line: None,
                path: String::new(),
                message: format!(
                    "holds {size} bytes (a demo's file may hold at most {MAX_FILE_BYTES})"
                ),
            });
        }
    }
    if total > MAX_UNPACKED_BYTES {
        defects.push(Defect {
            file: META_FILE.into(),
            line: None,
            path: String::new(),
            message: format!(
                "the demo's files hold {total} bytes in all (at most {MAX_UNPACKED_BYTES})"
            ),
        });
    }
}

fn read_into(files: &Files, defects: &mut Vec<Defect>) -> Option<DemoFile> {
    oversized(files, defects);
    if !defects.is_empty() {
        return None;
    }
    let Some(meta_bytes) = files.get(META_FILE) else {
        let present: Vec<&str> = files.keys().take(8).map(String::as_str).collect();
        defects.push(Defect {
            file: META_FILE.into(),
            line: None,
            path: String::new(),
            message: format!(
                "missing: a demo is a folder or zip with {META_FILE}, {TRAJECTORY_FILE} and {FRAMES_DIR}/ (found: {})",
                if present.is_empty() { "nothing".to_string() } else { present.join(", ") }
            ),
        });
        return None;
    };
    let mut c = Check { file: META_FILE.into(), line: None, defects: &mut *defects };
    let parts = meta::read(&mut c, meta_bytes)?;
    let trajectory = lines::read(&mut c, files, &parts)?;
    let frames = match (&parts.frames, &parts.camera) {
        (Some(info), Some(camera)) => check_frames(files, info, camera, &trajectory, defects),
        _ => Vec::new(),
    };
    if !defects.is_empty() {
        return None;
    }
    finish(parts, trajectory.points, frames, defects)
}

/// Whether `name` is the file of one of the first `count` frames (`frame_file(k)`, `k <
/// count`), without listing them.
fn is_frame_file(name: &str, count: usize) -> bool {
    let Some(stem) = name.strip_suffix(".png") else { return false };
    if stem.len() < 6 || !stem.bytes().all(|b| b.is_ascii_digit()) {
        return false;
    }
    stem.parse::<usize>().is_ok_and(|k| k < count && frame_file(k) == name)
}

/// The frames the trajectory references: present, PNG, of the camera's size, and nothing else
/// in the frames' folder.
fn check_frames(
    files: &Files,
    info: &FramesInfo,
    camera: &CameraInfo,
    trajectory: &Trajectory,
    defects: &mut Vec<Defect>,
) -> Vec<Frame> {
    let mut frame_list = Vec::new();
    let present = under(files, &info.dir);
    let referenced: Vec<(usize, usize)> =
        trajectory.points.iter().enumerate().filter_map(|(k, p)| p.frame.map(|f| (f, k))).collect();
    if trajectory.ok && referenced.len() != info.count {
        defects.push(Defect {
            file: META_FILE.into(),
            line: None,
            path: "$.frames.count".into(),
            message: format!(
                "says {} frames but the trajectory references {}",
                info.count,
                referenced.len()
            ),
        });
    }
    for (name, _) in &present {
        if !is_frame_file(name, info.count) {
            defects.push(Defect {
                file: format!("{}/{name}", info.dir),
                line: None,
                path: String::new(),
                message: format!(
                    "unexpected file (frames are {} .. {})",
                    frame_file(0),
                    frame_file(info.count.saturating_sub(1))
                ),
            });
        }
    }
    let by_name: BTreeMap<&str, &[u8]> = present.into_iter().collect();
    for (index, sample) in referenced {
        let name = frame_file(index);
        let file = format!("{}/{name}", info.dir);
        let mut bad = |message: String| {
            defects.push(Defect { file: file.clone(), line: None, path: String::new(), message });
        };
        match by_name.get(name.as_str()) {
            None => bad("missing frame".into()),
            Some(bytes) => match png_size(bytes) {
                None => bad("not a PNG image".into()),
                Some((w, h)) if (w, h) != (camera.width_px, camera.height_px) => bad(format!(
                    "is {w}x{h} pixels, but the camera is {}x{}",
                    camera.width_px, camera.height_px
                )),
                Some(_) => frame_list.push(Frame { index, sample, png: bytes.to_vec() }),
            },
        }
    }
    frame_list
}

/// The demo of sections without defects: keyframes (computed if absent) and annotated steps
/// checked against the trajectory.
fn finish(
    parts: MetaParts,
    trajectory: Vec<TrajectoryPoint>,
    frames: Vec<Frame>,
    defects: &mut Vec<Defect>,
) -> Option<DemoFile> {
    let task = parts.task?;
    let tracked = parts.tracked?;
    let keyframes = match parts.keyframes {
        Some(k) => k?,
        None => {
            let objects: Vec<String> =
                task.objects.iter().filter(|o| o.as_str() != "gripper").cloned().collect();
            keyframes(&trajectory, &objects)
        }
    };
    let mut bad = |path: &str, message: String| {
        defects.push(Defect { file: META_FILE.into(), line: None, path: path.into(), message });
    };
    if let Some(k) = keyframes.iter().find(|k| k.sample >= trajectory.len()) {
        bad(
            "$.keyframes",
            format!(
                "keyframe at sample {} is past the trajectory's {} samples",
                k.sample,
                trajectory.len()
            ),
        );
        return None;
    }
    let (source, annotations): (_, Annotations) = parts.source.split();
    if !annotations.steps.iter().all(|s| s.start <= s.end && s.end < trajectory.len()) {
        bad("$.source.steps", "a step's sample range is outside the trajectory".into());
        return None;
    }
    let meta = Meta {
        format: FORMAT.into(),
        version: VERSION,
        task,
        tracked_objects: tracked,
        articulations: parts.articulations?,
        units: parts.units,
        rate_hz: parts.rate_hz?,
        camera: parts.camera?,
        trajectory: parts.trajectory?,
        frames: parts.frames?,
        keyframes,
        source,
    };
    Some(DemoFile { demo: Demo { meta, trajectory, frames }, annotations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_files_are_recognised_without_listing_them() {
        assert!(is_frame_file("000000.png", 1));
        assert!(!is_frame_file("000001.png", 1));
        assert!(is_frame_file("1234567.png", usize::MAX));
        assert!(!is_frame_file("0000001.png", usize::MAX));
        assert!(!is_frame_file("00001.png", 10));
        assert!(!is_frame_file("+00001.png", 10));
        assert!(!is_frame_file("000001.PNG", 10));
        assert!(!is_frame_file("notes.txt", 10));
        for k in [0, 9, 10, 999_999, 1_000_000] {
            assert!(is_frame_file(&frame_file(k), k + 1) && !is_frame_file(&frame_file(k), k));
        }
    }

    #[test]
    fn files_in_memory_over_the_limits_are_refused_before_parsing() {
        let limit = crate::archive::MAX_FILE_BYTES as usize;
        let files: Files = [
            ("demo.json".to_string(), b"{".to_vec()),
            ("frames/000000.png".to_string(), vec![0; limit + 1]),
        ]
        .into();
        let e = read_demo(&files).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            e.contains(&format!(
                "frames/000000.png: holds {} bytes (a demo's file may hold at most {limit})",
                limit + 1
            )),
            "{e}"
        );
        assert!(!e.contains("demo.json"), "nothing was parsed: {e}");
    }

    #[test]
    fn a_missing_demo_json_names_what_is_there() {
        let files: Files = [("x.txt".to_string(), vec![1])].into();
        let e = read_demo(&files).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            e.contains("demo.json: missing: a demo is a folder or zip")
                && e.contains("(found: x.txt)"),
            "{e}"
        );
    }

    /// A small demo's `demo.json` with `frames.count` of `count`.
    fn meta(count: &str) -> Vec<u8> {
        format!(
            r#"{{"format": "pddl-art-demo", "version": 1, "task": {{"description": "d",
            "actions": ["a"], "objects": ["gripper"]}}, "tracked_objects": [], "units": {{"length": "m",
            "angle": "rad", "quaternion": "xyzw", "time": "s"}}, "rate_hz": 30, "camera": {{
            "width_px": 1, "height_px": 1, "intrinsics": {{"fx": 1, "fy": 1, "cx": 0, "cy": 0}},
            "world_from_camera": {{"xyz_m": [0, 0, 0], "xyzw": [0, 0, 0, 1]}}}}, "frames": {{"count": {count}}}}}"#
        )
        .into_bytes()
    }

    #[test]
    fn absurd_frame_numbers_are_defects_not_crashes() {
        let line = |t: f64, frame: &str| {
            format!(
                r#"{{"t_s": {t}, "ee": {{"xyz_m": [0, 0, 0], "xyzw": [0, 0, 0, 1]}}, "gripper": 1, "objects": {{}}, "frame": {frame}}}"#
            )
        };
        let lines = [line(0.0, "18446744073709551615"), line(0.1, "0")].join("\n");
        let files: Files = [
            ("demo.json".to_string(), meta("18446744073709551615")),
            ("trajectory.jsonl".to_string(), lines.into_bytes()),
            ("frames/000000.png".to_string(), vec![1]),
        ]
        .into();
        let e = read_demo(&files).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("the first frame referenced is 18446744073709551615, not 0"), "{e}");
        assert!(e.contains("frame 0 follows frame 18446744073709551615"), "{e}");
        assert!(e.contains("frames/000000.png: not a PNG image"), "{e}");
    }

    #[test]
    fn sections_report_their_defects_apart() {
        let meta = br#"{"format": "pddl-art-demo", "version": 1, "task": {"description": "d",
            "actions": ["a"], "objects": ["gripper"]}, "tracked_objects": [], "units": {"length": "m",
            "angle": "rad", "quaternion": "xyzw", "time": "s"}, "rate_hz": "fast", "camera": {
            "width_px": 0, "height_px": 4, "intrinsics": {"fx": 1, "fy": 1, "cx": 0, "cy": 0},
            "world_from_camera": {"xyz_m": [0, 0, 0], "xyzw": [0, 0, 0, 1]}}, "frames": {"count": 0}}"#;
        let files: Files = [
            ("demo.json".to_string(), meta.to_vec()),
            ("trajectory.jsonl".to_string(), b"{\"t_s\": 0}\n".to_vec()),
        ]
        .into();
        let e = read_demo(&files).err().map(|e| e.to_string()).unwrap_or_default();
        assert_eq!(
            e,
            "the demo has 5 defects:\n  demo.json: $.rate_hz: is a string, expected a number\n  \
             demo.json: $.camera.width_px: 0 pixels is not a usable image size (1..16384)\n  \
             trajectory.jsonl:1: $: missing field `ee`\n  trajectory.jsonl:1: $: missing field `gripper`\n  \
             trajectory.jsonl:1: $: missing field `objects`"
        );
    }
}
