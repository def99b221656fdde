//! `RunsStore`: the shared runs, kept in one SQLite file (`--runs-db`).
//!
//! One table, `runs(id TEXT PRIMARY KEY, created_unix INTEGER NOT NULL, bytes BLOB NOT
//! NULL)`: each row is a share document exactly as it was posted. Rows are never changed (a
//! trigger refuses `UPDATE`), so a run's URL always shows the same run. The database is in
//! WAL mode, so a reader never waits for a writer and a killed proxy loses no stored run.
//!
//! The connection belongs to the store (and so to the `AppState`), behind a mutex; every
//! call runs on tokio's blocking pool, never on the async workers.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use rusqlite::{Connection, OptionalExtension, params};

use crate::run_id::{RunId, RunIdError};

/// The database's layout version (`PRAGMA user_version`); a file of a later layout is
/// refused rather than misread.
pub const STORE_VERSION: i64 = 1;

/// The database's file name under the data folder.
const FILE_NAME: &str = "runs.sqlite3";

/// New ids tried before an insert gives up (one is all it ever takes).
const ID_ATTEMPTS: usize = 4;

/// How long a call waits for another process holding the database's write lock.
const BUSY_TIMEOUT: Duration = Duration::from_secs(5);

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS runs (
    id TEXT PRIMARY KEY NOT NULL,
    created_unix INTEGER NOT NULL,
    bytes BLOB NOT NULL
);
CREATE TRIGGER IF NOT EXISTS runs_are_immutable BEFORE UPDATE ON runs
BEGIN
    SELECT RAISE(ABORT, 'shared runs are immutable');
END;
";

