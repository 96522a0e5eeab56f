//! highway-env's `Kinematics` observation (`envs/common/observation.py`,
//! `KinematicObservation`) and the components of the roundabout's reward
//! (`RoundaboutEnv._rewards`, what an env reports in `info["rewards"]`).
//!
//! The observation is a `vehicles_count × features` table: the observer (the ego) first, then
//! up to `vehicles_count − 1` other vehicles closer than [`PERCEPTION_DISTANCE`] (Euclidean),
//! ahead of `−2·LENGTH` on the ego's lane unless `see_behind`, sorted by the absolute lane
//! distance (ties: list order). Coordinates are absolute, or relative to the ego for the other
//! rows (`x, y, vx, vy` only). Features with a range are mapped to \[−1, 1\] and clipped; missing
//! rows are zeros. Everything is computed in `f64` and rounded to `f32` last, as highway-env
//! computes in float64 and casts.

use std::fmt;
use std::str::FromStr;

use crate::TrafficError;
use crate::lane::lmap;
use crate::scene::Scene;
use crate::vehicle::{Behavior, LENGTH, MAX_SPEED, MetaAction, Vehicle};

/// Vehicles farther than this from the observer are not observed: `5 · MAX_SPEED` = 200 m.
pub const PERCEPTION_DISTANCE: f64 = 5.0 * MAX_SPEED;

/// The most rows an observation may ask for.
pub const MAX_OBSERVED_VEHICLES: usize = 64;

/// One column of the Kinematics observation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Feature {
    /// 1 for an observed vehicle, 0 for a padding row.
    Presence,
    /// Position x, m.
    X,
    /// Position y, m.
    Y,
    /// Velocity x, m/s.
    Vx,
    /// Velocity y, m/s.
    Vy,
    /// Heading, rad.
    Heading,
    /// cos(heading).
    CosH,
    /// sin(heading).
    SinH,
}

impl Feature {
    /// Every feature, in the order of their names in highway-env's `Vehicle.to_dict`.
    pub const ALL: [Self; 8] = [
        Self::Presence,
        Self::X,
        Self::Y,
        Self::Vx,
        Self::Vy,
        Self::Heading,
        Self::CosH,
        Self::SinH,
    ];

    /// highway-env's name of the feature.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Presence => "presence",
            Self::X => "x",
            Self::Y => "y",
            Self::Vx => "vx",
            Self::Vy => "vy",
            Self::Heading => "heading",
            Self::CosH => "cos_h",
            Self::SinH => "sin_h",
        }
    }

    /// Whether `absolute = false` makes the feature relative to the observer.
    fn is_relative(self) -> bool {
        matches!(self, Self::X | Self::Y | Self::Vx | Self::Vy)
    }

    fn of(self, v: &Vehicle) -> f64 {
        match self {
            Self::Presence => 1.0,
            Self::X => v.position.x,
            Self::Y => v.position.y,
            Self::Vx => v.velocity().x,
            Self::Vy => v.velocity().y,
            Self::Heading => v.heading,
            Self::CosH => v.direction().x,
            Self::SinH => v.direction().y,
        }
    }
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Feature {
    type Err = TrafficError;

    fn from_str(s: &str) -> Result<Self, TrafficError> {
        Self::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| TrafficError::BadConfig {
            field: "observation.features",
            value: format!("{s:?}"),
            expected: "presence, x, y, vx, vy, heading, cos_h or sin_h",
        })
    }
}

/// The settings of a Kinematics observation (highway-env's `KinematicObservation` arguments
/// that this crate supports; `order = "sorted"`, no intentions, no obstacles).
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicsConfig {
    /// Rows: the observer and up to `vehicles_count − 1` others, in `1..=MAX_OBSERVED_VEHICLES`.
    pub vehicles_count: usize,
    /// Columns, in order (no repeats).
    pub features: Vec<Feature>,
    /// `[min, max]` per normalised feature; `None`: highway-env's default ranges, derived from
    /// the ego's road when the episode's first observation is taken ([`default_ranges`]).
    pub features_range: Option<Vec<(Feature, [f64; 2])>>,
    /// Absolute coordinates for every row, or the others relative to the observer.
    pub absolute: bool,
    /// Map ranged features to \[−1, 1\].
    pub normalize: bool,
    /// Clip normalised features to \[−1, 1\].
    pub clip: bool,
    /// Observe vehicles behind the observer too.
    pub see_behind: bool,
}

