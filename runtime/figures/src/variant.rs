//! The three readings of the boxfish's fin law that the paper's figures
//! draw side by side, and a built-in boxfish scenario under one of them.

use boxfish_studies::scenario::Scenario;

/// The three model variants drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The default fin law (docs/model.md 3a) with the default parameters.
    QuasiSteady,
    /// Eqs. 6-10 as printed (docs/model.md 3b), default parameters.
    Paper,
    /// Eqs. 6-10 with the body inertia of Table I read as 1e-4 kg m^2
    /// (`I_bx, I_by, I_bz` times 10).
    PaperInertia10,
}

impl Variant {
    pub const ALL: [Variant; 3] = [
        Variant::QuasiSteady,
        Variant::Paper,
        Variant::PaperInertia10,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Variant::QuasiSteady => "quasi-steady (default)",
            Variant::Paper => "paper law",
            Variant::PaperInertia10 => "paper law, I_b x10",
        }
    }

    /// Short name for files.
    pub fn name(self) -> &'static str {
        match self {
            Variant::QuasiSteady => "quasi-steady",
            Variant::Paper => "paper",
            Variant::PaperInertia10 => "paper-Ib10",
        }
    }

    /// Apply the variant to a scenario.
    pub fn apply(self, sc: &mut Scenario) -> Result<(), String> {
        let set = |sc: &mut Scenario, k: &str, v: &str| sc.set(k, v).map_err(|e| e.to_string());
        match self {
            Variant::QuasiSteady => set(sc, "force_law", "quasi-steady"),
            Variant::Paper => set(sc, "force_law", "paper"),
            Variant::PaperInertia10 => {
                set(sc, "force_law", "paper")?;
                for n in ["I_bx", "I_by", "I_bz"] {
                    let v = sc
                        .model
                        .parameter(n)
                        .ok_or_else(|| format!("no parameter {n}"))?;
                    set(sc, n, &format!("{:?}", 10.0 * v))?;
                }
                Ok(())
            }
        }
    }
}

/// The built-in scenario `base` under `variant`, with `sets` applied after it.
pub fn scenario(base: &str, variant: Variant, sets: &[(&str, String)]) -> Result<Scenario, String> {
    let mut sc = boxfish_studies::catalog::default_builtin(base)
        .ok_or_else(|| format!("no built-in scenario {base}"))?;
    variant.apply(&mut sc)?;
    for (k, v) in sets {
        sc.set(k, v).map_err(|e| e.to_string())?;
    }
    Ok(sc)
}
