//! `pddl-art run` end to end with scripted fixtures (test data): live progress, the output
//! files, the run record (labelled as test data), replaying it, and bad input.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::path::PathBuf;
use std::process::{Command, Output};

const DOMAIN: &str = include_str!("../../../assets/pddl/engine/domain.pddl");
const PROBLEM: &str = include_str!("../../../assets/pddl/engine/check-oil.pddl");

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pddl-art")).args(args).output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_scripted_run_writes_files_and_a_record_that_replays() {
    let dir = scratch("run-scripted");
    let broken = DOMAIN.replace("(inspected ?d))", "(inspectd ?d))");
    let good = format!("```pddl\n{DOMAIN}\n```\n```pddl\n{PROBLEM}\n```");
    let ok = "{\"mismatches\": []}";
    let mut fixtures = vec![
        serde_json::json!({"stage": "generate", "reply": format!("```pddl\n{broken}\n```\n```pddl\n{PROBLEM}\n```")}),
        serde_json::json!({"stage": "correct", "reply": good}),
        serde_json::json!({"stage": "initial_state", "reply": ok}),
        serde_json::json!({"stage": "plan_semantics", "reply": ok}),
    ];
    fixtures.extend(
        (0..5).map(
            |_| serde_json::json!({"stage": "evaluate_predicates", "reply": "{\"atoms\": []}"}),
        ),
    );
    let script = dir.join("fixtures.json");
    std::fs::write(&script, serde_json::to_string(&fixtures).unwrap()).unwrap();
    let out = dir.join("out");
    let provider = format!("scripted:{}", script.display());
    let o = run(&[
        "run",
        "check-oil",
        "--provider",
        &provider,
        "--out",
        out.to_str().unwrap(),
        "--write-demo",
    ]);
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    assert!(
        stderr.contains("recording the expert demonstration of check-oil (seed 0)"),
        "{stderr}"
    );
    // Not a terminal: the frame count's first and last lines only.
    let counts: Vec<&str> =
        stderr.lines().filter(|l| l.starts_with("rendering frames: ")).collect();
    assert_eq!(counts.len(), 2, "{stderr}");
    assert!(counts[0].starts_with("rendering frames: 1 of "), "{stderr}");
    assert!(counts[1].ends_with(&counts[0]["rendering frames: 1".len()..]), "{stderr}");
    assert!(stderr.contains("with scripted fixtures (test data, not a model)"), "{stderr}");
    assert!(stderr.contains("correcting the syntax check (round 1)"), "{stderr}");
    assert!(stderr.contains("[CrossValidation] passed"), "{stderr}");
    assert!(stdout.starts_with("final version 1: 5 steps\n(move_to dipstick)\n"), "{stdout}");
    let plan = std::fs::read_to_string(out.join("plan")).unwrap();
    assert_eq!(plan.lines().last(), Some("; cost = 5 (unit cost)"));
    assert!(std::fs::read_to_string(out.join("domain.pddl")).unwrap().contains("(inspected ?d)"));
    assert!(out.join("demo/demo.json").is_file());
    let record = std::fs::read_to_string(out.join("run.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&record).unwrap();
    assert_eq!(v["format"], "pddl-art-run");
    assert_eq!(v["provider"], "scripted fixtures (test data, not a model)");

    // Replaying the record over the recorded demo reproduces it byte for byte.
    let again = dir.join("again");
    let replay = format!("replay:{}", out.join("run.json").display());
    let o = run(&[
        "run",
        out.join("demo").to_str().unwrap(),
        "--provider",
        &replay,
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(again.join("run.json")).unwrap(), record);

    // Without --write-demo nothing is rendered and no demo is written; the earlier run's
    // demo goes, so the folder holds one run.
    let o = run(&["run", "check-oil", "--provider", &provider, "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("rendering frames"), "{stderr}");
    assert!(
        stderr.contains("the demo is not written to the output folder (--write-demo"),
        "{stderr}"
    );
    assert!(!out.join("demo").exists() && out.join("run.json").is_file());
}

#[test]
fn bad_providers_and_methods_are_named() {
    let dir = scratch("run-bad");
    let out = dir.join("out");
    let o = run(&["run", "check-oil", "--provider", "nonsense", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(23));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown provider `nonsense`"));
    let o = run(&["run", "check-oil", "--method", "magic", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(23));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("no method `magic` (methods: nl2plan, zero-shot, stage1, pddl-art)")
    );
    // NL2PLAN is text only: the built-in provider (which reads the demo) declines it.
    let o = run(&["run", "check-oil", "--method", "nl2plan", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(23));
    assert!(String::from_utf8_lossy(&o.stderr).contains("NL2PLAN is a text-only baseline"));
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "[{\"stage\": 3}]").unwrap();
    let o = run(&[
        "run",
        "check-oil",
        "--provider",
        &format!("scripted:{}", bad.display()),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(20));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("$[0] needs string fields `stage` and `reply`")
    );
}

#[test]
fn the_offline_bench_prints_table_ii() {
    let dir = scratch("bench-tasks");
    let out = dir.join("out");
    let o = run(&[
        "bench",
        "--tasks",
        "check-oil",
        "--methods",
        "vlm-plan,nl2plan,pddl-art",
        "--trials",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("| check-oil | vlm-plan | 100 | 0 | 100 |"), "{stdout}");
    assert!(stdout.contains("| check-oil | pddl-art | 100 | 0 | 100 |"), "{stdout}");
    assert!(stdout.contains("| **average** | pddl-art | 100 | 0 | 100 |"), "{stdout}");
    assert!(stdout.contains("| check-oil | nl2plan | n/a | n/a | n/a |"), "{stdout}");
    assert!(stdout.contains("n/a (nl2plan): NL2PLAN is a text-only baseline"), "{stdout}");
    // Apart from the table: recognition scored against the annotations, and the oracle.
    assert!(stdout.contains("## Recognition (the default provider's"), "{stdout}");
    assert!(stdout.contains("| **all** | 2 | "), "{stdout}");
    assert!(stdout.contains("## Oracle: not a method"), "{stdout}");
    assert!(stdout.contains("| check-oil | pddl-art (oracle) | 100 | 0 | 100 |"), "{stdout}");
    let (table, apart) = stdout.split_once("## Recognition").unwrap();
    assert!(!table.contains("oracle"), "{table}");
    assert!(apart.contains("| **average** | pddl-art (oracle) |"), "{apart}");
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 + 2, "{csv}");
    assert_eq!(csv.matches(",pddl-art (oracle),").count(), 2, "{csv}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let rows = json.as_array().unwrap();
    assert_eq!(rows.len(), 8);
    assert_eq!(rows.iter().filter(|r| r["oracle"] == true).count(), 2);
    assert!(stdout.contains("Provider: builtin (offline, no model: finds the demonstrated steps"));
    // Perturbed scenes, and the oracle, labelled as not a method.
    let o = run(&[
        "bench",
        "--tasks",
        "oil-cap",
        "--methods",
        "vlm-plan-cot,pddl-art",
        "--trials",
        "1",
        "--perturbed",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("Scenes perturbed: in trial k"), "{stdout}");
    assert!(stdout.contains("| oil-cap | pddl-art | 100 | 0 | 100 |"), "{stdout}");
    assert!(stdout.contains("| oil-cap | vlm-plan-cot | n/a | n/a | n/a |"), "{stdout}");
    let o = run(&[
        "bench",
        "--tasks",
        "oil-cap",
        "--methods",
        "pddl-art",
        "--trials",
        "1",
        "--provider",
        "oracle",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("**Not a method:** this provider reads"), "{stdout}");
    // The oracle's own bench has no second oracle row and no recognition to score.
    assert!(!stdout.contains("## Oracle") && !stdout.contains("## Recognition"), "{stdout}");
    assert!(stdout.contains("Provider: oracle (offline: reads the demo's annotated"), "{stdout}");
    let o = run(&["bench", "--tasks", "nope", "--trials", "1"]);
    assert_eq!(o.status.code(), Some(23));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no task `nope`"));
}

#[test]
fn a_scripted_nl2plan_run_builds_its_files_and_plans() {
    let dir = scratch("run-nl2plan");
    let out = dir.join("out");
    let fixture =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../pipeline/tests/fixtures/nl2plan-check-oil.json");
    let o = run(&[
        "run",
        "check-oil",
        "--method",
        "nl2plan",
        "--provider",
        &format!("scripted:{fixture}"),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("[Nl2PlanAction] started"), "{stderr}");
    assert!(stderr.contains("  action `pour`"), "{stderr}");
    assert!(stderr.contains("  issues: the action `pour` is missing"), "{stderr}");
    let plan = std::fs::read_to_string(out.join("plan")).unwrap();
    assert!(plan.starts_with("(move_to dipstick)\n"), "{plan}");
    let domain = std::fs::read_to_string(out.join("domain.pddl")).unwrap();
    assert!(domain.starts_with("(define (domain nl2plan)"), "{domain}");
    let o = run(&[
        "run",
        "check-oil",
        "--method",
        "nl2plan",
        "--provider",
        &format!("scripted:{fixture}"),
        "--start-from",
        out.join("domain.pddl").to_str().unwrap(),
        out.join("problem.pddl").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(23));
    assert!(String::from_utf8_lossy(&o.stderr).contains("NL2PLAN builds its own files"));
}

#[test]
fn every_check_runs_on_oil_filter_and_one_that_cannot_run_is_named() {
    let dir = scratch("run-checks");
    // Oil filter's `place` has an `exists` with several witnesses: stage 2 cross-validates
    // its steps all the same.
    let out = dir.join("filter");
    let o = run(&["run", "oil-filter", "--out", out.to_str().unwrap()]);
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    assert!(stderr.contains("[CrossValidation] passed"), "{stderr}");
    assert!(!stdout.contains("not run:"), "{stdout}");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let verdicts = record["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["event"] == "verdict" && e["stage"] == "cross_validation")
        .count();
    assert_eq!(verdicts, 7);

    // A demo of a scene that is not built in: no plan can be executed, and the summary says
    // which checks did not run.
    let demo = dir.join("demo");
    let o = run(&["demo", "record", "check-oil", "--seed", "1", "--out", demo.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let meta = demo.join("demo.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&meta).unwrap()).unwrap();
    v["task"].as_object_mut().unwrap().remove("id");
    std::fs::write(&meta, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    // The built-in provider finds the steps by executing candidates in the scene: without
    // one it says so and drafts nothing.
    let out = dir.join("own-builtin");
    let o = run(&["run", demo.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(11), "{stdout}{stderr}");
    assert!(format!("{stdout}{stderr}").contains("names no built-in scene"), "{stdout}{stderr}");
    // The oracle, which reads the demo's annotated steps, still drafts from it.
    let out = dir.join("own");
    let o = run(&[
        "run",
        demo.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--provider",
        "oracle",
    ]);
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    assert!(stderr.contains("[Execution] did not run: the demo's scene is not a built-in one"));
    assert!(stdout.contains("\nnot run: [Execution] the demo's scene is not a built-in one"));
    assert!(stdout.contains("\nnot run: [CrossValidation] the demo's scene is not a built-in"));
}

#[test]
fn a_model_that_cannot_be_reached_exits_40_with_its_error_and_writes_no_plan() {
    // A port with nothing listening: the model is unreachable.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let base_url = format!("http://127.0.0.1:{port}/v1");
    let dir = scratch("model-unreachable");
    let o = run(&[
        "run",
        "check-oil",
        "--provider",
        "openai/gpt-4o",
        "--base-url",
        &base_url,
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(40), "{err}");
    assert!(
        err.contains(
            "error: the model failed in the generate stage: transport error: cannot connect to"
        ),
        "{err}"
    );
    assert!(!dir.join("plan").exists() && !dir.join("domain.pddl").exists());
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["result"]["model_failure"]["stage"], "generate");
    // One question, no correction asked of a model that cannot answer.
    let asked = record["events"].as_array().unwrap().iter().filter(|e| e["event"] == "asked");
    assert_eq!(asked.count(), 1, "{}", record["events"]);
}

#[test]
fn run_keeps_a_users_files_in_out_unless_forced_and_checks_out_first() {
    let dir = scratch("run-users-files");
    std::fs::write(dir.join("domain.pddl"), "my own domain").unwrap();
    std::fs::write(dir.join("plan"), "my own plan").unwrap();
    let out = dir.to_str().unwrap();
    let o = run(&["run", "check-oil", "--out", out]);
    assert_eq!(o.status.code(), Some(21));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`domain.pddl`, `plan`, which no earlier pddl-art run wrote"), "{err}");
    assert!(!err.contains("[Generate]"), "refused before any work: {err}");
    assert_eq!(std::fs::read_to_string(dir.join("plan")).unwrap(), "my own plan");
    let o = run(&["run", "check-oil", "--out", out, "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // Now the folder holds a run: a second run replaces it without --force.
    let o = run(&["run", "check-oil", "--out", out, "--seed", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "no temporary left: {names:?}");
    // A file where the folder should be.
    let file = dir.join("plan");
    let o = run(&["run", "check-oil", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(21));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a folder"));
}
