//! What a caller of this crate can get wrong.

/// Errors of the traffic crate.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrafficError {
    /// A lane index names a road or lane that the network does not have.
    #[error("unknown lane ({from}, {to}, {id}): {reason}")]
    UnknownLane {
        /// From node.
        from: String,
        /// To node.
        to: String,
        /// Lane id, as text (`none` for an unspecified lane).
        id: String,
        /// What is missing.
        reason: String,
    },
    /// A lane was added with an id other than the next free one on its road.
    #[error(
        "lane ({from}, {to}, {id}) added out of order: the road has {count} lanes, so the next id is {count}"
    )]
    LaneOutOfOrder {
        /// From node.
        from: String,
        /// To node.
        to: String,
        /// The id given.
        id: usize,
        /// Lanes already on the road.
        count: usize,
    },
    /// A route longer than the compact route storage holds.
    #[error("route of {len} steps is longer than the {max} steps a vehicle can store")]
    RouteTooLong {
        /// Steps requested.
        len: usize,
        /// Capacity.
        max: usize,
    },
    /// A recording file is malformed: names the file and the JSON path of the field.
    #[error("{file}: field `{field}`: {reason}")]
    BadRecording {
        /// File name (or `<memory>`).
        file: String,
        /// JSON path of the offending field, e.g. `initial[2].route[1]`.
        field: String,
        /// What was expected.
        reason: String,
    },
    /// A vehicle of a scene does not fit the scene's network, grid or the laws' domains.
    #[error("vehicle {index}: `{field}` = {value}: expected {expected}")]
    InvalidVehicle {
        /// The vehicle's index in the scene.
        index: usize,
        /// The field.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A vehicle index past the end of a scene.
    #[error("no vehicle {index}: the scene has {count} vehicles")]
    UnknownVehicle {
        /// The index given.
        index: usize,
        /// Vehicles in the scene.
        count: usize,
    },
    /// A behaviour parameter box component is not a finite ordered pair.
    #[error(
        "parameter box component {component} is [{lo}, {hi}]: expected finite bounds with lo <= hi"
    )]
    InvalidParameterBox {
        /// Which component (one of [`crate::PARAMETER_NAMES`]).
        component: &'static str,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// A configuration value is out of its domain.
    #[error("bad config `{field}` = {value}: expected {expected}")]
    BadConfig {
        /// The field.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// The domain.
        expected: &'static str,
    },
}
