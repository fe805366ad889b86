//! pddlgym's folder layout: domains `<dir>/<name>.pddl`, their training
//! problems in `<dir>/<name>/` and test problems in `<dir>/<name>_test/`.
//! Files are sorted by name (as pddlgym sorts them, so index `k` here is
//! pddlgym's `fix_problem_index(k)`).

use std::path::{Path, PathBuf};

/// The `.pddl` files of a folder, sorted by name (none if it is missing).
pub fn pddl_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.is_file() && p.extension().is_some_and(|x| x == "pddl") {
            v.push(p);
        }
    }
    v.sort();
    Ok(v)
}

/// A domain file and its problems.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DomainFiles {
    /// The domain's name: its file stem.
    pub name: String,
    /// The domain file.
    pub domain: PathBuf,
    /// `<name>/*.pddl`.
    pub train: Vec<PathBuf>,
    /// `<name>_test/*.pddl`.
    pub test: Vec<PathBuf>,
}

/// The problems of a domain file in pddlgym's layout.
pub fn domain_files(domain: &Path) -> std::io::Result<DomainFiles> {
    let name = domain
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let dir = domain.parent().unwrap_or(Path::new("."));
    Ok(DomainFiles {
        train: pddl_files(&dir.join(&name))?,
        test: pddl_files(&dir.join(format!("{name}_test")))?,
        domain: domain.to_path_buf(),
        name,
    })
}

/// Every domain of a folder in pddlgym's layout, by name.
pub fn domains_in(dir: &Path) -> std::io::Result<Vec<DomainFiles>> {
    pddl_files(dir)?.iter().map(|d| domain_files(d)).collect()
}