/// Why the store could not be opened or used.
#[derive(Debug, thiserror::Error)]
pub enum RunsStoreError {
    /// There is no `--runs-db` and no folder to put the default file in.
    #[error(
        "no place for the shared runs database (neither XDG_DATA_HOME nor HOME is set; give --runs-db PATH)"
    )]
    NoDefaultPath,
    /// The database's folder could not be created.
    #[error("the shared runs database's folder `{}` cannot be created", .path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// The file system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be opened or set up as the runs database.
    #[error("the shared runs database `{}` cannot be opened", .path.display())]
    Open {
        /// The file as given.
        path: PathBuf,
        /// SQLite's error.
        #[source]
        source: rusqlite::Error,
    },
    /// The file was written by a later proxy, with a layout this one does not know.
    #[error(
        "the shared runs database `{}` has layout version {found}; this proxy reads version {STORE_VERSION}", .path.display()
    )]
    LaterLayout {
        /// The file.
        path: PathBuf,
        /// Its `user_version`.
        found: i64,
    },
    /// A query failed.
    #[error("the shared runs database failed")]
    Sqlite(#[from] rusqlite::Error),
    /// Every new id tried was taken (the random source is broken).
    #[error("no unused run id was found")]
    NoFreeId,
    /// No run id could be made.
    #[error(transparent)]
    Id(#[from] RunIdError),
    /// The blocking task running the query panicked or was cancelled.
    #[error("the shared runs database's worker task failed")]
    Task,
}

/// The shared runs database; cheap to clone (clones share one connection).
#[derive(Clone, Debug)]
pub struct RunsStore {
    path: PathBuf,
    connection: Arc<Mutex<Connection>>,
}

impl RunsStore {
    /// Opens (or creates) the database at `path`, creating its folder, and sets up the table.
    /// Blocking: called once at startup.
    pub fn open(path: &Path) -> Result<RunsStore, RunsStoreError> {
        if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(folder)
                .map_err(|source| RunsStoreError::Folder { path: folder.to_owned(), source })?;
        }
        let open_error = |source| RunsStoreError::Open { path: path.to_owned(), source };
        let connection = Connection::open(path).map_err(open_error)?;
        connection.busy_timeout(BUSY_TIMEOUT).map_err(open_error)?;
        let found: i64 = connection
            .query_row("PRAGMA user_version", [], |row| row.get(0))
            .map_err(open_error)?;
        if found > STORE_VERSION {
            return Err(RunsStoreError::LaterLayout { path: path.to_owned(), found });
        }
        // `journal_mode` answers with the mode now in force; a file system without shared
        // memory may keep another one, which still works (readers then wait for writers).
        let mode: String = connection
            .query_row("PRAGMA journal_mode = WAL", [], |row| row.get(0))
            .map_err(open_error)?;
        if !mode.eq_ignore_ascii_case("wal") {
            tracing::warn!(mode, "the shared runs database is not in WAL mode");
        }
        connection.execute_batch(SCHEMA).map_err(open_error)?;
        connection.pragma_update(None, "user_version", STORE_VERSION).map_err(open_error)?;
        Ok(RunsStore { path: path.to_owned(), connection: Arc::new(Mutex::new(connection)) })
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Stores `bytes` under a new random id.
    pub async fn insert(&self, bytes: Vec<u8>) -> Result<RunId, RunsStoreError> {
        let created_unix = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| i64::try_from(d.as_secs()).unwrap_or(i64::MAX));
        self.blocking(move |connection| {
            // 128 random bits do not collide in practice; a collision would take a new id
            // rather than touch the stored run.
            for _ in 0..ID_ATTEMPTS {
                let id = RunId::random()?;
                let inserted = connection.execute(
                    "INSERT INTO runs (id, created_unix, bytes) VALUES (?1, ?2, ?3) ON CONFLICT (id) DO NOTHING",
                    params![id.to_string(), created_unix, bytes],
                )?;
                if inserted == 1 {
                    return Ok(id);
                }
            }
            Err(RunsStoreError::NoFreeId)
        })
        .await
    }

    /// The bytes stored under `id`, if any.
    pub async fn get(&self, id: RunId) -> Result<Option<Vec<u8>>, RunsStoreError> {
        self.blocking(move |connection| {
            let bytes = connection
                .query_row("SELECT bytes FROM runs WHERE id = ?1", [id.to_string()], |row| {
                    row.get(0)
                })
                .optional()?;
            Ok(bytes)
        })
        .await
    }

    /// Whether a run is stored under `id`.
    pub async fn contains(&self, id: RunId) -> Result<bool, RunsStoreError> {
        self.blocking(move |connection| {
            let found = connection
                .query_row("SELECT 1 FROM runs WHERE id = ?1", [id.to_string()], |_| Ok(()))
                .optional()?;
            Ok(found.is_some())
        })
        .await
    }

    /// Runs `work` with the connection on tokio's blocking pool.
    async fn blocking<T: Send + 'static>(
        &self,
        work: impl FnOnce(&Connection) -> Result<T, RunsStoreError> + Send + 'static,
    ) -> Result<T, RunsStoreError> {
        let connection = self.connection.clone();
        tokio::task::spawn_blocking(move || {
            // A panic while the lock was held cannot leave a half-done write behind (SQLite
            // rolls back an unfinished statement), so the connection stays usable.
            let connection = connection.lock().unwrap_or_else(PoisonError::into_inner);
            work(&connection)
        })
        .await
        .map_err(|_| RunsStoreError::Task)?
    }
}

