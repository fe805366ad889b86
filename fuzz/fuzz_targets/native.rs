//! The native `.rk` format: every section (`objects:`, `symbols:`,
//! `experiences:`, `state:`, `goal:` through `relkin_engine::io::read_native`,
//! `rules:` through `relkin_rules::io::native::read_rules`), syntax and kind
//! detection, and the PPDDL export of what parses. Input: a selector byte
//! (odd: read against a fixture vocabulary, even: on its own), then the text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_engine::io::{self, Syntax};

fuzz_target!(|data: &[u8]| {
    let Some((sel, text)) = relkin_fuzz::split(data) else {
        return;
    };
    let fixtures = relkin_fuzz::vocabularies();
    let base = (sel % 2 == 1).then(|| &fixtures[(sel >> 1) as usize % fixtures.len()]);
    let _ = io::detect_syntax(None, text);
    let _ = io::detect_kind(text, Syntax::Native, None);
    match io::read_native(text, base, None) {
        Ok(doc) => {
            if let Some(facts) = doc.state {
                let _ = relkin_fuzz::derive_state(&doc.vocab, facts);
            }
        }
        Err(e) => relkin_fuzz::check_error(text, &e),
    }
    match relkin_rules::io::native::read_rules(text, base) {
        Ok((v, rs)) => {
            let _ = relkin_rules::to_ppddl(&v, &rs);
        }
        Err(e) => relkin_fuzz::check_error(text, &e),
    }
});
