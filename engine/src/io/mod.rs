//! Reading and writing relkin's models as text: libPRADA's formats (symbols,
//! states, SAS_SAS / SASAS transitions, reward files) and the native `.rk`
//! format, plus format detection and atomic file output.
//!
//! The rules crate adds rule files on top of this module (`relkin_rules::io`)
//! and reuses its lexer and literal parsers.
//!
//! Entry points:
//! * [`read_symbols`] / [`write_symbols`] / [`load_symbols`],
//! * [`read_experiences`] / [`write_experiences`] / [`load_experiences`],
//! * [`read_state`] / [`write_state`] / [`load_state`],
//! * [`read_goal`] / [`write_goal`] / [`load_goal`],
//! * [`detect_syntax`], [`detect_kind`], [`libprada::detect_layout`],
//! * [`write_atomic`] for every output file.

pub mod common;
pub mod error;
pub mod lexer;
pub mod libprada;
pub mod native;

pub use common::{DataFile, DataLayout, Goal, experience_sets_equal, vocabularies_equal};
pub use error::{LoadError, ParseError, Pos, WriteError};

use crate::experience::ExperienceSet;
use crate::literal::{Fact, GroundAtom, Literal};
use crate::vocab::{SymbolKind, Vocabulary};
use std::fmt;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// A text syntax.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Syntax {
    /// The native `.rk` format.
    Native,
    /// libPRADA's formats.
    LibPrada,
}

impl Syntax {
    /// The name used on the command line (`native`, `libprada`).
    pub fn name(self) -> &'static str {
        match self {
            Syntax::Native => "native",
            Syntax::LibPrada => "libprada",
        }
    }

    /// The syntax an output file is written in when none is asked for: the
    /// native syntax for a `.rk` name, libPRADA's for any other (what the
    /// command line and the Python package's `save` do).
    ///
    /// ```
    /// use relkin_engine::io::Syntax;
    /// assert_eq!(Syntax::for_output("rules.rk".as_ref()), Syntax::Native);
    /// assert_eq!(Syntax::for_output("rules.dat".as_ref()), Syntax::LibPrada);
    /// ```
    pub fn for_output(path: &Path) -> Syntax {
        if path.extension().is_some_and(|e| e == "rk") {
            Syntax::Native
        } else {
            Syntax::LibPrada
        }
    }
}

impl fmt::Display for Syntax {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Syntax {
    type Err = String;
    fn from_str(s: &str) -> Result<Syntax, String> {
        match s {
            "native" | "rk" => Ok(Syntax::Native),
            "libprada" | "prada" => Ok(Syntax::LibPrada),
            _ => Err(format!(
                "unknown syntax `{s}` (expected native or libprada)"
            )),
        }
    }
}

/// What a file holds.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum FileKind {
    /// A vocabulary (symbols file).
    Symbols,
    /// One state.
    State,
    /// Transitions / experiences.
    Transitions,
    /// A rule set.
    Rules,
    /// A goal (the planner's reward file).
    Goal,
    /// A log of the reference learner (not a model file).
    Log,
}

impl FileKind {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FileKind::Symbols => "symbols",
            FileKind::State => "state",
            FileKind::Transitions => "transitions",
            FileKind::Rules => "rules",
            FileKind::Goal => "goal",
            FileKind::Log => "log",
        }
    }
}

impl FromStr for FileKind {
    type Err = String;
    fn from_str(s: &str) -> Result<FileKind, String> {
        Ok(match s {
            "symbols" => FileKind::Symbols,
            "state" => FileKind::State,
            "transitions" | "data" | "experiences" => FileKind::Transitions,
            "rules" => FileKind::Rules,
            "goal" | "reward" => FileKind::Goal,
            "log" => FileKind::Log,
            _ => return Err(format!("unknown file kind `{s}`")),
        })
    }
}

