//! `AppFiles`: the browser app's static files (`--app-dir DIR`), served beside the API.
//!
//! Hand-written rather than tower-http's `ServeDir` (feature `fs`): `ServeDir` refuses `..`
//! and other non-normal path components, but it follows symlinks wherever they point, so a
//! link in the app folder would serve any file of the machine; refusing that would mean
//! re-resolving every path (and each `.br`/`.gz` sibling) in front of it. It also names
//! `.html` without a charset and has no notion of the cache rules below, which would need
//! another layer keyed on the path. What is left is small: a path check, a canonical path
//! that must stay under the canonical root, a choice of precompressed sibling, a content
//! type, a cache rule and an `ETag`.
//!
//! Rules:
//! - `GET /` is `index.html`; other paths name files under the root. A segment that is empty,
//!   starts with `.` (so `.`, `..`, `.git`), or holds `/`, `\`, `:` or a control character
//!   once percent-decoded is refused; so is a path whose canonical form (symlinks resolved)
//!   is outside the root, a directory (nothing is listed) and anything but a regular file.
//!   All of these, like a missing file, are a 404.
//! - `FILE.br` (preferred) or `FILE.gz` is served instead of `FILE` when it exists (under the
//!   same checks) and `Accept-Encoding` allows it, with `Content-Encoding`; every answer has
//!   `Vary: Accept-Encoding`.
//! - A content-hashed name (`-` or `.` then 8 or more hex digits before the extension, e.g.
//!   `app-3f9a1c0d2b.wasm`) is cached for a year, `immutable`; every other name, `index.html`
//!   and `worker.js` included, gets `no-cache` (revalidated each time through the `ETag`).

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use axum::body::Body;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};

/// The page a request for `/` gets.
pub const INDEX: &str = "index.html";

/// `Cache-Control` of content-hashed names.
pub const IMMUTABLE: &str = "public, max-age=31536000, immutable";
/// `Cache-Control` of every other name.
pub const NO_CACHE: &str = "no-cache";

/// The shortest hex run that makes a name content-hashed.
const MIN_HASH_DIGITS: usize = 8;

/// Why `--app-dir` cannot be served.
#[derive(Debug, thiserror::Error)]
pub enum AppDirError {
    /// The folder does not exist or cannot be resolved.
    #[error("app directory `{}` cannot be opened", .path.display())]
    Missing {
        /// The folder as given.
        path: PathBuf,
        /// The file system's error.
        #[source]
        source: std::io::Error,
    },
    /// The path is not a folder.
    #[error("app directory `{}` is not a directory", .0.display())]
    NotADirectory(PathBuf),
}

/// Why a file is not served.
#[derive(Debug, thiserror::Error)]
pub enum AppFileError {
    /// No such file, a refused path, a directory or a path leaving the root.
    #[error("Not found: this path is not a file of the app.")]
    NotFound,
    /// The file exists but could not be read.
    #[error("The file could not be read.")]
    Unreadable,
}

impl IntoResponse for AppFileError {
    fn into_response(self) -> Response {
        let status = match self {
            Self::NotFound => StatusCode::NOT_FOUND,
            Self::Unreadable => StatusCode::INTERNAL_SERVER_ERROR,
        };
        let mut response = (status, format!("{self}\n")).into_response();
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("text/plain; charset=utf-8"));
        headers.insert(header::CACHE_CONTROL, HeaderValue::from_static(NO_CACHE));
        headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
        response
    }
}

/// A precompressed variant of a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// `FILE.br`.
    Brotli,
    /// `FILE.gz`.
    Gzip,
}

impl Encoding {
    /// The `Content-Encoding` value.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Brotli => "br",
            Self::Gzip => "gzip",
        }
    }

    fn suffix(self) -> &'static str {
        match self {
            Self::Brotli => ".br",
            Self::Gzip => ".gz",
        }
    }
}

