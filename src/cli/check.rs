//! `relkin check`: parse and validate symbols, state, transition, rules and
//! goal files, in libPRADA or native syntax, and print one summary line per
//! file. The loading helpers here are shared with `relkin convert`.

use super::{CliError, CliResult};
use relkin::engine::io::{
    self, DataFile, DataLayout, FileKind, Goal, Syntax, detect_kind, detect_syntax, read_text,
};
use relkin::engine::{Fact, SymbolKind, Vocabulary};
use relkin::rules::RuleSet;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// A text syntax on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatArg {
    /// The native `.rk` format.
    Native,
    /// libPRADA's formats.
    Libprada,
}

impl From<FormatArg> for Syntax {
    fn from(f: FormatArg) -> Syntax {
        match f {
            FormatArg::Native => Syntax::Native,
            FormatArg::Libprada => Syntax::LibPrada,
        }
    }
}

/// What a file holds, on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum KindArg {
    /// A symbols file (vocabulary).
    Symbols,
    /// One state.
    State,
    /// Transitions (experiences).
    Transitions,
    /// A rule set.
    Rules,
    /// A goal (the planner's reward file).
    Goal,
}

impl From<KindArg> for FileKind {
    fn from(k: KindArg) -> FileKind {
        match k {
            KindArg::Symbols => FileKind::Symbols,
            KindArg::State => FileKind::State,
            KindArg::Transitions => FileKind::Transitions,
            KindArg::Rules => FileKind::Rules,
            KindArg::Goal => FileKind::Goal,
        }
    }
}

/// Layout of a libPRADA transition file, on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayoutArg {
    /// Blocks `pre / action / post [/ reward]`.
    SasSas,
    /// One trajectory `state / action / state / …`.
    Sasas,
}

impl From<LayoutArg> for DataLayout {
    fn from(l: LayoutArg) -> DataLayout {
        match l {
            LayoutArg::SasSas => DataLayout::SasSas,
            LayoutArg::Sasas => DataLayout::Sasas,
        }
    }
}

/// Arguments of `relkin check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Symbols file for data, state, rules and goal files (default: the
    /// file's own `symbols:` section, else `symbols.dat` or `symbols.rk`
    /// beside the file).
    #[arg(long, value_name = "FILE")]
    pub symbols: Option<PathBuf>,
    /// Syntax of the files (default: `.rk` files and files starting with a
    /// native section header are native, others libPRADA).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// What the files hold (default: detected from their content).
    #[arg(long, value_enum)]
    pub kind: Option<KindArg>,
    /// Layout of libPRADA transition files (default: detected).
    #[arg(long, value_enum)]
    pub layout: Option<LayoutArg>,
    /// A PDDL domain: check the files as problems of it.
    #[arg(long, value_name = "D.pddl")]
    pub domain: Option<PathBuf>,
    /// Files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// A loaded model.
#[allow(clippy::large_enum_variant)]
pub enum Model {
    /// A vocabulary.
    Symbols,
    /// A state (primitive facts).
    State(Vec<Fact>),
    /// Experiences.
    Transitions(DataFile),
    /// A rule set.
    Rules(RuleSet),
    /// A goal.
    Goal(Goal),
    /// A log of the reference learner (not loaded).
    Log,
}

/// A loaded file.
pub struct Loaded {
    /// Its syntax.
    pub syntax: Syntax,
    /// What it holds.
    pub kind: FileKind,
    /// The vocabulary (the file itself, its own symbols section, or the one
    /// it was read against, with the file's objects interned).
    pub vocab: Vocabulary,
    /// Objects in the vocabulary before the file was read.
    pub objects_before: usize,
    /// The model.
    pub model: Model,
}

/// How to load a file.
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadOptions<'a> {
    /// Syntax (detected when `None`).
    pub syntax: Option<Syntax>,
    /// Kind (detected when `None`).
    pub kind: Option<FileKind>,
    /// Symbols file for files that need a vocabulary.
    pub symbols: Option<&'a Path>,
    /// Layout of libPRADA transitions (detected when `None`).
    pub layout: Option<DataLayout>,
}