/// Guess the syntax of a file: `.rk` files are native; otherwise a file whose
/// first statement is a native section header (`symbols:`, `objects:`,
/// `experiences:`, `rules:`, `state:`, `goal…:`) is native; everything else
/// is libPRADA.
pub fn detect_syntax(path: Option<&Path>, text: &str) -> Syntax {
    if path.and_then(Path::extension).is_some_and(|e| e == "rk") {
        return Syntax::Native;
    }
    for (_, line) in lexer::lines(text) {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with('%') {
            continue;
        }
        let word: String = t.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
        let rest = t[word.len()..].trim_start();
        let header = native::SECTIONS.contains(&word.as_str())
            && (rest.starts_with(':') && !rest.starts_with(":-") && !rest.starts_with(":=")
                || (word == "goal" && (rest.starts_with("all") || rest.starts_with("maximize"))));
        return if header {
            Syntax::Native
        } else {
            Syntax::LibPrada
        };
    }
    Syntax::LibPrada
}

const LIBPRADA_KINDS: [&str; 11] = [
    "action",
    "primitive",
    "conjunction",
    "transclosure",
    "count",
    "sum",
    "avg",
    "max",
    "function_change",
    "function_reward",
    "function_difference",
];

/// Guess what a file holds. For native files: the main section (rules, then
/// experiences, state, goal, symbols). For libPRADA files: `ACTION:` blocks or
/// `CONTEXT:`/`OUT:` dumps are rules; `name arity kind range` lines a symbols
/// file; a leading number a reward file; the reference learner's logs are
/// recognised; otherwise one literal line is a state and more are
/// transitions (with `vocab`, a file without action lines is a state).
pub fn detect_kind(text: &str, syntax: Syntax, vocab: Option<&Vocabulary>) -> Option<FileKind> {
    match syntax {
        Syntax::Native => {
            let mut p = native::Parser::new(text, Vocabulary::new()).ok()?;
            let mut found = Vec::new();
            while !p.at_eof() {
                if p.at_section_header() {
                    found.push(p.peek().text.to_string());
                }
                p.bump();
            }
            for (sec, kind) in [
                ("rules", FileKind::Rules),
                ("experiences", FileKind::Transitions),
                ("state", FileKind::State),
                ("goal", FileKind::Goal),
                ("symbols", FileKind::Symbols),
                ("objects", FileKind::Symbols),
            ] {
                if found.iter().any(|f| f == sec) {
                    return Some(kind);
                }
            }
            None
        }
        Syntax::LibPrada => {
            let first = text.lines().map(str::trim).find(|l| !l.is_empty());
            if matches!(first, Some(l) if l.starts_with("# Search Operators") || l.starts_with("--- SYMBOLS ---"))
            {
                return Some(FileKind::Log);
            }
            let mut context = false;
            let mut out = false;
            for l in text.lines() {
                let t = l.trim();
                if t.starts_with("ACTION:") {
                    return Some(FileKind::Rules);
                }
                context |= t.starts_with("CONTEXT:");
                out |= t.starts_with("OUT:");
            }
            if context && out {
                return Some(FileKind::Rules);
            }
            let mut content = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'));
            let first = content.next()?;
            let words: Vec<&str> = first.split_whitespace().collect();
            if words.len() >= 4
                && words[1].bytes().all(|b| b.is_ascii_digit())
                && LIBPRADA_KINDS.contains(&words[2])
            {
                return Some(FileKind::Symbols);
            }
            if lexer::parse_number(first).is_some() {
                return Some(FileKind::Goal);
            }
            if content.clone().next().is_none() {
                return Some(FileKind::State);
            }
            if let Some(v) = vocab {
                let any_action = std::iter::once(first).chain(content).any(|l| {
                    let mut c = lexer::LineCursor::new(l, 0);
                    matches!(libprada::parse_raw_list(&mut c), Ok(r) if r.len() == 1
                        && v.lookup(r[0].name).is_some_and(|s| v.symbol(s).kind == SymbolKind::Action))
                });
                if !any_action {
                    return Some(FileKind::State);
                }
            }
            Some(FileKind::Transitions)
        }
    }
}

/// Check that `bytes` are UTF-8; the error names the line and column of the
/// first bad byte.
pub fn decode<'a>(bytes: &'a [u8], file: Option<&Path>) -> Result<&'a str, ParseError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let good = std::str::from_utf8(good).expect("valid prefix");
        let line = good.matches('\n').count() + 1;
        let line_start = good.rfind('\n').map_or(0, |i| i + 1);
        let col = good[line_start..].chars().count() + 1;
        let bad = bytes[e.valid_up_to()];
        ParseError::new(
            Pos::new(line as u32, col as u32),
            &format!("\\x{bad:02x}"),
            format!("invalid UTF-8 (byte \\x{bad:02x}); files must be UTF-8 text"),
        )
        .in_file(file)
    })
}

