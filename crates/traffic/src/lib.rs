//! Roads, vehicles, behaviours and the roundabout scenario, matching highway-env in two
//! profiles.
//!
//! (Front page written below.)

mod error;
mod lane;
mod network;
mod profile;
mod replay;
mod roundabout;
mod scene;
mod vehicle;

pub use error::TrafficError;
pub use lane::{DEFAULT_WIDTH, Lane, LineType, Shape, VEHICLE_LENGTH, lmap, wrap_to_pi};
pub use network::{LaneIndex, NodeId, ROUTE_CAPACITY, RoadNetwork, Route, RouteStep};
pub use profile::{ControlConstants, DriverParams, LinearParams, ParamBox, Profile};
pub use replay::{RecordedState, Recording, RecordingKind, ReplayReport, StateErrors, replay_text};
pub use roundabout::{
    DESTINATIONS, DT, FRAMES_PER_DECISION, OtherVehicles, RewardModel, Roundabout,
    RoundaboutConfig, default_params, roundabout_network, simulate_decision,
};
pub use scene::{Scene, SceneRng};
pub use vehicle::{Behavior, LENGTH, MAX_SPEED, MetaAction, SpeedGrid, Vehicle, WIDTH};
