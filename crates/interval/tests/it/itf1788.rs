//! ITF1788 conformance vectors as a containment oracle.
//!
//! The vendored `.itl` files (see `tests/data/itf1788/README.md`) are parsed here: bare
//! (undecorated) test lines of the operations this crate implements, whose operands are
//! non-empty intervals, are evaluated, and our result must **contain** the expected (tightest)
//! interval. Bounds are parsed outwards: a literal lower bound denotes the largest double ≤ its
//! exact value and an upper bound the smallest double ≥ it, decided with exact big-integer
//! comparison (hex literals are usually exact; a decimal is exact iff representable).
//! Vectors our operation rejects with an error (division by an interval containing 0, `sqrt`
//! of a partly negative interval, `tan` across a pole, …) are counted as skipped with the
//! reason. Per operation we count the vectors run, check a minimum count, and report the mean
//! and maximum ulp distance of our bounds from the expected ones.

use std::cmp::Ordering;
use std::collections::BTreeMap;
use std::fmt::Write as _;

use interval::{Interval, IntervalError};

// ---------------------------------------------------------------------------------------------
// Exact rationals sign · m · 2^a · 5^b with a tiny big-unsigned integer.

/// Little-endian base-2^32 unsigned integer.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Big(Vec<u32>);

impl Big {
    fn from_u64(x: u64) -> Self {
        let mut b = Big(vec![x as u32, (x >> 32) as u32]);
        b.trim();
        b
    }

    fn trim(&mut self) {
        while self.0.last() == Some(&0) {
            self.0.pop();
        }
    }

    fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    fn mul_add_small(&mut self, m: u32, add: u32) {
        let mut carry = u64::from(add);
        for limb in &mut self.0 {
            let v = u64::from(*limb) * u64::from(m) + carry;
            *limb = v as u32;
            carry = v >> 32;
        }
        if carry > 0 {
            self.0.push(carry as u32);
        }
    }

    fn mul_pow5(&mut self, k: u32) {
        for _ in 0..k {
            self.mul_add_small(5, 0);
        }
    }

    fn shl(&mut self, k: u32) {
        if self.is_zero() {
            return;
        }
        let (words, bits) = ((k / 32) as usize, k % 32);
        if bits > 0 {
            let mut carry = 0u32;
            for limb in &mut self.0 {
                let v = (u64::from(*limb) << bits) | u64::from(carry);
                *limb = v as u32;
                carry = (v >> 32) as u32;
            }
            if carry > 0 {
                self.0.push(carry);
            }
        }
        self.0.splice(0..0, std::iter::repeat_n(0, words));
    }

    fn cmp(&self, other: &Self) -> Ordering {
        self.0.len().cmp(&other.0.len()).then_with(|| self.0.iter().rev().cmp(other.0.iter().rev()))
    }
}

/// An exact rational `(−1)^neg · m · 2^a · 5^b`.
#[derive(Clone, Debug)]
struct Exact {
    neg: bool,
    m: Big,
    a: i64,
    b: i64,
}

/// `|d|` as `(mantissa, exponent)` with `|d| = mantissa · 2^exponent`, for finite d.
fn decompose(d: f64) -> (u64, i64) {
    let bits = d.abs().to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1 << 52) - 1);
    if exp == 0 { (frac, -1074) } else { (frac | (1 << 52), exp - 1075) }
}

/// Exact comparison of a double with an exact rational.
fn cmp_double(d: f64, v: &Exact) -> Ordering {
    if d.is_infinite() {
        return if d > 0.0 { Ordering::Greater } else { Ordering::Less };
    }
    let v_zero = v.m.is_zero();
    let d_sign = if d > 0.0 {
        1
    } else if d < 0.0 {
        -1
    } else {
        0
    };
    let v_sign = if v_zero {
        0
    } else if v.neg {
        -1
    } else {
        1
    };
    if d_sign != v_sign || d_sign == 0 {
        return d_sign.cmp(&v_sign);
    }
    let (dm, de) = decompose(d);
    let s2 = 0.max(-de).max(-v.a);
    let s5 = 0.max(-v.b);
    let mut l = Big::from_u64(dm);
    l.shl((de + s2) as u32);
    l.mul_pow5(s5 as u32);
    let mut r = v.m.clone();
    r.shl((v.a + s2) as u32);
    r.mul_pow5((v.b + s5) as u32);
    let mag = l.cmp(&r);
    if d_sign > 0 { mag } else { mag.reverse() }
}

