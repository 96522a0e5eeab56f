//! A small SVG builder: rectangles (also rotated about their centre), circles, lines, polylines,
//! polygons, text and nested groups with transforms, inside a `viewBox`.
//!
//! It writes plain SVG 1.1 text and needs no font: text elements name generic font families
//! (`sans-serif`, `monospace`) and the viewer renders them. Coordinates are user units of the
//! view box, `x` to the right and `y` **down** (SVG's convention); angles are in radians,
//! positive from `+x` towards `+y` (clockwise on screen). Numbers are written with at most four
//! decimals; a non-finite number is written as `0`.
//!
//! ```
//! use harness::svg::{Group, Style, Svg, Text};
//!
//! let mut svg = Svg::new(0.0, 0.0, 100.0, 50.0).with_size(400.0, 200.0);
//! svg.rect(0.0, 0.0, 100.0, 50.0, &Style::fill("#eeeeee"));
//! // A road, then a vehicle 5 × 2 heading 30° at (40, 20), and a label.
//! svg.polyline(&[(0.0, 25.0), (100.0, 25.0)], &Style::stroke("#888888", 4.0));
//! svg.rotated_rect(40.0, 20.0, 5.0, 2.0, 30f64.to_radians(), &Style::fill("#3366cc"));
//! svg.text(Text::new(40.0, 12.0, "ego <1>").size(4.0).middle());
//! // A group moved and rotated as a whole.
//! svg.group(Group::new().translate(70.0, 30.0).rotate(0.5))
//!     .circle(0.0, 0.0, 1.5, &Style::fill("red").with_opacity(0.5));
//! let text = svg.to_string();
//! assert!(text.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 100 50\""));
//! assert!(text.contains("ego &lt;1&gt;"));
//! assert!(text.contains("transform=\"translate(40 20) rotate(30)\""));
//! ```

use std::fmt::{self, Write as _};
use std::ops::{Deref, DerefMut};

/// Writes a number compactly: at most 4 decimals, no trailing zeros, `0` for non-finite values.
#[must_use]
pub fn num(v: f64) -> String {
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

/// Escapes text for SVG content and attribute values.
#[must_use]
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Paint of a shape: fill, stroke, opacity, dash pattern. Unset fields are not written (SVG's
/// defaults then apply: black fill, no stroke).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Style {
    /// Fill colour (any SVG colour: `#rrggbb`, a name, `none`).
    pub fill: Option<String>,
    /// Stroke colour.
    pub stroke: Option<String>,
    /// Stroke width, user units.
    pub stroke_width: Option<f64>,
    /// Opacity of the whole shape, in \[0, 1\].
    pub opacity: Option<f64>,
    /// Dash pattern, for example `"4 2"`.
    pub dash: Option<String>,
}

impl Style {
    /// A filled shape without stroke.
    #[must_use]
    pub fn fill(colour: &str) -> Self {
        Self { fill: Some(colour.into()), ..Self::default() }
    }

    /// An unfilled stroke.
    #[must_use]
    pub fn stroke(colour: &str, width: f64) -> Self {
        Self {
            fill: Some("none".into()),
            stroke: Some(colour.into()),
            stroke_width: Some(width),
            ..Self::default()
        }
    }

    /// Adds a stroke.
    #[must_use]
    pub fn with_stroke(mut self, colour: &str, width: f64) -> Self {
        self.stroke = Some(colour.into());
        self.stroke_width = Some(width);
        self
    }

    /// Sets the opacity.
    #[must_use]
    pub fn with_opacity(mut self, opacity: f64) -> Self {
        self.opacity = Some(opacity);
        self
    }

    /// Sets a dash pattern.
    #[must_use]
    pub fn with_dash(mut self, dash: &str) -> Self {
        self.dash = Some(dash.into());
        self
    }

    fn write_attrs(&self, out: &mut String) {
        if let Some(f) = &self.fill {
            let _ = write!(out, " fill=\"{}\"", escape(f));
        }
        if let Some(s) = &self.stroke {
            let _ = write!(out, " stroke=\"{}\"", escape(s));
        }
        if let Some(w) = self.stroke_width {
            let _ = write!(out, " stroke-width=\"{}\"", num(w));
        }
        if let Some(o) = self.opacity {
            let _ = write!(out, " opacity=\"{}\"", num(o));
        }
        if let Some(d) = &self.dash {
            let _ = write!(out, " stroke-dasharray=\"{}\"", escape(d));
        }
    }
}

/// Horizontal alignment of text relative to its anchor point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at the point.
    #[default]
    Start,
    /// Text is centred on the point.
    Middle,
    /// Text ends at the point.
    End,
}

