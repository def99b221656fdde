//! A demonstration the user brings: a demo folder (picked, or dropped) or a `.zip`, read into
//! the bytes the worker validates ([`protocol::RunSource::Files`] or `Zip`).
//!
//! Sizes are checked before anything is read, so a huge drop is refused at once and in
//! words; the worker then checks the demo itself (its own limits, every defect with file,
//! line and JSON path). The path logic is plain data, tested natively.

use protocol::{DemoFileBytes, RunSource};

/// The most the page reads of one upload (all files together). A demo is read into memory
/// and copied once to the worker; larger demos are for the CLI.
pub const MAX_UPLOAD_BYTES: u64 = 512 * 1024 * 1024;
/// The most one file may hold (the demo reader's own limit, `demo::archive::MAX_FILE_BYTES`,
/// for any file inside a demo; a `.zip` may be as large as the whole upload).
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;
/// The most files one upload may hold.
pub const MAX_FILES: usize = 100_000;

/// A file the user gave, before it is read: its path inside the demo and its size.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Listed {
    /// The path as the browser gives it (`mydemo/frames/000000.png`, or a bare name).
    pub path: String,
    /// Its size in bytes.
    pub size: u64,
}

/// What an upload is, once its listing is checked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One `.zip`: the file at this index.
    Zip(usize),
    /// A folder: each file's index and its path inside the demo folder.
    Folder(Vec<(usize, String)>),
}

/// Why an upload is refused before it is read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// Nothing was given.
    Empty,
    /// More than one file and not a folder, or a `.zip` among other files.
    Mixed(String),
    /// Too large, in words.
    TooLarge(String),
    /// No `demo.json` in the folder.
    NoDemoJson,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::Empty => write!(f, "nothing was given: pick a demo folder or a .zip"),
            Refusal::Mixed(what) => write!(f, "{what}"),
            Refusal::TooLarge(what) => write!(f, "{what}"),
            Refusal::NoDemoJson => write!(
                f,
                "the folder has no demo.json at its top (a demo folder holds demo.json, trajectory.jsonl and frames/; see assets/demos/FORMAT.md)"
            ),
        }
    }
}

fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / (1024.0 * 1024.0))
}

/// Checks a listing (sizes, counts, what it is) before any byte is read.
pub fn shape(listed: &[Listed]) -> Result<Shape, Refusal> {
    if listed.is_empty() {
        return Err(Refusal::Empty);
    }
    if listed.len() > MAX_FILES {
        return Err(Refusal::TooLarge(format!(
            "{} files: the page reads at most {MAX_FILES}",
            listed.len()
        )));
    }
    let total: u64 = listed.iter().map(|l| l.size).sum();
    if total > MAX_UPLOAD_BYTES {
        return Err(Refusal::TooLarge(format!(
            "the demo is {}: the page reads at most {} (use `pddl-art run --demo` for larger ones)",
            mib(total),
            mib(MAX_UPLOAD_BYTES)
        )));
    }
    let zips: Vec<usize> = (0..listed.len())
        .filter(|&i| listed[i].path.to_ascii_lowercase().ends_with(".zip"))
        .collect();
    match (zips.as_slice(), listed.len()) {
        ([i], 1) => return Ok(Shape::Zip(*i)),
        ([_, ..], _) => {
            return Err(Refusal::Mixed(
                "give one .zip on its own, or a demo folder (not both, not several zips)".into(),
            ));
        }
        _ => {}
    }
    if let Some(big) = listed.iter().find(|l| l.size > MAX_FILE_BYTES) {
        return Err(Refusal::TooLarge(format!(
            "{} is {}: a file inside a demo may hold at most {}",
            big.path,
            mib(big.size),
            mib(MAX_FILE_BYTES)
        )));
    }
    let paths = inside_folder(listed.iter().map(|l| l.path.as_str()));
    if !paths.iter().any(|p| p == "demo.json") {
        return Err(match listed.len() {
            1 => Refusal::Mixed(format!(
                "{} alone is not a demo: give the demo folder or its .zip",
                listed[0].path
            )),
            _ => Refusal::NoDemoJson,
        });
    }
    Ok(Shape::Folder(paths.into_iter().enumerate().collect()))
}

/// Paths made relative to the demo folder: a top folder that every path shares
/// (`mydemo/` of a picked or dropped folder) is dropped; separators become `/`.
pub fn inside_folder<'a>(paths: impl Iterator<Item = &'a str> + Clone) -> Vec<String> {
    let clean = |p: &str| p.replace('\\', "/").trim_start_matches('/').to_owned();
    let all: Vec<String> = paths.map(clean).collect();
    let top = all.first().and_then(|p| p.split_once('/')).map(|(top, _)| format!("{top}/"));
    match top {
        Some(top)
            if all.iter().all(|p| p.starts_with(&top)) && !all.iter().any(|p| p == "demo.json") =>
        {
            all.iter().map(|p| p[top.len()..].to_owned()).collect()
        }
        _ => all,
    }
}

