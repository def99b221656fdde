//! Requirement flags, what each implies, and which are declared.

use crate::ast::Name;

/// A PDDL requirement the checker tracks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Requirement {
    Strips,
    Typing,
    NegativePreconditions,
    DisjunctivePreconditions,
    Equality,
    ExistentialPreconditions,
    UniversalPreconditions,
    ConditionalEffects,
    NumericFluents,
    DerivedPredicates,
    ActionCosts,
}

impl Requirement {
    /// The flag without its `:`.
    pub fn name(self) -> &'static str {
        use Requirement::*;
        match self {
            Strips => "strips",
            Typing => "typing",
            NegativePreconditions => "negative-preconditions",
            DisjunctivePreconditions => "disjunctive-preconditions",
            Equality => "equality",
            ExistentialPreconditions => "existential-preconditions",
            UniversalPreconditions => "universal-preconditions",
            ConditionalEffects => "conditional-effects",
            NumericFluents => "numeric-fluents",
            DerivedPredicates => "derived-predicates",
            ActionCosts => "action-costs",
        }
    }

    fn bit(self) -> u32 {
        1 << (self as u32)
    }
}

/// A set of requirements, closed under implication (`:adl` implies its parts).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RequirementSet(u32);

impl RequirementSet {
    /// The requirements declared by these flags, with what they imply. No flags at all
    /// means `:strips`.
    pub fn from_names(names: &[Name]) -> RequirementSet {
        use Requirement::*;
        let mut s = RequirementSet(Strips.bit());
        for n in names {
            let implied: &[Requirement] = match n.key().as_str() {
                "strips" => &[Strips],
                "typing" => &[Typing],
                "negative-preconditions" => &[NegativePreconditions],
                "disjunctive-preconditions" => &[DisjunctivePreconditions],
                "equality" => &[Equality],
                "existential-preconditions" => &[ExistentialPreconditions],
                "universal-preconditions" => &[UniversalPreconditions],
                "quantified-preconditions" => &[ExistentialPreconditions, UniversalPreconditions],
                "conditional-effects" => &[ConditionalEffects],
                "fluents" | "numeric-fluents" => &[NumericFluents],
                "derived-predicates" => &[DerivedPredicates],
                "action-costs" => &[ActionCosts],
                "adl" => &[
                    Strips,
                    Typing,
                    NegativePreconditions,
                    DisjunctivePreconditions,
                    Equality,
                    ExistentialPreconditions,
                    UniversalPreconditions,
                    ConditionalEffects,
                ],
                _ => &[],
            };
            for r in implied {
                s.0 |= r.bit();
            }
        }
        s
    }

    /// Whether `req` is declared (directly or implied).
    pub fn has(self, req: Requirement) -> bool {
        self.0 & req.bit() != 0
    }

    /// Both sets together.
    pub fn union(self, other: RequirementSet) -> RequirementSet {
        RequirementSet(self.0 | other.0)
    }
}
