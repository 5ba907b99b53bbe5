//! The settable names: one vocabulary for scenario files, `--set`, the
//! sweep's grid axes, the optimiser's `--vary`, the CLI's help and the
//! Python package's `model_info`. Each name resolves to a [`Name`], which
//! knows its unit, its description, its domain, how to read its value from
//! a scenario and how to set it; nothing else lists or interprets them.
//!
//! The names of a robot follow from its `ModelInfo`: the gait (`f`, and per
//! input `f_I`, `K_I`, `X_I`, `lag_I` with the inputs' short names), the
//! initial state (`NAME0` of every coordinate and rate), the solver
//! settings, the CPG gains, the force-law selectors (and `force_law` for
//! the first), `preset`, and every model parameter by its spec name.
//!
//! Units at this interface: angles in degrees, angular rates in deg/s,
//! frequencies in Hz, everything else SI.

use boxfish_model::ModelInfo;
use boxfish_sim::cpg::{Gains, Gait};
use boxfish_sim::robot::Robot;
use boxfish_sim::solver::Solver;

use super::Scenario;

/// A solver setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    Duration,
    Rtol,
    Atol,
    OutputInterval,
}

/// A gain of the pattern generator (eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    Gamma,
    Eta,
    Mu,
}

/// One field of one input's oscillator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GaitField {
    Frequency,
    Amplitude,
    Offset,
    Lag,
}

/// A settable name, resolved against a robot (indices into its
/// `ModelInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Name {
    Setting(Setting),
    /// The solver's method (a word: `dopri5`, `dop853`).
    Method,
    Gain(Gain),
    /// `f`: every oscillator's frequency at once.
    EveryFrequency,
    /// `f_I`, `K_I`, `X_I`, `lag_I` of input `I`.
    Gait(GaitField, usize),
    /// `NAME0`: coordinate `i < n`, or rate `i - n`.
    Initial(usize),
    /// A force-law selector; `alias` for the name `force_law` of the first.
    Selector {
        index: usize,
        alias: bool,
    },
    /// `preset`: one of the spec's named sets of parameters and laws.
    Preset,
    /// A model parameter, SI, by its spec name.
    Parameter(usize),
}

/// The values a name accepts.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// Any finite number.
    Real,
    /// A finite number above 0.
    Positive,
    /// A number strictly between 0 and 1.
    Fraction,
    /// A finite number in `[low, high]` (either end may be infinite), with
    /// the lower end excluded when `open_low`.
    Interval { low: f64, high: f64, open_low: bool },
    /// One of these words.
    Choice(Vec<&'static str>),
}

impl Domain {
    /// Whether `x` is in the domain (numeric domains only).
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Domain::Real => true,
                Domain::Positive => x > 0.0,
                Domain::Fraction => x > 0.0 && x < 1.0,
                Domain::Interval {
                    low,
                    high,
                    open_low,
                } => (if *open_low { x > *low } else { x >= *low }) && x <= *high,
                Domain::Choice(_) => false,
            }
    }

    /// The domain in words, for messages and help (`positive`,
    /// `in (0, 1)`, `one of paper, quasi-steady`).
    pub fn describe(&self) -> String {
        match self {
            Domain::Real => "a finite number".into(),
            Domain::Positive => "positive".into(),
            Domain::Fraction => "positive and below 1".into(),
            Domain::Interval {
                low,
                high,
                open_low,
            } => format!("in {}{}, {}]", if *open_low { '(' } else { '[' }, low, high),
            Domain::Choice(words) => format!("one of {}", words.join(", ")),
        }
    }
}

/// The historical name of a robot's first selector (the boxfish's fin law).
pub const FIRST_SELECTOR_ALIAS: &str = "force_law";
/// The name that applies one of the robot's presets.
pub const PRESET: &str = "preset";
/// The name of the solver's method.
pub const METHOD: &str = "method";

const SETTINGS: [(Setting, &str); 4] = [
    (Setting::Duration, "duration"),
    (Setting::Rtol, "rtol"),
    (Setting::Atol, "atol"),
    (Setting::OutputInterval, "output_interval"),
];
const GAINS: [(Gain, &str); 3] = [(Gain::Gamma, "gamma"), (Gain::Eta, "eta"), (Gain::Mu, "mu")];
const GAIT_FIELDS: [(GaitField, &str); 4] = [
    (GaitField::Frequency, "f"),
    (GaitField::Amplitude, "K"),
    (GaitField::Offset, "X"),
    (GaitField::Lag, "lag"),
];

