//! The cross-entropy method over a parametrised policy family, as an Algorithm 2 policy search.
//!
//! Each iteration samples a population of parameter vectors from a diagonal Gaussian, evaluates
//! their surrogate values, and refits the Gaussian to the best `elites` of them (ties broken by
//! sampling order). The standard deviation is kept above `min_std` so the search never collapses
//! on an ε-wide region before the iterations run out. The generator is a seeded `ChaCha8Rng`, so
//! a search is a pure function of its configuration and seed.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::{
    HullPolicy, IntervalSystem, IrcError, PolicySearch, PolicySet, SearchOutcome, SurrogateConfig,
    search::run_set,
};

/// A family of policies indexed by a real parameter vector θ_π ∈ ℝ^dim.
pub trait PolicyFamily<S: IntervalSystem + ?Sized> {
    /// The number of parameters.
    fn dim(&self) -> usize;

    /// The action of the policy with parameters `params` (of length [`dim`](Self::dim)) at step
    /// `t` given the predicted hull.
    fn act(&self, params: &[f64], hull: &S::Hull, t: usize) -> S::Action;
}

/// One member of a [`PolicyFamily`]: the family and a parameter vector.
#[derive(Clone, Copy, Debug)]
pub struct Parametrised<'a, F> {
    /// The family.
    pub family: &'a F,
    /// The parameters.
    pub params: &'a [f64],
}

impl<S: IntervalSystem + ?Sized, F: PolicyFamily<S>> HullPolicy<S> for Parametrised<'_, F> {
    fn act(&self, hull: &S::Hull, t: usize) -> S::Action {
        self.family.act(self.params, hull, t)
    }
}

/// Settings of the cross-entropy method.
#[derive(Clone, Debug, PartialEq)]
pub struct CemConfig {
    /// Policies sampled per iteration (≥ 1).
    pub population: usize,
    /// Policies kept to refit the sampling distribution (1 ≤ elites ≤ population).
    pub elites: usize,
    /// Iterations (≥ 1); the search evaluates `population × iterations` policies.
    pub iterations: usize,
    /// Initial mean of the parameters (length = the family's dimension).
    pub initial_mean: Vec<f64>,
    /// Initial standard deviation of each parameter (same length, each > 0).
    pub initial_std: Vec<f64>,
    /// Floor on every standard deviation after a refit (≥ 0).
    pub min_std: f64,
    /// Seed of the sampling generator.
    pub seed: u64,
}

impl CemConfig {
    /// A config with the given initial mean and standard deviation (one entry per parameter)
    /// and the defaults: 32 policies per iteration, the best 8 kept, 10 iterations, a floor of
    /// 1e-3 on the standard deviations, seed 0. Change the public fields for other settings.
    #[must_use]
    pub fn new(initial_mean: Vec<f64>, initial_std: Vec<f64>) -> Self {
        Self {
            population: 32,
            elites: 8,
            iterations: 10,
            initial_mean,
            initial_std,
            min_std: 1e-3,
            seed: 0,
        }
    }
}

/// The cross-entropy policy search over a [`PolicyFamily`], as an Algorithm 2 policy search.
///
/// Each iteration samples a population of parameter vectors from a diagonal Gaussian, evaluates
/// their surrogate values, and refits the Gaussian to the best `elites` of them (ties broken by
/// sampling order). The standard deviation is kept above `min_std` so the search never collapses
/// on an ε-wide region before the iterations run out. The generator is a seeded `ChaCha8Rng`, so
/// a search is a pure function of its configuration and seed.
#[derive(Clone, Debug)]
pub struct CrossEntropy<F> {
    family: F,
    config: CemConfig,
    surrogate: SurrogateConfig,
}

