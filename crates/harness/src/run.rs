//! Running an experiment: every pending (agent, episode) pair in parallel on a rayon pool, one
//! JSONL record per finished episode, resume after an interruption, shards, merging shards, and
//! the summary and plot of a complete run.

use std::collections::BTreeMap;
use std::fmt;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{IsTerminal as _, Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::config::ExperimentConfig;
use crate::episode::{Episode, EpisodeRunner, episode_seed};
use crate::error::HarnessError;
use crate::plot::returns_svg;
use crate::records::{
    EpisodeRecord, LoadedRecords, Manifest, RECORDS_FILE, load_records, record_line, to_jsonl,
    write_atomic,
};
use crate::summary::{SUMMARY_FILES, Summary};

/// Runs only the episodes whose index is `index` modulo `count` (`--shard index/count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl Shard {
    /// The whole experiment (`0/1`).
    pub const ALL: Self = Self { index: 0, count: 1 };

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`HarnessError::InvalidShard`] unless `index < count`.
    pub fn new(index: u64, count: u64) -> Result<Self, HarnessError> {
        if index < count {
            Ok(Self { index, count })
        } else {
            Err(HarnessError::InvalidShard { value: format!("{index}/{count}") })
        }
    }

    /// The shard's index `k`.
    #[must_use]
    pub fn index(self) -> u64 {
        self.index
    }

    /// The number of shards `n`.
    #[must_use]
    pub fn count(self) -> u64 {
        self.count
    }

    /// Whether episode `episode` belongs to this shard.
    #[must_use]
    pub fn contains(self, episode: u64) -> bool {
        episode % self.count == self.index
    }
}

impl Default for Shard {
    fn default() -> Self {
        Self::ALL
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = HarnessError;

    /// Parses `k/n`.
    fn from_str(s: &str) -> Result<Self, HarnessError> {
        let invalid = || HarnessError::InvalidShard { value: s.into() };
        let (k, n) = s.split_once('/').ok_or_else(invalid)?;
        let k: u64 = k.trim().parse().map_err(|_| invalid())?;
        let n: u64 = n.trim().parse().map_err(|_| invalid())?;
        if k < n { Ok(Self { index: k, count: n }) } else { Err(invalid()) }
    }
}

/// Whether to draw a progress bar.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Progress {
    /// A bar with ETA on stderr if stderr is a terminal, nothing otherwise.
    #[default]
    Auto,
    /// Never draw.
    Hidden,
}

/// The most worker threads a run accepts ([`RunOptions::threads`], `--threads`). Episodes are
/// CPU-bound, so threads beyond the cores only add memory and scheduling; the cap keeps a typo
/// such as `--threads 100000` from spawning a hundred thousand threads.
pub const MAX_THREADS: usize = 1024;

/// Checks a worker-thread count: 1 to [`MAX_THREADS`].
pub(crate) fn check_threads(threads: usize) -> Result<(), HarnessError> {
    match threads {
        0 => Err(HarnessError::ZeroThreads),
        t if t > MAX_THREADS => Err(HarnessError::TooManyThreads { threads: t, max: MAX_THREADS }),
        _ => Ok(()),
    }
}

/// How to run (not part of the config: it does not change any result).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunOptions {
    /// Worker threads of the run's own rayon pool, 1 to [`MAX_THREADS`].
    pub threads: usize,
    /// Which episodes to run.
    pub shard: Shard,
    /// Progress bar.
    pub progress: Progress,
}

impl Default for RunOptions {
    /// All available cores (at most [`MAX_THREADS`]), the whole experiment, automatic progress.
    fn default() -> Self {
        Self {
            threads: std::thread::available_parallelism()
                .map_or(1, std::num::NonZero::get)
                .min(MAX_THREADS),
            shard: Shard::ALL,
            progress: Progress::Auto,
        }
    }
}

/// What a run or a merge did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// The output folder.
    pub out_dir: PathBuf,
    /// The run fingerprint ([`ExperimentConfig::fingerprint`]: the config and the sources).
    pub fingerprint: String,
    /// (agent, episode) pairs of the whole experiment.
    pub expected: usize,
    /// Pairs recorded in the output folder now.
    pub recorded: usize,
    /// Pairs that were already recorded when the run started (resumed), or read (merge).
    pub reused: usize,
    /// Pairs run now.
    pub ran: usize,
    /// The summary, written to the folder, if the run is complete.
    pub summary: Option<Summary>,
}