/// The short name of each input in the gait vocabulary: the input names
/// without the prefix they all share up to an `_` (`theta_L` -> `L`,
/// `theta_2` -> `2`), or the whole name when there is none.
pub fn input_short_names(robot: &Robot) -> Vec<String> {
    short_names(robot.info())
}

fn short_names(info: &ModelInfo) -> Vec<String> {
    let inputs = info.inputs;
    let prefix = match inputs.first().and_then(|i| i.rfind('_')) {
        Some(at) if inputs.len() > 1 => {
            let p = &inputs[0][..=at];
            if inputs.iter().all(|i| i.starts_with(p) && i.len() > p.len()) {
                p.len()
            } else {
                0
            }
        }
        _ => 0,
    };
    inputs.iter().map(|i| i[prefix..].to_string()).collect()
}

/// Every name of a robot, in the order help lists them: gait, initial
/// state, solver, CPG gains, `force_law`, `preset`, selectors, parameters.
pub fn names(robot: &Robot) -> Vec<Name> {
    let info = robot.info();
    let mut v = gait(info);
    v.extend((0..2 * info.n()).map(Name::Initial));
    v.extend(SETTINGS.iter().map(|(s, _)| Name::Setting(*s)));
    v.push(Name::Method);
    v.extend(GAINS.iter().map(|(g, _)| Name::Gain(*g)));
    if !info.selectors.is_empty() {
        v.push(Name::Selector {
            index: 0,
            alias: true,
        });
    }
    if !info.presets.is_empty() {
        v.push(Name::Preset);
    }
    v.extend((0..info.selectors.len()).map(|index| Name::Selector {
        index,
        alias: false,
    }));
    v.extend((0..info.parameters.len()).map(Name::Parameter));
    v
}

/// The gait's names: `f`, then per field and input `f_I`, `K_I`, `X_I`,
/// `lag_I`.
fn gait(info: &ModelInfo) -> Vec<Name> {
    let mut v = vec![Name::EveryFrequency];
    for (field, _) in GAIT_FIELDS {
        v.extend((0..info.m()).map(|i| Name::Gait(field, i)));
    }
    v
}

/// `names` spelled, the inputs' short names worked out once.
fn spell_all(info: &ModelInfo, names: &[Name]) -> Vec<String> {
    let short = short_names(info);
    names.iter().map(|n| n.spell(info, &short)).collect()
}

/// Every settable name of a robot, spelled (for messages and completion).
pub fn settable_names_of(robot: &Robot) -> Vec<String> {
    spell_all(robot.info(), &names(robot))
}

/// The gait names of a robot, spelled: what a `[[gait_change]]` may set.
pub fn gait_names(robot: &Robot) -> Vec<String> {
    spell_all(robot.info(), &gait(robot.info()))
}

/// The name `text` of a robot, or an error with the nearest name.
pub fn resolve(robot: &Robot, text: &str) -> Result<Name, String> {
    let all = names(robot);
    let known = spell_all(robot.info(), &all);
    known
        .iter()
        .position(|n| n == text)
        .map(|i| all[i])
        .ok_or_else(|| {
            let hint = match boxfish_model_spec::nearest(text, known.iter().map(String::as_str)) {
                Some(n) => format!("did you mean `{n}`?"),
                None => "valid names are the CPG parameters, initial state, solver settings, the force-law selectors and the model parameters; see `boxfish simulate --help`".into(),
            };
            format!("unknown name `{text}`; {hint}")
        })
}

/// What a name is set to: a number (in the interface's units) or a word.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Number(f64),
    Word(String),
}

impl Name {
    /// How the name is written.
    pub fn spelling(&self, robot: &Robot) -> String {
        self.spell(robot.info(), &short_names(robot.info()))
    }

    /// How the name is written, with the inputs' `short` names.
    fn spell(&self, info: &ModelInfo, short: &[String]) -> String {
        match *self {
            Name::Setting(s) => word(&SETTINGS, s).into(),
            Name::Method => METHOD.into(),
            Name::Gain(g) => word(&GAINS, g).into(),
            Name::EveryFrequency => "f".into(),
            Name::Gait(field, i) => format!("{}_{}", word(&GAIT_FIELDS, field), short[i]),
            Name::Initial(i) => {
                let n = info.n();
                let base = if i < n {
                    info.coordinates[i]
                } else {
                    info.rates[i - n]
                };
                format!("{base}0")
            }
            Name::Selector { alias: true, .. } => FIRST_SELECTOR_ALIAS.into(),
            Name::Selector { index, .. } => info.selectors[index].name.into(),
            Name::Preset => PRESET.into(),
            Name::Parameter(i) => info.parameters[i].name.into(),
        }
    }

