//! PDDL/PPDDL files on the command line: `relkin check D.pddl`,
//! `relkin check --domain D.pddl P.pddl …`, `relkin convert D.pddl -o
//! rules.rk` (the domain's exact rules) and `relkin gen --domain D.pddl
//! --problem P.pddl` (transitions from the exact simulator).

use super::{CliError, CliResult};
use relkin::engine::io::{self, DataLayout, Syntax, write_atomic};
use relkin::engine::{SymbolKind, Vocabulary};
use relkin::pddl::explore::{self, GenConfig, Policy};
use relkin::pddl::{Domain, Instance, LoadError};
use std::path::{Path, PathBuf};

/// Is this a PDDL file: a `.pddl` name, or text that starts with `(define`?
pub fn is_pddl(path: &Path) -> bool {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pddl"))
    {
        return true;
    }
    let Ok(text) = std::fs::read_to_string(path) else {
        return false;
    };
    let code = text
        .lines()
        .map(|l| l.split(';').next().unwrap_or("").trim())
        .find(|l| !l.is_empty());
    code.is_some_and(|l| l.to_ascii_lowercase().starts_with("(define"))
}

/// A PDDL load error as a CLI error: bad input exits 2, an unreadable file 1.
pub(crate) fn load_error(e: LoadError) -> CliError {
    match e {
        LoadError::Pddl(p) => CliError::input(p),
        io @ LoadError::Io { .. } => CliError::other(io),
    }
}

