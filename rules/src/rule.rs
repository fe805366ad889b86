//! NID rules (noisy indeterministic deictic rules) and rule sets.

use relkin_engine::{
    Atom, Literal, SymbolId, Term, TranslateError, Translation, VarId, Vocabulary,
};
use std::collections::BTreeMap;

/// One non-noise outcome of a rule: the literals that change (an empty list
/// is the no-change outcome), its probability, and optionally a reward used
/// for action selection.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Changed literals over the rule's variables: positive/negated primitive
    /// predicates, function `=v` literals and `+=d` offsets.
    pub literals: Vec<Literal>,
    /// Probability.
    pub probability: f64,
    /// Optional reward attached to the outcome.
    pub reward: Option<f64>,
}

/// A non-default NID rule. Every argument of the action, the context and the
/// outcomes is a variable; the action variables come first (`0..k`), the
/// deictic references after them.
#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    /// The action pattern, e.g. `pushRight(X)`.
    pub action: Atom,
    /// The context (conjunction of literals).
    pub context: Vec<Literal>,
    /// The non-noise outcomes.
    pub outcomes: Vec<Outcome>,
    /// Probability of the noise outcome.
    pub noise: f64,
    /// Optional reward attached to the noise outcome.
    pub noise_reward: Option<f64>,
}

impl Rule {
    /// Number of variables (one more than the highest variable id used).
    pub fn num_vars(&self) -> usize {
        let act = self.action.vars();
        let ctx = self.context.iter().flat_map(|l| l.var_iter());
        let out = self
            .outcomes
            .iter()
            .flat_map(|o| o.literals.iter().flat_map(|l| l.var_iter()));
        act.chain(ctx)
            .chain(out)
            .map(|v| v.index() + 1)
            .max()
            .unwrap_or(0)
    }

    /// The action variables, in argument order, each once.
    pub fn action_vars(&self) -> Vec<VarId> {
        let mut out: Vec<VarId> = Vec::new();
        for v in self.action.vars() {
            if !out.contains(&v) {
                out.push(v);
            }
        }
        out
    }

    /// The deictic references: context variables that are not action
    /// variables, in order of first occurrence.
    pub fn deictic_vars(&self) -> Vec<VarId> {
        let act = self.action_vars();
        let mut out: Vec<VarId> = Vec::new();
        for l in &self.context {
            for v in l.var_iter() {
                if !act.contains(&v) && !out.contains(&v) {
                    out.push(v);
                }
            }
        }
        out
    }

    /// Pasula's penalty: context literals plus outcome literals.
    pub fn penalty(&self) -> usize {
        self.context.len()
            + self
                .outcomes
                .iter()
                .map(|o| o.literals.len())
                .sum::<usize>()
    }

    /// A rule with no context and only the noise outcome.
    pub fn empty(action: Atom) -> Rule {
        Rule {
            action,
            context: Vec::new(),
            outcomes: Vec::new(),
            noise: 1.0,
            noise_reward: None,
        }
    }

    /// The action pattern `symbol(X, Y, …)` with fresh variables.
    pub fn action_pattern(symbol: SymbolId, arity: usize) -> Atom {
        Atom::new(symbol, (0..arity as u32).map(|i| Term::var(VarId(i))))
    }
}

/// The default rule: empty context, a no-change outcome and the noise outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct DefaultRule {
    /// Probability of the no-change outcome.
    pub no_change: f64,
    /// Probability of the noise outcome.
    pub noise: f64,
    /// Optional rewards attached to the two outcomes (no-change, noise).
    pub rewards: (Option<f64>, Option<f64>),
}

impl Default for DefaultRule {
    fn default() -> Self {
        DefaultRule {
            no_change: 0.5,
            noise: 0.5,
            rewards: (None, None),
        }
    }
}

/// A rule set: non-default rules plus default rules, one per action symbol
/// where the model was learned per action (as the reference's per-action
/// learner does), and a global one for every other action.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RuleSet {
    /// The default rule for actions without their own.
    pub default: DefaultRule,
    /// Per-action default rules.
    pub action_defaults: BTreeMap<SymbolId, DefaultRule>,
    /// The non-default rules.
    pub rules: Vec<Rule>,
    /// The rule numbers of the file the set was read from, when they differ
    /// from the usual numbering (see [`RuleSet::number`]).
    pub numbers: Option<RuleNumbers>,
}

