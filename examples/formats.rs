//! Reading and writing libPRADA files.
//!
//! Loads the blocks-world fixture of the reference learner
//! (`tests/fixtures/libprada/relational_learn`: `symbols.dat`, the 29
//! experiences of `data.dat` and the rules the reference learned from them,
//! `learned_rules.dat`), prints a summary and the Pasula score of those rules
//! on that data (the reference's parameters: α 0.5, p_min 1e-10, p_min of the
//! default rule 1e-11), then converts the rules to the native `.rk` format
//! and back and checks that the round trip is exact.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example formats
//! ```

use relkin::engine::Vocabulary;
use relkin::engine::io::{self, Syntax, vocabularies_equal};
use relkin::rules::io::{load_rules, read_rules, write_rules};
use relkin::rules::{ScoreParams, score_rules};
use std::error::Error;
use std::path::PathBuf;

fn fixture(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/libprada/relational_learn")
        .join(file)
}

fn main() -> Result<(), Box<dyn Error>> {
    // The vocabulary: symbols and their kinds (actions, primitives, derived).
    let mut vocab = io::load_symbols(&fixture("symbols.dat"), None)?;
    let actions: Vec<&str> = vocab
        .actions()
        .map(|a| vocab.symbol(a).name.as_str())
        .collect();
    println!(
        "symbols.dat: {} symbols, actions [{}]",
        vocab.num_symbols(),
        actions.join(", ")
    );

    // The experiences (their objects are interned into the vocabulary).
    let data = io::load_experiences(&fixture("data.dat"), None, &mut vocab, None)?;
    let set = &data.experiences;
    let reward: f64 = set.iter().map(|e| e.reward()).sum();
    println!(
        "data.dat: {} experiences ({:?} layout), {} objects, total reward {reward}",
        set.len(),
        data.layout,
        vocab.num_objects()
    );

    // The rules the reference learned from that data, and their score.
    let rules = load_rules(&fixture("learned_rules.dat"), None, &mut vocab)?;
    let mut params = ScoreParams::pasula(0.5, 1e-10);
    params.p_min_nid = 1e-11;
    let parts = score_rules(&vocab, set, &rules, &params);
    println!(
        "learned_rules.dat: {} rules; Pasula score {:.3} (log-likelihood {:.3}, penalty {:.3})",
        rules.rules.len(),
        parts.score,
        parts.log_likelihood,
        parts.penalty
    );
    // The libPRADA text starts with the default rule (#0); show rule #1.
    let text = write_rules(&vocab, &rules, Syntax::LibPrada)?;
    println!("\nrule #1 in libPRADA syntax:");
    for line in text
        .lines()
        .skip_while(|l| !l.starts_with("# Rule #1"))
        .take_while(|l| !l.starts_with("# Rule #2"))
    {
        println!("  {line}");
    }

    // Native round trip: the native file is self-contained (objects and
    // symbols included), so it is read into an empty vocabulary.
    let native = write_rules(&vocab, &rules, Syntax::Native)?;
    let mut vocab2 = Vocabulary::new();
    let back = read_rules(&native, Syntax::Native, &mut vocab2, None)?;
    let again = write_rules(&vocab2, &back, Syntax::Native)?;
    let exact = back == rules && vocabularies_equal(&vocab, &vocab2) && again == native;
    println!(
        "\nnative: {} lines, {} bytes; read back: {} rules; round trip exact: {exact}",
        native.lines().count(),
        native.len(),
        back.rules.len()
    );
    if !exact {
        return Err("the native round trip changed the rules".into());
    }

    // libPRADA output writes probabilities at 3 significant digits: the
    // structure survives, the numbers are rounded.
    let libprada = write_rules(&vocab, &rules, Syntax::LibPrada)?;
    let mut vocab3 = vocab.clone();
    let back = read_rules(&libprada, Syntax::LibPrada, &mut vocab3, None)?;
    let same_structure = back.rules.len() == rules.rules.len()
        && back.rules.iter().zip(&rules.rules).all(|(a, b)| {
            a.action == b.action && a.context == b.context && a.outcomes.len() == b.outcomes.len()
        });
    println!(
        "libPRADA: {} bytes; same rules up to rounding: {same_structure}",
        libprada.len()
    );
    Ok(())
}
