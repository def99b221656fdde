//! Zip archives in memory: a demo as one `.zip` (PNGs stored, text deflated), and reading
//! one back with limits, so that a hostile archive cannot exhaust memory.

use std::io::{Cursor, Read, Write};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipArchive, ZipWriter};

use crate::files::{Files, strip_common_root};

/// The most a demo may hold in all (a folder's files, or what an archive unpacks to), bytes.
pub const MAX_UNPACKED_BYTES: u64 = 2 << 30;
/// The most one file of a demo may hold, bytes (a 4K PNG frame is about 25 MB).
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// The most entries one archive may hold.
pub const MAX_ENTRIES: usize = 200_000;

/// Why an archive cannot be read or written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ArchiveError {
    /// Not a readable zip archive.
    #[error("not a readable zip archive: {0}")]
    Corrupt(String),
    /// An entry could not be unpacked.
    #[error("zip entry `{name}`: {message}")]
    Entry {
        /// The entry.
        name: String,
        /// What went wrong.
        message: String,
    },
    /// Too large or too many entries.
    #[error("the archive is too large: {0}")]
    TooLarge(String),
    /// Writing failed.
    #[error("cannot write the zip archive: {0}")]
    Write(String),
}

/// Packs files into a zip archive.
pub fn zip(files: &Files) -> Result<Vec<u8>, ArchiveError> {
    let mut w = ZipWriter::new(Cursor::new(Vec::new()));
    let w_err = |e: zip::result::ZipError| ArchiveError::Write(e.to_string());
    for (name, bytes) in files {
        let method = if name.ends_with(".png") {
            CompressionMethod::Stored
        } else {
            CompressionMethod::Deflated
        };
        let options = SimpleFileOptions::default()
            .compression_method(method)
            .large_file(bytes.len() > u32::MAX as usize / 2);
        w.start_file(name.as_str(), options).map_err(w_err)?;
        w.write_all(bytes).map_err(|e| ArchiveError::Write(e.to_string()))?;
    }
    Ok(w.finish().map_err(w_err)?.into_inner())
}

/// Unpacks a zip archive (directories skipped, one shared root folder stripped).
pub fn unzip(bytes: &[u8]) -> Result<Files, ArchiveError> {
    let mut archive =
        ZipArchive::new(Cursor::new(bytes)).map_err(|e| ArchiveError::Corrupt(e.to_string()))?;
    if archive.len() > MAX_ENTRIES {
        return Err(ArchiveError::TooLarge(format!(
            "{} entries (at most {MAX_ENTRIES})",
            archive.len()
        )));
    }
    let mut files = Files::new();
    let mut total: u64 = 0;
    for k in 0..archive.len() {
        let mut entry = archive.by_index(k).map_err(|e| ArchiveError::Corrupt(e.to_string()))?;
        if entry.is_dir() {
            continue;
        }
        let name =
            entry.name().map_err(|e| ArchiveError::Corrupt(e.to_string()))?.replace('\\', "/");
        let Some(safe) = entry.enclosed_name() else {
            return Err(ArchiveError::Entry {
                name,
                message: "its path leaves the archive".into(),
            });
        };
        let safe = safe.to_string_lossy().replace('\\', "/");
        // The declared size is checked before anything is inflated, and inflation stops at
        // it: an entry that inflates beyond what it declares is refused, not buffered.
        let declared = entry.size();
        if declared > MAX_FILE_BYTES {
            return Err(ArchiveError::Entry {
                name,
                message: format!(
                    "declares {declared} bytes (a demo's file may hold at most {MAX_FILE_BYTES})"
                ),
            });
        }
        if total + declared > MAX_UNPACKED_BYTES {
            return Err(ArchiveError::TooLarge(format!(
                "it unpacks to more than {MAX_UNPACKED_BYTES} bytes"
            )));
        }
        let mut out = Vec::with_capacity(usize::try_from(declared).unwrap_or(0));
        let read = (&mut entry)
            .take(declared + 1)
            .read_to_end(&mut out)
            .map_err(|e| ArchiveError::Entry { name: name.clone(), message: e.to_string() })?;
        if read as u64 > declared {
            return Err(ArchiveError::Entry {
                name,
                message: format!("inflates beyond the {declared} bytes it declares"),
            });
        }
        total += read as u64;
        files.insert(safe, out);
    }
    Ok(strip_common_root(files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_entry_larger_than_a_demo_file_may_be_is_refused_before_it_is_inflated() {
        let files: Files =
            [("trajectory.jsonl".to_string(), vec![b' '; (MAX_FILE_BYTES + 1) as usize])].into();
        let zipped = zip(&files).unwrap();
        match unzip(&zipped) {
            Err(ArchiveError::Entry { name, message }) => {
                assert_eq!(name, "trajectory.jsonl");
                assert!(
                    message.starts_with(&format!("declares {} bytes", MAX_FILE_BYTES + 1)),
                    "{message}"
                );
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn files_survive_a_round_trip() {
        let files: Files = [
            ("demo.json".to_string(), b"{\"a\": 1}".to_vec()),
            ("frames/000000.png".to_string(), vec![0x89, b'P', b'N', b'G']),
        ]
        .into();
        assert_eq!(unzip(&zip(&files).unwrap()).unwrap(), files);
    }

    #[test]
    fn garbage_is_reported_not_panicked_on() {
        assert!(matches!(unzip(b"not a zip at all"), Err(ArchiveError::Corrupt(_))));
        let mut z = zip(&[("a".to_string(), vec![1; 1000])].into()).unwrap();
        let n = z.len();
        z.truncate(n / 2);
        assert!(unzip(&z).is_err());
    }
}
