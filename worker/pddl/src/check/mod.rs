//! Semantic checks: declarations, arities, types, variables, requirements, and plans against
//! their domain and problem. Each check adds diagnostics and never stops early.

mod domain;
mod expr;
mod plan;
mod problem;
mod requirements;

use rustc_hash::FxHashMap;
use smol_str::SmolStr;

use crate::ast::{Domain, Name, Problem};
use crate::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location, sort_diagnostics};
use crate::plan::Plan;
use crate::span::{LineIndex, Span};
use crate::types::{TypeId, TypeTable};

pub use requirements::{Requirement, RequirementSet};

/// The source texts the checked trees came from (for line:column positions).
#[derive(Clone, Copy, Debug, Default)]
pub struct Texts<'a> {
    /// The domain's text.
    pub domain: &'a str,
    /// The problem's text (may be the domain's, if both are in one file).
    pub problem: &'a str,
    /// The plan's text.
    pub plan: &'a str,
}

/// Checks a domain on its own.
pub fn check_domain(domain: &Domain, texts: Texts<'_>) -> Vec<Diagnostic> {
    let mut c = Checker::new(domain, texts);
    c.check_domain();
    c.finish()
}

/// Checks a problem against its domain (the domain's own diagnostics are not repeated).
pub fn check_problem(domain: &Domain, problem: &Problem, texts: Texts<'_>) -> Vec<Diagnostic> {
    let mut c = Checker::new(domain, texts);
    c.check_problem(problem);
    c.finish()
}

/// Checks a plan's steps (action names, arities, objects, types) against domain and problem.
pub fn check_plan(
    domain: &Domain,
    problem: &Problem,
    plan: &Plan,
    texts: Texts<'_>,
) -> Vec<Diagnostic> {
    let mut c = Checker::new(domain, texts);
    c.declare_objects(problem, false);
    c.check_plan(plan);
    c.finish()
}

/// What the checker knows of an object or constant.
#[derive(Clone, Debug)]
pub(crate) struct ObjectInfo {
    pub(crate) types: Vec<TypeId>,
    pub(crate) file: FileRole,
    pub(crate) span: Span,
}

