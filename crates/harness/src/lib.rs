//! The experiment harness: the five agents of the paper's Table 1, TOML configs, seeded parallel
//! episodes, resumable JSONL records, summaries and plots (issue 6).
