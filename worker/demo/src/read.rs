//! Reading a demo: every defect is found and reported with its file, line (for the
//! trajectory) and JSON path, e.g. `trajectory.jsonl:12: $.objects.cap.xyzw: not a unit
//! quaternion (norm 0.930)`. Nothing here panics on any input.

use std::collections::{BTreeMap, BTreeSet};

use serde_json::{Map, Value};

use crate::files::{Files, under};
use crate::format::{
    CameraInfo, Demo, Description, FORMAT, FRAMES_DIR, Frame, FramesInfo, Intrinsics, META_FILE,
    Meta, PoseRecord, Source, StepSpan, TRAJECTORY_FILE, TaskInfo, TrajectoryPoint, Units, VERSION,
    frame_file,
};
use crate::keyframes::{Keyframe, Reason, keyframes};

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

    fn kind(v: &Value) -> &'static str {
        match v {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Object(_) => "an object",
        }
    }

    fn object<'v>(&mut self, v: &'v Value, path: &str) -> Option<&'v Map<String, Value>> {
        match v {
            Value::Object(m) => Some(m),
            other => {
                self.bad(path, format!("is {}, expected an object", Check::kind(other)));
                None
            }
        }
    }

    fn field<'v>(&mut self, m: &'v Map<String, Value>, path: &str, key: &str) -> Option<&'v Value> {
        let v = m.get(key);
        if v.is_none() {
            self.bad(path, format!("missing field `{key}`"));
        }
        v
    }

    fn string(&mut self, v: &Value, path: &str) -> Option<String> {
        match v {
            Value::String(s) => Some(s.clone()),
            other => {
                self.bad(path, format!("is {}, expected a string", Check::kind(other)));
                None
            }
        }
    }

    fn name(&mut self, v: &Value, path: &str) -> Option<String> {
        let s = self.string(v, path)?;
        if s.is_empty() || s.chars().any(|c| c.is_whitespace() || c == '(' || c == ')') {
            self.bad(path, format!("`{s}` is not a name (no spaces or parentheses, not empty)"));
            return None;
        }
        Some(s)
    }

    fn number(&mut self, v: &Value, path: &str) -> Option<f64> {
        match v {
            Value::Number(n) => match n.as_f64() {
                Some(x) if x.is_finite() => Some(x),
                _ => {
                    self.bad(path, format!("{n} is not a finite number"));
                    None
                }
            },
            Value::String(s)
                if ["nan", "inf", "-inf", "infinity", "-infinity"]
                    .contains(&s.to_ascii_lowercase().as_str()) =>
            {
                self.bad(path, format!("is `{s}`: every number must be finite"));
                None
            }
            other => {
                self.bad(path, format!("is {}, expected a number", Check::kind(other)));
                None
            }
        }
    }

    fn count(&mut self, v: &Value, path: &str) -> Option<u64> {
        match v.as_u64() {
            Some(n) => Some(n),
            None => {
                self.bad(path, format!("is {v}, expected a whole number ≥ 0"));
                None
            }
        }
    }

    fn numbers<const N: usize>(&mut self, v: &Value, path: &str) -> Option<[f64; N]> {
        let Value::Array(items) = v else {
            self.bad(path, format!("is {}, expected an array of {N} numbers", Check::kind(v)));
            return None;
        };
        if items.len() != N {
            self.bad(path, format!("has {} numbers, expected {N}", items.len()));
            return None;
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (k, item) in items.iter().enumerate() {
            match self.number(item, &format!("{path}[{k}]")) {
                Some(x) => out[k] = x,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn pose(&mut self, v: &Value, path: &str) -> Option<PoseRecord> {
        let m = self.object(v, path)?;
        let xyz = self
            .field(m, path, "xyz_m")
            .and_then(|x| self.numbers::<3>(x, &format!("{path}.xyz_m")));
        let q =
            self.field(m, path, "xyzw").and_then(|x| self.numbers::<4>(x, &format!("{path}.xyzw")));
        if let Some(q) = q {
            let norm = libm::sqrt(q.iter().map(|x| x * x).sum::<f64>());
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

    fn names(&mut self, v: &Value, path: &str) -> Option<Vec<String>> {
        let Value::Array(items) = v else {
            self.bad(path, format!("is {}, expected an array of names", Check::kind(v)));
            return None;
        };
        let mut out = Vec::new();
        let mut seen = BTreeSet::new();
        for (k, item) in items.iter().enumerate() {
            let p = format!("{path}[{k}]");
            if let Some(n) = self.name(item, &p) {
                if !seen.insert(n.clone()) {
                    self.bad(&p, format!("`{n}` is listed twice"));
                }
                out.push(n);
            }
        }
        Some(out)
    }
}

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

fn check_units(c: &mut Check<'_>, v: &Value) -> Units {
    let want = Units::default();
    if let Some(m) = c.object(v, "$.units") {
        for (key, expected, word) in [
            ("length", &want.length, "metres"),
            ("angle", &want.angle, "radians"),
            ("quaternion", &want.quaternion, "quaternions x y z w"),
            ("time", &want.time, "seconds"),
        ] {
            let path = format!("$.units.{key}");
            if let Some(s) = c.field(m, "$.units", key).and_then(|x| c.string(x, &path))
                && &s != expected
            {
                c.bad(&path, format!("is `{s}`; demos are in {word} (`{expected}`)"));
            }
        }
    }
    want
}

fn check_task(c: &mut Check<'_>, v: &Value) -> Option<TaskInfo> {
    let m = c.object(v, "$.task")?;
    let opt =
        |c: &mut Check<'_>, key: &str| m.get(key).and_then(|x| c.name(x, &format!("$.task.{key}")));
    let id = opt(c, "id");
    let scene = opt(c, "scene");
    let description = match c.field(m, "$.task", "description") {
        Some(Value::String(s)) if !s.trim().is_empty() => Some(Description::Text(s.clone())),
        Some(Value::Object(d)) => {
            let mut part = |key: &str| {
                let path = format!("$.task.description.{key}");
                c.field(d, "$.task.description", key).and_then(|x| c.string(x, &path))
            };
            let (a, b, o, s) =
                (part("summary"), part("initial_state"), part("objects"), part("success"));
            Some(Description::Parts { summary: a?, initial_state: b?, objects: o?, success: s? })
        }
        Some(other) => {
            c.bad(
                "$.task.description",
                format!("is {}, expected a text or the four parts", Check::kind(other)),
            );
            None
        }
        None => None,
    };
    let actions = c.field(m, "$.task", "actions").and_then(|x| c.names(x, "$.task.actions"));
    if actions.as_ref().is_some_and(Vec::is_empty) {
        c.bad("$.task.actions", "lists no action names");
    }
    let objects = c.field(m, "$.task", "objects").and_then(|x| c.names(x, "$.task.objects"));
    Some(TaskInfo { id, scene, description: description?, actions: actions?, objects: objects? })
}

fn check_camera(c: &mut Check<'_>, v: &Value) -> Option<CameraInfo> {
    let m = c.object(v, "$.camera")?;
    let mut size = |key: &str| {
        let path = format!("$.camera.{key}");
        let n = c.field(m, "$.camera", key).and_then(|x| c.count(x, &path))?;
        match u32::try_from(n) {
            Ok(n) if n > 0 && n <= 16384 => Some(n),
            _ => {
                c.bad(&path, format!("{n} pixels is not a usable image size (1..16384)"));
                None
            }
        }
    };
    let (width_px, height_px) = (size("width_px"), size("height_px"));
    let intrinsics = c.field(m, "$.camera", "intrinsics").and_then(|x| {
        let im = c.object(x, "$.camera.intrinsics")?;
        let mut get = |key: &str, positive: bool| {
            let path = format!("$.camera.intrinsics.{key}");
            let x = c.field(im, "$.camera.intrinsics", key).and_then(|x| c.number(x, &path))?;
            if positive && x <= 0.0 {
                c.bad(&path, format!("{x} must be positive"));
                return None;
            }
            Some(x)
        };
        let (fx, fy, cx, cy) =
            (get("fx", true), get("fy", true), get("cx", false), get("cy", false));
        Some(Intrinsics { fx: fx?, fy: fy?, cx: cx?, cy: cy? })
    });
    let pose = c
        .field(m, "$.camera", "world_from_camera")
        .and_then(|x| c.pose(x, "$.camera.world_from_camera"));
    Some(CameraInfo {
        width_px: width_px?,
        height_px: height_px?,
        intrinsics: intrinsics?,
        world_from_camera: pose?,
    })
}

fn check_keyframes(
    c: &mut Check<'_>,
    v: &Value,
    tracked: &BTreeSet<String>,
) -> Option<Vec<Keyframe>> {
    let Value::Array(items) = v else {
        c.bad("$.keyframes", format!("is {}, expected an array", Check::kind(v)));
        return None;
    };
    let mut out = Vec::new();
    for (k, item) in items.iter().enumerate() {
        let path = format!("$.keyframes[{k}]");
        let Some(m) = c.object(item, &path) else { continue };
        let sample =
            c.field(m, &path, "sample").and_then(|x| c.count(x, &format!("{path}.sample")));
        let t_s = c.field(m, &path, "t_s").and_then(|x| c.number(x, &format!("{path}.t_s")));
        let object = m.get("object").and_then(|x| c.name(x, &format!("{path}.object")));
        if let Some(o) = &object
            && !tracked.contains(o)
        {
            c.bad(&format!("{path}.object"), format!("unknown object `{o}`"));
        }
        let reason =
            c.field(m, &path, "reason").and_then(|x| c.string(x, &format!("{path}.reason")));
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
        if let (Some(sample), Some(t_s), Some(reason)) = (sample, t_s, reason) {
            out.push(Keyframe { sample: sample as usize, t_s, reason });
        }
    }
    Some(out)
}

fn check_source(c: &mut Check<'_>, v: &Value) -> Source {
    match serde_json::from_value::<Source>(v.clone()) {
        Ok(s) => s,
        Err(e) => {
            c.bad("$.source", format!("is not a source record: {e}"));
            Source::default()
        }
    }
}

/// What the trajectory lines are checked against.
struct Expect<'a> {
    tracked: &'a BTreeSet<String>,
    articulations: &'a BTreeSet<String>,
    frame_count: Option<usize>,
}

fn check_point(c: &mut Check<'_>, v: &Value, expect: &Expect<'_>) -> Option<TrajectoryPoint> {
    let m = c.object(v, "$")?;
    let t_s = c.field(m, "$", "t_s").and_then(|x| c.number(x, "$.t_s"));
    let ee = c.field(m, "$", "ee").and_then(|x| c.pose(x, "$.ee"));
    let gripper = c.field(m, "$", "gripper").and_then(|x| c.number(x, "$.gripper"));
    if let Some(g) = gripper
        && !(0.0..=1.0).contains(&g)
    {
        c.bad("$.gripper", format!("{g} is outside 0 (closed) .. 1 (open)"));
    }
    let mut objects = BTreeMap::new();
    if let Some(om) = c.field(m, "$", "objects").and_then(|x| c.object(x, "$.objects")) {
        for (name, pose) in om {
            let path = format!("$.objects.{name}");
            if !expect.tracked.contains(name) {
                let known: Vec<&str> = expect.tracked.iter().map(String::as_str).collect();
                c.bad(&path, format!("unknown object `{name}` (tracked: {})", known.join(", ")));
                continue;
            }
            if let Some(p) = c.pose(pose, &path) {
                objects.insert(name.clone(), p);
            }
        }
        for name in expect.tracked.iter().filter(|n| !om.contains_key(*n)) {
            c.bad("$.objects", format!("missing object `{name}`"));
        }
    }
    let mut articulations = BTreeMap::new();
    match m.get("articulations") {
        Some(v) => {
            if let Some(am) = c.object(v, "$.articulations") {
                for (name, angle) in am {
                    let path = format!("$.articulations.{name}");
                    if !expect.articulations.contains(name) {
                        c.bad(&path, format!("unknown articulation `{name}`"));
                    } else if let Some(a) = c.number(angle, &path) {
                        articulations.insert(name.clone(), a);
                    }
                }
                for name in expect.articulations.iter().filter(|n| !am.contains_key(*n)) {
                    c.bad("$.articulations", format!("missing articulation `{name}`"));
                }
            }
        }
        None if !expect.articulations.is_empty() => c.bad("$", "missing field `articulations`"),
        None => {}
    }
    let frame = match m.get("frame") {
        None | Some(Value::Null) => None,
        Some(v) => c.count(v, "$.frame").map(|f| f as usize),
    };
    if let (Some(f), Some(n)) = (frame, expect.frame_count)
        && f >= n
    {
        c.bad("$.frame", format!("frame {f} does not exist (frames.count is {n})"));
    }
    Some(TrajectoryPoint { t_s: t_s?, ee: ee?, gripper: gripper?, objects, articulations, frame })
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

/// Reads and validates a demo from its files.
pub fn read_demo(files: &Files) -> Result<Demo, DemoError> {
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

fn read_into(files: &Files, defects: &mut Vec<Defect>) -> Option<Demo> {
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
    let meta_value = json(meta_bytes, &mut c)?;
    let m = c.object(&meta_value, "$")?;
    match c.field(m, "$", "format").and_then(|x| c.string(x, "$.format")) {
        Some(f) if f == FORMAT => {}
        Some(f) => c.bad("$.format", format!("is `{f}`, expected `{FORMAT}`")),
        None => {}
    }
    match c.field(m, "$", "version").and_then(|x| c.count(x, "$.version")) {
        Some(v) if v == u64::from(VERSION) => {}
        Some(v) => c.bad(
            "$.version",
            format!("version {v} is not supported (this pddl-art reads version {VERSION})"),
        ),
        None => {}
    }
    let task = c.field(m, "$", "task").and_then(|x| check_task(&mut c, x));
    let tracked: Option<Vec<String>> = match m.get("tracked_objects") {
        Some(v) => c.names(v, "$.tracked_objects"),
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
        Some(v) => c.names(v, "$.articulations"),
        None => Some(Vec::new()),
    };
    let units = match c.field(m, "$", "units") {
        Some(v) => check_units(&mut c, v),
        None => Units::default(),
    };
    let rate_hz = c.field(m, "$", "rate_hz").and_then(|x| c.number(x, "$.rate_hz"));
    if rate_hz.is_some_and(|r| r <= 0.0) {
        c.bad("$.rate_hz", "must be positive");
    }
    let camera = c.field(m, "$", "camera").and_then(|x| check_camera(&mut c, x));
    let trajectory_file = match m.get("trajectory") {
        Some(v) => c.string(v, "$.trajectory"),
        None => Some(TRAJECTORY_FILE.to_string()),
    };
    let frames = c.field(m, "$", "frames").and_then(|x| {
        let fm = c.object(x, "$.frames")?;
        let dir = match fm.get("dir") {
            Some(v) => c.string(v, "$.frames.dir"),
            None => Some(FRAMES_DIR.to_string()),
        };
        let count = c.field(fm, "$.frames", "count").and_then(|v| c.count(v, "$.frames.count"));
        Some(FramesInfo { dir: dir?, count: count? as usize })
    });
    let tracked_set: BTreeSet<String> = tracked.clone().unwrap_or_default().into_iter().collect();
    let given_keyframes = m.get("keyframes").map(|v| check_keyframes(&mut c, v, &tracked_set));
    let source = m.get("source").map(|v| check_source(&mut c, v)).unwrap_or_default();

    // The trajectory.
    let articulation_set: BTreeSet<String> =
        articulations.clone().unwrap_or_default().into_iter().collect();
    let expect = Expect {
        tracked: &tracked_set,
        articulations: &articulation_set,
        frame_count: frames.as_ref().map(|f| f.count),
    };
    let mut trajectory = Vec::new();
    let mut trajectory_ok = false;
    if let Some(name) = &trajectory_file {
        match files.get(name) {
            None => c.bad("$.trajectory", format!("the trajectory file `{name}` is missing")),
            Some(bytes) => {
                trajectory_ok = true;
                let Ok(text) = std::str::from_utf8(bytes) else {
                    defects.push(Defect {
                        file: name.clone(),
                        line: None,
                        path: String::new(),
                        message: "not UTF-8 text".into(),
                    });
                    return None;
                };
                let mut last_t: Option<f64> = None;
                let mut last_frame: Option<usize> = None;
                for (k, line) in text.lines().enumerate() {
                    if line.trim().is_empty() {
                        continue;
                    }
                    let mut lc =
                        Check { file: name.clone(), line: Some(k + 1), defects: &mut *defects };
                    let Some(v) = json(line.as_bytes(), &mut lc) else {
                        trajectory_ok = false;
                        continue;
                    };
                    let Some(p) = check_point(&mut lc, &v, &expect) else {
                        trajectory_ok = false;
                        continue;
                    };
                    if let Some(prev) = last_t
                        && p.t_s <= prev
                    {
                        lc.bad(
                            "$.t_s",
                            format!(
                                "time {} s is not after the previous sample's {} s",
                                p.t_s, prev
                            ),
                        );
                    }
                    if let Some(f) = p.frame {
                        match last_frame {
                            Some(prev) if f != prev + 1 => {
                                lc.bad("$.frame", format!("frame {f} follows frame {prev}; frames must be referenced in order, each once"))
                            }
                            None if f != 0 => lc.bad("$.frame", format!("the first frame referenced is {f}, not 0")),
                            _ => {}
                        }
                        last_frame = Some(f);
                    }
                    last_t = Some(p.t_s);
                    trajectory.push(p);
                }
                if trajectory.is_empty() && trajectory_ok {
                    defects.push(Defect {
                        file: name.clone(),
                        line: None,
                        path: String::new(),
                        message: "holds no samples".into(),
                    });
                }
            }
        }
    }

    // The frames.
    let mut frame_list = Vec::new();
    if let (Some(info), Some(cam)) = (&frames, &camera) {
        let present = under(files, &info.dir);
        let referenced: Vec<(usize, usize)> =
            trajectory.iter().enumerate().filter_map(|(k, p)| p.frame.map(|f| (f, k))).collect();
        if trajectory_ok && referenced.len() != info.count {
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
        let expected: BTreeSet<String> = (0..info.count).map(frame_file).collect();
        for (name, _) in &present {
            if !expected.contains(*name) {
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
            match by_name.get(name.as_str()) {
                None => defects.push(Defect {
                    file,
                    line: None,
                    path: String::new(),
                    message: "missing frame".into(),
                }),
                Some(bytes) => match png_size(bytes) {
                    None => defects.push(Defect {
                        file,
                        line: None,
                        path: String::new(),
                        message: "not a PNG image".into(),
                    }),
                    Some((w, h)) if (w, h) != (cam.width_px, cam.height_px) => {
                        defects.push(Defect {
                            file,
                            line: None,
                            path: String::new(),
                            message: format!(
                                "is {w}x{h} pixels, but the camera is {}x{}",
                                cam.width_px, cam.height_px
                            ),
                        })
                    }
                    Some(_) => frame_list.push(Frame { index, sample, png: bytes.to_vec() }),
                },
            }
        }
    }
    if !defects.is_empty() {
        return None;
    }
    let task = task?;
    let tracked = tracked?;
    let keyframes = match given_keyframes {
        Some(k) => k?,
        None => {
            let objects: Vec<String> =
                task.objects.iter().filter(|o| o.as_str() != "gripper").cloned().collect();
            keyframes(&trajectory, &objects)
        }
    };
    if let Some(bad) = keyframes.iter().find(|k| k.sample >= trajectory.len()) {
        defects.push(Defect {
            file: META_FILE.into(),
            line: None,
            path: "$.keyframes".into(),
            message: format!(
                "keyframe at sample {} is past the trajectory's {} samples",
                bad.sample,
                trajectory.len()
            ),
        });
        return None;
    }
    let steps_ok =
        source.steps.iter().all(|s: &StepSpan| s.start <= s.end && s.end < trajectory.len());
    if !steps_ok {
        defects.push(Defect {
            file: META_FILE.into(),
            line: None,
            path: "$.source.steps".into(),
            message: "a step's sample range is outside the trajectory".into(),
        });
        return None;
    }
    let meta = Meta {
        format: FORMAT.into(),
        version: VERSION,
        task,
        tracked_objects: tracked,
        articulations: articulations?,
        units,
        rate_hz: rate_hz?,
        camera: camera?,
        trajectory: trajectory_file?,
        frames: frames?,
        keyframes,
        source,
    };
    Some(Demo { meta, trajectory, frames: frame_list })
}
