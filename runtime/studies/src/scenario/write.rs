//! Writing a scenario back as a file that reproduces it exactly.

use boxfish_sim::cpg::Gait;

use super::Scenario;
use super::vocabulary::{
    FIRST_SELECTOR_ALIAS, GaitField, METHOD, Name, PRESET, Value, coupling, gait_value,
};

impl Scenario {
    /// A scenario file that reproduces this scenario exactly.
    pub fn to_toml(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let info = self.model.info();
        let short = super::input_short_names(&self.model);
        let _ = writeln!(
            s,
            "# boxfish scenario, written by `boxfish`; rerun with `boxfish simulate THIS_FILE`."
        );
        let _ = writeln!(s, "model = {:?}", info.name);
        if let Some(p) = &self.preset {
            let _ = writeln!(
                s,
                "# The preset first; the values below are the resolved ones and win.\n{PRESET} = {p:?}"
            );
        }
        let _ = writeln!(
            s,
            "name = {:?}\ndescription = {:?}",
            self.name, self.description
        );
        for (i, sel) in info.selectors.iter().enumerate() {
            let key = if i == 0 {
                FIRST_SELECTOR_ALIAS
            } else {
                sel.name
            };
            let option = sel.options[self.model.equations.selector(i)];
            let _ = writeln!(s, "{key} = {option:?}");
        }
        let _ = writeln!(s);
        let st = &self.settings;
        let _ = writeln!(
            s,
            "[solver]\n{METHOD} = {:?}\nduration = {:?}\nrtol = {:?}\natol = {:?}\noutput_interval = {:?}\n",
            st.solver.name(),
            st.duration,
            st.rtol,
            st.atol,
            st.output_interval
        );
        let _ = writeln!(s, "[gait] # Hz and degrees");
        write_gait(&mut s, &short, &self.gait);
        for (t, c) in &self.changes {
            let _ = writeln!(s, "\n[[gait_change]]\nt = {t:?}");
            write_gait(&mut s, &short, c);
        }
        let _ = writeln!(s, "\n[initial] # m, m/s, degrees, deg/s");
        for i in 0..2 * info.n() {
            let name = Name::Initial(i);
            if let Some(Value::Number(v)) = name.value(self) {
                let _ = writeln!(s, "{} = {v:?}", name.spelling(&self.model));
            }
        }
        let gn = &self.model.gains;
        let mu = coupling(gn);
        let _ = writeln!(
            s,
            "\n[cpg_gains]\ngamma = {:?}\neta = {:?}\nmu = {:?}",
            gn.gamma, gn.eta, mu
        );
        let _ = writeln!(s, "\n[parameters] # SI, by spec name");
        for (i, p) in info.parameters.iter().enumerate() {
            let _ = writeln!(s, "{} = {:?}", p.name, self.model.equations.parameter(i));
        }
        if let Some(c) = &self.controller {
            let _ = write!(s, "\n{}", c.to_toml(&self.model));
        }
        s
    }
}

/// One gait's lines: per input `f_I`, `K_I`, `X_I` and, when any is not
/// zero, the lags (so a boxfish file keeps its form).
fn write_gait(s: &mut String, short: &[String], g: &Gait) {
    use std::fmt::Write;
    for (i, name) in short.iter().enumerate() {
        let _ = writeln!(
            s,
            "f_{name} = {:?}\nK_{name} = {:?}\nX_{name} = {:?}",
            gait_value(g, GaitField::Frequency, i),
            gait_value(g, GaitField::Amplitude, i),
            gait_value(g, GaitField::Offset, i)
        );
    }
    if g.lag.iter().any(|l| *l != 0.0) {
        for (i, name) in short.iter().enumerate() {
            let _ = writeln!(s, "lag_{name} = {:?}", gait_value(g, GaitField::Lag, i));
        }
    }
}
