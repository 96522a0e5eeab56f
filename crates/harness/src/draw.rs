//! What the harness adds to the [`svg`] crate for its pictures: compact numbers, a bundle of
//! paint attributes, and one constructor per shape that writes its coordinates with [`num`].
//!
//! The crate builds the documents, groups and elements, escapes text (`&`, `<`, `>`; it leaves
//! quotes alone, so attribute values here are only numbers, colours and transforms, never user
//! text) and writes attributes sorted by name, so the output is deterministic. Coordinates are
//! user units of the view box, `x` to the right and `y` **down** (SVG's convention); angles are
//! in radians, positive from `+x` towards `+y` (clockwise on screen). Text names a generic font
//! family (`sans-serif`) and needs no font file.

use svg::Document;
use svg::Node;
use svg::node::element::{Circle, Line, Polygon, Polyline, Rectangle, Text};

/// Writes a number compactly: at most 4 decimals, no trailing zeros, `0` for non-finite values.
///
/// The crate writes an `f64` attribute with its shortest round-trip form (up to 17 digits, and
/// `NaN` or `inf` as is): four decimals keep a scene with thousands of road points small, and
/// the files unchanged by last-bit noise.
pub(crate) fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let mut s = format!("{v:.4}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".into() } else { s }
}

/// A `points` attribute: `x,y` pairs written with [`num`], separated by spaces.
fn points(points: &[(f64, f64)]) -> String {
    points.iter().map(|&(x, y)| format!("{},{}", num(x), num(y))).collect::<Vec<_>>().join(" ")
}

/// A `transform` attribute's translation.
pub(crate) fn translate(dx: f64, dy: f64) -> String {
    format!("translate({} {})", num(dx), num(dy))
}

/// A document whose view box is `0 0 width height`, displayed `width × height` pixels.
pub(crate) fn document(width: f64, height: f64) -> Document {
    Document::new()
        .set("viewBox", format!("0 0 {} {}", num(width), num(height)))
        .set("width", num(width))
        .set("height", num(height))
}

/// The document's text, ending with a newline.
pub(crate) fn finish(doc: &Document) -> String {
    format!("{doc}\n")
}

/// Paint of a shape: fill, stroke, opacity, dash pattern. Unset fields are not written (SVG's
/// defaults then apply: black fill, no stroke).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Style {
    fill: Option<&'static str>,
    stroke: Option<(&'static str, f64)>,
    opacity: Option<f64>,
    dash: Option<&'static str>,
}

impl Style {
    /// A filled shape without stroke.
    pub(crate) fn fill(colour: &'static str) -> Self {
        Self { fill: Some(colour), ..Self::default() }
    }

    /// An unfilled stroke `width` user units wide.
    pub(crate) fn stroke(colour: &'static str, width: f64) -> Self {
        Self { fill: Some("none"), stroke: Some((colour, width)), ..Self::default() }
    }

    /// Adds a stroke.
    pub(crate) fn with_stroke(mut self, colour: &'static str, width: f64) -> Self {
        self.stroke = Some((colour, width));
        self
    }

    /// Sets the opacity of the whole shape, in \[0, 1\].
    pub(crate) fn with_opacity(mut self, opacity: f64) -> Self {
        self.opacity = Some(opacity);
        self
    }

    /// Sets a dash pattern, for example `"4 2"`.
    pub(crate) fn with_dash(mut self, dash: &'static str) -> Self {
        self.dash = Some(dash);
        self
    }

    /// Sets the paint attributes on `element`.
    fn paint<T: Node>(&self, mut element: T) -> T {
        if let Some(f) = self.fill {
            element.assign("fill", f);
        }
        if let Some((colour, width)) = self.stroke {
            element.assign("stroke", colour);
            element.assign("stroke-width", num(width));
        }
        if let Some(o) = self.opacity {
            element.assign("opacity", num(o));
        }
        if let Some(d) = self.dash {
            element.assign("stroke-dasharray", d);
        }
        element
    }
}

/// An axis-aligned rectangle with top-left corner `(x, y)` (a negative size is drawn empty).
pub(crate) fn rect(x: f64, y: f64, w: f64, h: f64, style: &Style) -> Rectangle {
    style.paint(
        Rectangle::new()
            .set("x", num(x))
            .set("y", num(y))
            .set("width", num(w.max(0.0)))
            .set("height", num(h.max(0.0))),
    )
}

