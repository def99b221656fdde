//! Inputs of the simulation commands: a built-in task by id, a plan file as steps, and a
//! demo from a folder or a `.zip` (the only place these commands touch files).

use std::path::Path;

use demo::{DemoFile, Files};
use grading::Task;
use sim::Step;

use crate::check::plural;
use crate::exit;
use crate::files::read;
use crate::output::{errln, outln};

/// The built-in task `id`, or the exit code after saying which tasks exist.
pub fn task(id: &str) -> Result<Task, u8> {
    grading::builtin_task(id).map_err(|e| {
        errln!("error: {e}");
        exit::USAGE
    })
}

/// Reads a plan in Fast Downward's format as steps, or prints its diagnostics.
pub fn plan(path: &Path) -> Result<Vec<Step>, u8> {
    let file = read(path).map_err(|e| crate::check::io_error(&e))?;
    let parsed = pddl::parse_plan(&file.text);
    let errors: Vec<&pddl::Diagnostic> =
        parsed.diagnostics.iter().filter(|d| d.is_error()).collect();
    if !errors.is_empty() {
        let srcs = pddl::Sources {
            domain: None,
            problem: None,
            plan: Some(pddl::SourceFile { name: &file.name, text: &file.text }),
        };
        for d in &errors {
            outln!("{}", pddl::render(d, &srcs));
        }
        outln!("cannot execute: the plan file has {}", plural(errors.len(), "error"));
        return Err(exit::INPUT_ERRORS);
    }
    Ok(parsed
        .value
        .steps
        .iter()
        .map(|s| Step {
            name: s.action.to_string().to_ascii_lowercase(),
            args: s.args.iter().map(|a| a.to_string().to_ascii_lowercase()).collect(),
        })
        .collect())
}

/// Reads `plan_path` and executes it in task `task_id`'s simulation, or returns the exit
/// code after saying what went wrong.
pub fn execute(task_id: &str, plan_path: &Path) -> Result<(Task, Vec<Step>, grading::Graded), u8> {
    let task = task(task_id)?;
    let steps = plan(plan_path)?;
    let run = task.run(&steps).map_err(|e| {
        errln!("error: the simulation failed (a bug in pddl-art): {e}");
        exit::INTERNAL
    })?;
    Ok((task, steps, run))
}

/// The largest demo folder or zip read, bytes.
const MAX_DEMO_BYTES: u64 = 2 << 30;

/// Why a demo's files could not be read.
pub enum FilesError {
    /// A file or folder could not be read.
    Io(String),
    /// The zip archive is corrupt or too large.
    Archive(String),
}

/// Reads the files of a demo folder or `.zip`.
pub fn demo_files(path: &Path) -> Result<Files, FilesError> {
    demo_files_io(path).map_err(FilesError::Io)?.map_err(FilesError::Archive)
}

fn demo_files_io(path: &Path) -> Result<Result<Files, String>, String> {
    let meta =
        std::fs::metadata(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    if meta.is_file() {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
        return Ok(demo::archive::unzip(&bytes).map_err(|e| format!("`{}`: {e}", path.display())));
    }
    let mut files = Files::new();
    let mut total = 0;
    let mut stack = vec![path.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries =
            std::fs::read_dir(&dir).map_err(|e| format!("cannot read `{}`: {e}", dir.display()))?;
        for entry in entries {
            let entry = entry.map_err(|e| format!("cannot read `{}`: {e}", dir.display()))?;
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let Ok(rel) = p.strip_prefix(path) else { continue };
            let name: Vec<String> =
                rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
            let bytes =
                std::fs::read(&p).map_err(|e| format!("cannot read `{}`: {e}", p.display()))?;
            total += bytes.len() as u64;
            if total > MAX_DEMO_BYTES {
                return Err(format!(
                    "`{}` holds more than {} GiB",
                    path.display(),
                    MAX_DEMO_BYTES >> 30
                ));
            }
            files.insert(name.join("/"), bytes);
        }
    }
    Ok(Ok(files))
}

/// Reads and validates a demo (with its annotations, apart), or prints every defect (file and
/// JSON path) and returns the exit code.
pub fn demo(path: &Path) -> Result<DemoFile, u8> {
    let files = demo_files(path).map_err(|e| match e {
        FilesError::Io(e) => {
            errln!("error: {e}");
            exit::INPUT_IO
        }
        FilesError::Archive(e) => {
            outln!("invalid demo: {e}");
            exit::DEMO_INVALID
        }
    })?;
    demo::read_demo(&files).map_err(|e| crate::edge::demo_defects(&e, &path.display().to_string()))
}

/// Writes a demo's files to a folder, or to a zip when `path` ends in `.zip`, replacing
/// what is there whole (see [`crate::output_dir`]: the caller has checked the destination).
pub fn write_demo(path: &Path, files: &Files) -> Result<(), String> {
    let is_zip = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("zip"));
    if is_zip {
        let bytes = demo::archive::zip(files).map_err(|e| e.to_string())?;
        return crate::output_dir::write_atomic(path, &bytes);
    }
    crate::output_dir::replace_dir(path, |dir| {
        for (name, bytes) in files {
            let p = dir.join(name);
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent)
                    .map_err(|e| format!("cannot create `{}`: {e}", parent.display()))?;
            }
            std::fs::write(&p, bytes)
                .map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
        }
        Ok(())
    })
}
