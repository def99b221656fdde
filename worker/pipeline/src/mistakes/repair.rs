//! Repairs from the feedback alone, as a model would make them: what the feedback text
//! names is found in the current files (a position in a diagnostic, an action, a predicate,
//! an initial-state atom, the goal), and only those parts are derived again from the
//! demonstration (the built-in provider's own draft of it). Nothing of the text a mistake
//! removed is kept: a repair succeeds exactly when the feedback localises the fault.

use std::ops::Range;

use crate::reply::PddlPair;
use crate::run::stage::Stage;

use super::mutation::FileKind;

/// A part of a PDDL file that a repair derives again.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Part {
    /// An action, by name (lower case).
    Action(String),
    /// A section, by its keyword (`:predicates`, `:types`, `:init`, `:goal`, ...).
    Section(String),
    /// The whole file (a diagnostic that names no smaller part, such as an unclosed
    /// `(define`).
    File(FileKind),
}

impl std::fmt::Display for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Part::Action(a) => write!(f, "the action `{a}`"),
            Part::Section(s) => write!(f, "the `{s}` section"),
            Part::File(k) => write!(f, "{}", k.file_name()),
        }
    }
}

/// What the feedback names: parts of the files, and initial-state atoms.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Named {
    /// Parts to derive again.
    pub parts: Vec<Part>,
    /// Initial-state atoms whose presence is to be derived again (lower case).
    pub init_atoms: Vec<String>,
}

impl Named {
    /// Whether the feedback named nothing the files hold.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty() && self.init_atoms.is_empty()
    }

    fn add(&mut self, part: Part) {
        if !self.parts.contains(&part) {
            self.parts.push(part);
        }
    }
}

const SECTIONS: [&str; 10] = [
    "action",
    "predicates",
    "types",
    "constants",
    "requirements",
    "functions",
    "derived",
    "objects",
    "init",
    "goal",
];

/// The second-level parts of `text` (`(:action NAME ...`, `(:init ...`, ...) with their byte
/// spans. A part whose `)` is missing ends where the next one starts.
pub fn parts(text: &str) -> Vec<(Part, Range<usize>)> {
    let code = without_comments(text);
    let bytes = code.as_bytes();
    let mut starts: Vec<(usize, Part)> = Vec::new();
    for (i, _) in code.match_indices('(') {
        let rest = code[i + 1..].trim_start();
        let Some(word) = rest.strip_prefix(':') else { continue };
        let keyword: String =
            word.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '-').collect();
        let keyword = keyword.to_ascii_lowercase();
        if !SECTIONS.contains(&keyword.as_str()) {
            continue;
        }
        let part = if keyword == "action" {
            let name: String = word[keyword.len()..]
                .trim_start()
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '(' && *c != ')')
                .collect();
            Part::Action(name.to_ascii_lowercase())
        } else {
            Part::Section(format!(":{keyword}"))
        };
        starts.push((i, part));
    }
    let mut out = Vec::with_capacity(starts.len());
    for (k, (start, part)) in starts.iter().enumerate() {
        let limit = starts.get(k + 1).map_or(bytes.len(), |(next, _)| *next);
        let mut depth = 0usize;
        let mut end = None;
        for (j, &b) in bytes.iter().enumerate().take(limit).skip(*start) {
            match b {
                b'(' => depth += 1,
                b')' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        end = Some(j + 1);
                        break;
                    }
                }
                _ => {}
            }
        }
        // An unclosed last part runs to the end of the file: the `)`s there close the lists
        // around it (`(define`), not the part.
        let around = if limit == bytes.len() { depth_at(&code[..*start]) } else { 0 };
        if around > 0 && end.is_some_and(|e| code[e..].trim().is_empty()) {
            end = None;
        }
        let end = end.unwrap_or_else(|| {
            let mut body = code[*start..limit].trim_end();
            for _ in 0..around {
                match body.strip_suffix(')') {
                    Some(rest) => body = rest.trim_end(),
                    None => break,
                }
            }
            start + body.len()
        });
        out.push((part.clone(), *start..end));
    }
    out
}

/// How many lists are open at the end of `code` (comments blanked).
fn depth_at(code: &str) -> usize {
    code.bytes().fold(0usize, |d, b| match b {
        b'(' => d + 1,
        b')' => d.saturating_sub(1),
        _ => d,
    })
}