/// A `length × width` rectangle centred on `(cx, cy)` with its length along `angle` radians
/// (a vehicle with its heading).
pub(crate) fn rotated_rect(
    cx: f64,
    cy: f64,
    length: f64,
    width: f64,
    angle: f64,
    style: &Style,
) -> Rectangle {
    rect(-0.5 * length, -0.5 * width, length, width, style)
        .set("transform", format!("{} rotate({})", translate(cx, cy), num(angle.to_degrees())))
}

/// A circle.
pub(crate) fn circle(cx: f64, cy: f64, r: f64, style: &Style) -> Circle {
    style.paint(Circle::new().set("cx", num(cx)).set("cy", num(cy)).set("r", num(r.max(0.0))))
}

/// A straight segment.
pub(crate) fn line(x1: f64, y1: f64, x2: f64, y2: f64, style: &Style) -> Line {
    style.paint(
        Line::new().set("x1", num(x1)).set("y1", num(y1)).set("x2", num(x2)).set("y2", num(y2)),
    )
}

/// An open polyline through `pts`.
pub(crate) fn polyline(pts: &[(f64, f64)], style: &Style) -> Polyline {
    style.paint(Polyline::new().set("points", points(pts)))
}

/// A closed polygon through `pts`.
pub(crate) fn polygon(pts: &[(f64, f64)], style: &Style) -> Polygon {
    style.paint(Polygon::new().set("points", points(pts)))
}

/// Text at `(x, y)` (the baseline's anchor point), `size` user units, sans-serif, black,
/// start-anchored; the crate escapes `content`. Set `text-anchor`, `fill` or `font-weight` on
/// the result to change them.
pub(crate) fn text(x: f64, y: f64, size: f64, content: &str) -> Text {
    Text::new(content)
        .set("x", num(x))
        .set("y", num(y))
        .set("font-family", "sans-serif")
        .set("font-size", num(size))
        .set("text-anchor", "start")
        .set("fill", "#000000")
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use svg::node::element::{Group, Title};

    #[test]
    fn numbers_are_compact() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(-0.00001), "0");
        assert_eq!(num(1.234_567), "1.2346");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(num(-12.5), "-12.5");
    }

    proptest! {
        /// Numbers are within half a unit of the fourth decimal and parse back.
        #[test]
        fn numbers_round_to_four_decimals(v in -1e6f64..1e6) {
            let s = num(v);
            let back: f64 = s.parse().expect("a number");
            prop_assert!((back - v).abs() <= 5e-5 + 1e-9 * v.abs(), "{} -> {}", v, s);
            prop_assert!(!s.contains('e') && !s.ends_with('.'));
        }
    }

    #[test]
    fn elements_render() {
        let mut doc = document(10.0, 10.0);
        doc.append(polygon(
            &[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)],
            &Style::fill("#ff0000").with_opacity(0.3),
        ));
        doc.append(line(0.0, 0.0, 1.0, 1.0, &Style::stroke("black", 0.1).with_dash("1 1")));
        doc.append(text(1.0, 2.0, 4.0, "a & <b>").set("text-anchor", "end"));
        doc.append(rotated_rect(
            4.0,
            5.0,
            2.0,
            1.0,
            std::f64::consts::FRAC_PI_2,
            &Style::default(),
        ));
        doc.append(
            Group::new()
                .set("transform", translate(2.0, 0.5))
                .add(Title::new("tip & <top>"))
                .add(circle(1.0, 1.0, 0.5, &Style::fill("blue"))),
        );
        let s = finish(&doc);
        assert!(s.starts_with("<svg height=\"10\" viewBox=\"0 0 10 10\" width=\"10\""), "{s}");
        assert!(
            s.contains("<polygon fill=\"#ff0000\" opacity=\"0.3\" points=\"0,0 1,0 1,1\"/>"),
            "{s}"
        );
        assert!(s.contains("stroke-dasharray=\"1 1\" stroke-width=\"0.1\""), "{s}");
        assert!(s.contains("text-anchor=\"end\""), "{s}");
        assert!(s.contains("a &amp; &lt;b&gt;"), "{s}");
        assert!(s.contains("transform=\"translate(4 5) rotate(90)\""), "{s}");
        assert!(
            s.contains("<g transform=\"translate(2 0.5)\">\n<title>tip &amp; &lt;top&gt;</title>"),
            "{s}"
        );
        assert!(s.ends_with("</svg>\n"));
    }
}
