//! `[[fluid_energy_law]]` and `[[fluid_energy]]`: the kinetic energy of
//! the water each frame carries.

use super::{Loader, Symbols};
use crate::raw::{RawSpec, S};
use crate::{ENERGY_BUILTINS, ENERGY_OUTPUT, EnergyLaw, FluidEnergy, Frame, SpecError, nearest};

impl Loader<'_> {
    pub(super) fn energy_laws(
        &self,
        raw: &RawSpec,
        symbols: &Symbols,
    ) -> Result<Vec<EnergyLaw>, SpecError> {
        let mut out: Vec<EnergyLaw> = Vec::new();
        for (i, l) in raw.fluid_energy_law.iter().enumerate() {
            let r = l.get_ref();
            let field = format!("fluid_energy_law[{i}]");
            if out.iter().any(|o| &o.name == r.name.get_ref()) {
                return Err(self.err(
                    r.name.span(),
                    &format!("{field}.name"),
                    "duplicated fluid-energy law name",
                ));
            }
            let mut arguments: Vec<String> = Vec::new();
            for (k, a) in r.arguments.iter().enumerate() {
                self.check_identifier(a, &format!("{field}.arguments[{k}]"))?;
                if symbols.dimension(a.get_ref()).is_some()
                    || arguments.contains(a.get_ref())
                    || ENERGY_BUILTINS.contains(&a.get_ref().as_str())
                {
                    return Err(self.err(
                        a.span(),
                        &format!("{field}.arguments[{k}]"),
                        format!("argument `{}` shadows another name", a.get_ref()),
                    ));
                }
                arguments.push(a.get_ref().clone());
            }
            let lines: Vec<(&S<String>, String)> = r
                .definitions
                .get_ref()
                .iter()
                .enumerate()
                .map(|(k, d)| (d, format!("{field}.definitions[{k}]")))
                .collect();
            let definitions =
                self.definitions(Vec::new(), &lines, &arguments, symbols, ENERGY_BUILTINS)?;
            if !definitions.iter().any(|d| d.name == ENERGY_OUTPUT) {
                return Err(self.err(
                    r.definitions.span(),
                    &format!("{field}.definitions"),
                    format!(
                        "fluid-energy law `{}` never defines its energy `{ENERGY_OUTPUT}`",
                        r.name.get_ref()
                    ),
                ));
            }
            out.push(EnergyLaw {
                name: r.name.get_ref().clone(),
                doc: r.doc.clone(),
                arguments,
                definitions,
            });
        }
        Ok(out)
    }

    pub(super) fn fluid_energies(
        &self,
        raw: &RawSpec,
        frames: &[Frame],
        laws: &[EnergyLaw],
        symbols: &Symbols,
    ) -> Result<Vec<FluidEnergy>, SpecError> {
        let mut out: Vec<FluidEnergy> = Vec::new();
        for (i, e) in raw.fluid_energy.iter().enumerate() {
            let r = e.get_ref();
            let field = format!("fluid_energy[{i}]");
            self.check_identifier(&r.name, &format!("{field}.name"))?;
            if out.iter().any(|o| &o.name == r.name.get_ref()) {
                return Err(self.err(
                    r.name.span(),
                    &format!("{field}.name"),
                    "duplicated fluid-energy name",
                ));
            }
            let frame = frames
                .iter()
                .position(|fr| &fr.name == r.frame.get_ref())
                .ok_or_else(|| {
                    let mut err = self.err(
                        r.frame.span(),
                        &format!("{field}.frame"),
                        format!("frame `{}` does not exist", r.frame.get_ref()),
                    );
                    if let Some(n) =
                        nearest(r.frame.get_ref(), frames.iter().map(|f| f.name.as_str()))
                    {
                        err = err.with_help(format!("did you mean `{n}`?"));
                    }
                    err
                })?;
            let law = laws
                .iter()
                .position(|l| &l.name == r.law.get_ref())
                .ok_or_else(|| {
                    let mut err = self.err(
                        r.law.span(),
                        &format!("{field}.law"),
                        format!("fluid-energy law `{}` does not exist", r.law.get_ref()),
                    );
                    if let Some(n) = nearest(r.law.get_ref(), laws.iter().map(|l| l.name.as_str()))
                    {
                        err = err.with_help(format!("did you mean `{n}`?"));
                    }
                    err
                })?;
            let arguments = self.bind_arguments(
                &r.arguments,
                &laws[law].name,
                &laws[law].arguments,
                e.span(),
                &field,
                symbols,
            )?;
            out.push(FluidEnergy {
                name: r.name.get_ref().clone(),
                frame,
                law,
                arguments,
                span: e.span(),
                field,
            });
        }
        Ok(out)
    }
}
