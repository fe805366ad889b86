//! libPRADA rules files and the reference's rule-set dumps:
//! `relkin_rules::io::read_rules`, then the PPDDL export and the matcher's
//! compilation of every rule. Input: a selector byte (the vocabulary, see
//! `relkin_fuzz::with_vocab`), then the text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_engine::io::Syntax;
use relkin_rules::coverage::{NoStats, RuleQuery};

fuzz_target!(|data: &[u8]| {
    let Some((_, mut v, text)) = relkin_fuzz::vocab_input(data) else {
        return;
    };
    match relkin_rules::io::read_rules(text, Syntax::LibPrada, &mut v, None) {
        Ok(rs) => {
            let _ = relkin_rules::to_ppddl(&v, &rs);
            for r in &rs.rules {
                for gate in [false, true] {
                    let _ = RuleQuery::new(r, gate, &NoStats);
                }
            }
        }
        Err(e) => relkin_fuzz::check_error(text, &e),
    }
});