/// The largest double ≤ v and the smallest double ≥ v, starting from an approximation.
fn directed(v: &Exact, approx: f64) -> (f64, f64) {
    let mut down = approx;
    while cmp_double(down, v) == Ordering::Greater {
        down = down.next_down();
    }
    while cmp_double(down.next_up(), v) != Ordering::Greater {
        down = down.next_up();
    }
    let up = if cmp_double(down, v) == Ordering::Equal { down } else { down.next_up() };
    (down, up)
}

/// Parses one ITL number into (round-down, round-up) doubles.
fn parse_number(s: &str) -> Option<(f64, f64)> {
    let s = s.trim();
    let (neg, body) = match s.as_bytes().first()? {
        b'-' => (true, &s[1..]),
        b'+' => (false, &s[1..]),
        _ => (false, s),
    };
    let lower = body.to_ascii_lowercase();
    if lower == "infinity" || lower == "inf" {
        let x = if neg { f64::NEG_INFINITY } else { f64::INFINITY };
        return Some((x, x));
    }
    let (exact, approx) = if let Some(hex) = lower.strip_prefix("0x") {
        let (mant, exp) = hex.split_once('p')?;
        let exp: i64 = exp.parse().ok()?;
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let mut m = Big(Vec::new());
        let mut approx = 0.0f64;
        for c in int.chars().chain(frac.chars()) {
            let d = c.to_digit(16)?;
            m.mul_add_small(16, d);
            approx = approx * 16.0 + f64::from(d);
        }
        m.trim();
        let e2 = exp - 4 * frac.len() as i64;
        let approx = approx
            * 2f64.powi(e2.clamp(-1000, 1000) as i32)
            * 2f64.powi((e2 - e2.clamp(-1000, 1000)) as i32);
        (Exact { neg, m, a: e2, b: 0 }, if neg { -approx } else { approx })
    } else {
        let (mant, exp) = match lower.split_once('e') {
            Some((m, e)) => (m, e.parse::<i64>().ok()?),
            None => (lower.as_str(), 0),
        };
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let mut m = Big(Vec::new());
        for c in int.chars().chain(frac.chars()) {
            m.mul_add_small(10, c.to_digit(10)?);
        }
        m.trim();
        let e10 = exp - frac.len() as i64;
        (Exact { neg, m, a: e10, b: e10 }, s.parse::<f64>().ok()?)
    };
    Some(directed(&exact, approx))
}

// ---------------------------------------------------------------------------------------------
// ITL statements.

#[derive(Clone, Copy, Debug)]
enum Lit {
    Empty,
    Bare(Interval),
}

/// Parses `[a, b]`, `[empty]`, `[entire]`; `None` for anything else (decorated, `nai`, numbers).
fn parse_interval(tok: &str) -> Option<Lit> {
    let inner = tok.strip_prefix('[')?.strip_suffix(']')?.trim();
    match inner {
        "empty" => return Some(Lit::Empty),
        "entire" => return Some(Lit::Bare(Interval::ENTIRE)),
        "nai" => return None,
        _ => {}
    }
    let (a, b) = inner.split_once(',').unwrap_or((inner, inner));
    let (lo, _) = parse_number(a)?;
    let (_, hi) = parse_number(b)?;
    Some(Lit::Bare(Interval::new(lo, hi).expect("ITL literal is a valid interval")))
}

/// Splits `op [..] [..]` into the operation and its bracketed tokens (a token followed by `_xx`
/// is decorated and rejected).
fn split_tokens(s: &str) -> Option<(String, Vec<String>)> {
    let s = s.trim();
    let (op, rest) = s.split_once(char::is_whitespace).unwrap_or((s, ""));
    let mut toks = Vec::new();
    let mut rest = rest.trim();
    while !rest.is_empty() {
        if !rest.starts_with('[') {
            return None; // a non-interval operand
        }
        let end = rest.find(']')?;
        toks.push(rest[..=end].to_string());
        rest = &rest[end + 1..];
        if rest.starts_with('_') {
            return None; // decorated
        }
        rest = rest.trim_start();
    }
    Some((op.to_string(), toks))
}

fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("/*") {
            rest = r.find("*/").map_or("", |i| &r[i + 2..]);
        } else if let Some(r) = rest.strip_prefix("//") {
            rest = r.find('\n').map_or("", |i| &r[i..]);
        } else {
            let c = rest.chars().next().expect("non-empty");
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// One statement `op args = expected` of a test case.
struct Vector {
    file: &'static str,
    line: String,
    op: String,
    args: Vec<Lit>,
    expected: Lit,
}

fn parse_file(file: &'static str, text: &str, out: &mut Vec<Vector>) {
    let text = strip_comments(text);
    let mut rest = text.as_str();
    while let Some(start) = rest.find("testcase") {
        let body_start = rest[start..].find('{').expect("testcase has a body") + start + 1;
        let body_end = rest[body_start..].find('}').expect("testcase is closed") + body_start;
        for stmt in rest[body_start..body_end].split(';') {
            let stmt = stmt.trim();
            if stmt.is_empty() || stmt.contains("signal") || stmt.contains("<=") {
                continue;
            }
            let Some((lhs, rhs)) = stmt.split_once('=') else { continue };
            let Some((op, toks)) = split_tokens(lhs) else { continue };
            let rhs = rhs.trim();
            if rhs.contains(']') && rhs[rhs.rfind(']').expect("has ]") + 1..].starts_with('_') {
                continue;
            }
            let Some(expected) = parse_interval(rhs) else { continue };
            let Some(args) = toks.iter().map(|t| parse_interval(t)).collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            out.push(Vector { file, line: stmt.to_string(), op, args, expected });
        }
        rest = &rest[body_end..];
    }
}

// ---------------------------------------------------------------------------------------------
// Evaluation.

/// Our result: an interval, the empty set, or an error.
enum Ours {
    Value(Interval),
    Empty,
    Error(IntervalError),
}

fn from_result(r: Result<Interval, IntervalError>) -> Ours {
    r.map_or_else(Ours::Error, Ours::Value)
}

fn eval(op: &str, args: &[Interval]) -> Option<Ours> {
    Some(match (op, args) {
        ("neg", [a]) => Ours::Value(-*a),
        ("sqr", [a]) => Ours::Value(a.sqr()),
        ("sqrt", [a]) => from_result(a.sqrt()),
        ("recip", [a]) => from_result(a.recip()),
        ("abs", [a]) => Ours::Value(a.abs()),
        ("sin", [a]) => Ours::Value(a.sin()),
        ("cos", [a]) => Ours::Value(a.cos()),
        ("tan", [a]) => from_result(a.tan()),
        ("atan", [a]) => Ours::Value(a.atan()),
        ("asin", [a]) => from_result(a.asin()),
        ("acos", [a]) => from_result(a.acos()),
        ("exp", [a]) => Ours::Value(a.exp()),
        ("add", [a, b]) => Ours::Value(*a + *b),
        ("sub", [a, b]) => Ours::Value(*a - *b),
        ("mul", [a, b]) => Ours::Value(*a * *b),
        ("div", [a, b]) => from_result(*a / *b),
        ("min", [a, b]) => Ours::Value(a.min(*b)),
        ("max", [a, b]) => Ours::Value(a.max(*b)),
        ("convexHull", [a, b]) => Ours::Value(a.hull(*b)),
        ("intersection", [a, b]) => a.intersect(*b).map_or(Ours::Empty, Ours::Value),
        _ => return None,
    })
}

/// Distance in floating-point numbers between two doubles (`-0` and `+0` coincide).
fn ulps(a: f64, b: f64) -> u64 {
    let key = |x: f64| {
        let i = x.to_bits() as i64;
        if i < 0 { i64::MIN.wrapping_sub(i) } else { i }
    };
    key(a).abs_diff(key(b))
}

#[derive(Default)]
struct Stats {
    run: usize,
    exact: usize,
    ulp_sum: f64,
    ulp_max: u64,
    ulps: Vec<u64>,
    skipped: BTreeMap<String, usize>,
}

const FILES: [(&str, &str); 5] = [
    ("libieeep1788_elem.itl", include_str!("../data/itf1788/libieeep1788_elem.itl")),
    ("libieeep1788_set.itl", include_str!("../data/itf1788/libieeep1788_set.itl")),
    ("mpfi.itl", include_str!("../data/itf1788/mpfi.itl")),
    ("fi_lib.itl", include_str!("../data/itf1788/fi_lib.itl")),
    ("c-xsc.itl", include_str!("../data/itf1788/c-xsc.itl")),
];

/// Minimum number of vectors that must run per operation: the observed counts (the data are
/// fixed, so a lower count means the parser or an operation regressed).
const MIN_RUN: [(&str, usize); 20] = [
    ("add", 98),
    ("sub", 130),
    ("mul", 263),
    ("div", 173),
    ("recip", 9),
    ("sqr", 55),
    ("sqrt", 46),
    ("neg", 19),
    ("sin", 209),
    ("cos", 127),
    ("tan", 75),
    ("atan", 58),
    ("asin", 46),
    ("acos", 46),
    ("exp", 56),
    ("abs", 23),
    ("min", 11),
    ("max", 11),
    ("convexHull", 44),
    ("intersection", 35),
];

#[test]
fn itf1788_vectors_are_contained() {
    let mut vectors = Vec::new();
    for (name, text) in FILES {
        parse_file(name, text, &mut vectors);
    }
    let mut stats: BTreeMap<&str, Stats> =
        MIN_RUN.iter().map(|&(op, _)| (op, Stats::default())).collect();
    let mut failures = Vec::new();
    for v in &vectors {
        let Some(st) = stats.get_mut(v.op.as_str()) else { continue };
        let args: Option<Vec<Interval>> = v
            .args
            .iter()
            .map(|a| match a {
                Lit::Bare(x) => Some(*x),
                Lit::Empty => None,
            })
            .collect();
        let Some(args) = args else {
            *st.skipped.entry("empty operand (not representable)".into()).or_default() += 1;
            continue;
        };
        let ours = eval(&v.op, &args).expect("every listed operation is evaluated");
        match (ours, v.expected) {
            (Ours::Error(e), expected) => {
                let what = match expected {
                    Lit::Empty => "expected empty".to_string(),
                    Lit::Bare(x) if x == Interval::ENTIRE => "expected entire".to_string(),
                    Lit::Bare(_) => "expected a partial result".to_string(),
                };
                let kind = format!("{e:?}");
                let kind = kind.split([' ', '{']).next().unwrap_or_default().to_string();
                *st.skipped.entry(format!("{kind}; ITF {what}")).or_default() += 1;
            }
            (Ours::Empty, Lit::Empty) => {
                st.run += 1;
                st.exact += 1;
                st.ulps.push(0);
            }
            (Ours::Empty, Lit::Bare(x)) => {
                failures.push(format!("{}: {}: ours empty, expected {x}", v.file, v.line));
            }
            (Ours::Value(r), Lit::Empty) => {
                failures.push(format!("{}: {}: ours {r}, expected empty", v.file, v.line));
            }
            (Ours::Value(r), Lit::Bare(x)) => {
                st.run += 1;
                if !r.contains_interval(x) {
                    failures.push(format!(
                        "{}: {}: ours {r:?} does not contain expected {x:?}",
                        v.file, v.line
                    ));
                }
                let d = ulps(r.lo(), x.lo()) + ulps(r.hi(), x.hi());
                if d == 0 {
                    st.exact += 1;
                }
                st.ulps.push(d);
            }
        }
    }
    let mut report =
        String::from("ITF1788 containment (ulp distance = |lo - lo*| + |hi - hi*| in ulps)\n");
    let _ = writeln!(
        report,
        "{:<13} {:>5} {:>5} {:>8} {:>7} {:>22}  skipped",
        "op", "run", "exact", "mean", "median", "max"
    );
    for (op, st) in &mut stats {
        st.ulps.sort_unstable();
        #[allow(clippy::cast_precision_loss)]
        let mean = if st.run == 0 {
            0.0
        } else {
            st.ulps.iter().map(|&u| u as f64).sum::<f64>() / st.run as f64
        };
        st.ulp_sum = mean;
        st.ulp_max = st.ulps.last().copied().unwrap_or(0);
        let median = st.ulps.get(st.ulps.len() / 2).copied().unwrap_or(0);
        let skipped: Vec<String> = st.skipped.iter().map(|(k, n)| format!("{n}× {k}")).collect();
        let _ = writeln!(
            report,
            "{op:<13} {:>5} {:>5} {mean:>8.3e} {median:>7} {:>22}  {}",
            st.run,
            st.exact,
            st.ulp_max,
            skipped.join(", ")
        );
    }
    println!("{report}");
    assert!(
        failures.is_empty(),
        "{} containment failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    for (op, min) in MIN_RUN {
        let run = stats[op].run;
        assert!(run >= min, "only {run} ITF1788 vectors ran for {op}, expected at least {min}");
    }
}

/// Runs `op` (a deliberately non-rigorous variant) over the vectors of `name` and counts the
/// vectors whose expected result it fails to contain.
fn failures_of(name: &str, op: impl Fn(&[Interval]) -> Option<Interval>) -> (usize, usize) {
    let mut vectors = Vec::new();
    for (file, text) in FILES {
        parse_file(file, text, &mut vectors);
    }
    let (mut run, mut failed) = (0, 0);
    for v in vectors.iter().filter(|v| v.op == name) {
        let (Some(args), Lit::Bare(x)) = (
            v.args
                .iter()
                .map(|a| if let Lit::Bare(x) = a { Some(*x) } else { None })
                .collect::<Option<Vec<_>>>(),
            v.expected,
        ) else {
            continue;
        };
        if let Some(r) = op(&args) {
            run += 1;
            failed += usize::from(!r.contains_interval(x));
        }
    }
    (run, failed)
}

#[test]
fn the_oracle_rejects_unrounded_and_paper_rules() {
    // Round-to-nearest addition without widening is not an enclosure.
    let (run, failed) = failures_of("add", |a| match a {
        [x, y] => Interval::new(x.lo() + y.lo(), x.hi() + y.hi()).ok(),
        _ => None,
    });
    assert!(run > 50 && failed > 0, "RN add: {failed}/{run}");
    // The paper's cos rule (extrema only at 0 and π), even widened by one ulp, misses −π, 2π, ….
    let paper_cos = |x: Interval| {
        let (c1, c2) = (x.lo().cos(), x.hi().cos());
        let lo = if x.contains(std::f64::consts::PI) { -1.0 } else { c1.min(c2).next_down() };
        let hi = if x.contains(0.0) { 1.0 } else { c1.max(c2).next_up() };
        Interval::new(lo.max(-1.0), hi.min(1.0)).ok()
    };
    let (run, failed) =
        failures_of("cos", |a| a.first().filter(|x| x.is_bounded()).and_then(|&x| paper_cos(x)));
    assert!(run > 100 && failed >= 20, "paper cos: {failed}/{run}");
}

#[test]
fn literals_are_parsed_outwards() {
    let (d, u) = parse_number("0.1").expect("parses");
    assert_eq!(u, d.next_up());
    assert!(d < 0.1 || u > 0.1);
    assert_eq!(parse_number("-0.5"), Some((-0.5, -0.5)));
    assert_eq!(parse_number("0X1.0000000000001P+0"), Some((1.0f64.next_up(), 1.0f64.next_up())));
    assert_eq!(
        parse_number("0XF.FFFFFFFFFFFF8P-4"),
        Some((1.0f64.next_down(), 1.0f64.next_down()))
    );
    assert_eq!(parse_number("0x1p-1074"), Some((f64::from_bits(1), f64::from_bits(1))));
    assert_eq!(parse_number("-infinity"), Some((f64::NEG_INFINITY, f64::NEG_INFINITY)));
    // 3e300 is not a double: the two directed roundings are adjacent and bracket it.
    let (d, u) = parse_number("3e300").expect("parses");
    assert_eq!(u, d.next_up());
    assert!(d <= 3e300 && 3e300 <= u);
    // Exactly representable decimals parse to a point.
    let (d, u) = parse_number("8.0e-1").expect("parses");
    assert_eq!((Some((d, u)), u), (parse_number("0.8"), d.next_up()));
    assert_eq!(parse_number("1.5e3"), Some((1500.0, 1500.0)));
}
