//! Integration tests of the `interval` crate: ITF1788 conformance vectors and proptest
//! containment properties.

#![allow(clippy::float_cmp)]

mod affine;
mod containment;
mod itf1788;
mod strategies;
mod taylor;
mod vectors;