/// The numbers a rules file gives its rules (libPRADA's `# Rule #N`
/// headers, a container dump's `# N` lines, native `rule N …:`), kept when
/// they differ from the usual numbering.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuleNumbers {
    /// The default rule's number.
    pub default: u32,
    /// The number of each non-default rule, in [`RuleSet::rules`] order.
    pub rules: Vec<u32>,
}

impl RuleNumbers {
    /// The numbers read from a file (`default`: the default rule's, if the
    /// file has one; `rules`: one per rule, `None` where a rule had no
    /// number), or `None` when they are the usual numbering or incomplete.
    pub fn from_file(default: Option<u32>, rules: &[Option<u32>]) -> Option<RuleNumbers> {
        let rules: Vec<u32> = rules.iter().copied().collect::<Option<_>>()?;
        let n = RuleNumbers {
            default: default.unwrap_or(0),
            rules,
        };
        let usual = n.default == 0 && n.rules.iter().zip(1..).all(|(&a, b)| a == b);
        (!usual).then_some(n)
    }
}

impl RuleSet {
    /// The rule set over vocabulary `to`, for one read over `from`: every
    /// symbol by name (it must be in `to` with the same arity and kind),
    /// objects interned into `to` by name. Rule order and numbers are kept.
    pub fn translate(
        &self,
        from: &Vocabulary,
        to: &mut Vocabulary,
    ) -> Result<RuleSet, TranslateError> {
        let mut t = Translation::new(from, to);
        let mut rules = Vec::with_capacity(self.rules.len());
        for r in &self.rules {
            let lits =
                |t: &mut Translation, ls: &[Literal]| -> Result<Vec<Literal>, TranslateError> {
                    ls.iter().map(|l| t.literal(l)).collect()
                };
            let mut outcomes = Vec::with_capacity(r.outcomes.len());
            for o in &r.outcomes {
                outcomes.push(Outcome {
                    literals: lits(&mut t, &o.literals)?,
                    ..o.clone()
                });
            }
            rules.push(Rule {
                action: t.atom(&r.action)?,
                context: lits(&mut t, &r.context)?,
                outcomes,
                ..r.clone()
            });
        }
        let mut action_defaults = BTreeMap::new();
        for (&a, d) in &self.action_defaults {
            action_defaults.insert(t.symbol(a)?, d.clone());
        }
        Ok(RuleSet {
            default: self.default.clone(),
            action_defaults,
            rules,
            numbers: self.numbers.clone(),
        })
    }

    /// The default rule that explains experiences of action `a`.
    pub fn default_for(&self, a: SymbolId) -> &DefaultRule {
        self.action_defaults.get(&a).unwrap_or(&self.default)
    }
    /// The number of rule `rule` (`None`: the default rule) as the rules
    /// file shows it, the numbering every printer uses (`relkin cover`,
    /// `predict`, the rule files we write, report tables): the default rule
    /// is `# Rule #0` and the non-default rules are `# Rule #1`, `#2`, … in
    /// [`RuleSet::rules`] order, unless the set was read from a file that
    /// numbers them otherwise ([`RuleSet::numbers`]), whose numbers are kept.
    ///
    /// ```
    /// use relkin_rules::{Rule, RuleSet};
    /// # let a = Rule::empty(Rule::action_pattern(relkin_engine::SymbolId(0), 1));
    /// let rs = RuleSet { rules: vec![a.clone(), a], ..RuleSet::default() };
    /// assert_eq!(rs.number(None), 0);
    /// assert_eq!(rs.number(Some(0)), 1);
    /// assert_eq!(rs.number(Some(1)), 2);
    /// ```
    pub fn number(&self, rule: Option<usize>) -> u32 {
        let numbers = self
            .numbers
            .as_ref()
            .filter(|n| n.rules.len() == self.rules.len());
        match (rule, numbers) {
            (None, Some(n)) => n.default,
            (None, None) => 0,
            (Some(i), Some(n)) => n.rules[i],
            (Some(i), None) => i as u32 + 1,
        }
    }
    /// The non-default rules for action `a`, with their indices.
    pub fn rules_for(&self, a: SymbolId) -> impl Iterator<Item = (usize, &Rule)> {
        self.rules
            .iter()
            .enumerate()
            .filter(move |(_, r)| r.action.symbol == a)
    }
}
