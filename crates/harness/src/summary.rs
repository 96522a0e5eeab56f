//! The summary of a complete run: per agent the worst-case return, mean ± standard deviation, a
//! 95 % Student t confidence interval of the mean, the crash rate and the planning time per
//! decision, beside the paper's numbers; as Markdown, CSV, JSON and a terminal table.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::{ExperimentConfig, PaperReference};
use crate::error::HarnessError;
use crate::records::{EpisodeRecord, write_atomic};
use crate::stats::SampleStats;

/// File names of the summary outputs.
pub const SUMMARY_FILES: [&str; 4] = ["summary.md", "summary.csv", "summary.json", "returns.svg"];

/// How the confidence interval is computed (recorded in `summary.json`).
pub const CI_METHOD: &str =
    "student-t 95% interval of the mean: mean ± t(0.975, n-1) · s / sqrt(n)";

/// The summary of one agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSummary {
    /// The agent's name.
    pub agent: String,
    /// Planner config name.
    pub planner: String,
    /// Model set config name.
    pub models: String,
    /// Budget as given.
    pub budget: u64,
    /// Budget unit config name.
    pub budget_unit: String,
    /// Tree expansions per decision.
    pub expansions: u64,
    /// Discount factor.
    pub gamma: f64,
    /// Profile the agent ran in.
    pub profile: String,
    /// Episodes summarised.
    pub episodes: usize,
    /// Worst-case (minimum) return.
    pub worst: f64,
    /// Best return.
    pub best: f64,
    /// Mean return.
    pub mean: f64,
    /// Sample standard deviation of the return (`None` for one episode).
    pub std: Option<f64>,
    /// Lower end of the 95 % confidence interval of the mean.
    pub ci_low: Option<f64>,
    /// Upper end of the 95 % confidence interval of the mean.
    pub ci_high: Option<f64>,
    /// Episodes that ended in a crash.
    pub crashes: usize,
    /// `crashes / episodes`.
    pub crash_rate: f64,
    /// Mean planning time per decision, milliseconds (`None` if no decision was made).
    pub ms_per_decision: Option<f64>,
    /// The paper's numbers, if the config has them.
    pub paper: Option<PaperReference>,
}

/// The summary of a complete run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// The experiment's name.
    pub experiment: String,
    /// The run fingerprint (config and sources).
    pub fingerprint: String,
    /// Episodes per agent.
    pub episodes: u64,
    /// Master seed.
    pub seed: u64,
    /// Experiment profile.
    pub profile: String,
    /// Decisions per episode.
    pub decisions: usize,
    /// [`CI_METHOD`].
    pub ci_method: String,
    /// One entry per agent, in config order.
    pub agents: Vec<AgentSummary>,
}

/// Groups records by agent (config order), each sorted by episode index. Records of agents not in
/// the config are ignored.
pub(crate) fn group_by_agent<'a>(
    config: &ExperimentConfig,
    records: impl IntoIterator<Item = &'a EpisodeRecord>,
) -> Vec<Vec<&'a EpisodeRecord>> {
    let mut groups: Vec<Vec<&EpisodeRecord>> = vec![Vec::new(); config.agents.len()];
    for r in records {
        if let Some(i) = config.agents.iter().position(|a| a.name == r.agent) {
            groups[i].push(r);
        }
    }
    for g in &mut groups {
        g.sort_by_key(|r| r.episode);
    }
    groups
}

