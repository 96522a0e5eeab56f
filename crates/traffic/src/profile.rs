//! The two reference simulators this crate reproduces, and their controller constants.

use std::f64::consts::PI;

/// Which highway-env code base to behave like.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Profile {
    /// The paper-era tree (git b379ee1 / 71ea007, autumn 2018): the code the paper's experiments
    /// ran on.
    V2018,
    /// highway-env 1.12.1 (PyPI).
    V1_12,
}

impl Profile {
    /// Both profiles.
    pub const ALL: [Self; 2] = [Self::V2018, Self::V1_12];

    /// Short name (`2018`, `1.12`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::V2018 => "2018",
            Self::V1_12 => "1.12",
        }
    }

    /// The controller constants of this profile.
    #[must_use]
    pub fn control(self) -> ControlConstants {
        match self {
            Self::V2018 => ControlConstants {
                // PURSUIT_TAU = 1.5 · TAU_DS with TAU_DS = 0.2 (evaluated in floating point).
                pursuit_tau: 1.5 * 0.2,
                kp_a: 1.0 / 0.6,
                kp_heading: 1.0 / 0.2,
                kp_lateral: 2.0,
                max_steering: PI / 3.0,
                delta_speed: 5.0,
            },
            Self::V1_12 => ControlConstants {
                pursuit_tau: 0.5 * 0.2,
                kp_a: 1.0 / 0.6,
                kp_heading: 1.0 / 0.2,
                kp_lateral: 1.0 / 0.6,
                max_steering: PI / 3.0,
                delta_speed: 5.0,
            },
        }
    }
}

/// The names of the linear vehicle's five behaviour parameters, in the order of
/// [`ParamBox::at`]'s draws and of the components a parameter box is split along: θ_a's
/// three, then θ_b's two. Error values, configs and summaries name a component by them.
pub const PARAMETER_NAMES: [&str; 5] =
    ["theta_a[0]", "theta_a[1]", "theta_a[2]", "theta_b[0]", "theta_b[1]"];

/// ControlledVehicle constants (highway-env `vehicle/controller.py`, `ControlledVehicle`'s class
/// constants, in each profile's tree).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlConstants {
    /// Pursuit-point horizon, s.
    pub pursuit_tau: f64,
    /// Speed gain, 1/s.
    pub kp_a: f64,
    /// Heading gain, 1/s.
    pub kp_heading: f64,
    /// Lateral gain, 1/s.
    pub kp_lateral: f64,
    /// Steering saturation, rad.
    pub max_steering: f64,
    /// FASTER/SLOWER step of a plain controlled vehicle, m/s.
    pub delta_speed: f64,
}

/// IDM / MOBIL constants of one driver (highway-env `vehicle/behavior.py`, `IDMVehicle`'s class
/// constants). The linear vehicle uses the same MOBIL and
/// abort logic, with its own `time_wanted`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DriverParams {
    /// IDM exponent δ (randomised in [3.5, 4.5] in 1.12.1).
    pub delta: f64,
    /// a_max of IDM, m/s².
    pub comfort_acc_max: f64,
    /// b of IDM (negative), m/s².
    pub comfort_acc_min: f64,
    /// Acceleration saturation, m/s².
    pub acc_max: f64,
    /// Jam distance: 10 m between centres in 1.12.1; in 2018 5 m plus both half-lengths.
    pub distance_wanted: f64,
    /// Time headway, s.
    pub time_wanted: f64,
    /// MOBIL politeness.
    pub politeness: f64,
    /// MOBIL acceleration gain threshold, m/s².
    pub lane_change_min_acc_gain: f64,
    /// MOBIL safe braking limit, m/s².
    pub lane_change_max_braking_imposed: f64,
    /// Minimum time between lane-change decisions, s.
    pub lane_change_delay: f64,
}

impl DriverParams {
    /// IDMVehicle defaults of a profile.
    #[must_use]
    pub fn idm(profile: Profile) -> Self {
        Self {
            delta: 4.0,
            comfort_acc_max: 3.0,
            comfort_acc_min: -5.0,
            acc_max: 6.0,
            distance_wanted: match profile {
                Profile::V2018 => 5.0,
                Profile::V1_12 => 10.0,
            },
            time_wanted: 1.5,
            politeness: 0.0,
            lane_change_min_acc_gain: 0.2,
            lane_change_max_braking_imposed: 2.0,
            lane_change_delay: 1.0,
        }
    }

    /// LinearVehicle defaults of a profile (TIME_WANTED 2.0 in 2018, 2.5 in 1.12.1).
    #[must_use]
    pub fn linear(profile: Profile) -> Self {
        Self {
            time_wanted: match profile {
                Profile::V2018 => 2.0,
                Profile::V1_12 => 2.5,
            },
            ..Self::idm(profile)
        }
    }
}