/// Load a domain; its rules must have been translated.
fn domain_with_rules(path: &Path) -> Result<Domain, CliError> {
    let d = Domain::load(path).map_err(load_error)?;
    for w in &d.warnings {
        eprintln!("relkin: warning: {}: {w}", path.display());
    }
    if let Err(e) = &d.rules {
        return Err(CliError::input(e.clone().in_file(Some(path))));
    }
    Ok(d)
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

fn domain_summary(d: &Domain) -> String {
    let rules = d.rules.as_ref().map_or(0, |r| r.rules.len());
    let derived = d
        .vocab
        .symbols()
        .filter(|(_, s)| s.kind == SymbolKind::Derived)
        .count();
    format!(
        "domain {}: {}, {}, {} ({}), {}, {}, ok",
        d.name(),
        plural(d.types.names.len() - 1, "type", "types"),
        plural(d.ast.predicates.len(), "predicate", "predicates"),
        plural(d.actions.len(), "action", "actions"),
        plural(d.operators.len(), "operator", "operators"),
        plural(rules, "exact rule", "exact rules"),
        plural(derived, "derived predicate", "derived predicates"),
    )
}

fn looks_like_problem(path: &Path) -> bool {
    std::fs::read_to_string(path).is_ok_and(|t| relkin::pddl::parse::parse_problem(&t).is_ok())
}

/// `relkin check` of PDDL files: domains on their own, or problems against
/// `domain`.
pub fn check(domain: Option<&Path>, files: &[PathBuf]) -> CliResult {
    let mut last = None;
    let mut report = |r: Result<String, CliError>, f: &Path| match r {
        Ok(s) => println!("{}: {s}", f.display()),
        Err(e) => {
            if let Some(prev) = last.replace(e) {
                eprintln!("relkin: {prev}");
            }
        }
    };
    match domain {
        Some(dp) => {
            let mut d = domain_with_rules(dp)?;
            println!("{}: {}", dp.display(), domain_summary(&d));
            for f in files {
                let r = Instance::load(&mut d, f).map_err(load_error).map(|i| {
                    let goal = match (&i.goal.formula, &i.goal.literals) {
                        (None, _) => "no goal".to_string(),
                        (Some(_), Some(l)) => {
                            format!("goal of {}", plural(l.len(), "literal", "literals"))
                        }
                        (Some(_), None) => "goal formula (not a conjunction of literals)".into(),
                    };
                    format!(
                        "problem {}: {}, {}, {goal}, ok",
                        i.name,
                        plural(i.objects.len(), "object", "objects"),
                        plural(i.init.atoms().len(), "initial fact", "initial facts"),
                    )
                });
                report(r, f);
            }
        }
        None => {
            for f in files {
                let r = if looks_like_problem(f) {
                    Err(CliError::input(format!(
                        "{}: a PDDL problem: check it against its domain with --domain D.pddl",
                        f.display()
                    )))
                } else {
                    domain_with_rules(f).map(|d| domain_summary(&d))
                };
                report(r, f);
            }
        }
    }
    match last {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// A copy of `vocab` whose objects are named `10, 11, …` (libPRADA's
/// objects are integers ≥ 10), and the renaming as `number name` lines.
fn numbered(vocab: &Vocabulary) -> (Vocabulary, String) {
    let mut v = Vocabulary::new();
    for (_, s) in vocab.symbols() {
        v.add(s.clone()).expect("the same symbols");
    }
    let mut map = String::new();
    for i in 0..vocab.num_objects() {
        let name = (10 + i).to_string();
        v.intern_object(&name);
        let o = relkin::engine::ObjectId::from(i);
        map.push_str(&format!("{name} {}\n", vocab.object_name(o)));
    }
    (v, map)
}

fn write(path: &Path, text: &str) -> CliResult {
    write_atomic(path, text.as_bytes())
        .map_err(|e| CliError::other(format!("{}: cannot write: {e}", path.display())))
}

fn symbols_out(vocab: &Vocabulary, path: Option<&Path>, syntax: Syntax) -> CliResult {
    if let Some(p) = path {
        let text = io::write_symbols(vocab, syntax)
            .map_err(|e| CliError::input(format!("cannot write the symbols as {syntax}: {e}")))?;
        write(p, &text)?;
    }
    Ok(())
}

/// `relkin convert D.pddl -o rules`: write the domain's exact rules.
pub fn convert(input: &Path, output: &Path, to: Syntax, symbols: Option<&Path>) -> CliResult {
    let d = domain_with_rules(input)?;
    let rules = d.rules.as_ref().expect("checked");
    let text = relkin::rules::io::write_rules(&d.vocab, rules, to).map_err(|e| {
        CliError::input(format!(
            "{}: cannot write the rules as {to}: {e}",
            input.display()
        ))
    })?;
    write(output, &text)?;
    symbols_out(&d.vocab, symbols, to)?;
    println!(
        "{}: {} -> {to} (rules)",
        output.display(),
        domain_summary(&d)
    );
    Ok(())
}

/// `relkin convert P.pddl --domain D.pddl -o state`: write a problem's
/// initial state (for libPRADA with objects numbered from 10, the renaming
/// in `<output>.objects`).
pub fn convert_problem(
    domain: &Path,
    input: &Path,
    output: &Path,
    to: Syntax,
    symbols: Option<&Path>,
) -> CliResult {
    let mut d = Domain::load(domain).map_err(load_error)?;
    let inst = Instance::load(&mut d, input).map_err(load_error)?;
    let (vocab, map) = vocab_for(&d.vocab, to);
    let text = io::write_state(&vocab, &inst.init.facts(), to)
        .map_err(|e| CliError::input(format!("cannot write as {to}: {e}")))?;
    write(output, &text)?;
    write_map(output, map)?;
    symbols_out(&vocab, symbols, to)?;
    println!(
        "{}: initial state of problem {} ({}) -> {to} (state)",
        output.display(),
        inst.name,
        plural(inst.init.atoms().len(), "fact", "facts")
    );
    Ok(())
}

/// The vocabulary to write in `syntax` (objects numbered for libPRADA) and
/// the renaming.
fn vocab_for(v: &Vocabulary, syntax: Syntax) -> (Vocabulary, Option<String>) {
    match syntax {
        Syntax::Native => (v.clone(), None),
        Syntax::LibPrada => {
            let (v, m) = numbered(v);
            (v, Some(m))
        }
    }
}

fn write_map(output: &Path, map: Option<String>) -> CliResult {
    if let Some(m) = map {
        write(&PathBuf::from(format!("{}.objects", output.display())), &m)?;
    }
    Ok(())
}

/// The PDDL options of `relkin gen`.
pub struct GenOptions<'a> {
    /// The domain.
    pub domain: &'a Path,
    /// The problem.
    pub problem: &'a Path,
    /// What to generate.
    pub config: GenConfig,
    /// Output file.
    pub output: &'a Path,
    /// Output syntax.
    pub syntax: Syntax,
    /// Where to write the symbols (optional).
    pub symbols: Option<&'a Path>,
}

/// `relkin gen --domain D.pddl --problem P.pddl`: transitions of the exact
/// simulator.
pub fn gen_transitions(o: &GenOptions<'_>) -> CliResult {
    let mut d = Domain::load(o.domain).map_err(load_error)?;
    let inst = Instance::load(&mut d, o.problem).map_err(load_error)?;
    let (ts, rep) = explore::generate(&d, &inst, &o.config)
        .map_err(|e| CliError::input(format!("{}: {e}", o.problem.display())))?;
    let set = explore::to_experiences(&d, &ts)
        .map_err(|e| CliError::input(format!("{}: {e}", o.domain.display())))?;
    let (vocab, map) = vocab_for(&d.vocab, o.syntax);
    let text = io::write_experiences(&vocab, &set, o.syntax, DataLayout::SasSas)
        .map_err(|e| CliError::input(format!("cannot write as {}: {e}", o.syntax)))?;
    write(o.output, &text)?;
    write_map(o.output, map)?;
    symbols_out(&vocab, o.symbols, o.syntax)?;
    let policy = match o.config.policy {
        Policy::Random => "random",
        Policy::Applicable => "applicable",
    };
    println!(
        "{} transitions ({} no-ops; {} episodes, {} reached the goal; policy {policy}, seed {}) of {} written to {}{}",
        rep.transitions,
        rep.no_ops,
        rep.episodes,
        rep.goals,
        o.config.seed,
        inst.name,
        o.output.display(),
        if rep.stuck {
            " (stopped early: nothing applies in the initial state)"
        } else {
            ""
        }
    );
    Ok(())
}
