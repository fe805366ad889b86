//! Print the exact rules of a PDDL domain in the native syntax.
//!
//! `cargo run -p relkin-pddl --example show_rules -- DOMAIN.pddl`; without an
//! argument it shows the probabilistic tire world of the test fixtures.
fn main() {
    let path = std::env::args().nth(1).map_or_else(
        || {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../tests/fixtures/pddl/tire.pddl")
        },
        std::path::PathBuf::from,
    );
    let d = match relkin_pddl::Domain::load(&path) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    match d.rules() {
        Ok(r) => {
            match relkin_rules::io::write_rules(&d.vocab, r, relkin_engine::io::Syntax::Native) {
                Ok(text) => print!("{text}"),
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(2);
                }
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    }
}
