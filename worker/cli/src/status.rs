//! Progress on stderr: lines that stay, and one line that counts up in place below them
//! (frames rendered, model calls) when stderr is a terminal. Piped into a log, the counting line is
//! written only when its count starts and when it ends, so logs stay short.

use std::io::Write;

/// What stderr shows of a long run.
#[derive(Debug)]
pub struct Status {
    /// Whether stderr is a terminal (the counting line is redrawn in place).
    terminal: bool,
    /// The counting line on screen, not yet ended by a newline.
    shown: Option<String>,
}

impl Status {
    /// A status for this process's stderr.
    pub fn new() -> Status {
        use std::io::IsTerminal;
        Status { terminal: std::io::stderr().is_terminal(), shown: None }
    }

    /// A line that stays; a counting line on screen moves below it.
    pub fn line(&mut self, text: &str) {
        let mut err = std::io::stderr().lock();
        match &self.shown {
            Some(counting) => {
                let _ = write!(err, "\r\x1b[K{text}\n{counting}");
                let _ = err.flush();
            }
            None => {
                let _ = writeln!(err, "{text}");
            }
        }
    }

    /// `what: done of total`, redrawn in place on a terminal; in a log, the first and the
    /// last count only.
    pub fn count(&mut self, what: &str, done: usize, total: usize) {
        let text = format!("{what}: {done} of {total}");
        if self.terminal {
            self.redraw(&text);
            if done >= total {
                self.end();
            }
        } else if done <= 1 || done >= total {
            self.line(&text);
        }
    }

    /// A counting line without a total (model calls so far): redrawn in place on a
    /// terminal, not written to a log (the stages' lines say what was asked there).
    pub fn tally(&mut self, text: &str) {
        if self.terminal {
            self.redraw(text);
        }
    }

    /// Ends the counting line on screen, if any.
    pub fn end(&mut self) {
        if self.shown.take().is_some() {
            let _ = writeln!(std::io::stderr().lock());
        }
    }

    fn redraw(&mut self, text: &str) {
        let mut err = std::io::stderr().lock();
        // Carriage return, then erase to the end of the line.
        let _ = write!(err, "\r\x1b[K{text}");
        let _ = err.flush();
        self.shown = Some(text.to_owned());
    }
}

impl Drop for Status {
    fn drop(&mut self) {
        self.end();
    }
}