/// `text` with `;` comments blanked (same length, so offsets hold).
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|line| match line.find(';') {
            Some(k) => format!("{}{}", &line[..k], " ".repeat(line.len() - k)),
            None => line.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The byte offset of line `line`, column `column` (both from 1; columns in characters).
fn offset(text: &str, line: usize, column: usize) -> Option<usize> {
    let start: usize = text.split_inclusive('\n').take(line.checked_sub(1)?).map(str::len).sum();
    let rest = text.get(start..)?;
    let col = rest.char_indices().nth(column.checked_sub(1)?).map_or(rest.len(), |(k, _)| k);
    Some(start + col)
}

/// Every `FILE:LINE:COL` a diagnostic names, and every `opened at LINE:COL` (in the file
/// of the diagnostic it is part of).
fn positions(feedback: &str) -> Vec<(FileKind, usize, usize)> {
    let mut out = Vec::new();
    for line in feedback.lines() {
        let file = if line.contains("domain.pddl:") {
            FileKind::Domain
        } else if line.contains("problem.pddl:") {
            FileKind::Problem
        } else {
            continue;
        };
        let mut rest = line;
        while let Some(k) =
            rest.find(".pddl:").map(|k| k + 6).or_else(|| rest.find("opened at ").map(|k| k + 10))
        {
            rest = &rest[k..];
            let mut nums = rest.splitn(3, |c: char| !c.is_ascii_digit());
            if let (Some(l), Some(c)) = (nums.next(), nums.next())
                && let (Ok(l), Ok(c)) = (l.parse(), c.parse())
            {
                out.push((file, l, c));
            }
        }
    }
    out
}

/// Whether `text` (lower case) names `name` as PDDL or prose would: `(name ...`, `` `name` ``.
fn mentions(text: &str, name: &str) -> bool {
    !name.is_empty()
        && [format!("({name} "), format!("({name})"), format!("`{name}`")]
            .iter()
            .any(|p| text.contains(p.as_str()))
}

/// The ground atoms written in `text` (lower case, whitespace collapsed): `(name arg ...)`
/// with no nested parentheses.
fn atoms_in(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        let after = &rest[open + 1..];
        let Some(close) = after.find(')') else { break };
        let inner = &after[..close];
        if !inner.contains('(') && !inner.trim().is_empty() {
            let atom = format!("({})", inner.split_whitespace().collect::<Vec<_>>().join(" "));
            if !out.contains(&atom) {
                out.push(atom);
            }
            rest = &after[close + 1..];
        } else {
            rest = after;
        }
    }
    out
}

/// The predicate names declared in a domain's `:predicates` section (lower case).
fn declared_predicates(domain: &str) -> Vec<String> {
    let Some((_, span)) =
        parts(domain).into_iter().find(|(p, _)| *p == Part::Section(":predicates".into()))
    else {
        return Vec::new();
    };
    let body = &domain[span.start + 1..span.end.saturating_sub(1)];
    atoms_in(body)
        .iter()
        .filter_map(|a| a.trim_start_matches('(').split([' ', ')']).next().map(str::to_string))
        .filter(|n| !n.starts_with(':'))
        .collect()
}

/// The atoms of predicate `p` in the `:init` section of `problem` (lower case).
fn init_atoms_of(problem: &str, p: &str) -> Vec<String> {
    parts(problem)
        .into_iter()
        .find(|(part, _)| *part == Part::Section(":init".into()))
        .map(|(_, span)| atoms_in(&problem[span].to_ascii_lowercase()))
        .unwrap_or_default()
        .into_iter()
        .filter(|a| a[1..].split([' ', ')']).next() == Some(p))
        .collect()
}

/// What `feedback` (from `check`) names in `files`; `reference` (the demonstration's
/// draft) says which initial-state atoms of a named predicate there should be.
pub fn localise(check: Stage, feedback: &str, files: &PddlPair, reference: &PddlPair) -> Named {
    let f = feedback.to_ascii_lowercase();
    let mut named = Named::default();
    let domain_parts = parts(&files.domain);
    // A diagnostic's position: the part it falls in, or the whole file.
    if check == Stage::Syntax {
        for (file, line, column) in positions(feedback) {
            let text = match file {
                FileKind::Domain => &files.domain,
                FileKind::Problem => &files.problem,
            };
            let Some(at) = offset(text, line, column) else { continue };
            let own = if file == FileKind::Domain { domain_parts.clone() } else { parts(text) };
            match own.into_iter().find(|(_, span)| span.contains(&at)) {
                Some((part, _)) => named.add(part),
                None => named.add(Part::File(file)),
            }
        }
    }
    // Actions it names (a failed step, a cross-validated step, a step the plan lacks).
    for (part, _) in &domain_parts {
        if let Part::Action(a) = part
            && mentions(&f, a)
        {
            named.add(part.clone());
        }
    }
    // Predicates it names: their declaration; when no plan exists, also the actions that
    // use them (one of them should reach it) and their initial-state atoms.
    let unsolvable = check == Stage::Feasibility && f.contains("no plan");
    for p in declared_predicates(&files.domain) {
        if !mentions(&f, &p) {
            continue;
        }
        named.add(Part::Section(":predicates".into()));
        if unsolvable {
            for (part, span) in &domain_parts {
                if matches!(part, Part::Action(_))
                    && mentions(&files.domain[span.clone()].to_ascii_lowercase(), &p)
                {
                    named.add(part.clone());
                }
            }
            for atom in init_atoms_of(&files.problem, &p)
                .into_iter()
                .chain(init_atoms_of(&reference.problem, &p))
            {
                if !named.init_atoms.contains(&atom) {
                    named.init_atoms.push(atom);
                }
            }
        }
    }
    // Initial-state atoms the initial-state check names.
    if check == Stage::InitialState {
        named.init_atoms = atoms_in(&f);
    }
    // The goal: the planner's empty plan or its unreachable goal facts, or a plan that does
    // not do the task.
    if (check == Stage::Feasibility
        && (f.contains("empty plan") || f.contains("unreachable goal facts")))
        || check == Stage::PlanSemantics
    {
        named.add(Part::Section(":goal".into()));
    }
    named
}

