//! The argument structs of the command-line front ends: defaults, overrides, output folders.

use traffic::Profile;

use harness::{
    DEFAULT_OUT_ROOT, ExperimentArgs, ExperimentConfig, HarnessError, MergeArgs, Shard,
    default_out_dir, experiment, merge_shards,
};

use crate::common::{FakeRunner, small_config, sorted_records, temp_dir};

#[test]
fn defaults_resolve_to_table1_in_a_fingerprinted_folder() {
    let r = ExperimentArgs::default().resolve().expect("defaults are valid");
    let table1 = ExperimentConfig::builtin("table1").expect("built-in");
    assert_eq!(r.config, table1);
    assert_eq!(r.options.shard, Shard::ALL);
    assert!(r.options.threads >= 1);
    assert_eq!(
        r.out_dir,
        std::path::Path::new(DEFAULT_OUT_ROOT).join(format!("table1-{}", table1.fingerprint()))
    );
}

#[test]
fn overrides_change_the_config_and_the_default_folder() {
    let args = ExperimentArgs {
        config: Some("table1-fair".into()),
        episodes: Some(3),
        seed: Some(9),
        threads: Some(2),
        profile: Some(harness::parse_profile("v1.12").expect("valid profile")),
        shard: Some("1/4".parse().expect("valid shard")),
        quiet: true,
        ..ExperimentArgs::default()
    };
    let r = args.resolve().expect("valid");
    assert_eq!((r.config.experiment.episodes, r.config.experiment.seed), (3, 9));
    assert_eq!(r.config.experiment.profile, Profile::V1_12);
    assert_eq!((r.options.threads, r.options.shard.to_string()), (2, "1/4".to_owned()));
    assert_eq!(r.options.progress, harness::Progress::Hidden);
    let plain = ExperimentArgs { config: Some("table1-fair".into()), ..ExperimentArgs::default() };
    assert_ne!(r.out_dir, plain.resolve().expect("valid").out_dir);

    let e =
        ExperimentArgs { threads: Some(0), ..ExperimentArgs::default() }.resolve().expect_err("0");
    assert!(matches!(e, HarnessError::ZeroThreads), "{e:?}");
    let e = ExperimentArgs { threads: Some(100_000), ..ExperimentArgs::default() }
        .resolve()
        .expect_err("too many threads");
    assert!(
        matches!(e, HarnessError::TooManyThreads { threads: 100_000, max: harness::MAX_THREADS }),
        "{e:?}"
    );
    assert!(e.to_string().contains("threads = 100000") && e.to_string().contains("1024"), "{e}");
    let most = ExperimentArgs { threads: Some(harness::MAX_THREADS), ..ExperimentArgs::default() };
    assert_eq!(most.resolve().expect("the cap itself is accepted").options.threads, 1024);
    let e =
        ExperimentArgs { episodes: Some(0), ..ExperimentArgs::default() }.resolve().expect_err("0");
    assert!(
        matches!(e, HarnessError::Config { .. }) && e.to_string().contains("episodes = 0"),
        "{e}"
    );
    let e = ExperimentArgs { config: Some("no-such".into()), ..ExperimentArgs::default() }
        .resolve()
        .expect_err("unknown config");
    assert!(e.to_string().contains("no-such"), "{e}");
    let e = harness::parse_profile("v2").expect_err("unknown profile");
    assert!(e.to_string().contains("--profile = \"v2\""), "{e}");
}

#[test]
fn folder_names_are_sanitised() {
    let mut c = small_config(1);
    c.experiment.name = "a/b c:d".into();
    let dir = default_out_dir(std::path::Path::new("root"), &c);
    assert_eq!(dir, std::path::Path::new("root").join(format!("a_b_c_d-{}", c.fingerprint())));
}

#[test]
fn experiment_and_merge_shards_run_end_to_end() {
    let root = temp_dir("args");
    std::fs::create_dir_all(&root).expect("mkdir");
    let config_path = root.join("small.toml");
    std::fs::write(&config_path, small_config(4).to_toml()).expect("write config");
    let shard_dirs: Vec<_> = (0..2).map(|k| root.join(format!("s{k}"))).collect();
    for (k, dir) in shard_dirs.iter().enumerate() {
        let args = ExperimentArgs {
            config: Some(config_path.display().to_string()),
            threads: Some(2),
            out: Some(dir.clone()),
            shard: Some(Shard::new(k as u64, 2).expect("valid")),
            quiet: true,
            ..ExperimentArgs::default()
        };
        let report = experiment(&args, &FakeRunner).expect("shard run");
        assert!(!report.is_complete());
    }
    let merged = root.join("merged");
    let report =
        merge_shards(&MergeArgs { inputs: shard_dirs, out: merged.clone() }).expect("merge");
    assert!(report.is_complete());
    assert_eq!(sorted_records(&merged).len(), 12);
}

#[test]
fn config_arguments_are_paths_or_built_in_names() {
    let cwd = temp_dir("config-argument");
    std::fs::create_dir_all(&cwd).expect("mkdir");
    let abs = |name: &str| cwd.join(name).display().to_string();
    // Built-in and unknown names stay names (an unknown one then lists the built-ins).
    assert_eq!(harness::config_argument("table1", &cwd), "table1");
    assert_eq!(harness::config_argument("table2", &cwd), "table2");
    let e = ExperimentConfig::load_or_builtin(&harness::config_argument("table2", &cwd))
        .expect_err("unknown");
    assert!(e.to_string().contains("\"table1\", \"table1-fair\""), "{e}");
    // What looks like a path, or is a file here, is made absolute against the folder.
    assert_eq!(harness::config_argument("mine.toml", &cwd), abs("mine.toml"));
    assert_eq!(harness::config_argument("sub/exp", &cwd), abs("sub/exp"));
    std::fs::write(cwd.join("table1"), "").expect("write");
    assert_eq!(harness::config_argument("table1", &cwd), abs("table1"));
}
