//! Shards and merge: two shards merged equal the unsharded run; merge checks fingerprints and
//! conflicting duplicates.

use harness::{HarnessError, RunOptions, merge, run_experiment};

use crate::common::{FakeRunner, options, read, small_config, sorted_records, temp_dir};

fn shard_opts(s: &str) -> RunOptions {
    RunOptions { shard: s.parse().expect("valid shard"), ..options(2) }
}

#[test]
fn two_merged_shards_equal_the_unsharded_run() {
    let config = small_config(9);
    let whole = temp_dir("whole");
    run_experiment(&config, &FakeRunner, &whole, &options(2)).expect("whole run");
    let (s0, s1) = (temp_dir("shard0"), temp_dir("shard1"));
    let r0 = run_experiment(&config, &FakeRunner, &s0, &shard_opts("0/2")).expect("shard 0");
    let r1 = run_experiment(&config, &FakeRunner, &s1, &shard_opts("1/2")).expect("shard 1");
    assert_eq!((r0.ran, r1.ran), (15, 12)); // episodes 0,2,4,6,8 and 1,3,5,7 for 3 agents
    assert!(sorted_records(&s0).iter().all(|r| r.episode % 2 == 0));
    assert!(sorted_records(&s1).iter().all(|r| r.episode % 2 == 1));

    let out = temp_dir("merged");
    // One folder and one records file as inputs.
    let report = merge(&[s0.to_path_buf(), s1.join("records.jsonl")], &out).expect("merge");
    assert!(report.is_complete(), "{}", report.status());
    assert_eq!(report.recorded, 27);
    assert_eq!(sorted_records(&out), sorted_records(&whole));
    // Bit for bit: the merged records file (re-serialised from parsed records) has the same lines
    // as the unsharded run's (serialised from the runner's values), and the rewards read back are
    // the runner's, to the bit.
    let lines = |dir: &std::path::Path| {
        let mut l: Vec<String> = read(&dir.join("records.jsonl")).lines().map(Into::into).collect();
        l.sort();
        l
    };
    let (merged, unsharded) = (lines(&out), lines(&whole));
    assert_eq!(merged.len(), unsharded.len());
    for (m, u) in merged.iter().zip(&unsharded) {
        assert_eq!(m, u, "a merged record differs from the unsharded run's");
    }
    for record in sorted_records(&out) {
        let agent = config.agent(&record.agent).expect("an agent of the config");
        let episode = harness::Episode {
            agent,
            profile: agent.profile_or(config.experiment.profile),
            index: record.episode,
            seed: record.seed,
            decisions: config.experiment.decisions,
        };
        let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&record.rewards), bits(&FakeRunner::outcome(&episode).rewards));
    }
    for name in ["summary.md", "summary.csv", "summary.json", "returns.svg"] {
        assert_eq!(read(&out.join(name)), read(&whole.join(name)), "{name}");
    }
    assert_eq!(read(&out.join("run.json")), read(&whole.join("run.json")));

    // Merging again into the same output is refused (it is not an input) ...
    let e = merge(&[s0.to_path_buf(), s1.to_path_buf()], &out).expect_err("output not empty");
    assert!(matches!(e, HarnessError::OutputNotEmpty { .. }), "{e:?}");
    // ... but identical duplicates are accepted when the output is an input.
    let again = merge(&[out.to_path_buf(), s0.to_path_buf(), s1.to_path_buf()], &out)
        .expect("idempotent merge");
    assert_eq!(again.recorded, 27);
    assert_eq!(sorted_records(&out), sorted_records(&whole));
    // A single shard merges into an incomplete folder, without summary.
    let partial = temp_dir("partial");
    let report = merge(&[s1.to_path_buf()], &partial).expect("partial merge");
    assert!(!report.is_complete() && !partial.join("summary.md").exists());
}

#[test]
fn merge_rejects_other_configs_conflicts_and_no_input() {
    let config = small_config(4);
    let a = temp_dir("merge-a");
    run_experiment(&config, &FakeRunner, &a, &shard_opts("0/2")).expect("shard");
    let mut other = config.clone();
    other.experiment.seed = 8;
    let b = temp_dir("merge-b");
    run_experiment(&other, &FakeRunner, &b, &shard_opts("1/2")).expect("shard of another config");
    let e = merge(&[a.to_path_buf(), b.to_path_buf()], &temp_dir("merge-out"))
        .expect_err("fingerprints differ");
    let HarnessError::MergeFingerprintMismatch { expected, found, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((expected.clone(), found.clone()), (config.fingerprint(), other.fingerprint()));
    assert!(
        e.to_string().contains(&config.fingerprint())
            && e.to_string().contains(&other.fingerprint())
    );

    // A copy of shard a with one reward changed conflicts with a.
    let c = temp_dir("merge-c");
    std::fs::create_dir_all(&c).expect("mkdir");
    std::fs::copy(a.join("run.json"), c.join("run.json")).expect("copy");
    let text = read(&a.join("records.jsonl"));
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut rec: harness::EpisodeRecord = serde_json::from_str(&lines[0]).expect("record");
    rec.rewards[0] *= 0.5;
    rec.total_return = rec.rewards.iter().sum();
    lines[0] = serde_json::to_string(&rec).expect("json");
    std::fs::write(c.join("records.jsonl"), lines.join("\n") + "\n").expect("write");
    let e =
        merge(&[a.to_path_buf(), c.to_path_buf()], &temp_dir("merge-out2")).expect_err("conflict");
    assert!(
        matches!(&e, HarnessError::ConflictingRecords { agent, episode, .. } if *agent == rec.agent && *episode == rec.episode),
        "{e:?}"
    );
    // Only the planning time differs: the same outcome, accepted.
    let mut same: harness::EpisodeRecord =
        serde_json::from_str(text.lines().next().expect("line")).expect("record");
    same.planning_seconds += 1.0;
    lines[0] = serde_json::to_string(&same).expect("json");
    std::fs::write(c.join("records.jsonl"), lines.join("\n") + "\n").expect("write");
    let out3 = temp_dir("merge-out3");
    assert_eq!(
        merge(&[a.to_path_buf(), c.to_path_buf()], &out3).expect("same outcomes").recorded,
        6
    );

    assert!(matches!(merge(&[], &temp_dir("merge-none")), Err(HarnessError::NothingToMerge)));
    let no_manifest = temp_dir("merge-nomanifest");
    std::fs::create_dir_all(&no_manifest).expect("mkdir");
    let e = merge(&[no_manifest.to_path_buf()], &temp_dir("merge-out4")).expect_err("no manifest");
    assert!(matches!(e, HarnessError::MissingManifest { .. }), "{e:?}");
}
