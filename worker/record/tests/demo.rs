//! Demonstrations: every task records with several seeds and succeeds; the style makes the
//! demo differ from Λ's execution; keyframes mark every grasp and release; a demo survives
//! files and zip round trips; every kind of defect is reported with its file and JSON path.

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::archive::{unzip, zip};
use demo::write::to_files;
use demo::{DemoFile, Files, Reason, read_demo};
use grading::{Task, builtin_task, builtin_tasks};
use record::draft;
use record::{Style, record};

fn png(task: &Task) -> Vec<u8> {
    let c = &task.scenario.scene.camera;
    render::Image::filled(c.width_px, c.height_px, [40, 40, 40, 255]).to_png().unwrap()
}

fn demo_of(task: &Task, seed: u64, fps: f64) -> DemoFile {
    let rec = record(task, seed, &Style::human()).unwrap();
    let d = draft(task, &rec, fps);
    let frames = vec![png(task); d.frame_samples.len()];
    d.finish(frames).unwrap()
}

#[test]
fn every_task_records_with_a_human_style() {
    for task in builtin_tasks().unwrap() {
        let exact = task.scenario.execute(&task.expert_steps().unwrap()).unwrap();
        for seed in 0..3 {
            let rec = record(&task, seed, &Style::human())
                .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", task.id()));
            assert!(rec.success.success);
            // Not Λ's trajectory: a different duration and a different path.
            let ratio = rec.samples.len() as f64 / exact.samples.len() as f64;
            assert!(
                (ratio - 1.0).abs() > 0.03,
                "{} seed {seed}: same duration as Λ ({ratio:.3})",
                task.id()
            );
            let tcp = |s: &sim::Sample| [s.tcp[0], s.tcp[1], s.tcp[2]];
            let n = rec.samples.len().min(exact.samples.len());
            let mean_gap: f32 = (0..n)
                .map(|k| {
                    let (a, b) = (tcp(&rec.samples[k]), tcp(&exact.samples[k]));
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                })
                .sum::<f32>()
                / n as f32;
            assert!(
                mean_gap > 0.02,
                "{} seed {seed}: the demo follows Λ too closely ({mean_gap:.3} m)",
                task.id()
            );
        }
        let a = record(&task, 7, &Style::human()).unwrap();
        let b = record(&task, 7, &Style::human()).unwrap();
        assert_eq!(
            sim::digest(&a.samples),
            sim::digest(&b.samples),
            "{}: seeded recording is not repeatable",
            task.id()
        );
    }
}

#[test]
fn keyframes_mark_grasps_releases_and_moving_objects() {
    let task = builtin_task("oil-cap").unwrap();
    let demo = demo_of(&task, 1, 5.0).demo;
    let reasons: Vec<&Reason> = demo.meta.keyframes.iter().map(|k| &k.reason).collect();
    let count = |r: &Reason| reasons.iter().filter(|x| **x == r).count();
    // Grasp, unscrew, place (opens), grasp again, screw: two closes, at least one open.
    assert_eq!(count(&Reason::GripperCloses), 2, "{reasons:?}");
    assert!(count(&Reason::GripperOpens) >= 1, "{reasons:?}");
    let cap = "cap".to_string();
    assert!(count(&Reason::Near { object: cap.clone() }) >= 2, "{reasons:?}");
    assert!(count(&Reason::StartsMoving { object: cap.clone() }) >= 2, "{reasons:?}");
    assert!(count(&Reason::StopsMoving { object: cap }) >= 1, "{reasons:?}");
    // Every keyframe has a frame.
    for k in &demo.meta.keyframes {
        assert!(demo.trajectory[k.sample].frame.is_some(), "keyframe at {} has no frame", k.sample);
    }
}

#[test]
fn a_demo_survives_files_and_zip() {
    let task = builtin_task("check-oil").unwrap();
    let demo = demo_of(&task, 2, 2.0);
    assert!(!demo.annotations.is_empty());
    let files = to_files(&demo.demo, &demo.annotations).unwrap();
    assert_eq!(read_demo(&files).unwrap(), demo);
    let zipped = zip(&files).unwrap();
    assert_eq!(read_demo(&unzip(&zipped).unwrap()).unwrap(), demo);
    // A zip of the folder (one root directory) reads too.
    let nested: Files = files.iter().map(|(k, v)| (format!("my-demo/{k}"), v.clone())).collect();
    assert_eq!(read_demo(&unzip(&zip(&nested).unwrap()).unwrap()).unwrap(), demo);
}

/// The files of a small valid demo, to break in one place at a time.
fn small() -> Files {
    let task = builtin_task("check-oil").unwrap();
    let DemoFile { demo, annotations } = demo_of(&task, 3, 1.0);
    to_files(&demo, &annotations).unwrap()
}

fn edit_meta(files: &mut Files, f: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value = serde_json::from_slice(&files["demo.json"]).unwrap();
    f(&mut v);
    files.insert("demo.json".into(), serde_json::to_vec(&v).unwrap());
}

fn edit_line(files: &mut Files, line: usize, f: impl FnOnce(&mut serde_json::Value)) {
    let text = String::from_utf8(files["trajectory.jsonl"].clone()).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut v: serde_json::Value = serde_json::from_str(&lines[line - 1]).unwrap();
    f(&mut v);
    lines[line - 1] = serde_json::to_string(&v).unwrap();
    files.insert("trajectory.jsonl".into(), (lines.join("\n") + "\n").into_bytes());
}