impl KinematicsConfig {
    /// The roundabout's observation in highway-env 1.12.1 (`roundabout-v0`): 5 vehicles ×
    /// \[presence, x, y, vx, vy\], absolute, x, y ∈ \[−100, 100\], vx, vy ∈ \[−15, 15\].
    #[must_use]
    pub fn roundabout() -> Self {
        Self {
            vehicles_count: 5,
            features: vec![Feature::Presence, Feature::X, Feature::Y, Feature::Vx, Feature::Vy],
            features_range: Some(vec![
                (Feature::X, [-100.0, 100.0]),
                (Feature::Y, [-100.0, 100.0]),
                (Feature::Vx, [-15.0, 15.0]),
                (Feature::Vy, [-15.0, 15.0]),
            ]),
            absolute: true,
            normalize: true,
            clip: true,
            see_behind: false,
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`TrafficError::BadConfig`] naming the field: a row count outside
    /// `1..=MAX_OBSERVED_VEHICLES`, no or repeated features, a range that is not finite with
    /// `min < max`.
    pub fn validate(&self) -> Result<(), TrafficError> {
        if !(1..=MAX_OBSERVED_VEHICLES).contains(&self.vehicles_count) {
            return Err(TrafficError::BadConfig {
                field: "observation.vehicles_count",
                value: self.vehicles_count.to_string(),
                expected: "1 to 64 rows",
            });
        }
        if self.features.is_empty() {
            return Err(TrafficError::BadConfig {
                field: "observation.features",
                value: "[]".into(),
                expected: "at least one feature",
            });
        }
        for (i, f) in self.features.iter().enumerate() {
            if self.features[..i].contains(f) {
                return Err(TrafficError::BadConfig {
                    field: "observation.features",
                    value: format!("{f} twice"),
                    expected: "each feature at most once",
                });
            }
        }
        for (f, [lo, hi]) in self.features_range.iter().flatten() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(TrafficError::BadConfig {
                    field: "observation.features_range",
                    value: format!("{f}: [{lo}, {hi}]"),
                    expected: "finite bounds with min < max",
                });
            }
        }
        Ok(())
    }

    /// The number of values of one observation: `vehicles_count · features.len()`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.vehicles_count * self.features.len()
    }

    /// Whether an observation has no value (never, for a valid config).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// highway-env's default ranges when a config gives none: x ∈ ±5·MAX_SPEED, y ∈ ±4·(lanes on
/// the ego's road), vx, vy ∈ ±2·MAX_SPEED.
#[must_use]
pub fn default_ranges(scene: &Scene) -> Vec<(Feature, [f64; 2])> {
    let lanes = scene.ego().map_or(1, |e| scene.network().lane_count(e.lane.road)) as f64;
    vec![
        (Feature::X, [-5.0 * MAX_SPEED, 5.0 * MAX_SPEED]),
        (Feature::Y, [-4.0 * lanes, 4.0 * lanes]),
        (Feature::Vx, [-2.0 * MAX_SPEED, 2.0 * MAX_SPEED]),
        (Feature::Vy, [-2.0 * MAX_SPEED, 2.0 * MAX_SPEED]),
    ]
}

/// Writes the observation of `scene` (observer: the ego, vehicle 0) into `out`, row-major,
/// `config.len()` values; `ranges` are the ranges in force (the config's, or
/// [`default_ranges`] taken at the episode's first observation). A scene without an ego gives
/// zeros, as highway-env does without a road. `scratch` is reused between calls.
pub fn observe(
    scene: &Scene,
    config: &KinematicsConfig,
    ranges: &[(Feature, [f64; 2])],
    scratch: &mut Vec<(f64, usize)>,
    out: &mut Vec<f32>,
) {
    out.clear();
    out.resize(config.len(), 0.0);
    let Some(ego) = scene.ego() else { return };
    let network = scene.network();
    scratch.clear();
    for (i, v) in scene.vehicles().iter().enumerate().skip(1) {
        if (v.position - ego.position).length() >= PERCEPTION_DISTANCE {
            continue;
        }
        let d = ego.lane_distance_to(v, network);
        if config.see_behind || -2.0 * LENGTH < d {
            scratch.push((d.abs(), i));
        }
    }
    // A stable sort on |lane distance|, as Python's `sorted`.
    scratch.sort_by(|a, b| a.0.total_cmp(&b.0));
    scratch.truncate(config.vehicles_count - 1);
    let width = config.features.len();
    let rows = std::iter::once(0).chain(scratch.iter().map(|&(_, i)| i));
    for (row, index) in rows.enumerate() {
        let v = &scene.vehicles()[index];
        for (col, &feature) in config.features.iter().enumerate() {
            let mut value = feature.of(v);
            if row > 0 && !config.absolute && feature.is_relative() {
                value -= feature.of(ego);
            }
            if config.normalize
                && let Some((_, range)) = ranges.iter().find(|(f, _)| *f == feature)
            {
                value = lmap(value, *range, [-1.0, 1.0]);
                if config.clip {
                    value = value.clamp(-1.0, 1.0);
                }
            }
            #[allow(clippy::cast_possible_truncation)] // highway-env's float32 cast
            {
                out[row * width + col] = value as f32;
            }
        }
    }
}

