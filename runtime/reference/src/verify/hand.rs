//! The boxfish's fluid forces written by hand
//! ([`crate::reference::Reference::boxfish_forces`]) against the generated
//! ones.

use boxfish_model::{Model, ModelInfo, Point};
use boxfish_model_spec::Spec;

use super::comparison::{Comparison, Comparisons, Config, EARTH_AXES, vector_names};
use super::observed_slice;
use crate::reference::{self, Reference};

/// The boxfish's fluid forces written by hand ([`Reference::boxfish_forces`])
/// against the generated ones, under each fin law and wake law.
pub(super) struct HandTerms {
    /// Index of the `fin_law` selector.
    fin_selector: usize,
    /// Option index of each fin law.
    fin_laws: Vec<(usize, reference::FinLaw)>,
    /// Index of the `wake_law` selector.
    wake_selector: usize,
    /// Option index of each wake law.
    wake_laws: Vec<(usize, reference::WakeLaw)>,
}

pub(super) const FINS: [&str; 3] = ["L", "R", "T"];

impl HandTerms {
    /// For the boxfish: its spec must have what the hand-written forces read.
    pub(super) fn new(model: &dyn Model, spec: &Spec) -> Result<Option<HandTerms>, String> {
        let info = model.info();
        if info.name != "boxfish" {
            return Ok(None);
        }
        let forces: Vec<&str> = spec.forces.iter().map(|f| f.name.as_str()).collect();
        let (Some(fin_selector), Some(wake_selector), true, true) = (
            info.selector("fin_law"),
            info.selector("wake_law"),
            forces == ["L", "R", "T", "body", "wake_L", "wake_R", "wake_T"],
            (info.n(), info.m()) == (6, 3),
        ) else {
            return Err(
                "boxfish: the hand-written fluid forces need 6 coordinates, 3 inputs, the forces L, R, T, body, wake_L, wake_R, wake_T and the selectors fin_law and wake_law"
                    .into(),
            );
        };
        let mut fin_laws = Vec::new();
        for (i, o) in info.selectors[fin_selector].options.iter().enumerate() {
            let law = match *o {
                "quasi-steady" => reference::FinLaw::QuasiSteady,
                "paper" => reference::FinLaw::Paper,
                "none" => reference::FinLaw::None,
                other => {
                    return Err(format!(
                        "boxfish: no hand-written fin law `{other}` to compare with"
                    ));
                }
            };
            fin_laws.push((i, law));
        }
        let mut wake_laws = Vec::new();
        for (i, o) in info.selectors[wake_selector].options.iter().enumerate() {
            let law = match *o {
                "none" => reference::WakeLaw::None,
                "lighthill" => reference::WakeLaw::Lighthill,
                other => {
                    return Err(format!(
                        "boxfish: no hand-written wake law `{other}` to compare with"
                    ));
                }
            };
            wake_laws.push((i, law));
        }
        Ok(Some(HandTerms {
            fin_selector,
            fin_laws,
            wake_selector,
            wake_laws,
        }))
    }