    /// Whether the name takes a word (a law or preset name), not a number.
    pub fn takes_word(&self) -> bool {
        matches!(self, Name::Selector { .. } | Name::Preset | Name::Method)
    }

    /// Whether the name is part of the gait (what a gait change may set).
    pub fn is_gait(&self) -> bool {
        matches!(self, Name::EveryFrequency | Name::Gait(..))
    }

    /// The unit at this interface.
    pub fn unit(&self, robot: &Robot) -> String {
        let info = robot.info();
        match *self {
            Name::Setting(Setting::Rtol | Setting::Atol) => "1".into(),
            Name::Setting(_) => "s".into(),
            Name::Gain(_) => "1/s".into(),
            Name::EveryFrequency | Name::Gait(GaitField::Frequency, _) => "Hz".into(),
            Name::Gait(..) => "deg".into(),
            Name::Initial(i) => {
                let n = info.n();
                let unit = if in_degrees(info, i) {
                    "deg"
                } else {
                    info.coordinate_units[i % n]
                };
                if i < n {
                    unit.to_string()
                } else {
                    format!("{unit}/s")
                }
            }
            Name::Selector { .. } | Name::Preset | Name::Method => String::new(),
            Name::Parameter(i) => info.parameters[i].unit.into(),
        }
    }

    /// One line on what the name sets.
    pub fn describe(&self, robot: &Robot) -> String {
        let info = robot.info();
        match *self {
            Name::Setting(Setting::Duration) => "simulated time".into(),
            Name::Setting(Setting::Rtol) => "relative tolerance of the solver".into(),
            Name::Method => format!(
                "the solver: {} (docs/performance.md compares them)",
                Solver::ALL
                    .map(|m| format!("{} ({})", m.name(), m.describe()))
                    .join(", ")
            ),
            Name::Setting(Setting::Atol) => "absolute tolerance of the solver".into(),
            Name::Setting(Setting::OutputInterval) => "spacing of the output samples".into(),
            Name::Gain(Gain::Gamma) => "CPG amplitude filter gain".into(),
            Name::Gain(Gain::Eta) => "CPG offset filter gain".into(),
            Name::Gain(Gain::Mu) => "CPG phase coupling between every pair of oscillators".into(),
            Name::EveryFrequency => "frequency of every oscillator".into(),
            Name::Gait(field, i) => {
                let u = info.inputs[i];
                match field {
                    GaitField::Frequency => format!("frequency of the oscillator of {u}"),
                    GaitField::Amplitude => format!("amplitude of {u}"),
                    GaitField::Offset => format!("offset of {u}"),
                    GaitField::Lag => format!("phase lag of {u} (phi_ij = lag_i - lag_j)"),
                }
            }
            Name::Initial(i) => {
                let n = info.n();
                if i < n {
                    format!("initial {}", info.coordinates[i])
                } else {
                    format!("initial rate of {}", info.coordinates[i - n])
                }
            }
            Name::Selector { index, alias } => {
                let sel = &info.selectors[index];
                if alias {
                    format!("the same as `{}`: {}", sel.name, sel.doc)
                } else {
                    sel.doc.into()
                }
            }
            Name::Preset => "a named set of model parameters and laws (as --preset)".into(),
            Name::Parameter(i) => info.parameters[i].doc.into(),
        }
    }

    /// The line `--help` and `model_info` give the name: what it sets, its
    /// unit, its domain, and a parameter's default.
    pub fn help(&self, robot: &Robot) -> String {
        let mut s = self.describe(robot);
        let unit = self.unit(robot);
        if !unit.is_empty() {
            s.push_str(&format!(" [{unit}]"));
        }
        s.push_str(&format!("; {}", self.domain(robot).describe()));
        if let Name::Parameter(i) = *self {
            s.push_str(&format!(
                ", default {}",
                short(robot.info().parameters[i].default)
            ));
        }
        s
    }

    /// The message for a value `v` outside the name's domain: the name,
    /// what it sets, its unit and its domain.
    pub fn outside_domain(&self, robot: &Robot, v: f64) -> String {
        let unit = self.unit(robot);
        let unit = if unit.is_empty() {
            unit
        } else {
            format!(", {unit}")
        };
        format!(
            "`{}` ({}{unit}) must be {}, found {v}",
            self.spelling(robot),
            self.describe(robot),
            self.domain(robot).describe()
        )
    }

