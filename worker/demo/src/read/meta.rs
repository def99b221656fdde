//! `demo.json`, section by section: each top-level key decoded on its own (serde,
//! [`super::wire`]), then checked (format and version, names, units, the camera, keyframes
//! against the tracked objects), in the file format's order.

use std::collections::BTreeSet;

use serde_json::Value;

use super::wire::{
    CameraWire, Checked, Count, DescriptionWire, Finite, FramesWire, KeyframeWire, Names, Obj,
    TaskWire, Text, UnitsWire, kind,
};
use super::{Check, json};
use crate::format::{
    CameraInfo, Description, FORMAT, FramesInfo, Intrinsics, SourceRecord, TRAJECTORY_FILE,
    TaskInfo, Units, VERSION,
};
use crate::keyframes::{Keyframe, Reason};

/// What `demo.json` says, section by section (`None`: the section has defects).
pub(super) struct MetaParts {
    pub task: Option<TaskInfo>,
    /// `tracked_objects`, or the task's objects without the gripper.
    pub tracked: Option<Vec<String>>,
    pub articulations: Option<Vec<String>>,
    pub units: Units,
    pub rate_hz: Option<f64>,
    pub camera: Option<CameraInfo>,
    pub trajectory: Option<String>,
    pub frames: Option<FramesInfo>,
    /// The keyframes given (`None`: absent, computed later).
    pub keyframes: Option<Option<Vec<Keyframe>>>,
    pub source: SourceRecord,
}

/// Reads the sections of `demo.json` (`bytes`); `None` if it is not a JSON object.
pub(super) fn read(c: &mut Check<'_>, bytes: &[u8]) -> Option<MetaParts> {
    let value = json(bytes, c)?;
    let m = c.object(&value, "$")?;
    match c.required(m, "$", "format").and_then(|x| c.decode::<Text>(x, "$.format")) {
        Some(Text(f)) if f == FORMAT => {}
        Some(Text(f)) => c.bad("$.format", format!("is `{f}`, expected `{FORMAT}`")),
        None => {}
    }
    match c.required(m, "$", "version").and_then(|x| c.decode::<Count>(x, "$.version")) {
        Some(Count(v)) if v == u64::from(VERSION) => {}
        Some(Count(v)) => c.bad(
            "$.version",
            format!("version {v} is not supported (this pddl-art reads version {VERSION})"),
        ),
        None => {}
    }
    let task = c.required(m, "$", "task").and_then(|x| task(c, x));
    let tracked: Option<Vec<String>> = match m.get("tracked_objects") {
        Some(v) => names(c, v, "$.tracked_objects"),
        None => task
            .as_ref()
            .map(|t| t.objects.iter().filter(|o| o.as_str() != "gripper").cloned().collect()),
    };
    if let (Some(t), Some(tr)) = (&task, &tracked) {
        for (k, o) in t.objects.iter().enumerate() {
            if o != "gripper" && !tr.contains(o) {
                c.bad(
                    &format!("$.task.objects[{k}]"),
                    format!("task object `{o}` is not tracked in the trajectory"),
                );
            }
        }
    }
    let articulations = match m.get("articulations") {
        Some(v) => names(c, v, "$.articulations"),
        None => Some(Vec::new()),
    };
    if let Some(v) = c.required(m, "$", "units") {
        check_units(c, v);
    }
    let rate_hz = c.required(m, "$", "rate_hz").and_then(|x| c.decode::<Finite>(x, "$.rate_hz"));
    if rate_hz.as_ref().is_some_and(|r| r.0 <= 0.0) {
        c.bad("$.rate_hz", "must be positive");
    }
    let camera = c.required(m, "$", "camera").and_then(|x| camera(c, x));
    let trajectory = match m.get("trajectory") {
        Some(v) => c.decode::<Text>(v, "$.trajectory").map(|t| t.0),
        None => Some(TRAJECTORY_FILE.to_string()),
    };
    let frames = c.required(m, "$", "frames").and_then(|x| frames(c, x));
    let tracked_set: BTreeSet<String> = tracked.clone().unwrap_or_default().into_iter().collect();
    let keyframes = m.get("keyframes").map(|v| keyframes(c, v, &tracked_set));
    let source = m.get("source").map(|v| source(c, v)).unwrap_or_default();
    Some(MetaParts {
        task,
        tracked,
        articulations,
        units: Units::default(),
        rate_hz: rate_hz.map(|r| r.0),
        camera,
        trajectory,
        frames,
        keyframes,
        source,
    })
}

