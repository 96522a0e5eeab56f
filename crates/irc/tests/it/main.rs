//! Integration tests of `irc`: Property 1, predictor soundness, the searches and error paths, on
//! the uncertain-gain system (where the exact robust value is known) and small test systems.

#![allow(clippy::float_cmp)]

mod errors;
mod partition;
mod property1;
mod searches;
mod support;