/// The encodings an `Accept-Encoding` header allows, most preferred first (`br` before
/// `gzip`, whatever their weights, as long as they are not `q=0`). `*` allows both unless
/// they are named with `q=0`; `x-gzip` is `gzip`.
pub fn accepted_encodings(header: Option<&str>) -> Vec<Encoding> {
    let mut br = None;
    let mut gzip = None;
    let mut any = None;
    for item in header.unwrap_or_default().split(',') {
        let mut parts = item.split(';');
        let coding = parts.next().unwrap_or_default().trim().to_ascii_lowercase();
        let q = parts
            .filter_map(|p| p.trim().strip_prefix("q=").or_else(|| p.trim().strip_prefix("Q=")))
            .find_map(|v| v.trim().parse::<f32>().ok())
            .unwrap_or(1.0);
        let allowed = q > 0.0;
        match coding.as_str() {
            "br" => br = Some(allowed),
            "gzip" | "x-gzip" => gzip = Some(allowed),
            "*" => any = Some(allowed),
            _ => {}
        }
    }
    let any = any.unwrap_or(false);
    [(br, Encoding::Brotli), (gzip, Encoding::Gzip)]
        .into_iter()
        .filter(|(named, _)| named.unwrap_or(any))
        .map(|(_, encoding)| encoding)
        .collect()
}

/// The content type of a file name, by extension.
pub fn content_type(name: &str) -> &'static str {
    let extension = name.rsplit_once('.').map(|(_, ext)| ext.to_ascii_lowercase());
    match extension.as_deref() {
        Some("html" | "htm") => "text/html; charset=utf-8",
        Some("js" | "mjs") => "text/javascript",
        Some("css") => "text/css; charset=utf-8",
        Some("json" | "map") => "application/json",
        Some("wasm") => "application/wasm",
        Some("png") => "image/png",
        Some("svg") => "image/svg+xml",
        Some("jpg" | "jpeg") => "image/jpeg",
        Some("gif") => "image/gif",
        Some("webp") => "image/webp",
        Some("ico") => "image/x-icon",
        Some("txt") => "text/plain; charset=utf-8",
        Some("woff2") => "font/woff2",
        Some("woff") => "font/woff",
        _ => "application/octet-stream",
    }
}

/// Whether a file name carries a content hash: a `-` or `.`, then at least
/// [`MIN_HASH_DIGITS`] hex digits, right before the extension (`app-3f9a1c0d2b.wasm`,
/// `style.3f9a1c0d.css`).
pub fn is_content_hashed(name: &str) -> bool {
    let Some((stem, _extension)) = name.rsplit_once('.') else {
        return false;
    };
    let digits = stem.bytes().rev().take_while(u8::is_ascii_hexdigit).count();
    let Some(prefix) = stem.get(..stem.len() - digits) else {
        return false;
    };
    digits >= MIN_HASH_DIGITS
        && prefix.len() > 1
        && (prefix.ends_with('-') || prefix.ends_with('.'))
}

/// The `Cache-Control` value of a file name.
pub fn cache_control(name: &str) -> &'static str {
    if name != INDEX && name != "worker.js" && is_content_hashed(name) {
        IMMUTABLE
    } else {
        NO_CACHE
    }
}

/// The relative file a request path names, or `None` when it is refused (see the module
/// documentation). `/` names [`INDEX`]; a path ending in `/` names a directory: refused.
pub fn relative_path(request_path: &str) -> Option<PathBuf> {
    let path = request_path.strip_prefix('/')?;
    if path.is_empty() {
        return Some(PathBuf::from(INDEX));
    }
    let mut relative = PathBuf::new();
    for segment in path.split('/') {
        let decoded = percent_decode(segment)?;
        let refused = decoded.is_empty()
            || decoded.starts_with('.')
            || decoded.chars().any(|c| matches!(c, '/' | '\\' | ':') || c.is_control());
        if refused {
            return None;
        }
        relative.push(decoded);
    }
    Some(relative)
}

