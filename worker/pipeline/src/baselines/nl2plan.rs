//! NL2PLAN (Gestrin et al., 2024), the text-only baseline: five model stages, each answered,
//! criticised and revised for at most [`ITERATIONS`] rounds (type extraction, hierarchy
//! construction, action extraction, action construction one action at a time, task
//! extraction), then our planner on the assembled files (the sixth stage). No frames, no
//! demonstration: only the task's text.
//!
//! This module holds the stages' data and the pure parts: reading each stage's reply,
//! the automatic checks NL2PLAN runs beside the model's own feedback (every named action
//! extracted; each action schema and the problem pass our checker), and assembling the
//! domain. The runner drives the questions (`run::nl2plan`).

use serde::{Deserialize, Serialize};

use crate::run::stage::Stage;

use crate::reply::{PddlPair, first_json_object, form_end};

/// Feedback rounds per stage (the paper limits NL2PLAN to 3).
pub const ITERATIONS: usize = 3;

/// The domain's name in the assembled files (the task stage is told to use it).
pub const DOMAIN_NAME: &str = "nl2plan";

/// One of NL2PLAN's model stages.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Nl2PlanStage {
    /// Type extraction: the kinds of objects the task involves.
    Types,
    /// Hierarchy construction: the types as a PDDL `(:types ...)` hierarchy.
    Hierarchy,
    /// Action extraction: what each named action does, in words.
    Actions,
    /// Action construction: one action's PDDL schema and the predicates it needs.
    Action {
        /// The action.
        action: String,
    },
    /// Task extraction: the problem (objects, initial state, goal).
    Task,
}

impl Nl2PlanStage {
    /// The stage of the run it is.
    pub fn stage(&self) -> Stage {
        match self {
            Nl2PlanStage::Types => Stage::Nl2PlanTypes,
            Nl2PlanStage::Hierarchy => Stage::Nl2PlanHierarchy,
            Nl2PlanStage::Actions => Stage::Nl2PlanActions,
            Nl2PlanStage::Action { .. } => Stage::Nl2PlanAction,
            Nl2PlanStage::Task => Stage::Nl2PlanTask,
        }
    }

    /// The question's stage name (prompt files, scripted fixtures).
    pub fn name(&self) -> &'static str {
        self.stage().name()
    }

    /// What the stage produces, in words (the feedback prompt says what it criticises).
    pub fn describe(&self) -> String {
        match self {
            Nl2PlanStage::Types => "the object types of the task".into(),
            Nl2PlanStage::Hierarchy => "the type hierarchy (a PDDL `(:types ...)` section)".into(),
            Nl2PlanStage::Actions => "what each action does, in words".into(),
            Nl2PlanStage::Action { action } => {
                format!("the PDDL schema of the action `{action}` and the predicates it uses")
            }
            Nl2PlanStage::Task => "the PDDL problem (objects, initial state, goal)".into(),
        }
    }
}

/// Where a stage is in its answer-criticise-revise loop.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Nl2PlanStep {
    /// The first answer.
    Draft,
    /// The model criticises an answer (NL2PLAN's self-feedback).
    Feedback {
        /// The answer criticised.
        draft: String,
    },
    /// The model revises an answer given the feedback.
    Revise {
        /// The answer revised.
        draft: String,
        /// The issues: the automatic checks' and the model's own.
        feedback: Vec<String>,
    },
}

/// An earlier stage's result, shown to the later stages.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Known {
    /// What it is (`types`, `type hierarchy`, ...).
    pub name: String,
    /// Its text.
    pub text: String,
}

