//! `returns.svg`: the distribution of the episode returns of every agent, one row each.
//!
//! Each row is a strip plot over a box plot: a grey box from the first to the third quartile
//! with the median, one dot per episode (red if it crashed, blue otherwise; spread vertically by
//! a deterministic jitter of the episode index), a black bar at the mean and a black triangle at
//! the worst return. The paper's mean and worst are orange ticks (a bar and a hollow triangle)
//! above the row.

use crate::config::ExperimentConfig;
use crate::draw::{Style, circle, document, finish, line, num, polygon, rect, text};
use crate::episode::splitmix64;
use crate::records::EpisodeRecord;
use crate::summary::group_by_agent;
use svg::Node;
use svg::node::element::{Group, Title};

const WIDTH: f64 = 1000.0;
const LEFT: f64 = 270.0;
const RIGHT: f64 = 30.0;
const TOP: f64 = 56.0;
const ROW: f64 = 64.0;
const BOTTOM: f64 = 78.0;

const DOT: &str = "#2f6db5";
const CRASH: &str = "#d62728";
const PAPER: &str = "#ff7f0e";

/// Linear-interpolation quantile of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (pos - i as f64) * (sorted[j] - sorted[i])
}

/// A tick step of 1, 2 or 5 times a power of ten giving about `target` ticks over `span`.
fn nice_step(span: f64, target: f64) -> f64 {
    let raw = span / target;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag)
}

