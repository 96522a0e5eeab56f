//! A driver for instruction counts of one simulation frame of the paper's roundabout scene
//! (`reset(2)`: ego plus four linear vehicles), point or interval, for `valgrind
//! --tool=callgrind` (deterministic figures, unlike timings on a shared machine).
//!
//! ```text
//! cargo build --profile bench -p traffic --example frame_driver
//! valgrind --tool=callgrind \
//!     --toggle-collect='traffic::prediction::interval_scene::IntervalScene::step_frame' \
//!     target/release/examples/frame_driver sound 2018 2000
//! valgrind --tool=callgrind --toggle-collect='traffic::scene::Scene::act' \
//!     --toggle-collect='traffic::scene::Scene::step' target/release/examples/frame_driver point 2018 2000
//! valgrind --tool=callgrind \
//!     --toggle-collect='<traffic::roundabout::Roundabout*as*mdp::DeterministicMdp>::step' \
//!     target/release/examples/frame_driver point 1.12 2000 decision
//! ```
//!
//! Arguments: `point`, `sound` or `compat`; the profile (`2018` or `1.12`); the number of frames
//! (each from a fresh clone of the same initial state). Divide the collected instructions by it.
//! A fourth argument `decision` steps whole decisions (15 frames, reward and collision test)
//! instead: toggle on `traffic::prediction::interval_scene::IntervalRoundabout::predict`, or for
//! `point` on `Roundabout`'s `DeterministicMdp::step` as above (the frame toggles `Scene::act` and
//! `Scene::step` miss a decision's frames, which run through the crate-internal step).

use std::hint::black_box;

use mdp::DeterministicMdp;
use traffic::{
    DT, IntervalRoundabout, MetaAction, ParamBox, Profile, Roundabout, RoundaboutConfig,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "sound".into());
    let profile = match args.next().as_deref() {
        Some("1.12") => Profile::V1_12,
        _ => Profile::V2018,
    };
    let frames: usize = args.next().map_or(Ok(2000), |s| s.parse())?;
    let decisions = args.next().is_some_and(|a| a == "decision");
    let env = Roundabout::new(RoundaboutConfig::paper(profile))?;
    let scene = env.reset(2);
    let mut checksum = 0.0;
    if mode == "point" {
        for _ in 0..frames {
            let mut s = scene.clone();
            if decisions {
                let _ = env.step(&mut s, MetaAction::Idle);
            } else {
                s.act();
                s.step(black_box(DT))?;
            }
            checksum += s.vehicles()[1].position.x;
        }
    } else {
        let mdp = match mode.as_str() {
            "compat" => IntervalRoundabout::authors(env, ParamBox::nominal(profile))?,
            _ => IntervalRoundabout::sound(env, ParamBox::nominal(profile))?,
        };
        let state = mdp.interval_state(&scene)?;
        for _ in 0..frames {
            let mut s = state.clone();
            if decisions {
                let _ = mdp.predict(&mut s, MetaAction::Idle);
            } else {
                s.step_frame(black_box(DT));
            }
            checksum += s.bounds(1).map_or(0.0, |b| b.x[0]);
        }
    }
    println!("{mode} {} x{frames}: checksum {checksum}", profile.name());
    Ok(())
}
