//! Cross-crate tests: the workspace's architecture invariants, checked as ordinary tests.

mod experiment;
mod layering;
mod tidy;

use std::path::{Path, PathBuf};

/// The workspace root (the parent of this package's directory).
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ has a parent").to_path_buf()
}
