//! `SseParser`: an incremental server-sent-events parser for upstream streams.

/// One dispatched event.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SseEvent {
    /// The `event:` field (empty when absent, which means `message`).
    pub event: String,
    /// The `data:` lines joined by `\n`.
    pub data: String,
}

/// Why the parser gave up.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum SseError {
    /// A line or event grew beyond the limit without ending.
    #[error("an upstream event is longer than {0} bytes")]
    TooLong(usize),
    /// The bytes were not UTF-8.
    #[error("the upstream stream is not UTF-8 text")]
    NotUtf8,
}

/// Parses the `text/event-stream` format (WHATWG HTML, "server-sent events") from byte
/// chunks split anywhere: `\n`, `\r\n` or `\r` line ends, `event:` and `data:` fields,
/// comments, dispatch on a blank line. An event not ended by a blank line when the stream
/// stops is dropped, as the standard says.
#[derive(Debug)]
pub struct SseParser {
    buffer: Vec<u8>,
    pending: SseEvent,
    has_data: bool,
    skip_lf: bool,
    max_len: usize,
}

impl SseParser {
    /// A parser that refuses lines and events longer than `max_len` bytes.
    pub fn new(max_len: usize) -> Self {
        Self {
            buffer: Vec::new(),
            pending: SseEvent::default(),
            has_data: false,
            skip_lf: false,
            max_len,
        }
    }

    /// Feeds bytes; pushes every completed event onto `out`.
    pub fn feed(&mut self, bytes: &[u8], out: &mut Vec<SseEvent>) -> Result<(), SseError> {
        for &byte in bytes {
            if self.skip_lf {
                self.skip_lf = false;
                if byte == b'\n' {
                    continue;
                }
            }
            match byte {
                b'\n' | b'\r' => {
                    self.skip_lf = byte == b'\r';
                    let line = std::mem::take(&mut self.buffer);
                    self.line(&line, out)?;
                }
                _ => {
                    if self.buffer.len() >= self.max_len {
                        return Err(SseError::TooLong(self.max_len));
                    }
                    self.buffer.push(byte);
                }
            }
        }
        Ok(())
    }

    fn line(&mut self, line: &[u8], out: &mut Vec<SseEvent>) -> Result<(), SseError> {
        if line.is_empty() {
            if self.has_data {
                out.push(std::mem::take(&mut self.pending));
            }
            self.pending = SseEvent::default();
            self.has_data = false;
            return Ok(());
        }
        let line = std::str::from_utf8(line).map_err(|_| SseError::NotUtf8)?;
        if line.starts_with(':') {
            return Ok(());
        }
        let (field, value) = match line.split_once(':') {
            Some((field, value)) => (field, value.strip_prefix(' ').unwrap_or(value)),
            None => (line, ""),
        };
        match field {
            "event" => value.clone_into(&mut self.pending.event),
            "data" => {
                if self.has_data {
                    self.pending.data.push('\n');
                }
                if self.pending.data.len() + value.len() > self.max_len {
                    return Err(SseError::TooLong(self.max_len));
                }
                self.pending.data.push_str(value);
                self.has_data = true;
            }
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_in_pieces(text: &str, piece_len: usize) -> Vec<SseEvent> {
        let mut parser = SseParser::new(1024);
        let mut out = Vec::new();
        for piece in text.as_bytes().chunks(piece_len) {
            parser.feed(piece, &mut out).unwrap();
        }
        out
    }

    fn event(event: &str, data: &str) -> SseEvent {
        SseEvent { event: event.into(), data: data.into() }
    }

    #[test]
    fn events_split_anywhere() {
        let text = ": comment\nevent: message_start\ndata: {\"a\":1}\n\ndata: x\ndata:y\r\n\r\nid: 3\rdata: z\r\rdata: lost";
        for piece_len in [1, 2, 3, 7, 1000] {
            assert_eq!(
                parse_in_pieces(text, piece_len),
                [event("message_start", "{\"a\":1}"), event("", "x\ny"), event("", "z")],
                "{piece_len}"
            );
        }
    }

    #[test]
    fn refuses_endless_lines_and_bad_bytes() {
        let mut parser = SseParser::new(8);
        let mut out = Vec::new();
        assert_eq!(parser.feed(b"data: 0123456789", &mut out), Err(SseError::TooLong(8)));
        let mut parser = SseParser::new(8);
        assert_eq!(parser.feed(b"data: \xff\n", &mut out), Err(SseError::NotUtf8));
    }
}