/// Renders the return distributions of `records` (a run of `config`) as an SVG document.
/// Agents without records get an empty row.
#[must_use]
pub fn returns_svg<'a>(
    config: &ExperimentConfig,
    records: impl IntoIterator<Item = &'a EpisodeRecord>,
) -> String {
    let groups = group_by_agent(config, records);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (agent, group) in config.agents.iter().zip(&groups) {
        for r in group {
            lo = lo.min(r.total_return);
            hi = hi.max(r.total_return);
        }
        if let Some(p) = agent.paper {
            lo = lo.min(p.worst);
            hi = hi.max(p.mean).max(p.worst);
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    lo = lo.min(0.0).floor();
    hi = hi.ceil().max(lo + 1.0);
    let plot_w = WIDTH - LEFT - RIGHT;
    let x = |v: f64| LEFT + (v - lo) / (hi - lo) * plot_w;
    let height = TOP + ROW * config.agents.len() as f64 + BOTTOM;
    let bottom = TOP + ROW * config.agents.len() as f64;

    let mut svg = document(WIDTH, height);
    svg.append(rect(0.0, 0.0, WIDTH, height, &Style::fill("#ffffff")));
    let e = &config.experiment;
    svg.append(
        text(WIDTH / 2.0, 24.0, 17.0, &format!("{}: episode returns", e.name))
            .set("text-anchor", "middle")
            .set("font-weight", "bold"),
    );
    svg.append(
        text(
            WIDTH / 2.0,
            42.0,
            12.0,
            &format!(
                "{} episodes per agent, seed {}, profile {}, {} decisions",
                e.episodes,
                e.seed,
                crate::profile_name(e.profile),
                e.decisions
            ),
        )
        .set("text-anchor", "middle")
        .set("fill", "#555555"),
    );

    // Grid and axis.
    let step = nice_step(hi - lo, 10.0);
    let grid = Style::stroke("#e0e0e0", 1.0);
    let mut t = (lo / step).ceil() * step;
    while t <= hi + 1e-9 * step {
        svg.append(line(x(t), TOP, x(t), bottom, &grid));
        svg.append(text(x(t), bottom + 16.0, 11.0, &num(t)).set("text-anchor", "middle"));
        t += step;
    }
    svg.append(line(LEFT, bottom, LEFT + plot_w, bottom, &Style::stroke("#333333", 1.0)));
    svg.append(
        text(LEFT + plot_w / 2.0, bottom + 34.0, 12.0, "undiscounted return")
            .set("text-anchor", "middle"),
    );

    for (row, (agent, group)) in config.agents.iter().zip(&groups).enumerate() {
        let top = TOP + ROW * row as f64;
        let mid = top + ROW / 2.0;
        let mut g = Group::new().add(Title::new(agent.name.as_str()));
        if row % 2 == 1 {
            g.append(rect(LEFT, top, plot_w, ROW, &Style::fill("#f6f6f6")));
        }
        g.append(
            text(LEFT - 10.0, mid - 2.0, 13.0, &agent.name)
                .set("text-anchor", "end")
                .set("font-weight", "bold"),
        );
        g.append(
            text(
                LEFT - 10.0,
                mid + 13.0,
                10.0,
                &format!(
                    "{} {} · budget {} · γ {}",
                    agent.planner, agent.models, agent.budget.value, agent.gamma
                ),
            )
            .set("text-anchor", "end")
            .set("fill", "#555555"),
        );
        if let Some(p) = agent.paper {
            let py = top + 7.0;
            g.append(line(x(p.mean), py - 5.0, x(p.mean), py + 5.0, &Style::stroke(PAPER, 3.0)));
            g.append(polygon(
                &[
                    (x(p.worst) - 5.0, py - 5.0),
                    (x(p.worst) + 5.0, py - 5.0),
                    (x(p.worst), py + 4.0),
                ],
                &Style::fill("none").with_stroke(PAPER, 1.5),
            ));
        }
        if !group.is_empty() {
            draw_returns(&mut g, group, &x, mid);
        }
        svg.append(g);
    }

    // Legend.
    let ly = height - 18.0;
    let mut lx = LEFT;
    let mut legend = Group::new();
    legend.append(circle(lx, ly - 4.0, 3.5, &Style::fill(DOT)));
    legend.append(text(lx + 8.0, ly, 11.0, "episode"));
    lx += 80.0;
    legend.append(circle(lx, ly - 4.0, 3.5, &Style::fill(CRASH)));
    legend.append(text(lx + 8.0, ly, 11.0, "crashed"));
    lx += 80.0;
    legend.append(rect(
        lx - 6.0,
        ly - 10.0,
        12.0,
        12.0,
        &Style::fill("#dddddd").with_stroke("#999999", 1.0),
    ));
    legend.append(text(lx + 10.0, ly, 11.0, "quartiles, median"));
    lx += 130.0;
    legend.append(line(lx, ly - 11.0, lx, ly + 2.0, &Style::stroke("#000000", 2.5)));
    legend.append(polygon(
        &[(lx + 12.0, ly + 1.0), (lx + 22.0, ly + 1.0), (lx + 17.0, ly - 8.0)],
        &Style::fill("#000000"),
    ));
    legend.append(text(lx + 28.0, ly, 11.0, "mean, worst"));
    lx += 115.0;
    legend.append(line(lx, ly - 11.0, lx, ly + 2.0, &Style::stroke(PAPER, 3.0)));
    legend.append(polygon(
        &[(lx + 12.0, ly - 9.0), (lx + 22.0, ly - 9.0), (lx + 17.0, ly)],
        &Style::fill("none").with_stroke(PAPER, 1.5),
    ));
    legend.append(text(lx + 28.0, ly, 11.0, "paper: mean, worst"));
    svg.append(legend);
    finish(&svg)
}

/// Draws one agent's row around the height `mid`: the quartile box and median, one dot per
/// episode, the mean bar and the worst triangle. `group` is not empty.
fn draw_returns(g: &mut Group, group: &[&EpisodeRecord], x: &impl Fn(f64) -> f64, mid: f64) {
    let mut sorted: Vec<f64> = group.iter().map(|r| r.total_return).collect();
    sorted.sort_by(f64::total_cmp);
    let (q1, med, q3) = (quantile(&sorted, 0.25), quantile(&sorted, 0.5), quantile(&sorted, 0.75));
    let box_h = ROW * 0.5;
    g.append(rect(
        x(q1),
        mid - box_h / 2.0,
        x(q3) - x(q1),
        box_h,
        &Style::fill("#dddddd").with_stroke("#999999", 1.0),
    ));
    g.append(line(
        x(med),
        mid - box_h / 2.0,
        x(med),
        mid + box_h / 2.0,
        &Style::stroke("#777777", 1.5),
    ));
    for r in group {
        let jitter = (splitmix64(r.episode) >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let style = Style::fill(if r.crashed { CRASH } else { DOT }).with_opacity(0.7);
        g.append(circle(x(r.total_return), mid + jitter * ROW * 0.55, 3.0, &style));
    }
    let mean = sorted.iter().sum::<f64>() / sorted.len() as f64;
    g.append(line(
        x(mean),
        mid - ROW * 0.36,
        x(mean),
        mid + ROW * 0.36,
        &Style::stroke("#000000", 2.5),
    ));
    let worst = sorted[0];
    let wy = mid + ROW * 0.36;
    g.append(polygon(
        &[(x(worst) - 5.0, wy + 6.0), (x(worst) + 5.0, wy + 6.0), (x(worst), wy - 2.0)],
        &Style::fill("#000000"),
    ));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert!((quantile(&v, 0.0) - 1.0).abs() < 1e-15);
        assert!((quantile(&v, 0.5) - 2.5).abs() < 1e-15);
        assert!((quantile(&v, 1.0) - 4.0).abs() < 1e-15);
        assert!((quantile(&[7.0], 0.25) - 7.0).abs() < 1e-15);
    }

    #[test]
    fn nice_steps() {
        assert!((nice_step(11.0, 10.0) - 2.0).abs() < 1e-12);
        assert!((nice_step(10.0, 10.0) - 1.0).abs() < 1e-12);
        assert!((nice_step(0.3, 10.0) - 0.05).abs() < 1e-12);
    }
}