/// The source the worker is given for the read files.
pub fn source(shape: &Shape, mut bytes: Vec<Vec<u8>>) -> RunSource {
    match shape {
        Shape::Zip(_) => RunSource::Zip { bytes: bytes.pop().unwrap_or_default() },
        Shape::Folder(paths) => RunSource::Files {
            files: paths
                .iter()
                .zip(bytes)
                .map(|((_, path), bytes)| DemoFileBytes { path: path.clone(), bytes })
                .collect(),
        },
    }
}

/// What the page shows of an upload.
#[derive(Clone, Debug, PartialEq)]
pub struct Upload {
    /// A line naming it (`mydemo: 120 files, 3.2 MiB` / `demo.zip, 3.0 MiB`).
    pub label: String,
    /// What the worker runs on.
    pub source: RunSource,
}

/// Reading the browser's files (the only part that needs a browser).
pub mod browser {
    use js_sys::{Array, Promise, Reflect, Uint8Array};
    use wasm_bindgen::{JsCast, JsValue};
    use wasm_bindgen_futures::JsFuture;
    use web_sys::{DataTransfer, File, FileList, FileSystemDirectoryEntry, FileSystemEntry};

    use super::{Listed, Shape, Upload, mib, shape, source};
    use crate::link::describe;

    fn path_of(file: &File) -> String {
        let relative = Reflect::get(file, &JsValue::from_str("webkitRelativePath"))
            .ok()
            .and_then(|v| v.as_string())
            .unwrap_or_default();
        if relative.is_empty() { file.name() } else { relative }
    }

    /// The files of a file input (a folder picker gives each file's path in the folder).
    pub fn from_list(list: &FileList) -> Vec<(String, File)> {
        (0..list.length()).filter_map(|i| list.item(i)).map(|f| (path_of(&f), f)).collect()
    }

    /// The entries of a drop, taken while the drop event lasts (the browser empties its
    /// list afterwards).
    pub fn drop_entries(data: &DataTransfer) -> Vec<FileSystemEntry> {
        let items = data.items();
        (0..items.length())
            .filter_map(|i| items.get(i))
            .filter(|item| item.kind() == "file")
            .filter_map(|item| item.webkit_get_as_entry().ok().flatten())
            .collect()
    }

    async fn entries_of(dir: &FileSystemDirectoryEntry) -> Result<Vec<FileSystemEntry>, String> {
        let reader = dir.create_reader();
        let mut all = Vec::new();
        loop {
            let mut failed = None;
            let promise = Promise::new(&mut |resolve, reject| {
                if let Err(e) = reader.read_entries_with_callback_and_callback(&resolve, &reject) {
                    failed = Some(describe(&e));
                }
            });
            if let Some(e) = failed {
                return Err(format!("{} cannot be listed: {e}", dir.full_path()));
            }
            let batch = JsFuture::from(promise)
                .await
                .map_err(|e| format!("{} cannot be listed: {}", dir.full_path(), describe(&e)))?;
            let batch: Array = batch.unchecked_into();
            if batch.length() == 0 {
                return Ok(all);
            }
            all.extend(batch.iter().map(JsCast::unchecked_into::<FileSystemEntry>));
            if all.len() > super::MAX_FILES {
                return Ok(all);
            }
        }
    }

    async fn file_of(entry: &FileSystemEntry) -> Result<File, String> {
        let entry: &web_sys::FileSystemFileEntry = entry.unchecked_ref();
        let promise = Promise::new(&mut |resolve, reject| {
            entry.file_with_callback_and_callback(&resolve, &reject);
        });
        JsFuture::from(promise)
            .await
            .map(JsCast::unchecked_into)
            .map_err(|e| format!("{} cannot be read: {}", entry.full_path(), describe(&e)))
    }

    /// The files under dropped entries (folders walked), each with its path from the drop.
    pub async fn from_drop(entries: Vec<FileSystemEntry>) -> Result<Vec<(String, File)>, String> {
        let mut files = Vec::new();
        let mut pending = entries;
        while let Some(entry) = pending.pop() {
            if entry.is_directory() {
                pending.extend(entries_of(entry.unchecked_ref()).await?);
            } else if entry.is_file() {
                let path = entry.full_path().trim_start_matches('/').to_owned();
                files.push((path, file_of(&entry).await?));
            }
            if files.len() + pending.len() > super::MAX_FILES {
                break;
            }
        }
        files.sort_by(|a, b| a.0.cmp(&b.0));
        Ok(files)
    }

