//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The `pddl/` folder of the pddlgym installation of `$RELKIN_PYTHON`, or
/// `None` (with the skip reason printed) when `RELKIN_PYTHON` is unset. If it
/// is set and pddlgym is missing, the test fails.
pub fn pddlgym_dir() -> Option<PathBuf> {
    let Ok(py) = std::env::var("RELKIN_PYTHON") else {
        eprintln!("skipped: RELKIN_PYTHON is not set (a Python with pddlgym installed)");
        return None;
    };
    let out = Command::new(&py)
        .args([
            "-c",
            "import pddlgym, os; print(os.path.dirname(pddlgym.__file__))",
        ])
        .output()
        .unwrap_or_else(|e| panic!("RELKIN_PYTHON={py} cannot run: {e}"));
    assert!(
        out.status.success(),
        "RELKIN_PYTHON={py} has no pddlgym: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = PathBuf::from(String::from_utf8(out.stdout).expect("utf-8").trim()).join("pddl");
    assert!(dir.is_dir(), "{} is not a folder", dir.display());
    Some(dir)
}

/// The domain files of a folder, sorted by name.
pub fn domain_files(dir: &std::path::Path) -> Vec<PathBuf> {
    relkin_pddl::layout::pddl_files(dir).expect("read dir")
}

/// The problem files of a domain (its `<name>/` and `<name>_test/` folders).
pub fn problem_files(domain: &std::path::Path) -> Vec<PathBuf> {
    let f = relkin_pddl::layout::domain_files(domain).expect("read dir");
    f.train.into_iter().chain(f.test).collect()
}
