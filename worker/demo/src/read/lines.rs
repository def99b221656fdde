//! `trajectory.jsonl`, line by line: each field of a line (and each object's pose, each
//! articulation's angle) decoded on its own, checked against what `demo.json` declares, and
//! the lines against each other (increasing times, frames referenced in order).

use std::collections::{BTreeMap, BTreeSet};

use serde_json::{Map, Value};

use super::meta::MetaParts;
use super::wire::{Count, Finite, Obj, PoseWire};
use super::{Check, Defect, json};
use crate::files::Files;
use crate::format::{PoseRecord, TrajectoryPoint};

/// The trajectory's samples that have no defects of their own.
pub(super) struct Trajectory {
    pub points: Vec<TrajectoryPoint>,
    /// Whether every line was read (the frame count can then be compared).
    pub ok: bool,
}

/// What the trajectory lines are checked against.
struct Expect<'a> {
    tracked: &'a BTreeSet<String>,
    articulations: &'a BTreeSet<String>,
    frame_count: Option<usize>,
}

/// Reads the trajectory file `demo.json` names (`c` reports on `demo.json`); `None` if it is
/// not text (nothing more is checked then).
pub(super) fn read(c: &mut Check<'_>, files: &Files, parts: &MetaParts) -> Option<Trajectory> {
    let mut trajectory = Trajectory { points: Vec::new(), ok: false };
    let Some(name) = &parts.trajectory else { return Some(trajectory) };
    let Some(bytes) = files.get(name) else {
        c.bad("$.trajectory", format!("the trajectory file `{name}` is missing"));
        return Some(trajectory);
    };
    trajectory.ok = true;
    let defects = &mut *c.defects;
    let Ok(text) = std::str::from_utf8(bytes) else {
        defects.push(whole_file(name, "not UTF-8 text"));
        return None;
    };
    let tracked: BTreeSet<String> = parts.tracked.clone().unwrap_or_default().into_iter().collect();
    let articulations: BTreeSet<String> =
        parts.articulations.clone().unwrap_or_default().into_iter().collect();
    let expect = Expect {
        tracked: &tracked,
        articulations: &articulations,
        frame_count: parts.frames.as_ref().map(|f| f.count),
    };
    let mut last_t: Option<f64> = None;
    let mut last_frame: Option<usize> = None;
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut lc = Check { file: name.clone(), line: Some(k + 1), defects: &mut *defects };
        let Some(p) = json(line.as_bytes(), &mut lc).and_then(|v| point(&mut lc, &v, &expect))
        else {
            trajectory.ok = false;
            continue;
        };
        if let Some(prev) = last_t
            && p.t_s <= prev
        {
            lc.bad(
                "$.t_s",
                format!("time {} s is not after the previous sample's {} s", p.t_s, prev),
            );
        }
        if let Some(f) = p.frame {
            match last_frame {
                Some(prev) if prev.checked_add(1) != Some(f) => lc.bad(
                    "$.frame",
                    format!("frame {f} follows frame {prev}; frames must be referenced in order, each once"),
                ),
                None if f != 0 => {
                    lc.bad("$.frame", format!("the first frame referenced is {f}, not 0"))
                }
                _ => {}
            }
            last_frame = Some(f);
        }
        last_t = Some(p.t_s);
        trajectory.points.push(p);
    }
    if trajectory.points.is_empty() && trajectory.ok {
        defects.push(whole_file(name, "holds no samples"));
    }
    Some(trajectory)
}

fn whole_file(name: &str, message: &str) -> Defect {
    Defect { file: name.to_string(), line: None, path: String::new(), message: message.into() }
}

/// The pose section `v` at `path`, decoded and checked.
fn pose(c: &mut Check<'_>, v: &Value, path: &str) -> Option<PoseRecord> {
    let Obj(p): Obj<PoseWire> = c.decode(v, path)?;
    c.pose(p, path)
}

/// One line (`v`); `None` if its time, end effector or gripper has defects.
fn point(c: &mut Check<'_>, v: &Value, expect: &Expect<'_>) -> Option<TrajectoryPoint> {
    let m = c.object(v, "$")?;
    let t_s = c.required(m, "$", "t_s").and_then(|x| c.decode::<Finite>(x, "$.t_s"));
    let ee = c.required(m, "$", "ee").and_then(|x| pose(c, x, "$.ee"));
    let gripper = c.required(m, "$", "gripper").and_then(|x| c.decode::<Finite>(x, "$.gripper"));
    if let Some(Finite(g)) = gripper
        && !(0.0..=1.0).contains(&g)
    {
        c.bad("$.gripper", format!("{g} is outside 0 (closed) .. 1 (open)"));
    }
    let objects = match c.required(m, "$", "objects").and_then(|x| c.object(x, "$.objects")) {
        Some(om) => objects(c, om, expect),
        None => BTreeMap::new(),
    };
    let articulations = match m.get("articulations") {
        Some(v) => match c.object(v, "$.articulations") {
            Some(am) => articulations(c, am, expect),
            None => BTreeMap::new(),
        },
        None => {
            if !expect.articulations.is_empty() {
                c.bad("$", "missing field `articulations`");
            }
            BTreeMap::new()
        }
    };
    let frame = match m.get("frame") {
        None => None,
        Some(v) => c.decode::<Option<Count>>(v, "$.frame").flatten().map(|f| f.0 as usize),
    };
    if let (Some(f), Some(n)) = (frame, expect.frame_count)
        && f >= n
    {
        c.bad("$.frame", format!("frame {f} does not exist (frames.count is {n})"));
    }
    Some(TrajectoryPoint {
        t_s: t_s?.0,
        ee: ee?,
        gripper: gripper?.0,
        objects,
        articulations,
        frame,
    })
}

/// The tracked objects' poses of a line, each its own section; every unknown and every
/// missing object is a defect.
fn objects(
    c: &mut Check<'_>,
    om: &Map<String, Value>,
    expect: &Expect<'_>,
) -> BTreeMap<String, PoseRecord> {
    let mut objects = BTreeMap::new();
    for (name, v) in om {
        let path = format!("$.objects.{name}");
        if !expect.tracked.contains(name) {
            let known: Vec<&str> = expect.tracked.iter().map(String::as_str).collect();
            c.bad(&path, format!("unknown object `{name}` (tracked: {})", known.join(", ")));
            continue;
        }
        if let Some(p) = pose(c, v, &path) {
            objects.insert(name.clone(), p);
        }
    }
    for name in expect.tracked.iter().filter(|n| !om.contains_key(*n)) {
        c.bad("$.objects", format!("missing object `{name}`"));
    }
    objects
}

/// The articulations' angles of a line, each its own section; every unknown and every
/// missing articulation is a defect.
fn articulations(
    c: &mut Check<'_>,
    am: &Map<String, Value>,
    expect: &Expect<'_>,
) -> BTreeMap<String, f64> {
    let mut articulations = BTreeMap::new();
    for (name, v) in am {
        let path = format!("$.articulations.{name}");
        if !expect.articulations.contains(name) {
            c.bad(&path, format!("unknown articulation `{name}`"));
        } else if let Some(Finite(a)) = c.decode(v, &path) {
            articulations.insert(name.clone(), a);
        }
    }
    for name in expect.articulations.iter().filter(|n| !am.contains_key(*n)) {
        c.bad("$.articulations", format!("missing articulation `{name}`"));
    }
    articulations
}