    /// The values the name accepts.
    pub fn domain(&self, robot: &Robot) -> Domain {
        let info = robot.info();
        match *self {
            Name::Setting(Setting::Rtol) => Domain::Fraction,
            Name::Setting(_) | Name::Gain(Gain::Gamma | Gain::Eta) => Domain::Positive,
            Name::EveryFrequency | Name::Gait(GaitField::Frequency, _) => Domain::Positive,
            Name::Gain(Gain::Mu) | Name::Gait(..) | Name::Initial(_) => Domain::Real,
            Name::Selector { index, .. } => Domain::Choice(info.selectors[index].options.to_vec()),
            Name::Preset => Domain::Choice(info.presets.iter().map(|p| p.name).collect()),
            Name::Method => Domain::Choice(Solver::ALL.map(Solver::name).to_vec()),
            Name::Parameter(i) => parameter_domain(&info.parameters[i]),
        }
    }

    /// The name's value in a scenario (`None` for `preset` when none was
    /// applied, and for `f` when the inputs' frequencies differ).
    pub fn value(&self, sc: &Scenario) -> Option<Value> {
        let info = sc.model.info();
        let st = &sc.settings;
        let number = |x: f64| Some(Value::Number(x));
        match *self {
            Name::Setting(Setting::Duration) => number(st.duration),
            Name::Setting(Setting::Rtol) => number(st.rtol),
            Name::Setting(Setting::Atol) => number(st.atol),
            Name::Setting(Setting::OutputInterval) => number(st.output_interval),
            Name::Gain(Gain::Gamma) => number(sc.model.gains.gamma),
            Name::Gain(Gain::Eta) => number(sc.model.gains.eta),
            Name::Gain(Gain::Mu) => number(coupling(&sc.model.gains)),
            Name::EveryFrequency => {
                let f = sc.gait.f.first().copied()?;
                sc.gait
                    .f
                    .iter()
                    .all(|x| *x == f)
                    .then_some(Value::Number(f))
            }
            Name::Gait(field, i) => number(gait_value(&sc.gait, field, i)),
            Name::Initial(i) => {
                let n = info.n();
                let v = if i < n {
                    sc.initial.q[i]
                } else {
                    sc.initial.qd[i - n]
                };
                number(if in_degrees(info, i) {
                    v.to_degrees()
                } else {
                    v
                })
            }
            Name::Selector { index, .. } => Some(Value::Word(
                info.selectors[index].options[sc.model.equations.selector(index)].into(),
            )),
            Name::Preset => sc.preset.clone().map(Value::Word),
            Name::Method => Some(Value::Word(st.solver.name().into())),
            Name::Parameter(i) => number(sc.model.equations.parameter(i)),
        }
    }

    /// Set the name in a scenario from its text (`--set NAME=TEXT`). Only
    /// the syntax and the words are checked here; numeric domains are
    /// checked by [`Scenario::validate`] on the whole scenario.
    pub fn set(&self, sc: &mut Scenario, text: &str) -> Result<(), String> {
        if self.takes_word() {
            let word = text.trim().trim_matches('"');
            return match *self {
                Name::Preset => sc.apply_preset(word),
                Name::Method => {
                    sc.settings.solver = Solver::from_name(word).ok_or_else(|| {
                        format!(
                            "unknown method `{word}`; expected one of {}",
                            Solver::ALL.map(Solver::name).join(", ")
                        )
                    })?;
                    Ok(())
                }
                Name::Selector { index, .. } => {
                    let sel = &sc.model.info().selectors[index];
                    sc.model.set_selector(sel.name, word).map_err(|_| {
                        format!(
                            "unknown force law `{word}`; expected one of {}",
                            sel.options.join(", ")
                        )
                    })
                }
                _ => unreachable!("only selectors and presets take words"),
            };
        }
        let x: f64 = text.trim().parse().map_err(|_| {
            format!(
                "`{}` needs a number, found `{text}`",
                self.spelling(&sc.model)
            )
        })?;
        if !x.is_finite() {
            return Err(format!(
                "`{}` must be a finite number, found `{text}`",
                self.spelling(&sc.model)
            ));
        }
        let info = sc.model.info();
        match *self {
            Name::Setting(Setting::Duration) => sc.settings.duration = x,
            Name::Setting(Setting::Rtol) => sc.settings.rtol = x,
            Name::Setting(Setting::Atol) => sc.settings.atol = x,
            Name::Setting(Setting::OutputInterval) => sc.settings.output_interval = x,
            Name::Gain(Gain::Gamma) => sc.model.gains.gamma = x,
            Name::Gain(Gain::Eta) => sc.model.gains.eta = x,
            Name::Gain(Gain::Mu) => sc.model.gains.mu = Gains::with_coupling(info.m(), x).mu,
            Name::EveryFrequency | Name::Gait(..) => self.set_gait(&mut sc.gait, x),
            Name::Initial(i) => {
                let n = info.n();
                let v = if in_degrees(info, i) {
                    x.to_radians()
                } else {
                    x
                };
                if i < n {
                    sc.initial.q[i] = v;
                } else {
                    sc.initial.qd[i - n] = v;
                }
            }
            Name::Parameter(i) => sc.model.equations.set_parameter(i, x),
            Name::Selector { .. } | Name::Preset | Name::Method => {
                unreachable!("words are set above")
            }
        }
        Ok(())
    }

