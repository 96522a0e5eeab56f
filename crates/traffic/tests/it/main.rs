//! Integration tests of the traffic crate: differential replays of the highway-env reference
//! recordings, the roundabout MDP and its hooks, and property tests.

mod reference;
