//! Integration tests of the harness: config parsing and every validation error, end-to-end runs
//! with a fake deterministic runner (schema, determinism across thread counts), resume after a
//! simulated kill, shards and merge, the Student t quantile, and the SVG output.

#![allow(clippy::float_cmp)]

mod args;
mod common;
mod config;
mod gym;
mod irc;
mod plots;
mod resume;
mod run;
mod shards;
mod stats;
mod summary;
