//! Serialisable summaries of a planning run, shared by the command line (`--json`) and the
//! browser worker, so both speak the same format.

use serde::Serialize;

use crate::search::{LimitKind, Outcome, SearchResult, SearchStats, Unsolvable};
use crate::task::{GroundStats, Task};

/// The status word of a planning run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A plan was found.
    Plan,
    /// The goal holds initially (the empty plan).
    Trivial,
    /// There is no plan.
    Unsolvable,
    /// A limit stopped the search.
    Limit,
}

/// What a planning run produced, in the `pddl-art plan --json` format (without timings).
#[derive(Clone, Debug, Serialize)]
pub struct PlanReport {
    /// `plan`, `trivial`, `unsolvable` or `limit`.
    pub status: Status,
    /// Why there is no plan (`unsolvable`, `limit`), or a note (`trivial`).
    pub reason: serde_json::Value,
    /// The steps as `(action arg ...)`, if there is a plan (empty for `trivial`).
    pub plan: Option<Vec<String>>,
    /// The number of steps, if there is a plan.
    pub length: Option<usize>,
    /// The plan's cost, if there is a plan.
    pub cost: Option<u64>,
    /// Whether optimal search was asked for.
    pub optimal: bool,
    /// Search counters.
    pub search: SearchStats,
    /// Grounding counters.
    pub ground: GroundStats,
}

impl PlanReport {
    /// The report of `result` on `task`.
    pub fn new(task: &Task, result: &SearchResult, optimal: bool) -> PlanReport {
        let (status, reason) = match &result.outcome {
            Outcome::Plan { .. } => (Status::Plan, serde_json::Value::Null),
            Outcome::Trivial => {
                (Status::Trivial, serde_json::json!("the goal already holds in the initial state"))
            }
            Outcome::Unsolvable(u) => {
                (Status::Unsolvable, serde_json::to_value(u).unwrap_or_default())
            }
            Outcome::Limit(l) => (Status::Limit, serde_json::to_value(l).unwrap_or_default()),
        };
        let steps: Option<Vec<String>> = match &result.outcome {
            Outcome::Plan { ops, .. } => Some(ops.iter().map(|&o| task.op_name(o)).collect()),
            Outcome::Trivial => Some(Vec::new()),
            _ => None,
        };
        let cost = match &result.outcome {
            Outcome::Plan { cost, .. } => Some(*cost),
            Outcome::Trivial => Some(0),
            _ => None,
        };
        PlanReport {
            status,
            reason,
            length: steps.as_ref().map(Vec::len),
            plan: steps,
            cost,
            optimal,
            search: result.stats,
            ground: task.stats,
        }
    }

    /// The plan in Fast Downward's format, if there is one.
    pub fn fd_plan(&self, uses_costs: bool) -> Option<String> {
        let steps = self.plan.as_ref()?;
        let mut out: String = steps.iter().map(|s| format!("{s}\n")).collect();
        let kind = if uses_costs { "general cost" } else { "unit cost" };
        out.push_str(&format!("; cost = {} ({kind})\n", self.cost.unwrap_or(0)));
        Some(out)
    }

    /// A one-line explanation for a run without a plan.
    pub fn explanation(result: &SearchResult) -> Option<String> {
        Some(match &result.outcome {
            Outcome::Plan { .. } => return None,
            Outcome::Trivial => {
                "the goal already holds in the initial state: the plan is empty".into()
            }
            Outcome::Unsolvable(Unsolvable::RelaxedUnreachable { facts }) => {
                let mut s = "unsolvable: the goal cannot be reached even ignoring delete effects"
                    .to_string();
                if !facts.is_empty() {
                    s.push_str(&format!("; unreachable goal facts: {}", facts.join(" ")));
                }
                s
            }
            Outcome::Unsolvable(Unsolvable::Exhausted) => {
                format!(
                    "unsolvable: the search explored all {} reachable states",
                    result.stats.registered
                )
            }
            Outcome::Limit(l) => {
                let what = match l {
                    LimitKind::Time => "time limit",
                    LimitKind::Memory => "memory limit",
                    LimitKind::Nodes => "expansion limit",
                    LimitKind::Cancelled => "cancellation",
                };
                format!(
                    "no plan: the search stopped at the {what} after {} expansions",
                    result.stats.expanded
                )
            }
        })
    }
}
