//! libPRADA round trips (`relkin_fuzz::roundtrip::libprada`): what parses
//! prints (libPRADA and native) and reads back to the same value. Input: a
//! selector byte (high nibble: the kind, see `roundtrip::Kind::of`; low
//! nibble: the vocabulary, see `relkin_fuzz::with_vocab`), then the text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_fuzz::roundtrip::{self, Kind};

fuzz_target!(|data: &[u8]| {
    let Some((sel, text)) = relkin_fuzz::split(data) else {
        return;
    };
    let kind = Kind::of(sel);
    if kind == Kind::Symbols {
        roundtrip::libprada(kind, &relkin_engine::Vocabulary::new(), text);
        return;
    }
    let Some((v, text)) = relkin_fuzz::with_vocab(sel & 0x0f, text) else {
        return;
    };
    roundtrip::libprada(kind, &v, text);
});
