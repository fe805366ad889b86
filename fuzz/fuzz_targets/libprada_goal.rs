//! libPRADA reward (goal) files: `relkin_engine::io::read_goal`. Input: a
//! selector byte (the vocabulary, see `relkin_fuzz::with_vocab`), then the
//! text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_engine::io::{self, Syntax};

fuzz_target!(|data: &[u8]| {
    let Some((_, mut v, text)) = relkin_fuzz::vocab_input(data) else {
        return;
    };
    if let Err(e) = io::read_goal(text, Syntax::LibPrada, &mut v, None) {
        relkin_fuzz::check_error(text, &e);
    }
});