/// A text element; build it with [`Text::new`] and the setters.
#[derive(Clone, Debug, PartialEq)]
pub struct Text {
    x: f64,
    y: f64,
    content: String,
    size: f64,
    anchor: Anchor,
    family: &'static str,
    fill: String,
    bold: bool,
    rotate: Option<f64>,
}

impl Text {
    /// Text at `(x, y)` (the baseline's anchor point), size 12, sans-serif, black, start-anchored.
    #[must_use]
    pub fn new(x: f64, y: f64, content: &str) -> Self {
        Self {
            x,
            y,
            content: content.into(),
            size: 12.0,
            anchor: Anchor::Start,
            family: "sans-serif",
            fill: "#000000".into(),
            bold: false,
            rotate: None,
        }
    }

    /// Font size in user units.
    #[must_use]
    pub fn size(mut self, size: f64) -> Self {
        self.size = size;
        self
    }

    /// Alignment.
    #[must_use]
    pub fn anchor(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }

    /// Centred on the point.
    #[must_use]
    pub fn middle(self) -> Self {
        self.anchor(Anchor::Middle)
    }

    /// Ends at the point.
    #[must_use]
    pub fn end(self) -> Self {
        self.anchor(Anchor::End)
    }

    /// Monospace instead of sans-serif.
    #[must_use]
    pub fn monospace(mut self) -> Self {
        self.family = "monospace";
        self
    }

    /// Text colour.
    #[must_use]
    pub fn fill(mut self, colour: &str) -> Self {
        self.fill = colour.into();
        self
    }

    /// Bold weight.
    #[must_use]
    pub fn bold(mut self) -> Self {
        self.bold = true;
        self
    }

    /// Rotates the text by `angle` radians about its anchor point.
    #[must_use]
    pub fn rotated(mut self, angle: f64) -> Self {
        self.rotate = Some(angle);
        self
    }
}

/// One step of a group's transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// Translation by `(dx, dy)`.
    Translate(f64, f64),
    /// Rotation by an angle in radians about the origin.
    Rotate(f64),
    /// Scaling by `(sx, sy)`.
    Scale(f64, f64),
}

impl Transform {
    fn write(self, out: &mut String) {
        let _ = match self {
            Self::Translate(x, y) => write!(out, "translate({} {})", num(x), num(y)),
            Self::Rotate(a) => write!(out, "rotate({})", num(a.to_degrees())),
            Self::Scale(x, y) => write!(out, "scale({} {})", num(x), num(y)),
        };
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Node {
    Rect { x: f64, y: f64, w: f64, h: f64, rx: f64, style: Style, transform: Vec<Transform> },
    Circle { cx: f64, cy: f64, r: f64, style: Style },
    Line { x1: f64, y1: f64, x2: f64, y2: f64, style: Style },
    Poly { closed: bool, points: Vec<(f64, f64)>, style: Style },
    Text(Text),
    Group(Group),
    Title(String),
}

/// A group of elements with an optional transform (applied in order, as SVG does: the last step
/// acts first on the children's coordinates) and a shared style.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Group {
    transform: Vec<Transform>,
    style: Style,
    children: Vec<Node>,
}

impl Group {
    /// An empty group without transform.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a translation to the transform.
    #[must_use]
    pub fn translate(mut self, dx: f64, dy: f64) -> Self {
        self.transform.push(Transform::Translate(dx, dy));
        self
    }

    /// Appends a rotation (radians) to the transform.
    #[must_use]
    pub fn rotate(mut self, angle: f64) -> Self {
        self.transform.push(Transform::Rotate(angle));
        self
    }

    /// Appends a scaling to the transform.
    #[must_use]
    pub fn scale(mut self, sx: f64, sy: f64) -> Self {
        self.transform.push(Transform::Scale(sx, sy));
        self
    }

    /// Sets the style inherited by the children.
    #[must_use]
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// Number of direct children.
    #[must_use]
    pub fn len(&self) -> usize {
        self.children.len()
    }

    /// Whether the group has no children.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.children.is_empty()
    }