fn file_of(part: &Part) -> FileKind {
    match part {
        Part::Action(_) => FileKind::Domain,
        Part::Section(s) if [":objects", ":init", ":goal"].contains(&s.as_str()) => {
            FileKind::Problem
        }
        Part::Section(_) => FileKind::Domain,
        Part::File(k) => *k,
    }
}

/// `files` with what `named` names derived again from `reference` (the files as the
/// demonstration gives them), and what was changed, in words (empty: nothing could be).
pub fn rederive(files: &PddlPair, reference: &PddlPair, named: &Named) -> (PddlPair, Vec<String>) {
    let mut out = files.clone();
    let mut done = Vec::new();
    for part in &named.parts {
        let kind = file_of(part);
        let (text, theirs) = match kind {
            FileKind::Domain => (&mut out.domain, &reference.domain),
            FileKind::Problem => (&mut out.problem, &reference.problem),
        };
        if let Part::File(_) = part {
            if text != theirs {
                text.clone_from(theirs);
                done.push(format!("derived {part} again"));
            }
            continue;
        }
        let mine = parts(text).into_iter().find(|(p, _)| p == part);
        let wanted = parts(theirs).into_iter().find(|(p, _)| p == part);
        match (mine, wanted) {
            (Some((_, span)), Some((_, good))) => {
                let good = &theirs[good];
                if &text[span.clone()] != good {
                    text.replace_range(span, good);
                    done.push(format!("derived {part} again"));
                }
            }
            (None, Some((_, good))) if matches!(part, Part::Section(_)) => {
                // A section the file lacks goes before the file's last `)`.
                if let Some(k) = text.rfind(')') {
                    text.insert_str(k, &format!("  {}\n", &theirs[good]));
                    done.push(format!("added {part}"));
                }
            }
            _ => {}
        }
    }
    for atom in &named.init_atoms {
        let init = Part::Section(":init".into());
        let Some((_, span)) = parts(&out.problem).into_iter().find(|(p, _)| *p == init) else {
            continue;
        };
        let in_reference =
            parts(&reference.problem).into_iter().find(|(p, _)| *p == init).is_some_and(
                |(_, s)| atoms_in(&reference.problem[s].to_ascii_lowercase()).contains(atom),
            );
        let section = out.problem[span.clone()].to_ascii_lowercase();
        let present = atoms_in(&section).contains(atom);
        match (present, in_reference) {
            (false, true) => {
                let close = span.end - 1;
                out.problem.insert_str(close, &format!(" {atom}"));
                done.push(format!("added {atom} to :init"));
            }
            (true, false) => {
                if let Some(k) = find_atom(&section, atom) {
                    let at = span.start + k;
                    let len = atom_len(&out.problem[at..]);
                    out.problem.replace_range(at..at + len, "");
                    done.push(format!("removed {atom} from :init"));
                }
            }
            _ => {}
        }
    }
    (out, done)
}

/// Where `atom` (normalised) is written in `section` (lower case), as a byte offset.
fn find_atom(section: &str, atom: &str) -> Option<usize> {
    section.match_indices('(').map(|(k, _)| k).find(|&k| {
        let len = atom_len(&section[k..]);
        atoms_in(&section[k..k + len]).first().is_some_and(|a| a == atom) && len > 0
    })
}

