//! Config parsing: the built-in configs, and one test per validation error, each asserting the
//! error variant and that the message names the offending key or value (and the file).

use harness::{
    BudgetUnit, ConfigError, DEFAULT_SAMPLES, ExperimentConfig, HarnessError, MAX_DECISIONS,
    MAX_EPISODES, MAX_EXPANSIONS, MAX_SAMPLES, ModelSet, Overrides, PlannerKind,
};
use proptest::prelude::*;
use traffic::Profile;

const BASE: &str = r#"
[experiment]
name = "t"
episodes = 3
seed = 1
profile = "v2018"
decisions = 11

[[agent]]
name = "A"
planner = "opd"
models = "true"
budget = 75
gamma = 0.9

[[agent]]
name = "B"
planner = "drop"
models = "route-branches"
budget = 50
gamma = 0.9
"#;

fn parse(text: &str) -> Result<ExperimentConfig, HarnessError> {
    ExperimentConfig::from_toml_str(text, "bad.toml")
}

/// Parses `text`, expecting a config error; returns it and the full message.
fn config_error(text: &str) -> (ConfigError, String) {
    match parse(text) {
        Err(e @ HarnessError::Config { .. }) => {
            let message = e.to_string();
            assert!(message.starts_with("bad.toml: "), "{message}");
            let HarnessError::Config { source, .. } = e else { unreachable!() };
            (source, message)
        }
        other => panic!("expected a config error, got {other:?}"),
    }
}

fn replaced(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from:?} not in BASE");
    BASE.replacen(from, to, 1)
}

#[test]
fn base_config_parses() {
    let c = parse(BASE).expect("valid");
    assert_eq!(c.agents.len(), 2);
    assert_eq!(c.agents[1].budget.unit, BudgetUnit::Authors);
    assert_eq!(c.agents[1].budget.expansions(), 10);
    assert_eq!(c.agents[0].profile_or(c.experiment.profile), Profile::V2018);
}

#[test]
fn table1_is_as_the_authors_ran_it() {
    let c = ExperimentConfig::builtin("table1").expect("built-in parses");
    assert_eq!(c.experiment.episodes, 100);
    assert_eq!(c.experiment.decisions, 11);
    assert_eq!(c.experiment.profile, Profile::V2018);
    let rows: Vec<_> = c
        .agents
        .iter()
        .map(|a| (a.name.as_str(), a.planner, a.models, a.budget.value, a.gamma))
        .collect();
    assert_eq!(
        rows,
        [
            ("Oracle", PlannerKind::Opd, ModelSet::True, 75, 0.9),
            ("Discrete / Nominal", PlannerKind::Opd, ModelSet::RandomRoutes, 50, 0.8),
            ("Discrete / DROP", PlannerKind::Drop, ModelSet::RouteBranches, 50, 0.9),
            ("Continuous / Nominal", PlannerKind::Opd, ModelSet::RandomBehaviour, 50, 0.8),
            ("Continuous / IRC", PlannerKind::Irc, ModelSet::IntervalBehaviour, 75, 0.9),
            (
                "Continuous / IRC (sound)",
                PlannerKind::Irc,
                ModelSet::SoundIntervalBehaviour,
                75,
                0.9
            ),
        ]
    );
    let paper: Vec<_> =
        c.agents.iter().map(|a| a.paper.map(|p| (p.worst, p.mean, p.std))).collect();
    assert_eq!(
        paper,
        [
            Some((9.83, 10.84, 0.16)),
            Some((2.09, 8.85, 3.53)),
            Some((8.99, 10.78, 0.34)),
            Some((1.99, 9.95, 2.38)),
            Some((7.88, 10.73, 0.61)),
            None,
        ]
    );
}

#[test]
fn table1_fair_has_equal_budgets_and_discounts() {
    let fair = ExperimentConfig::builtin("table1-fair").expect("built-in parses");
    let table1 = ExperimentConfig::builtin("table1").expect("built-in parses");
    assert_eq!(fair.agents.len(), 6);
    assert_eq!(fair.agents.len(), table1.agents.len());
    for (f, t) in fair.agents.iter().zip(&table1.agents) {
        assert_eq!((f.budget.value, f.budget.unit, f.gamma), (75, BudgetUnit::Authors, 0.9));
        assert_eq!(
            (&f.name, f.planner, f.models, f.paper),
            (&t.name, t.planner, t.models, t.paper)
        );
    }
    assert_ne!(fair.fingerprint(), table1.fingerprint());
    for (name, text) in harness::BUILTIN_CONFIGS {
        assert_eq!(ExperimentConfig::builtin(name).ok(), parse(text).ok(), "{name}");
    }
}

