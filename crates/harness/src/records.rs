//! The files of an output folder: `records.jsonl` (one JSON object per finished episode), the
//! `run.json` manifest, and atomic writes.
//!
//! A record line looks like
//!
//! ```json
//! {"agent":"Oracle","episode":3,"seed":1234,"fingerprint":"5f0c6a1e2b3d4c7a","return":10.84,"crashed":false,"decisions":11,"time_s":20.1,"rewards":[1.0,0.92]}
//! ```
//!
//! (`time_s` is the planning time of the whole episode, in seconds; `fingerprint` is the
//! [`ExperimentConfig::fingerprint`] of the config the episode ran under, so a record copied in
//! from another run is refused even when its agent names and seeds match.)

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::ExperimentConfig;
use crate::episode::{EpisodeOutcome, episode_seed};
use crate::error::HarnessError;

/// File name of the episode records in an output folder.
pub const RECORDS_FILE: &str = "records.jsonl";
/// File name of the run manifest in an output folder.
pub const MANIFEST_FILE: &str = "run.json";
/// Version of the manifest and record format (2: records carry their config's fingerprint).
pub const FORMAT_VERSION: u32 = 2;

/// One finished episode, as stored in `records.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeRecord {
    /// The agent's name.
    pub agent: String,
    /// The episode index.
    pub episode: u64,
    /// The episode's seed.
    pub seed: u64,
    /// [`ExperimentConfig::fingerprint`] of the config the episode ran under.
    pub fingerprint: String,
    /// Undiscounted return (sum of `rewards`).
    #[serde(rename = "return")]
    pub total_return: f64,
    /// Whether the episode ended in a crash.
    pub crashed: bool,
    /// Decisions made (length of `rewards`).
    pub decisions: usize,
    /// Planning time of the episode, seconds.
    #[serde(rename = "time_s")]
    pub planning_seconds: f64,
    /// Reward of every decision.
    pub rewards: Vec<f64>,
}

impl EpisodeRecord {
    /// The record of `outcome` for `agent`'s episode `episode` with seed `seed`, run under the
    /// config whose [`ExperimentConfig::fingerprint`] is `fingerprint`.
    #[must_use]
    pub fn new(
        fingerprint: &str,
        agent: &str,
        episode: u64,
        seed: u64,
        outcome: EpisodeOutcome,
    ) -> Self {
        Self {
            agent: agent.into(),
            episode,
            seed,
            fingerprint: fingerprint.into(),
            total_return: outcome.total_return(),
            crashed: outcome.crashed,
            decisions: outcome.decisions(),
            planning_seconds: outcome.planning_seconds,
            rewards: outcome.rewards,
        }
    }

    /// Whether two records describe the same outcome. Planning time is a measurement, not an
    /// outcome, and is not compared.
    #[must_use]
    pub fn same_outcome(&self, other: &Self) -> bool {
        self.agent == other.agent
            && self.episode == other.episode
            && self.seed == other.seed
            && self.crashed == other.crashed
            && self.rewards.len() == other.rewards.len()
            && self.rewards.iter().zip(&other.rewards).all(|(a, b)| a.to_bits() == b.to_bits())
    }

    /// Why the record does not belong to `config`'s run, if it does not.
    fn mismatch(&self, config: &ExperimentConfig) -> Option<String> {
        let e = &config.experiment;
        if config.agent(&self.agent).is_none() {
            return Some(format!("agent {:?} is not in the config", self.agent));
        }
        if self.episode >= e.episodes {
            return Some(format!(
                "episode {} is not below experiment.episodes = {}",
                self.episode, e.episodes
            ));
        }
        let seed = episode_seed(e.seed, self.episode);
        if self.seed != seed {
            return Some(format!(
                "seed {} differs from episode_seed({}, {}) = {seed}",
                self.seed, e.seed, self.episode
            ));
        }
        if self.decisions != self.rewards.len() || self.decisions > e.decisions {
            return Some(format!(
                "decisions = {} with {} rewards (at most {} decisions)",
                self.decisions,
                self.rewards.len(),
                e.decisions
            ));
        }
        if self.rewards.iter().any(|r| !r.is_finite())
            || !(self.planning_seconds.is_finite() && self.planning_seconds >= 0.0)
        {
            return Some("a reward or the time is not a finite number".into());
        }
        let sum: f64 = self.rewards.iter().sum();
        if (sum - self.total_return).abs() > 1e-9 * sum.abs().max(1.0) {
            return Some(format!(
                "return {} differs from the sum of rewards {sum}",
                self.total_return
            ));
        }
        None
    }
}

/// The records of a file, checked against a config.
#[derive(Debug, Default)]
pub(crate) struct LoadedRecords {
    /// Records by (agent index, episode).
    pub(crate) by_key: BTreeMap<(usize, u64), EpisodeRecord>,
    /// Byte length of the complete lines (where a truncated last line starts).
    pub(crate) valid_len: u64,
    /// Whether the file ended with an incomplete line (cut mid-write).
    pub(crate) truncated: bool,
}

