//! Per-vehicle refinement of the interval state: a set of interval scenes that together bound
//! the ego's risk more tightly than one scene, at a cost linear in the parts.
//!
//! The argument. A scene whose vehicle `m` has its parameters restricted to a part `P` of its
//! box (every other vehicle keeping its whole box) bounds **every** vehicle for every θ with
//! `θ_m ∈ P` (the predictor's soundness for that box). So the ego may touch vehicle `m` under
//! some θ only if the box of `m` in the scene of the part holding `θ_m` may touch it. A
//! [`RefinedScene`] therefore holds a *base* scene (the whole box Θ) that watches the ego's
//! contacts with the vehicles not refined, and, for each refined vehicle `m`, scenes whose
//! parts of `m`'s box cover it exactly and which watch only `m`. Some θ can crash the ego
//! within a frame only if some piece reports a contact: the per-step reward lower bound is the
//! minimum over the pieces, and the state is terminal as soon as one piece may be. Until then
//! no trajectory has crashed, so every piece's bounds still hold.

use super::PredictionError;
use super::interval_scene::{IntervalRoundabout, IntervalScene, IntervalStep};
use crate::roundabout::{DT, FRAMES_PER_DECISION};
use crate::vehicle::MetaAction;

/// The order in which a refined vehicle's parameters are bisected: one component per level,
/// cycling, steering gains first (in [`crate::ParamBox::at`]'s order: `θ_b[1]`, `θ_b[0]`,
/// `θ_a[0]`, `θ_a[2]`, `θ_a[1]`). The steering gains spread the lateral motion, which is what
/// widens the boxes most (docs/benchmarks.md).
pub const REFINE_ORDER: [usize; 5] = [4, 3, 0, 2, 1];

/// One piece: its scene, the vehicle whose box it restricts (none for the base) and how many
/// bisections made it.
#[derive(Clone, Debug)]
struct Piece {
    scene: IntervalScene,
    focus: Option<usize>,
    depth: u8,
}

/// An interval state refined per vehicle (see the module docs): the base scene over Θ, plus
/// for each refined vehicle the scenes of the parts of its box, each watching only it.
#[derive(Clone, Debug)]
pub struct RefinedScene {
    pieces: Vec<Piece>,
}

/// Where a refinement should go: a piece that reported a contact along a plan, and the
/// vehicles it reported.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Culprit {
    /// The piece's position in [`RefinedScene::scenes`].
    pub piece: usize,
    /// The vehicles whose boxes may have touched the ego in it, in index order.
    pub vehicles: Vec<usize>,
}

impl RefinedScene {
    /// The unrefined state: `base` alone.
    #[must_use]
    pub fn new(base: IntervalScene) -> Self {
        Self { pieces: vec![Piece { scene: base, focus: None, depth: 0 }] }
    }