    pub(super) fn fin_law_name(law: reference::FinLaw) -> &'static str {
        match law {
            reference::FinLaw::QuasiSteady => "quasi-steady",
            reference::FinLaw::Paper => "paper",
            reference::FinLaw::None => "none",
        }
    }

    pub(super) fn wake_law_name(law: reference::WakeLaw) -> &'static str {
        match law {
            reference::WakeLaw::None => "none",
            reference::WakeLaw::Lighthill => "lighthill",
        }
    }

    pub(super) fn add_terms(&self, terms: &mut Comparisons, model: &'static str) {
        let coords = ["X", "Y", "Z", "phi", "theta", "psi"];
        let fin_vectors = |prefix: &str| -> Vec<String> {
            FINS.iter()
                .flat_map(|f| vector_names(&format!("{prefix}_{f}"), EARTH_AXES))
                .collect()
        };
        terms.add(Comparison::new(
            model,
            "hand: fin C.P. positions",
            fin_vectors("r"),
        ));
        terms.add(Comparison::new(
            model,
            "hand: fin C.P. velocities",
            fin_vectors("v"),
        ));
        for &(_, wake) in &self.wake_laws {
            for &(_, law) in &self.fin_laws {
                let l = Self::fin_law_name(law);
                let w = Self::wake_law_name(wake);
                terms.add(Comparison::new(
                    model,
                    format!("hand: Q {l}, wake {w}"),
                    coords.iter().map(|c| format!("Q_{c}")).collect(),
                ));
            }
            if wake != reference::WakeLaw::None {
                let w = Self::wake_law_name(wake);
                terms.add(Comparison::new(
                    model,
                    format!("hand: wake forces {w}"),
                    fin_vectors("F_wake"),
                ));
            }
        }
        for &(_, law) in &self.fin_laws {
            let l = Self::fin_law_name(law);
            for f in FINS {
                terms.add(
                    Comparison::new(
                        model,
                        format!("hand: alpha_{f} {l}"),
                        vec![format!("alpha_{f}")],
                    )
                    .angle(),
                );
            }
            for f in FINS {
                terms.add(Comparison::new(
                    model,
                    format!("hand: F_{f} {l}"),
                    vector_names(&format!("F_{f}"), EARTH_AXES),
                ));
            }
            terms.add(Comparison::new(
                model,
                format!("hand: fin speeds {l}"),
                FINS.iter().map(|f| format!("speed_{f}")).collect(),
            ));
            terms.add(Comparison::new(
                model,
                format!("hand: F_body {l}"),
                vector_names("F_body", EARTH_AXES),
            ));
        }
    }

    pub(super) fn compare(
        &self,
        terms: &mut Comparisons,
        r: &Reference,
        x: &Point,
        config: &Config,
        info: &ModelInfo,
        out: &[f64],
    ) -> Result<(), String> {
        let observed = |o: &str| observed_slice(info, out, o);
        let (fin_option, wake_option) = (
            config.options[self.fin_selector],
            config.options[self.wake_selector],
        );
        let (Some(&(_, law)), Some(&(_, wake))) = (
            self.fin_laws.iter().find(|(i, _)| *i == fin_option),
            self.wake_laws.iter().find(|(i, _)| *i == wake_option),
        ) else {
            return Ok(());
        };
        let (l, w) = (Self::fin_law_name(law), Self::wake_law_name(wake));
        let hand = r.boxfish_forces(x.q, x.qd, x.u, x.ud, law, wake);
        terms.push(
            &format!("hand: Q {l}, wake {w}"),
            observed("Q"),
            hand.q_forces.as_slice(),
        )?;
        if wake != reference::WakeLaw::None {
            let generated: Vec<f64> = FINS
                .iter()
                .flat_map(|f| observed(&format!("F_wake_{f}")).to_vec())
                .collect();
            let by_hand: Vec<f64> = hand.wake.iter().flatten().copied().collect();
            terms.push(&format!("hand: wake forces {w}"), &generated, &by_hand)?;
        }
        for (i, f) in FINS.iter().enumerate() {
            terms.push(
                &format!("hand: alpha_{f} {l}"),
                observed(&format!("alpha_{f}")),
                &[hand.fins[i].alpha],
            )?;
            terms.push(
                &format!("hand: F_{f} {l}"),
                observed(&format!("F_{f}")),
                &hand.fins[i].force,
            )?;
        }
        let speeds: Vec<f64> = FINS
            .iter()
            .flat_map(|f| observed(&format!("speed_{f}")).to_vec())
            .collect();
        terms.push(
            &format!("hand: fin speeds {l}"),
            &speeds,
            &hand.fins.map(|f| f.speed),
        )?;
        terms.push(
            &format!("hand: F_body {l}"),
            observed("F_body"),
            &hand.body_drag,
        )?;
        if law == reference::FinLaw::QuasiSteady {
            let gen_r: Vec<f64> = FINS
                .iter()
                .flat_map(|f| observed(&format!("r_{f}")).to_vec())
                .collect();
            let gen_v: Vec<f64> = FINS
                .iter()
                .flat_map(|f| observed(&format!("v_{f}")).to_vec())
                .collect();
            let ref_r: Vec<f64> = hand.fins.iter().flat_map(|f| f.position).collect();
            let ref_v: Vec<f64> = hand.fins.iter().flat_map(|f| f.velocity).collect();
            terms.push("hand: fin C.P. positions", &gen_r, &ref_r)?;
            terms.push("hand: fin C.P. velocities", &gen_v, &ref_v)?;
        }
        Ok(())
    }
}