#[test]
fn unknown_builtin_is_named() {
    let Err(HarnessError::Config {
        source: ConfigError::UnknownBuiltin { name, expected }, ..
    }) = ExperimentConfig::builtin("table2")
    else {
        panic!("expected UnknownBuiltin")
    };
    assert_eq!(name, "table2");
    assert!(expected.contains("\"table1\"") && expected.contains("\"table1-fair\""), "{expected}");
}

#[test]
fn load_reads_files_and_names_missing_ones() {
    let dir = crate::common::temp_dir("load");
    std::fs::create_dir_all(&dir).expect("mkdir");
    let path = dir.join("exp.toml");
    std::fs::write(&path, BASE.replace("episodes = 3", "episodes = 0")).expect("write");
    let e = ExperimentConfig::load(&path).expect_err("episodes 0");
    assert!(matches!(e, HarnessError::Config { source: ConfigError::ZeroEpisodes, .. }));
    assert!(e.to_string().contains("exp.toml"), "{e}");
    let missing = dir.join("nope.toml");
    let e = ExperimentConfig::load(&missing).expect_err("missing file");
    assert!(matches!(e, HarnessError::Io { .. }) && e.to_string().contains("nope.toml"), "{e}");
    std::fs::write(&path, BASE).expect("write");
    let by_path = ExperimentConfig::load_or_builtin(&path.display().to_string()).expect("file");
    assert_eq!(by_path.experiment.name, "t");
    assert_eq!(
        ExperimentConfig::load_or_builtin("table1").expect("builtin").experiment.name,
        "table1"
    );
}

#[test]
fn unknown_keys_are_named_by_toml() {
    for (text, key) in [
        (replaced("seed = 1", "seed = 1\nsead = 2"), "sead"),
        (replaced("gamma = 0.9", "gamma = 0.9\ndiscount = 0.9"), "discount"),
        (format!("{BASE}\n[extra]\nx = 1\n"), "extra"),
        (
            replaced(
                "gamma = 0.9",
                "gamma = 0.9\npaper = { worst = 1.0, mean = 2.0, std = 0.1, n = 3 }",
            ),
            "n",
        ),
    ] {
        let (e, message) = config_error(&text);
        assert!(matches!(e, ConfigError::Toml { .. }), "{e:?}");
        assert!(
            message.contains("unknown field") && message.contains(&format!("`{key}`")),
            "{message}"
        );
    }
}

#[test]
fn missing_fields_are_named_by_toml() {
    for (text, key) in [
        (replaced("seed = 1\n", ""), "seed"),
        (replaced("decisions = 11\n", ""), "decisions"),
        (replaced("gamma = 0.9\n", ""), "gamma"),
        (replaced("models = \"true\"\n", ""), "models"),
        (BASE.replace("[experiment]", "[experimentx]"), "experiment"),
    ] {
        let (e, message) = config_error(&text);
        assert!(matches!(e, ConfigError::Toml { .. }), "{e:?}");
        assert!(message.contains(&format!("`{key}`")), "{message}");
    }
}

#[test]
fn wrong_types_are_named_by_toml() {
    let (e, message) = config_error(&replaced("budget = 75", "budget = \"75\""));
    assert!(matches!(e, ConfigError::Toml { .. }), "{e:?}");
    assert!(message.contains("budget"), "{message}");
    let (e, message) = config_error(&replaced("budget = 75", "budget = -5"));
    assert!(matches!(e, ConfigError::Toml { .. }) && message.contains("budget"), "{message}");
}

