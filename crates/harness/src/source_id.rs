//! The identity of the source code a build runs: a hash of the workspace crates' sources,
//! computed by the build script (which `include!`s this file) and part of the run fingerprint,
//! so that records written by one version of the code are never resumed or merged by another.
//!
//! Only what can change an episode is hashed: every file under each listed crate's `src/`
//! (recursively), its `Cargo.toml`, and the workspace's `Cargo.lock` (the dependencies'
//! versions, which fix the random streams). Paths are taken relative to the workspace root and
//! sorted, and both the path and the bytes of every file are hashed, so the identity is the
//! same on every machine with the same sources, whatever the checkout's location or the file
//! system's order.

use std::path::{Path, PathBuf};

/// The crates whose sources make the identity (directories under `crates/`, then the
/// workspace's `xtask`, which parses the experiment's command line).
pub(crate) const SOURCE_CRATES: [&str; 7] = [
    "crates/interval",
    "crates/mdp",
    "crates/drop",
    "crates/traffic",
    "crates/irc",
    "crates/harness",
    "xtask",
];

/// The offset basis of 64-bit FNV-1a (the hash of no bytes).
pub(crate) const FNV_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// 64-bit FNV-1a over `bytes`, continuing from `h` ([`FNV_BASIS`] to start).
pub(crate) fn fnv1a64_from(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Every file under `dir`, recursively (a missing directory has none).
fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files_under(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// The files the identity covers, for the workspace at `root`, sorted by their path relative
/// to `root` (with `/` separators).
pub(crate) fn source_files(root: &Path, crates: &[&str]) -> Vec<(String, PathBuf)> {
    let mut files = Vec::new();
    for c in crates {
        let dir = root.join(c);
        files_under(&dir.join("src"), &mut files);
        files.push(dir.join("Cargo.toml"));
    }
    files.push(root.join("Cargo.lock"));
    let mut named: Vec<(String, PathBuf)> = files
        .into_iter()
        .filter(|p| p.is_file())
        .map(|p| {
            let rel = p.strip_prefix(root).unwrap_or(&p);
            let name: Vec<String> =
                rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
            (name.join("/"), p)
        })
        .collect();
    named.sort();
    named
}

/// The identity of the sources at `root`: 16 hex digits of FNV-1a over every covered file's
/// relative path, length and bytes (unreadable files count as empty).
pub(crate) fn source_id(root: &Path, crates: &[&str]) -> String {
    let mut h = FNV_BASIS;
    for (name, path) in source_files(root, crates) {
        let bytes = std::fs::read(&path).unwrap_or_default();
        h = fnv1a64_from(h, name.as_bytes());
        h = fnv1a64_from(h, &[0]);
        h = fnv1a64_from(h, &(bytes.len() as u64).to_le_bytes());
        h = fnv1a64_from(h, &bytes);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch workspace under the system temp folder (removed on drop).
    struct Scratch(PathBuf);

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn scratch(tag: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("harness-source-id-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        Scratch(dir)
    }

    fn write(root: &Path, rel: &str, text: &str) {
        let p = root.join(rel);
        std::fs::create_dir_all(p.parent().expect("parent")).expect("dirs");
        std::fs::write(p, text).expect("write");
    }

    const CRATES: [&str; 2] = ["crates/a", "crates/b"];

    fn tree(root: &Path) {
        write(root, "crates/a/src/lib.rs", "pub fn a() {}");
        write(root, "crates/a/src/deep/m.rs", "const X: u8 = 1;");
        write(root, "crates/a/Cargo.toml", "[package]");
        write(root, "crates/b/src/lib.rs", "pub fn b() {}");
        write(root, "Cargo.lock", "version = 4");
    }

    #[test]
    fn the_identity_follows_the_sources_and_only_them() {
        let (s1, s2) = (scratch("one"), scratch("two"));
        tree(&s1.0);
        tree(&s2.0);
        let id = source_id(&s1.0, &CRATES);
        assert_eq!(id.len(), 16);
        assert!(id.bytes().all(|b| b.is_ascii_hexdigit()));
        // Same sources elsewhere: same identity.
        assert_eq!(source_id(&s2.0, &CRATES), id);
        // Files outside `src/`, the manifests and the lock file do not count.
        write(&s2.0, "crates/a/tests/t.rs", "#[test] fn t() {}");
        write(&s2.0, "README.md", "text");
        assert_eq!(source_id(&s2.0, &CRATES), id);
        // A changed byte, a new source file, a renamed one, a changed lock file: new identity.
        let changes: [(&str, &str); 4] = [
            ("crates/a/src/deep/m.rs", "const X: u8 = 2;"),
            ("crates/b/src/extra.rs", ""),
            ("crates/a/Cargo.toml", "[package]\nname = \"a\""),
            ("Cargo.lock", "version = 3"),
        ];
        for (rel, text) in changes {
            let s = scratch("change");
            tree(&s.0);
            write(&s.0, rel, text);
            assert_ne!(source_id(&s.0, &CRATES), id, "{rel}");
        }
        let s = scratch("rename");
        tree(&s.0);
        std::fs::rename(s.0.join("crates/b/src/lib.rs"), s.0.join("crates/b/src/main.rs"))
            .expect("rename");
        assert_ne!(source_id(&s.0, &CRATES), id);
    }

    #[test]
    fn files_are_listed_relative_and_sorted() {
        let s = scratch("list");
        tree(&s.0);
        let names: Vec<String> = source_files(&s.0, &CRATES).into_iter().map(|(n, _)| n).collect();
        assert_eq!(
            names,
            [
                "Cargo.lock",
                "crates/a/Cargo.toml",
                "crates/a/src/deep/m.rs",
                "crates/a/src/lib.rs",
                "crates/b/src/lib.rs"
            ]
        );
    }

    #[test]
    fn this_build_is_identified_by_the_workspace_sources() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let names: Vec<String> =
            source_files(&root, &SOURCE_CRATES).into_iter().map(|(n, _)| n).collect();
        for f in ["Cargo.lock", "crates/traffic/src/lib.rs", "crates/harness/src/config.rs"] {
            assert!(names.iter().any(|n| n == f), "{f} not covered");
        }
        assert!(!names.iter().any(|n| n.contains("/tests/") || n.contains("/benches/")));
        // (Cargo reruns the build script when a covered file changes, so the sources the test
        // sees are the build's.)
        assert_eq!(crate::SOURCE_ID, source_id(&root, &SOURCE_CRATES));
    }
}
