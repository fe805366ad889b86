//! `relkin convert`: convert symbols, state, transition, rules and goal files
//! between the native and the libPRADA syntax. Output is written atomically.

use super::check::{FormatArg, KindArg, LayoutArg, LoadOptions, Model, load, summary};
use super::{CliError, CliResult};
use relkin::engine::io::{self, DataLayout, FileKind, Syntax, WriteError, write_atomic};
use std::path::PathBuf;

/// Arguments of `relkin convert`.
#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// Input file.
    pub input: PathBuf,
    /// Output file (written atomically).
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Syntax to write (default: native for `.rk` outputs, else libPRADA).
    #[arg(long, value_enum)]
    pub to: Option<FormatArg>,
    /// For a PDDL domain: also write the vocabulary here.
    #[arg(long, value_name = "FILE")]
    pub symbols_out: Option<PathBuf>,
    /// The input is a PDDL problem of this domain: write its initial state.
    #[arg(long, value_name = "D.pddl")]
    pub domain: Option<PathBuf>,
    /// Symbols file for data, state, rules and goal files (default: the
    /// input's own `symbols:` section, else `symbols.dat` beside it).
    #[arg(long, value_name = "FILE")]
    pub symbols: Option<PathBuf>,
    /// Syntax of the input (default: detected).
    #[arg(long, value_enum)]
    pub from: Option<FormatArg>,
    /// What the input holds (default: detected; for a native file with
    /// several sections, the rules, else the experiences, state, goal or
    /// symbols).
    #[arg(long, value_enum)]
    pub kind: Option<KindArg>,
    /// Layout of libPRADA transitions, read and written (default: detected
    /// when reading; when writing, the input's layout, SAS_SAS for native input).
    #[arg(long, value_enum)]
    pub layout: Option<LayoutArg>,
}

fn write_error(args: &ConvertArgs, e: WriteError) -> CliError {
    CliError::input(format!(
        "{}: cannot write as {}: {e}",
        args.input.display(),
        target(args)
    ))
}

fn target(args: &ConvertArgs) -> Syntax {
    args.to
        .map_or_else(|| Syntax::for_output(&args.output), Syntax::from)
}

/// Run `relkin convert`.
pub fn run(args: &ConvertArgs) -> CliResult {
    if let Some(d) = &args.domain {
        return super::pddl::convert_problem(
            d,
            &args.input,
            &args.output,
            target(args),
            args.symbols_out.as_deref(),
        );
    }
    if super::pddl::is_pddl(&args.input) {
        return super::pddl::convert(
            &args.input,
            &args.output,
            target(args),
            args.symbols_out.as_deref(),
        );
    }
    let opts = LoadOptions {
        syntax: args.from.map(Syntax::from),
        kind: args.kind.map(FileKind::from),
        symbols: args.symbols.as_deref(),
        layout: args.layout.map(DataLayout::from),
    };
    let loaded = load(&args.input, &opts)?;
    let to = target(args);
    let v = &loaded.vocab;
    let text = match &loaded.model {
        Model::Log => {
            return Err(CliError::input(format!(
                "{}: a log of the reference learner cannot be converted",
                args.input.display()
            )));
        }
        Model::Symbols => io::write_symbols(v, to),
        Model::State(facts) => io::write_state(v, facts, to),
        Model::Transitions(d) => {
            // Native files have no layout: a trajectory is written as SASAS.
            let layout = args.layout.map(DataLayout::from).unwrap_or(
                if loaded.syntax == Syntax::Native && io::libprada::is_trajectory(&d.experiences) {
                    DataLayout::Sasas
                } else {
                    d.layout
                },
            );
            io::write_experiences(v, &d.experiences, to, layout)
        }
        Model::Rules(rs) => relkin::rules::io::write_rules(v, rs, to),
        Model::Goal(g) => io::write_goal(v, g, to),
    }
    .map_err(|e| write_error(args, e))?;
    write_atomic(&args.output, text.as_bytes())
        .map_err(|e| CliError::other(format!("{}: cannot write: {e}", args.output.display())))?;
    println!(
        "{}: {} -> {} ({})",
        args.output.display(),
        summary(&loaded),
        to,
        loaded.kind.name()
    );
    Ok(())
}