impl RunReport {
    /// Whether every pair of the experiment is recorded.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.summary.is_some()
    }

    /// A one-paragraph account for the terminal.
    #[must_use]
    pub fn status(&self) -> String {
        let head = format!(
            "{}: {} of {} episodes recorded ({} run now, {} already there); fingerprint {}",
            self.out_dir.display(),
            self.recorded,
            self.expected,
            self.ran,
            self.reused,
            self.fingerprint
        );
        if self.is_complete() {
            format!("{head}\ncomplete: wrote {}", SUMMARY_FILES.join(", "))
        } else {
            format!(
                "{head}\nincomplete: no summary written (run the missing episodes or shards into \
                 the same folder, or merge the shards' folders)"
            )
        }
    }
}

/// File name of the lock an active run holds in its output folder (it contains the process id).
pub const LOCK_FILE: &str = "run.lock";

/// The lock of an output folder: an exclusive [`File::try_lock`] on `run.lock`, which the
/// operating system releases when the file is closed, so also when the process dies (even by
/// SIGKILL). A `run.lock` left behind without a lock on it is therefore free to take, whatever
/// it holds. The holder writes its process id into the file for the error message of a second
/// run, and removes the file on drop.
#[derive(Debug)]
struct FolderLock {
    path: PathBuf,
    /// Holds the lock while open.
    _file: File,
}

impl FolderLock {
    fn acquire(dir: &Path) -> Result<Self, HarnessError> {
        let path = dir.join(LOCK_FILE);
        // A holder removes the file before it releases the lock, so the file we locked may have
        // been unlinked in between (a third run then creates and locks a new one): try again.
        for _ in 0..3 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| HarnessError::io(&path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let mut text = String::new();
                    // The holder may not have written its id yet: then no id is named.
                    let _ = file.read_to_string(&mut text);
                    let pid = text.trim().parse::<u32>().ok().filter(|&p| p != 0);
                    return Err(HarnessError::FolderLocked { dir: dir.to_path_buf(), pid });
                }
                Err(TryLockError::Error(e)) => return Err(HarnessError::io(&path, e)),
            }
            if !still_at(&file, &path) {
                continue;
            }
            file.set_len(0)
                .and_then(|()| file.write_all(format!("{}\n", std::process::id()).as_bytes()))
                .map_err(|e| HarnessError::io(&path, e))?;
            return Ok(Self { path, _file: file });
        }
        Err(HarnessError::FolderLocked { dir: dir.to_path_buf(), pid: None })
    }
}

/// Whether `path` still names the open `file` (it was not removed or replaced since it was
/// opened). Where the file's identity cannot be read, it is assumed to.
fn still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Removed while still locked (the file closes after this), see `acquire`.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Appends record lines to `records.jsonl`, one whole line per `write` call, from any thread.
struct RecordWriter {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl RecordWriter {
    fn write(&self, record: &EpisodeRecord) -> Result<(), HarnessError> {
        let line = record_line(record);
        let mut file = self.file.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        file.write_all(line.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|e| HarnessError::io(&self.path, e))
    }
}

/// Creates `dir`, checks or writes its manifest, and loads (and repairs) its records.
fn open_output(dir: &Path, config: &ExperimentConfig) -> Result<LoadedRecords, HarnessError> {
    std::fs::create_dir_all(dir).map_err(|e| HarnessError::io(dir, e))?;
    let records_path = dir.join(RECORDS_FILE);
    let fingerprint = config.fingerprint();
    match Manifest::load(dir)? {
        Some(m) if m.fingerprint != fingerprint => {
            return Err(HarnessError::FingerprintMismatch {
                dir: dir.to_path_buf(),
                expected: fingerprint,
                found: m.fingerprint,
            });
        }
        Some(_) => {}
        None if records_path.exists() => {
            return Err(HarnessError::MissingManifest { dir: dir.to_path_buf() });
        }
        None => Manifest::new(config).write(dir)?,
    }
    let mut loaded = LoadedRecords::default();
    load_records(&records_path, config, &mut loaded)?;
    if loaded.truncated {
        // An interrupted write left a partial last line: cut it away so appends start clean.
        let file = OpenOptions::new()
            .write(true)
            .open(&records_path)
            .map_err(|e| HarnessError::io(&records_path, e))?;
        file.set_len(loaded.valid_len).map_err(|e| HarnessError::io(&records_path, e))?;
    }
    Ok(loaded)
}

/// Writes the summary files and the plot if `records` complete the run; removes stale ones if not.
fn finish(
    dir: &Path,
    config: &ExperimentConfig,
    records: &BTreeMap<(usize, u64), EpisodeRecord>,
    reused: usize,
    ran: usize,
) -> Result<RunReport, HarnessError> {
    let summary = match Summary::from_records(config, records.values()) {
        Ok(summary) => {
            summary.write(dir)?;
            write_atomic(
                &dir.join("returns.svg"),
                returns_svg(config, records.values()).as_bytes(),
            )?;
            Some(summary)
        }
        Err(HarnessError::Incomplete { .. }) => {
            for name in SUMMARY_FILES {
                match std::fs::remove_file(dir.join(name)) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(HarnessError::io(dir.join(name), e));
                    }
                    _ => {}
                }
            }
            None
        }
        Err(e) => return Err(e),
    };
    Ok(RunReport {
        out_dir: dir.to_path_buf(),
        fingerprint: config.fingerprint(),
        expected: config.total_episodes(),
        recorded: records.len(),
        reused,
        ran,
        summary,
    })
}

