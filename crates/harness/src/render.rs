//! Pictures of scenes: roads, vehicles, the ego's plan, sampled trajectories and predicted
//! interval hulls, as SVG text (the paper's figures 2 and 4b, and episode strips).
//!
//! Coordinates are the simulator's, drawn with `y` down as highway-env's viewer does. The view
//! is the bounding box of what is drawn (vehicles, plan, trajectories and hulls), plus a margin,
//! capped at [`MAX_VIEW`] metres around the ego so that a diverging hull cannot shrink
//! everything else to a dot.

use glam::DVec2;
use traffic::{
    CollisionTest, DT, FRAMES_PER_DECISION, IntervalScene, LENGTH, MetaAction, ParamBox,
    PredictionError, Predictor, RefinedScene, Scene, SceneRng, StateBounds, Vehicle, WIDTH,
    simulate_decision,
};

use svg::Node;
use svg::node::element::Group;

use crate::draw::{Style, document, finish, num, polyline, rect, rotated_rect, text, translate};

/// The largest side of a view, in metres.
pub const MAX_VIEW: f64 = 160.0;

/// What to draw over a scene.
#[derive(Clone, Debug, Default)]
pub struct Overlay {
    /// Title above the picture.
    pub title: String,
    /// The ego's planned path (positions).
    pub plan: Vec<DVec2>,
    /// Sampled trajectories of other vehicles (one polyline each).
    pub trajectories: Vec<Vec<DVec2>>,
    /// Predicted interval hulls (position boxes), drawn as translucent rectangles.
    pub hulls: Vec<StateBounds>,
}

/// An axis-aligned box in metres.
#[derive(Clone, Copy, Debug)]
struct View {
    lo: DVec2,
    hi: DVec2,
}

impl View {
    fn around(points: impl Iterator<Item = DVec2>, centre: DVec2) -> Self {
        let (mut lo, mut hi) = (centre, centre);
        for p in points.filter(|p| p.is_finite()) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let margin = DVec2::splat(12.0);
        let half = DVec2::splat(MAX_VIEW / 2.0);
        Self { lo: (lo - margin).max(centre - half), hi: (hi + margin).min(centre + half) }
    }

    fn contains(&self, p: DVec2, slack: f64) -> bool {
        p.x >= self.lo.x - slack
            && p.x <= self.hi.x + slack
            && p.y >= self.lo.y - slack
            && p.y <= self.hi.y + slack
    }
}

fn pt(p: DVec2) -> (f64, f64) {
    (p.x, p.y)
}

/// Draws every lane of the scene's network that crosses the view, as a grey band of the lane's
/// width with a thin centre line.
fn draw_roads(g: &mut Group, scene: &Scene, view: &View) {
    let network = scene.network();
    for &index in network.lanes_in_order() {
        let lane = network.lane(index);
        let length = lane.length().min(20_000.0);
        let samples = ((length / 1.0).ceil() as usize).clamp(2, 20_000);
        // Split the lane into runs of consecutive samples inside the view.
        let mut run: Vec<(f64, f64)> = Vec::new();
        let flush = |run: &mut Vec<(f64, f64)>, g: &mut Group| {
            if run.len() >= 2 {
                g.append(polyline(run, &Style::stroke("#d0d0d0", lane.width())));
                g.append(polyline(run, &Style::stroke("#ffffff", 0.15).with_dash("1.5 1.5")));
            }
            run.clear();
        };
        for k in 0..=samples {
            let s = length * k as f64 / samples as f64;
            let p = lane.position(s, 0.0);
            if view.contains(p, 0.0) {
                run.push(pt(p));
            } else {
                flush(&mut run, g);
            }
        }
        flush(&mut run, g);
    }
}

fn draw_vehicle(g: &mut Group, v: &Vehicle, colour: &'static str) {
    let fill = if v.crashed { "#d62728" } else { colour };
    g.append(rotated_rect(
        v.position.x,
        v.position.y,
        LENGTH,
        WIDTH,
        v.heading,
        &Style::fill(fill).with_stroke("#333333", 0.15),
    ));
}