    /// An axis-aligned rectangle with top-left corner `(x, y)`.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, style: &Style) -> &mut Self {
        self.children.push(Node::Rect {
            x,
            y,
            w,
            h,
            rx: 0.0,
            style: style.clone(),
            transform: vec![],
        });
        self
    }

    /// A rectangle with rounded corners of radius `r`.
    pub fn rounded_rect(
        &mut self,
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        r: f64,
        style: &Style,
    ) -> &mut Self {
        self.children.push(Node::Rect {
            x,
            y,
            w,
            h,
            rx: r,
            style: style.clone(),
            transform: vec![],
        });
        self
    }

    /// A `length × width` rectangle centred on `(cx, cy)` with its length along `angle` radians
    /// (a vehicle with its heading).
    pub fn rotated_rect(
        &mut self,
        cx: f64,
        cy: f64,
        length: f64,
        width: f64,
        angle: f64,
        style: &Style,
    ) -> &mut Self {
        self.children.push(Node::Rect {
            x: -0.5 * length,
            y: -0.5 * width,
            w: length,
            h: width,
            rx: 0.0,
            style: style.clone(),
            transform: vec![Transform::Translate(cx, cy), Transform::Rotate(angle)],
        });
        self
    }

    /// A circle.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, style: &Style) -> &mut Self {
        self.children.push(Node::Circle { cx, cy, r, style: style.clone() });
        self
    }

    /// A straight segment.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, style: &Style) -> &mut Self {
        self.children.push(Node::Line { x1, y1, x2, y2, style: style.clone() });
        self
    }

    /// An open polyline through `points`.
    pub fn polyline(&mut self, points: &[(f64, f64)], style: &Style) -> &mut Self {
        self.children.push(Node::Poly {
            closed: false,
            points: points.to_vec(),
            style: style.clone(),
        });
        self
    }

    /// A closed polygon through `points` (an interval hull, a lane's outline).
    pub fn polygon(&mut self, points: &[(f64, f64)], style: &Style) -> &mut Self {
        self.children.push(Node::Poly {
            closed: true,
            points: points.to_vec(),
            style: style.clone(),
        });
        self
    }

    /// A text element.
    pub fn text(&mut self, text: Text) -> &mut Self {
        self.children.push(Node::Text(text));
        self
    }

    /// A `<title>` (a tooltip in most viewers) for this group.
    pub fn title(&mut self, title: &str) -> &mut Self {
        self.children.push(Node::Title(title.into()));
        self
    }

    /// Appends `group` and returns it, to fill it.
    pub fn group(&mut self, group: Group) -> &mut Group {
        self.children.push(Node::Group(group));
        match self.children.last_mut() {
            Some(Node::Group(g)) => g,
            // The element just pushed is that group.
            _ => unreachable!("the last child is the group just pushed"),
        }
    }

    fn write(&self, out: &mut String, depth: usize) {
        for child in &self.children {
            out.extend(std::iter::repeat_n(' ', 2 * depth));
            child.write(out, depth);
            out.push('\n');
        }
    }
}

fn write_transform(out: &mut String, transform: &[Transform]) {
    if transform.is_empty() {
        return;
    }
    out.push_str(" transform=\"");
    for (i, t) in transform.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        t.write(out);
    }
    out.push('"');
}

impl Node {
    fn write(&self, out: &mut String, depth: usize) {
        match self {
            Self::Rect { x, y, w, h, rx, style, transform } => {
                let _ = write!(
                    out,
                    "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"",
                    num(*x),
                    num(*y),
                    num(w.max(0.0)),
                    num(h.max(0.0))
                );
                if *rx > 0.0 {
                    let _ = write!(out, " rx=\"{}\"", num(*rx));
                }
                write_transform(out, transform);
                style.write_attrs(out);
                out.push_str("/>");
            }
            Self::Circle { cx, cy, r, style } => {
                let _ = write!(
                    out,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"",
                    num(*cx),
                    num(*cy),
                    num(r.max(0.0))
                );
                style.write_attrs(out);
                out.push_str("/>");
            }
            Self::Line { x1, y1, x2, y2, style } => {
                let _ = write!(
                    out,
                    "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"",
                    num(*x1),
                    num(*y1),
                    num(*x2),
                    num(*y2)
                );
                style.write_attrs(out);
                out.push_str("/>");
            }
            Self::Poly { closed, points, style } => {
                out.push_str(if *closed { "<polygon points=\"" } else { "<polyline points=\"" });
                for (i, (x, y)) in points.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    let _ = write!(out, "{},{}", num(*x), num(*y));
                }
                out.push('"');
                style.write_attrs(out);
                out.push_str("/>");
            }
            Self::Text(t) => {
                let anchor = match t.anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                let _ = write!(
                    out,
                    "<text x=\"{}\" y=\"{}\" font-family=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" fill=\"{}\"",
                    num(t.x),
                    num(t.y),
                    t.family,
                    num(t.size),
                    escape(&t.fill)
                );
                if t.bold {
                    out.push_str(" font-weight=\"bold\"");
                }
                if let Some(a) = t.rotate {
                    let _ = write!(
                        out,
                        " transform=\"rotate({} {} {})\"",
                        num(a.to_degrees()),
                        num(t.x),
                        num(t.y)
                    );
                }
                let _ = write!(out, ">{}</text>", escape(&t.content));
            }
            Self::Group(g) => {
                out.push_str("<g");
                write_transform(out, &g.transform);
                g.style.write_attrs(out);
                out.push_str(">\n");
                g.write(out, depth + 1);
                out.extend(std::iter::repeat_n(' ', 2 * depth));
                out.push_str("</g>");
            }
            Self::Title(t) => {
                let _ = write!(out, "<title>{}</title>", escape(t));
            }
        }
    }
}

