//! Where results go. A destination is checked before any work is done (so no model call is
//! paid for output that cannot be written); files pddl-art did not write are not replaced
//! unless the user says so (`--force`); every file is written under a temporary name and
//! renamed into place, and a folder is swapped whole, so an interrupted write leaves the old
//! files or the new ones, never a mix.

use std::path::{Path, PathBuf};

/// The files `pddl-art run` writes into its `--out` folder.
pub const RUN_OUTPUTS: [&str; 5] = ["domain.pddl", "problem.pddl", "plan", "run.json", "demo"];

/// Whether `dir/run.json` is a run record pddl-art wrote.
fn holds_a_run_record(dir: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("run.json")) else { return false };
    serde_json::from_str::<serde_json::Value>(&text)
        .is_ok_and(|v| v["format"] == pipeline::run::record::FORMAT)
}

/// Checks that `dir` can take `pddl-art run`'s outputs: not a file, writable, and holding
/// none of [`RUN_OUTPUTS`] unless they are a previous run's (its `run.json` is a run record)
/// or `force`. Creates the folder.
pub fn check_run_out(dir: &Path, force: bool) -> Result<(), String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!("`{}` exists and is not a folder", dir.display()));
    }
    let present: Vec<&str> =
        RUN_OUTPUTS.iter().copied().filter(|name| dir.join(name).exists()).collect();
    if !present.is_empty() && !force && !holds_a_run_record(dir) {
        return Err(format!(
            "`{}` already holds {}, which no earlier pddl-art run wrote (there is no run record): give --force to replace them, or another --out",
            dir.display(),
            present.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    check_writable(dir)
}

/// Checks that `path` (a file or folder to be written) can take a demo: absent, or a
/// previous demo (a zip or folder with `demo.json`), or anything with `force`; and that its
/// parent folder is writable. Creates the parent.
pub fn check_demo_out(path: &Path, force: bool) -> Result<(), String> {
    let is_zip = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("zip"));
    if path.exists() && !force {
        let is_demo = if path.is_dir() {
            path.join(demo::format::META_FILE).is_file()
                || std::fs::read_dir(path).is_ok_and(|mut d| d.next().is_none())
        } else {
            is_zip
                && std::fs::read(path).ok().and_then(|b| demo::archive::unzip(&b).ok()).is_some_and(
                    |files| {
                        demo::files::strip_common_root(files).contains_key(demo::format::META_FILE)
                    },
                )
        };
        if !is_demo {
            return Err(format!(
                "`{}` exists and is not a demo pddl-art wrote: give --force to replace it, or another --out",
                path.display()
            ));
        }
    }
    let parent = parent_of(path);
    std::fs::create_dir_all(&parent)
        .map_err(|e| format!("cannot create `{}`: {e}", parent.display()))?;
    check_writable(&parent)
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(p) => p.to_path_buf(),
        None => PathBuf::from("."),
    }
}

/// A name beside `path` for a temporary copy (hidden, and naming this process).
fn temporary(path: &Path, what: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    parent_of(path).join(format!(".{name}.{what}-{}", std::process::id()))
}

fn check_writable(dir: &Path) -> Result<(), String> {
    let probe = temporary(&dir.join("write-check"), "probe");
    std::fs::write(&probe, b"")
        .map_err(|e| format!("cannot write into `{}`: {e}", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Writes `bytes` to `path` under a temporary name, then renames it into place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = temporary(path, "new");
    std::fs::write(&tmp, bytes).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write `{}`: {e}", path.display())
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write `{}`: {e}", path.display())
    })
}

/// Replaces the folder `path` with one that `fill` writes under a temporary name: the old
/// folder is moved aside, the new one renamed into place, then the old one removed.
pub fn replace_dir(
    path: &Path,
    fill: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let (new, old) = (temporary(path, "new"), temporary(path, "old"));
    let _ = std::fs::remove_dir_all(&new);
    std::fs::create_dir_all(&new).map_err(|e| format!("cannot create `{}`: {e}", new.display()))?;
    if let Err(e) = fill(&new) {
        let _ = std::fs::remove_dir_all(&new);
        return Err(e);
    }
    let had_old = path.exists();
    if had_old {
        std::fs::rename(path, &old)
            .map_err(|e| format!("cannot replace `{}`: {e}", path.display()))?;
    }
    if let Err(e) = std::fs::rename(&new, path) {
        if had_old {
            let _ = std::fs::rename(&old, path);
        }
        let _ = std::fs::remove_dir_all(&new);
        return Err(format!("cannot replace `{}`: {e}", path.display()));
    }
    if had_old {
        if old.is_dir() {
            let _ = std::fs::remove_dir_all(&old);
        } else {
            let _ = std::fs::remove_file(&old);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("pddl-art-out-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_users_files_are_kept_unless_forced_and_a_previous_run_is_replaced() {
        let dir = scratch("users");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("domain.pddl"), "mine").unwrap();
        let err = check_run_out(&dir, false).unwrap_err();
        assert!(err.contains("`domain.pddl`") && err.contains("--force"), "{err}");
        assert!(check_run_out(&dir, true).is_ok());
        std::fs::write(dir.join("run.json"), r#"{"format": "pddl-art-run"}"#).unwrap();
        assert!(check_run_out(&dir, false).is_ok(), "a previous run's folder");
        let file = dir.join("a-file");
        std::fs::write(&file, "x").unwrap();
        assert!(check_run_out(&file, true).unwrap_err().contains("is not a folder"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writes_replace_whole_files_and_folders() {
        let dir = scratch("atomic");
        std::fs::create_dir_all(dir.join("demo/frames")).unwrap();
        std::fs::write(dir.join("demo/frames/old.png"), "old").unwrap();
        write_atomic(&dir.join("plan"), b"(a)\n").unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("plan")).unwrap(), "(a)\n");
        replace_dir(&dir.join("demo"), |tmp| {
            std::fs::write(tmp.join("demo.json"), "{}").map_err(|e| e.to_string())
        })
        .unwrap();
        assert!(dir.join("demo/demo.json").is_file() && !dir.join("demo/frames").exists());
        // A failed fill leaves the old folder as it was.
        assert!(replace_dir(&dir.join("demo"), |_| Err("no".into())).is_err());
        assert!(dir.join("demo/demo.json").is_file());
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "no temporary left: {names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
