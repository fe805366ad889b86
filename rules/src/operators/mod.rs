//! Search operators (docs/algorithm.md §7): each turns the current rule set into
//! candidate rule sets, expressed as diffs ([`Candidate`]: rules to remove,
//! rules to integrate).

mod add;
mod drop;
pub mod explain;
mod functions;
pub mod merge;
mod split;

use crate::data::ActionData;
use crate::eval::{RuleEval, RuleSpec};
use crate::ids::{ExpId, RuleIdx};
use crate::state::SearchState;
use hashbrown::HashSet;
use rand_chacha::ChaCha8Rng;
use relkin_engine::{Atom, Literal, SymbolId, Term, VarId};

use std::fmt;
use std::sync::Arc;

/// The search operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OperatorKind {
    /// ExplainExperiences (PZK ExplainExamples), docs/algorithm.md §7.3: one over-fitted rule
    /// per unexplained experience. REF's three aliases (#0–#2) are one
    /// operator here.
    ExplainExperiences,
    /// DropContextLiterals, exhaustive (docs/algorithm.md §7.4): every rule without each of its
    /// literals.
    DropLiterals,
    /// DropContextLiterals_approximativeVersion (docs/algorithm.md §7.4): up to 5 random
    /// single-literal drops per application, biased to negated literals.
    DropLiteralsApprox,
    /// DropReferences (docs/algorithm.md §7.5): every rule without all literals of each dref.
    DropReferences,
    /// DropRules (docs/algorithm.md §7.6).
    DropRules,
    /// AddLiterals (docs/algorithm.md §7.7).
    AddLiterals,
    /// AddReferences (docs/algorithm.md §7.8).
    AddReferences,
    /// SplitOnLiterals (docs/algorithm.md §7.9).
    SplitOnLiterals,
    /// SplitOnLiteralConjunctions (docs/algorithm.md §7.10).
    SplitOnLiteralConjunctions,
    /// AddAbstractEquality (docs/algorithm.md §7.11): `f(v) =?`.
    AddAbstractEquality,
    /// AbstractEquality (docs/algorithm.md §7.11): `f(args)=c` → `f(args)=?`.
    AbstractEquality,
    /// SplitOnEqualities (docs/algorithm.md §7.12).
    SplitOnEqualities,
    /// SplitOnInequalities (docs/algorithm.md §7.12).
    SplitOnInequalities,
    /// GeneralizeEquality (docs/algorithm.md §7.12).
    GeneralizeEquality,
    /// ChangeRange (docs/algorithm.md §7.12).
    ChangeRange,
    /// MakeInterval (docs/algorithm.md §7.12).
    MakeInterval,
    /// MergeRules (ours, not in REF): two rules of the action replaced by the
    /// rule whose context is the intersection of theirs. Removes useless
    /// splits such as `big(X) → ∅` next to `-big(X) → ∅` (docs/algorithm.md §7.13; docs/lab-notes.md §2.4).
    MergeRules,
    /// SplitOnLiteralPartitions (ours, not in REF): a rule split three ways
    /// on two unary literals, `r + ¬L1`, `r + {L1, L2}`, `r + {L1, ¬L2}`,
    /// the two SplitOnLiterals steps whose first step alone loses.
    SplitOnLiteralPartitions,
}

impl OperatorKind {
    /// Every operator, in list order.
    pub const ALL: [OperatorKind; 18] = [
        OperatorKind::ExplainExperiences,
        OperatorKind::DropLiterals,
        OperatorKind::DropLiteralsApprox,
        OperatorKind::DropReferences,
        OperatorKind::DropRules,
        OperatorKind::SplitOnLiterals,
        OperatorKind::AddLiterals,
        OperatorKind::AddReferences,
        OperatorKind::AddAbstractEquality,
        OperatorKind::AbstractEquality,
        OperatorKind::SplitOnLiteralConjunctions,
        OperatorKind::SplitOnEqualities,
        OperatorKind::SplitOnInequalities,
        OperatorKind::GeneralizeEquality,
        OperatorKind::ChangeRange,
        OperatorKind::MakeInterval,
        OperatorKind::MergeRules,
        OperatorKind::SplitOnLiteralPartitions,
    ];

    /// Is the operator approximative (re-applied until it produces nothing)?
    pub fn is_approximative(self) -> bool {
        self == OperatorKind::DropLiteralsApprox
    }