/// The components of the roundabout's reward after a decision, as highway-env 1.12.1's
/// `info["rewards"]` reports them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardComponents {
    /// The ego crashed.
    pub collision: bool,
    /// The ego's speed index over (size of the default grid − 1): 1.12.1 divides by 2 (its
    /// default grid \[0, 8, 16\]), 2018 by 3 (\[0, 5, 10, 15\]), whatever grid is configured.
    pub high_speed: f64,
    /// The action was a lane change (indices 0 and 2), whether or not it happened.
    pub lane_change: bool,
    /// The ego is on its current lane.
    pub on_road: bool,
}

impl RewardComponents {
    /// The components after `action` was played in `scene` (zeros without an ego).
    #[must_use]
    pub fn of(scene: &Scene, action: MetaAction) -> Self {
        let Some(ego) = scene.ego() else {
            return Self { collision: false, high_speed: 0.0, lane_change: false, on_road: false };
        };
        let index = match ego.behavior {
            Behavior::Ego { speed_index } => f64::from(speed_index),
            _ => 0.0,
        };
        let denominator = match scene.profile() {
            crate::Profile::V2018 => 3.0,
            crate::Profile::V1_12 => 2.0,
        };
        Self {
            collision: ego.crashed,
            high_speed: index / denominator,
            lane_change: action.is_lane_change(),
            on_road: ego.on_road(scene.network()),
        }
    }
}

/// The weights of the roundabout's reward (highway-env's config keys `collision_reward`,
/// `high_speed_reward`, `lane_change_reward`, `normalize_reward`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardWeights {
    /// Weight of a crash (−1).
    pub collision: f64,
    /// Weight of the speed component (0.2).
    pub high_speed: f64,
    /// Weight of a lane-change action (−0.05).
    pub lane_change: f64,
    /// Map the weighted sum to \[0, 1\].
    pub normalize: bool,
}

impl Default for RewardWeights {
    /// The roundabout's: −1, 0.2, −0.05, normalised.
    fn default() -> Self {
        Self { collision: -1.0, high_speed: 0.2, lane_change: -0.05, normalize: true }
    }
}

impl RewardWeights {
    /// Checks that every weight is finite and, when normalising, that `profile`'s range is not
    /// empty (see [`RewardWeights::reward`]).
    ///
    /// # Errors
    /// [`TrafficError::BadConfig`] naming the weight.
    pub fn validate(&self, profile: crate::Profile) -> Result<(), TrafficError> {
        for (field, w) in [
            ("collision_reward", self.collision),
            ("high_speed_reward", self.high_speed),
            ("lane_change_reward", self.lane_change),
        ] {
            if !w.is_finite() {
                return Err(TrafficError::BadConfig {
                    field,
                    value: w.to_string(),
                    expected: "a finite number",
                });
            }
        }
        if !self.normalize {
            return Ok(());
        }
        match profile {
            crate::Profile::V1_12 if self.collision >= self.high_speed => {
                Err(TrafficError::BadConfig {
                    field: "collision_reward",
                    value: self.collision.to_string(),
                    expected: "below high_speed_reward, so that the normalisation range [collision_reward, high_speed_reward] is not empty",
                })
            }
            crate::Profile::V2018 if self.collision + self.lane_change >= self.high_speed => {
                Err(TrafficError::BadConfig {
                    field: "collision_reward",
                    value: format!(
                        "{} (+ lane_change_reward {})",
                        self.collision, self.lane_change
                    ),
                    expected: "collision_reward + lane_change_reward below high_speed_reward, so that the 2018 normalisation range is not empty",
                })
            }
            _ => Ok(()),
        }
    }

