//! Native round trips (`relkin_fuzz::roundtrip::native`): what parses
//! prints and reads back to exactly the same value, and printing that gives
//! the same text. Input: a selector byte (high nibble: the kind, see
//! `roundtrip::Kind::of`; low nibble: a fixture vocabulary to read against,
//! or none), then the text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_fuzz::roundtrip::{self, Kind};

fuzz_target!(|data: &[u8]| {
    let Some((sel, text)) = relkin_fuzz::split(data) else {
        return;
    };
    let base = relkin_fuzz::vocabularies().get((sel & 0x0f) as usize);
    roundtrip::native(Kind::of(sel), base, text);
});
