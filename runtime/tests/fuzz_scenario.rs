//! No scenario file and no `--set` may make the scenario reader panic:
//! random edits of a valid scenario file, arbitrary text, and arbitrary
//! NAME=VALUE pairs give `Ok` or a `ScenarioError`, never a panic.
//!
//! Cases follow PROPTEST_CASES; a long session:
//! `PROPTEST_CASES=100000 cargo test --release -p boxfish --test fuzz_scenario`.

use boxfish::robot::Robot;
use boxfish::scenario::settable_names_of;
use boxfish::{catalog, load};
use proptest::prelude::*;

const VALID: &str = r#"
base = "turning"
force_law = "quasi-steady"
description = "fuzz seed"

[solver]
duration = 3.0
rtol = 1e-6

[gait]
f = 1.5
K_T = 25
X_T = -10

[initial]
Xd0 = 0.2
psi0 = 15

[parameters]
l_T = 0.09

[[gait_change]]
t = 1.0
f = 2.0
"#;

fn edit_text() -> impl Strategy<Value = (usize, usize, String)> {
    (
        any::<usize>(),
        0usize..20,
        proptest::collection::vec(
            prop_oneof![
                Just('"'),
                Just('='),
                Just('['),
                Just(']'),
                Just('\n'),
                Just('-'),
                Just('.'),
                Just('e'),
                Just('0'),
                Just('9'),
                any::<char>()
            ],
            0..6,
        )
        .prop_map(|v| v.into_iter().collect::<String>()),
    )
}

fn boundary(s: &str, at: usize) -> usize {
    let mut i = at % (s.len() + 1);
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

proptest! {
    #[test]
    fn edited_scenario_file_never_panics(edits in proptest::collection::vec(edit_text(), 1..4)) {
        let mut text = VALID.to_string();
        for (at, del, ins) in &edits {
            let a = boundary(&text, *at);
            let b = boundary(&text, (a + del).min(text.len())).max(a);
            text = format!("{}{ins}{}", &text[..a], &text[b..]);
        }
        if let Ok(s) = load::from_toml("fuzz.toml", &text, "boxfish") {
            // Whatever was accepted must be runnable input: validated and schedulable.
            prop_assert!(s.validate("fuzz").is_ok());
            let _ = s.schedule();
        }
    }

    #[test]
    fn arbitrary_scenario_text_never_panics(text in "\\PC{0,300}") {
        let _ = load::from_toml("fuzz.toml", &text, "boxfish");
    }

    #[test]
    fn arbitrary_set_never_panics(
        name_index in any::<usize>(),
        garbage_name in "\\PC{0,12}",
        value in prop_oneof![
            "\\PC{0,12}",
            any::<f64>().prop_map(|x| x.to_string()),
            Just("NaN".to_string()),
            Just("inf".to_string()),
            Just("-0".to_string()),
        ],
        use_known in any::<bool>(),
    ) {
        let names = settable_names_of(&Robot::new(catalog::DEFAULT_ROBOT).unwrap());
        let name = if use_known { names[name_index % names.len()].to_string() } else { garbage_name };
        let mut s = catalog::default_builtin("forward").unwrap();
        if s.set(&name, &value).is_ok() {
            prop_assert!(s.validate("--set").is_ok());
            let _ = s.schedule();
        }
    }
}
