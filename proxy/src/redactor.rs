//! `Redactor`: the last line of defence that strips secrets from anything sent to a client.

use std::borrow::Cow;

use crate::secret::Secret;

/// What a redacted secret is replaced with.
pub const REDACTED: &str = "[redacted]";

/// Replaces every configured secret (API keys and the bearer token) in outgoing text.
///
/// Keys are never put into responses on purpose; this guards against an upstream that echoes
/// a key back in an error message or a body, and against a key configured inside a base URL.
#[derive(Clone, Debug, Default)]
pub struct Redactor {
    secrets: Vec<Secret>,
}

impl Redactor {
    /// A redactor for these secrets; empty values and values shorter than 8 bytes are ignored
    /// (they would match ordinary text and cannot be real keys).
    pub fn new(secrets: impl IntoIterator<Item = Secret>) -> Self {
        let mut secrets: Vec<Secret> =
            secrets.into_iter().filter(|s| s.expose().len() >= 8).collect();
        // Longer secrets first, so a key that contains another is removed whole.
        secrets.sort_by_key(|s| std::cmp::Reverse(s.expose().len()));
        secrets.dedup();
        Self { secrets }
    }

    /// The text with every secret replaced by [`REDACTED`]; borrowed when nothing matched.
    pub fn redact<'a>(&self, text: &'a str) -> Cow<'a, str> {
        let mut out = Cow::Borrowed(text);
        for secret in &self.secrets {
            if out.contains(secret.expose()) {
                out = Cow::Owned(out.replace(secret.expose(), REDACTED));
            }
        }
        out
    }

    /// Whether `bytes` hold any of the secrets (the ones [`Redactor::redact`] would replace).
    pub fn finds_secret(&self, bytes: &[u8]) -> bool {
        match std::str::from_utf8(bytes) {
            // The usual case (JSON text): a substring search that does not slow down on
            // repetitive text.
            Ok(text) => self.secrets.iter().any(|secret| text.contains(secret.expose())),
            Err(_) => self.secrets.iter().any(|secret| {
                let needle = secret.expose().as_bytes();
                bytes.windows(needle.len()).any(|window| window == needle)
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_every_secret() {
        let redactor = Redactor::new([Secret::new("sk-abcdefgh"), Secret::new("short")]);
        assert_eq!(
            redactor.redact("key sk-abcdefgh and sk-abcdefgh"),
            "key [redacted] and [redacted]"
        );
        assert_eq!(redactor.redact("short stays"), "short stays");
        assert!(matches!(redactor.redact("clean"), Cow::Borrowed(_)));
        assert!(redactor.finds_secret(b"{\"k\": \"sk-abcdefgh\"}"));
        assert!(!redactor.finds_secret(b"sk-abcdefg short stays"));
        assert!(!Redactor::default().finds_secret(b"anything"));
        assert!(redactor.finds_secret(b"\xff not UTF-8 sk-abcdefgh"));
    }
}
