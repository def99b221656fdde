//! The ground planning task: facts, operators with positive and negative preconditions and
//! conditional effects, the initial state and the goal. What search and heuristics work on.

use serde::Serialize;

/// A ground fact's index.
pub type FactId = u32;
/// A ground operator's index.
pub type OpId = u32;

/// A conditional effect: when `cond_pos` hold and `cond_neg` do not (in the state the
/// operator is applied in), `add` become true and `del` false.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct CondEffect {
    /// Facts that must be true.
    pub cond_pos: Vec<FactId>,
    /// Facts that must be false.
    pub cond_neg: Vec<FactId>,
    /// Facts made true.
    pub add: Vec<FactId>,
    /// Facts made false.
    pub del: Vec<FactId>,
}

/// A ground operator. Applying it deletes first and adds second (an atom both deleted and
/// added stays true), with conditional effects evaluated in the state before.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Operator {
    /// The action schema's index in the domain.
    pub action: u32,
    /// The objects bound to the schema's parameters, as object indices.
    pub args: Vec<u32>,
    /// Facts that must be true.
    pub pre_pos: Vec<FactId>,
    /// Facts that must be false.
    pub pre_neg: Vec<FactId>,
    /// Unconditional adds.
    pub add: Vec<FactId>,
    /// Unconditional deletes.
    pub del: Vec<FactId>,
    /// Conditional effects.
    pub cond: Vec<CondEffect>,
    /// Cost (1 without action costs).
    pub cost: u32,
    /// Whether this operator exists only to reach a disjunctive goal (not part of plans).
    pub artificial: bool,
}

/// A ground rule of a derived predicate: `head` holds when `pos` hold and `neg` do not
/// (and nothing else makes it hold: derived facts are false unless a rule derives them).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Axiom {
    /// The derived fact.
    pub head: FactId,
    /// Facts that must be true.
    pub pos: Vec<FactId>,
    /// Facts that must be false.
    pub neg: Vec<FactId>,
    /// The stratum: rules are evaluated stratum by stratum, each to a fixpoint, and a
    /// rule needs false only facts of lower strata (or basic facts).
    pub stratum: u32,
}

/// A ground task.
#[derive(Clone, Debug)]
pub struct Task {
    /// Fact names like `(on a b)`, indexed by [`FactId`].
    pub facts: Vec<String>,
    /// Object names, indexed by object index.
    pub objects: Vec<String>,
    /// Action schema names, indexed by schema index.
    pub actions: Vec<String>,
    /// Operators.
    pub ops: Vec<Operator>,
    /// Derived predicates' rules, ordered by stratum (empty without `:derived`).
    pub axioms: Vec<Axiom>,
    /// For each fact, whether it is derived (set by axioms, never by operators; `init`
    /// lists only basic facts, and states hold derived facts as the axioms give them).
    pub derived: Vec<bool>,
    /// The facts true initially (all others are false).
    pub init: Vec<FactId>,
    /// Facts that must be true at the end.
    pub goal_pos: Vec<FactId>,
    /// Facts that must be false at the end.
    pub goal_neg: Vec<FactId>,
    /// Whether grounding proved the goal unreachable (even ignoring deletes).
    pub goal_false: bool,
    /// Positive goal atoms that are not reachable even ignoring deletes, as `(p a b)`.
    pub unreachable_goal: Vec<String>,
    /// Whether costs come from `(total-cost)` (else every action costs 1).
    pub uses_costs: bool,
    /// Grounding statistics.
    pub stats: GroundStats,
}

/// What grounding produced.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct GroundStats {
    /// Relaxed-reachable fluent facts.
    pub facts: usize,
    /// Ground operators.
    pub operators: usize,
    /// Ground atoms of static predicates (true in every state, pruned).
    pub static_facts: usize,
    /// Action instances found reachable (before splitting and deduplication).
    pub action_instances: usize,
}

impl Task {
    /// An operator's name as plans show it: `(pick-up a)`.
    pub fn op_name(&self, op: OpId) -> String {
        let o = &self.ops[op as usize];
        if o.artificial {
            return "(reach-goal)".to_string();
        }
        let mut s = String::with_capacity(32);
        s.push('(');
        s.push_str(self.actions.get(o.action as usize).map_or("?", String::as_str));
        for &a in &o.args {
            s.push(' ');
            s.push_str(self.objects.get(a as usize).map_or("?", String::as_str));
        }
        s.push(')');
        s
    }

    /// Number of facts.
    pub fn n_facts(&self) -> usize {
        self.facts.len()
    }

    /// Whether the task has derived predicates.
    pub fn has_axioms(&self) -> bool {
        !self.axioms.is_empty()
    }

    /// Whether any operator has conditional effects.
    pub fn has_conditional_effects(&self) -> bool {
        self.ops.iter().any(|o| !o.cond.is_empty())
    }
}
