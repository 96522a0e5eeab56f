//! Episodes: their seeds, the [`EpisodeRunner`] trait the real agents implement, and what an
//! episode produces.

use traffic::Profile;

use crate::config::AgentSpec;

/// The golden-ratio increment of SplitMix64, `⌊2⁶⁴ / φ⌋` (odd).
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// One step of SplitMix64 (Steele, Lea & Flood 2014) from state `x`: `z = x + golden`, then the
/// variant-13 finaliser. A bijection of `u64`.
#[must_use]
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(GOLDEN);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of episode `index` of an experiment with master seed `master`:
/// `splitmix64(master ^ index · golden)` (wrapping product, golden = `0x9E3779B97F4A7C15`).
///
/// It depends on nothing else (not on the agent, the shard or the thread count), so every agent
/// faces the same episodes, and for a fixed master seed distinct episodes get distinct seeds
/// (the map is a composition of bijections of `u64`).
#[must_use]
pub fn episode_seed(master: u64, index: u64) -> u64 {
    splitmix64(master ^ index.wrapping_mul(GOLDEN))
}

/// Everything a runner needs to play one episode.
#[derive(Clone, Copy, Debug)]
pub struct Episode<'a> {
    /// The agent to run.
    pub agent: &'a AgentSpec,
    /// The profile to run it in (the agent's override, else the experiment's).
    pub profile: Profile,
    /// Index of the episode in the experiment, `0..episodes`.
    pub index: u64,
    /// The episode's seed, [`episode_seed`]`(master, index)`: seeds the scene (and any randomness
    /// of the agent's models).
    pub seed: u64,
    /// Maximum number of decisions.
    pub decisions: usize,
}

/// What one episode produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeOutcome {
    /// The reward of every decision made, in order. Its length is the number of decisions made:
    /// at most [`Episode::decisions`], fewer if the episode ended early.
    pub rewards: Vec<f64>,
    /// Whether the episode ended in a crash.
    pub crashed: bool,
    /// Total time spent in the planner's calls, in seconds (not the scene's own stepping).
    pub planning_seconds: f64,
}

impl EpisodeOutcome {
    /// The episode's return: the undiscounted sum of its rewards, added in order.
    #[must_use]
    pub fn total_return(&self) -> f64 {
        self.rewards.iter().sum()
    }

    /// Decisions made.
    #[must_use]
    pub fn decisions(&self) -> usize {
        self.rewards.len()
    }

    /// Why the outcome breaks the episode contract, if it does.
    pub(crate) fn contract_violation(&self, max_decisions: usize) -> Option<String> {
        if self.rewards.len() > max_decisions {
            return Some(format!(
                "{} rewards for at most {max_decisions} decisions",
                self.rewards.len()
            ));
        }
        if let Some((i, r)) = self.rewards.iter().enumerate().find(|(_, r)| !r.is_finite()) {
            return Some(format!("reward {i} is {r}, expected a finite number"));
        }
        let total = self.total_return();
        if !total.is_finite() {
            return Some(format!(
                "the return (sum of rewards) is {total}, expected a finite number"
            ));
        }
        if !(self.planning_seconds.is_finite() && self.planning_seconds >= 0.0) {
            return Some(format!(
                "planning time {} s, expected a finite non-negative number",
                self.planning_seconds
            ));
        }
        None
    }
}

/// Plays episodes of an agent. The harness calls it from several threads at once, for
/// different (agent, episode) pairs, and expects the result to depend only on its argument.
///
/// Closures `Fn(&Episode<'_>) -> Result<EpisodeOutcome, E>` implement it.
pub trait EpisodeRunner: Sync {
    /// The runner's failure.
    type Error: std::error::Error + Send + Sync + 'static;

    /// Plays one episode.
    ///
    /// # Errors
    /// Whatever the runner cannot do; the harness stops the run and reports it, and the records
    /// already written stay for a resume.
    fn run(&self, episode: &Episode<'_>) -> Result<EpisodeOutcome, Self::Error>;
}

impl<F, E> EpisodeRunner for F
where
    F: Fn(&Episode<'_>) -> Result<EpisodeOutcome, E> + Sync,
    E: std::error::Error + Send + Sync + 'static,
{
    type Error = E;

    fn run(&self, episode: &Episode<'_>) -> Result<EpisodeOutcome, E> {
        self(episode)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_stream() {
        // The reference generator's first outputs from state 0 (the state advances by golden).
        let mut state = 0u64;
        let mut next = || {
            let out = splitmix64(state);
            state = state.wrapping_add(GOLDEN);
            out
        };
        assert_eq!(next(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(next(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(next(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn outcome_totals_and_contract() {
        let o = EpisodeOutcome { rewards: vec![0.5, 0.25], crashed: false, planning_seconds: 0.1 };
        assert!((o.total_return() - 0.75).abs() < 1e-15);
        assert_eq!(o.decisions(), 2);
        assert_eq!(o.contract_violation(2), None);
        assert!(o.contract_violation(1).is_some_and(|m| m.contains("2 rewards")));
        let nan = EpisodeOutcome { rewards: vec![f64::NAN], ..o.clone() };
        assert!(nan.contract_violation(2).is_some_and(|m| m.contains("NaN")));
        let huge = EpisodeOutcome { rewards: vec![f64::MAX, f64::MAX], ..o.clone() };
        assert!(huge.contract_violation(2).is_some_and(|m| m.contains("sum of rewards")));
        let neg = EpisodeOutcome { planning_seconds: -1.0, ..o };
        assert!(neg.contract_violation(2).is_some_and(|m| m.contains("-1")));
    }
}