    /// The operator's name (REF's where there is one).
    pub fn name(self) -> &'static str {
        match self {
            OperatorKind::ExplainExperiences => "ExplainExperiences",
            OperatorKind::DropLiterals => "DropContextLiterals",
            OperatorKind::DropLiteralsApprox => "DropContextLiterals_approximativeVersion",
            OperatorKind::DropReferences => "DropReferences",
            OperatorKind::DropRules => "DropRules",
            OperatorKind::AddLiterals => "AddLiterals",
            OperatorKind::AddReferences => "AddReferences",
            OperatorKind::SplitOnLiterals => "SplitOnLiterals",
            OperatorKind::SplitOnLiteralConjunctions => "SplitOnLiteralConjunctions",
            OperatorKind::AddAbstractEquality => "AddAbstractEquality",
            OperatorKind::AbstractEquality => "AbstractEquality",
            OperatorKind::SplitOnEqualities => "SplitOnEqualities",
            OperatorKind::SplitOnInequalities => "SplitOnInequalities",
            OperatorKind::GeneralizeEquality => "GeneralizeEquality",
            OperatorKind::ChangeRange => "ChangeRange",
            OperatorKind::MakeInterval => "MakeInterval",
            OperatorKind::MergeRules => "MergeRules",
            OperatorKind::SplitOnLiteralPartitions => "SplitOnLiteralPartitions",
        }
    }
}

impl fmt::Display for OperatorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Operator weights (prior choice weights; 0 disables an operator).
#[derive(Clone, Debug, PartialEq)]
pub struct OperatorWeights(pub Vec<(OperatorKind, f64)>);

impl OperatorWeights {
    /// mbrrl2's weights (docs/algorithm.md §7.15; ExplainExperiences 8 = REF's #0 +
    /// #1), no MergeRules.
    pub fn reference() -> OperatorWeights {
        use OperatorKind::*;
        OperatorWeights(vec![
            (ExplainExperiences, 8.0),
            (DropLiteralsApprox, 100.0),
            (DropReferences, 2.0),
            (DropRules, 3.0),
            (SplitOnLiterals, 3.0),
            (AddLiterals, 2.0),
            (AddReferences, 3.0),
            (AddAbstractEquality, 3.0),
            (AbstractEquality, 2.0),
            (SplitOnLiteralConjunctions, 0.5),
        ])
    }
    /// The reference weights plus MergeRules (3), the exhaustive
    /// DropLiterals (2) and SplitOnLiteralPartitions (1): our default.
    pub fn improved() -> OperatorWeights {
        let mut w = OperatorWeights::reference();
        w.0.push((OperatorKind::MergeRules, 3.0));
        w.0.push((OperatorKind::DropLiterals, 2.0));
        w.0.push((OperatorKind::SplitOnLiteralPartitions, 1.0));
        w
    }
    /// The weight of an operator.
    pub fn get(&self, k: OperatorKind) -> f64 {
        self.0
            .iter()
            .filter(|(o, _)| *o == k)
            .map(|(_, w)| *w)
            .sum()
    }
    /// Set the weight of an operator.
    pub fn set(&mut self, k: OperatorKind, w: f64) {
        self.0.retain(|(o, _)| *o != k);
        self.0.push((k, w));
    }
    /// The operators with positive weight, in [`OperatorKind::ALL`] order.
    pub fn active(&self) -> Vec<(OperatorKind, f64)> {
        OperatorKind::ALL
            .iter()
            .map(|&k| (k, self.get(k)))
            .filter(|(_, w)| *w > 0.0 && w.is_finite())
            .collect()
    }
}

impl Default for OperatorWeights {
    fn default() -> Self {
        OperatorWeights::improved()
    }
}

/// How the rules of a candidate's batch are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchMode {
    /// Every rule that covers something.
    All,
    /// SplitOnLiteralConjunctions: a rule is kept if it covers something
    /// none of the earlier kept rules covers; the candidate needs two.
    DisjointAtLeastTwo,
}

/// A candidate rule set as a diff.
#[derive(Clone, Debug)]
pub struct Candidate {
    /// Rules removed explicitly.
    pub remove: Vec<RuleIdx>,
    /// Rules integrated in order.
    pub add: Vec<RuleSpec>,
    /// Reject the candidate if an added rule covers some experience with two
    /// or more substitutions (the drop operators, docs/algorithm.md §7.1).
    pub reject_ambiguous: bool,
    /// Keep only candidates whose (single) rule covers this experience
    /// (ExplainExperiences).
    pub must_cover: Option<ExpId>,
    /// Batch handling.
    pub mode: BatchMode,
    /// Keep the candidate only if its added rule has an outcome mentioning
    /// this atom (the equality operators, docs/algorithm.md §7.11).
    pub needs_outcome: Option<Atom>,
}