#[test]
fn zero_budget() {
    let (e, message) = config_error(&replaced("budget = 75", "budget = 0"));
    assert_eq!(e, ConfigError::ZeroBudget { agent: "A".into() });
    assert!(message.contains("\"A\".budget = 0"), "{message}");
    let (e, _) = config_error(&replaced("budget = 75", "budget = 0\nbudget_unit = \"expansions\""));
    assert_eq!(e, ConfigError::ZeroBudget { agent: "A".into() });
}

#[test]
fn counts_above_the_caps_are_errors() {
    let big = |key: &str| match config_error(&replaced(
        key,
        &format!("{} = 1000000000000", &key[..key.find(" =").expect("key")]),
    )) {
        (ConfigError::TooLarge { key, value, max, .. }, message) => (key, value, max, message),
        other => panic!("expected TooLarge, got {other:?}"),
    };
    let (key, value, max, message) = big("episodes = 3");
    assert_eq!(
        (key.as_str(), value, max),
        ("experiment.episodes", 1_000_000_000_000, MAX_EPISODES)
    );
    assert!(
        message.contains("experiment.episodes = 1000000000000: expected at most 1000000"),
        "{message}"
    );
    let (key, _, max, _) = big("decisions = 11");
    assert_eq!((key.as_str(), max), ("experiment.decisions", MAX_DECISIONS));
    // The budget's cap is on the expansions it converts to; the message names the budget as
    // written, its unit, and the cap in that unit.
    let (e, message) = config_error(&replaced("budget = 75", "budget = 99999999999"));
    assert_eq!(
        e,
        ConfigError::BudgetTooLarge {
            agent: "A".into(),
            budget: 99_999_999_999,
            unit: "authors",
            expansions: 19_999_999_999,
            max_budget: 500_004,
            max_expansions: MAX_EXPANSIONS,
        }
    );
    assert!(
        message.contains("agent \"A\".budget = 99999999999 (budget_unit = \"authors\", 19999999999 expansions per decision): expected at most 500004 in that unit (100000 expansions"),
        "{message}"
    );
    let at_cap = format!("budget = {}\nbudget_unit = \"expansions\"", MAX_EXPANSIONS);
    assert!(parse(&replaced("budget = 75", &at_cap)).is_ok());
    assert!(parse(&replaced("budget = 75", "budget = 500004")).is_ok());
    assert!(matches!(
        config_error(&replaced("budget = 75", "budget = 500005")).0,
        ConfigError::BudgetTooLarge { budget: 500_005, .. }
    ));
    let over = format!("budget = {}\nbudget_unit = \"expansions\"", MAX_EXPANSIONS + 1);
    let (e, message) = config_error(&replaced("budget = 75", &over));
    assert!(
        matches!(e, ConfigError::BudgetTooLarge { budget: 100_001, unit: "expansions", .. }),
        "{e:?}"
    );
    assert!(message.contains("budget = 100001 (budget_unit = \"expansions\""), "{message}");
}

#[test]
fn authors_budget_below_one_expansion() {
    let (e, message) = config_error(&replaced("budget = 75", "budget = 4"));
    assert_eq!(e, ConfigError::BudgetTooSmall { agent: "A".into(), budget: 4, actions: 5 });
    assert!(message.contains("budget = 4") && message.contains("below 5"), "{message}");
    // Four expansions are fine.
    let ok =
        parse(&replaced("budget = 75", "budget = 4\nbudget_unit = \"expansions\"")).expect("valid");
    assert_eq!(ok.agents[0].budget.expansions(), 4);
    assert_eq!(
        parse(&replaced("budget = 75", "budget = 5")).expect("valid").agents[0].budget.expansions(),
        1
    );
}

#[test]
fn gamma_outside_the_open_unit_interval() {
    for g in ["0.0", "1.0", "1.5", "-0.1", "nan", "inf"] {
        let (e, message) = config_error(&replaced("gamma = 0.9", &format!("gamma = {g}")));
        assert!(matches!(&e, ConfigError::GammaOutOfRange { agent, .. } if agent == "A"), "{e:?}");
        let shown = match g {
            "nan" => "NaN",
            "inf" => "inf",
            "0.0" => "0",
            "1.0" => "1",
            g => g,
        };
        assert!(message.contains(&format!("gamma = {shown}")), "{message}");
    }
}