/// The paper's linear vehicle parameters θ_a (longitudinal) and θ_b (lateral), and their box.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearParams {
    /// θ_a over [v* − v, n(v_f − v), n(d − d_safe)].
    pub theta_a: [f64; 3],
    /// θ_b over [wrap(ψ_L − ψ)·L/v, −r·L/v²].
    pub theta_b: [f64; 2],
}

/// An axis-aligned box of linear-vehicle parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamBox {
    /// Lower corner.
    pub lo: LinearParams,
    /// Upper corner.
    pub hi: LinearParams,
}

impl LinearParams {
    /// Nominal parameters: 2018 θ_a = [0.3, 0.14, 0.8], θ_b = [5, 10]; 1.12.1 θ_a = [0.3, 0.3, 2.0],
    /// θ_b = [KP_HEADING, KP_HEADING·KP_LATERAL] = [5, 8.33].
    #[must_use]
    pub fn nominal(profile: Profile) -> Self {
        let c = profile.control();
        match profile {
            Profile::V2018 => Self {
                theta_a: [0.3, 0.14, 0.8],
                theta_b: [c.kp_heading, c.kp_heading * c.kp_lateral],
            },
            Profile::V1_12 => Self {
                theta_a: [0.3, 0.3, 2.0],
                theta_b: [c.kp_heading, c.kp_heading * c.kp_lateral],
            },
        }
    }
}

impl ParamBox {
    /// The profile's uncertainty box Θ: θ_a ∈ [0.5, 1.5]·nominal in both; θ_b ∈ [0.5, 1.5]·nominal
    /// in 2018 and θ_b ∓ [0.07, 1.5] in 1.12.1.
    #[must_use]
    pub fn nominal(profile: Profile) -> Self {
        let n = LinearParams::nominal(profile);
        let scale = |f: f64| n.theta_a.map(|t| f * t);
        let (b_lo, b_hi) = match profile {
            Profile::V2018 => (n.theta_b.map(|t| 0.5 * t), n.theta_b.map(|t| 1.5 * t)),
            Profile::V1_12 => (
                [n.theta_b[0] - 0.07, n.theta_b[1] - 1.5],
                [n.theta_b[0] + 0.07, n.theta_b[1] + 1.5],
            ),
        };
        Self {
            lo: LinearParams { theta_a: scale(0.5), theta_b: b_lo },
            hi: LinearParams { theta_a: scale(1.5), theta_b: b_hi },
        }
    }

    /// Whether `p` lies in the box (bounds included).
    #[must_use]
    pub fn contains(&self, p: &LinearParams) -> bool {
        let a = (0..3)
            .all(|k| self.lo.theta_a[k] <= p.theta_a[k] && p.theta_a[k] <= self.hi.theta_a[k]);
        let b = (0..2)
            .all(|k| self.lo.theta_b[k] <= p.theta_b[k] && p.theta_b[k] <= self.hi.theta_b[k]);
        a && b
    }

    /// The first component that is not a finite ordered pair `lo ≤ hi`, as `(name, lo, hi)`
    /// with the names of [`PARAMETER_NAMES`]; `None` for a valid box.
    #[must_use]
    pub fn invalid_component(&self) -> Option<(&'static str, f64, f64)> {
        let (lo, hi) = (&self.lo, &self.hi);
        let lo = [lo.theta_a[0], lo.theta_a[1], lo.theta_a[2], lo.theta_b[0], lo.theta_b[1]];
        let hi = [hi.theta_a[0], hi.theta_a[1], hi.theta_a[2], hi.theta_b[0], hi.theta_b[1]];
        (0..5)
            .find(|&k| !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]))
            .map(|k| (PARAMETER_NAMES[k], lo[k], hi[k]))
    }

    /// `lo + u ⊙ (hi − lo)` for unit-interval draws `u` (θ_a's three, then θ_b's two).
    #[must_use]
    pub fn at(&self, u: [f64; 5]) -> LinearParams {
        let a = |k: usize| self.lo.theta_a[k] + u[k] * (self.hi.theta_a[k] - self.lo.theta_a[k]);
        let b =
            |k: usize| self.lo.theta_b[k] + u[3 + k] * (self.hi.theta_b[k] - self.lo.theta_b[k]);
        LinearParams { theta_a: [a(0), a(1), a(2)], theta_b: [b(0), b(1)] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_match_the_spec() {
        let b = ParamBox::nominal(Profile::V2018);
        assert!((b.lo.theta_a[1] - 0.07).abs() < 1e-15 && (b.hi.theta_b[1] - 15.0).abs() < 1e-12);
        let b = ParamBox::nominal(Profile::V1_12);
        assert!(
            (b.lo.theta_b[0] - 4.93).abs() < 1e-12 && (b.hi.theta_b[1] - 9.8333333).abs() < 1e-6
        );
        assert!(b.contains(&LinearParams::nominal(Profile::V1_12)));
        assert!((Profile::V2018.control().pursuit_tau - 0.3).abs() < 1e-15);
    }
}