/// Read a file as UTF-8 text.
pub fn read_text(path: &Path) -> Result<String, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let err = decode(e.as_bytes(), Some(path)).expect_err("invalid UTF-8");
        LoadError::from(err)
    })
}

/// Skips sections the engine does not parse (`rules:`), so that data can be
/// read from a file that also holds rules.
struct SkipUnknown;

impl native::SectionHook for SkipUnknown {
    fn handles(&self, _name: &str) -> bool {
        true
    }
    fn parse_section(&mut self, _name: &str, p: &mut native::Parser<'_>) -> Result<(), ParseError> {
        while !p.at_eof() && !p.at_section_header() {
            p.bump();
        }
        Ok(())
    }
}

/// Parse a native file, skipping sections other crates parse (`rules:`).
pub fn read_native(
    text: &str,
    base: Option<&Vocabulary>,
    file: Option<&Path>,
) -> Result<native::NativeDocument, ParseError> {
    native::parse_document(text, base, Some(&mut SkipUnknown)).map_err(|e| e.in_file(file))
}

/// Read a vocabulary.
pub fn read_symbols(
    text: &str,
    syntax: Syntax,
    file: Option<&Path>,
) -> Result<Vocabulary, ParseError> {
    match syntax {
        Syntax::LibPrada => libprada::read_symbols(text).map_err(|e| e.in_file(file)),
        Syntax::Native => {
            let doc = read_native(text, None, file)?;
            if !doc.has_symbols {
                return Err(ParseError::at_end(text, "no `symbols:` section").in_file(file));
            }
            Ok(doc.vocab)
        }
    }
}

/// Write a vocabulary (native: objects and symbols; libPRADA: symbols).
pub fn write_symbols(vocab: &Vocabulary, syntax: Syntax) -> Result<String, WriteError> {
    match syntax {
        Syntax::LibPrada => libprada::write_symbols(vocab),
        Syntax::Native => Ok(native::write_vocabulary(vocab)),
    }
}

/// Read experiences against `vocab`, interning their objects into it. For a
/// native file with its own `symbols:` section, `*vocab` is replaced by the
/// file's vocabulary. `layout` overrides the detection of SAS_SAS vs SASAS
/// (libPRADA only).
pub fn read_experiences(
    text: &str,
    syntax: Syntax,
    vocab: &mut Vocabulary,
    layout: Option<DataLayout>,
    file: Option<&Path>,
) -> Result<DataFile, ParseError> {
    match syntax {
        Syntax::LibPrada => {
            libprada::read_transitions(text, vocab, layout).map_err(|e| e.in_file(file))
        }
        Syntax::Native => {
            let doc = read_native(text, Some(vocab), file)?;
            if doc.experiences.is_none() {
                return Err(ParseError::at_end(text, "no `experiences:` section").in_file(file));
            }
            *vocab = doc.vocab.clone();
            Ok(native::data_file(doc))
        }
    }
}

/// Write experiences. Native output is self-contained (objects and symbols
/// included); libPRADA output uses `layout`.
pub fn write_experiences(
    vocab: &Vocabulary,
    set: &ExperienceSet,
    syntax: Syntax,
    layout: DataLayout,
) -> Result<String, WriteError> {
    match syntax {
        Syntax::LibPrada => libprada::write_transitions(vocab, set, layout),
        Syntax::Native => Ok(native::write_experiences(vocab, set, true)),
    }
}

/// Read a state (its primitive facts, sorted; derived literals are dropped).
pub fn read_state(
    text: &str,
    syntax: Syntax,
    vocab: &mut Vocabulary,
    file: Option<&Path>,
) -> Result<Vec<Fact>, ParseError> {
    match syntax {
        Syntax::LibPrada => libprada::read_state(text, vocab).map_err(|e| e.in_file(file)),
        Syntax::Native => {
            let doc = read_native(text, Some(vocab), file)?;
            let Some(state) = doc.state.clone() else {
                return Err(ParseError::at_end(text, "no `state:` statement").in_file(file));
            };
            *vocab = doc.vocab;
            Ok(state)
        }
    }
}