#[test]
fn paper_numbers_must_be_finite() {
    for (paper, key) in [
        ("{ worst = nan, mean = 1.0, std = 0.1 }", "worst"),
        ("{ worst = 1.0, mean = inf, std = 0.1 }", "mean"),
        ("{ worst = 1.0, mean = 1.0, std = -0.1 }", "std"),
    ] {
        let (e, message) =
            config_error(&replaced("gamma = 0.9", &format!("gamma = 0.9\npaper = {paper}")));
        assert!(
            matches!(&e, ConfigError::InvalidPaperReference { key: k, .. } if *k == key),
            "{e:?}"
        );
        assert!(message.contains(&format!("paper.{key}")), "{message}");
    }
}

#[test]
fn unknown_profile_names_key_and_value() {
    let (e, message) = config_error(&replaced("profile = \"v2018\"", "profile = \"v2019\""));
    assert_eq!(
        e,
        ConfigError::UnknownProfile { key: "experiment.profile".into(), value: "v2019".into() }
    );
    assert!(
        message.contains("experiment.profile = \"v2019\"") && message.contains("\"v1.12\""),
        "{message}"
    );
    let (e, message) = config_error(&replaced("gamma = 0.9", "gamma = 0.9\nprofile = \"1.12\""));
    assert!(
        matches!(&e, ConfigError::UnknownProfile { key, value } if key.contains("\"A\"") && value == "1.12"),
        "{e:?}"
    );
    assert!(message.contains("\"1.12\""), "{message}");
    let ok = parse(&replaced("gamma = 0.9", "gamma = 0.9\nprofile = \"v1.12\"")).expect("valid");
    assert_eq!(ok.agents[0].profile_or(ok.experiment.profile), Profile::V1_12);
    assert_eq!(ok.agents[1].profile_or(ok.experiment.profile), Profile::V2018);
}

#[test]
fn unknown_planner_model_set_and_budget_unit() {
    let (e, message) = config_error(&replaced("planner = \"opd\"", "planner = \"mcts\""));
    assert_eq!(e, ConfigError::UnknownPlanner { agent: "A".into(), value: "mcts".into() });
    assert!(message.contains("planner = \"mcts\""), "{message}");
    let (e, message) = config_error(&replaced("models = \"true\"", "models = \"oracle\""));
    assert_eq!(e, ConfigError::UnknownModelSet { agent: "A".into(), value: "oracle".into() });
    assert!(message.contains("models = \"oracle\""), "{message}");
    // The message lists every accepted name.
    for m in ModelSet::ALL {
        assert!(message.contains(&format!("\"{}\"", m.name())), "{m} missing from: {message}");
    }
    let (_, message) = config_error(&replaced("planner = \"opd\"", "planner = \"mcts\""));
    for p in PlannerKind::ALL {
        assert!(message.contains(&format!("\"{}\"", p.name())), "{p} missing from: {message}");
    }
    let (e, message) =
        config_error(&replaced("budget = 75", "budget = 75\nbudget_unit = \"nodes\""));
    assert_eq!(e, ConfigError::UnknownBudgetUnit { agent: "A".into(), value: "nodes".into() });
    assert!(message.contains("budget_unit = \"nodes\""), "{message}");
}

#[test]
fn incompatible_planner_and_models() {
    for (planner, models) in [
        ("drop", "true"),
        ("drop", "random-routes"),
        ("irc", "random-behaviour"),
        ("irc", "route-branches"),
        ("opd", "route-branches"),
        ("opd", "interval-behaviour"),
    ] {
        let text = replaced(
            "planner = \"opd\"\nmodels = \"true\"",
            &format!("planner = \"{planner}\"\nmodels = \"{models}\""),
        );
        let (e, message) = config_error(&text);
        assert!(
            matches!(&e, ConfigError::IncompatibleModels { agent, planner: p, models: m, .. }
                if agent == "A" && *p == planner && *m == models),
            "{e:?}"
        );
        assert!(message.contains(planner) && message.contains(models), "{message}");
    }
}

#[test]
fn duplicate_agent_names() {
    let (e, message) = config_error(&BASE.replace("name = \"B\"", "name = \"A\""));
    assert_eq!(e, ConfigError::DuplicateAgent { name: "A".into() });
    assert!(message.contains("\"A\""), "{message}");
}

