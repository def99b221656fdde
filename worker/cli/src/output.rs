//! Printing that survives a closed pipe: `pddl-art plan ... | head -1` must not panic.
//! When stdout (or stderr) is gone, the reader is done: the program ends quietly.

use std::io::Write;

/// Writes a line to stdout, or ends the program if stdout is closed.
pub fn line(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{args}").is_err() {
        std::process::exit(0);
    }
}

/// Writes to stdout without a newline, or ends the program if stdout is closed.
pub fn text(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if write!(out, "{args}").and_then(|()| out.flush()).is_err() {
        std::process::exit(0);
    }
}

/// Writes a line to stderr (ignoring a closed stderr).
pub fn err(args: std::fmt::Arguments<'_>) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// `println!` that does not panic on a closed pipe.
macro_rules! outln {
    () => { $crate::output::line(format_args!("")) };
    ($($t:tt)*) => { $crate::output::line(format_args!($($t)*)) };
}

/// `print!` that does not panic on a closed pipe.
macro_rules! out {
    ($($t:tt)*) => { $crate::output::text(format_args!($($t)*)) };
}

/// `eprintln!` that does not panic on a closed pipe.
macro_rules! errln {
    ($($t:tt)*) => { $crate::output::err(format_args!($($t)*)) };
}

pub(crate) use {errln, out, outln};
