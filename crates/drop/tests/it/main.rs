//! Integration tests of the `drop` planner: the paper's lemma and theorem as properties on random
//! finite MDPs, equality with a naive reference OPD/DROP, the Remark's counterexample, errors.

#![allow(clippy::float_cmp)]

mod common;
mod errors;
mod properties;
mod reference;
mod remark;
mod terminal;