/// Named entries in a stage's JSON reply: `{"name": "description", ...}` (or the same under
/// one key such as `"types"`).
pub fn parse_named(text: &str, what: &str) -> Result<Vec<(String, String)>, String> {
    let value = first_json_object(text).ok_or_else(|| {
        format!("the reply holds no JSON object of {what} (`{{\"name\": \"description\"}}`)")
    })?;
    let mut obj = value.as_object().cloned().unwrap_or_default();
    if obj.len() == 1
        && let Some(inner) = obj.values().next().and_then(|v| v.as_object()).cloned()
    {
        obj = inner;
    }
    let mut out = Vec::new();
    for (name, description) in obj {
        let name = name.trim().to_ascii_lowercase();
        if name.is_empty() || name.contains(char::is_whitespace) || name.contains(['(', ')']) {
            return Err(format!("`{name}` is not a PDDL name (one word, no parentheses)"));
        }
        let description = match description {
            serde_json::Value::String(s) => s,
            other => other.to_string(),
        };
        out.push((name, description));
    }
    if out.is_empty() {
        return Err(format!("the reply's JSON object lists no {what}"));
    }
    out.sort();
    out.dedup_by(|a, b| a.0 == b.0);
    Ok(out)
}

/// The `(:keyword ...)` forms in `text` (comments skipped), each from its `(` to its `)`
/// (unclosed: to the code fence that closes its block, or the end of the text).
pub fn sections<'t>(text: &'t str, keyword: &str) -> Vec<&'t str> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b';' {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if bytes[i] == b'(' {
            let rest = text[i + 1..].trim_start();
            if rest.len() > keyword.len()
                && rest[..keyword.len()].eq_ignore_ascii_case(keyword)
                && !rest.as_bytes()[keyword.len()].is_ascii_alphanumeric()
                && rest.as_bytes()[keyword.len()] != b'-'
            {
                let end = form_end(bytes, i);
                out.push(&text[i..end]);
                i = end;
                continue;
            }
        }
        i += 1;
    }
    out
}

/// The body of the first `(:types ...)` section of a hierarchy reply.
pub fn parse_hierarchy(text: &str) -> Result<String, String> {
    let Some(section) = sections(text, ":types").into_iter().next() else {
        return Err("the reply holds no `(:types ...)` section".into());
    };
    let inner = section.trim().trim_start_matches('(').trim_start();
    let inner = inner[":types".len()..].trim_end().strip_suffix(')').unwrap_or(inner);
    let without_comments: Vec<&str> =
        inner.lines().map(|l| l.split(';').next().unwrap_or_default()).collect();
    Ok(without_comments.join(" ").split_whitespace().collect::<Vec<_>>().join(" "))
}

/// One action's construction: its schema and the predicates it declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ActionDraft {
    /// `(:action NAME ...)`.
    pub schema: String,
    /// `(name ?x - type ...)`, one per predicate the reply declares.
    pub predicates: Vec<String>,
}

/// Reads an action-construction reply for `action`.
pub fn parse_action(text: &str, action: &str) -> Result<ActionDraft, String> {
    let schemas = sections(text, ":action");
    let schema = schemas
        .iter()
        .find(|s| {
            s.trim_start_matches('(')
                .split_whitespace()
                .nth(1)
                .is_some_and(|n| n.eq_ignore_ascii_case(action))
        })
        .ok_or_else(|| format!("the reply holds no `(:action {action} ...)` schema"))?;
    let predicates = sections(text, ":predicates")
        .into_iter()
        .flat_map(|s| {
            let inner = s.trim().trim_start_matches('(').trim_start();
            let inner = &inner[":predicates".len()..];
            let inner = inner.trim_end().strip_suffix(')').unwrap_or(inner);
            top_level_forms(inner)
        })
        .collect();
    Ok(ActionDraft { schema: schema.to_string(), predicates })
}