/// Percent-decodes one path segment; `None` for a broken escape or text that is not UTF-8.
fn percent_decode(segment: &str) -> Option<String> {
    let bytes = segment.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&byte) = bytes.get(i) {
        if byte == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let text = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(text, 16).ok()?);
            i += 3;
        } else {
            out.push(byte);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// A file chosen for a request.
#[derive(Clone, Debug)]
pub struct Found {
    /// The canonical path to read (the variant's, when one was chosen).
    pub path: PathBuf,
    /// The file name the request asked for (it decides type and caching).
    pub name: String,
    /// The precompressed variant served, if any.
    pub encoding: Option<Encoding>,
    /// Its length in bytes.
    pub len: u64,
    /// Its modification time, when the file system has one.
    pub modified: Option<SystemTime>,
}

impl Found {
    /// A weak validator from length, modification time and encoding.
    pub fn etag(&self) -> String {
        let nanos = self
            .modified
            .and_then(|t| t.duration_since(SystemTime::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_nanos());
        let encoding = self.encoding.map_or("identity", Encoding::as_str);
        format!("W/\"{:x}-{nanos:x}-{encoding}\"", self.len)
    }
}

/// The app folder, resolved once at startup.
#[derive(Clone, Debug)]
pub struct AppFiles {
    root: PathBuf,
}

impl AppFiles {
    /// Opens `dir`: it must be a folder; its canonical path is the root nothing may leave.
    pub fn open(dir: &Path) -> Result<AppFiles, AppDirError> {
        let root = std::fs::canonicalize(dir)
            .map_err(|source| AppDirError::Missing { path: dir.to_owned(), source })?;
        if !root.is_dir() {
            return Err(AppDirError::NotADirectory(dir.to_owned()));
        }
        Ok(AppFiles { root })
    }

    /// The canonical root folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The file (or its preferred precompressed variant) for `request_path`, given the
    /// encodings the client accepts, most preferred first.
    pub async fn lookup(
        &self,
        request_path: &str,
        accepted: &[Encoding],
    ) -> Result<Found, AppFileError> {
        let relative = relative_path(request_path).ok_or(AppFileError::NotFound)?;
        let name =
            relative.file_name().and_then(|n| n.to_str()).ok_or(AppFileError::NotFound)?.to_owned();
        let wanted = self.root.join(&relative);
        let (path, metadata) = self.inside(&wanted).await.ok_or(AppFileError::NotFound)?;
        for &encoding in accepted {
            let mut sibling = wanted.clone().into_os_string();
            sibling.push(encoding.suffix());
            if let Some((path, metadata)) = self.inside(Path::new(&sibling)).await {
                return Ok(Found {
                    path,
                    name,
                    encoding: Some(encoding),
                    len: metadata.len(),
                    modified: metadata.modified().ok(),
                });
            }
        }
        Ok(Found {
            path,
            name,
            encoding: None,
            len: metadata.len(),
            modified: metadata.modified().ok(),
        })
    }

    /// The canonical path and metadata of `path` when it is a regular file under the root.
    async fn inside(&self, path: &Path) -> Option<(PathBuf, std::fs::Metadata)> {
        let canonical = tokio::fs::canonicalize(path).await.ok()?;
        if !canonical.starts_with(&self.root) {
            tracing::warn!("an app file request resolved outside the app directory; refused");
            return None;
        }
        let metadata = tokio::fs::metadata(&canonical).await.ok()?;
        metadata.is_file().then_some((canonical, metadata))
    }
}

/// The response for a found file: its bytes (none when `if_none_match` matches: 304) with
/// content type, encoding, cache rule, `Vary` and `ETag`.
pub async fn respond(found: &Found, if_none_match: Option<&str>) -> Result<Response, AppFileError> {
    let etag = found.etag();
    let fresh = if_none_match.is_some_and(|list| {
        list.split(',').map(str::trim).any(|tag| tag == "*" || weak_eq(tag, &etag))
    });
    let mut response = if fresh {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        let bytes = tokio::fs::read(&found.path).await.map_err(|error| {
            if error.kind() == std::io::ErrorKind::NotFound {
                AppFileError::NotFound
            } else {
                tracing::warn!(kind = ?error.kind(), "an app file could not be read");
                AppFileError::Unreadable
            }
        })?;
        let mut response = Response::new(Body::from(bytes));
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type(&found.name)));
        headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
        if let Some(encoding) = found.encoding {
            headers.insert(header::CONTENT_ENCODING, HeaderValue::from_static(encoding.as_str()));
        }
        response
    };
    let headers = response.headers_mut();
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static(cache_control(&found.name)));
    headers.insert(header::VARY, HeaderValue::from_static("accept-encoding"));
    if let Ok(value) = HeaderValue::from_str(&etag) {
        headers.insert(header::ETAG, value);
    }
    Ok(response)
}

