//! The backstop of `plan`'s limits: a thread that ends the process when the time limit has
//! passed (plus a short grace, so the planner's own checks report first) or when the
//! process's resident memory exceeds the memory limit, in any phase: reading, parsing,
//! grounding or search. The planner's checks stay the first line (they stop cleanly, with
//! the phase's report); this one holds where an inner loop does not look at the clock, and
//! for the memory no estimate foresaw.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::time::{Duration, Instant};

use planner::search::LimitKind;

use crate::exit;
use crate::output::{errln, outln};

/// How long after the time limit the backstop waits for the planner's own checks.
const GRACE: Duration = Duration::from_millis(400);
/// How often it looks.
const TICK: Duration = Duration::from_millis(20);

/// Where `plan` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// Reading and parsing the files.
    Parsing = 0,
    /// Grounding the task.
    Grounding = 1,
    /// Searching for a plan.
    Search = 2,
    /// Writing the result: the limits no longer apply.
    Done = 3,
}

impl Phase {
    fn of(value: u8) -> Phase {
        match value {
            0 => Phase::Parsing,
            1 => Phase::Grounding,
            2 => Phase::Search,
            _ => Phase::Done,
        }
    }

    /// The phase's word in messages and in the JSON report.
    pub fn word(self) -> &'static str {
        match self {
            Phase::Parsing => "parsing",
            Phase::Grounding => "grounding",
            Phase::Search => "search",
            Phase::Done => "done",
        }
    }
}

/// The limits it holds and how `plan` reports.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// When the time limit is reached.
    pub deadline: Option<Instant>,
    /// The memory limit in bytes.
    pub memory_bytes: Option<u64>,
    /// Print the JSON report's limit shape on stdout.
    pub json: bool,
    /// The search mode asked for (the report says it).
    pub optimal: bool,
}

/// The running backstop; dropping it stops the thread.
#[derive(Debug)]
pub struct Watchdog {
    phase: Arc<AtomicU8>,
    stop: Arc<AtomicBool>,
}

impl Watchdog {
    /// Starts the thread (if any limit is set).
    pub fn start(limits: Limits) -> Watchdog {
        let phase = Arc::new(AtomicU8::new(Phase::Parsing as u8));
        let stop = Arc::new(AtomicBool::new(false));
        if limits.deadline.is_some() || limits.memory_bytes.is_some() {
            let (phase, stop) = (phase.clone(), stop.clone());
            // Without the thread the planner's own checks still hold.
            let _ = std::thread::Builder::new()
                .name("limits".into())
                .spawn(move || watch(&limits, &phase, &stop));
        }
        Watchdog { phase, stop }
    }

    /// `plan` has reached `phase`.
    pub fn enter(&self, phase: Phase) {
        self.phase.store(phase as u8, Ordering::SeqCst);
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

fn watch(limits: &Limits, phase: &AtomicU8, stop: &AtomicBool) {
    loop {
        std::thread::sleep(TICK);
        let now = Phase::of(phase.load(Ordering::SeqCst));
        if stop.load(Ordering::SeqCst) || now == Phase::Done {
            return;
        }
        if limits.deadline.is_some_and(|t| Instant::now() >= t + GRACE) {
            end(limits, now, LimitKind::Time, String::new());
        }
        if let (Some(limit), Some(used)) = (limits.memory_bytes, resident_bytes())
            && used > limit
        {
            let detail = format!(
                ": {} MiB in use, more than the memory limit of {} MiB",
                used >> 20,
                limit >> 20
            );
            end(limits, now, LimitKind::Memory, detail);
        }
    }
}

/// Says which limit ended the run in which phase, then ends the process with its code.
fn end(limits: &Limits, phase: Phase, kind: LimitKind, detail: String) -> ! {
    if limits.json {
        print_limit_report(kind, phase, limits.optimal);
    }
    errln!("error: the {kind:?} limit was reached while {}{detail}", phase.word());
    std::process::exit(i32::from(limit_exit(kind)))
}

/// The JSON report of a run a limit ended before the search gave one: the search's report
/// shape, with no plan.
pub fn print_limit_report(kind: LimitKind, phase: Phase, optimal: bool) {
    let report = serde_json::json!({
        "status": "limit", "reason": kind, "phase": phase.word(),
        "plan": null, "length": null, "cost": null, "optimal": optimal,
    });
    outln!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
}

/// The exit code of a limit.
pub fn limit_exit(kind: LimitKind) -> u8 {
    match kind {
        LimitKind::Time => exit::LIMIT_TIME,
        LimitKind::Memory => exit::LIMIT_MEMORY,
        LimitKind::Nodes => exit::LIMIT_NODES,
        LimitKind::Cancelled => exit::LIMIT_CANCELLED,
    }
}

/// The process's resident memory (Linux: `VmRSS` in `/proc/self/status`); `None` elsewhere.
fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib << 10)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_round_trip_through_their_numbers() {
        for p in [Phase::Parsing, Phase::Grounding, Phase::Search, Phase::Done] {
            assert_eq!(Phase::of(p as u8), p);
        }
        assert_eq!(Phase::of(200), Phase::Done);
    }

    #[test]
    fn resident_memory_is_read_on_linux() {
        if cfg!(target_os = "linux") {
            let bytes = resident_bytes().unwrap_or(0);
            assert!(bytes > 1 << 20 && bytes < 1 << 40, "{bytes}");
        }
    }
}