/// One scene with its overlay, as an SVG document `width` pixels wide.
#[must_use]
pub fn scene_svg(scene: &Scene, overlay: &Overlay, width: f64) -> String {
    let height = svg_height(scene, overlay, width);
    let mut doc = document(width, height);
    doc.append(rect(0.0, 0.0, width, height, &Style::fill("#ffffff")));
    draw_panel(&mut doc, scene, overlay, 0.0, width);
    finish(&doc)
}

fn view_of(scene: &Scene, overlay: &Overlay) -> View {
    let centre = scene.ego().map_or(DVec2::ZERO, |e| e.position);
    let hull_corners =
        overlay.hulls.iter().flat_map(|b| [DVec2::new(b.x[0], b.y[0]), DVec2::new(b.x[1], b.y[1])]);
    let points = scene
        .vehicles()
        .iter()
        .map(|v| v.position)
        .chain(overlay.plan.iter().copied())
        .chain(overlay.trajectories.iter().flatten().copied())
        .chain(hull_corners);
    View::around(points, centre)
}

fn svg_height(scene: &Scene, overlay: &Overlay, width: f64) -> f64 {
    let view = view_of(scene, overlay);
    let size = view.hi - view.lo;
    30.0 + width * size.y / size.x.max(1e-9)
}

/// Draws one panel at horizontal offset `x0`, `width` pixels wide, with a 30 px title band.
fn draw_panel(out: &mut impl Node, scene: &Scene, overlay: &Overlay, x0: f64, width: f64) {
    let view = view_of(scene, overlay);
    let size = view.hi - view.lo;
    let scale = width / size.x.max(1e-9);
    let mut g = Group::new().set(
        "transform",
        format!(
            "{} scale({} {})",
            translate(x0 - view.lo.x * scale, 30.0 - view.lo.y * scale),
            num(scale),
            num(scale)
        ),
    );
    draw_roads(&mut g, scene, &view);
    for b in &overlay.hulls {
        // highway-env's observer can store inverted bounds: draw the box they span.
        let (x_lo, x_hi) = (b.x[0].min(b.x[1]), b.x[0].max(b.x[1]));
        let (y_lo, y_hi) = (b.y[0].min(b.y[1]), b.y[0].max(b.y[1]));
        let (x, y) = (x_lo.max(view.lo.x - 50.0), y_lo.max(view.lo.y - 50.0));
        let (w, h) = (x_hi.min(view.hi.x + 50.0) - x, y_hi.min(view.hi.y + 50.0) - y);
        if w.is_finite() && h.is_finite() && w >= 0.0 && h >= 0.0 {
            g.append(rect(
                x,
                y,
                w,
                h,
                &Style::fill("#2ca02c").with_opacity(0.2).with_stroke("#2ca02c", 0.15),
            ));
        }
    }
    for t in &overlay.trajectories {
        let line: Vec<_> = t.iter().copied().filter(|p| view.contains(*p, 0.0)).map(pt).collect();
        g.append(polyline(&line, &Style::stroke("#555555", 0.15).with_opacity(0.6)));
    }
    if overlay.plan.len() >= 2 {
        let line: Vec<_> =
            overlay.plan.iter().copied().filter(|p| view.contains(*p, 0.0)).map(pt).collect();
        g.append(polyline(&line, &Style::stroke("#1f77b4", 0.6).with_dash("2 1")));
    }
    for v in scene.vehicles() {
        draw_vehicle(&mut g, v, if v.is_ego() { "#1f77b4" } else { "#f2c12e" });
    }
    out.append(g);
    // The title last, on a white band, so that nothing drawn covers it.
    out.append(rect(x0, 0.0, width, 28.0, &Style::fill("#ffffff")));
    out.append(text(x0 + width / 2.0, 20.0, 13.0, &overlay.title).set("text-anchor", "middle"));
}

