//! Integration tests of the traffic crate: differential replays of the highway-env reference
//! recordings, the roundabout MDP and its hooks, errors, and property tests.

mod errors;
mod prediction;
mod prediction_compat;
mod props;
mod reference;
mod roundabout;

use std::path::PathBuf;

/// The copied reference recordings.
fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

/// Parses one recording of the reference set.
fn recording(era: &str, name: &str) -> traffic::Recording {
    let path = data_dir().join(era).join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    traffic::Recording::parse(name, &text, None).unwrap_or_else(|e| panic!("{e}"))
}