#[test]
fn zero_episodes_zero_decisions_no_agents_and_bad_names() {
    let (e, message) = config_error(&replaced("episodes = 3", "episodes = 0"));
    assert_eq!(e, ConfigError::ZeroEpisodes);
    assert!(message.contains("experiment.episodes = 0"), "{message}");
    let (e, message) = config_error(&replaced("decisions = 11", "decisions = 0"));
    assert_eq!(e, ConfigError::ZeroDecisions);
    assert!(message.contains("experiment.decisions = 0"), "{message}");
    let head = &BASE[..BASE.find("[[agent]]").expect("has agents")];
    let (e, _) = config_error(head);
    assert_eq!(e, ConfigError::NoAgents);
    let (e, message) = config_error(&BASE.replace("name = \"B\"", "name = \" \""));
    assert!(
        matches!(&e, ConfigError::InvalidName { key, value } if key == "agent.name" && value == " "),
        "{e:?}"
    );
    assert!(message.contains("agent.name"), "{message}");
    // "A" and "A " would be two agents that read the same: padded names are refused.
    for padded in ["A ", " A", "\u{a0}B", "B\t"] {
        let toml_name = padded.replace('\t', "\\t");
        let (e, message) =
            config_error(&BASE.replace("name = \"B\"", &format!("name = \"{toml_name}\"")));
        assert!(
            matches!(&e, ConfigError::InvalidName { key, value } if key == "agent.name" && value == padded),
            "{padded:?}: {e:?}"
        );
        assert!(
            message.contains(&format!("agent.name = {padded:?}"))
                && message.contains("leading or trailing whitespace"),
            "{message}"
        );
    }
    let (e, _) = config_error(&replaced("name = \"t\"", "name = \"t \""));
    assert!(
        matches!(&e, ConfigError::InvalidName { key, .. } if key == "experiment.name"),
        "{e:?}"
    );
}

#[test]
fn overrides_are_validated() {
    let base = parse(BASE).expect("valid");
    let o = base
        .clone()
        .with_overrides(&Overrides {
            episodes: Some(9),
            seed: Some(i64::MAX as u64),
            profile: Some(Profile::V1_12),
        })
        .expect("valid overrides");
    assert_eq!(
        (o.experiment.episodes, o.experiment.seed, o.experiment.profile),
        (9, i64::MAX as u64, Profile::V1_12)
    );
    let back = ExperimentConfig::from_toml_str(&o.to_toml(), "normalised").expect("round trip");
    assert_eq!(back, o);
    let e = base
        .clone()
        .with_overrides(&Overrides { seed: Some(1 << 63), ..Overrides::default() })
        .expect_err("seed too large");
    assert!(
        matches!(e, HarnessError::Config { source: ConfigError::SeedOutOfRange { seed }, .. } if seed == 1 << 63),
        "{e:?}"
    );
    assert!(e.to_string().contains("experiment.seed = 9223372036854775808"), "{e}");
    let e = base
        .with_overrides(&Overrides { episodes: Some(0), ..Overrides::default() })
        .expect_err("0 episodes");
    assert!(matches!(e, HarnessError::Config { source: ConfigError::ZeroEpisodes, .. }), "{e:?}");
    assert!(e.to_string().contains("command line"), "{e}");
    assert!(
        matches!(harness::parse_profile("v3"), Err(ConfigError::UnknownProfile { value, .. }) if value == "v3")
    );
}

