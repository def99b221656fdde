//! Server-sent events (`text/event-stream`, WHATWG HTML) read from byte chunks split
//! anywhere: [`Lines`] cuts lines, [`field`] reads one, and [`SseParser`] assembles events.
//!
//! One reader for every stream the project reads: the proxy's upstream streams
//! (OpenAI, Anthropic, Gemini) and the engine's own Chat Completions stream
//! ([`crate::openai::StreamAccumulator`]).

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

/// A line grew beyond the [`Lines`] limit without ending (the limit in bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineTooLong(pub usize);

impl From<LineTooLong> for SseError {
    fn from(LineTooLong(max): LineTooLong) -> SseError {
        SseError::TooLong(max)
    }
}

/// Cuts a byte stream into lines at `\n`, `\r\n` or `\r`, keeping a partial line between
/// chunks; a line longer than the limit is an error before it is stored.
#[derive(Debug)]
pub struct Lines {
    buffer: Vec<u8>,
    skip_lf: bool,
    max_len: usize,
}

impl Lines {
    /// A splitter that refuses lines longer than `max_len` bytes.
    pub fn new(max_len: usize) -> Lines {
        Lines { buffer: Vec::new(), skip_lf: false, max_len }
    }

    /// Feeds bytes; calls `on_line` with every completed line (without its line break), and
    /// stops at the first error, `on_line`'s or the limit's.
    pub fn feed<E: From<LineTooLong>>(
        &mut self,
        bytes: &[u8],
        mut on_line: impl FnMut(&[u8]) -> Result<(), E>,
    ) -> Result<(), E> {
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
                    on_line(&line)?;
                }
                _ => {
                    if self.buffer.len() >= self.max_len {
                        return Err(LineTooLong(self.max_len).into());
                    }
                    self.buffer.push(byte);
                }
            }
        }
        Ok(())
    }

    /// The bytes after the last line break (a line the stream has not ended), taken out.
    pub fn take_rest(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.buffer)
    }
}

/// What one line of an event stream says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field<'a> {
    /// A blank line: the current event is complete.
    Blank,
    /// A comment (`:` first), ignored.
    Comment,
    /// `event: name`.
    Event(&'a str),
    /// `data: value` (one space after the colon is not part of the value).
    Data(&'a str),
    /// Any other field (`id`, `retry`, unknown), ignored here.
    Other,
}

/// Reads one line (without its line break).
pub fn field(line: &str) -> Field<'_> {
    if line.is_empty() {
        return Field::Blank;
    }
    if line.starts_with(':') {
        return Field::Comment;
    }
    let (name, value) = match line.split_once(':') {
        Some((name, value)) => (name, value.strip_prefix(' ').unwrap_or(value)),
        None => (line, ""),
    };
    match name {
        "event" => Field::Event(value),
        "data" => Field::Data(value),
        _ => Field::Other,
    }
}

/// Parses an event stream into events: `event:` and `data:` fields, comments, dispatch on a
/// blank line. An event not ended by a blank line when the stream stops is dropped, as the
/// standard says.
#[derive(Debug)]
pub struct SseParser {
    lines: Lines,
    pending: SseEvent,
    has_data: bool,
    max_len: usize,
}

impl SseParser {
    /// A parser that refuses lines and events longer than `max_len` bytes.
    pub fn new(max_len: usize) -> Self {
        Self { lines: Lines::new(max_len), pending: SseEvent::default(), has_data: false, max_len }
    }

    /// Feeds bytes; pushes every completed event onto `out`.
    pub fn feed(&mut self, bytes: &[u8], out: &mut Vec<SseEvent>) -> Result<(), SseError> {
        let Self { lines, pending, has_data, max_len } = self;
        lines.feed(bytes, |line| Self::line(pending, has_data, *max_len, line, out))
    }

    fn line(
        pending: &mut SseEvent,
        has_data: &mut bool,
        max_len: usize,
        line: &[u8],
        out: &mut Vec<SseEvent>,
    ) -> Result<(), SseError> {
        let line = std::str::from_utf8(line).map_err(|_| SseError::NotUtf8)?;
        match field(line) {
            Field::Blank => {
                if *has_data {
                    out.push(std::mem::take(pending));
                }
                *pending = SseEvent::default();
                *has_data = false;
            }
            Field::Event(value) => value.clone_into(&mut pending.event),
            Field::Data(value) => {
                if *has_data {
                    pending.data.push('\n');
                }
                if pending.data.len() + value.len() > max_len {
                    return Err(SseError::TooLong(max_len));
                }
                pending.data.push_str(value);
                *has_data = true;
            }
            Field::Comment | Field::Other => {}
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

    #[test]
    fn lines_keep_what_the_stream_has_not_ended() {
        let mut lines = Lines::new(64);
        let mut seen = Vec::new();
        lines
            .feed(b"a\r\nb\rc\nd", |line| {
                seen.push(String::from_utf8_lossy(line).into_owned());
                Ok::<(), SseError>(())
            })
            .unwrap();
        assert_eq!(seen, ["a", "b", "c"]);
        assert_eq!(lines.take_rest(), b"d");
        assert!(lines.take_rest().is_empty());
    }

    #[test]
    fn fields_are_read_as_the_standard_says() {
        assert_eq!(field(""), Field::Blank);
        assert_eq!(field(": keep-alive"), Field::Comment);
        assert_eq!(field("event: error"), Field::Event("error"));
        assert_eq!(field("data:  two spaces"), Field::Data(" two spaces"));
        assert_eq!(field("data"), Field::Data(""));
        assert_eq!(field("id: 7"), Field::Other);
    }
}
