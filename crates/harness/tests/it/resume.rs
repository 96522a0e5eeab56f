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
fn a_held_lock_blocks_a_second_run_and_a_released_one_does_not() {
    let config = small_config(2);
    let dir = temp_dir("lock");
    std::fs::create_dir_all(&dir).expect("mkdir");
    // A lock held by a live file, as another run holds it.
    let lock_path = dir.join(harness::LOCK_FILE);
    let mut held = std::fs::File::create(&lock_path).expect("create");
    held.try_lock().expect("free");
    let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("locked");
    assert!(
        matches!(&e, HarnessError::FolderLocked { dir: d, pid: None } if d.as_path() == &*dir),
        "{e:?}"
    );
    let message = e.to_string();
    assert!(
        message.contains(&dir.display().to_string())
            && message.contains("another run holds run.lock"),
        "{message}"
    );
    // With the holder's process id written, the message names it.
    writeln!(held, "4242").expect("write");
    let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("locked");
    assert!(matches!(&e, HarnessError::FolderLocked { pid: Some(4242), .. }), "{e:?}");
    assert!(e.to_string().contains("another run (process 4242) holds run.lock"), "{e}");
    assert!(!dir.join("records.jsonl").exists(), "a blocked run writes nothing");

    // Closing the file releases the lock (as the death of its process does): the file left
    // behind, whatever it holds, does not block the next run.
    drop(held);
    assert!(lock_path.exists());
    let report = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect("released");
    assert!(report.is_complete());
    assert!(!lock_path.exists(), "the lock is released after the run");
    for leftover in ["garbage\n", "0\n", "", "4294967295\n"] {
        std::fs::write(&lock_path, leftover).expect("write");
        run_experiment(&config, &FakeRunner, &dir, &options(1)).expect("unlocked leftover");
        assert!(!lock_path.exists());
    }
    // Also after a failing run.
    let failing = |_: &harness::Episode<'_>| -> Result<harness::EpisodeOutcome, std::io::Error> {
        Err(std::io::Error::other("boom"))
    };
    let dir2 = temp_dir("lock-fail");
    run_experiment(&config, &failing, &dir2, &options(1)).expect_err("fails");
    assert!(!dir2.join(harness::LOCK_FILE).exists());
}