impl Candidate {
    fn one(spec: RuleSpec) -> Candidate {
        Candidate::batch(vec![spec], BatchMode::All)
    }

    /// The rules `add`, integrated in order, nothing removed explicitly.
    fn batch(add: Vec<RuleSpec>, mode: BatchMode) -> Candidate {
        Candidate {
            remove: Vec::new(),
            add,
            reject_ambiguous: false,
            must_cover: None,
            mode,
            needs_outcome: None,
        }
    }
}

/// State of the approximative literal dropper: literals used since the
/// operator was freshly selected, by (rule key, literal).
#[derive(Clone, Debug, Default)]
pub struct ApproxState {
    used: HashSet<(u128, u32)>,
}

impl ApproxState {
    /// Forget the used literals.
    pub fn reset(&mut self) {
        self.used.clear();
    }
}

/// What an operator reads.
pub struct GenCtx<'a, 'b> {
    /// The data.
    pub data: &'b ActionData<'a>,
    /// The current rule set.
    pub state: &'b SearchState,
    /// Random numbers (only the randomised operators draw).
    pub rng: &'b mut ChaCha8Rng,
    /// Incremental learning: ExplainExperiences only explains experiences
    /// with this flag.
    pub explain_only: Option<&'b [bool]>,
    /// The approximative dropper's state.
    pub approx: &'b mut ApproxState,
    /// Cap on ExplainExperiences candidates per application (0 = all).
    pub explain_limit: usize,
}

impl GenCtx<'_, '_> {
    fn rules(&self) -> impl Iterator<Item = (RuleIdx, &Arc<RuleEval>)> {
        self.state
            .rules
            .iter()
            .enumerate()
            .map(|(i, r)| (RuleIdx::from(i), r))
    }
}

/// Generate the candidates of operator `k`.
pub fn generate(k: OperatorKind, ctx: &mut GenCtx) -> Vec<Candidate> {
    match k {
        OperatorKind::ExplainExperiences => explain::explain(ctx),
        OperatorKind::DropLiterals => drop::drop_literals(ctx),
        OperatorKind::DropLiteralsApprox => drop::drop_literals_approx(ctx),
        OperatorKind::DropReferences => drop::drop_references(ctx),
        OperatorKind::DropRules => drop::drop_rules(ctx),
        OperatorKind::AddLiterals => add::add_literals(ctx),
        OperatorKind::AddReferences => add::add_references(ctx),
        OperatorKind::SplitOnLiterals => split::split_on_literals(ctx),
        OperatorKind::SplitOnLiteralConjunctions => split::split_on_conjunctions(ctx),
        OperatorKind::AddAbstractEquality => functions::add_abstract_equality(ctx),
        OperatorKind::AbstractEquality => functions::abstract_equality(ctx),
        OperatorKind::SplitOnEqualities => functions::split_on_equalities(ctx),
        OperatorKind::SplitOnInequalities => functions::split_on_inequalities(ctx),
        OperatorKind::GeneralizeEquality => functions::generalize_equality(ctx),
        OperatorKind::ChangeRange => functions::change_range(ctx),
        OperatorKind::MakeInterval => functions::make_interval(ctx),
        OperatorKind::MergeRules => merge::merge_rules(ctx),
        OperatorKind::SplitOnLiteralPartitions => split::split_on_partitions(ctx),
    }
}

/// Is operator `k`'s candidate list the concatenation, over the rules in
/// order, of lists that depend only on the rule and the data (so that
/// [`generate_for_rule`] can be cached per rule)?
pub fn is_per_rule(k: OperatorKind) -> bool {
    use OperatorKind::*;
    matches!(
        k,
        DropLiterals
            | DropReferences
            | AddLiterals
            | AddReferences
            | SplitOnLiterals
            | SplitOnLiteralConjunctions
            | SplitOnLiteralPartitions
            | AddAbstractEquality
            | AbstractEquality
            | SplitOnEqualities
            | SplitOnInequalities
            | GeneralizeEquality
            | ChangeRange
            | MakeInterval
    )
}