/// Several scenes side by side (an episode strip), each `panel_width` pixels wide.
#[must_use]
pub fn strip_svg(title: &str, panels: &[(Scene, Overlay)], panel_width: f64) -> String {
    let gap = 10.0;
    let height = panels.iter().map(|(s, o)| svg_height(s, o, panel_width)).fold(0.0, f64::max);
    let width = panels.len() as f64 * (panel_width + gap) + gap;
    let mut doc = document(width, height + 40.0);
    doc.append(rect(0.0, 0.0, width, height + 40.0, &Style::fill("#ffffff")));
    doc.append(
        text(width / 2.0, 18.0, 15.0, title)
            .set("text-anchor", "middle")
            .set("font-weight", "bold"),
    );
    for (i, (scene, overlay)) in panels.iter().enumerate() {
        let mut g = Group::new().set("transform", translate(0.0, 30.0));
        draw_panel(&mut g, scene, overlay, gap + i as f64 * (panel_width + gap), panel_width);
        doc.append(g);
    }
    finish(&doc)
}

/// What [`prediction_figure`] predicts and samples.
#[derive(Clone, Copy, Debug)]
pub struct PredictionSpec<'a> {
    /// The ego's actions, one per decision.
    pub actions: &'a [MetaAction],
    /// The behaviour-parameter box Θ.
    pub theta: ParamBox,
    /// The predictor whose hulls are drawn.
    pub predictor: Predictor,
    /// Point simulations with parameters drawn uniformly in Θ.
    pub samples: usize,
    /// A hull is drawn every `every` frames.
    pub every: usize,
    /// Seed of the parameter draws.
    pub seed: u64,
    /// The episode length in decisions (the 2018 profile stops simulating at it).
    pub duration: u32,
    /// Sound predictor only: every interval vehicle's box cut into `2^refine` parts (see
    /// `traffic::RefinedScene`), and each part's box of its vehicle drawn (0: the box alone).
    pub refine: usize,
}

/// The paper's figures 2 and 4b: from `scene`, the ego follows `spec.actions`; draws the interval
/// hulls of the predictor every `spec.every` frames, and the trajectories of `spec.samples`
/// point simulations whose behaviour parameters are drawn uniformly in `spec.theta`.
///
/// # Errors
/// [`PredictionError`] if the interval scene cannot be built.
pub fn prediction_figure(
    scene: &Scene,
    spec: &PredictionSpec<'_>,
) -> Result<String, PredictionError> {
    Ok(scene_svg(scene, &prediction_overlay(scene, spec)?, 900.0))
}

/// The overlay [`prediction_figure`] draws: the ego's path (first sample), every other
/// vehicle's sampled trajectories, and the predicted position boxes.
///
/// # Errors
/// [`PredictionError`] if the interval scene cannot be built.
pub fn prediction_overlay(
    scene: &Scene,
    spec: &PredictionSpec<'_>,
) -> Result<Overlay, PredictionError> {
    let PredictionSpec { actions, theta, predictor, samples, every, seed, duration, refine } =
        *spec;
    let every = every.max(1);
    let interval = IntervalScene::new(scene, theta, predictor, CollisionTest::Off)?;
    let tracked: Vec<usize> = interval.interval_vehicles().collect();
    let mut state = RefinedScene::new(interval);
    if predictor == Predictor::Sound {
        state.refine_every_vehicle(refine.min(8), 4096)?;
    }
    let mut hulls = Vec::new();
    for (k, piece) in state.scenes().enumerate() {
        // The base draws the vehicles it still bounds alone, a part only its own vehicle.
        let drawn: Vec<usize> = match state.focus(k) {
            Some(j) => vec![j],
            None => tracked.iter().copied().filter(|&j| piece.watches(j)).collect(),
        };
        let mut s = piece.clone();
        let mut frame = 0;
        for &a in actions {
            s.step_decision_with(a, FRAMES_PER_DECISION, DT, duration, |s| {
                frame += 1;
                if frame % every == 0 {
                    hulls.extend(drawn.iter().filter_map(|&i| s.bounds(i)));
                }
            });
        }
    }
    let mut rng = SceneRng::seed_from_u64(seed);
    let mut trajectories = Vec::new();
    let mut plan = Vec::new();
    for k in 0..samples {
        let mut sampled = scene.with_resampled_behaviors(&mut rng, &theta)?;
        let n = sampled.vehicles().len();
        let mut paths: Vec<Vec<DVec2>> =
            sampled.vehicles().iter().map(|v| vec![v.position]).collect();
        for &a in actions {
            simulate_decision(&mut sampled, a, FRAMES_PER_DECISION, DT, duration, |s| {
                for (path, v) in paths.iter_mut().zip(s.vehicles()) {
                    path.push(v.position);
                }
            })?;
        }
        for (i, path) in paths.into_iter().enumerate().take(n) {
            if sampled.vehicles()[i].is_ego() {
                if k == 0 {
                    plan = path;
                }
            } else {
                trajectories.push(path);
            }
        }
    }
    let name = match predictor {
        Predictor::Sound if refine > 0 => {
            format!("sound predictor, each vehicle's box in {} parts", 1usize << refine.min(8))
        }
        Predictor::Sound => "sound predictor".to_owned(),
        other => format!("highway-env {other:?}"),
    };
    let overlay = Overlay {
        title: format!(
            "interval hulls ({name}) and {samples} sampled trajectories, {} s",
            actions.len()
        ),
        plan,
        trajectories,
        hulls,
    };
    Ok(overlay)
}