/// Load any model file.
pub fn load(path: &Path, opts: &LoadOptions<'_>) -> Result<Loaded, CliError> {
    let text = read_text(path).map_err(super::symbols::load_error)?;
    let syntax = opts
        .syntax
        .unwrap_or_else(|| detect_syntax(Some(path), &text));
    let own_symbols = syntax == Syntax::Native && io::native::has_symbols_section(&text);
    let mut vocab = None;
    let kind = match opts.kind {
        Some(k) => k,
        None => {
            let hint = if syntax == Syntax::LibPrada
                && detect_kind(&text, syntax, None) == Some(FileKind::Transitions)
            {
                // A vocabulary tells a multi-line state from transitions.
                let v = super::symbols::vocabulary(opts.symbols, None, &[path]).ok();
                let k = detect_kind(&text, syntax, v.as_ref());
                vocab = v;
                k
            } else {
                detect_kind(&text, syntax, None)
            };
            hint.ok_or_else(|| {
                CliError::input(format!(
                    "{}: cannot tell what this file holds (empty?); pass --kind",
                    path.display()
                ))
            })?
        }
    };
    let with_file = |e: io::ParseError| CliError::input(e.in_file(Some(path)));
    let needs_vocab = |vocab: Option<Vocabulary>| -> Result<Vocabulary, CliError> {
        if own_symbols {
            return Ok(Vocabulary::new());
        }
        match vocab {
            Some(v) => Ok(v),
            None => super::symbols::vocabulary(opts.symbols, None, &[path]),
        }
    };
    let (vocab, model) = match kind {
        FileKind::Log => (Vocabulary::new(), Model::Log),
        FileKind::Symbols => (
            io::read_symbols(&text, syntax, Some(path)).map_err(with_file)?,
            Model::Symbols,
        ),
        FileKind::State => {
            let mut v = needs_vocab(vocab)?;
            let before = v.num_objects();
            let s = io::read_state(&text, syntax, &mut v, Some(path)).map_err(with_file)?;
            return Ok(Loaded {
                syntax,
                kind,
                objects_before: before,
                vocab: v,
                model: Model::State(s),
            });
        }
        FileKind::Transitions => {
            let mut v = needs_vocab(vocab)?;
            let before = v.num_objects();
            let d = io::read_experiences(&text, syntax, &mut v, opts.layout, Some(path))
                .map_err(with_file)?;
            return Ok(Loaded {
                syntax,
                kind,
                objects_before: before,
                vocab: v,
                model: Model::Transitions(d),
            });
        }
        FileKind::Rules => {
            let mut v = needs_vocab(vocab)?;
            let before = v.num_objects();
            let r = relkin::rules::io::read_rules(&text, syntax, &mut v, Some(path))
                .map_err(with_file)?;
            return Ok(Loaded {
                syntax,
                kind,
                objects_before: before,
                vocab: v,
                model: Model::Rules(r),
            });
        }
        FileKind::Goal => {
            let mut v = needs_vocab(vocab)?;
            let before = v.num_objects();
            let g = io::read_goal(&text, syntax, &mut v, Some(path)).map_err(with_file)?;
            return Ok(Loaded {
                syntax,
                kind,
                objects_before: before,
                vocab: v,
                model: Model::Goal(g),
            });
        }
    };
    Ok(Loaded {
        syntax,
        kind,
        objects_before: 0,
        vocab,
        model,
    })
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// A one-line summary of a loaded file (without the path).
pub fn summary(l: &Loaded) -> String {
    let v = &l.vocab;
    let objects = v.num_objects().saturating_sub(l.objects_before);
    match &l.model {
        Model::Log => "a log of the reference learner, not a model file: skipped".into(),
        Model::Symbols => {
            let count = |k: SymbolKind| v.symbols().filter(|(_, s)| s.kind == k).count();
            let mut s = format!(
                "{} ({}, {} primitive, {} derived)",
                plural(v.num_symbols(), "symbol", "symbols"),
                plural(count(SymbolKind::Action), "action", "actions"),
                count(SymbolKind::Primitive),
                count(SymbolKind::Derived)
            );
            if v.num_objects() > 0 {
                s.push_str(&format!(
                    ", {}",
                    plural(v.num_objects(), "object", "objects")
                ));
            }
            s + ", ok"
        }
        Model::State(facts) => {
            let mut objs = BTreeSet::new();
            for f in facts {
                objs.extend(f.atom.args.iter().copied());
            }
            format!(
                "state of {}, {}, ok",
                plural(facts.len(), "primitive fact", "primitive facts"),
                plural(objs.len(), "object", "objects")
            )
        }
        Model::Transitions(d) => {
            let actions: BTreeSet<_> = d.experiences.iter().map(|e| e.action.symbol).collect();
            let layout = match (l.syntax, d.layout) {
                (Syntax::LibPrada, DataLayout::Sasas) => ", one SASAS trajectory",
                _ => "",
            };
            format!(
                "{} ({}), {}{layout}, ok",
                plural(d.experiences.len(), "experience", "experiences"),
                plural(actions.len(), "action", "actions"),
                plural(objects, "object", "objects")
            )
        }
        Model::Rules(rs) => {
            let actions: BTreeSet<_> = rs.rules.iter().map(|r| r.action.symbol).collect();
            let mut s = format!(
                "{} ({}) + default rule",
                plural(rs.rules.len(), "rule", "rules"),
                plural(actions.len(), "action", "actions")
            );
            if !rs.action_defaults.is_empty() {
                s.push_str(&format!(
                    " + {}",
                    plural(
                        rs.action_defaults.len(),
                        "per-action default rule",
                        "per-action default rules"
                    )
                ));
            }
            s + ", ok"
        }
        Model::Goal(g) => match g {
            Goal::Literal(_) => "goal (one literal), ok".into(),
            Goal::All(ls) => format!(
                "goal (conjunction of {}), ok",
                plural(ls.len(), "literal", "literals")
            ),
            Goal::Maximize(f) => format!("goal (maximise `{}`), ok", v.symbol(*f).name),
        },
    }
}

/// Run `relkin check`.
pub fn run(args: &CheckArgs) -> CliResult {
    if args.domain.is_some() || args.files.iter().all(|f| super::pddl::is_pddl(f)) {
        return super::pddl::check(args.domain.as_deref(), &args.files);
    }
    let opts = LoadOptions {
        syntax: args.format.map(Syntax::from),
        kind: args.kind.map(FileKind::from),
        symbols: args.symbols.as_deref(),
        layout: args.layout.map(DataLayout::from),
    };
    let mut last_error = None;
    for f in &args.files {
        match load(f, &opts) {
            Ok(l) => println!("{}: {}", f.display(), summary(&l)),
            Err(e) => {
                if let Some(prev) = last_error.replace(e) {
                    eprintln!("relkin: {prev}");
                }
            }
        }
    }
    match last_error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
