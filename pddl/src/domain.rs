//! A domain resolved against a relkin vocabulary ([`Domain`]): predicates,
//! types (as unary predicates), constants, action symbols, operators and
//! derived predicates, and the exact NID rules of its actions
//! ([`crate::translate`]).
//!
//! # Actions
//!
//! Three conventions say what the actions are ([`ActionMode`]):
//! * **pddlgym's action predicates**: `(:actions a b …)`, usually inside a
//!   comment, names predicates that are the actions; each operator holds one
//!   of them in its precondition, and its other parameters are bound from the
//!   state (they must have exactly one binding).
//! * **Operators as actions** (plain PDDL): every operator is an action
//!   symbol whose arguments are all its parameters.
//! * **relkin's PPDDL export**: operators `<a>__r<i>` and `<a>__default`
//!   ([`relkin_rules::to_ppddl`]) are the rules of action `<a>`, whose
//!   arguments are the first parameters (as many as `<a>__default` has); the
//!   default operators change nothing and are the default rule.

use crate::ast::{self, Formula, OBJECT, TypedName};
use crate::error::{LoadError, PddlError, read_file};
use crate::ir::{Cond, DerivedDef, Eff, Operator, RAtom, RTerm, TypeId, Types};
use crate::parse::parse_domain;
use crate::resolve::{Resolver, type_ids};
use relkin_engine::io::lexer::is_identifier;
use relkin_engine::{ObjectId, Range, SymbolId, SymbolKind, Vocabulary};
use relkin_rules::RuleSet;
use std::collections::BTreeMap;
use std::path::Path;

/// How a domain names its actions (see the module documentation).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// pddlgym's action predicates, declared by `(:actions …)`.
    ActionPredicates,
    /// Every operator is an action.
    Operators,
    /// relkin's PPDDL export: `<a>__r<i>` and `<a>__default`.
    RelkinExport,
}

/// An action symbol and the types of its arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionSig {
    /// The action symbol.
    pub symbol: SymbolId,
    /// The type of each argument.
    pub types: Vec<TypeId>,
}

/// A resolved domain: vocabulary, types, operators, derived predicates and
/// its NID rules.
#[derive(Clone, Debug)]
pub struct Domain {
    /// The syntax tree it was resolved from.
    pub ast: ast::Domain,
    /// The vocabulary: the domain's predicates (primitive or derived), one
    /// unary primitive predicate per type, per constant used in a schema
    /// (`is-<c>`, true of the constant only) and, where the rules need one,
    /// `object`; the rules' auxiliary derived predicates; the actions.
    pub vocab: Vocabulary,
    /// The type hierarchy.
    pub types: Types,
    /// The domain's constants with their types.
    pub constants: Vec<(ObjectId, TypeId)>,
    /// The guard predicate of each constant used in a schema.
    pub constant_guards: Vec<(ObjectId, SymbolId)>,
    /// `object(o)`, true of every object, if the rules need it.
    pub object_predicate: Option<SymbolId>,
    /// How the actions are named.
    pub mode: ActionMode,
    /// The action symbols.
    pub actions: Vec<ActionSig>,
    /// The operators.
    pub operators: Vec<Operator>,
    /// The domain's derived predicates.
    pub derived: Vec<DerivedDef>,
    /// The derived predicates (indices into `derived`) in strata: each
    /// stratum reads negated only derived predicates of earlier strata.
    pub strata: Vec<Vec<usize>>,
    /// Notes on things that are legal but probably not meant (an operator
    /// without an action literal never applies, …).
    pub warnings: Vec<String>,
    /// The exact NID rules, or why there are none.
    pub rules: Result<RuleSet, PddlError>,
}

/// What a predicate name stands for.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum PredKind {
    /// A predicate of the state.
    Primitive,
    /// A derived predicate.
    Derived,
    /// An action (predicate).
    Action,
}

/// Why a PDDL predicate or action name is refused. Its symbol must be a
/// relkin symbol name, a native identifier ([`is_identifier`]). PDDL also
/// allows `--` and a final `-` (`on--table`, `at-`); such a name is refused
/// with this located error rather than renamed: a renamed predicate would
/// make the learned rules, the traces (which name predicates as the domain
/// does) and the PPDDL export disagree with the domain file without a word.
const NAME_RULE: &str = "symbol names are a letter, then letters, digits and `_`, with a single \
                         `-` only between them; PDDL's `--` and final `-` are not supported";

