//! libPRADA SAS_SAS and SASAS transition files:
//! `relkin_engine::io::read_experiences` (layout detected, or forced by the
//! selector's high bits) and `libprada::detect_layout`. Input: a selector
//! byte (the vocabulary, see `relkin_fuzz::with_vocab`), then the text.
#![no_main]
use libfuzzer_sys::fuzz_target;
use relkin_engine::io::{self, DataLayout, Syntax};

fuzz_target!(|data: &[u8]| {
    let Some((sel, mut v, text)) = relkin_fuzz::vocab_input(data) else {
        return;
    };
    let layout = [None, Some(DataLayout::SasSas), Some(DataLayout::Sasas)][(sel >> 4) as usize % 3];
    let _ = io::libprada::detect_layout(text, &v);
    let _ = io::detect_kind(text, Syntax::LibPrada, Some(&v));
    match io::read_experiences(text, Syntax::LibPrada, &mut v, layout, None) {
        Ok(d) => {
            if let Some(l) = layout {
                assert_eq!(d.layout, l, "the forced layout");
            }
            let _ = io::libprada::is_trajectory(&d.experiences);
        }
        Err(e) => relkin_fuzz::check_error(text, &e),
    }
});
