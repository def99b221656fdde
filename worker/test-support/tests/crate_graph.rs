//! The workspace's crate graph is the one `ARCHITECTURE.md` draws: every normal dependency
//! between workspace crates is in its "Crate graph" list (and every listed edge exists), and
//! the forbidden reaches hold: the pipeline cannot reach the grading, the renderer not the
//! physics, nothing the proxy or the CLI, and test support is never a library's dependency.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

/// `crate -> (dependency, optional)` for normal and build dependencies between workspace
/// crates, and the same for dev-dependencies.
struct Graph {
    normal: BTreeMap<String, BTreeSet<(String, bool)>>,
    dev: BTreeMap<String, BTreeSet<String>>,
}

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn graph() -> Graph {
    let output = Command::new(env!("CARGO"))
        .args(["metadata", "--no-deps", "--format-version", "1", "--offline"])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let metadata: Value = serde_json::from_slice(&output.stdout).unwrap();
    let packages = metadata["packages"].as_array().unwrap();
    let names: BTreeSet<&str> = packages.iter().map(|p| p["name"].as_str().unwrap()).collect();
    let mut graph = Graph { normal: BTreeMap::new(), dev: BTreeMap::new() };
    for package in packages {
        let name = package["name"].as_str().unwrap().to_owned();
        let normal = graph.normal.entry(name.clone()).or_default();
        let dev = graph.dev.entry(name).or_default();
        for dep in package["dependencies"].as_array().unwrap() {
            let dep_name = dep["name"].as_str().unwrap();
            if !names.contains(dep_name) {
                continue;
            }
            if dep["kind"].as_str() == Some("dev") {
                dev.insert(dep_name.to_owned());
            } else {
                normal.insert((dep_name.to_owned(), dep["optional"].as_bool().unwrap_or(false)));
            }
        }
    }
    graph
}

/// The list under `## Crate graph` in ARCHITECTURE.md: `crate: dep, dep?` lines in the first
/// fenced block (`?` marks an optional dependency).
fn documented() -> BTreeMap<String, BTreeSet<(String, bool)>> {
    let text = std::fs::read_to_string(workspace_root().join("ARCHITECTURE.md")).unwrap();
    let section =
        text.split("\n## Crate graph").nth(1).expect("ARCHITECTURE.md has a Crate graph section");
    let block = section.split("```").nth(1).expect("the section has a fenced block");
    let mut edges = BTreeMap::new();
    for line in block.lines().skip(1).map(str::trim).filter(|l| !l.is_empty()) {
        let (name, deps) = line.split_once(':').unwrap_or((line, ""));
        let deps: BTreeSet<(String, bool)> = deps
            .split(',')
            .map(str::trim)
            .filter(|d| !d.is_empty())
            .map(|d| match d.strip_suffix('?') {
                Some(d) => (d.to_owned(), true),
                None => (d.to_owned(), false),
            })
            .collect();
        assert!(edges.insert(name.trim().to_owned(), deps).is_none(), "{name} is listed twice");
    }
    edges
}

/// Every crate `from` reaches through normal dependencies (itself excluded).
fn reach(graph: &Graph, from: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut todo = vec![from.to_owned()];
    while let Some(name) = todo.pop() {
        for (dep, _) in graph.normal.get(&name).into_iter().flatten() {
            if seen.insert(dep.clone()) {
                todo.push(dep.clone());
            }
        }
    }
    seen
}

#[test]
fn the_crate_graph_is_the_documented_one() {
    let graph = graph();
    let documented = documented();
    let mut differences = Vec::new();
    for name in graph.normal.keys().chain(documented.keys()).collect::<BTreeSet<_>>() {
        let actual = graph.normal.get(name).cloned().unwrap_or_default();
        let listed = documented.get(name).cloned().unwrap_or_default();
        if !graph.normal.contains_key(name) {
            differences.push(format!("{name} is listed but is not a workspace crate"));
        } else if !documented.contains_key(name) {
            differences.push(format!("{name} is not listed"));
        }
        for (dep, optional) in actual.difference(&listed) {
            let dep = if *optional { format!("{dep}?") } else { dep.clone() };
            differences.push(format!("{name} depends on {dep}, which is not listed"));
        }
        for (dep, optional) in listed.difference(&actual) {
            let dep = if *optional { format!("{dep}?") } else { dep.clone() };
            differences.push(format!("{name} lists {dep}, which it does not depend on"));
        }
    }
    assert!(
        differences.is_empty(),
        "the crate graph differs from ARCHITECTURE.md's list (a new edge is a design \
         change: update the list with the reason, or remove the edge):\n  {}",
        differences.join("\n  ")
    );
}

#[test]
fn forbidden_reaches_do_not_exist() {
    let graph = graph();
    let forbidden: &[(&str, &[&str])] = &[
        // The answers stay out of the pipeline's reach (ARCHITECTURE.md, invariants).
        ("pipeline", &["grading", "record", "evaluate", "engine"]),
        ("induce", &["grading", "record", "evaluate"]),
        // The page draws scenes without linking the physics.
        ("render", &["sim", "pddl", "planner"]),
        ("scene", &["sim", "render"]),
        // The page (and the messages it reads) link no engine, parser, planner or physics.
        ("protocol", &["sim", "render", "engine", "pipeline", "pddl", "planner"]),
        ("app", &["sim", "engine", "pipeline", "pddl", "planner", "demo", "dtw"]),
        // The engine has no edge above it.
        ("engine", &["render", "vlm-http"]),
    ];
    for (from, targets) in forbidden {
        let reached = reach(&graph, from);
        for target in *targets {
            assert!(!reached.contains(*target), "{from} reaches {target}");
        }
    }
    for (name, deps) in &graph.normal {
        for (dep, optional) in deps {
            assert!(
                !matches!(dep.as_str(), "pddl-art-proxy" | "pddl-art-cli"),
                "{name} depends on the binary {dep}"
            );
            assert!(
                dep != "test-support" || *optional,
                "{name} depends on test-support outside its tests"
            );
        }
    }
    for (name, deps) in &graph.dev {
        for dep in deps {
            assert!(
                !matches!(dep.as_str(), "pddl-art-proxy" | "pddl-art-cli"),
                "{name}'s tests depend on the binary {dep}"
            );
        }
    }
}