/// Runs the experiment `config` with `runner` into `out_dir`, resuming what is already there.
///
/// * Writes `run.json` (the config's fingerprint and normalised TOML) on the first run; a later
///   run into the same folder must have the same fingerprint, and so must every record already
///   in `records.jsonl` ([`HarnessError::RecordFingerprintMismatch`] otherwise).
/// * Reads `records.jsonl`, cuts away a truncated last line, and skips the (agent, episode)
///   pairs already recorded; runs the others of `options.shard` in parallel on a pool of
///   `options.threads` threads, appending one line per finished episode (flushed per line).
/// * When every pair of the experiment is recorded, writes `summary.md`, `summary.csv`,
///   `summary.json` and `returns.svg` (each atomically), computed from the records as read back
///   from the file, so a resumed run summarises exactly like an uninterrupted one.
///
/// One run at a time per output folder: the run holds a lock on `run.lock` (see [`LOCK_FILE`]),
/// released when it ends or its process dies, and a second run into the folder meanwhile fails
/// with [`HarnessError::FolderLocked`]. To run shards in parallel, give each its own folder and
/// [`merge`] them.
///
/// # Errors
/// An invalid config, shard or thread count; an output folder of another config; an invalid
/// record; an I/O error; an invalid outcome; or the first runner failure
/// ([`HarnessError::Episode`]). Records written before an error stay, and a later call resumes.
pub fn run_experiment<R: EpisodeRunner>(
    config: &ExperimentConfig,
    runner: &R,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<RunReport, HarnessError> {
    config.validate()?;
    check_threads(options.threads)?;
    std::fs::create_dir_all(out_dir).map_err(|e| HarnessError::io(out_dir, e))?;
    let _lock = FolderLock::acquire(out_dir)?;
    let loaded = open_output(out_dir, config)?;
    let reused = loaded.by_key.len();
    let fingerprint = config.fingerprint();
    let e = &config.experiment;
    // Episode-major order, so that an interrupted run has every agent on its first episodes.
    let pending: Vec<(usize, u64)> = (0..e.episodes)
        .filter(|&i| options.shard.contains(i))
        .flat_map(|i| (0..config.agents.len()).map(move |a| (a, i)))
        .filter(|key| !loaded.by_key.contains_key(key))
        .collect();

    let records_path = out_dir.join(RECORDS_FILE);
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&records_path)
        .map_err(|err| HarnessError::io(&records_path, err))?;
    let writer = RecordWriter { path: records_path.clone(), file: Mutex::new(file) };

    let draw = match options.progress {
        Progress::Auto if std::io::stderr().is_terminal() => ProgressDrawTarget::stderr(),
        _ => ProgressDrawTarget::hidden(),
    };
    let bar = ProgressBar::with_draw_target(Some(pending.len() as u64), draw);
    if let Ok(style) = ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} episodes, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar.set_prefix(e.name.clone());

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .thread_name(|i| format!("harness-{i}"))
        .build()
        .map_err(|err| HarnessError::ThreadPool {
            threads: options.threads,
            message: err.to_string(),
        })?;
    let result = pool.install(|| {
        pending.par_iter().try_for_each(|&(a, index)| {
            let agent = &config.agents[a];
            let seed = episode_seed(e.seed, index);
            let episode = Episode {
                agent,
                profile: agent.profile_or(e.profile),
                index,
                seed,
                decisions: e.decisions,
            };
            let outcome = runner.run(&episode).map_err(|source| HarnessError::Episode {
                agent: agent.name.clone(),
                episode: index,
                seed,
                source: Box::new(source),
            })?;
            if let Some(message) = outcome.contract_violation(e.decisions) {
                return Err(HarnessError::InvalidOutcome {
                    agent: agent.name.clone(),
                    episode: index,
                    message,
                });
            }
            writer.write(&EpisodeRecord::new(&fingerprint, &agent.name, index, seed, outcome))?;
            bar.inc(1);
            Ok(())
        })
    });
    bar.finish_and_clear();
    drop(writer);
    result?;

    // Summarise from the file as written: every record goes through the same JSON round trip.
    let mut all = LoadedRecords::default();
    load_records(&records_path, config, &mut all)?;
    finish(out_dir, config, &all.by_key, reused, pending.len())
}