/// A symbol name made from `base` that is valid and not yet declared (for
/// the predicates relkin makes from type and constant names, which may be
/// any PDDL name): a character other than a letter, digit, `_` or `-`, and
/// a `-` not followed by one of those (`--`, a final `-`), become `_`,
/// and `p-` goes before a name that does not start with a letter.
pub(crate) fn fresh_name(vocab: &Vocabulary, base: &str) -> String {
    let chars: Vec<char> = base.chars().collect();
    let name_char = |c: &char| c.is_ascii_alphanumeric() || *c == '_';
    let mut b: String = (0..chars.len())
        .map(|i| match chars[i] {
            '-' if chars.get(i + 1).is_some_and(name_char) => '-',
            c if name_char(&c) => c,
            _ => '_',
        })
        .collect();
    if !b.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
        b.insert_str(0, "p-");
    }
    if vocab.lookup(&b).is_none() {
        return b;
    }
    (2..)
        .map(|i| format!("{b}-{i}"))
        .find(|n| vocab.lookup(n).is_none())
        .expect("a free name")
}

fn invalid(at: ast::At, token: &str, message: impl Into<String>) -> PddlError {
    PddlError::invalid(at.0, token, message)
}

fn build_types(d: &ast::Domain) -> Result<Types, PddlError> {
    let mut names = vec![OBJECT.to_string()];
    let mut parent_name: Vec<Option<(String, ast::At)>> = vec![None];
    for t in &d.types {
        if t.name == OBJECT {
            if t.ty != OBJECT {
                return Err(invalid(t.at, &t.name, "`object` is the root type"));
            }
            continue;
        }
        match names.iter().position(|n| *n == t.name) {
            Some(i) => {
                let p = &parent_name[i];
                if p.as_ref().is_some_and(|(n, _)| *n != t.ty) {
                    return Err(invalid(
                        t.at,
                        &t.name,
                        format!("type `{}` is declared with two parent types", t.name),
                    ));
                }
                parent_name[i] = Some((t.ty.clone(), t.at));
            }
            None => {
                names.push(t.name.clone());
                parent_name.push(Some((t.ty.clone(), t.at)));
            }
        }
    }
    // Parents that are not declared themselves are types below `object`.
    let mut i = 1;
    while i < names.len() {
        if let Some((p, at)) = parent_name[i].clone()
            && !names.contains(&p)
        {
            names.push(p);
            parent_name.push(Some((OBJECT.to_string(), at)));
        }
        i += 1;
    }
    let parent: Vec<Option<TypeId>> = parent_name
        .iter()
        .map(|p| {
            p.as_ref()
                .map(|(n, _)| TypeId(names.iter().position(|x| x == n).expect("declared") as u32))
        })
        .collect();
    let types = Types {
        predicate: vec![None; names.len()],
        names,
        parent,
    };
    for (i, p) in parent_name.iter().enumerate().skip(1) {
        // A cycle never reaches `object`.
        let mut seen = 0;
        let mut x = Some(TypeId(i as u32));
        while let Some(y) = x {
            seen += 1;
            if seen > types.names.len() {
                let at = p.as_ref().map_or(ast::At::default(), |(_, a)| *a);
                return Err(invalid(
                    at,
                    &types.names[i],
                    format!(
                        "the type hierarchy has a cycle through `{}`",
                        types.names[i]
                    ),
                ));
            }
            x = types.parent[y.index()];
        }
    }
    Ok(types)
}

/// The conjuncts of a precondition's top-level `and` (flattened).
fn conjuncts(f: &Formula) -> Vec<&Formula> {
    match f {
        Formula::And(xs, _) => xs.iter().flat_map(conjuncts).collect(),
        _ => vec![f],
    }
}

/// Split `<a>__r<i>` / `<a>__default` into `(a, is_default)`.
fn export_name(name: &str) -> Option<(&str, bool)> {
    let (base, tail) = name.rsplit_once("__")?;
    if base.is_empty() {
        return None;
    }
    if tail == "default" {
        return Some((base, true));
    }
    let digits = tail.strip_prefix('r')?;
    (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())).then_some((base, false))
}

impl Domain {
    /// Read and resolve a domain file.
    pub fn load(path: &Path) -> Result<Domain, LoadError> {
        let text = read_file(path)?;
        Domain::from_text(&text).map_err(|e| LoadError::Pddl(e.in_file(Some(path))))
    }

    /// Read and resolve a domain from its text.
    pub fn from_text(text: &str) -> Result<Domain, PddlError> {
        Domain::resolve(parse_domain(text)?)
    }