impl<F> CrossEntropy<F> {
    /// A search over `family` with the given settings, evaluating on `surrogate`.
    ///
    /// `dim` is the family's dimension, checked against the mean and standard deviation.
    ///
    /// # Errors
    /// [`IrcError::InvalidSetting`] or [`IrcError::DimensionMismatch`] naming the setting.
    pub fn new(
        family: F,
        dim: usize,
        config: CemConfig,
        surrogate: SurrogateConfig,
    ) -> Result<Self, IrcError> {
        let bad = |field, value: String, expected| {
            Err(IrcError::InvalidSetting { field, value, expected })
        };
        if config.population == 0 {
            return bad("population", "0".into(), "at least 1");
        }
        if config.elites == 0 || config.elites > config.population {
            return bad("elites", config.elites.to_string(), "between 1 and the population");
        }
        if config.iterations == 0 {
            return bad("iterations", "0".into(), "at least 1");
        }
        if !(config.min_std >= 0.0 && config.min_std.is_finite()) {
            return bad("min_std", config.min_std.to_string(), "a finite value ≥ 0");
        }
        for (what, v) in
            [("initial_mean", &config.initial_mean), ("initial_std", &config.initial_std)]
        {
            if v.len() != dim {
                return Err(IrcError::DimensionMismatch { what, expected: dim, got: v.len() });
            }
        }
        if let Some(m) = config.initial_mean.iter().find(|m| !m.is_finite()) {
            return bad("initial_mean", m.to_string(), "finite values");
        }
        if let Some(s) = config.initial_std.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return bad("initial_std", s.to_string(), "finite values > 0");
        }
        Ok(Self { family, config, surrogate })
    }

    /// The settings.
    pub fn config(&self) -> &CemConfig {
        &self.config
    }
}

/// The state of one CEM run: Algorithm 2's policy set Π.
struct CemRun<'a, F> {
    family: &'a F,
    config: &'a CemConfig,
    rng: ChaCha8Rng,
    mean: Vec<f64>,
    std: Vec<f64>,
    iteration: usize,
    order: Vec<usize>,
}

impl<F> CemRun<'_, F> {
    /// Draws the population into `members` (reusing their storage).
    fn sample(&mut self, members: &mut Vec<Vec<f64>>) {
        members.resize_with(self.config.population, Vec::new);
        for member in members.iter_mut() {
            member.clear();
            for (m, s) in self.mean.iter().zip(&self.std) {
                let z: f64 = StandardNormal.sample(&mut self.rng);
                member.push(m + s * z);
            }
        }
    }
}

impl<S: IntervalSystem + ?Sized, F: PolicyFamily<S>> PolicySet<S> for CemRun<'_, F> {
    type Member = Vec<f64>;

    fn policy<'a>(&'a self, member: &'a Vec<f64>) -> impl HullPolicy<S> + 'a {
        Parametrised { family: self.family, params: member }
    }

    fn initial(&mut self) -> Vec<Vec<f64>> {
        let mut members = Vec::with_capacity(self.config.population.min(crate::PREALLOCATED));
        self.sample(&mut members);
        members
    }

    fn update(&mut self, members: &mut Vec<Vec<f64>>, values: &[f64]) -> bool {
        self.iteration += 1;
        if self.iteration >= self.config.iterations {
            return false;
        }
        // Elites: the highest values, ties by sampling order (a stable sort keeps it).
        self.order.clear();
        self.order.extend(0..members.len());
        self.order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
        let elites = &self.order[..self.config.elites];
        let k = elites.len() as f64;
        for (d, (mean, std)) in self.mean.iter_mut().zip(&mut self.std).enumerate() {
            let m = elites.iter().map(|&i| members[i][d]).sum::<f64>() / k;
            let var = elites.iter().map(|&i| (members[i][d] - m).powi(2)).sum::<f64>() / k;
            *mean = m;
            *std = var.sqrt().max(self.config.min_std);
        }
        self.sample(members);
        true
    }
}

impl<S: IntervalSystem + ?Sized, F: PolicyFamily<S>> PolicySearch<S> for CrossEntropy<F> {
    type Policy = Vec<f64>;

    fn search_over(
        &mut self,
        system: &S,
        initials: &[S::Hull],
    ) -> Result<SearchOutcome<Vec<f64>>, IrcError> {
        if self.family.dim() != self.config.initial_mean.len() {
            return Err(IrcError::DimensionMismatch {
                what: "initial_mean",
                expected: self.family.dim(),
                got: self.config.initial_mean.len(),
            });
        }
        let mut run = CemRun {
            family: &self.family,
            config: &self.config,
            rng: ChaCha8Rng::seed_from_u64(self.config.seed),
            mean: self.config.initial_mean.clone(),
            std: self.config.initial_std.clone(),
            iteration: 0,
            order: Vec::with_capacity(self.config.population.min(crate::PREALLOCATED)),
        };
        run_set(system, initials, self.surrogate, &mut run)
    }
}