    /// The reward of the components in `profile`: the weighted sum (in highway-env's order:
    /// collision, speed, lane change), normalised if asked — 1.12.1 maps
    /// \[collision, high_speed\] to \[0, 1\] and multiplies by on_road; 2018 maps
    /// \[collision + lane_change, high_speed\] and has no on-road factor.
    #[must_use]
    pub fn reward(&self, profile: crate::Profile, c: &RewardComponents) -> f64 {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let sum = 0.0
            + self.collision * flag(c.collision)
            + self.high_speed * c.high_speed
            + self.lane_change * flag(c.lane_change);
        match profile {
            crate::Profile::V1_12 => {
                let r = if self.normalize {
                    lmap(sum, [self.collision, self.high_speed], [0.0, 1.0])
                } else {
                    sum
                };
                r * flag(c.on_road)
            }
            crate::Profile::V2018 => {
                if self.normalize {
                    lmap(sum, [self.collision + self.lane_change, self.high_speed], [0.0, 1.0])
                } else {
                    sum
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Profile, RewardModel, Roundabout, RoundaboutConfig};

    #[test]
    fn default_weights_give_the_profiles_reward() {
        for profile in Profile::ALL {
            let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("paper config");
            let mut scene = env.reset(3);
            for action in [MetaAction::Faster, MetaAction::LaneLeft, MetaAction::Idle] {
                let _ = mdp::DeterministicMdp::step(&env, &mut scene, action);
                let c = RewardComponents::of(&scene, action);
                let ours = RewardWeights::default().reward(profile, &c);
                let model = RewardModel::of(profile).reward(&scene, action);
                assert!((ours - model).abs() < 1e-15, "{profile:?} {action:?}: {ours} vs {model}");
            }
        }
    }

    #[test]
    fn observation_rows_are_sorted_and_padded() {
        let env = Roundabout::new(RoundaboutConfig::paper(Profile::V1_12)).expect("paper config");
        let scene = env.reset(2);
        let mut config = KinematicsConfig::roundabout();
        config.vehicles_count = 8;
        config.validate().expect("valid");
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        observe(
            &scene,
            &config,
            config.features_range.as_deref().unwrap_or(&[]),
            &mut scratch,
            &mut out,
        );
        assert_eq!(out.len(), 40);
        // Five vehicles at most (the ego and four others): rows 5.. are padding.
        assert!(out[25..].iter().all(|&v| v == 0.0));
        assert!((out[0] - 1.0).abs() < f32::EPSILON);
        // Sorted by |lane distance|.
        let ego = scene.ego().expect("ego");
        let d: Vec<f64> = scratch.iter().map(|&(d, _)| d).collect();
        assert!(d.windows(2).all(|w| w[0] <= w[1]), "{d:?} from {:?}", ego.position);
    }

    #[test]
    fn bad_configs_name_the_field() {
        let mut c = KinematicsConfig::roundabout();
        c.vehicles_count = 0;
        assert!(matches!(
            c.validate(),
            Err(TrafficError::BadConfig { field: "observation.vehicles_count", .. })
        ));
        let mut c = KinematicsConfig::roundabout();
        c.features.push(Feature::X);
        assert!(matches!(
            c.validate(),
            Err(TrafficError::BadConfig { field: "observation.features", .. })
        ));
        let mut c = KinematicsConfig::roundabout();
        c.features_range = Some(vec![(Feature::X, [1.0, f64::NAN])]);
        assert!(matches!(
            c.validate(),
            Err(TrafficError::BadConfig { field: "observation.features_range", .. })
        ));
        assert!("speed".parse::<Feature>().is_err());
        let w = RewardWeights { collision: f64::NAN, ..RewardWeights::default() };
        assert!(matches!(
            w.validate(Profile::V1_12),
            Err(TrafficError::BadConfig { field: "collision_reward", .. })
        ));
        // 1.12.1 normalises over [collision, high_speed]: a positive lane-change weight is fine
        // there, not in 2018, whose range also holds the lane change.
        let w = RewardWeights { lane_change: 1.5, ..RewardWeights::default() };
        assert!(w.validate(Profile::V1_12).is_ok());
        assert!(w.validate(Profile::V2018).is_err());
    }
}