    /// Resolve a parsed domain and translate it into rules.
    pub fn resolve(d: ast::Domain) -> Result<Domain, PddlError> {
        let types = build_types(&d)?;
        let mut vocab = Vocabulary::new();
        let mut preds: BTreeMap<String, PredKind> = BTreeMap::new();
        let action_preds: Vec<&str> = d
            .action_predicates
            .iter()
            .flatten()
            .map(|(n, _)| n.as_str())
            .collect();
        if let Some(list) = &d.action_predicates {
            for (n, at) in list {
                if !d.predicates.iter().any(|p| p.name == *n) {
                    return Err(invalid(
                        *at,
                        n,
                        format!("action predicate `{n}` is not declared in `:predicates`"),
                    ));
                }
            }
        }
        let derived_names: Vec<&str> = d.derived.iter().map(|x| x.name.as_str()).collect();
        let mut action_sigs: Vec<ActionSig> = Vec::new();
        for p in &d.predicates {
            if !is_identifier(&p.name) {
                return Err(PddlError::unsupported(
                    p.at.0,
                    &p.name,
                    &format!("predicate name `{}`", p.name),
                    NAME_RULE,
                ));
            }
            if preds.contains_key(&p.name) {
                return Err(invalid(
                    p.at,
                    &p.name,
                    format!("predicate `{}` is declared twice", p.name),
                ));
            }
            let (kind, pk) = if action_preds.contains(&p.name.as_str()) {
                (SymbolKind::Action, PredKind::Action)
            } else if derived_names.contains(&p.name.as_str()) {
                (SymbolKind::Derived, PredKind::Derived)
            } else {
                (SymbolKind::Primitive, PredKind::Primitive)
            };
            let arity = p.params.len() as u32;
            let sym = vocab
                .declare(&p.name, arity, kind, Range::Binary)
                .map_err(|e| invalid(p.at, &p.name, e.to_string()))?;
            preds.insert(p.name.clone(), pk);
            if pk == PredKind::Action {
                action_sigs.push(ActionSig {
                    symbol: sym,
                    types: type_ids(&types, &p.params)?,
                });
            }
        }
        for x in &d.derived {
            if !preds.contains_key(&x.name) {
                return Err(invalid(
                    x.at,
                    &x.name,
                    format!(
                        "derived predicate `{}` is not declared in `:predicates`",
                        x.name
                    ),
                ));
            }
        }
        let mut types = types;
        for i in 1..types.names.len() {
            let base = types.names[i].clone();
            let name = fresh_name(&vocab, &base);
            let sym = vocab
                .declare(&name, 1, SymbolKind::Primitive, Range::Binary)
                .expect("fresh name");
            types.predicate[i] = Some(sym);
        }
        let mut objects: BTreeMap<String, ObjectId> = BTreeMap::new();
        let mut constants = Vec::new();
        for c in &d.constants {
            let ty = types
                .lookup(&c.ty)
                .ok_or_else(|| invalid(c.at, &c.ty, format!("unknown type `{}`", c.ty)))?;
            if objects.contains_key(&c.name) {
                return Err(invalid(
                    c.at,
                    &c.name,
                    format!("constant `{}` is declared twice", c.name),
                ));
            }
            let o = vocab.intern_object(&c.name);
            objects.insert(c.name.clone(), o);
            constants.push((o, ty));
        }
        let mode = if d.action_predicates.is_some() {
            ActionMode::ActionPredicates
        } else if !d.actions.is_empty() && d.actions.iter().all(|a| export_name(&a.name).is_some())
        {
            ActionMode::RelkinExport
        } else {
            ActionMode::Operators
        };
        let mut warnings = d.notes.clone();
        // Action symbols of the other two modes.
        let mut export_arity: BTreeMap<String, usize> = BTreeMap::new();
        if mode != ActionMode::ActionPredicates {
            for a in &d.actions {
                let (name, arity) = match mode {
                    ActionMode::RelkinExport => {
                        let (base, is_default) = export_name(&a.name).expect("export name");
                        if !is_default {
                            continue;
                        }
                        (base.to_string(), a.params.len())
                    }
                    _ => (a.name.clone(), a.params.len()),
                };
                if !is_identifier(&name) {
                    return Err(PddlError::unsupported(
                        a.at.0,
                        &a.name,
                        &format!("action name `{name}`"),
                        NAME_RULE,
                    ));
                }
                if preds.contains_key(&name) {
                    return Err(invalid(
                        a.at,
                        &a.name,
                        format!("action `{name}` has the name of a predicate"),
                    ));
                }
                let sym = vocab
                    .declare(&name, arity as u32, SymbolKind::Action, Range::Binary)
                    .map_err(|e| invalid(a.at, &a.name, e.to_string()))?;
                preds.insert(name.clone(), PredKind::Action);
                action_sigs.push(ActionSig {
                    symbol: sym,
                    types: type_ids(&types, &a.params[..arity])?,
                });
                export_arity.insert(name, arity);
            }
        }
        let mut operators = Vec::new();
        for a in &d.actions {
            let mut r = Resolver::new(&mut vocab, &types, &preds, &objects);
            let params = r.bind(&a.params)?;
            let mut pre_parts: Vec<&Formula> =
                a.precondition.as_ref().map(conjuncts).unwrap_or_default();
            let (action, action_args) = match mode {
                ActionMode::Operators => {
                    let sym = r.vocab.lookup(&a.name).expect("declared");
                    (
                        sym,
                        params.iter().map(|&i| RTerm::Var(i)).collect::<Vec<_>>(),
                    )
                }
                ActionMode::RelkinExport => {
                    let (base, is_default) = export_name(&a.name).expect("export name");
                    if is_default {
                        // The default rule: changes nothing.
                        continue;
                    }
                    let Some(&k) = export_arity.get(base) else {
                        return Err(invalid(
                            a.at,
                            &a.name,
                            format!(
                                "`{}` has no `{base}__default` that gives the action's arguments",
                                a.name
                            ),
                        ));
                    };
                    if a.params.len() < k {
                        return Err(invalid(
                            a.at,
                            &a.name,
                            format!("`{}` has fewer parameters than `{base}__default`", a.name),
                        ));
                    }
                    let sym = r.vocab.lookup(base).expect("declared");
                    (sym, params[..k].iter().map(|&i| RTerm::Var(i)).collect())
                }
                ActionMode::ActionPredicates => {
                    let lits: Vec<usize> = pre_parts
                        .iter()
                        .enumerate()
                        .filter(|(_, f)| matches!(f, Formula::Atom(x) if preds.get(&x.pred) == Some(&PredKind::Action)))
                        .map(|(i, _)| i)
                        .collect();
                    match lits.as_slice() {
                        [] => {
                            warnings.push(format!(
                                "operator `{}` has no action literal in its precondition: it never applies",
                                a.name
                            ));
                            continue;
                        }
                        [i] => {
                            let Formula::Atom(x) = pre_parts.remove(*i) else {
                                unreachable!()
                            };
                            let (ra, _) = r.atom(x)?;
                            (ra.symbol, ra.args.into_vec())
                        }
                        [_, j, ..] => {
                            let Formula::Atom(x) = pre_parts[*j] else {
                                unreachable!()
                            };
                            return Err(PddlError::unsupported(
                                x.at.0,
                                &x.pred,
                                "two action literals in one operator",
                                "",
                            ));
                        }
                    }
                }
            };
            let pre = Cond::And(
                pre_parts
                    .into_iter()
                    .map(|f| r.cond(f))
                    .collect::<Result<_, _>>()?,
            );
            let eff = match &a.effect {
                Some(e) => r.eff(e)?,
                None => Eff::And(Vec::new()),
            };
            operators.push(Operator {
                name: a.name.clone(),
                pos: a.at.0,
                vars: r.vars,
                params: params.len(),
                action,
                action_args,
                pre,
                eff,
            });
        }
        let mut derived = Vec::new();
        for x in &d.derived {
            let sym = vocab.lookup(&x.name).expect("declared");
            let decl = d
                .predicates
                .iter()
                .find(|p| p.name == x.name)
                .expect("declared");
            if decl.params.len() != x.args.len() {
                return Err(invalid(
                    x.at,
                    &x.name,
                    format!(
                        "`{}` takes {} arguments, its definition has {}",
                        x.name,
                        decl.params.len(),
                        x.args.len()
                    ),
                ));
            }
            let head: Vec<TypedName> = x
                .args
                .iter()
                .zip(&decl.params)
                .map(|(n, p)| TypedName {
                    name: n.clone(),
                    ty: p.ty.clone(),
                    at: x.at,
                })
                .collect();
            let mut r = Resolver::new(&mut vocab, &types, &preds, &objects);
            r.bind(&head)?;
            let body = r.cond(&x.body)?;
            derived.push(DerivedDef {
                symbol: sym,
                pos: x.at.0,
                vars: r.vars,
                body,
            });
        }
        let strata = stratify(&derived, &vocab)?;
        let mut dom = Domain {
            ast: d,
            vocab,
            types,
            constants,
            constant_guards: Vec::new(),
            object_predicate: None,
            mode,
            actions: action_sigs,
            operators,
            derived,
            strata,
            warnings,
            rules: Ok(RuleSet::default()),
        };
        dom.declare_constant_guards();
        crate::translate::translate_domain(&mut dom);
        Ok(dom)
    }

