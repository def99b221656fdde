//! The simulation commands end to end: `tasks`, `exec`, `demo record`, `demo check`,
//! `render` and `match`, their output forms and exit codes.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-art")).args(args).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn tasks_lists_the_six_tasks_then_the_extra_ones_as_json() {
    let o = run(&["tasks", "--json"]);
    assert_eq!(code(&o), 0);
    let list: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let list = list.as_array().unwrap();
    let ids: Vec<&str> = list.iter().map(|t| t["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "check-oil",
            "oil-cap",
            "oil-filter",
            "oil-change",
            "cooking-prep-1",
            "cooking-prep-2",
            "juice-to-shelf",
            "apple-in-fridge",
            "breakfast",
            "filter-and-oil",
            "cap-and-oil"
        ]
    );
    let sets: Vec<&str> = list.iter().map(|t| t["set"].as_str().unwrap()).collect();
    assert_eq!(sets, [["paper"; 6].as_slice(), &["extra"; 5]].concat());
    // The paper reports no plan length for a task it does not have.
    assert_eq!(list[0]["paper_plan_length"], 5);
    assert!(list[6]["paper_plan_length"].is_null(), "{}", list[6]);
    for t in list {
        for key in ["name", "domain", "objects", "plan_length"] {
            assert!(!t[key].is_null(), "{key} missing in {t}");
        }
    }
    assert_eq!(list[0]["plan_length"], 5);
    assert_eq!(list[0]["objects"], serde_json::json!(["gripper", "dipstick"]));
    let text = stdout(&run(&["tasks"]));
    assert!(
        text.lines().any(|l| l.starts_with("cooking-prep-2") && l.contains("household")),
        "{text}"
    );
    assert!(text.lines().any(|l| l.starts_with("breakfast") && l.contains(" - ")), "{text}");
}

