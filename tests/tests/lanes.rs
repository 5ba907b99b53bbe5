//! The generated equations of motion over `Lanes` (four runs side by side,
//! one a lane) are, lane by lane, the `f64` equations of that lane's point
//! bit for bit: for every model and its cross-check, under every
//! combination of the selectors' options, with the water's scale
//! (`added_mass`) 0 and 1 where the model has it, at random states with a
//! different point in each lane (some lanes at rest, so the guarded helpers
//! take different branches in different lanes).

use boxfish_generated::{MODEL_NAMES, new_cross_check_model, new_model};
use boxfish_model::{LANES, Lanes, Model, Point};
use boxfish_tests::Rng;

const CASES: usize = 40;

/// One lane's point.
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    ud: Vec<f64>,
    udd: Vec<f64>,
}

impl State {
    /// Angles within 1 rad, rates as in tests/tests/routes.rs; `rest`
    /// leaves every rate 0 (no flow at any point).
    fn random(rng: &mut Rng, n: usize, m: usize, rest: bool) -> State {
        let rate = |rng: &mut Rng, a: f64| if rest { 0.0 } else { rng.sym(a) };
        State {
            q: (0..n).map(|_| rng.sym(1.0)).collect(),
            qd: (0..n).map(|_| rate(rng, 1.0)).collect(),
            u: (0..m).map(|_| rng.sym(1.0)).collect(),
            ud: (0..m).map(|_| rate(rng, 4.0)).collect(),
            udd: (0..m).map(|_| rng.sym(30.0)).collect(),
        }
    }

    fn point(&self) -> Point<'_> {
        Point {
            q: &self.q,
            qd: &self.qd,
            u: &self.u,
            ud: &self.ud,
            udd: &self.udd,
        }
    }
}

/// Lane `i` of the packed values is `lanes[i]`'s entry.
fn pack(lanes: &[State], part: impl Fn(&State) -> &[f64]) -> Vec<Lanes> {
    let len = part(&lanes[0]).len();
    (0..len)
        .map(|k| Lanes::new(std::array::from_fn(|i| part(&lanes[i])[k])))
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The models to compare: each listed model and its cross-check.
fn models() -> Vec<(String, Box<dyn Model>)> {
    let mut out = Vec::new();
    for name in MODEL_NAMES {
        out.push((name.to_string(), new_model(name).expect("a listed model")));
        if let Some(c) = new_cross_check_model(name) {
            out.push((format!("{name} cross-check"), c));
        }
    }
    out
}

#[test]
fn lanes_are_the_f64_equations_bit_for_bit() {
    let (mut compared, mut scaled) = (0, 0);
    let models = models();
    for (name, model) in &models {
        let info = model.info();
        let (n, m) = (info.n(), info.m());
        let scales: Vec<Option<(usize, f64)>> = match info.parameter("added_mass") {
            Some(i) => vec![Some((i, 0.0)), Some((i, 1.0))],
            None => vec![None],
        };
        for combination in info.selector_combinations() {
            for scale in &scales {
                let mut model = model.boxed();
                for (i, &o) in combination.iter().enumerate() {
                    model.set_selector(i, o);
                }
                if let Some((i, v)) = scale {
                    model.set_parameter(*i, *v);
                }
                let what = format!("{name} {combination:?} scale {scale:?}");
                let mut rng = Rng::new(0x1a9e5 ^ (compared as u64 + 1));
                for case in 0..CASES {
                    // Every fourth case has one lane at rest.
                    let lanes: Vec<State> = (0..LANES)
                        .map(|i| State::random(&mut rng, n, m, case % 4 == 0 && i == case % LANES))
                        .collect();
                    let (q, qd, u) = (
                        pack(&lanes, |s| &s.q),
                        pack(&lanes, |s| &s.qd),
                        pack(&lanes, |s| &s.u),
                    );
                    let (ud, udd) = (pack(&lanes, |s| &s.ud), pack(&lanes, |s| &s.udd));
                    let x = Point {
                        q: &q,
                        qd: &qd,
                        u: &u,
                        ud: &ud,
                        udd: &udd,
                    };
                    let (mut mass, mut rhs) =
                        (vec![Lanes::default(); n * n], vec![Lanes::default(); n]);
                    model.equations_of_motion_lanes(&x, &mut mass, &mut rhs);
                    let single: Vec<(Vec<f64>, Vec<f64>)> = lanes
                        .iter()
                        .map(|s| {
                            let (mut mm, mut r) = (vec![0.0; n * n], vec![0.0; n]);
                            model.equations_of_motion(&s.point(), &mut mm, &mut r);
                            (mm, r)
                        })
                        .collect();
                    for (i, (mm, r)) in single.iter().enumerate() {
                        let lane_m: Vec<f64> = mass.iter().map(|v| v.lane(i)).collect();
                        let lane_r: Vec<f64> = rhs.iter().map(|v| v.lane(i)).collect();
                        assert_eq!(
                            bits(&lane_m),
                            bits(mm),
                            "{what} case {case} lane {i}: M\n lanes {lane_m:?}\n f64   {mm:?}"
                        );
                        assert_eq!(
                            bits(&lane_r),
                            bits(r),
                            "{what} case {case} lane {i}: rhs\n lanes {lane_r:?}\n f64   {r:?}"
                        );
                        assert!(
                            r.iter().all(|v| v.is_finite()),
                            "{what} case {case} lane {i}: rhs not finite"
                        );
                        // The lanes' points differ, so a lane mixed up with
                        // another would fail the comparison above.
                        for (j, (_, other)) in single.iter().enumerate() {
                            assert!(
                                j == i || bits(other) != bits(r),
                                "{what} case {case}: lanes {i} and {j} have the same rhs"
                            );
                        }
                    }
                }
                compared += 1;
                scaled += usize::from(scale.is_some());
            }
        }
    }
    eprintln!(
        "{} models, {compared} settings ({scaled} with the water's scale set)",
        models.len()
    );
    assert!(
        models.len() >= MODEL_NAMES.len() + 3,
        "only {} models and cross-checks (boxfish, carangiform and cart_arm carry one)",
        models.len()
    );
    assert!(
        scaled >= 4,
        "the water's scale was set in only {scaled} settings"
    );
}