    /// Declare `is-<c>` for every constant that a schema or definition uses.
    fn declare_constant_guards(&mut self) {
        let mut used: Vec<ObjectId> = Vec::new();
        let mut note = |a: &RAtom| {
            for t in &a.args {
                if let RTerm::Obj(o) = t
                    && !used.contains(o)
                {
                    used.push(*o);
                }
            }
        };
        for op in &self.operators {
            for t in &op.action_args {
                if let RTerm::Obj(o) = t {
                    note(&RAtom {
                        symbol: op.action,
                        args: [RTerm::Obj(*o)].into_iter().collect(),
                    });
                }
            }
            op.pre.for_each_atom(&mut note);
            op.eff.for_each_atom(&mut note);
        }
        for d in &self.derived {
            d.body.for_each_atom(&mut note);
        }
        used.sort();
        for o in used {
            self.guard_constant(o);
        }
    }

    /// Declare the guard `is-<c>` of constant `o` (if it has none yet).
    fn guard_constant(&mut self, o: ObjectId) {
        if self.constant_guards.iter().any(|&(c, _)| c == o) {
            return;
        }
        let name = fresh_name(&self.vocab, &format!("is-{}", self.vocab.object_name(o)));
        let sym = self
            .vocab
            .declare(&name, 1, SymbolKind::Primitive, Range::Binary)
            .expect("fresh name");
        self.constant_guards.push((o, sym));
    }