/// The names of `list` (at `path`): every one that is not a text or not a name, and every
/// one listed twice, is a defect; the names are kept (twice if listed twice), the others left
/// out.
fn checked_names(c: &mut Check<'_>, Names(list): Names, path: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut seen = BTreeSet::new();
    for (k, n) in list.into_iter().enumerate() {
        let p = format!("{path}[{k}]");
        let Some(n) = c.leaf(Checked(n), &p) else { continue };
        if c.is_name(&n, &p) {
            if !seen.insert(n.clone()) {
                c.bad(&p, format!("`{n}` is listed twice"));
            }
            out.push(n);
        }
    }
    out
}

/// The section `v` at `path` as a list of names.
fn names(c: &mut Check<'_>, v: &Value, path: &str) -> Option<Vec<String>> {
    let list = c.decode(v, path)?;
    Some(checked_names(c, list, path))
}

/// A name, if it is one (`path`: where it is).
fn name(c: &mut Check<'_>, text: Option<Checked<Text>>, path: &str) -> Option<String> {
    c.leaf(text?, path).map(|t| t.0).filter(|n| c.is_name(n, path))
}

fn task(c: &mut Check<'_>, v: &Value) -> Option<TaskInfo> {
    let Obj(t): Obj<TaskWire> = c.decode(v, "$.task")?;
    let id = name(c, t.id, "$.task.id");
    let scene = name(c, t.scene, "$.task.scene");
    let description = match t.description {
        DescriptionWire::Text(text) => Some(Description::Text(text)),
        DescriptionWire::Parts(p) => {
            let mut part = |key: &str, text: Checked<Text>| {
                c.leaf(text, &format!("$.task.description.{key}")).map(|t| t.0)
            };
            let (a, b) = (part("summary", p.summary), part("initial_state", p.initial_state));
            let (o, s) = (part("objects", p.objects), part("success", p.success));
            Some(Description::Parts { summary: a?, initial_state: b?, objects: o?, success: s? })
        }
    };
    let actions = checked_names(c, t.actions, "$.task.actions");
    if actions.is_empty() {
        c.bad("$.task.actions", "lists no action names");
    }
    let objects = checked_names(c, t.objects, "$.task.objects");
    Some(TaskInfo { id, scene, description: description?, actions, objects })
}

fn check_units(c: &mut Check<'_>, v: &Value) {
    let Some(Obj(u)): Option<Obj<UnitsWire>> = c.decode(v, "$.units") else { return };
    let want = Units::default();
    for (key, got, expected, word) in [
        ("length", u.length, &want.length, "metres"),
        ("angle", u.angle, &want.angle, "radians"),
        ("quaternion", u.quaternion, &want.quaternion, "quaternions x y z w"),
        ("time", u.time, &want.time, "seconds"),
    ] {
        let path = format!("$.units.{key}");
        if let Some(Text(s)) = c.leaf(got, &path)
            && &s != expected
        {
            c.bad(&path, format!("is `{s}`; demos are in {word} (`{expected}`)"));
        }
    }
}