impl Summary {
    /// Summarises the records of a complete run of `config`. The result depends only on the set
    /// of records, not on their order.
    ///
    /// # Errors
    /// [`HarnessError::Incomplete`] unless every agent has exactly episodes `0..episodes`.
    pub fn from_records<'a>(
        config: &ExperimentConfig,
        records: impl IntoIterator<Item = &'a EpisodeRecord>,
    ) -> Result<Self, HarnessError> {
        let e = &config.experiment;
        let groups = group_by_agent(config, records);
        let recorded: usize = groups.iter().map(Vec::len).sum();
        let expected = config.total_episodes();
        let complete = groups.iter().all(|g| {
            g.len() as u64 == e.episodes && g.iter().enumerate().all(|(i, r)| r.episode == i as u64)
        });
        if !complete {
            return Err(HarnessError::Incomplete { recorded, expected });
        }
        let agents = config
            .agents
            .iter()
            .zip(&groups)
            .map(|(spec, group)| {
                let returns: Vec<f64> = group.iter().map(|r| r.total_return).collect();
                // `complete` guarantees at least one episode per agent.
                let stats = SampleStats::of(&returns).unwrap_or(SampleStats {
                    n: 0,
                    min: f64::NAN,
                    max: f64::NAN,
                    mean: f64::NAN,
                    std: None,
                    ci95: None,
                });
                let crashes = group.iter().filter(|r| r.crashed).count();
                let decisions: usize = group.iter().map(|r| r.decisions).sum();
                let seconds: f64 = group.iter().map(|r| r.planning_seconds).sum();
                AgentSummary {
                    agent: spec.name.clone(),
                    planner: spec.planner.name().into(),
                    models: match (spec.split, spec.refine) {
                        (Some(sp), _) => format!(
                            "{} split {}/{}",
                            spec.models.name(),
                            traffic::PARAMETER_NAMES[sp.component],
                            sp.parts
                        ),
                        (None, Some(r)) => {
                            format!("{} refine {}/{}", spec.models.name(), r.rounds, r.pieces)
                        }
                        (None, None) => spec.models.name().into(),
                    },
                    budget: spec.budget.value,
                    budget_unit: spec.budget.unit.name().into(),
                    expansions: spec.budget.expansions(),
                    gamma: spec.gamma,
                    profile: crate::profile_name(spec.profile_or(e.profile)).into(),
                    episodes: stats.n,
                    worst: stats.min,
                    best: stats.max,
                    mean: stats.mean,
                    std: stats.std,
                    ci_low: stats.ci95.map(|c| c.0),
                    ci_high: stats.ci95.map(|c| c.1),
                    crashes,
                    crash_rate: crashes as f64 / stats.n as f64,
                    ms_per_decision: (decisions > 0).then(|| 1e3 * seconds / decisions as f64),
                    paper: spec.paper,
                }
            })
            .collect();
        Ok(Self {
            experiment: e.name.clone(),
            fingerprint: config.fingerprint(),
            episodes: e.episodes,
            seed: e.seed,
            profile: crate::profile_name(e.profile).into(),
            decisions: e.decisions,
            ci_method: CI_METHOD.into(),
            agents,
        })
    }

    fn rows(&self) -> Vec<[String; 10]> {
        let opt = |v: Option<f64>, digits: usize| {
            v.map_or_else(|| "-".into(), |v| format!("{v:.digits$}"))
        };
        self.agents
            .iter()
            .map(|a| {
                [
                    a.agent.clone(),
                    format!("{} {}", a.planner, a.models),
                    format!("{} ({}), γ {}", a.budget, a.expansions, a.gamma),
                    format!("{:.2}", a.worst),
                    format!("{:.2} ± {}", a.mean, opt(a.std, 2)),
                    match (a.ci_low, a.ci_high) {
                        (Some(lo), Some(hi)) => format!("[{lo:.2}, {hi:.2}]"),
                        _ => "-".into(),
                    },
                    format!("{}/{} ({:.0}%)", a.crashes, a.episodes, 100.0 * a.crash_rate),
                    opt(a.ms_per_decision, 1),
                    a.paper.map_or_else(|| "-".into(), |p| format!("{:.2}", p.worst)),
                    a.paper.map_or_else(|| "-".into(), |p| format!("{:.2} ± {:.2}", p.mean, p.std)),
                ]
            })
            .collect()
    }

    const HEADER: [&'static str; 10] = [
        "agent",
        "planner, models",
        "budget (expansions), γ",
        "worst",
        "mean ± std",
        "95% CI of mean",
        "crashes",
        "ms/decision",
        "paper worst",
        "paper mean ± std",
    ];

    fn title(&self) -> String {
        format!(
            "{}: {} episodes per agent, seed {}, profile {}, {} decisions (fingerprint {})",
            self.experiment,
            self.episodes,
            self.seed,
            self.profile,
            self.decisions,
            self.fingerprint
        )
    }

    /// The summary as a Markdown document (title, table, note on the interval).
    #[must_use]
    pub fn to_markdown(&self) -> String {
        let mut out = format!("# {}\n\n", self.title());
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | ").replace('\n', " "));
        out.push_str(&line(&Self::HEADER.map(String::from)));
        out.push_str(&line(&Self::HEADER.map(|_| "---".to_owned())));
        for row in self.rows() {
            let escaped = row.map(|c| c.replace('|', "\\|"));
            out.push_str(&line(&escaped));
        }
        let _ = write!(
            out,
            "\nReturns are undiscounted episode returns. Budget in the config's unit, expansions in \
             parentheses. CI: {}.\n",
            self.ci_method
        );
        out
    }

    /// The summary as CSV (one row per agent, full precision, empty cells for missing values).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "agent,planner,models,budget,budget_unit,expansions,gamma,profile,episodes,worst,best,\
             mean,std,ci_low,ci_high,crashes,crash_rate,ms_per_decision,paper_worst,paper_mean,paper_std\n",
        );
        let num = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
        for a in &self.agents {
            let cells = [
                csv_field(&a.agent),
                csv_field(&a.planner),
                csv_field(&a.models),
                a.budget.to_string(),
                csv_field(&a.budget_unit),
                a.expansions.to_string(),
                a.gamma.to_string(),
                csv_field(&a.profile),
                a.episodes.to_string(),
                a.worst.to_string(),
                a.best.to_string(),
                a.mean.to_string(),
                num(a.std),
                num(a.ci_low),
                num(a.ci_high),
                a.crashes.to_string(),
                a.crash_rate.to_string(),
                num(a.ms_per_decision),
                num(a.paper.map(|p| p.worst)),
                num(a.paper.map(|p| p.mean)),
                num(a.paper.map(|p| p.std)),
            ];
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// The summary as pretty JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        // Every float of a summary of a complete run is finite: serialisation cannot fail.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// The summary as an aligned plain-text table for the terminal.
    #[must_use]
    pub fn format_table(&self) -> String {
        let rows = self.rows();
        let header = Self::HEADER.map(String::from);
        let mut widths = header.clone().map(|h| h.chars().count());
        for row in &rows {
            for (w, c) in widths.iter_mut().zip(row) {
                *w = (*w).max(c.chars().count());
            }
        }
        let fmt_row = |cells: &[String; 10]| {
            let mut line = String::new();
            for (i, (c, w)) in cells.iter().zip(&widths).enumerate() {
                if i > 0 {
                    line.push_str("  ");
                }
                line.push_str(c);
                line.extend(std::iter::repeat_n(' ', w - c.chars().count()));
            }
            line.trim_end().to_owned() + "\n"
        };
        let mut out = self.title() + "\n";
        out.push_str(&fmt_row(&header));
        let rule: usize = widths.iter().sum::<usize>() + 2 * (widths.len() - 1);
        out.push_str(&"-".repeat(rule));
        out.push('\n');
        for row in &rows {
            out.push_str(&fmt_row(row));
        }
        out
    }

    /// Writes `summary.md`, `summary.csv` and `summary.json` into `dir`, each atomically.
    ///
    /// # Errors
    /// [`HarnessError::Io`].
    pub fn write(&self, dir: &Path) -> Result<(), HarnessError> {
        write_atomic(&dir.join("summary.md"), self.to_markdown().as_bytes())?;
        write_atomic(&dir.join("summary.csv"), self.to_csv().as_bytes())?;
        write_atomic(&dir.join("summary.json"), self.to_json().as_bytes())
    }
}

/// Quotes a CSV field if it needs it (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("Oracle"), "Oracle");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
    }
}