#[test]
fn fingerprint_tracks_what_changes_episodes() {
    let base = parse(BASE).expect("valid");
    let fp = base.fingerprint();
    assert_eq!(fp.len(), 16);
    // Same run, other spelling: 75 authors' = 15 expansions; name and paper numbers ignored.
    let same = parse(
        &replaced("budget = 75", "budget = 15\nbudget_unit = \"expansions\"\npaper = { worst = 1.0, mean = 2.0, std = 0.5 }")
            .replace("name = \"t\"", "name = \"other\""),
    )
    .expect("valid");
    assert_eq!(same.fingerprint(), fp);
    for (from, to) in [
        ("seed = 1", "seed = 2"),
        ("episodes = 3", "episodes = 4"),
        ("decisions = 11", "decisions = 10"),
        ("budget = 75", "budget = 80"),
        ("gamma = 0.9", "gamma = 0.85"),
        ("profile = \"v2018\"", "profile = \"v1.12\""),
        ("name = \"A\"", "name = \"A2\""),
    ] {
        assert_ne!(parse(&replaced(from, to)).expect("valid").fingerprint(), fp, "{from} -> {to}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Normalised TOML parses back to the same config (and so the same fingerprint).
    #[test]
    fn normalised_toml_round_trips(
        episodes in 1u64..1000,
        seed in 0u64..=i64::MAX as u64,
        decisions in 1usize..50,
        budget in 5u64..500,
        expansions in any::<bool>(),
        gamma in 0.01f64..0.99,
        profile in any::<bool>(),
        paper in proptest::option::of((-5.0f64..15.0, -5.0f64..15.0, 0.0f64..4.0)),
    ) {
        let mut c = parse(BASE).expect("valid");
        c.experiment.episodes = episodes;
        c.experiment.seed = seed;
        c.experiment.decisions = decisions;
        c.agents[0].budget.value = budget;
        if expansions { c.agents[0].budget.unit = BudgetUnit::Expansions; }
        c.agents[1].gamma = gamma;
        if profile { c.agents[1].profile = Some(Profile::V1_12); }
        c.agents[0].paper = paper.map(|(worst, mean, std)| harness::PaperReference { worst, mean, std });
        let back = ExperimentConfig::from_toml_str(&c.to_toml(), "normalised").expect("normalised parses");
        prop_assert_eq!(&back, &c);
        prop_assert_eq!(back.fingerprint(), c.fingerprint());
    }
}

/// BASE with a third agent `name` (`planner`, `models`, budget 75, γ 0.9) carrying `extra`
/// lines.
fn with_agent(name: &str, planner: &str, models: &str, extra: &str) -> String {
    format!(
        "{BASE}\n[[agent]]\nname = \"{name}\"\nplanner = \"{planner}\"\nmodels = \"{models}\"\nbudget = 75\ngamma = 0.9\n{extra}\n"
    )
}

/// BASE with a third agent, an IRC one, carrying `extra` lines.
fn with_irc(extra: &str) -> String {
    with_agent("C", "irc", "sound-interval-behaviour", extra)
}

#[test]
fn an_irc_agent_may_split_a_parameter() {
    let c = parse(&with_irc("split = { parameter = \"theta_b[1]\", parts = 3 }")).expect("valid");
    let split = c.agent("C").and_then(|a| a.split).expect("split");
    assert_eq!((traffic::PARAMETER_NAMES[split.component], split.parts), ("theta_b[1]", 3));
    // It round-trips, changes the fingerprint, and shows in the summary's models column.
    assert_eq!(parse(&c.to_toml()).expect("normalised"), c);
    let plain = parse(&with_irc("")).expect("valid");
    assert_ne!(plain.fingerprint(), c.fingerprint());
    assert_eq!(plain.fingerprint(), parse(&with_irc("")).expect("valid").fingerprint());
    assert!(c.agent("A").is_some_and(|a| a.split.is_none()));
}

#[test]
fn bad_splits_are_errors_naming_the_value() {
    let (e, message) = config_error(&with_irc("split = { parameter = \"theta_c\", parts = 2 }"));
    assert_eq!(
        e,
        ConfigError::UnknownSplitParameter { agent: "C".into(), value: "theta_c".into() }
    );
    assert!(message.contains("\"theta_c\"") && message.contains("\"theta_b[1]\""), "{message}");
    for parts in [0, 9] {
        let (e, message) = config_error(&with_irc(&format!(
            "split = {{ parameter = \"theta_b[1]\", parts = {parts} }}"
        )));
        assert_eq!(e, ConfigError::SplitPartsOutOfRange { agent: "C".into(), parts });
        assert!(message.contains(&format!("parts = {parts}")), "{message}");
    }
    let opd =
        replaced("gamma = 0.9", "gamma = 0.9\nsplit = { parameter = \"theta_b[1]\", parts = 2 }");
    let (e, message) = config_error(&opd);
    assert_eq!(e, ConfigError::SplitNeedsIrc { agent: "A".into(), planner: "opd" });
    assert!(message.contains("\"irc\""), "{message}");
    let (e, _) =
        config_error(&with_irc("split = { parameter = \"theta_b[1]\", parts = 2, size = 1 }"));
    assert!(matches!(e, ConfigError::Toml { .. }), "{e:?}");
}

/// BASE with a third agent, DROP over a sample of behaviour models, carrying `extra` lines.
fn with_sampled(extra: &str) -> String {
    with_agent("S", "drop", "sampled-behaviour", extra)
}

#[test]
fn a_sampled_behaviour_agent_draws_its_samples() {
    let default = parse(&with_sampled("")).expect("valid");
    let s = default.agent("S").expect("agent");
    assert_eq!(
        (s.models, s.samples, s.sample_count()),
        (ModelSet::SampledBehaviour, None, Some(DEFAULT_SAMPLES))
    );
    assert_eq!(default.agent("A").and_then(harness::AgentSpec::sample_count), None);
    // The default and the same count written out are one run; another count is another.
    let written = parse(&with_sampled(&format!("samples = {DEFAULT_SAMPLES}"))).expect("valid");
    assert_eq!(written.fingerprint(), default.fingerprint());
    let eight = parse(&with_sampled("samples = 8")).expect("valid");
    assert_eq!(eight.agent("S").and_then(harness::AgentSpec::sample_count), Some(8));
    assert_ne!(eight.fingerprint(), default.fingerprint());
    // It round-trips (the normalised TOML writes the count out).
    let back = parse(&eight.to_toml()).expect("normalised");
    assert_eq!(back.agent("S").and_then(harness::AgentSpec::sample_count), Some(8));
    assert_eq!(back.fingerprint(), eight.fingerprint());
    // Both ambiguities take the same count.
    let both = parse(&with_sampled("samples = 4").replace(
        "models = \"sampled-behaviour\"",
        "models = \"route-branches-sampled-behaviour\"",
    ))
    .expect("valid");
    let s = both.agent("S").expect("agent");
    assert_eq!((s.models, s.sample_count()), (ModelSet::RouteBranchesSampledBehaviour, Some(4)));
    assert_ne!(
        both.fingerprint(),
        parse(&with_sampled("samples = 4")).expect("valid").fingerprint()
    );
    // Only DROP plans over it.
    let (e, message) = config_error(&with_sampled("").replace(
        "planner = \"drop\"\nmodels = \"sampled",
        "planner = \"opd\"\nmodels = \"sampled",
    ));
    assert!(matches!(e, ConfigError::IncompatibleModels { .. }), "{e:?}");
    assert!(message.contains("sampled-behaviour"), "{message}");
}

#[test]
fn bad_sample_counts_are_errors_naming_the_value() {
    for value in [0, MAX_SAMPLES as u64 + 1] {
        let (e, message) = config_error(&with_sampled(&format!("samples = {value}")));
        assert_eq!(
            e,
            ConfigError::SamplesOutOfRange { agent: "S".into(), value, max: MAX_SAMPLES }
        );
        assert!(message.contains(&format!("samples = {value}")), "{message}");
    }
    let (e, message) = config_error(&replaced("gamma = 0.9", "gamma = 0.9\nsamples = 4"));
    assert_eq!(e, ConfigError::SamplesNeedSampledModels { agent: "A".into(), models: "true" });
    assert!(message.contains("\"sampled-behaviour\""), "{message}");
}

#[test]
fn a_sound_irc_agent_may_refine() {
    let c = parse(&with_irc("refine = { rounds = 4, pieces = 16 }")).expect("valid");
    let r = c.agent("C").and_then(|a| a.refine).expect("refine");
    assert_eq!((r.rounds, r.pieces), (4, 16));
    assert_eq!(parse(&c.to_toml()).expect("normalised"), c);
    let plain = parse(&with_irc("")).expect("valid");
    assert_ne!(plain.fingerprint(), c.fingerprint());
    assert!(c.agent("A").is_some_and(|a| a.refine.is_none()));
}

#[test]
fn bad_refinements_are_errors_naming_the_value() {
    for (rounds, pieces, key, value) in
        [(0, 8, "rounds", 0), (17, 8, "rounds", 17), (2, 1, "pieces", 1), (2, 257, "pieces", 257)]
    {
        let (e, message) = config_error(&with_irc(&format!(
            "refine = {{ rounds = {rounds}, pieces = {pieces} }}"
        )));
        assert!(
            matches!(&e, ConfigError::RefineOutOfRange { agent, key: k, value: v, .. } if agent == "C" && *k == key && *v == value),
            "{e:?}"
        );
        assert!(message.contains(&format!("refine.{key} = {value}")), "{message}");
    }
    let authors = with_irc("refine = { rounds = 2, pieces = 8 }")
        .replace("sound-interval-behaviour", "interval-behaviour");
    let (e, message) = config_error(&authors);
    assert_eq!(
        e,
        ConfigError::RefineNeedsSoundIrc {
            agent: "C".into(),
            models: "interval-behaviour",
            split: false
        }
    );
    assert!(message.contains("\"sound-interval-behaviour\""), "{message}");
    let (e, message) = config_error(&with_irc(
        "refine = { rounds = 2, pieces = 8 }\nsplit = { parameter = \"theta_b[1]\", parts = 2 }",
    ));
    assert!(matches!(e, ConfigError::RefineNeedsSoundIrc { split: true, .. }), "{e:?}");
    assert!(message.contains("and a split"), "{message}");
}

#[test]
fn the_combined_config_has_one_agent_per_ambiguity() {
    let c = ExperimentConfig::builtin("table1-combined").expect("built-in parses");
    assert_eq!(c.experiment.profile, Profile::V1_12);
    let models: Vec<(PlannerKind, ModelSet)> =
        c.agents.iter().map(|a| (a.planner, a.models)).collect();
    assert_eq!(
        models,
        [
            (PlannerKind::Opd, ModelSet::True),
            (PlannerKind::Opd, ModelSet::RandomRoutesAndBehaviour),
            (PlannerKind::Drop, ModelSet::RouteBranchesRandomBehaviour),
            (PlannerKind::Irc, ModelSet::SoundIntervalRandomRoutes),
            (PlannerKind::Irc, ModelSet::IntervalRouteBranches),
            (PlannerKind::Irc, ModelSet::SoundIntervalRouteBranches),
            (PlannerKind::Drop, ModelSet::RouteBranchesSampledBehaviour),
        ]
    );
    assert!(c.agents.iter().all(|a| a.budget.expansions() == 15 && a.gamma == 0.9));
}

#[test]
fn the_sampled_behaviour_config_sets_drop_over_draws_beside_sound_irc() {
    let c = ExperimentConfig::builtin("sampled-behaviour").expect("built-in parses");
    assert_eq!(c.experiment.profile, Profile::V1_12);
    let rows: Vec<(PlannerKind, ModelSet, Option<usize>)> =
        c.agents.iter().map(|a| (a.planner, a.models, a.sample_count())).collect();
    assert_eq!(
        rows,
        [
            (PlannerKind::Opd, ModelSet::True, None),
            (PlannerKind::Irc, ModelSet::SoundIntervalBehaviour, None),
            (PlannerKind::Drop, ModelSet::SampledBehaviour, Some(8)),
            (PlannerKind::Drop, ModelSet::SampledBehaviour, Some(16)),
        ]
    );
    assert!(c.agents.iter().all(|a| a.budget.expansions() == 15 && a.gamma == 0.9));
}

#[test]
fn the_irc_split_config_compares_partitions_of_theta() {
    let c = ExperimentConfig::builtin("irc-split").expect("built-in parses");
    assert_eq!(c.experiment.profile, Profile::V1_12);
    let splits: Vec<Option<usize>> = c.agents.iter().map(|a| a.split.map(|s| s.parts)).collect();
    assert_eq!(splits, [None, None, Some(2), Some(3)]);
    assert!(c.agents.iter().all(|a| a.planner == PlannerKind::Irc));
    assert!(
        c.agents
            .iter()
            .filter_map(|a| a.split)
            .all(|s| traffic::PARAMETER_NAMES[s.component] == "theta_b[1]")
    );
    let e = ExperimentConfig::builtin("table2").expect_err("unknown");
    assert!(e.to_string().contains("\"irc-split\""), "{e}");
}
