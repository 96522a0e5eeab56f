//! The SVG output: `returns.svg` has one dot per episode, crashed ones marked, the paper's ticks,
//! and is well-formed enough for a viewer (balanced tags, escaped text).

use harness::returns_svg;

use crate::common::{FakeRunner, options, read, small_config, sorted_records, temp_dir};

/// Counts opening and closing tags to check that elements are balanced.
fn balanced(svg: &str) -> bool {
    let opens = svg.matches("<g").count() - svg.matches("<g/").count();
    let closes = svg.matches("</g>").count();
    let texts = svg.matches("<text ").count() == svg.matches("</text>").count();
    opens == closes
        && texts
        && svg.matches("<svg ").count() == 1
        && svg.trim_end().ends_with("</svg>")
}

#[test]
fn returns_svg_draws_every_episode() {
    let config = small_config(6);
    let dir = temp_dir("plot");
    run_experiment_into(&config, &dir);
    let svg = read(&dir.join("returns.svg"));
    let records = sorted_records(&dir);
    assert!(balanced(&svg), "{svg}");
    let crashes = records.iter().filter(|r| r.crashed).count();
    assert!(crashes > 0 && crashes < records.len(), "the fake runner crashes sometimes");
    // Legend: one dot of each colour; then one dot per episode.
    assert_eq!(svg.matches("<circle").count(), records.len() + 2);
    assert_eq!(svg.matches("fill=\"#d62728\" opacity=\"0.7\"").count(), crashes);
    // Agent names are escaped (the svg crate escapes `&`, `<` and `>` and leaves quotes, legal in
    // text), in the row's tooltip and its label; the paper's reference ticks appear for the one
    // agent that has them.
    assert!(svg.contains("<title>Nominal, random \"routes\"</title>"), "{svg}");
    assert!(svg.contains(">\nNominal, random \"routes\"\n</text>"), "{svg}");
    assert_eq!(svg.matches("stroke=\"#ff7f0e\" stroke-width=\"3\"").count(), 1 + 1);
    assert!(svg.contains("font-family=\"sans-serif\""));
    assert_eq!(svg, returns_svg(&config, records.iter().rev()), "independent of record order");
}

fn run_experiment_into(config: &harness::ExperimentConfig, dir: &std::path::Path) {
    harness::run_experiment(config, &FakeRunner, dir, &options(2)).expect("run");
}

#[test]
fn returns_svg_of_no_records_is_still_a_document() {
    let config = small_config(2);
    let svg = returns_svg(&config, std::iter::empty());
    assert!(balanced(&svg));
    assert_eq!(svg.matches("<circle").count(), 2);
}
