//! libPRADA symbols files: `relkin_engine::io::read_symbols`, then the
//! deriver compiled from what it read. Input: the file's text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_engine::io::{self, Syntax};

fuzz_target!(|data: &[u8]| {
    let Some(text) = relkin_fuzz::text(data) else {
        return;
    };
    let _ = io::detect_kind(text, Syntax::LibPrada, None);
    match io::read_symbols(text, Syntax::LibPrada, None) {
        Ok(v) => {
            if let Err(e) = relkin_engine::Deriver::new(&v) {
                let _ = e.to_string();
            }
        }
        Err(e) => relkin_fuzz::check_error(text, &e),
    }
});
