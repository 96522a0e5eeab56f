//! Resume after a simulated kill: a runner that dies after k episodes, plus a truncated last
//! line as a SIGKILL mid-write leaves it; the resumed run loses and duplicates nothing and ends
//! with the records and summary of an uninterrupted run.

use std::io::Write as _;
use std::sync::atomic::AtomicUsize;

use harness::{HarnessError, run_experiment};

use crate::common::{
    DyingRunner, FakeRunner, options, read, small_config, sorted_records, temp_dir,
};

#[test]
fn a_killed_run_resumes_without_loss_or_duplicates() {
    let config = small_config(8);
    let reference = temp_dir("uninterrupted");
    run_experiment(&config, &FakeRunner, &reference, &options(2)).expect("reference run");

    for (threads, limit) in [(1, 5), (2, 11), (4, 0)] {
        let dir = temp_dir("killed");
        let dying = DyingRunner { limit, calls: AtomicUsize::new(0) };
        let e = run_experiment(&config, &dying, &dir, &options(threads)).expect_err("killed");
        assert!(matches!(e, HarnessError::Episode { .. }), "{e:?}");
        let written = sorted_records(&dir).len();
        assert_eq!(written, limit, "every successful episode is recorded, no other");
        assert!(dir.join("run.json").exists());
        for name in harness::SUMMARY_FILES {
            assert!(!dir.join(name).exists(), "{name} after an interrupted run");
        }

        // A SIGKILL mid-write: half a record line, no newline.
        let line =
            read(&reference.join("records.jsonl")).lines().last().expect("a line").to_owned();
        let mut f =
            std::fs::OpenOptions::new().append(true).open(dir.join("records.jsonl")).expect("open");
        f.write_all(&line.as_bytes()[..line.len() / 2]).expect("append");
        drop(f);

        let report = run_experiment(&config, &FakeRunner, &dir, &options(threads)).expect("resume");
        assert_eq!((report.reused, report.ran, report.recorded), (limit, 24 - limit, 24));
        let text = read(&dir.join("records.jsonl"));
        assert_eq!(text.lines().count(), 24, "no duplicate, no partial line");
        assert!(text.lines().all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok()));
        assert_eq!(sorted_records(&dir), sorted_records(&reference));
        for name in ["summary.md", "summary.csv", "summary.json", "returns.svg"] {
            assert_eq!(read(&dir.join(name)), read(&reference.join(name)), "{name}");
        }
    }
}

#[test]
fn an_incomplete_run_says_so_and_leaves_no_summary() {
    let config = small_config(4);
    let dir = temp_dir("incomplete");
    let shard = harness::RunOptions { shard: "0/2".parse().expect("valid"), ..options(2) };
    let report = run_experiment(&config, &FakeRunner, &dir, &shard).expect("shard run");
    assert!(!report.is_complete());
    assert_eq!((report.recorded, report.expected), (6, 12));
    assert!(
        report.status().contains("incomplete") && report.status().contains("6 of 12"),
        "{}",
        report.status()
    );
    let e = harness::summarize_dir(&dir).expect_err("incomplete");
    assert!(matches!(e, HarnessError::Incomplete { recorded: 6, expected: 12 }), "{e:?}");
    assert!(dir.join("records.jsonl").exists() && dir.join("run.json").exists());
    for name in harness::SUMMARY_FILES {
        assert!(!dir.join(name).exists(), "{name}");
    }
    // Running the other shard into the same folder completes it.
    let other = harness::RunOptions { shard: "1/2".parse().expect("valid"), ..options(2) };
    let report = run_experiment(&config, &FakeRunner, &dir, &other).expect("other shard");
    assert!(report.is_complete());
    assert_eq!((report.reused, report.ran), (6, 6));
}

#[test]
fn a_live_lock_blocks_a_second_run_and_a_stale_one_is_taken_over() {
    let config = small_config(2);
    let dir = temp_dir("lock");
    std::fs::create_dir_all(&dir).expect("mkdir");
    // A lock held by a live process (this one, as if another run of it were active).
    std::fs::write(dir.join(harness::LOCK_FILE), format!("{}\n", std::process::id()))
        .expect("write");
    let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("locked");
    assert!(
        matches!(&e, HarnessError::FolderLocked { pid, .. } if *pid == std::process::id()),
        "{e:?}"
    );
    assert!(e.to_string().contains("run.lock"), "{e}");
    assert!(!dir.join("records.jsonl").exists(), "a blocked run writes nothing");

    // A lock file that holds no process id is reported as such (not as "process 0"), and left.
    for (garbage, shown) in
        [("garbage\n", "garbage\\n"), ("0\n", "0\\n"), ("", ""), ("\u{e9}\u{1}x", "\u{e9}\\u{1}x")]
    {
        std::fs::write(dir.join(harness::LOCK_FILE), garbage).expect("write");
        let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("garbage lock");
        assert!(
            matches!(&e, HarnessError::InvalidLock { content, .. } if content == shown),
            "{e:?}"
        );
        let message = e.to_string();
        assert!(
            message.contains(&format!("run.lock holds \"{shown}\", not the process id"))
                && !message.contains("process 0"),
            "{message}"
        );
        assert!(dir.join(harness::LOCK_FILE).exists());
    }
    let long = "x".repeat(100);
    std::fs::write(dir.join(harness::LOCK_FILE), &long).expect("write");
    let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("garbage lock");
    assert!(e.to_string().contains(&format!("\"{}...\"", "x".repeat(40))), "{e}");

    // Where liveness can be checked (/proc), a lock whose process is gone is stale.
    if std::path::Path::new("/proc/self").exists() {
        std::fs::write(dir.join(harness::LOCK_FILE), "4294967295\n").expect("write");
        let report = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect("stale lock");
        assert!(report.is_complete());
    } else {
        std::fs::remove_file(dir.join(harness::LOCK_FILE)).expect("rm");
        run_experiment(&config, &FakeRunner, &dir, &options(1)).expect("unlocked");
    }
    assert!(!dir.join(harness::LOCK_FILE).exists(), "the lock is released after the run");
    // Also after a failing run.
    let failing = |_: &harness::Episode<'_>| -> Result<harness::EpisodeOutcome, std::io::Error> {
        Err(std::io::Error::other("boom"))
    };
    let dir2 = temp_dir("lock-fail");
    run_experiment(&config, &failing, &dir2, &options(1)).expect_err("fails");
    assert!(!dir2.join(harness::LOCK_FILE).exists());
}
