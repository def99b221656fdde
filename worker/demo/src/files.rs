//! A set of files as values: relative path (with `/`) to bytes. A demo folder, a zip
//! archive and a browser upload all become one of these.

use std::collections::BTreeMap;

/// Files by relative path.
pub type Files = BTreeMap<String, Vec<u8>>;

/// The paths under `dir/` (sorted), without the prefix.
pub fn under<'a>(files: &'a Files, dir: &str) -> Vec<(&'a str, &'a [u8])> {
    let prefix = format!("{}/", dir.trim_end_matches('/'));
    files
        .iter()
        .filter_map(|(k, v)| k.strip_prefix(&prefix).map(|rest| (rest, v.as_slice())))
        .filter(|(rest, _)| !rest.is_empty() && !rest.contains('/'))
        .collect()
}

/// Strips one leading folder shared by every path (a zip of a folder holds `demo/...`).
pub fn strip_common_root(files: Files) -> Files {
    let Some(first) = files.keys().next() else { return files };
    let Some((root, _)) = first.split_once('/') else { return files };
    let prefix = format!("{root}/");
    if files.contains_key("demo.json") || !files.keys().all(|k| k.starts_with(&prefix)) {
        return files;
    }
    files
        .into_iter()
        .map(|(k, v)| (k[prefix.len()..].to_string(), v))
        .filter(|(k, _)| !k.is_empty())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shared_root_folder_is_stripped() {
        let files: Files =
            [("d/demo.json".to_string(), vec![1]), ("d/frames/000000.png".to_string(), vec![2])]
                .into();
        let stripped = strip_common_root(files);
        assert!(stripped.contains_key("demo.json"));
        assert_eq!(under(&stripped, "frames"), vec![("000000.png", &[2u8][..])]);
    }

    #[test]
    fn different_roots_are_kept() {
        let files: Files =
            [("a/demo.json".to_string(), vec![1]), ("b/x".to_string(), vec![2])].into();
        assert_eq!(strip_common_root(files.clone()), files);
    }
}