    /// Give every constant of the domain a guard `is-<c>`, also those no
    /// schema uses (declared at load: only the used ones), so that rules
    /// learned over the domain can name any constant through a deictic
    /// variable `Y` with `is-<c>(Y)` (AMLGym's input domains have empty
    /// schemas). States resolved afterwards hold the new guard facts.
    pub fn guard_all_constants(&mut self) {
        let all: Vec<ObjectId> = self.constants.iter().map(|&(o, _)| o).collect();
        for o in all {
            self.guard_constant(o);
        }
    }

    /// The domain's name.
    pub fn name(&self) -> &str {
        &self.ast.name
    }

    /// The exact rules, or why there are none.
    pub fn rules(&self) -> Result<&RuleSet, &PddlError> {
        self.rules.as_ref()
    }

    /// The action signature of an action symbol.
    pub fn action_sig(&self, symbol: SymbolId) -> Option<&ActionSig> {
        self.actions.iter().find(|a| a.symbol == symbol)
    }

    /// The type of a constant, if `o` is one.
    pub fn constant_type(&self, o: ObjectId) -> Option<TypeId> {
        self.constants.iter().find(|c| c.0 == o).map(|c| c.1)
    }
}

/// Order the derived predicates in strata (negation only reads lower strata).
fn stratify(derived: &[DerivedDef], vocab: &Vocabulary) -> Result<Vec<Vec<usize>>, PddlError> {
    let idx = |s: SymbolId| derived.iter().position(|d| d.symbol == s);
    let mut stratum = vec![0usize; derived.len()];
    let bound = derived.len();
    loop {
        let mut changed = false;
        for (i, d) in derived.iter().enumerate() {
            let mut atoms = Vec::new();
            d.body.atoms_with_polarity(true, &mut atoms);
            for (a, positive) in atoms {
                let Some(j) = idx(a.symbol) else { continue };
                let need = stratum[j] + usize::from(!positive);
                if stratum[i] < need {
                    stratum[i] = need;
                    changed = true;
                    if need > bound {
                        return Err(PddlError::invalid(
                            d.pos,
                            &vocab.symbol(d.symbol).name,
                            format!(
                                "derived predicates are not stratifiable: `{}` depends on itself through a negation or a `forall`",
                                vocab.symbol(d.symbol).name
                            ),
                        ));
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    let max = stratum.iter().copied().max().unwrap_or(0);
    let mut out = vec![Vec::new(); if derived.is_empty() { 0 } else { max + 1 }];
    for (i, s) in stratum.iter().enumerate() {
        out[*s].push(i);
    }
    out.retain(|s| !s.is_empty());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        Domain::from_text(text).unwrap_err().to_string()
    }

    #[test]
    fn names_are_checked_against_their_declarations_with_positions() {
        let pre = |p: &str| {
            format!(
                "(define (domain d) (:requirements :typing) (:types b)\n (:predicates (p ?x - b) (q))\n (:action a :parameters (?x - b) :precondition {p} :effect (q)))"
            )
        };
        assert_eq!(err(&pre("(r ?x)")), "3:48: undeclared predicate `r`");
        assert_eq!(err(&pre("(p ?x ?x)")), "3:48: `p` takes 1 argument, got 2");
        assert_eq!(err(&pre("(p ?y)")), "3:48: unknown variable `?y`");
        assert_eq!(err(&pre("(p c)")), "3:48: unknown object or constant `c`");
        assert!(err(&pre("(exists (?y - z) (p ?y))")).contains("unknown type `z`"));
        let e = err("(define (domain d) (:types a - b b - a) (:predicates (p)))");
        assert!(e.contains("cycle"), "{e}");
        let e = err("(define (domain d) ; (:actions go)\n (:predicates (p)))");
        assert_eq!(
            e,
            "1:32: action predicate `go` is not declared in `:predicates`"
        );
        let e = err(
            "(define (domain d) (:predicates (p) (q))\n (:derived (q) (p))\n (:action a :parameters () :effect (q)))",
        );
        assert_eq!(e, "3:36: derived predicate `q` in an effect");
    }

    #[test]
    fn types_become_predicates_and_the_action_modes_are_told_apart() {
        let d = Domain::from_text(
            "(define (domain d) (:types car truck - vehicle)
               (:predicates (at ?v - vehicle) (vehicle))
               (:action go :parameters (?v - car) :effect (at ?v)))",
        )
        .unwrap();
        assert_eq!(d.mode, ActionMode::Operators);
        // `vehicle` is also a predicate: the type's predicate is renamed.
        let t = d.types.lookup("vehicle").unwrap();
        let sym = d.types.predicate[t.index()].unwrap();
        assert_eq!(d.vocab.symbol(sym).name, "vehicle-2");
        assert!(d.types.is_subtype(d.types.lookup("car").unwrap(), t));
        let go = d.vocab.lookup("go").unwrap();
        assert_eq!(d.vocab.symbol(go).kind, SymbolKind::Action);
        let e = Domain::from_text(
            "(define (domain relkin) (:predicates (p ?a))
               (:action grab__r0 :parameters (?x0 ?x1) :precondition (p ?x1) :effect (not (p ?x1)))
               (:action grab__default :parameters (?x0) :effect (and)))",
        )
        .unwrap();
        assert_eq!(e.mode, ActionMode::RelkinExport);
        assert_eq!(e.operators.len(), 1);
        assert_eq!(e.operators[0].action_args.len(), 1);
    }

    /// PDDL allows `--` and a final `-` in names, relkin's symbols do not
    /// (they must print natively): a predicate or action so named is
    /// refused with a located error; a type or constant so named gets a
    /// predicate whose name is made valid.
    #[test]
    fn pddl_names_that_are_not_identifiers() {
        for (decl, name) in [("(on--table ?x)", "on--table"), ("(at- ?x)", "at-")] {
            let e = err(&format!("(define (domain d)\n (:predicates {decl}))"));
            assert!(
                e.starts_with("2:15: unsupported: predicate name")
                    && e.contains(name)
                    && e.contains("`--`"),
                "{e}"
            );
        }
        let e =
            err("(define (domain d) (:predicates (p))\n (:action go- :parameters () :effect (p)))");
        assert!(e.starts_with("2:2: unsupported: action name `go-`"), "{e}");
        let d = Domain::from_text(
            "(define (domain d) (:types big--box crate-) (:constants c- - crate-)
               (:predicates (in ?b - big--box ?c - crate-))
               (:action put :parameters (?b - big--box) :precondition (in ?b c-) :effect (not (in ?b c-))))",
        )
        .unwrap();
        let mut names: Vec<&str> = (0..d.vocab.num_symbols())
            .map(|i| d.vocab.symbol(SymbolId::from(i)).name.as_str())
            .collect();
        names.sort();
        assert_eq!(names, ["big_-box", "crate_", "in", "is-c_", "put"]);
        assert!(names.iter().all(|n| is_identifier(n)));
    }
}