/// The symbol tables of a domain and the diagnostics found so far.
pub(crate) struct Checker<'a> {
    pub(crate) domain: &'a Domain,
    lines: [LineIndex<'a>; 3],
    pub(crate) file: FileRole,
    pub(crate) types: TypeTable,
    pub(crate) predicates: FxHashMap<SmolStr, usize>,
    pub(crate) functions: FxHashMap<SmolStr, usize>,
    pub(crate) derived: FxHashMap<SmolStr, usize>,
    pub(crate) actions: FxHashMap<SmolStr, usize>,
    pub(crate) objects: FxHashMap<SmolStr, ObjectInfo>,
    pub(crate) declared: RequirementSet,
    pub(crate) diags: Vec<Diagnostic>,
    /// Variables in scope: name, types, where bound.
    pub(crate) scope: Vec<(SmolStr, Vec<TypeId>, Span)>,
    /// Variables used since the innermost action began (for unused-parameter warnings).
    pub(crate) used_vars: Vec<SmolStr>,
    /// Requirements already reported as undeclared (one warning each).
    pub(crate) reported_reqs: Vec<Requirement>,
    /// Undeclared type references already reported (`?a ?b - t` shares one).
    pub(crate) reported_types: Vec<(FileRole, u32)>,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(domain: &'a Domain, texts: Texts<'a>) -> Checker<'a> {
        let mut c = Checker {
            domain,
            lines: [
                LineIndex::new(texts.domain),
                LineIndex::new(texts.problem),
                LineIndex::new(texts.plan),
            ],
            file: FileRole::Domain,
            types: TypeTable::new(domain),
            predicates: FxHashMap::default(),
            functions: FxHashMap::default(),
            derived: FxHashMap::default(),
            actions: FxHashMap::default(),
            objects: FxHashMap::default(),
            declared: RequirementSet::from_names(&domain.requirements),
            diags: Vec::new(),
            scope: Vec::new(),
            used_vars: Vec::new(),
            reported_reqs: Vec::new(),
            reported_types: Vec::new(),
        };
        c.build_tables();
        c
    }

    /// Fills the symbol tables from the domain's declarations, first declaration winning.
    /// Duplicates are reported by [`Checker::check_domain`].
    fn build_tables(&mut self) {
        let d = self.domain;
        for (i, p) in d.predicates.iter().enumerate() {
            self.predicates.entry(p.name.key()).or_insert(i);
        }
        for (i, f) in d.functions.iter().enumerate() {
            self.functions.entry(f.name.key()).or_insert(i);
        }
        for (i, dp) in d.derived.iter().enumerate() {
            self.derived.entry(dp.name.key()).or_insert(i);
        }
        for (i, a) in d.actions.iter().enumerate() {
            self.actions.entry(a.name.key()).or_insert(i);
        }
        for c in &d.constants {
            let types = self.types.resolve(c.ty.as_ref());
            self.objects.entry(c.name.key()).or_insert(ObjectInfo {
                types,
                file: FileRole::Domain,
                span: c.name.span,
            });
        }
    }

    /// Points problem diagnostics at the domain file (the problem was read from it).
    pub(crate) fn relocate_problem_to_domain(&mut self) {
        for d in &mut self.diags {
            if d.location.file == FileRole::Problem {
                d.location.file = FileRole::Domain;
            }
            for n in &mut d.notes {
                if n.location.file == FileRole::Problem {
                    n.location.file = FileRole::Domain;
                }
            }
        }
    }

    pub(crate) fn finish(mut self) -> Vec<Diagnostic> {
        sort_diagnostics(&mut self.diags);
        self.diags
    }

    pub(crate) fn loc_in(&self, file: FileRole, span: Span) -> Location {
        let idx = match file {
            FileRole::Domain => 0,
            FileRole::Problem => 1,
            FileRole::Plan => 2,
        };
        Location::new(file, &self.lines[idx], span)
    }

    pub(crate) fn loc(&self, span: Span) -> Location {
        self.loc_in(self.file, span)
    }

    pub(crate) fn error(
        &mut self,
        kind: DiagnosticKind,
        span: Span,
        message: impl Into<String>,
    ) -> &mut Diagnostic {
        let d = Diagnostic::error(kind, self.loc(span), message);
        self.diags.push(d);
        let last = self.diags.len() - 1;
        &mut self.diags[last]
    }

    pub(crate) fn warning(
        &mut self,
        kind: DiagnosticKind,
        span: Span,
        message: impl Into<String>,
    ) -> &mut Diagnostic {
        let d = Diagnostic::warning(kind, self.loc(span), message);
        self.diags.push(d);
        let last = self.diags.len() - 1;
        &mut self.diags[last]
    }

    /// Records that `req` is used at `span`; warns once if it is not declared.
    pub(crate) fn uses(&mut self, req: Requirement, span: Span, what: &str) {
        if self.declared.has(req) || self.reported_reqs.contains(&req) {
            return;
        }
        self.reported_reqs.push(req);
        let d = Diagnostic::warning(
            DiagnosticKind::UndeclaredRequirement,
            self.loc(span),
            format!("{what} needs the requirement `:{}`, which is not declared", req.name()),
        )
        .with_hint(format!("add `:{}` to `(:requirements ...)`", req.name()));
        self.diags.push(d);
    }

    /// Resolves a type reference, reporting undeclared types. `None` means `object`.
    pub(crate) fn resolve_type(&mut self, ty: Option<&crate::ast::TypeRef>) -> Vec<TypeId> {
        let Some(ty) = ty else { return vec![crate::types::OBJECT] };
        let mut out = Vec::new();
        if let crate::ast::TypeRef::Either(_, span) = ty {
            self.uses(Requirement::Typing, *span, "`(either ...)`");
        } else {
            self.uses(Requirement::Typing, ty.span(), "a typed list");
        }
        for n in ty.names() {
            match self.types.get(&n.text) {
                Some(id) => out.push(id),
                None => self.undeclared_type(n),
            }
        }
        out
    }

    pub(crate) fn undeclared_type(&mut self, n: &Name) {
        let key = (self.file, n.span.start);
        if self.reported_types.contains(&key) {
            return;
        }
        self.reported_types.push(key);
        let hint = crate::suggest::did_you_mean(&n.text, self.types.names());
        let declared: Vec<String> = self.types.names().map(str::to_string).collect();
        let listing = format!("declared types: {}", declared.join(" "));
        let in_domain = self.file == FileRole::Domain;
        let d =
            self.error(DiagnosticKind::UndeclaredType, n.span, format!("undeclared type `{n}`"));
        d.hints.extend(hint);
        if declared.len() <= 20 {
            d.hints.push(listing);
        }
        if in_domain {
            d.hints.push(format!("declare it in `(:types ...)`, e.g. `{n} - object`"));
        }
    }

    /// Reports a name declared twice (the first declaration is kept).
    pub(crate) fn duplicate(&mut self, what: &str, name: &Name, first: Location) {
        let loc = self.loc(name.span);
        let d = Diagnostic::error(
            DiagnosticKind::DuplicateDeclaration,
            loc,
            format!("{what} `{name}` is declared twice"),
        )
        .with_note(first, "first declared here");
        self.diags.push(d);
    }

    /// Adds a problem's objects to the table (reporting problems if `report`).
    pub(crate) fn declare_objects(&mut self, problem: &Problem, report: bool) {
        let prev = self.file;
        self.file = FileRole::Problem;
        for o in &problem.objects {
            let types = if report {
                self.resolve_type(o.ty.as_ref())
            } else {
                self.types.resolve(o.ty.as_ref())
            };
            let key = o.name.key();
            if let Some(first) = self.objects.get(&key) {
                if report {
                    let first_loc = self.loc_in(first.file, first.span);
                    if first.file == FileRole::Domain {
                        let loc = self.loc(o.name.span);
                        let d = Diagnostic::warning(
                            DiagnosticKind::DuplicateDeclaration,
                            loc,
                            format!("object `{}` is already a constant of the domain", o.name),
                        )
                        .with_note(first_loc, "declared as a constant here");
                        self.diags.push(d);
                    } else {
                        self.duplicate("object", &o.name, first_loc);
                    }
                }
                continue;
            }
            self.objects
                .insert(key, ObjectInfo { types, file: FileRole::Problem, span: o.name.span });
        }
        self.file = prev;
    }
}
