//! The `pddl-art` binary end to end: output forms and exit codes as documented.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pddl-art"))
}

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn p(rel: &str) -> String {
    fixture(rel).display().to_string()
}

#[test]
fn check_reports_gnu_style_diagnostics_and_exit_20() {
    let f = p("pddl/test_data/err/0017_undeclared_predicate.pddl");
    let o = run(&["check", &f]);
    assert_eq!(code(&o), 20);
    let out = stdout(&o);
    let first = out.lines().next().unwrap();
    assert!(
        first.starts_with(&format!("{f}:12:50: error: undeclared predicate `hand-empty`")),
        "{first}"
    );
    assert!(out.contains("^^^^^^^^^^"), "{out}");
    assert!(out.contains("did you mean `handempty`?"));
}

#[test]
fn check_json_is_machine_readable() {
    let o = run(&["check", &p("pddl/test_data/err/0023_arity_mismatch.pddl"), "--json"]);
    assert_eq!(code(&o), 20);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["ok"], false);
    assert_eq!(v["errors"], 1);
    assert_eq!(v["diagnostics"][0]["code"], "arity_mismatch");
    assert_eq!(v["diagnostics"][0]["location"]["start"]["line"], 8);
}

#[test]
fn check_of_good_input_exits_0() {
    let o = run(&[
        "check",
        &p("planner/test_data/gripper/domain.pddl"),
        &p("planner/test_data/gripper/p04.pddl"),
    ]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    assert!(stdout(&o).contains("0 errors"));
}

#[test]
fn plan_prints_fast_downward_format() {
    let o = run(&[
        "plan",
        &p("planner/test_data/blocks/domain.pddl"),
        &p("planner/test_data/blocks/p04.pddl"),
    ]);
    assert_eq!(code(&o), 0);
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert!(
        lines[..lines.len() - 1].iter().all(|l| l.starts_with('(') && l.ends_with(')')),
        "{out}"
    );
    assert_eq!(lines.last().unwrap(), &format!("; cost = {} (unit cost)", lines.len() - 1));
}

#[test]
fn plan_json_and_out_file() {
    let dir = std::env::temp_dir().join(format!("pddl-art-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("plan.txt");
    let o = run(&[
        "plan",
        &p("planner/test_data/costs/domain.pddl"),
        &p("planner/test_data/costs/p01.pddl"),
        "--optimal",
        "--json",
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "plan");
    assert_eq!(v["length"], 3);
    assert_eq!(v["cost"], 6);
    assert_eq!(v["plan"][0], "(drive t a b)");
    assert!(v["search"]["expanded"].as_u64().is_some());
    let written = std::fs::read_to_string(&out_file).unwrap();
    assert!(written.ends_with("; cost = 6 (general cost)\n"), "{written}");
    // The written plan validates.
    let o = run(&[
        "validate",
        &p("planner/test_data/costs/domain.pddl"),
        &p("planner/test_data/costs/p01.pddl"),
        out_file.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    assert!(stdout(&o).contains("plan valid: 3 steps, cost 6"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_statuses_have_their_exit_codes() {
    let dom = p("planner/test_data/unsolvable/domain.pddl");
    let o = run(&["plan", &dom, &p("planner/test_data/unsolvable/relaxed.pddl"), "--json"]);
    assert_eq!(code(&o), 10);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "unsolvable");
    assert_eq!(v["reason"]["reason"], "relaxed_unreachable");
    assert_eq!(code(&run(&["plan", &dom, &p("planner/test_data/unsolvable/exhausted.pddl")])), 11);
    let o = run(&[
        "plan",
        &p("planner/test_data/disjunctive/domain.pddl"),
        &p("planner/test_data/disjunctive/trivial.pddl"),
        "--json",
    ]);
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "trivial");
    assert_eq!(v["length"], 0);
    let blocks =
        [p("planner/test_data/blocks/domain.pddl"), p("planner/test_data/blocks/p08.pddl")];
    let o = run(&["plan", &blocks[0], &blocks[1], "--time-limit", "0", "--json"]);
    assert_eq!(code(&o), 30);
    assert_eq!(serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["status"], "limit");
    let o = run(&["plan", &blocks[0], &blocks[1], "--optimal", "--max-expansions", "2"]);
    assert_eq!(code(&o), 32);
}

#[test]
fn plan_refuses_input_with_errors() {
    let f = p("pddl/test_data/err/0017_undeclared_predicate.pddl");
    let o = run(&["plan", &f, &f]);
    assert_eq!(code(&o), 20);
    assert!(String::from_utf8_lossy(&o.stderr).contains("undeclared predicate"));
    let o = run(&[
        "plan",
        &p("pddl/test_data/ok/0004_adl_features.pddl"),
        &p("planner/test_data/blocks/p04.pddl"),
    ]);
    assert_eq!(code(&o), 20, "the problem belongs to another domain");
}

#[test]
fn validate_reports_the_failing_step() {
    let dom = p("planner/test_data/validate/0002_precondition_false.pddl");
    let plan = p("planner/test_data/validate/0002_precondition_false.plan");
    let o = run(&["validate", &dom, &dom, &plan]);
    assert_eq!(code(&o), 12);
    let out = stdout(&o);
    assert!(out.starts_with(&format!("{plan}:3:1: error: step 3")), "{out}");
    assert!(out.contains("needed: (connected kitchen lab)"));
    let o = run(&["validate", &dom, &dom, &plan, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["valid"], false);
    assert_eq!(v["failure"]["kind"], "precondition");
    assert_eq!(v["failure"]["step"], 3);
    assert_eq!(v["failure"]["unsatisfied"][0], "(connected kitchen lab)");
}

#[test]
fn validate_wrong_arity_is_a_clear_error() {
    let f = p("pddl/test_data/err/0041_plan_wrong_arity.pddl");
    let plan = p("pddl/test_data/err/0041_plan_wrong_arity.plan");
    let o = run(&["validate", &f, &f, &plan]);
    assert_eq!(code(&o), 12);
    assert!(stdout(&o).contains("`pick` takes 2 arguments, but 1 is given"));
}

#[test]
fn usage_and_io_errors() {
    assert_eq!(code(&run(&["plan"])), 23);
    assert_eq!(code(&run(&["frobnicate"])), 23);
    let o = run(&["--help"]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("Exit codes:"));
    let o = run(&["check", "/nonexistent/domain.pddl"]);
    assert_eq!(code(&o), 21);
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read `/nonexistent/domain.pddl`"));
}

#[test]
fn fmt_prints_canonical_pddl_that_checks_clean() {
    let o = run(&["fmt", &p("pddl/test_data/ok/0002_case_and_spacing.pddl")]);
    assert_eq!(code(&o), 0);
    let text = stdout(&o);
    assert!(text.starts_with("(define (domain Robot)\n  (:requirements :strips)\n"), "{text}");
    let a = pddl::analyze(pddl::Input { domain: &text, problem: None, plan: None });
    assert!(!a.has_errors());
}

#[test]
fn bench_runs_an_instance_list() {
    let dir = std::env::temp_dir().join(format!("pddl-art-bench-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = fixture("planner/test_data");
    let list = dir.join("instances.tsv");
    std::fs::write(
        &list,
        format!(
            "# test list\nblocks\t{0}/blocks/domain.pddl\t{0}/blocks/p04.pddl\ngripper\t{0}/gripper/domain.pddl\t{0}/gripper/p04.pddl\n",
            base.display()
        ),
    )
    .unwrap();
    let csv = dir.join("out.csv");
    let o = run(&["bench", list.to_str().unwrap(), "--optimal", "--csv", csv.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let out = stdout(&o);
    assert!(out.contains("solved 2/2, valid plans 2/2, total length 17"), "{out}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bytes_that_are_not_utf8_and_control_characters_are_errors_at_their_place() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad-bytes");
    std::fs::create_dir_all(&dir).unwrap();
    // Two names that differ only in a byte that is not UTF-8, and a NUL in a third.
    let mut text = b"(define (domain d)\n  (:predicates (p\xff) (p\xfe) (q\x00)))\n".to_vec();
    let bad = dir.join("bad.pddl");
    std::fs::write(&bad, &text).unwrap();
    let o = run(&["check", bad.to_str().unwrap()]);
    assert_eq!(code(&o), 20);
    let out = stdout(&o);
    assert!(out.contains("bad.pddl:2:18: error: U+FFFD"), "{out}");
    assert!(out.contains("bad.pddl:2:23: error: U+FFFD"), "{out}");
    assert!(out.contains("bad.pddl:2:28: error: control character U+0000 (NUL)"), "{out}");
    // A byte-order mark at the start is accepted.
    text = b"\xef\xbb\xbf(define (domain d) (:predicates (p)))\n".to_vec();
    let marked = dir.join("marked.pddl");
    std::fs::write(&marked, &text).unwrap();
    let o = run(&["check", marked.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

/// Writes `domain.pddl` and `problem.pddl` into `dir`; their paths.
fn write_task(dir: &std::path::Path, domain: &str, problem: &str) -> (String, String) {
    std::fs::create_dir_all(dir).unwrap();
    let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
    std::fs::write(&d, domain).unwrap();
    std::fs::write(&p, problem).unwrap();
    (d.display().to_string(), p.display().to_string())
}

/// A three-parameter action over 3,000 objects: 2.7e10 bindings reach, far beyond memory.
fn exploding_task(dir: &std::path::Path) -> (String, String) {
    let domain = "(define (domain boom) (:predicates (p ?x) (q ?x ?y ?z))\n  (:action a :parameters (?x ?y ?z) :precondition (and (p ?x) (p ?y) (p ?z)) :effect (q ?x ?y ?z)))\n";
    let objects: Vec<String> = (0..3000).map(|k| format!("o{k}")).collect();
    let init: Vec<String> = objects.iter().map(|o| format!("(p {o})")).collect();
    let problem = format!(
        "(define (problem boom) (:domain boom) (:objects {}) (:init {}) (:goal (q o1 o2 o3)))\n",
        objects.join(" "),
        init.join(" ")
    );
    write_task(dir, domain, &problem)
}

#[test]
fn limits_hold_while_grounding() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("exploding");
    let (d, p) = exploding_task(&dir);
    let started = std::time::Instant::now();
    let o = run(&["plan", &d, &p, "--time-limit", "1"]);
    let took = started.elapsed();
    assert_eq!(code(&o), 30, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(took < std::time::Duration::from_secs(4), "exit after {took:?}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("limit was reached while grounding"));
    let o = run(&["plan", &d, &p, "--memory-limit", "64"]);
    assert_eq!(code(&o), 31, "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("more than the memory limit of 64 MiB"), "{err}");
}

/// A problem of 3,000,000 objects on one line (64 MB): reading and parsing it alone outlast
/// a zero time limit and a 100 MiB memory limit.
fn huge_problem(dir: &std::path::Path) -> (String, String) {
    let domain = "(define (domain big) (:predicates (p ?x) (g ?x))\n  (:action a :parameters (?x) :precondition (p ?x) :effect (g ?x)))\n";
    let mut problem = String::from("(define (problem big) (:domain big) (:objects");
    for k in 0..3_000_000 {
        problem.push_str(&format!(" o{k}"));
    }
    problem.push_str(") (:init");
    for k in 0..3_000_000 {
        problem.push_str(&format!(" (p o{k})"));
    }
    problem.push_str(") (:goal (g o1)))\n");
    write_task(dir, domain, &problem)
}

#[test]
fn limits_hold_while_parsing() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("huge-problem");
    let (d, p) = huge_problem(&dir);
    let started = std::time::Instant::now();
    let o = run(&["plan", &d, &p, "--time-limit", "0", "--json"]);
    let took = started.elapsed();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 30, "{err}");
    assert!(took < std::time::Duration::from_secs(2), "exit after {took:?}");
    assert!(err.contains("the Time limit was reached while parsing"), "{err}");
    let report: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(
        (report["status"].as_str(), report["phase"].as_str()),
        (Some("limit"), Some("parsing"))
    );
    let o = run(&["plan", &d, &p, "--memory-limit", "100"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 31, "{err}");
    assert!(err.contains("the Memory limit was reached while parsing"), "{err}");
    assert!(err.contains("more than the memory limit of 100 MiB"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
