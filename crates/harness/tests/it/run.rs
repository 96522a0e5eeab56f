//! End-to-end runs with the fake runner: the output files' schema, the summary's agreement across
//! formats and with the records, determinism across thread counts, fingerprint and runner errors.

use std::collections::BTreeSet;

use harness::{
    Episode, EpisodeOutcome, HarnessError, Manifest, RunOptions, Shard, Summary, episode_seed,
    run_experiment, summarize_dir,
};

use crate::common::{FakeRunner, options, read, small_config, sorted_records, temp_dir};

#[test]
fn a_run_writes_records_manifest_and_summaries_that_agree() {
    let config = small_config(12);
    let dir = temp_dir("e2e");
    let report = run_experiment(&config, &FakeRunner, &dir, &options(2)).expect("run");
    assert_eq!((report.expected, report.recorded, report.ran, report.reused), (36, 36, 36, 0));
    assert!(report.is_complete(), "{}", report.status());
    assert!(report.status().contains("complete: wrote summary.md"), "{}", report.status());

    // Every JSONL line parses with exactly the expected fields and consistent values.
    let text = read(&dir.join("records.jsonl"));
    assert_eq!(text.lines().count(), 36);
    assert!(text.ends_with('\n'));
    let mut keys = BTreeSet::new();
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        let obj = v.as_object().expect("an object");
        let fields: BTreeSet<&str> = obj.keys().map(String::as_str).collect();
        assert_eq!(
            fields,
            BTreeSet::from([
                "agent",
                "episode",
                "seed",
                "fingerprint",
                "return",
                "crashed",
                "decisions",
                "time_s",
                "rewards"
            ])
        );
        let agent = obj["agent"].as_str().expect("agent is a string");
        let episode = obj["episode"].as_u64().expect("episode is an integer");
        assert_eq!(obj["seed"].as_u64(), Some(episode_seed(7, episode)));
        assert_eq!(obj["fingerprint"].as_str(), Some(config.fingerprint().as_str()));
        let rewards: Vec<f64> = obj["rewards"]
            .as_array()
            .expect("array")
            .iter()
            .map(|r| r.as_f64().expect("number"))
            .collect();
        assert_eq!(obj["decisions"].as_u64(), Some(rewards.len() as u64));
        let sum: f64 = rewards.iter().sum();
        assert!((obj["return"].as_f64().expect("number") - sum).abs() < 1e-12);
        assert!(obj["crashed"].is_boolean() && obj["time_s"].as_f64().is_some_and(|t| t > 0.0));
        assert!(keys.insert((agent.to_owned(), episode)), "duplicate {agent} {episode}");
    }
    assert_eq!(keys.len(), 36);

    // The manifest names the fingerprint and holds the normalised config.
    let manifest = Manifest::load(&dir).expect("readable").expect("present");
    assert_eq!(manifest.fingerprint, config.fingerprint());
    assert_eq!(manifest.config(&dir).expect("parses"), config);

    // The summary files exist and agree with each other and with the records.
    let summary = report.summary.expect("complete");
    let json: Summary =
        serde_json::from_str(&read(&dir.join("summary.json"))).expect("summary.json parses");
    assert_eq!(json, summary);
    assert_eq!(summarize_dir(&dir).expect("summarise"), summary);
    let csv = read(&dir.join("summary.csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header.len(), 21);
    let col = |name: &str| header.iter().position(|h| *h == name).expect("column");
    let records = sorted_records(&dir);
    for (a, agent) in summary.agents.iter().enumerate() {
        let returns: Vec<f64> =
            records.iter().filter(|r| r.agent == agent.agent).map(|r| r.total_return).collect();
        assert_eq!(returns.len(), 12);
        let mean = returns.iter().sum::<f64>() / 12.0;
        let worst = returns.iter().copied().fold(f64::INFINITY, f64::min);
        let crashes = records.iter().filter(|r| r.agent == agent.agent && r.crashed).count();
        assert!((agent.mean - mean).abs() < 1e-12 && agent.worst == worst);
        assert_eq!(agent.crashes, crashes);
        let std = agent.std.expect("n = 12");
        let half = 2.200_985_160_082_949 * std / 12f64.sqrt(); // t(0.975, 11)
        assert!((agent.ci_high.expect("ci") - agent.mean - half).abs() < 1e-9);
        assert!((agent.mean - agent.ci_low.expect("ci") - half).abs() < 1e-9);
        let ms = 1e3
            * records
                .iter()
                .filter(|r| r.agent == agent.agent)
                .map(|r| r.planning_seconds)
                .sum::<f64>()
            / records.iter().filter(|r| r.agent == agent.agent).map(|r| r.decisions).sum::<usize>()
                as f64;
        assert!((agent.ms_per_decision.expect("decisions made") - ms).abs() < 1e-9);
        // CSV row: same numbers (full precision), quoted name.
        let row = lines.next().expect("a row per agent");
        let cells = split_csv(row);
        assert_eq!(cells.len(), 21, "{row}");
        assert_eq!(cells[col("agent")], agent.agent);
        assert_eq!(cells[col("mean")].parse::<f64>().expect("mean"), agent.mean);
        assert_eq!(cells[col("worst")].parse::<f64>().expect("worst"), agent.worst);
        assert_eq!(cells[col("crashes")].parse::<usize>().expect("crashes"), agent.crashes);
        let paper = cells[col("paper_mean")].clone();
        assert_eq!(paper.parse::<f64>().ok(), agent.paper.map(|p| p.mean), "agent {a}");
    }
    assert!(lines.next().is_none());
    // The Markdown and terminal tables name every agent and the paper's numbers.
    let md = read(&dir.join("summary.md"));
    let table = summary.format_table();
    for agent in &summary.agents {
        assert!(md.contains(&agent.agent.replace('|', "\\|")) && table.contains(&agent.agent));
    }
    assert!(md.contains("| 9.83 |") && md.contains("10.84 ± 0.16"), "{md}");
    assert!(table.contains("paper mean ± std") && table.contains("9.83"), "{table}");
    assert_eq!(md.lines().filter(|l| l.starts_with('|')).count(), 2 + 3);
}

#[test]
fn json_floats_parse_to_the_nearest_double() {
    // Numbers that serde_json's default parser reads one ulp off (found by the tests below,
    // without serde_json's float_roundtrip feature); std's parser is correctly rounded.
    for text in [
        "0.9301025776503603",
        "0.9134536512455549",
        "0.9148288879695379",
        "3.8254364754667396",
        "1.0683103974837171e-252",
    ] {
        let exact: f64 = text.parse().expect("a number");
        let json: f64 = serde_json::from_str(text).expect("a JSON number");
        assert_eq!(json.to_bits(), exact.to_bits(), "{text}");
        assert_eq!(serde_json::to_string(&exact).expect("serialises"), text);
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

    /// A record's floats (rewards, return, time) read back to the bit. Every float is finite
    /// and drawn on its own: a record's return is the sum of rewards in [0, 1], always finite,
    /// while the sum of arbitrary finite floats can overflow to infinity, which JSON cannot
    /// hold (this strategy once drew such sums: seen in 1 of 5 runs).
    #[test]
    fn records_round_trip_bit_for_bit(
        rewards in proptest::collection::vec(proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO, 1..12),
        total_return in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        time in 0.0f64..1e4,
    ) {
        let record = harness::EpisodeRecord {
            agent: "A".into(),
            episode: 1,
            seed: 2,
            fingerprint: "0123456789abcdef".into(),
            total_return,
            crashed: false,
            decisions: rewards.len(),
            planning_seconds: time,
            rewards,
        };
        let back: harness::EpisodeRecord =
            serde_json::from_str(&serde_json::to_string(&record).expect("serialises")).expect("parses");
        let bits = |r: &harness::EpisodeRecord| {
            let mut b: Vec<u64> = r.rewards.iter().map(|x| x.to_bits()).collect();
            b.extend([r.total_return.to_bits(), r.planning_seconds.to_bits()]);
            b
        };
        proptest::prop_assert_eq!(bits(&back), bits(&record));
    }
}

/// Splits one CSV row (RFC 4180 quoting).
fn split_csv(row: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = row.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                cells.last_mut().expect("a cell").push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(String::new()),
            (c, _) => cells.last_mut().expect("a cell").push(c),
        }
    }
    cells
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let config = small_config(10);
    let mut outputs = Vec::new();
    for threads in [1, 2, 4] {
        let dir = temp_dir(&format!("threads{threads}"));
        let report = run_experiment(&config, &FakeRunner, &dir, &options(threads)).expect("run");
        let summary = report.summary.expect("complete");
        outputs.push((
            sorted_records(&dir),
            summary,
            read(&dir.join("summary.md")),
            read(&dir.join("summary.csv")),
            read(&dir.join("summary.json")),
            read(&dir.join("returns.svg")),
        ));
    }
    assert_eq!(outputs[0].0.len(), 30);
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[0], outputs[2]);
}