/// The top-level `( ... )` forms of `text`, whitespace-normalised, comments dropped.
fn top_level_forms(text: &str) -> Vec<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'(' {
            let end = form_end(bytes, i);
            let form: Vec<&str> =
                text[i..end].lines().map(|l| l.split(';').next().unwrap_or_default()).collect();
            out.push(form.join(" ").split_whitespace().collect::<Vec<_>>().join(" "));
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

/// The predicate a declaration declares.
fn predicate_name(declaration: &str) -> String {
    declaration
        .trim_start_matches('(')
        .split_whitespace()
        .next()
        .unwrap_or_default()
        .to_ascii_lowercase()
}

/// The domain so far: the results of the domain stages.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DomainDraft {
    /// The `(:types ...)` body.
    pub hierarchy: String,
    /// Predicate declarations, the first of each name kept.
    pub predicates: Vec<String>,
    /// Action schemas, in the action library's order.
    pub schemas: Vec<String>,
}

impl DomainDraft {
    /// Adds an action's predicates (new names only) and its schema.
    pub fn add(&mut self, action: ActionDraft) {
        for p in action.predicates {
            let name = predicate_name(&p);
            if !self.predicates.iter().any(|q| predicate_name(q) == name) {
                self.predicates.push(p);
            }
        }
        self.schemas.push(action.schema);
    }

    /// The domain file.
    pub fn text(&self) -> String {
        let mut out = format!(
            "(define (domain {DOMAIN_NAME})\n  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions :equality :quantified-preconditions :conditional-effects)\n"
        );
        if !self.hierarchy.is_empty() {
            out.push_str(&format!("  (:types {})\n", self.hierarchy));
        }
        out.push_str("  (:predicates");
        for p in &self.predicates {
            out.push_str(&format!("\n    {p}"));
        }
        out.push_str(")\n");
        for s in &self.schemas {
            out.push_str("  ");
            out.push_str(s.trim());
            out.push('\n');
        }
        out.push_str(")\n");
        out
    }

    /// The predicates and schemas so far, for the later stages' prompts.
    pub fn known(&self) -> Vec<Known> {
        let mut out = vec![Known { name: "type hierarchy".into(), text: self.hierarchy.clone() }];
        if !self.predicates.is_empty() {
            out.push(Known { name: "predicates".into(), text: self.predicates.join("\n") });
        }
        if !self.schemas.is_empty() {
            out.push(Known { name: "action schemas".into(), text: self.schemas.join("\n") });
        }
        out
    }
}

/// Errors our checker finds in `domain` (rendered, one per entry); a throwaway problem is
/// not needed: the domain is analysed alone.
pub fn domain_errors(domain: &str) -> Vec<String> {
    let analysis = pddl::analyze(pddl::Input { domain, problem: None, plan: None });
    rendered_errors(&analysis, domain, None)
}

/// Errors our checker finds in the assembled files.
pub fn files_errors(files: &PddlPair) -> Vec<String> {
    let analysis = pddl::analyze(pddl::Input {
        domain: &files.domain,
        problem: Some(&files.problem),
        plan: None,
    });
    let mut out = rendered_errors(&analysis, &files.domain, Some(&files.problem));
    if out.is_empty() && analysis.problem.is_none() {
        out.push("the problem could not be read".into());
    }
    out
}

fn rendered_errors(analysis: &pddl::Analysis, domain: &str, problem: Option<&str>) -> Vec<String> {
    let sources = pddl::Sources {
        domain: Some(pddl::SourceFile { name: "domain.pddl", text: domain }),
        problem: problem.map(|text| pddl::SourceFile { name: "problem.pddl", text }),
        plan: None,
    };
    analysis
        .diagnostics
        .iter()
        .filter(|d| d.severity == pddl::Severity::Error)
        .map(|d| pddl::render(d, &sources))
        .collect()
}

/// The problem in a task-extraction reply.
pub fn parse_task(text: &str) -> Result<String, String> {
    crate::reply::extract_pddl(
        text,
        Some(&PddlPair { domain: String::new(), problem: String::new() }),
    )
    .map_err(|e| e.to_string())
    .and_then(|p| {
        if p.problem.is_empty() {
            Err("the reply holds no PDDL problem (`(define (problem NAME) ...)`)".into())
        } else {
            Ok(p.problem)
        }
    })
}