fn defects(files: &Files) -> Vec<String> {
    read_demo(files)
        .expect_err("the demo should be rejected")
        .defects
        .iter()
        .map(ToString::to_string)
        .collect()
}

fn assert_reports(files: &Files, want: &str) {
    let got = defects(files);
    assert!(got.iter().any(|d| d == want), "want `{want}` in {got:#?}");
}

#[test]
fn every_defect_is_named_with_its_file_and_json_path() {
    let mut f = small();
    f.remove("demo.json");
    assert!(
        defects(&f)[0].starts_with("demo.json: missing: a demo is a folder or zip with demo.json")
    );

    let mut f = small();
    edit_meta(&mut f, |v| {
        v["task"].as_object_mut().unwrap().remove("actions");
    });
    assert_reports(&f, "demo.json: $.task: missing field `actions`");

    let mut f = small();
    edit_meta(&mut f, |v| v["camera"]["intrinsics"]["fx"] = serde_json::json!(-3.0));
    assert_reports(&f, "demo.json: $.camera.intrinsics.fx: -3 must be positive");

    let mut f = small();
    edit_meta(&mut f, |v| v["units"]["length"] = serde_json::json!("mm"));
    assert_reports(&f, "demo.json: $.units.length: is `mm`; demos are in metres (`m`)");

    let mut f = small();
    edit_meta(&mut f, |v| v["version"] = serde_json::json!(2));
    assert_reports(
        &f,
        "demo.json: $.version: version 2 is not supported (this pddl-art reads version 1)",
    );

    let mut f = small();
    edit_line(&mut f, 5, |v| v["ee"]["xyzw"] = serde_json::json!([0.0, 0.0, 0.0, 0.93]));
    assert_reports(&f, "trajectory.jsonl:5: $.ee.xyzw: not a unit quaternion (norm 0.930)");

    let mut f = small();
    edit_line(&mut f, 7, |v| v["gripper"] = serde_json::json!("NaN"));
    assert_reports(&f, "trajectory.jsonl:7: $.gripper: is `NaN`: every number must be finite");

    let mut f = small();
    edit_line(&mut f, 9, |v| v["t_s"] = serde_json::json!(0.1));
    assert_reports(
        &f,
        "trajectory.jsonl:9: $.t_s: time 0.1 s is not after the previous sample's 0.23333333333333334 s",
    );

    let mut f = small();
    edit_line(&mut f, 3, |v| {
        let o = v["objects"].as_object_mut().unwrap();
        let p = o.remove("dipstick").unwrap();
        o.insert("dip_stick".into(), p);
    });
    let got = defects(&f);
    assert!(
        got.iter().any(|d| d.starts_with(
            "trajectory.jsonl:3: $.objects.dip_stick: unknown object `dip_stick` (tracked: "
        )),
        "{got:#?}"
    );
    assert!(
        got.iter().any(|d| d == "trajectory.jsonl:3: $.objects: missing object `dipstick`"),
        "{got:#?}"
    );

    let mut f = small();
    let last = f.keys().filter(|k| k.starts_with("frames/")).max().unwrap().clone();
    f.remove(&last);
    assert_reports(&f, &format!("{last}: missing frame"));

    let mut f = small();
    edit_meta(&mut f, |v| v["frames"]["count"] = serde_json::json!(2));
    let got = defects(&f);
    assert!(
        got.iter().any(|d| d
            .starts_with("demo.json: $.frames.count: says 2 frames but the trajectory references")),
        "{got:#?}"
    );

    let mut f = small();
    f.insert("frames/000000.png".into(), b"GIF89a".to_vec());
    assert_reports(&f, "frames/000000.png: not a PNG image");

    let mut f = small();
    f.insert(
        "trajectory.jsonl".into(),
        b"{\"t_s\": 0.0, \"ee\": {\"xyz_m\": [0, 0, NaN]}}\n".to_vec(),
    );
    let got = defects(&f);
    assert!(
        got.iter().any(|d| d.starts_with("trajectory.jsonl:1: not valid JSON: ")
            && d.contains("NaN and Infinity are not JSON")),
        "{got:#?}"
    );
}

#[test]
fn garbage_never_panics() {
    let base = small();
    let mut rng = scene::SplitMix64::new(11);
    for round in 0..300 {
        let mut f = base.clone();
        let key = if round % 2 == 0 { "demo.json" } else { "trajectory.jsonl" };
        let mut bytes = f[key].clone();
        let n = 1 + (rng.next_u64() % 8) as usize;
        for _ in 0..n {
            let at = (rng.next_u64() as usize) % bytes.len().max(1);
            match rng.next_u64() % 3 {
                0 => bytes[at] = (rng.next_u64() & 0xff) as u8,
                1 => bytes.truncate(at),
                _ => bytes.insert(at, b"{}[],:\"0e"[(rng.next_u64() % 9) as usize]),
            }
        }
        f.insert(key.into(), bytes);
        let _ = read_demo(&f);
    }
    assert!(unzip(&[0x50, 0x4b, 0x03, 0x04, 0, 0]).is_err());
}
