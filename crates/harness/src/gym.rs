//! A gymnasium-style roundabout env: highway-env's `roundabout-v0` seen from an agent
//! (`reset`, `step` with an action index, the Kinematics observation, the env's reward,
//! `terminated` / `truncated`, the `info` components), over [`traffic::Roundabout`] in either
//! profile. The Python package wraps it; Rust users can drive it directly.
//!
//! With [`GymConfig::default`] everything the agent sees is highway-env 1.12.1's
//! `roundabout-v0`: `Discrete(5)` meta-actions in highway-env's order, a 5 × 5 `f32`
//! observation, the normalised reward × on_road, `terminated` on a crash and `truncated` after
//! `duration` decisions. Actions are not masked (as in highway-env): an unavailable lane change
//! or speed change does nothing, and still counts as a lane-change action in the reward.

use traffic::{
    Feature, KinematicsConfig, MetaAction, OtherVehicles, Profile, RewardComponents, RewardScale,
    RewardWeights, Roundabout, RoundaboutConfig, Scene, TrafficError, default_ranges, observe,
};

use crate::raster::{RenderSettings, render_rgb};

/// What a caller of [`GymEnv`] can get wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GymError {
    /// A configuration value the simulator refuses.
    #[error("{0}")]
    Traffic(#[from] TrafficError),
    /// An action index outside `0..5`.
    #[error(
        "action {0}: expected an index in 0..5 (0 LANE_LEFT, 1 IDLE, 2 LANE_RIGHT, 3 FASTER, 4 SLOWER)"
    )]
    BadAction(i64),
    /// `step` before the first `reset`.
    #[error("step called before reset: call reset first")]
    NotReset,
    /// `step` after the episode ended.
    #[error("step called after the episode ended (terminated or truncated): call reset first")]
    EpisodeOver,
    /// A scene given to [`GymEnv::reset_to`] that has no ego or is invalid.
    #[error("scene: {0}")]
    BadScene(String),
}

/// The env's settings (highway-env's config keys that apply to the roundabout).
#[derive(Clone, Debug, PartialEq)]
pub struct GymConfig {
    /// Simulator profile (`"profile"`: `v1.12` by default).
    pub profile: Profile,
    /// Model of the other vehicles (`other_vehicles_type`).
    pub other_vehicles: OtherVehicles,
    /// Destination of the incoming vehicle (`incoming_vehicle_destination`): 0 exr, 1 sxr, 2 nxr.
    pub incoming_destination: Option<usize>,
    /// Episode length in decisions (`duration`).
    pub duration: u32,
    /// The Kinematics observation (`observation`).
    pub observation: KinematicsConfig,
    /// Reward weights (`collision_reward`, `high_speed_reward`, `lane_change_reward`,
    /// `normalize_reward`).
    pub reward: RewardWeights,
    /// Picture settings (`screen_width`, `screen_height`, `centering_position`, `scaling`).
    pub render: RenderSettings,
}

impl Default for GymConfig {
    /// highway-env 1.12.1's `roundabout-v0`.
    fn default() -> Self {
        Self {
            profile: Profile::V1_12,
            other_vehicles: OtherVehicles::Idm,
            incoming_destination: None,
            duration: 11,
            observation: KinematicsConfig::roundabout(),
            reward: RewardWeights::default(),
            render: RenderSettings::default(),
        }
    }
}

/// highway-env's `info` after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// The ego's speed, m/s.
    pub speed: f64,
    /// Whether the ego crashed.
    pub crashed: bool,
    /// The action index played.
    pub action: usize,
    /// The reward components (`info["rewards"]`).
    pub rewards: RewardComponents,
}

/// What one [`GymEnv::step`] returns besides the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    /// The env's reward.
    pub reward: f64,
    /// The ego crashed.
    pub terminated: bool,
    /// `duration` decisions have been played.
    pub truncated: bool,
    /// The `info` dictionary's content.
    pub info: StepInfo,
}