/// Weak comparison of two entity tags (RFC 9110 8.8.3.2).
fn weak_eq(a: &str, b: &str) -> bool {
    a.trim_start_matches("W/") == b.trim_start_matches("W/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashed_names() {
        for name in [
            "app-3f9a1c0d2b.wasm",
            "style.3f9a1c0d.css",
            "worker-ABCDEF0123.js",
            "app-0123456789abcdef0123.js",
        ] {
            assert!(is_content_hashed(name), "{name}");
            assert_eq!(cache_control(name), IMMUTABLE, "{name}");
        }
        for name in [
            "index.html",
            "worker.js",
            "app.wasm",
            "app-3f9a1c0.wasm",
            "app_3f9a1c0d.wasm",
            "app3f9a1c0d.wasm",
            "-3f9a1c0d.js",
            "3f9a1c0d2b",
            "app-3f9a1c0dzz.js",
            "app-3f9a1c0d2b.wasm.br",
            "",
            ".",
        ] {
            assert!(!is_content_hashed(name), "{name}");
            assert_eq!(cache_control(name), NO_CACHE, "{name}");
        }
    }

    #[test]
    fn content_types() {
        assert_eq!(content_type("app-3f9a1c0d2b.wasm"), "application/wasm");
        assert_eq!(content_type("worker.js"), "text/javascript");
        assert_eq!(content_type("index.html"), "text/html; charset=utf-8");
        assert_eq!(content_type("INDEX.HTML"), "text/html; charset=utf-8");
        assert_eq!(content_type("style.css"), "text/css; charset=utf-8");
        assert_eq!(content_type("m.json"), "application/json");
        assert_eq!(content_type("i.png"), "image/png");
        assert_eq!(content_type("i.svg"), "image/svg+xml");
        assert_eq!(content_type("blob"), "application/octet-stream");
    }

    #[test]
    fn accept_encoding() {
        use Encoding::{Brotli, Gzip};
        assert_eq!(accepted_encodings(Some("gzip, deflate, br, zstd")), [Brotli, Gzip]);
        assert_eq!(accepted_encodings(Some("gzip;q=1.0, br;q=0.5")), [Brotli, Gzip]);
        assert_eq!(accepted_encodings(Some("gzip")), [Gzip]);
        assert_eq!(accepted_encodings(Some("x-gzip")), [Gzip]);
        assert_eq!(accepted_encodings(Some("br;q=0, gzip")), [Gzip]);
        assert_eq!(accepted_encodings(Some("*")), [Brotli, Gzip]);
        assert_eq!(accepted_encodings(Some("*, br;q=0")), [Gzip]);
        assert_eq!(accepted_encodings(Some("identity")), []);
        assert_eq!(accepted_encodings(Some("")), []);
        assert_eq!(accepted_encodings(None), []);
        assert_eq!(accepted_encodings(Some(";;q=,,br;q=abc")), [Brotli]);
    }

    #[test]
    fn request_paths() {
        let ok = |path: &str, expected: &str| {
            assert_eq!(relative_path(path), Some(PathBuf::from(expected)), "{path}");
        };
        ok("/", "index.html");
        ok("/worker.js", "worker.js");
        ok("/assets/app-3f9a1c0d2b.wasm", "assets/app-3f9a1c0d2b.wasm");
        ok("/a%20b.txt", "a b.txt");
        for refused in [
            "",
            "worker.js",
            "/../Cargo.toml",
            "/%2e%2e/x",
            "/%2E%2E/x",
            "/a/../../x",
            "/a/%2e%2e%2f%2e%2e/x",
            "/..%2fx",
            "/..%5cx",
            "/.git/config",
            "/./index.html",
            "/assets/",
            "//etc/passwd",
            "/c:/x",
            "/a%00b",
            "/%zz",
            "/%2",
            "/%ff",
        ] {
            assert_eq!(relative_path(refused), None, "{refused}");
        }
    }
}
