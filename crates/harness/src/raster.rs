//! Raster pictures of a scene, drawn with [tiny-skia](https://docs.rs/tiny-skia): the view of
//! highway-env's viewer (the ego at `centering_position` of the screen, `scaling` pixels per
//! metre, `y` down), lane markings and vehicles, as RGB bytes.

use tiny_skia::{
    Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform,
};
use traffic::{LENGTH, LineType, Scene, TrafficError, Vehicle, WIDTH};

/// The largest screen side, in pixels.
pub const MAX_SCREEN: u32 = 4096;

/// highway-env's viewer settings (`screen_width`, `screen_height`, `centering_position`,
/// `scaling`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Pixels, in `1..=MAX_SCREEN`.
    pub width: u32,
    /// Pixels, in `1..=MAX_SCREEN`.
    pub height: u32,
    /// Where the ego is drawn, as fractions of the width and height.
    pub centering: [f64; 2],
    /// Pixels per metre, finite and positive.
    pub scaling: f64,
}

impl Default for RenderSettings {
    /// The roundabout's: 600 × 600, the ego at (0.5, 0.6), 5.5 px/m.
    fn default() -> Self {
        Self { width: 600, height: 600, centering: [0.5, 0.6], scaling: 5.5 }
    }
}

impl RenderSettings {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`TrafficError::BadConfig`] naming `screen_width`, `screen_height`, `centering_position`
    /// or `scaling`.
    pub fn validate(&self) -> Result<(), TrafficError> {
        for (field, v) in [("screen_width", self.width), ("screen_height", self.height)] {
            if !(1..=MAX_SCREEN).contains(&v) {
                return Err(TrafficError::BadConfig {
                    field,
                    value: v.to_string(),
                    expected: "1 to 4096 pixels",
                });
            }
        }
        if !self.centering.iter().all(|c| c.is_finite()) {
            return Err(TrafficError::BadConfig {
                field: "centering_position",
                value: format!("{:?}", self.centering),
                expected: "two finite fractions of the screen",
            });
        }
        if !(self.scaling.is_finite() && self.scaling > 0.0) {
            return Err(TrafficError::BadConfig {
                field: "scaling",
                value: self.scaling.to_string(),
                expected: "a finite positive number of pixels per metre",
            });
        }
        Ok(())
    }
}

const ROAD: [u8; 3] = [100, 100, 100];
const MARKING: [u8; 3] = [255, 255, 255];
const EGO: [u8; 3] = [50, 200, 0];
const OTHER: [u8; 3] = [200, 200, 0];
const CRASHED: [u8; 3] = [255, 100, 100];

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

/// The scene as `height × width × 3` RGB bytes, row-major. `settings` must be valid
/// ([`RenderSettings::validate`]); an invalid size gives an empty picture.
#[must_use]
pub fn render_rgb(scene: &Scene, settings: &RenderSettings) -> Vec<u8> {
    let Some(mut pixmap) = Pixmap::new(settings.width, settings.height) else {
        return Vec::new();
    };
    pixmap.fill(Color::from_rgba8(ROAD[0], ROAD[1], ROAD[2], 255));
    let s = settings.scaling;
    let centre = scene.ego().map_or(glam::DVec2::ZERO, |e| e.position);
    let origin = centre
        - glam::DVec2::new(
            settings.centering[0] * f64::from(settings.width) / s,
            settings.centering[1] * f64::from(settings.height) / s,
        );
    #[allow(clippy::cast_possible_truncation)] // screen coordinates
    let px = |p: glam::DVec2| (((p.x - origin.x) * s) as f32, ((p.y - origin.y) * s) as f32);
    let view_hi =
        origin + glam::DVec2::new(f64::from(settings.width) / s, f64::from(settings.height) / s);
    let margin = 2.0;
    let in_view = |p: glam::DVec2| {
        p.x >= origin.x - margin
            && p.y >= origin.y - margin
            && p.x <= view_hi.x + margin
            && p.y <= view_hi.y + margin
    };
    let marking = paint(MARKING);
    let network = scene.network();
    for &index in network.lanes_in_order() {
        let lane = network.lane(index);
        let length = lane.length().min(10_000.0);
        for (side, line) in lane.line_types().into_iter().enumerate() {
            let dash = match line {
                LineType::None => continue,
                LineType::Striped => StrokeDash::new(vec![3.0 * s as f32, 1.33 * s as f32], 0.0),
                _ => None,
            };
            let r = if side == 0 { -0.5 } else { 0.5 } * lane.width();
            let mut pb = PathBuilder::new();
            let steps = (length / 1.0).ceil().max(1.0) as usize;
            // Only the parts of the line near the screen are drawn (one sub-path per visible run).
            let mut drawing = false;
            for k in 0..=steps {
                let p = lane.position(length * k as f64 / steps as f64, r);
                if !in_view(p) {
                    drawing = false;
                    continue;
                }
                let (x, y) = px(p);
                if drawing {
                    pb.line_to(x, y)
                } else {
                    pb.move_to(x, y)
                }
                drawing = true;
            }
            if let Some(path) = pb.finish() {
                let stroke = Stroke {
                    width: (0.3 * s).max(1.0) as f32,
                    line_cap: LineCap::Butt,
                    dash,
                    ..Stroke::default()
                };
                pixmap.stroke_path(&path, &marking, &stroke, Transform::identity(), None);
            }
        }
    }
    let outline = paint([0, 0, 0]);
    for v in scene.vehicles() {
        let colour = if v.crashed {
            CRASHED
        } else if v.is_ego() {
            EGO
        } else {
            OTHER
        };
        if let Some(path) = vehicle_path(v, &px) {
            pixmap.fill_path(&path, &paint(colour), FillRule::Winding, Transform::identity(), None);
            let stroke = Stroke { width: 1.0, ..Stroke::default() };
            pixmap.stroke_path(&path, &outline, &stroke, Transform::identity(), None);
        }
    }
    // Every pixel is opaque, so the premultiplied RGBA bytes are the colours.
    pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

fn vehicle_path(v: &Vehicle, px: &impl Fn(glam::DVec2) -> (f32, f32)) -> Option<tiny_skia::Path> {
    let d = v.direction();
    let n = glam::DVec2::new(-d.y, d.x);
    let (hl, hw) = (LENGTH / 2.0, WIDTH / 2.0);
    let corners = [(hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw)];
    let mut pb = PathBuilder::new();
    for (k, (a, b)) in corners.into_iter().enumerate() {
        let (x, y) = px(v.position + a * d + b * n);
        if k == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
    }
    pb.close();
    pb.finish()
}
