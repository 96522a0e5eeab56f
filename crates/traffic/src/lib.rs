//! Roads, vehicles, behaviours and the roundabout scenario, matching highway-env in two profiles
//! (the paper-era 2018 code and highway-env 1.12.1). It will hold lane geometry, the road
//! network, the kinematic bicycle, IDM/MOBIL and the paper's linear vehicle, scene stepping and
//! the roundabout exposed through the `mdp` traits (issue 4), then the interval predictor
//! (issue 5).
