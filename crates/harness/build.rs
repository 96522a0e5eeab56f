//! Computes the identity of the workspace's sources (`src/source_id.rs`, shared with the crate's tests) for the run
//! fingerprint, and asks cargo to rerun when any covered file changes.

#[allow(dead_code)]
#[path = "src/source_id.rs"]
mod source_id;

use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    // The workspace root is two levels up (crates/harness); outside a workspace checkout (the
    // crate alone), the crate's own sources are the identity.
    let workspace = manifest.join("../..");
    let (root, crates): (PathBuf, Vec<&str>) =
        if workspace.join("crates/harness/Cargo.toml").is_file() {
            (workspace, source_id::SOURCE_CRATES.to_vec())
        } else {
            (manifest, vec!["."])
        };
    for c in &crates {
        let dir = root.join(c);
        println!("cargo::rerun-if-changed={}", dir.join("src").display());
        println!("cargo::rerun-if-changed={}", dir.join("Cargo.toml").display());
    }
    println!("cargo::rerun-if-changed={}", root.join("Cargo.lock").display());
    println!("cargo::rustc-env=HARNESS_SOURCE_ID={}", source_id::source_id(&root, &crates));
}