/// An SVG document: a view box and a root [`Group`] (reached through `Deref`, so the shape
/// methods of [`Group`] work on it directly). `Display` writes the document.
#[derive(Clone, Debug, PartialEq)]
pub struct Svg {
    view_box: (f64, f64, f64, f64),
    size: Option<(f64, f64)>,
    root: Group,
}

impl Svg {
    /// A document whose view box has top-left corner `(x, y)` and size `width × height`.
    #[must_use]
    pub fn new(x: f64, y: f64, width: f64, height: f64) -> Self {
        Self { view_box: (x, y, width, height), size: None, root: Group::new() }
    }

    /// Sets the displayed size (the `width` and `height` attributes), in pixels.
    #[must_use]
    pub fn with_size(mut self, width: f64, height: f64) -> Self {
        self.size = Some((width, height));
        self
    }
}

impl Deref for Svg {
    type Target = Group;

    fn deref(&self) -> &Group {
        &self.root
    }
}

impl DerefMut for Svg {
    fn deref_mut(&mut self) -> &mut Group {
        &mut self.root
    }
}

impl fmt::Display for Svg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (x, y, w, h) = self.view_box;
        let mut out = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{} {} {} {}\"",
            num(x),
            num(y),
            num(w),
            num(h)
        );
        if let Some((sw, sh)) = self.size {
            let _ = write!(out, " width=\"{}\" height=\"{}\"", num(sw), num(sh));
        }
        out.push_str(">\n");
        self.root.write(&mut out, 1);
        out.push_str("</svg>\n");
        f.write_str(&out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_compact() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(-0.00001), "0");
        assert_eq!(num(1.234_567), "1.2346");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(num(-12.5), "-12.5");
    }

    #[test]
    fn elements_render() {
        let mut svg = Svg::new(0.0, 0.0, 10.0, 10.0);
        svg.polygon(
            &[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)],
            &Style::fill("#ff0000").with_opacity(0.3),
        )
        .line(0.0, 0.0, 1.0, 1.0, &Style::stroke("black", 0.1).with_dash("1 1"))
        .text(Text::new(1.0, 2.0, "a & b").bold().end().rotated(std::f64::consts::FRAC_PI_2));
        let g = svg.group(Group::new().scale(2.0, 2.0).styled(Style::fill("blue")));
        g.title("tip").circle(1.0, 1.0, 0.5, &Style::default());
        assert_eq!(g.len(), 2);
        let s = svg.to_string();
        assert!(
            s.contains("<polygon points=\"0,0 1,0 1,1\" fill=\"#ff0000\" opacity=\"0.3\"/>"),
            "{s}"
        );
        assert!(s.contains("stroke-dasharray=\"1 1\""), "{s}");
        assert!(s.contains("text-anchor=\"end\""), "{s}");
        assert!(
            s.contains("font-weight=\"bold\" transform=\"rotate(90 1 2)\">a &amp; b</text>"),
            "{s}"
        );
        assert!(
            s.contains("<g transform=\"scale(2 2)\" fill=\"blue\">\n    <title>tip</title>"),
            "{s}"
        );
        assert!(s.trim_end().ends_with("</svg>"));
    }
}
