//! The PDDL/PPDDL reader (`relkin_pddl`): domain and problem parsing, the
//! printer's round trip, resolution and the exact rules. Input: a domain, or
//! a domain, a NUL byte and a problem. See `relkin_fuzz::pddl`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| relkin_fuzz::pddl::run(data));