#[test]
fn exec_reports_each_step_and_the_criteria() {
    let dir = scratch("exec");
    let good = write(
        &dir,
        "good.plan",
        "(move_to dipstick)\n(grasp dipstick)\n(pull_out dipstick)\n(inspect dipstick)\n(insert dipstick dipstick_tube)\n; cost = 5 (unit cost)\n",
    );
    let o = run(&["exec", "check-oil", &good]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    let text = stdout(&o);
    assert!(text.contains("step 4/5 (inspect dipstick): ok"), "{text}");
    assert!(text.contains("task done: 5 steps executed, all 3 criteria met"), "{text}");

    // Skipping the inspection: every step runs, but the task is not done.
    let skip = write(
        &dir,
        "skip.plan",
        "(move_to dipstick)\n(grasp dipstick)\n(pull_out dipstick)\n(insert dipstick dipstick_tube)\n",
    );
    let o = run(&["exec", "check-oil", &skip]);
    assert_eq!(code(&o), 51);
    assert!(
        stdout(&o).contains("[not met] at some point after the previous: inspecting dipstick"),
        "{}",
        stdout(&o)
    );

    // A physically impossible step stops the run with the reason.
    let bad = write(&dir, "bad.plan", "(grasp dipstick)\n(pull_out dipstick)\n");
    let o = run(&["exec", "check-oil", &bad, "--json"]);
    assert_eq!(code(&o), 50);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["failure"]["step"], 1);
    assert_eq!(v["failure"]["reason"], "the gripper is not at `dipstick`: move to it first");
    assert_eq!(v["success"], false);

    // A malformed plan file is an input error with a located diagnostic.
    let broken = write(&dir, "broken.plan", "(move_to dipstick\n");
    let o = run(&["exec", "check-oil", &broken]);
    assert_eq!(code(&o), 20);
    assert!(stdout(&o).contains("broken.plan:1:1: error: missing `)`"), "{}", stdout(&o));

    let o = run(&["exec", "no-such-task", &good]);
    assert_eq!(code(&o), 23);
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such task (tasks: check-oil, "));
}

#[test]
fn demos_record_check_render_and_match() {
    let dir = scratch("demo");
    let folder = dir.join("check-oil-demo");
    let f = folder.display().to_string();
    let o = run(&["demo", "record", "check-oil", "--seed", "1", "--out", &f, "--fps", "1"]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), String::from_utf8_lossy(&o.stderr));
    assert!(stdout(&o).contains("annotated steps: 5"), "{}", stdout(&o));
    let o = run(&["demo", "check", &f]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    assert!(stdout(&o).contains("a valid demo (pddl-art-demo version 1)"), "{}", stdout(&o));

    // A zip too, and it checks.
    let zip = dir.join("oil-cap.zip").display().to_string();
    let o = run(&["demo", "record", "oil-cap", "--seed", "2", "--out", &zip, "--fps", "0.5"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["demo", "check", &zip, "--json"]);
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["task"]["id"], "oil-cap");
    assert!(v["frames"].as_u64().unwrap() > 10);

    // Frames: a task state rendered, and a demo frame copied out; both are 512x384 PNGs.
    for (source, k, name) in [("check-oil", "200", "task.png"), (f.as_str(), "3", "demo.png")] {
        let png = dir.join(name).display().to_string();
        let o = run(&["render", source, "--frame", k, "--out", &png]);
        assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
        let image = render::Image::from_png(&std::fs::read(&png).unwrap()).unwrap();
        assert_eq!((image.width, image.height), (512, 384));
    }
    let o = run(&[
        "render",
        "check-oil",
        "--frame",
        "100000",
        "--out",
        &dir.join("x.png").display().to_string(),
    ]);
    assert_eq!(code(&o), 23);

    // Per-action DTW segments against the annotated truth.
    let plan = write(
        &dir,
        "expert.plan",
        "(move_to dipstick)\n(grasp dipstick)\n(pull_out dipstick)\n(inspect dipstick)\n(insert dipstick dipstick_tube)\n",
    );
    let o = run(&["match", &f, "check-oil", &plan, "--json"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let segments = v["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 5);
    let mut last_end = 0;
    for s in segments {
        assert!(s["boundary_error_s"].as_f64().unwrap() <= 1.5, "{s}");
        assert!(s["demo"][0].as_u64().unwrap() >= last_end, "{s}");
        last_end = s["demo"][1].as_u64().unwrap();
    }
    let text = stdout(&run(&["match", &f, "check-oil", &plan]));
    assert!(text.starts_with("step 1/5 (move_to dipstick): demo samples "), "{text}");

    // A broken demo: every defect with its file and JSON path, exit 52.
    let traj = folder.join("trajectory.jsonl");
    let text = std::fs::read_to_string(&traj).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut p: serde_json::Value = serde_json::from_str(&lines[3]).unwrap();
    p["ee"]["xyzw"] = serde_json::json!([0.0, 0.0, 0.5, 0.5]);
    lines[3] = p.to_string();
    std::fs::write(&traj, lines.join("\n") + "\n").unwrap();
    std::fs::remove_file(folder.join("frames/000002.png")).unwrap();
    let o = run(&["demo", "check", &f]);
    assert_eq!(code(&o), 52);
    let out = stdout(&o);
    assert!(
        out.contains(&format!(
            "{f}/trajectory.jsonl:4: $.ee.xyzw: not a unit quaternion (norm 0.707)"
        )),
        "{out}"
    );
    assert!(out.contains(&format!("{f}/frames/000002.png: missing frame")), "{out}");
    let o = run(&["match", &f, "check-oil", &plan]);
    assert_eq!(code(&o), 52);

    // Not a demo at all.
    let junk = write(&dir, "junk.zip", "not a zip");
    let o = run(&["demo", "check", &junk]);
    assert_eq!(code(&o), 52);
    assert!(stdout(&o).starts_with(&format!("invalid demo: `{junk}`: ")), "{}", stdout(&o));
    let o = run(&["demo", "check", &dir.join("absent").display().to_string()]);
    assert_eq!(code(&o), 21);
    // Refuses to write into a folder that is not a demo.
    let o =
        run(&["demo", "record", "check-oil", "--out", &dir.display().to_string(), "--fps", "1"]);
    assert_eq!(code(&o), 21);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.contains("exists and is not a demo pddl-art wrote: give --force"), "{err}");
    // Nor over a file that is not a demo zip, unless told to.
    let zip = write(&dir, "mine.zip", "the user's own file");
    let o = run(&["demo", "record", "check-oil", "--out", &zip, "--fps", "1"]);
    assert_eq!(code(&o), 21);
    assert_eq!(std::fs::read_to_string(&zip).unwrap(), "the user's own file");
    let o = run(&["demo", "record", "check-oil", "--out", &zip, "--fps", "1", "--force"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(code(&run(&["demo", "check", &zip])), 0);
    // A demo zip pddl-art wrote is replaced without --force.
    let o = run(&["demo", "record", "check-oil", "--out", &zip, "--fps", "1", "--seed", "2"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
}

#[cfg(unix)]
#[test]
fn demo_files_that_are_not_files_or_lie_outside_are_refused_with_exit_52() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hostile-demo");
    let _ = std::fs::remove_dir_all(&dir);
    let demo = dir.join("demo");
    let o =
        run(&["demo", "record", "check-oil", "--out", &demo.display().to_string(), "--fps", "1"]);
    assert_eq!(code(&o), 0);
    let trajectory = demo.join("trajectory.jsonl");
    std::fs::remove_file(&trajectory).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &trajectory).unwrap();
    let o = run(&["demo", "check", &demo.display().to_string()]);
    assert_eq!(code(&o), 52);
    assert!(
        stdout(&o).contains("lies outside the demo folder (it leads to `/dev/zero`)"),
        "{}",
        stdout(&o)
    );
    std::fs::remove_file(&trajectory).unwrap();
    assert!(Command::new("mkfifo").arg(&trajectory).status().unwrap().success());
    let o = run(&["demo", "check", &demo.display().to_string()]);
    assert_eq!(code(&o), 52);
    assert!(stdout(&o).contains("is not a regular file"), "{}", stdout(&o));
}