    async fn bytes_of(path: &str, file: &File) -> Result<Vec<u8>, String> {
        let buffer = JsFuture::from(file.array_buffer())
            .await
            .map_err(|e| format!("{path} cannot be read: {}", describe(&e)))?;
        Ok(Uint8Array::new(&buffer).to_vec())
    }

    /// Checks the listing, then reads the files.
    pub async fn read(files: Vec<(String, File)>) -> Result<Upload, String> {
        let listed: Vec<Listed> = files
            .iter()
            .map(|(path, f)| Listed { path: path.clone(), size: f.size().max(0.0) as u64 })
            .collect();
        let shape = shape(&listed).map_err(|e| e.to_string())?;
        let total: u64 = listed.iter().map(|l| l.size).sum();
        let (label, indices): (String, Vec<usize>) = match &shape {
            Shape::Zip(i) => (format!("{}, {}", listed[*i].path, mib(total)), vec![*i]),
            Shape::Folder(paths) => {
                let top = listed[0].path.split_once('/').map_or("demo folder", |(t, _)| t);
                let label = format!("{top}: {} files, {}", paths.len(), mib(total));
                (label, paths.iter().map(|(i, _)| *i).collect())
            }
        };
        let mut bytes = Vec::with_capacity(indices.len());
        for i in indices {
            let (path, file) = &files[i];
            bytes.push(bytes_of(path, file).await?);
        }
        Ok(Upload { label, source: source(&shape, bytes) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listed(items: &[(&str, u64)]) -> Vec<Listed> {
        items.iter().map(|(p, s)| Listed { path: (*p).into(), size: *s }).collect()
    }

    #[test]
    fn a_picked_folder_loses_its_top_folder_name() {
        let l = listed(&[("mydemo/demo.json", 10), ("mydemo/frames/000000.png", 5)]);
        let Ok(Shape::Folder(paths)) = shape(&l) else { panic!("{:?}", shape(&l)) };
        assert_eq!(paths, [(0, "demo.json".into()), (1, "frames/000000.png".into())]);
        // Files given without a folder keep their names.
        let l = listed(&[("demo.json", 10), ("trajectory.jsonl", 5)]);
        assert_eq!(
            shape(&l),
            Ok(Shape::Folder(vec![(0, "demo.json".into()), (1, "trajectory.jsonl".into())]))
        );
        assert_eq!(inside_folder(["a\\demo.json", "a\\x"].into_iter()), ["demo.json", "x"]);
    }

    #[test]
    fn one_zip_is_a_zip_and_mixtures_are_refused() {
        assert_eq!(shape(&listed(&[("Demo.ZIP", 10)])), Ok(Shape::Zip(0)));
        assert!(matches!(
            shape(&listed(&[("a.zip", 1), ("demo.json", 1)])),
            Err(Refusal::Mixed(_))
        ));
        assert!(matches!(shape(&listed(&[("notes.txt", 1)])), Err(Refusal::Mixed(_))));
        assert_eq!(shape(&listed(&[("d/x.json", 1), ("d/y", 1)])), Err(Refusal::NoDemoJson));
        assert_eq!(shape(&[]), Err(Refusal::Empty));
    }

    #[test]
    fn sizes_are_refused_before_reading_with_the_limit_named() {
        let huge = listed(&[("d/demo.json", 1), ("d/frames/0.png", MAX_FILE_BYTES + 1)]);
        let Err(Refusal::TooLarge(message)) = shape(&huge) else { panic!() };
        assert!(message.contains("d/frames/0.png") && message.contains("64.0 MiB"), "{message}");
        let total = listed(&[("big.zip", MAX_UPLOAD_BYTES + 1)]);
        let Err(Refusal::TooLarge(message)) = shape(&total) else { panic!() };
        assert!(message.contains("512.0 MiB"), "{message}");
    }

    #[test]
    fn the_source_pairs_paths_with_bytes() {
        let folder = Shape::Folder(vec![(0, "demo.json".into()), (1, "trajectory.jsonl".into())]);
        let RunSource::Files { files } = source(&folder, vec![b"{}".to_vec(), b"".to_vec()]) else {
            panic!()
        };
        assert_eq!(files[0].path, "demo.json");
        assert_eq!(files[0].bytes, b"{}");
        assert_eq!(source(&Shape::Zip(0), vec![vec![1, 2]]), RunSource::Zip { bytes: vec![1, 2] });
    }
}