/// The length of the `( ... )` that `text` starts with (no nesting), or 0.
fn atom_len(text: &str) -> usize {
    match (text.find(')'), text[1..].find('(')) {
        (Some(close), Some(open)) if open + 1 < close => 0,
        (Some(close), _) => close + 1,
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // Tests fail by panicking.

    use super::*;

    const DOMAIN: &str = "(define (domain d)\n  (:predicates (p ?x) (q ?x) (done))\n  (:action a :parameters (?x) :precondition (p ?x) :effect (q ?x))\n  (:action b :parameters (?x) :precondition (q ?x) :effect (done))\n)";
    const PROBLEM: &str =
        "(define (problem x) (:domain d)\n  (:objects o)\n  (:init (p o))\n  (:goal (done)))";

    fn reference() -> PddlPair {
        PddlPair { domain: DOMAIN.into(), problem: PROBLEM.into() }
    }

    #[test]
    fn parts_are_found_even_when_a_paren_is_missing() {
        let names: Vec<Part> = parts(DOMAIN).into_iter().map(|(p, _)| p).collect();
        assert_eq!(
            names,
            [
                Part::Section(":predicates".into()),
                Part::Action("a".into()),
                Part::Action("b".into())
            ]
        );
        let broken = DOMAIN.replacen("(q ?x))\n", "(q ?x)\n", 1);
        let spans = parts(&broken);
        assert!(broken[spans[1].1.clone()].ends_with(":effect (q ?x)"), "{spans:?}");
        // The last action unclosed: the file's last `)` closes `(define`, not the action.
        let broken = DOMAIN.replacen(":effect (done))", ":effect (done)", 1);
        let spans = parts(&broken);
        assert!(broken[spans[2].1.clone()].ends_with(":effect (done)"), "{spans:?}");
    }

    #[test]
    fn a_named_action_is_derived_again_and_nothing_else() {
        let files = PddlPair {
            domain: DOMAIN.replace(":precondition (q ?x) :effect (done)", ":effect (done)"),
            problem: PROBLEM.replace("(:goal (done))", "(:goal (p o))"),
        };
        let feedback = "Executing the plan on the robot failed at step 1 of 1, `(b o)`: not ready.";
        let named = localise(Stage::Execution, feedback, &files, &reference());
        assert_eq!(named.parts, [Part::Action("b".into())]);
        let (fixed, what) = rederive(&files, &reference(), &named);
        assert_eq!(fixed.domain, DOMAIN);
        // The goal was not named: it stays wrong.
        assert_eq!(fixed.problem, files.problem);
        assert_eq!(what, ["derived the action `b` again"]);
        // Feedback that names nothing repairs nothing.
        let vague = localise(
            Stage::Feasibility,
            "The planner found no plan (⊥): search exhausted.",
            &files,
            &reference(),
        );
        assert!(vague.is_empty());
    }

    #[test]
    fn a_diagnostic_names_the_part_at_its_position() {
        let files = PddlPair {
            domain: DOMAIN.replace("(q ?x) :effect (done)", "(qq ?x) :effect (done)"),
            problem: PROBLEM.into(),
        };
        let feedback = "The PDDL parser and checker report:\ndomain.pddl:4:53: error: undeclared predicate `qq`";
        let named = localise(Stage::Syntax, feedback, &files, &reference());
        assert_eq!(named.parts, [Part::Action("b".into())]);
        assert_eq!(rederive(&files, &reference(), &named).0, reference());
        let unclosed = PddlPair {
            domain: DOMAIN.into(),
            problem: PROBLEM.trim_end_matches(')').to_string() + ")",
        };
        let feedback =
            "problem.pddl:1:1: error: missing `)`: `(define` opened at 1:1 is not closed";
        let named = localise(Stage::Syntax, feedback, &unclosed, &reference());
        assert_eq!(named.parts, [Part::File(FileKind::Problem)]);
        assert_eq!(rederive(&unclosed, &reference(), &named).0, reference());
    }

    #[test]
    fn named_init_atoms_and_the_goal_are_derived_again() {
        let files = PddlPair {
            domain: DOMAIN.into(),
            problem: PROBLEM
                .replace("(:init (p o))", "(:init (q o))")
                .replace("(:goal (done))", "(:goal (q o))"),
        };
        let feedback = "The initial-state cross-check found these mismatches:\n- (q o) is stated in :init but does not hold in the first frame\n- (p o) holds in the first frame but is missing from :init";
        let named = localise(Stage::InitialState, feedback, &files, &reference());
        assert_eq!(named.init_atoms, ["(q o)", "(p o)"]);
        let (fixed, _) = rederive(&files, &reference(), &named);
        assert!(fixed.problem.contains("(:init  (p o))"), "{}", fixed.problem);
        let trivial =
            "The planner returned the empty plan: the goal already holds in the initial state.";
        let named = localise(Stage::Feasibility, trivial, &fixed, &reference());
        assert_eq!(named.parts, [Part::Section(":goal".into())]);
        assert!(rederive(&fixed, &reference(), &named).0.problem.contains("(:goal (done))"));
    }
}