/// The env. Build with [`GymEnv::new`], then [`GymEnv::reset`] (or [`GymEnv::reset_to`]) and
/// [`GymEnv::step`]; [`GymEnv::observation`] is the last observation.
#[derive(Clone, Debug)]
pub struct GymEnv {
    config: GymConfig,
    roundabout: Roundabout,
    scene: Option<Scene>,
    over: bool,
    ranges: Vec<(Feature, [f64; 2])>,
    scratch: Vec<(f64, usize)>,
    observation: Vec<f32>,
}

impl GymEnv {
    /// The env of a configuration.
    ///
    /// # Errors
    /// [`GymError::Traffic`] naming the offending field (duration 0, a destination beyond 2,
    /// an invalid observation, non-finite reward weights, a screen of 0 or more than 4096
    /// pixels a side, a non-finite or non-positive scaling).
    pub fn new(config: GymConfig) -> Result<Self, GymError> {
        config.observation.validate()?;
        config.reward.validate(config.profile)?;
        config.render.validate()?;
        let roundabout = Roundabout::new(RoundaboutConfig {
            profile: config.profile,
            other_vehicles: config.other_vehicles,
            incoming_destination: config.incoming_destination,
            duration: config.duration,
            reward: RewardScale::Reference,
        })?;
        Ok(Self {
            roundabout,
            scene: None,
            over: false,
            ranges: Vec::new(),
            scratch: Vec::new(),
            observation: vec![0.0; config.observation.len()],
            config,
        })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &GymConfig {
        &self.config
    }

    /// The roundabout (geometry, spawning, decision loop) the env steps.
    #[must_use]
    pub fn roundabout(&self) -> &Roundabout {
        &self.roundabout
    }

    /// The current scene (`None` before the first reset).
    #[must_use]
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// Whether the episode has ended (terminated or truncated).
    #[must_use]
    pub fn is_over(&self) -> bool {
        self.over
    }

    /// The last observation, row-major (`vehicles_count × features`).
    #[must_use]
    pub fn observation(&self) -> &[f32] {
        &self.observation
    }

    /// A new episode spawned from `seed` (the same seed gives the same episode).
    pub fn reset(&mut self, seed: u64) -> &[f32] {
        let scene = self.roundabout.reset(seed);
        self.start(scene);
        &self.observation
    }

    /// A new episode from a given scene (the initial scene of a recording, say).
    ///
    /// # Errors
    /// [`GymError::BadScene`] for a scene without an ego, in another profile, or that
    /// [`Scene::validate`] rejects.
    pub fn reset_to(&mut self, scene: Scene) -> Result<&[f32], GymError> {
        if scene.ego().is_none() {
            return Err(GymError::BadScene("no ego vehicle (vehicle 0 must be the ego)".into()));
        }
        if scene.profile() != self.config.profile {
            return Err(GymError::BadScene(format!(
                "a {} scene, but the env runs the {} profile",
                crate::profile_name(scene.profile()),
                crate::profile_name(self.config.profile)
            )));
        }
        scene.validate().map_err(|e| GymError::BadScene(e.to_string()))?;
        self.start(scene);
        Ok(&self.observation)
    }

    fn start(&mut self, scene: Scene) {
        self.ranges = match &self.config.observation.features_range {
            Some(ranges) => ranges.clone(),
            None => default_ranges(&scene),
        };
        self.over = false;
        self.scene = Some(scene);
        self.observe();
    }

    fn observe(&mut self) {
        if let Some(scene) = &self.scene {
            observe(
                scene,
                &self.config.observation,
                &self.ranges,
                &mut self.scratch,
                &mut self.observation,
            );
        }
    }

    /// Plays one decision (15 frames) with highway-env's action index.
    ///
    /// # Errors
    /// [`GymError::BadAction`], [`GymError::NotReset`] or [`GymError::EpisodeOver`]; the env is
    /// unchanged then.
    pub fn step(&mut self, action: i64) -> Result<StepOutcome, GymError> {
        let meta = u64::try_from(action)
            .ok()
            .and_then(MetaAction::from_index)
            .ok_or(GymError::BadAction(action))?;
        if self.over {
            return Err(GymError::EpisodeOver);
        }
        let scene = self.scene.as_mut().ok_or(GymError::NotReset)?;
        let _ = mdp::DeterministicMdp::step(&self.roundabout, scene, meta);
        let rewards = RewardComponents::of(scene, meta);
        let reward = self.config.reward.reward(self.config.profile, &rewards);
        let ego = scene.ego().copied();
        let terminated = rewards.collision;
        let truncated = scene.decisions() >= self.config.duration;
        self.over = terminated || truncated;
        self.observe();
        Ok(StepOutcome {
            reward,
            terminated,
            truncated,
            info: StepInfo {
                speed: ego.map_or(0.0, |e| e.speed),
                crashed: rewards.collision,
                action: meta.index(),
                rewards,
            },
        })
    }

    /// The ego's available actions as highway-env lists them (`get_available_actions`), as
    /// indices; empty before the first reset.
    #[must_use]
    pub fn available_actions(&self) -> Vec<usize> {
        let mut out = Vec::new();
        if let Some(scene) = &self.scene {
            let mut actions = Vec::with_capacity(5);
            self.roundabout.available_actions(scene, &mut actions);
            out.extend(actions.iter().map(|a| a.index()));
        }
        out
    }

    /// The current scene as an RGB picture, `height × width × 3` bytes, row-major (black before
    /// the first reset).
    #[must_use]
    pub fn render(&self) -> Vec<u8> {
        let s = &self.config.render;
        match &self.scene {
            Some(scene) => render_rgb(scene, s),
            None => vec![0; s.width as usize * s.height as usize * 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_episode_ends_by_truncation_and_refuses_more_steps() {
        let mut env = GymEnv::new(GymConfig::default()).expect("default config");
        assert_eq!(env.step(1), Err(GymError::NotReset));
        let first = env.reset(4).to_vec();
        assert_eq!(first.len(), 25);
        assert_eq!(env.reset(4), &first[..], "reset is deterministic");
        let mut last = None;
        for _ in 0..11 {
            let out = env.step(1).expect("in the episode");
            last = Some(out);
            if out.terminated {
                break;
            }
        }
        let out = last.expect("stepped");
        assert!(out.terminated || out.truncated);
        assert_eq!(env.step(1), Err(GymError::EpisodeOver));
        assert_eq!(env.step(7), Err(GymError::BadAction(7)));
        assert_eq!(env.step(-1), Err(GymError::BadAction(-1)));
    }

    #[test]
    fn bad_settings_name_the_field() {
        let config = GymConfig { duration: 0, ..GymConfig::default() };
        assert!(matches!(
            GymEnv::new(config),
            Err(GymError::Traffic(TrafficError::BadConfig { field: "duration", .. }))
        ));
        let mut config = GymConfig::default();
        config.render.scaling = f64::NAN;
        assert!(matches!(
            GymEnv::new(config),
            Err(GymError::Traffic(TrafficError::BadConfig { field: "scaling", .. }))
        ));
    }

    #[test]
    fn the_picture_has_the_screen_size_and_shows_the_ego() {
        let mut env = GymEnv::new(GymConfig::default()).expect("default config");
        assert!(env.render().iter().all(|&b| b == 0));
        env.reset(2);
        let rgb = env.render();
        assert_eq!(rgb.len(), 600 * 600 * 3);
        // The ego (green) is drawn at its centering position.
        let green = rgb.chunks(3).filter(|p| p[1] > 150 && p[0] < 100 && p[2] < 100).count();
        assert!(green > 50, "{green} green pixels");
    }
}
