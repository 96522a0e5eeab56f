//! Architecture invariant: the crates form layers, and the planners stay generic.
//!
//! `interval` and `mdp` depend on nothing of ours; `drop` only on `mdp`; `traffic` on `interval`
//! and `mdp`; `irc` on `interval`, `mdp` and `drop`; the harness, and the Python extension
//! (`crates/python`, package `robust-control-python`), on all of them. In particular no
//! traffic type can reach `mdp`, `drop` or `irc`, since they cannot name the crate.

use std::collections::BTreeSet;

use super::workspace_root;

const INTERNAL: [&str; 6] = ["interval", "mdp", "drop", "traffic", "irc", "harness"];

/// Crate folders that are not libraries of the layering: the Python extension (a leaf on top,
/// like `xtask`).
const LEAVES: [&str; 1] = ["python"];

/// Internal crates that `krate` lists in `[dependencies]` (dev-dependencies are allowed to differ).
fn internal_deps(krate: &str) -> BTreeSet<String> {
    let path = workspace_root().join("crates").join(krate).join("Cargo.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let manifest: toml::Table = text.parse().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut deps = BTreeSet::new();
    for section in ["dependencies", "build-dependencies"] {
        if let Some(table) = manifest.get(section).and_then(toml::Value::as_table) {
            deps.extend(table.keys().filter(|k| INTERNAL.contains(&k.as_str())).cloned());
        }
    }
    deps
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| (*s).to_owned()).collect()
}

#[test]
fn every_crate_depends_only_on_the_layers_below_it() {
    let allowed: [(&str, &[&str]); 7] = [
        ("interval", &[]),
        ("mdp", &[]),
        ("drop", &["mdp"]),
        ("traffic", &["interval", "mdp"]),
        ("irc", &["interval", "mdp", "drop"]),
        ("harness", &["interval", "mdp", "drop", "traffic", "irc"]),
        ("python", &["interval", "mdp", "drop", "traffic", "irc", "harness"]),
    ];
    for (krate, ok) in allowed {
        let deps = internal_deps(krate);
        let ok = set(ok);
        let extra: Vec<_> = deps.difference(&ok).collect();
        assert!(extra.is_empty(), "crate `{krate}` depends on {extra:?}, which its layer forbids");
    }
}

#[test]
fn table1_irc_runs_through_the_irc_crate() {
    assert!(internal_deps("harness").contains("irc"), "the harness must plan IRC with `irc`");
}

#[test]
fn planners_never_see_traffic() {
    for krate in ["mdp", "drop", "irc"] {
        assert!(!internal_deps(krate).contains("traffic"), "`{krate}` must stay generic");
    }
}

#[test]
fn every_crate_folder_is_listed_in_the_layer_table() {
    let root = workspace_root().join("crates");
    let mut found: Vec<String> = std::fs::read_dir(&root)
        .expect("crates/ exists")
        .filter_map(Result::ok)
        .filter(|e| e.path().join("Cargo.toml").exists())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let mut expected: Vec<String> =
        INTERNAL.iter().chain(&LEAVES).map(|s| (*s).to_owned()).collect();
    expected.sort();
    assert_eq!(found, expected, "a new crate needs a place in the layering (docs/ARCHITECTURE.md)");
}
