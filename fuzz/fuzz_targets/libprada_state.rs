//! libPRADA state files: `relkin_engine::io::read_state`, then the full
//! derivation of the state. Input: a selector byte (the vocabulary, see
//! `relkin_fuzz::with_vocab`), then the text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_engine::io::{self, Syntax};

fuzz_target!(|data: &[u8]| {
    let Some((_, mut v, text)) = relkin_fuzz::vocab_input(data) else {
        return;
    };
    let _ = io::detect_kind(text, Syntax::LibPrada, Some(&v));
    match io::read_state(text, Syntax::LibPrada, &mut v, None) {
        Ok(facts) => {
            let _ = relkin_fuzz::derive_state(&v, facts);
        }
        Err(e) => relkin_fuzz::check_error(text, &e),
    }
});