fn camera(c: &mut Check<'_>, v: &Value) -> Option<CameraInfo> {
    let Obj(cam): Obj<CameraWire> = c.decode(v, "$.camera")?;
    let mut size = |key: &str, n: Checked<Count>| {
        let path = format!("$.camera.{key}");
        let Count(n) = c.leaf(n, &path)?;
        match u32::try_from(n) {
            Ok(px) if px > 0 && px <= 16384 => Some(px),
            _ => {
                c.bad(&path, format!("{n} pixels is not a usable image size (1..16384)"));
                None
            }
        }
    };
    let (width_px, height_px) = (size("width_px", cam.width_px), size("height_px", cam.height_px));
    let Obj(i) = cam.intrinsics;
    let mut get = |key: &str, x: Checked<Finite>, positive: bool| {
        let path = format!("$.camera.intrinsics.{key}");
        let Finite(x) = c.leaf(x, &path)?;
        if positive && x <= 0.0 {
            c.bad(&path, format!("{x} must be positive"));
            return None;
        }
        Some(x)
    };
    let (fx, fy) = (get("fx", i.fx, true), get("fy", i.fy, true));
    let (cx, cy) = (get("cx", i.cx, false), get("cy", i.cy, false));
    let pose = c.pose(cam.world_from_camera.0, "$.camera.world_from_camera");
    Some(CameraInfo {
        width_px: width_px?,
        height_px: height_px?,
        intrinsics: Intrinsics { fx: fx?, fy: fy?, cx: cx?, cy: cy? },
        world_from_camera: pose?,
    })
}

fn frames(c: &mut Check<'_>, v: &Value) -> Option<FramesInfo> {
    let Obj(f): Obj<FramesWire> = c.decode(v, "$.frames")?;
    let dir = c.leaf(f.dir, "$.frames.dir");
    let count = c.leaf(f.count, "$.frames.count");
    Some(FramesInfo { dir: dir?.0, count: count?.0 as usize })
}

/// The keyframes given, each its own section; `None` if `keyframes` is not an array.
fn keyframes(c: &mut Check<'_>, v: &Value, tracked: &BTreeSet<String>) -> Option<Vec<Keyframe>> {
    let Value::Array(items) = v else {
        c.bad("$.keyframes", format!("is {}, expected an array", kind(v)));
        return None;
    };
    let mut out = Vec::new();
    for (k, item) in items.iter().enumerate() {
        let path = format!("$.keyframes[{k}]");
        let Some(Obj(kf)): Option<Obj<KeyframeWire>> = c.decode(item, &path) else { continue };
        let sample = c.leaf(kf.sample, &format!("{path}.sample"));
        let t_s = c.leaf(kf.t_s, &format!("{path}.t_s"));
        let object = name(c, kf.object, &format!("{path}.object"));
        if let Some(o) = &object
            && !tracked.contains(o)
        {
            c.bad(&format!("{path}.object"), format!("unknown object `{o}`"));
        }
        let reason = c.leaf(kf.reason, &format!("{path}.reason")).map(|r| r.0);
        let reason = match (reason.as_deref(), object) {
            (Some("gripper_closes"), _) => Some(Reason::GripperCloses),
            (Some("gripper_opens"), _) => Some(Reason::GripperOpens),
            (Some("near"), Some(object)) => Some(Reason::Near { object }),
            (Some("starts_moving"), Some(object)) => Some(Reason::StartsMoving { object }),
            (Some("stops_moving"), Some(object)) => Some(Reason::StopsMoving { object }),
            (Some(r @ ("near" | "starts_moving" | "stops_moving")), None) => {
                c.bad(&path, format!("a `{r}` keyframe needs an `object`"));
                None
            }
            (Some(r), _) => {
                c.bad(
                    &format!("{path}.reason"),
                    format!("unknown reason `{r}` (gripper_closes, gripper_opens, near, starts_moving, stops_moving)"),
                );
                None
            }
            (None, _) => None,
        };
        if let (Some(Count(sample)), Some(Finite(t_s)), Some(reason)) = (sample, t_s, reason) {
            out.push(Keyframe { sample: sample as usize, t_s, reason });
        }
    }
    Some(out)
}

/// `source`, decoded by serde as it stands in the file (its message quoted whole).
fn source(c: &mut Check<'_>, v: &Value) -> SourceRecord {
    match serde_json::from_value::<SourceRecord>(v.clone()) {
        Ok(s) => s,
        Err(e) => {
            c.bad("$.source", format!("is not a source record: {e}"));
            SourceRecord::default()
        }
    }
}
