//! Unit tests of the readers and writers on the libPRADA fixtures (copied
//! into the repository's `tests/fixtures/libprada`).

use super::*;
use std::path::PathBuf;

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/libprada")
        .join(rel)
}

fn vocab(rel: &str) -> Vocabulary {
    load_symbols(&fixture(rel), None).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn symbols_fixtures_load() {
    for f in [
        "tasksensitive_example/symbols.dat",
        "relational_learn/symbols.dat",
        "relational_basic/symbols.dat",
        "relational_basic/used_symbols.dat",
        "relational_plan/symbols.dat",
        "planner/symbols.dat",
        "playground/symbols.dat",
        "relational_nonBinarySymbols/scaleSymbols.dat",
        "incremental/symbols.log",
    ] {
        let v = vocab(f);
        assert!(v.num_symbols() > 0, "{f}");
        let text = write_symbols(&v, Syntax::LibPrada).unwrap();
        let back = read_symbols(&text, Syntax::LibPrada, None)
            .unwrap_or_else(|e| panic!("{f}: {e}\n{text}"));
        assert!(
            vocabularies_equal(&v, &back),
            "{f}: libPRADA round trip\n{text}"
        );
        let text = write_symbols(&v, Syntax::Native).unwrap();
        let back = read_symbols(&text, Syntax::Native, None)
            .unwrap_or_else(|e| panic!("{f}: {e}\n{text}"));
        assert!(
            vocabularies_equal(&v, &back),
            "{f}: native round trip\n{text}"
        );
    }
}

#[test]
fn data_fixtures_load_and_round_trip() {
    for (sym, data, n) in [
        (
            "tasksensitive_example/symbols.dat",
            "tasksensitive_example/data.dat",
            4,
        ),
        (
            "relational_learn/symbols.dat",
            "relational_learn/data.dat",
            29,
        ),
        ("playground/symbols.dat", "playground/data.dat", 1),
        ("incremental/symbols.log", "incremental/transitions.log", 5),
        (
            "incremental/symbols.log",
            "incremental/transitions_new.log",
            1,
        ),
        (
            "relational_nonBinarySymbols/scaleSymbols.dat",
            "relational_nonBinarySymbols/scaleSamples.dat",
            160,
        ),
    ] {
        let mut v = vocab(sym);
        let d =
            load_experiences(&fixture(data), None, &mut v, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(d.experiences.len(), n, "{data}");
        let text = write_experiences(&v, &d.experiences, Syntax::Native, d.layout).unwrap();
        let mut v2 = Vocabulary::new();
        let back = read_experiences(&text, Syntax::Native, &mut v2, None, None)
            .unwrap_or_else(|e| panic!("{data}: {e}"));
        assert!(vocabularies_equal(&v, &v2), "{data}");
        assert!(
            experience_sets_equal(&d.experiences, &back.experiences),
            "{data}"
        );
        let text = write_experiences(&v, &d.experiences, Syntax::LibPrada, d.layout).unwrap();
        let mut v3 = vocab(sym);
        let back = read_experiences(&text, Syntax::LibPrada, &mut v3, None, None)
            .unwrap_or_else(|e| panic!("{data}: {e}\n{text}"));
        assert_eq!(back.layout, d.layout, "{data}");
        assert!(
            common::experience_sets_equivalent(&v, &d.experiences, &v3, &back.experiences),
            "{data}"
        );
    }
}

#[test]
fn state_and_goal_fixtures_load() {
    for (sym, st, n) in [
        (
            "relational_basic/symbols.dat",
            "relational_basic/state.dat",
            41,
        ),
        (
            "relational_plan/symbols.dat",
            "relational_plan/state.dat",
            33,
        ),
        ("planner/symbols.dat", "planner/state.dat", 33),
        (
            "relational_nonBinarySymbols/scaleSymbols.dat",
            "relational_nonBinarySymbols/state.dat",
            0,
        ),
    ] {
        let mut v = vocab(sym);
        let facts = load_state(&fixture(st), None, &mut v).unwrap_or_else(|e| panic!("{e}"));
        if n > 0 {
            assert_eq!(facts.len(), n, "{st}");
        }
        let text = write_state(&v, &facts, Syntax::Native).unwrap();
        let mut v2 = Vocabulary::new();
        assert_eq!(
            read_state(&text, Syntax::Native, &mut v2, None).unwrap(),
            facts
        );
        let text = write_state(&v, &facts, Syntax::LibPrada).unwrap();
        assert_eq!(
            read_state(&text, Syntax::LibPrada, &mut v, None).unwrap(),
            facts
        );
    }
    let mut v = vocab("planner/symbols.dat");
    let g = load_goal(&fixture("planner/reward.dat"), None, &mut v).unwrap();
    assert!(matches!(&g, Goal::All(ls) if ls.len() == 2));
    let text = write_goal(&v, &g, Syntax::Native).unwrap();
    let mut v2 = Vocabulary::new();
    assert_eq!(read_goal(&text, Syntax::Native, &mut v2, None).unwrap(), g);
}

#[test]
fn errors_are_located() {
    let v = vocab("playground/symbols.dat");
    let mut v1 = v.clone();
    let e = read_experiences(
        "on(1 2)\ngrab(70)\nfoo(70)\n",
        Syntax::LibPrada,
        &mut v1,
        None,
        Some(Path::new("d.dat")),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "d.dat:3:1: unknown symbol `foo` (not declared in the symbols file)"
    );
    let mut v1 = v.clone();
    let e = read_state("on(61 70) on(1 2", Syntax::LibPrada, &mut v1, None).unwrap_err();
    assert_eq!((e.line, e.column), (1, 13), "{e}");
    let mut v1 = v.clone();
    let e = read_state("on(61)", Syntax::LibPrada, &mut v1, None).unwrap_err();
    assert!(e.message.contains("wrong number of arguments"), "{e}");
    let e = read_symbols(
        "a 1 conjunction binary <-- b(X)\nb 1 conjunction binary <-- a(X)\n",
        Syntax::LibPrada,
        None,
    )
    .unwrap_err();
    assert!(e.message.contains("cyclic"), "{e}");
    assert_eq!(e.line, 1);
}

#[test]
fn write_atomic_replaces_and_cleans_up() {
    let dir = std::env::temp_dir().join(format!("relkin-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("out.rk");
    write_atomic(&f, b"first").unwrap();
    write_atomic(&f, "second").unwrap();
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "second");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["out.rk".to_string()]);
    // A directory that does not exist: an error, and nothing is left behind.
    assert!(write_atomic(dir.join("missing/x.rk"), b"x").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn write_atomic_removes_the_temporary_files_of_killed_writers() {
    let dir = std::env::temp_dir().join(format!("relkin-atomic-stale-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("out.rk");
    // Left by killed writers: nobody holds them locked.
    std::fs::write(dir.join(".out.rk.tmp4242-0"), "partial").unwrap();
    std::fs::write(dir.join(".out.rk.tmp4243-17"), "").unwrap();
    // A writer at work holds its temporary file locked.
    let live = dir.join(".out.rk.tmp4244-1");
    let held = std::fs::File::create(&live).unwrap();
    held.lock().unwrap();
    // Other files, not temporary files of `out.rk`.
    let others = [
        ".out.rk.tmp",
        ".out.rk.tmpx-1",
        ".out.rk.tmp1-",
        ".other.rk.tmp1-1",
        "out.rk.tmp1-1",
    ];
    for o in others {
        std::fs::write(dir.join(o), "keep").unwrap();
    }
    let names = || {
        let mut n: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    };
    write_atomic(&f, "new").unwrap();
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
    let mut want: Vec<String> = others.iter().map(|s| s.to_string()).collect();
    want.extend([".out.rk.tmp4244-1".to_string(), "out.rk".to_string()]);
    want.sort();
    assert_eq!(names(), want);
    // Once its writer is gone, its file goes at the next write.
    drop(held);
    write_atomic(&f, "newer").unwrap();
    want.retain(|n| n != ".out.rk.tmp4244-1");
    assert_eq!(names(), want);
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "newer");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A native file with its own `symbols:` section read over a vocabulary
/// that already has symbols: its symbols must extend them (else a located
/// error, since what was read before would change meaning), and the objects
/// read before keep their ids.
#[test]
fn own_symbols_must_extend_the_vocabulary_read_before() {
    let head = "symbols:\n  primitive on/2.\n  primitive clear/1.\n  action move/2.\n\n";
    let state = "objects: c, a.\n\nSYMBOLS\nstate: on(a, c), clear(a).\n";
    let mut v = read_symbols(head, Syntax::Native, None).unwrap();
    let b = v.intern_object("b");
    // The same symbols and one more: read, `b` keeps its id.
    let more = state.replace(
        "SYMBOLS\n",
        &head.replace("action move/2.\n", "action move/2.\n  primitive table/1.\n"),
    );
    let facts = read_state(&more, Syntax::Native, &mut v, None).unwrap();
    assert_eq!(facts.len(), 2);
    assert_eq!(v.lookup_object("b"), Some(b));
    assert_eq!(v.object_name(b), "b");
    assert!(v.lookup("table").is_some());
    // The same symbols in another order: refused at the header.
    let swapped = state.replace(
        "SYMBOLS\n",
        "symbols:\n  primitive clear/1.\n  primitive on/2.\n  action move/2.\n\n",
    );
    let e = read_state(&swapped, Syntax::Native, &mut v, Some(Path::new("s.rk"))).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("s.rk:3:1: "), "{msg}");
    assert!(
        msg.contains("does not agree with the vocabulary read before this file (symbol 1 is `clear/1` (Primitive) here but `on/2` (Primitive) before)"),
        "{msg}"
    );
    // Without symbols before, any order is read.
    let mut fresh = Vocabulary::new();
    assert!(read_state(&swapped, Syntax::Native, &mut fresh, None).is_ok());
}