/// Reads `path` (missing = empty) and checks every record against `config`: its fingerprint
/// first (a record written under another config is refused with
/// [`HarnessError::RecordFingerprintMismatch`]), then its agent, episode, seed and values.
///
/// A last line without its newline is an interrupted write: it is reported in `truncated` and
/// skipped (the episode will be run again). Every complete line must be a valid record of this
/// run; a pair recorded twice is accepted only if the outcomes are the same (the first is kept).
pub(crate) fn load_records(
    path: &Path,
    config: &ExperimentConfig,
    into: &mut LoadedRecords,
) -> Result<(), HarnessError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(HarnessError::io(path, e)),
    };
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    into.valid_len = complete as u64;
    into.truncated = complete < bytes.len();
    let invalid = |line: usize, message: String| HarnessError::InvalidRecord {
        path: path.to_path_buf(),
        line,
        message,
    };
    let fingerprint = config.fingerprint();
    for (i, line) in bytes[..complete].split(|&b| b == b'\n').enumerate() {
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let record: EpisodeRecord =
            serde_json::from_slice(line).map_err(|e| invalid(i + 1, e.to_string()))?;
        if record.fingerprint != fingerprint {
            return Err(HarnessError::RecordFingerprintMismatch {
                path: path.to_path_buf(),
                line: i + 1,
                expected: fingerprint,
                found: record.fingerprint,
            });
        }
        if let Some(message) = record.mismatch(config) {
            return Err(invalid(i + 1, message));
        }
        let agent = config.agents.iter().position(|a| a.name == record.agent).unwrap_or(0);
        match into.by_key.get(&(agent, record.episode)) {
            Some(previous) if previous.same_outcome(&record) => {}
            Some(_) => {
                return Err(HarnessError::ConflictingRecords {
                    path: path.to_path_buf(),
                    agent: record.agent,
                    episode: record.episode,
                });
            }
            None => {
                into.by_key.insert((agent, record.episode), record);
            }
        }
    }
    Ok(())
}

/// The `run.json` manifest of an output folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT_VERSION`].
    pub format: u32,
    /// [`ExperimentConfig::fingerprint`] of the run's config.
    pub fingerprint: String,
    /// The run's config as normalised TOML ([`ExperimentConfig::to_toml`]).
    pub config: String,
}

impl Manifest {
    /// The manifest of a run of `config`.
    #[must_use]
    pub fn new(config: &ExperimentConfig) -> Self {
        Self { format: FORMAT_VERSION, fingerprint: config.fingerprint(), config: config.to_toml() }
    }

    /// Reads `dir/run.json`; `None` if it does not exist.
    ///
    /// # Errors
    /// [`HarnessError::Io`] or [`HarnessError::InvalidManifest`].
    pub fn load(dir: &Path) -> Result<Option<Self>, HarnessError> {
        let path = dir.join(MANIFEST_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(HarnessError::io(path, e)),
        };
        let invalid =
            |message: String| HarnessError::InvalidManifest { path: path.clone(), message };
        let manifest: Self = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        if manifest.format != FORMAT_VERSION {
            return Err(invalid(format!(
                "format {} is not the supported {FORMAT_VERSION}",
                manifest.format
            )));
        }
        Ok(Some(manifest))
    }

    /// The manifest's config, parsed and validated.
    ///
    /// # Errors
    /// [`HarnessError::Config`] if it does not parse, [`HarnessError::InvalidManifest`] if its
    /// fingerprint is not the stored one.
    pub fn config(&self, dir: &Path) -> Result<ExperimentConfig, HarnessError> {
        let path = dir.join(MANIFEST_FILE);
        let config = ExperimentConfig::from_toml_str(&self.config, &path.display().to_string())?;
        let fingerprint = config.fingerprint();
        if fingerprint != self.fingerprint {
            return Err(HarnessError::InvalidManifest {
                path,
                message: format!(
                    "its config has fingerprint {fingerprint}, not the recorded {}",
                    self.fingerprint
                ),
            });
        }
        Ok(config)
    }

    /// Writes `dir/run.json` atomically.
    ///
    /// # Errors
    /// [`HarnessError::Io`].
    pub fn write(&self, dir: &Path) -> Result<(), HarnessError> {
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        write_atomic(&dir.join(MANIFEST_FILE), text.as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so that a
/// reader never sees a half-written file.
///
/// # Errors
/// [`HarnessError::Io`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), HarnessError> {
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp: PathBuf = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        HarnessError::io(path, e)
    })
}

/// Renders records as JSONL, one line each.
pub(crate) fn to_jsonl<'a>(records: impl IntoIterator<Item = &'a EpisodeRecord>) -> String {
    let mut out = String::new();
    for r in records {
        out.push_str(&record_line(r));
    }
    out
}

/// One record as a JSON line (with its newline).
pub(crate) fn record_line(record: &EpisodeRecord) -> String {
    // A record holds only strings, integers, finite floats and booleans: serialisation cannot fail.
    let mut line = serde_json::to_string(record).unwrap_or_default();
    line.push('\n');
    line
}

/// Reads every valid record of a records file, in file order, without checking it against a
/// config. A truncated last line is skipped.
///
/// # Errors
/// [`HarnessError::Io`] or [`HarnessError::InvalidRecord`] for a complete line that is not a
/// record.
pub fn read_records(path: &Path) -> Result<Vec<EpisodeRecord>, HarnessError> {
    let text = std::fs::read_to_string(path).map_err(|e| HarnessError::io(path, e))?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    text[..complete]
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| HarnessError::InvalidRecord {
                path: path.to_path_buf(),
                line: i + 1,
                message: e.to_string(),
            })
        })
        .collect()
}
