//! The native module `relkin._relkin` of the Python package `relkin`: thin
//! bindings over the relkin crates (relkin-engine, relkin-rules,
//! relkin-pddl, relkin-plan, relkin-sim, relkin-agents, relkin-lab). Every
//! call goes to the same library function the command line uses; Python
//! values are converted to engine facts directly (no text in between but
//! for literals given as strings). The package's Python modules
//! (`python/relkin/`) re-export these and add `relkin.pddlgym` and
//! `relkin.amlgym`.
#![warn(missing_docs)]

mod data;
mod errors;
mod learn;
mod model;
mod pddl;
mod plan;
mod rules;
mod sim;
mod vocab;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _relkin(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ParseError", py.get_type::<errors::ParseError>())?;
    m.add_class::<vocab::Vocabulary>()?;
    m.add_class::<vocab::State>()?;
    m.add_class::<data::Experience>()?;
    m.add_class::<rules::RuleSet>()?;
    m.add_class::<rules::Rule>()?;
    m.add_class::<rules::Outcome>()?;
    m.add_class::<learn::StopReason>()?;
    m.add_class::<learn::ScoreParts>()?;
    m.add_class::<learn::LearnReport>()?;
    m.add_class::<learn::Cover>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::Prediction>()?;
    m.add_class::<plan::PlanReport>()?;
    m.add_class::<pddl::PddlDomain>()?;
    m.add_class::<sim::ChainWorld>()?;
    m.add_class::<sim::FurnitureWorld>()?;
    m.add_class::<sim::Agent>()?;
    m.add_function(wrap_pyfunction!(vocab::load_symbols, m)?)?;
    m.add_function(wrap_pyfunction!(vocab::load_state, m)?)?;
    m.add_function(wrap_pyfunction!(data::load_experiences, m)?)?;
    m.add_function(wrap_pyfunction!(data::save_experiences, m)?)?;
    m.add_function(wrap_pyfunction!(rules::load_rules, m)?)?;
    m.add_function(wrap_pyfunction!(learn::learn, m)?)?;
    m.add_function(wrap_pyfunction!(learn::score, m)?)?;
    m.add_function(wrap_pyfunction!(learn::cover, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(pddl::load_domain, m)?)?;
    m.add_function(wrap_pyfunction!(pddl::pddlgym_state, m)?)?;
    m.add_function(wrap_pyfunction!(pddl::pddlgym_experiences, m)?)?;
    m.add("LEARN_DOC", learn::learn_doc())?;
    m.add("SCORE_DOC", learn::score_doc())?;
    let options: Vec<(&str, &str, Option<&str>, &str)> = relkin_rules::options::LEARN
        .iter()
        .map(|o| (o.name, o.flag, o.default, o.help))
        .collect();
    m.add("LEARN_OPTIONS", options)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