    /// Set a gait name in `g` (Hz, degrees); other names leave it alone.
    pub fn set_gait(&self, g: &mut Gait, x: f64) {
        match *self {
            Name::EveryFrequency => g.f = vec![x; g.len()],
            Name::Gait(GaitField::Frequency, i) => g.f[i] = x,
            Name::Gait(GaitField::Amplitude, i) => g.amplitude[i] = x.to_radians(),
            Name::Gait(GaitField::Offset, i) => g.offset[i] = x.to_radians(),
            Name::Gait(GaitField::Lag, i) => g.lag[i] = x.to_radians(),
            _ => {}
        }
    }
}

/// Whether initial-state entry `i` (coordinate `i < n`, else rate `i - n`)
/// is an angle or angular rate, which this interface takes in degrees.
fn in_degrees(info: &ModelInfo, i: usize) -> bool {
    info.coordinate_units[i % info.n()] == "rad"
}

/// A gait field of input `i` in the interface's units (Hz, degrees).
pub fn gait_value(g: &Gait, field: GaitField, i: usize) -> f64 {
    match field {
        GaitField::Frequency => g.f[i],
        GaitField::Amplitude => g.amplitude[i].to_degrees(),
        GaitField::Offset => g.offset[i].to_degrees(),
        GaitField::Lag => g.lag[i].to_degrees(),
    }
}

/// The uniform coupling `mu` of the gains (what `mu` sets), 2 without a
/// pair of oscillators.
pub fn coupling(gains: &Gains) -> f64 {
    gains
        .mu
        .first()
        .and_then(|r| r.get(1))
        .copied()
        .unwrap_or(2.0)
}

/// The domain of a model parameter: its spec's range (`ModelInfo`'s
/// `low`, `high`, `open_low`).
fn parameter_domain(p: &boxfish_model::ParameterInfo) -> Domain {
    match (p.low, p.high, p.open_low) {
        (low, high, true) if low == 0.0 && high == f64::INFINITY => Domain::Positive,
        (low, high, _) if low == f64::NEG_INFINITY && high == f64::INFINITY => Domain::Real,
        (low, high, open_low) => Domain::Interval {
            low,
            high,
            open_low,
        },
    }
}

/// A number with at most 6 significant digits, for help texts.
fn short(x: f64) -> String {
    let trim = |m: &str| -> String {
        if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            m.to_string()
        }
    };
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if (1e-3..1e6).contains(&x.abs()) {
        let digits = (5 - x.abs().log10().floor() as i32).max(0) as usize;
        trim(&format!("{x:.digits$}"))
    } else {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m)),
            None => s,
        }
    }
}

fn word<T: PartialEq + Copy>(table: &[(T, &'static str)], key: T) -> &'static str {
    table
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, w)| *w)
        .expect("every variant is in its table")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.010450000000000001), "0.01045");
        assert_eq!(short(3.093), "3.093");
        assert_eq!(short(8.33e-5), "8.33e-5");
        assert_eq!(short(1000.0), "1000");
        assert_eq!(short(-0.13), "-0.13");
        assert_eq!(short(0.0), "0");
    }

    #[test]
    fn every_name_of_every_robot_resolves_to_itself_and_is_described() {
        for robot in boxfish_generated::MODEL_NAMES {
            let r = Robot::new(robot).unwrap();
            for name in names(&r) {
                let spelled = name.spelling(&r);
                assert_eq!(resolve(&r, &spelled), Ok(name), "{robot}: `{spelled}`");
                assert!(!name.describe(&r).is_empty(), "{robot}: `{spelled}`");
            }
            assert!(resolve(&r, "no_such_name").is_err());
        }
    }
}