#[cfg(test)]
mod tests {
    use super::*;
    use traffic::{Profile, Roundabout, RoundaboutConfig};

    fn scene() -> (Scene, u32) {
        let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018)).expect("valid");
        (env.reset(7), env.config().duration)
    }

    #[test]
    fn a_scene_draws_every_vehicle_its_roads_and_its_overlay() {
        let (scene, _) = scene();
        let hull =
            StateBounds { x: [0.0, 4.0], y: [1.0, 3.0], heading: [0.0, 0.1], speed: [5.0, 6.0] };
        let overlay = Overlay {
            title: "t <1>".into(),
            plan: vec![DVec2::new(0.0, 0.0), DVec2::new(5.0, 5.0)],
            trajectories: vec![vec![DVec2::new(1.0, 1.0), DVec2::new(2.0, 2.0)]],
            hulls: vec![hull],
        };
        let svg = scene_svg(&scene, &overlay, 600.0);
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("t &lt;1&gt;"), "the title is escaped");
        // One rotated rectangle per vehicle, and one hull rectangle.
        assert_eq!(svg.matches("rotate(").count(), scene.vehicles().len());
        assert_eq!(svg.matches("fill=\"#2ca02c\"").count(), 1);
        assert!(svg.matches("<polyline").count() > 4, "roads, plan and trajectory are drawn");
    }

    #[test]
    fn prediction_figures_draw_hulls_for_every_interval_vehicle_and_every_sample() {
        let (scene, duration) = scene();
        let actions = [MetaAction::Idle; 2];
        let others = scene.vehicles().iter().filter(|v| !v.is_ego()).count();
        let theta = ParamBox::nominal(Profile::V2018);
        for predictor in [Predictor::Sound, Predictor::Compat] {
            let spec = PredictionSpec {
                actions: &actions,
                theta,
                predictor,
                samples: 3,
                every: 5,
                seed: 1,
                duration,
                refine: 0,
            };
            let overlay = prediction_overlay(&scene, &spec).expect("predicts");
            // At most a hull every 5 of the 30 frames for every tracked vehicle (the prediction
            // stops early at a possible crash); 3 samples of every other vehicle.
            assert!(
                !overlay.hulls.is_empty() && overlay.hulls.len() <= 6 * others,
                "{predictor:?}"
            );
            assert_eq!(overlay.trajectories.len(), 3 * others);
            assert!(overlay.trajectories.iter().all(|t| t.len() == 31));
            assert_eq!(overlay.plan.len(), 31);
            let svg = prediction_figure(&scene, &spec).expect("draws");
            assert!(svg.contains("3 sampled trajectories"));
        }
        // Refined: every vehicle's box in 4 parts, each part's box drawn.
        let spec = PredictionSpec {
            actions: &actions,
            theta,
            predictor: Predictor::Sound,
            samples: 3,
            every: 5,
            seed: 1,
            duration,
            refine: 2,
        };
        let overlay = prediction_overlay(&scene, &spec).expect("predicts");
        assert!(
            overlay.hulls.len() > 6 * others && overlay.hulls.len() <= 4 * 6 * others,
            "{}",
            overlay.hulls.len()
        );
        assert!(overlay.title.contains("in 4 parts"), "{}", overlay.title);
    }
}