#[test]
fn every_agent_faces_the_same_seeds_and_its_own_profile() {
    let config = small_config(4);
    let seen = std::sync::Mutex::new(Vec::new());
    let runner = |ep: &Episode<'_>| -> Result<EpisodeOutcome, std::io::Error> {
        seen.lock().expect("lock").push((
            ep.agent.name.clone(),
            ep.index,
            ep.seed,
            ep.profile,
            ep.decisions,
        ));
        Ok(FakeRunner::outcome(ep))
    };
    let dir = temp_dir("seeds");
    run_experiment(&config, &runner, &dir, &options(2)).expect("run");
    let mut seen = seen.into_inner().expect("lock");
    seen.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    assert_eq!(seen.len(), 12);
    for (name, index, seed, profile, decisions) in &seen {
        assert_eq!(*seed, episode_seed(7, *index));
        assert_eq!(*decisions, 5);
        let expected =
            if name == "DROP" { traffic::Profile::V1_12 } else { traffic::Profile::V2018 };
        assert_eq!(*profile, expected);
    }
}

#[test]
fn resuming_with_another_config_names_both_fingerprints() {
    let config = small_config(3);
    let dir = temp_dir("fingerprint");
    run_experiment(&config, &FakeRunner, &dir, &options(1)).expect("run");
    let mut other = config.clone();
    other.agents[0].gamma = 0.95;
    let e = run_experiment(&other, &FakeRunner, &dir, &options(1)).expect_err("other config");
    let HarnessError::FingerprintMismatch { expected, found, .. } = &e else { panic!("{e:?}") };
    assert_eq!(
        (expected.as_str(), found.as_str()),
        (other.fingerprint().as_str(), config.fingerprint().as_str())
    );
    let message = e.to_string();
    assert!(
        message.contains(&config.fingerprint()) && message.contains(&other.fingerprint()),
        "{message}"
    );
}

