//! Kinds of experiment a sweep cell can run: the extension point of sweeps.
//!
//! A kind names the `experiment` values it runs, declares the parameters it
//! reads (types, ranges, defaults) and runs one cell. The paper's protocols
//! are the built-in kind ([`super::paper::PaperKind`]); the PDDL benchmark
//! domains are meant to become another one, registered with
//! [`Kinds::register`] by whoever links the PDDL crate, without changing the
//! spec format, the runners or the collector.

use super::value::{ParamDef, Params};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// What one cell produced (its files are in the folder it was given).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellOutput {
    /// Deterministic results: the same whatever the machine, thread count
    /// or order of the cells (NaN when undefined).
    pub metrics: BTreeMap<String, f64>,
    /// Times in seconds, kept apart from the metrics (they differ between
    /// runs of the same cell).
    pub timings: BTreeMap<String, f64>,
}

/// Progress of one cell: (steps done, steps in all).
pub type CellProgress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// A kind of experiment (see the module documentation).
pub trait ExperimentKind: Send + Sync {
    /// The kind's name in messages (`paper`).
    fn name(&self) -> &str;
    /// The `experiment` values it runs.
    fn experiments(&self) -> Vec<String>;
    /// The parameters it reads besides `experiment`.
    fn parameters(&self) -> Vec<ParamDef>;
    /// The metrics its cells report as (name, meaning); the first is the
    /// headline one, shown in the plots unless the spec names another.
    fn metrics(&self) -> Vec<(&'static str, &'static str)>;
    /// Run one cell of `experiment` with `params` (every parameter of
    /// [`ExperimentKind::parameters`] resolved), writing its files into
    /// `dir` (an empty folder). Deterministic in `params`. The error is one
    /// readable line.
    fn run(
        &self,
        experiment: &str,
        params: &Params,
        dir: &Path,
        progress: CellProgress<'_>,
    ) -> Result<CellOutput, String>;
}

/// The kinds a sweep knows, in registration order.
#[derive(Clone, Default)]
pub struct Kinds {
    kinds: Vec<Arc<dyn ExperimentKind>>,
}

impl Kinds {
    /// No kinds.
    pub fn empty() -> Kinds {
        Kinds::default()
    }
    /// The built-in kinds: the paper's protocols (chain, furniture,
    /// generalize).
    pub fn builtin() -> Kinds {
        let mut k = Kinds::empty();
        k.register(super::paper::PaperKind);
        k
    }
    /// Add a kind; an `experiment` value it shares with an earlier kind
    /// stays with the earlier one.
    pub fn register(&mut self, kind: impl ExperimentKind + 'static) {
        self.kinds.push(Arc::new(kind));
    }
    /// The kind that runs `experiment`, with its position.
    pub fn find(&self, experiment: &str) -> Option<(usize, &dyn ExperimentKind)> {
        self.kinds
            .iter()
            .enumerate()
            .find(|(_, k)| k.experiments().iter().any(|e| e == experiment))
            .map(|(i, k)| (i, k.as_ref()))
    }
    /// The kind at `index` (from [`Kinds::find`]).
    pub fn get(&self, index: usize) -> Option<&dyn ExperimentKind> {
        self.kinds.get(index).map(|k| k.as_ref())
    }
    /// Every `experiment` value of every kind.
    pub fn experiments(&self) -> Vec<String> {
        self.kinds.iter().flat_map(|k| k.experiments()).collect()
    }
}
