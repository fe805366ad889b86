//! `relkin check` and `relkin convert`, run as the built binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn relkin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin")
}

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/libprada")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relkin-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The fixture folders with their symbols file.
const FOLDERS: &[(&str, &str)] = &[
    ("tasksensitive_example", "symbols.dat"),
    ("relational_learn", "symbols.dat"),
    ("relational_basic", "symbols.dat"),
    ("relational_plan", "symbols.dat"),
    ("planner", "symbols.dat"),
    ("playground", "symbols.dat"),
    ("relational_nonBinarySymbols", "scaleSymbols.dat"),
    ("incremental", "symbols.log"),
];

#[test]
fn check_succeeds_on_every_fixture() {
    let mut total = 0;
    for (dir, sym) in FOLDERS {
        let d = fixtures().join(dir);
        let mut files: Vec<PathBuf> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        // relational_basic/used_symbols.dat is another vocabulary: checked on its own below.
        files.retain(|f| !f.ends_with("used_symbols.dat"));
        let sym = d.join(sym);
        let mut args = vec!["check", "--symbols", s(&sym)];
        args.extend(files.iter().map(|f| s(f)));
        let out = relkin(&args);
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(
            out.status.success(),
            "{dir}: {}\n{stdout}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stderr.is_empty(), "{dir}");
        let lines: Vec<&str> = stdout.lines().collect();
        assert_eq!(
            lines.len(),
            files.len(),
            "{dir}: one line per file\n{stdout}"
        );
        for (l, f) in lines.iter().zip(&files) {
            assert!(l.starts_with(&format!("{}: ", f.display())), "{l}");
            assert!(l.ends_with(", ok") || l.ends_with("skipped"), "{l}");
        }
        total += files.len();
    }
    assert_eq!(total, 28);
    // Without --symbols, `symbols.dat` beside a data file is used.
    let out = relkin(&["check", s(&fixtures().join("relational_learn/data.dat"))]);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap().trim_end(),
        format!(
            "{}: 29 experiences (2 actions), 7 objects, one SASAS trajectory, ok",
            fixtures().join("relational_learn/data.dat").display()
        )
    );
    let out = relkin(&[
        "check",
        s(&fixtures().join("relational_basic/used_symbols.dat")),
    ]);
    assert!(out.status.success());
}

#[test]
fn a_bad_file_exits_2_with_one_line() {
    let d = tmpdir("bad");
    std::fs::copy(
        fixtures().join("playground/symbols.dat"),
        d.join("symbols.dat"),
    )
    .unwrap();
    let bad = d.join("data.dat");
    std::fs::write(&bad, "on(70 61) ball(70)\ngrab(70)\non(70 61) bal(70)\n").unwrap();
    let out = relkin(&["check", s(&bad)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!(
            "relkin: {}:3:11: unknown symbol `bal` (not declared in the symbols file)",
            bad.display()
        )
    );
    // A good file next to a bad one: its line is printed, the exit status is still 2.
    let good = fixtures().join("playground/data.dat");
    let out = relkin(&["check", s(&good), s(&bad)]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 1);
    assert_eq!(String::from_utf8(out.stderr).unwrap().lines().count(), 1);
    // A native file with a syntax error.
    let bad = d.join("bad.rk");
    std::fs::write(&bad, "symbols:\n  primitive on/2.\nstate: on(a, b.\n").unwrap();
    let out = relkin(&["check", s(&bad)]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with(&format!(
            "relkin: {}:3:10: unclosed parenthesis",
            bad.display()
        )),
        "{stderr}"
    );
    // A data file without a vocabulary.
    let lonely = d.join("sub");
    std::fs::create_dir_all(&lonely).unwrap();
    std::fs::copy(
        fixtures().join("playground/data.dat"),
        lonely.join("data.dat"),
    )
    .unwrap();
    let out = relkin(&["check", s(&lonely.join("data.dat"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8(out.stderr).unwrap().contains("--symbols"));
}

#[test]
fn convert_round_trips() {
    let d = tmpdir("convert");
    for (dir, file, sym) in [
        (
            "relational_nonBinarySymbols",
            "scaleSamples.dat",
            "scaleSymbols.dat",
        ),
        ("tasksensitive_example", "data.dat", "symbols.dat"),
        (
            "relational_nonBinarySymbols",
            "rules.dat",
            "scaleSymbols.dat",
        ),
        (
            "relational_learn",
            "current_learned_rules.dat",
            "symbols.dat",
        ),
        ("planner", "reward.dat", "symbols.dat"),
        ("relational_basic", "state.dat", "symbols.dat"),
        (
            "relational_nonBinarySymbols",
            "scaleSymbols.dat",
            "scaleSymbols.dat",
        ),
    ] {
        let input = fixtures().join(dir).join(file);
        let symbols = fixtures().join(dir).join(sym);
        let native = d.join(format!("{dir}-{file}.rk"));
        let native2 = d.join(format!("{dir}-{file}.2.rk"));
        let back = d.join(format!("{dir}-{file}.dat"));
        let back2 = d.join(format!("{dir}-{file}.2.dat"));
        let run = |args: &[&str]| {
            let out = relkin(args);
            assert!(
                out.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        };
        run(&[
            "convert",
            s(&input),
            "--symbols",
            s(&symbols),
            "-o",
            s(&native),
            "--to",
            "native",
        ]);
        // The native file is self-contained and checks without --symbols.
        let out = relkin(&["check", s(&native)]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // native -> native is the identity; native -> libPRADA -> libPRADA is a fixed point.
        run(&["convert", s(&native), "-o", s(&native2), "--to", "native"]);
        assert_eq!(
            std::fs::read(&native).unwrap(),
            std::fs::read(&native2).unwrap(),
            "{file}"
        );
        run(&["convert", s(&native), "-o", s(&back), "--to", "libprada"]);
        run(&[
            "convert",
            s(&back),
            "--symbols",
            s(&symbols),
            "-o",
            s(&back2),
            "--to",
            "libprada",
        ]);
        assert_eq!(
            std::fs::read(&back).unwrap(),
            std::fs::read(&back2).unwrap(),
            "{file}"
        );
        // And reading the libPRADA output gives the same summary as the input.
        let a = relkin(&["check", "--symbols", s(&symbols), s(&input)]);
        let b = relkin(&["check", "--symbols", s(&symbols), s(&back)]);
        let tail = |o: &Output| {
            let t = String::from_utf8(o.stdout.clone()).unwrap();
            t.split_once(": ").unwrap().1.to_string()
        };
        assert_eq!(tail(&a), tail(&b), "{file}");
    }
    // No temporary files are left behind by the atomic writes.
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn convert_refuses_what_libprada_cannot_hold() {
    let d = tmpdir("refuse");
    let input = d.join("named.rk");
    std::fs::write(
        &input,
        "symbols:\n  action grab/1.\n  primitive on/2.\nexperiences:\n  experience:\n    pre: on(a, b).\n    action: grab(a).\n    post: true.\n",
    )
    .unwrap();
    let out_file = d.join("named.dat");
    let out = relkin(&["convert", s(&input), "-o", s(&out_file), "--to", "libprada"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("object `a` cannot be written in libPRADA syntax"),
        "{stderr}"
    );
    assert!(!out_file.exists(), "nothing is written on error");
}