/// Write a state (native output includes objects and symbols).
pub fn write_state(
    vocab: &Vocabulary,
    facts: &[Fact],
    syntax: Syntax,
) -> Result<String, WriteError> {
    match syntax {
        Syntax::LibPrada => libprada::write_state(vocab, facts),
        Syntax::Native => Ok(native::write_state(vocab, facts, true)),
    }
}

/// Read a goal (reward file).
pub fn read_goal(
    text: &str,
    syntax: Syntax,
    vocab: &mut Vocabulary,
    file: Option<&Path>,
) -> Result<Goal, ParseError> {
    match syntax {
        Syntax::LibPrada => libprada::read_goal(text, vocab).map_err(|e| e.in_file(file)),
        Syntax::Native => {
            let doc = read_native(text, Some(vocab), file)?;
            let Some(goal) = doc.goal.clone() else {
                return Err(ParseError::at_end(text, "no `goal:` statement").in_file(file));
            };
            *vocab = doc.vocab;
            Ok(goal)
        }
    }
}

/// Write a goal (native output includes objects and symbols).
pub fn write_goal(vocab: &Vocabulary, goal: &Goal, syntax: Syntax) -> Result<String, WriteError> {
    match syntax {
        Syntax::LibPrada => libprada::write_goal(vocab, goal),
        Syntax::Native => Ok(native::write_goal(vocab, goal, true)),
    }
}

fn syntax_of(path: &Path, text: &str, syntax: Option<Syntax>) -> Syntax {
    syntax.unwrap_or_else(|| detect_syntax(Some(path), text))
}

/// Read comma-separated ground literals in the native syntax as the
/// primitive facts of a state (sorted): `on(a, b), clear(a), height(a) = 2`
/// (a `state:` statement's body; derived literals are checked and dropped).
/// Objects are interned into `vocab`.
///
/// ```
/// use relkin_engine::io::{Syntax, read_facts, read_symbols};
/// let mut v = read_symbols("on 2 primitive binary\n", Syntax::LibPrada, None)?;
/// let facts = read_facts("on(a, b), on(b, c)", &mut v)?;
/// assert_eq!(facts.len(), 2);
/// let e = read_facts("on(a)", &mut v).unwrap_err();
/// assert_eq!(e.to_string(), "1:1: wrong number of arguments: `on` takes 2, got 1");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_facts(text: &str, vocab: &mut Vocabulary) -> Result<Vec<Fact>, ParseError> {
    let body = format!("{text} .");
    native::Parser::borrowing(&body, vocab, |p| {
        let facts = p.state()?;
        if !p.at_eof() {
            return Err(p.expected("the end of the literals"));
        }
        Ok(facts)
    })
}

/// Read one ground action literal in the native syntax, `push(a, b)`.
/// Objects are interned into `vocab`.
pub fn read_action(text: &str, vocab: &mut Vocabulary) -> Result<GroundAtom, ParseError> {
    native::Parser::borrowing(text, vocab, |p| {
        let a = p.action()?;
        if !p.at_eof() {
            return Err(p.expected("the end of the action"));
        }
        Ok(a)
    })
}

/// Read comma-separated ground literals in the native syntax, negations and
/// comparisons included (`on(a, b), -clear(b), height(a) >= 2`), e.g. a
/// goal's conjunction. Objects are interned into `vocab`.
pub fn read_ground_literals(
    text: &str,
    vocab: &mut Vocabulary,
) -> Result<Vec<Literal>, ParseError> {
    native::Parser::borrowing(text, vocab, |p| {
        let mut scope = native::VarScope::new();
        let ls = p.literal_list(native::TermMode::Ground, &mut scope)?;
        if !p.at_eof() {
            return Err(p.expected("the end of the literals"));
        }
        Ok(ls)
    })
}

/// Load a vocabulary from a file (syntax detected unless given).
pub fn load_symbols(path: &Path, syntax: Option<Syntax>) -> Result<Vocabulary, LoadError> {
    let text = read_text(path)?;
    Ok(read_symbols(
        &text,
        syntax_of(path, &text, syntax),
        Some(path),
    )?)
}