/// The candidates of a per-rule operator ([`is_per_rule`]) for one rule:
/// `generate(k, ctx)` is the concatenation of these over `ctx`'s rules.
pub fn generate_for_rule(
    k: OperatorKind,
    data: &ActionData,
    rule: &Arc<RuleEval>,
) -> Vec<Candidate> {
    debug_assert!(is_per_rule(k));
    // Per-rule operators read only the rules of the state, never the owners
    // or sums, the random stream or the dropper's state.
    let state = SearchState {
        rules: vec![rule.clone()],
        owner: Vec::new(),
        def: Default::default(),
        rule_sum: Default::default(),
        def_term: Default::default(),
        default: Default::default(),
        total: Default::default(),
    };
    let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    let mut approx = ApproxState::default();
    let mut ctx = GenCtx {
        data,
        state: &state,
        rng: &mut rng,
        explain_only: None,
        approx: &mut approx,
        explain_limit: 0,
    };
    generate(k, &mut ctx)
}

/// All argument tuples of length `arity` over `vars` (with repetition).
fn tuples(vars: &[Term], arity: usize) -> Vec<Vec<Term>> {
    let mut out: Vec<Vec<Term>> = vec![Vec::new()];
    for _ in 0..arity {
        let mut next = Vec::with_capacity(out.len() * vars.len());
        for t in &out {
            for &v in vars {
                let mut u = t.clone();
                u.push(v);
                next.push(u);
            }
        }
        out = next;
    }
    out
}

fn var_terms(nv: usize) -> Vec<Term> {
    (0..nv as u32).map(|i| Term::var(VarId(i))).collect()
}

/// Positive binary literals over the rule's variables (with repetition), for
/// the predicates of the universe, that are not in the context.
fn absent_positive(data: &ActionData, rule: &RuleEval) -> Vec<Literal> {
    let vars = var_terms(rule.nv);
    let mut out = Vec::new();
    for &s in &data.predicates {
        let arity = data.vocab.symbol(s).arity as usize;
        for t in tuples(&vars, arity) {
            let l = Literal::pos(Atom::new(s, t));
            if !rule.rule.context.contains(&l) {
                out.push(l);
            }
        }
    }
    out
}

/// Positive literals over the rule's variables plus the fresh variable that
/// mention the fresh variable.
fn restriction_literals(data: &ActionData, rule: &RuleEval) -> Vec<Literal> {
    let fresh = Term::var(VarId(rule.nv as u32));
    let mut vars = var_terms(rule.nv);
    vars.push(fresh);
    let mut out = Vec::new();
    for &s in &data.predicates {
        let arity = data.vocab.symbol(s).arity as usize;
        for t in tuples(&vars, arity) {
            if t.contains(&fresh) {
                out.push(Literal::pos(Atom::new(s, t)));
            }
        }
    }
    out
}

/// Is `s` an integer-valued function symbol?
fn unary_functions(data: &ActionData) -> Vec<SymbolId> {
    data.functions
        .iter()
        .copied()
        .filter(|&f| data.vocab.symbol(f).arity == 1)
        .collect()
}

/// Counting-based pruning (docs/algorithm.md §7.2): for a rule whose every match
/// is unique, the truth of literal `l` (over the rule's variables) in each
/// matched experience under its substitution. `None` when the rule has
/// ambiguous matches or `l` has a fresh variable (no shortcut).
fn truth(data: &ActionData, r: &RuleEval, l: &Literal) -> Option<crate::bits::Bits> {
    if r.ambiguous {
        return None;
    }
    let Literal::Pred { atom, positive } = l else {
        return None;
    };
    if atom.vars().any(|v| v.index() >= r.nv) {
        return None;
    }
    let mut out = crate::bits::Bits::zeros(r.matches.len());
    let mut args: smallvec::SmallVec<[relkin_engine::ObjectId; 4]> = smallvec::SmallVec::new();
    for (i, m) in r.matches.iter().enumerate() {
        let b = r.solutions(m).next()?;
        args.clear();
        args.extend(atom.args.iter().map(|t| {
            t.as_var()
                .map_or_else(|| t.as_obj().expect("object"), |v| b[v.index()])
        }));
        out.set(i, data.pre(m.exp).contains(atom.symbol, &args) == *positive);
    }
    Some(out)
}

/// Can adding `l` change the rule's coverage to something non-empty?
fn worth_adding(data: &ActionData, r: &RuleEval, l: &Literal) -> bool {
    match truth(data, r, l) {
        Some(t) => {
            let k = t.count();
            k > 0 && k < t.len()
        }
        None => true,
    }
}
