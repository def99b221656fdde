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

/// Why a demo's files could not be read.
pub enum FilesError {
    /// A file or folder could not be read.
    Io(String),
    /// The demo is unusable as given (a corrupt or oversized zip, a file that is not a
    /// regular file, too large, or outside the demo folder): the message says where.
    Archive(String),
}

/// Reads the files of a demo folder or `.zip`. Sizes are checked against
/// `demo::archive::MAX_FILE_BYTES` (one file) and `MAX_UNPACKED_BYTES` (all) before
/// anything is read, and reads stop at the limit whatever the file grows to; only regular
/// files are read (no FIFO, device or `/dev/zero` link), and a link must stay inside the
/// demo folder.
pub fn demo_files(path: &Path) -> Result<Files, FilesError> {
    use demo::archive::MAX_UNPACKED_BYTES;
    let meta = std::fs::metadata(path)
        .map_err(|e| FilesError::Io(format!("cannot read `{}`: {e}", path.display())))?;
    if !meta.is_dir() {
        let bytes = read_limited(path, &meta, MAX_UNPACKED_BYTES)?;
        return demo::archive::unzip(&bytes)
            .map_err(|e| FilesError::Archive(format!("`{}`: {e}", path.display())));
    }
    let root = std::fs::canonicalize(path)
        .map_err(|e| FilesError::Io(format!("cannot read `{}`: {e}", path.display())))?;
    let mut files = Files::new();
    let mut total = 0;
    let mut stack = vec![path.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let io =
            |e: std::io::Error| FilesError::Io(format!("cannot read `{}`: {e}", dir.display()));
        for entry in std::fs::read_dir(&dir).map_err(io)? {
            let p = entry.map_err(io)?.path();
            // Where the entry really is: a link is followed, and must stay in the folder.
            let real = std::fs::canonicalize(&p)
                .map_err(|e| FilesError::Archive(format!("`{}`: {e}", p.display())))?;
            if !real.starts_with(&root) {
                return Err(FilesError::Archive(format!(
                    "`{}` lies outside the demo folder (it leads to `{}`)",
                    p.display(),
                    real.display()
                )));
            }
            let meta = std::fs::metadata(&real)
                .map_err(|e| FilesError::Io(format!("cannot read `{}`: {e}", p.display())))?;
            if meta.is_dir() {
                stack.push(p);
                continue;
            }
            let Ok(rel) = p.strip_prefix(path) else { continue };
            let name: Vec<String> =
                rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
            let bytes = read_limited(&p, &meta, demo::archive::MAX_FILE_BYTES)?;
            total += bytes.len() as u64;
            if total > MAX_UNPACKED_BYTES {
                return Err(FilesError::Archive(format!(
                    "`{}` holds more than {} GiB",
                    path.display(),
                    MAX_UNPACKED_BYTES >> 30
                )));
            }
            files.insert(name.join("/"), bytes);
        }
    }
    Ok(files)
}

/// Reads a regular file of at most `limit` bytes (checked before reading, and the read
/// stops at the limit if the file grows meanwhile).
fn read_limited(path: &Path, meta: &std::fs::Metadata, limit: u64) -> Result<Vec<u8>, FilesError> {
    use std::io::Read;
    if !meta.is_file() {
        return Err(FilesError::Archive(format!(
            "`{}` is not a regular file (a device, FIFO or socket): a demo holds files only",
            path.display()
        )));
    }
    let too_large = || {
        FilesError::Archive(format!(
            "`{}` is larger than {} MiB, the most a demo's file may hold",
            path.display(),
            limit >> 20
        ))
    };
    if meta.len() > limit {
        return Err(too_large());
    }
    let file = std::fs::File::open(path)
        .map_err(|e| FilesError::Io(format!("cannot read `{}`: {e}", path.display())))?;
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FilesError::Io(format!("cannot read `{}`: {e}", path.display())))?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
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
