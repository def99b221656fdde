//! `pddl-art check DOMAIN [PROBLEM] [--json]`.

use std::path::Path;

use pddl::{Input, SourceFile, Sources};

use crate::exit;
use crate::files::{InputFile, read};
use crate::output::{errln, out, outln};

pub fn run(domain: &Path, problem: Option<&Path>, json: bool) -> u8 {
    let d = match read(domain) {
        Ok(f) => f,
        Err(e) => return io_error(&e),
    };
    let p = match problem.map(read).transpose() {
        Ok(f) => f,
        Err(e) => return io_error(&e),
    };
    let analysis = pddl::analyze(Input {
        domain: &d.text,
        problem: p.as_ref().map(|f| f.text.as_str()),
        plan: None,
    });
    let n_errors = analysis.diagnostics.iter().filter(|x| x.is_error()).count();
    let n_warnings = analysis.diagnostics.len() - n_errors;
    if json {
        let out = serde_json::json!({
            "ok": n_errors == 0,
            "errors": n_errors,
            "warnings": n_warnings,
            "files": files_json(&d, p.as_ref()),
            "diagnostics": analysis.diagnostics,
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        let sources = sources(&d, p.as_ref(), None);
        for diag in &analysis.diagnostics {
            outln!("{}", pddl::render(diag, &sources));
        }
        let what = if analysis.problem.is_some() { "domain and problem" } else { "domain" };
        outln!("{what}: {}, {}", plural(n_errors, "error"), plural(n_warnings, "warning"));
    }
    if n_errors > 0 { exit::INPUT_ERRORS } else { exit::OK }
}

pub fn plural(n: usize, what: &str) -> String {
    if n == 1 { format!("1 {what}") } else { format!("{n} {what}s") }
}

pub fn io_error(e: &crate::files::ReadError) -> u8 {
    errln!("error: {e}");
    exit::INPUT_IO
}

pub fn files_json(d: &InputFile, p: Option<&InputFile>) -> serde_json::Value {
    serde_json::json!({ "domain": d.name, "problem": p.map(|f| f.name.as_str()) })
}

/// The sources for rendering; a problem read from the domain file points there.
pub fn sources<'a>(
    d: &'a InputFile,
    p: Option<&'a InputFile>,
    plan: Option<&'a InputFile>,
) -> Sources<'a> {
    Sources {
        domain: Some(SourceFile { name: &d.name, text: &d.text }),
        problem: p.map(|f| SourceFile { name: &f.name, text: &f.text }),
        plan: plan.map(|f| SourceFile { name: &f.name, text: &f.text }),
    }
}

/// `pddl-art fmt FILE`: the canonical form, or the errors that prevent it.
pub fn fmt(path: &Path) -> u8 {
    let f = match read(path) {
        Ok(f) => f,
        Err(e) => return io_error(&e),
    };
    let parsed = pddl::parse_pddl(&f.text, pddl::FileRole::Domain);
    if parsed.has_errors() {
        let srcs = sources(&f, None, None);
        for diag in parsed.diagnostics.iter().filter(|d| d.is_error()) {
            errln!("{}", pddl::render(diag, &srcs));
        }
        errln!("error: `{}` has syntax errors; nothing was printed", f.name);
        return exit::INPUT_ERRORS;
    }
    let mut parts = Vec::new();
    if let Some(d) = &parsed.value.domain {
        parts.push(pddl::print_domain(d));
    }
    if let Some(p) = &parsed.value.problem {
        parts.push(pddl::print_problem(p));
    }
    out!("{}", parts.join("\n"));
    exit::OK
}
