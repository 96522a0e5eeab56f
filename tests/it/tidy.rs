//! Tidy checks, run as ordinary tests so that CI needs no extra tooling.
//!
//! * Every Rust source file opens with a `//!` module doc.
//! * No test is skipped with an `ignore` attribute, and no error path is tested with `should_panic`
//!   (assert on the returned error instead).
//! * Every crate opts into the workspace lints.
//! * No source cites the unpublished specification notes (a "spec" section sign: cite the paper's equation
//!   or highway-env's file and function instead) or a commit hash (history belongs in git).

use std::path::{Path, PathBuf};

use super::workspace_root;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.filter_map(Result::ok) {
        let path = entry.path();
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if path.is_dir() {
            if !name.starts_with('.')
                && !name.starts_with("target")
                && name != "proptest-regressions"
            {
                rust_files(&path, out);
            }
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

fn all_sources() -> Vec<PathBuf> {
    let root = workspace_root();
    let mut files = Vec::new();
    for top in ["crates", "xtask", "tests"] {
        rust_files(&root.join(top), &mut files);
    }
    assert!(files.len() >= 8, "found only {} Rust files: is the walk broken?", files.len());
    files
}

#[test]
fn every_rust_file_starts_with_a_module_doc() {
    let missing: Vec<_> = all_sources()
        .into_iter()
        .filter(|p| {
            let text = std::fs::read_to_string(p).unwrap_or_default();
            !text.trim_start().starts_with("//!")
        })
        .collect();
    assert!(missing.is_empty(), "files without a leading `//!` doc: {missing:?}");
}

#[test]
fn no_skipped_tests_and_no_should_panic() {
    // Built from pieces so that this file does not flag itself.
    let banned = [concat!("#[", "ignore"), concat!("#[", "should_panic")];
    let mut offenders = Vec::new();
    for path in all_sources() {
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        for (i, line) in text.lines().enumerate() {
            if banned.iter().any(|b| line.contains(b)) {
                offenders.push(format!("{}:{}", path.display(), i + 1));
            }
        }
    }
    assert!(offenders.is_empty(), "skipped or should_panic tests: {offenders:?}");
}

#[test]
fn every_package_uses_the_workspace_lints() {
    let root = workspace_root();
    let mut manifests: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/ exists")
        .filter_map(Result::ok)
        .map(|e| e.path().join("Cargo.toml"))
        .filter(|p| p.exists())
        .collect();
    manifests.push(root.join("xtask/Cargo.toml"));
    manifests.push(root.join("tests/Cargo.toml"));
    for manifest in manifests {
        let text = std::fs::read_to_string(&manifest).expect("readable manifest");
        let table: toml::Table = text.parse().expect("valid TOML");
        let lints =
            table.get("lints").and_then(|l| l.get("workspace")).and_then(toml::Value::as_bool);
        assert_eq!(lints, Some(true), "{} lacks `[lints] workspace = true`", manifest.display());
    }
}

/// Whether `text` holds the word "commit" followed by a backquoted hexadecimal hash of at
/// least 7 digits.
fn cites_a_commit(text: &str) -> bool {
    let opener = concat!("commit", " `");
    text.match_indices(opener).any(|(i, _)| {
        let rest = &text[i + opener.len()..];
        let digits = rest.bytes().take_while(u8::is_ascii_hexdigit).count();
        digits >= 7 && rest.as_bytes().get(digits) == Some(&b'`')
    })
}

#[test]
fn no_spec_section_or_commit_citations() {
    // Built from pieces so that this file does not flag itself.
    let spec = concat!("spec", " §");
    assert!(cites_a_commit(concat!("at commit", " `57802cf` the")));
    assert!(!cites_a_commit(concat!("commit", " `main` and commit", " `12ab`")));
    let mut offenders = Vec::new();
    for path in all_sources() {
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        for (i, line) in text.lines().enumerate() {
            if line.contains(spec) || cites_a_commit(line) {
                offenders.push(format!("{}:{}", path.display(), i + 1));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "citations of the spec notes or of commits (cite the paper or highway-env's source; \
         history belongs in git): {offenders:?}"
    );
}
