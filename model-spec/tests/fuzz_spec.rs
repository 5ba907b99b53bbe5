//! No input may make the spec reader panic: random edits of the shipped spec
//! and random expression text must give `Ok` or a `SpecError`, never a panic,
//! and every error (and every warning of a spec that loads) must point inside
//! the text it was given.
//!
//! The number of cases follows PROPTEST_CASES (default 256 per property);
//! run a long session with e.g. `PROPTEST_CASES=100000 cargo test --release -p boxfish-model-spec --test fuzz_spec`.

use boxfish_model_spec::expr::{Context, check};
use boxfish_model_spec::{BOXFISH_SPEC, CART_ARM_SPEC, Spec};
use proptest::prelude::*;

/// Characters that matter to TOML and to expressions, plus a few others.
fn interesting_char() -> impl Strategy<Value = char> {
    prop_oneof![
        Just('"'),
        Just('='),
        Just('['),
        Just(']'),
        Just('\n'),
        Just('#'),
        Just(','),
        Just('('),
        Just(')'),
        Just('-'),
        Just('*'),
        Just('^'),
        Just('.'),
        Just('e'),
        Just('\\'),
        Just('é'),
        any::<char>(),
    ]
}

#[derive(Debug, Clone)]
enum Edit {
    Delete { at: usize, len: usize },
    Insert { at: usize, text: String },
    DuplicateLine { line: usize },
    SwapLines { a: usize, b: usize },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(at, len)| Edit::Delete { at, len }),
        (
            any::<usize>(),
            proptest::collection::vec(interesting_char(), 1..8)
        )
            .prop_map(|(at, cs)| Edit::Insert {
                at,
                text: cs.into_iter().collect()
            }),
        any::<usize>().prop_map(|line| Edit::DuplicateLine { line }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines { a, b }),
    ]
}

fn char_boundary(s: &str, at: usize) -> usize {
    let mut i = at % (s.len() + 1);
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(text: &str, e: &Edit) -> String {
    match e {
        Edit::Delete { at, len } => {
            let a = char_boundary(text, *at);
            let b = char_boundary(text, (a + len).min(text.len()));
            format!("{}{}", &text[..a], &text[b.max(a)..])
        }
        Edit::Insert { at, text: t } => {
            let a = char_boundary(text, *at);
            format!("{}{t}{}", &text[..a], &text[a..])
        }
        Edit::DuplicateLine { line } => {
            let mut lines: Vec<&str> = text.lines().collect();
            let i = line % lines.len().max(1);
            if let Some(l) = lines.get(i).copied() {
                lines.insert(i, l);
            }
            lines.join("\n")
        }
        Edit::SwapLines { a, b } => {
            let mut lines: Vec<&str> = text.lines().collect();
            let n = lines.len().max(1);
            lines.swap(a % n, b % n);
            lines.join("\n")
        }
    }
}

fn assert_error_points_inside(text: &str) {
    match Spec::parse("fuzz.toml", text) {
        Err(e) => {
            assert!(e.span().end <= text.len(), "span beyond the text: {e}");
            assert!(e.line >= 1 && e.column >= 1);
            let rendered = e.render();
            assert!(!rendered.is_empty());
        }
        Ok(spec) => {
            for w in &spec.warnings {
                let span = w.span();
                assert!(span.start <= span.end && span.end <= text.len(), "{w}");
                assert!(w.line >= 1 && w.column >= 1);
                assert!(w.render().contains(&w.field), "{w}");
            }
        }
    }
}

/// The boxfish spec with the tail's three inertias replaced by these values,
/// written in `kg m^2`.
fn with_tail_inertia(values: [f64; 3]) -> String {
    let mut text = BOXFISH_SPEC.to_string();
    for (name, v) in ["I_Tx", "I_Ty", "I_Tz"].iter().zip(values) {
        let at = text.find(&format!("name = \"{name}\"")).unwrap();
        let end = at + text[at..].find("doc =").unwrap();
        let block = format!("name = \"{name}\"\nvalue = {v:?}\nunit = \"kg m^2\"\n");
        text.replace_range(at..end, &block);
    }
    text
}

/// A positive inertia over many orders of magnitude.
fn inertia_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-12i32..6, 1.0f64..10.0).prop_map(|(e, m)| m * 10f64.powi(e)),
        Just(f64::MIN_POSITIVE),
        Just(1e300),
        Just(f64::MAX),
    ]
}

proptest! {
    #[test]
    fn edited_boxfish_spec_never_panics(edits in proptest::collection::vec(edit(), 1..4)) {
        let mut text = BOXFISH_SPEC.to_string();
        for e in &edits {
            text = apply(&text, e);
        }
        assert_error_points_inside(&text);
    }

    #[test]
    fn edited_cart_arm_spec_never_panics(edits in proptest::collection::vec(edit(), 1..4)) {
        let mut text = CART_ARM_SPEC.to_string();
        for e in &edits {
            text = apply(&text, e);
        }
        assert_error_points_inside(&text);
    }

    #[test]
    fn tail_inertia_warns_exactly_when_a_triangle_inequality_fails(
        v in proptest::array::uniform3(inertia_value()),
    ) {
        let text = with_tail_inertia(v);
        let spec = Spec::parse("fuzz.toml", &text).expect("positive inertias load");
        let tail: Vec<_> = spec.warnings.iter().filter(|w| w.field == "body[3].inertia").collect();
        // Independent of the loader: the largest moment against the others,
        // with a slack far above rounding and far below what a user writes.
        let mut s = v;
        s.sort_by(f64::total_cmp);
        let clearly_bad = s[2] > (s[0] + s[1]) * (1.0 + 1e-6);
        let clearly_good = s[2] <= s[0] + s[1];
        if clearly_bad {
            prop_assert_eq!(tail.len(), 1, "no warning for {:?}", v);
        }
        if clearly_good {
            prop_assert!(tail.is_empty(), "warning for {:?}: {}", v, tail[0]);
        }
        for w in &spec.warnings {
            prop_assert!(!w.render().is_empty());
        }
    }

    #[test]
    fn a_tail_shaped_like_a_thin_plate_never_warns(
        x in inertia_value(), z in inertia_value(),
    ) {
        // A plate in the tail's x-z plane: I_y = I_x + I_z (rounded once).
        let y = x + z;
        prop_assume!(y.is_finite());
        let spec = Spec::parse("fuzz.toml", &with_tail_inertia([x, y, z])).unwrap();
        prop_assert!(spec.warnings.iter().all(|w| w.field != "body[3].inertia"));
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}") {
        assert_error_points_inside(&text);
    }

    #[test]
    fn expression_checker_never_panics(text in proptest::collection::vec(interesting_char(), 0..60)) {
        let text: String = text.into_iter().collect();
        let vars = |n: &str| n.len() < 3;
        let ctx = Context { is_variable: &vars, functions: &[("sin", 1), ("atan2", 2)] };
        if let Err(e) = check(&text, &ctx) {
            prop_assert!(e.span.start <= e.span.end && e.span.end <= text.len(), "{e:?} for {text:?}");
        }
    }
}
