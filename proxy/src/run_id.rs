//! `RunId`: the name of a shared run, 128 random bits written as 32 lowercase hex digits.

use std::fmt;

/// The length of a run id's text: 16 bytes, two hex digits each.
pub const RUN_ID_LEN: usize = 32;

/// A shared run's id (`/r/<id>`, `/api/runs/<id>`): 128 bits from the operating system's
/// random source, so that ids can be neither guessed nor enumerated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RunId([u8; 16]);

/// Why a run id could not be made or read.
#[derive(Debug, thiserror::Error)]
pub enum RunIdError {
    /// The text is not 32 hex digits.
    #[error("a run id is {RUN_ID_LEN} hex digits (0-9, a-f)")]
    Malformed,
    /// The operating system gave no random bytes.
    #[error("the operating system's random source failed")]
    Random(#[source] getrandom::Error),
}

impl RunId {
    /// A new id of 128 random bits.
    pub fn random() -> Result<RunId, RunIdError> {
        let mut bytes = [0u8; 16];
        getrandom::fill(&mut bytes).map_err(RunIdError::Random)?;
        Ok(RunId(bytes))
    }

    /// Reads an id's text: exactly 32 hex digits (upper case is read as lower case).
    pub fn parse(text: &str) -> Result<RunId, RunIdError> {
        let digits = text.as_bytes();
        if digits.len() != RUN_ID_LEN {
            return Err(RunIdError::Malformed);
        }
        let mut bytes = [0u8; 16];
        for (byte, pair) in bytes.iter_mut().zip(digits.chunks_exact(2)) {
            let [high, low] = pair else {
                return Err(RunIdError::Malformed);
            };
            *byte = (hex_value(*high)? << 4) | hex_value(*low)?;
        }
        Ok(RunId(bytes))
    }
}

fn hex_value(digit: u8) -> Result<u8, RunIdError> {
    match digit {
        b'0'..=b'9' => Ok(digit - b'0'),
        b'a'..=b'f' => Ok(digit - b'a' + 10),
        b'A'..=b'F' => Ok(digit - b'A' + 10),
        _ => Err(RunIdError::Malformed),
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.iter().try_for_each(|byte| write!(f, "{byte:02x}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_through_its_text() {
        let id = RunId::parse("00ff10a9b8c7d6e5f4a3b2c1d0e9f8a7").unwrap();
        assert_eq!(id.to_string(), "00ff10a9b8c7d6e5f4a3b2c1d0e9f8a7");
        let upper = RunId::parse("00FF10A9B8C7D6E5F4A3B2C1D0E9F8A7").unwrap();
        assert_eq!(upper, id);
        assert_eq!(upper.to_string(), "00ff10a9b8c7d6e5f4a3b2c1d0e9f8a7");
    }

    #[test]
    fn refuses_anything_but_32_hex_digits() {
        for text in [
            "",
            "00ff10a9b8c7d6e5f4a3b2c1d0e9f8a",
            "00ff10a9b8c7d6e5f4a3b2c1d0e9f8a7f",
            "00ff10a9b8c7d6e5f4a3b2c1d0e9f8ag",
            "+0ff10a9b8c7d6e5f4a3b2c1d0e9f8a7",
            "00ff10a9b8c7d6e5 4a3b2c1d0e9f8a7",
            "../../../../../../etc/passwd.xyz",
            "éff10a9b8c7d6e5f4a3b2c1d0e9f8a7",
        ] {
            assert!(matches!(RunId::parse(text), Err(RunIdError::Malformed)), "{text:?}");
        }
    }

    #[test]
    fn random_ids_are_32_lowercase_hex_digits_and_differ() {
        let a = RunId::random().unwrap().to_string();
        let b = RunId::random().unwrap().to_string();
        assert_eq!(a.len(), RUN_ID_LEN);
        assert!(a.bytes().all(|c| c.is_ascii_digit() || (b'a'..=b'f').contains(&c)), "{a}");
        assert_ne!(a, b);
    }
}