#[test]
fn resuming_refuses_records_written_under_another_config() {
    // Same agent names, episodes and seed; only one agent's γ differs, so the other run's records
    // would pass every other check.
    let config = small_config(3);
    let mut other = config.clone();
    other.agents[0].gamma = 0.95;
    let (dir, foreign) = (temp_dir("mixed"), temp_dir("mixed-other"));
    // Episodes 0 and 2 of this config; then a record of episode 1 from the other run, which
    // nothing else would tell apart from one of this run.
    let half = RunOptions { shard: "0/2".parse().expect("valid"), ..options(1) };
    run_experiment(&config, &FakeRunner, &dir, &half).expect("run");
    run_experiment(&other, &FakeRunner, &foreign, &options(1)).expect("run of the other config");
    let own = read(&dir.join("records.jsonl"));
    assert_eq!(own.lines().count(), 6);
    let theirs = read(&foreign.join("records.jsonl"));
    let line = theirs.lines().find(|l| l.contains("\"episode\":1,")).expect("episode 1");
    std::fs::write(dir.join("records.jsonl"), format!("{own}{line}\n")).expect("write");
    let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("foreign record");
    let HarnessError::RecordFingerprintMismatch { line: 7, expected, found, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((expected.clone(), found.clone()), (config.fingerprint(), other.fingerprint()));
    let message = e.to_string();
    assert!(
        message.contains(&config.fingerprint())
            && message.contains(&other.fingerprint())
            && message.contains(":7:"),
        "{message}"
    );
    // The same for a merge of that folder and for a summary of it.
    let e = harness::merge(&[dir.to_path_buf()], &temp_dir("mixed-merged")).expect_err("merge");
    assert!(matches!(e, HarnessError::RecordFingerprintMismatch { line: 7, .. }), "{e:?}");
    let e = summarize_dir(&dir).expect_err("summary");
    assert!(matches!(e, HarnessError::RecordFingerprintMismatch { line: 7, .. }), "{e:?}");
}

#[test]
fn records_without_a_manifest_and_foreign_records_are_rejected() {
    let config = small_config(3);
    let dir = temp_dir("foreign");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(dir.join("records.jsonl"), "").expect("write");
    let e = run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("no manifest");
    assert!(matches!(e, HarnessError::MissingManifest { .. }), "{e:?}");
    std::fs::remove_file(dir.join("records.jsonl")).expect("rm");

    // A record with a wrong seed, a complete garbage line, an unknown agent: each names its line.
    run_experiment(&config, &FakeRunner, &dir, &options(1)).expect("run");
    let good = read(&dir.join("records.jsonl"));
    let first = good.lines().next().expect("a line").to_owned();
    for (bad, needle) in [
        (first.replacen("\"seed\":", "\"seed\":1", 1), "seed"),
        ("{not json}".to_owned(), "line"),
        (first.replacen("\"agent\":\"", "\"agent\":\"X", 1), "not in the config"),
        (first.replacen("\"decisions\":", "\"decisions\":9", 1), "decisions"),
    ] {
        std::fs::write(dir.join("records.jsonl"), format!("{good}{bad}\n")).expect("write");
        let e =
            run_experiment(&config, &FakeRunner, &dir, &options(1)).expect_err("invalid record");
        assert!(matches!(&e, HarnessError::InvalidRecord { line: 10, .. }), "{e:?}");
        assert!(e.to_string().contains(needle) && e.to_string().contains(":10:"), "{e}");
    }
}

#[test]
fn runner_errors_bad_outcomes_shards_and_threads_are_reported() {
    let config = small_config(3);
    let dir = temp_dir("errors");
    let failing = |ep: &Episode<'_>| -> Result<EpisodeOutcome, std::io::Error> {
        if ep.index == 1 {
            Err(std::io::Error::other("scene blew up"))
        } else {
            Ok(FakeRunner::outcome(ep))
        }
    };
    let e = run_experiment(&config, &failing, &dir, &options(1)).expect_err("runner error");
    assert!(matches!(&e, HarnessError::Episode { episode: 1, .. }), "{e:?}");
    assert!(e.to_string().contains("scene blew up") && e.to_string().contains("episode 1"), "{e}");
    assert!(!dir.join("summary.md").exists());

    let too_long = |ep: &Episode<'_>| -> Result<EpisodeOutcome, std::io::Error> {
        Ok(EpisodeOutcome {
            rewards: vec![1.0; ep.decisions + 1],
            crashed: false,
            planning_seconds: 0.0,
        })
    };
    let e = run_experiment(&config, &too_long, &temp_dir("long"), &options(1))
        .expect_err("too many rewards");
    assert!(
        matches!(&e, HarnessError::InvalidOutcome { .. }) && e.to_string().contains("6 rewards"),
        "{e}"
    );

    let e = run_experiment(&config, &FakeRunner, &dir, &RunOptions { threads: 0, ..options(1) })
        .expect_err("0 threads");
    assert!(matches!(e, HarnessError::ZeroThreads), "{e:?}");
    let many = RunOptions { threads: harness::MAX_THREADS + 1, ..options(1) };
    let e = run_experiment(&config, &FakeRunner, &dir, &many).expect_err("too many threads");
    assert!(matches!(e, HarnessError::TooManyThreads { threads: 1025, max: 1024 }), "{e:?}");
    assert!(e.to_string().contains("threads = 1025: expected at most 1024"), "{e}");
    for bad in ["2/2", "3/1", "a/2", "1", "1/0", "-1/2", ""] {
        let e = bad.parse::<Shard>().expect_err("invalid shard");
        assert!(matches!(&e, HarnessError::InvalidShard { value } if value == bad), "{e:?}");
        assert!(e.to_string().contains(&format!("{bad:?}")), "{e}");
    }
    assert!(matches!(Shard::new(2, 2), Err(HarnessError::InvalidShard { .. })));
    assert_eq!("1/3".parse::<Shard>().expect("valid").to_string(), "1/3");
}