/// The named actions an action-extraction reply leaves out, as issues.
pub fn missing_actions(found: &[(String, String)], names: &[String]) -> Vec<String> {
    names
        .iter()
        .filter(|n| !found.iter().any(|(f, _)| f.eq_ignore_ascii_case(n)))
        .map(|n| format!("the action `{n}` is missing: describe every action of the library"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_entries_are_read_from_fenced_or_wrapped_json() {
        let text = "Types:\n```json\n{\"types\": {\"container\": \"holds things\", \"Tool\": \"a tool\"}}\n```";
        let got = parse_named(text, "types").unwrap();
        // In name order (JSON objects carry none of their own).
        assert_eq!(
            got,
            vec![("container".into(), "holds things".into()), ("tool".into(), "a tool".into())]
        );
        assert!(parse_named("no json here", "types").unwrap_err().contains("no JSON object"));
        assert!(
            parse_named("{\"two words\": \"x\"}", "types").unwrap_err().contains("not a PDDL name")
        );
        assert!(parse_named("{}", "types").unwrap_err().contains("lists no types"));
    }

    #[test]
    fn the_hierarchy_is_the_types_section_body() {
        let text = "```pddl\n(:types ; kinds\n  item location - object\n  door - location)\n```";
        assert_eq!(parse_hierarchy(text).unwrap(), "item location - object door - location");
        assert!(parse_hierarchy("(:typesx a)").is_err());
    }

    #[test]
    fn an_action_reply_gives_its_schema_and_predicates() {
        let text = "```pddl\n(:predicates (holding ?o - item) (free))\n(:action grasp :parameters (?o - item)\n :precondition (free) :effect (and (holding ?o) (not (free))))\n```";
        let a = parse_action(text, "grasp").unwrap();
        assert!(a.schema.starts_with("(:action grasp"));
        assert!(a.schema.ends_with("(not (free))))"));
        assert_eq!(a.predicates, vec!["(holding ?o - item)", "(free)"]);
        assert!(parse_action(text, "place").unwrap_err().contains("(:action place"));
    }

    #[test]
    fn the_assembled_domain_passes_the_checker_and_keeps_first_declarations() {
        let mut d = DomainDraft { hierarchy: "item".into(), ..DomainDraft::default() };
        d.add(parse_action("(:predicates (holding ?o - item) (free)) (:action grasp :parameters (?o - item) :precondition (free) :effect (and (holding ?o) (not (free))))", "grasp").unwrap());
        d.add(parse_action("(:predicates (holding ?x - item)) (:action release :parameters (?o - item) :precondition (holding ?o) :effect (and (free) (not (holding ?o))))", "release").unwrap());
        assert_eq!(d.predicates.len(), 2);
        assert_eq!(domain_errors(&d.text()), Vec::<String>::new());
        let problem = format!(
            "(define (problem p) (:domain {DOMAIN_NAME}) (:objects a - item) (:init (free)) (:goal (holding a)))"
        );
        assert_eq!(files_errors(&PddlPair { domain: d.text(), problem }), Vec::<String>::new());
        d.add(
            parse_action(
                "(:action bad :parameters (?o - item) :precondition (missing ?o) :effect (free))",
                "bad",
            )
            .unwrap(),
        );
        let errors = domain_errors(&d.text());
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(errors[0].contains("missing"), "{errors:?}");
    }

    #[test]
    fn missing_actions_are_named() {
        let found = vec![("grasp".to_string(), String::new())];
        let names = vec!["grasp".to_string(), "place".to_string()];
        assert_eq!(
            missing_actions(&found, &names),
            vec!["the action `place` is missing: describe every action of the library"]
        );
    }

    #[test]
    fn a_task_reply_gives_the_problem() {
        assert!(
            parse_task("```pddl\n(define (problem p) (:domain nl2plan))\n```")
                .unwrap()
                .starts_with("(define (problem p)")
        );
        assert!(parse_task("nothing").is_err());
    }
}