/// Merges the records of shard runs of one config into `out_dir` and summarises them if complete.
///
/// Each input is an output folder (its `run.json` and `records.jsonl`) or a records file (with
/// the `run.json` of its folder). All manifests must have the same fingerprint. A pair recorded
/// in several inputs must have the same outcome (planning times may differ; the first input's
/// record is kept); a truncated last line of an input is skipped (inputs are never modified).
/// `out_dir` gets `run.json`, `records.jsonl` (sorted by agent, then episode, written atomically)
/// and, if every pair is present, the summary and plot. `out_dir` may be one of the input
/// folders; otherwise it must not hold a `records.jsonl` already. The merge holds `out_dir`'s
/// lock while it writes.
///
/// # Errors
/// [`HarnessError::NothingToMerge`], [`HarnessError::MissingManifest`],
/// [`HarnessError::MergeFingerprintMismatch`], [`HarnessError::ConflictingRecords`],
/// [`HarnessError::OutputNotEmpty`], [`HarnessError::FolderLocked`], an invalid record or an
/// I/O error.
pub fn merge(inputs: &[PathBuf], out_dir: &Path) -> Result<RunReport, HarnessError> {
    let mut sources: Vec<(PathBuf, PathBuf)> = Vec::new(); // (folder, records file)
    for input in inputs {
        if !input.exists() {
            return Err(HarnessError::Io {
                path: input.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no such shard folder or records file",
                ),
            });
        }
        if input.is_dir() {
            sources.push((input.clone(), input.join(RECORDS_FILE)));
        } else {
            let dir = input.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf);
            let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir };
            sources.push((dir, input.clone()));
        }
    }
    let Some((first_dir, _)) = sources.first() else {
        return Err(HarnessError::NothingToMerge);
    };
    let first = Manifest::load(first_dir)?
        .ok_or_else(|| HarnessError::MissingManifest { dir: first_dir.clone() })?;
    let config = first.config(first_dir)?;
    let mut all = LoadedRecords::default();
    for (dir, file) in &sources {
        let manifest = Manifest::load(dir)?
            .ok_or_else(|| HarnessError::MissingManifest { dir: dir.clone() })?;
        if manifest.fingerprint != first.fingerprint {
            return Err(HarnessError::MergeFingerprintMismatch {
                first: first_dir.clone(),
                expected: first.fingerprint.clone(),
                path: dir.clone(),
                found: manifest.fingerprint,
            });
        }
        if !file.exists() {
            return Err(HarnessError::io(
                file,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no records file"),
            ));
        }
        load_records(file, &config, &mut all)?;
    }
    std::fs::create_dir_all(out_dir).map_err(|e| HarnessError::io(out_dir, e))?;
    let _lock = FolderLock::acquire(out_dir)?;
    let out_is_input = sources.iter().any(|(dir, _)| same_dir(dir, out_dir));
    if !out_is_input && out_dir.join(RECORDS_FILE).exists() {
        return Err(HarnessError::OutputNotEmpty { dir: out_dir.to_path_buf() });
    }
    if !out_is_input || Manifest::load(out_dir)?.is_none() {
        first.write(out_dir)?;
    }
    write_atomic(&out_dir.join(RECORDS_FILE), to_jsonl(all.by_key.values()).as_bytes())?;
    let n = all.by_key.len();
    finish(out_dir, &config, &all.by_key, n, 0)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Reads an output folder's manifest and records and summarises them (for a folder written by
/// an older version, or to print the table of a finished run).
///
/// # Errors
/// [`HarnessError::MissingManifest`], [`HarnessError::Incomplete`], an invalid record or an
/// I/O error.
pub fn summarize_dir(dir: &Path) -> Result<Summary, HarnessError> {
    let manifest = Manifest::load(dir)?
        .ok_or_else(|| HarnessError::MissingManifest { dir: dir.to_path_buf() })?;
    let config = manifest.config(dir)?;
    let mut all = LoadedRecords::default();
    load_records(&dir.join(RECORDS_FILE), &config, &mut all)?;
    Summary::from_records(&config, all.by_key.values())
}
