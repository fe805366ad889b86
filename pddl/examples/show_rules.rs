//! Print the exact rules of a PDDL domain in the native syntax.
fn main() {
    let path = std::env::args().nth(1).expect("a domain file");
    let d =
        relkin_pddl::Domain::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
    match d.rules() {
        Ok(r) => print!(
            "{}",
            relkin_rules::io::write_rules(&d.vocab, r, relkin_engine::io::Syntax::Native).unwrap()
        ),
        Err(e) => println!("{e}"),
    }
}