/// Load experiences from a file against `vocab` (see [`read_experiences`]).
pub fn load_experiences(
    path: &Path,
    syntax: Option<Syntax>,
    vocab: &mut Vocabulary,
    layout: Option<DataLayout>,
) -> Result<DataFile, LoadError> {
    let text = read_text(path)?;
    Ok(read_experiences(
        &text,
        syntax_of(path, &text, syntax),
        vocab,
        layout,
        Some(path),
    )?)
}

/// Load a state from a file against `vocab`.
pub fn load_state(
    path: &Path,
    syntax: Option<Syntax>,
    vocab: &mut Vocabulary,
) -> Result<Vec<Fact>, LoadError> {
    let text = read_text(path)?;
    Ok(read_state(
        &text,
        syntax_of(path, &text, syntax),
        vocab,
        Some(path),
    )?)
}

/// Load a goal from a file against `vocab`.
pub fn load_goal(
    path: &Path,
    syntax: Option<Syntax>,
    vocab: &mut Vocabulary,
) -> Result<Goal, LoadError> {
    let text = read_text(path)?;
    Ok(read_goal(
        &text,
        syntax_of(path, &text, syntax),
        vocab,
        Some(path),
    )?)
}

/// Write `bytes` to `path` atomically: into a temporary file in the same
/// directory, flushed to disk, then renamed over `path`. Readers never see a
/// partly written file; on failure the temporary file is removed.
///
/// A writer that is killed (SIGKILL, power loss) cannot remove its
/// temporary file. Every temporary file is therefore locked
/// ([`std::fs::File::lock`]) while it is written, and after a successful
/// write the temporary files of `path` that nobody holds locked — left by
/// killed writers — are removed.
pub fn write_atomic(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> std::io::Result<()> {
    let path = path.as_ref();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    let prefix = temp_prefix(name);
    // A sweep by another writer may remove a new temporary file before it is
    // locked; then it is made again under another name.
    for _ in 0..8 {
        let (tmp, mut f) = create_temp(&dir, &prefix)?;
        let result = (|| {
            f.lock()?;
            if !same_file(&f, &tmp) {
                return Ok(false);
            }
            f.write_all(bytes.as_ref())?;
            f.sync_all()?;
            std::fs::rename(&tmp, path)?;
            Ok(true)
        })();
        drop(f);
        match result {
            Ok(true) => {
                remove_stale_temps(&dir, &prefix);
                return Ok(());
            }
            Ok(false) => continue,
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(e);
            }
        }
    }
    Err(std::io::Error::other(format!(
        "{}: temporary files keep disappearing",
        path.display()
    )))
}

/// The name prefix of `write_atomic`'s temporary files for `name`; the
/// prefix is followed by `<pid>-<counter>`.
fn temp_prefix(name: &std::ffi::OsStr) -> String {
    format!(".{}.tmp", name.to_string_lossy())
}

/// A new temporary file `<prefix><pid>-<counter>` in `dir`.
fn create_temp(dir: &Path, prefix: &str) -> std::io::Result<(PathBuf, std::fs::File)> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    loop {
        let tmp = dir.join(format!(
            "{prefix}{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => return Ok((tmp, f)),
            // Left by a killed process with the same id.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
}

/// Does `path` still name the open file `f`?
#[cfg(unix)]
fn same_file(f: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (f.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Does `path` still name the open file `f`? (Elsewhere open files cannot
/// be removed.)
#[cfg(not(unix))]
fn same_file(_: &std::fs::File, path: &Path) -> bool {
    path.exists()
}

/// Remove the temporary files `<prefix><pid>-<counter>` in `dir` that no
/// writer holds locked: their writers were killed.
fn remove_stale_temps(dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(prefix)) else {
            continue;
        };
        let ours = rest.split_once('-').is_some_and(|(a, b)| {
            !a.is_empty()
                && !b.is_empty()
                && a.bytes().all(|c| c.is_ascii_digit())
                && b.bytes().all(|c| c.is_ascii_digit())
        });
        if !ours {
            continue;
        }
        let p = e.path();
        if let Ok(f) = std::fs::File::open(&p)
            && f.try_lock().is_ok()
        {
            let _ = std::fs::remove_file(&p);
        }
    }
}

#[cfg(test)]
mod tests;