    /// The pieces' scenes, the base first.
    pub fn scenes(&self) -> impl Iterator<Item = &IntervalScene> + '_ {
        self.pieces.iter().map(|p| &p.scene)
    }

    /// The number of pieces (1 when unrefined).
    #[must_use]
    pub fn len(&self) -> usize {
        self.pieces.len()
    }

    /// Always false: there is at least the base.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    /// The base scene (over the whole box Θ).
    #[must_use]
    pub fn base(&self) -> &IntervalScene {
        &self.pieces[0].scene
    }

    /// The vehicle piece `piece` restricts (none for the base).
    #[must_use]
    pub fn focus(&self, piece: usize) -> Option<usize> {
        self.pieces.get(piece).and_then(|p| p.focus)
    }

    /// Whether some piece may be terminal (some trajectory may have crashed).
    #[must_use]
    pub fn possibly_crashed(&self) -> bool {
        self.pieces.iter().any(|p| p.scene.possibly_crashed())
    }

    /// Refines vehicle `index` one level: if it is not refined yet, the base stops watching it
    /// and two scenes of its box bisected along [`REFINE_ORDER`]'s first component watch it;
    /// otherwise every piece of it at the smallest depth is bisected along the next component.
    /// Returns the number of pieces added (0 if that would exceed `max_pieces`).
    ///
    /// # Errors
    /// [`PredictionError::NoSuchVehicle`] if `index` is not an interval vehicle, and
    /// [`PredictionError::NotRefinable`] for an index from 64 on.
    pub fn refine_vehicle(
        &mut self,
        index: usize,
        max_pieces: usize,
    ) -> Result<usize, PredictionError> {
        let mine: Vec<usize> =
            (0..self.pieces.len()).filter(|&k| self.pieces[k].focus == Some(index)).collect();
        if mine.is_empty() {
            if self.pieces.len() + 2 > max_pieces {
                return Ok(0);
            }
            let mut watched = self.pieces[0].scene.clone();
            watched.watch_only(index)?;
            let parts = watched.split_vehicle(index, REFINE_ORDER[0], 2)?;
            self.pieces[0].scene.unwatch(index)?;
            self.pieces.extend(parts.into_iter().map(|scene| Piece {
                scene,
                focus: Some(index),
                depth: 1,
            }));
            return Ok(2);
        }
        let depth = mine.iter().map(|&k| self.pieces[k].depth).min().unwrap_or(0);
        let mut added = 0;
        let shallow: Vec<usize> =
            mine.into_iter().filter(|&k| self.pieces[k].depth == depth).collect();
        for k in shallow {
            if self.pieces.len() + 1 > max_pieces {
                break;
            }
            added += self.bisect(k)?;
        }
        Ok(added)
    }

    /// Refines every interval vehicle `levels` times ([`RefinedScene::refine_vehicle`] in
    /// index order, level by level): each vehicle's box ends in `2^levels` parts, as far as
    /// `max_pieces` allows. Returns the number of pieces added.
    ///
    /// # Errors
    /// As [`RefinedScene::refine_vehicle`].
    pub fn refine_every_vehicle(
        &mut self,
        levels: usize,
        max_pieces: usize,
    ) -> Result<usize, PredictionError> {
        let vehicles: Vec<usize> = self.pieces[0].scene.interval_vehicles().collect();
        let mut added = 0;
        for _ in 0..levels {
            for &j in &vehicles {
                added += self.refine_vehicle(j, max_pieces)?;
            }
        }
        Ok(added)
    }

    /// Bisects piece `piece` (which must restrict a vehicle) along the next component of
    /// [`REFINE_ORDER`]: the piece becomes its first half and its second half is appended.
    fn bisect(&mut self, piece: usize) -> Result<usize, PredictionError> {
        let Piece { scene, focus, depth } = &self.pieces[piece];
        let Some(index) = *focus else { return Ok(0) };
        let component = REFINE_ORDER[usize::from(*depth) % REFINE_ORDER.len()];
        let mut halves = scene.split_vehicle(index, component, 2)?;
        let depth = depth.saturating_add(1);
        let second = halves.pop();
        let first = halves.pop();
        if let (Some(first), Some(second)) = (first, second) {
            self.pieces[piece] = Piece { scene: first, focus: Some(index), depth };
            self.pieces.push(Piece { scene: second, focus: Some(index), depth });
            return Ok(1);
        }
        Ok(0)
    }

    /// Refines where the pieces reported contacts: each culprit that is the base refines the
    /// vehicles it reported ([`RefinedScene::refine_vehicle`]), each other culprit is bisected.
    /// Returns the number of pieces added, at most up to `max_pieces` pieces in all (0: nothing
    /// could be refined).
    ///
    /// # Errors
    /// As [`RefinedScene::refine_vehicle`].
    pub fn refine(
        &mut self,
        culprits: &[Culprit],
        max_pieces: usize,
    ) -> Result<usize, PredictionError> {
        let mut added = 0;
        // Bisect the vehicles' pieces first (their indices stay valid: halves are appended).
        for c in culprits.iter().filter(|c| c.piece != 0) {
            if c.piece < self.pieces.len() && self.pieces.len() < max_pieces {
                added += self.bisect(c.piece)?;
            }
        }
        for c in culprits.iter().filter(|c| c.piece == 0) {
            for &j in &c.vehicles {
                if self.pieces[0].scene.watches(j) {
                    added += self.refine_vehicle(j, max_pieces)?;
                }
            }
        }
        Ok(added)
    }

    /// Steps every piece through one decision ([`IntervalScene::step_decision`]); returns
    /// whether the state is terminal (some piece is).
    pub fn step_decision(
        &mut self,
        action: MetaAction,
        frames: u32,
        dt: f64,
        duration: u32,
    ) -> bool {
        let mut terminal = false;
        for p in &mut self.pieces {
            terminal |= p.scene.step_decision(action, frames, dt, duration);
        }
        terminal
    }
}

impl IntervalRoundabout {
    /// The refined state of a point scene, unrefined: [`RefinedScene::new`] of
    /// [`IntervalRoundabout::interval_state`].
    ///
    /// # Errors
    /// As [`IntervalRoundabout::interval_state`].
    pub fn refined_state(&self, scene: &crate::Scene) -> Result<RefinedScene, PredictionError> {
        Ok(RefinedScene::new(self.interval_state(scene)?))
    }

    /// [`IntervalRoundabout::predict`] on a refined state: every piece one decision on; the
    /// reward lower bound is the minimum over the pieces, and the state may be terminal if
    /// some piece may be.
    pub fn predict_refined(&self, state: &mut RefinedScene, action: MetaAction) -> IntervalStep {
        let duration = self.env().config().duration;
        let maybe_terminal = state.step_decision(action, FRAMES_PER_DECISION, DT, duration);
        let reward_lower = state
            .pieces
            .iter()
            .map(|p| self.reward_lower_bound(&p.scene, action))
            .fold(f64::INFINITY, f64::min);
        IntervalStep { reward_lower, maybe_terminal }
    }

    /// Where the bound of `plan` from `state` is lost: each piece is stepped along the plan on
    /// its own, and the pieces that report a contact at the earliest decision at which any
    /// does are returned with the vehicles they report (empty: no piece reports one, or the
    /// earliest terminal state is not a reported contact, such as a crash of the nominal ego,
    /// which no refinement can remove).
    #[must_use]
    pub fn culprits(&self, state: &RefinedScene, plan: &[MetaAction]) -> Vec<Culprit> {
        let duration = self.env().config().duration;
        let mut earliest = usize::MAX;
        let mut found: Vec<(usize, Culprit)> = Vec::new();
        for (k, p) in state.pieces.iter().enumerate() {
            let mut s = p.scene.clone();
            for (t, &a) in plan.iter().enumerate().take(earliest.saturating_add(1)) {
                if s.step_decision(a, FRAMES_PER_DECISION, DT, duration) {
                    if s.possibly_crashed() {
                        let vehicles: Vec<usize> = s.threats().collect();
                        earliest = earliest.min(t);
                        found.push((t, Culprit { piece: k, vehicles }));
                    }
                    break;
                }
            }
        }
        found.retain(|(t, _)| *t == earliest);
        if found.iter().any(|(_, c)| c.vehicles.is_empty()) {
            return Vec::new();
        }
        found.into_iter().map(|(_, c)| c).collect()
    }
}