/// The default database file: `$XDG_DATA_HOME/pddl-art/runs.sqlite3`, else
/// `$HOME/.local/share/pddl-art/runs.sqlite3` (an empty or relative `XDG_DATA_HOME` is
/// ignored, as the XDG base directory specification asks).
pub fn default_path(env: &BTreeMap<String, String>) -> Result<PathBuf, RunsStoreError> {
    let var = |name: &str| env.get(name).map(PathBuf::from).filter(|p| p.is_absolute());
    var("XDG_DATA_HOME")
        .or_else(|| var("HOME").map(|home| home.join(".local").join("share")))
        .map(|data| data.join("pddl-art").join(FILE_NAME))
        .ok_or(RunsStoreError::NoDefaultPath)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs.iter().map(|(k, v)| ((*k).to_owned(), (*v).to_owned())).collect()
    }

    #[test]
    fn default_path_follows_xdg_then_home() {
        let path = |pairs: &[(&str, &str)]| default_path(&env(pairs)).ok();
        assert_eq!(
            path(&[("XDG_DATA_HOME", "/data"), ("HOME", "/home/u")]),
            Some(PathBuf::from("/data/pddl-art/runs.sqlite3"))
        );
        assert_eq!(
            path(&[("HOME", "/home/u")]),
            Some(PathBuf::from("/home/u/.local/share/pddl-art/runs.sqlite3"))
        );
        assert_eq!(
            path(&[("XDG_DATA_HOME", "relative"), ("HOME", "/home/u")]),
            Some(PathBuf::from("/home/u/.local/share/pddl-art/runs.sqlite3"))
        );
        assert_eq!(
            path(&[("XDG_DATA_HOME", ""), ("HOME", "/home/u")]),
            Some(PathBuf::from("/home/u/.local/share/pddl-art/runs.sqlite3"))
        );
        assert_eq!(path(&[]), None);
        assert_eq!(path(&[("HOME", "")]), None);
    }

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("pddl-art-runs-store-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[tokio::test]
    async fn stores_reads_and_never_changes_runs() {
        let dir = scratch("store");
        let path = dir.join("nested/runs.sqlite3");
        let store = RunsStore::open(&path).unwrap();
        let id = store.insert(b"{\"a\": 1}".to_vec()).await.unwrap();
        assert_eq!(store.get(id).await.unwrap().as_deref(), Some(&b"{\"a\": 1}"[..]));
        assert!(store.contains(id).await.unwrap());
        let other = RunId::parse("00000000000000000000000000000000").unwrap();
        assert_eq!(store.get(other).await.unwrap(), None);
        assert!(!store.contains(other).await.unwrap());
        let update = store
            .blocking(|c| Ok(c.execute("UPDATE runs SET bytes = x'00'", [])?))
            .await
            .unwrap_err();
        assert!(format!("{:?}", update).contains("immutable"), "{update:?}");
        drop(store);
        // Reopened: the run is still there, unchanged.
        let store = RunsStore::open(&path).unwrap();
        assert_eq!(store.get(id).await.unwrap().as_deref(), Some(&b"{\"a\": 1}"[..]));
        let mode: String = store
            .blocking(|c| Ok(c.query_row("PRAGMA journal_mode", [], |r| r.get(0))?))
            .await
            .unwrap();
        assert_eq!(mode, "wal");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_files_it_cannot_use() {
        let dir = scratch("refuse");
        std::fs::create_dir_all(&dir).unwrap();
        // A folder where the file should be.
        let error = RunsStore::open(&dir).unwrap_err();
        assert!(matches!(error, RunsStoreError::Open { .. }), "{error:?}");
        // A file where the folder should be.
        std::fs::write(dir.join("file"), b"x").unwrap();
        let error = RunsStore::open(&dir.join("file/runs.sqlite3")).unwrap_err();
        assert!(matches!(error, RunsStoreError::Folder { .. }), "{error:?}");
        // Not a database.
        std::fs::write(dir.join("text.sqlite3"), b"not a database, only text".repeat(100)).unwrap();
        let error = RunsStore::open(&dir.join("text.sqlite3")).unwrap_err();
        assert!(error.to_string().contains("text.sqlite3"), "{error}");
        // A later layout.
        let later = dir.join("later.sqlite3");
        Connection::open(&later).unwrap().pragma_update(None, "user_version", 2).unwrap();
        let error = RunsStore::open(&later).unwrap_err();
        assert!(error.to_string().contains("layout version 2"), "{error}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
