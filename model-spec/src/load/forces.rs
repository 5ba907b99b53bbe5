//! `[[force]]`: a law (or a selector's laws) applied at a point of a frame.

use super::{Loader, Symbols};
use crate::raw::RawSpec;
use crate::units::Dimension;
use crate::{Force, ForceLaw, Frame, Selector, SpecError, nearest};

impl Loader<'_> {
    pub(super) fn forces(
        &self,
        raw: &RawSpec,
        frames: &[Frame],
        laws: &[ForceLaw],
        selectors: &[Selector],
        symbols: &Symbols,
    ) -> Result<Vec<Force>, SpecError> {
        let mut out: Vec<Force> = Vec::new();
        for (i, f) in raw.force.iter().enumerate() {
            let r = f.get_ref();
            self.check_identifier(&r.name, &format!("force[{i}].name"))?;
            if out.iter().any(|o| &o.name == r.name.get_ref()) {
                return Err(self.err(
                    r.name.span(),
                    &format!("force[{i}].name"),
                    "duplicated force name",
                ));
            }
            let frame = frames
                .iter()
                .position(|fr| &fr.name == r.frame.get_ref())
                .ok_or_else(|| {
                    self.err(
                        r.frame.span(),
                        &format!("force[{i}].frame"),
                        format!("frame `{}` does not exist", r.frame.get_ref()),
                    )
                })?;
            let point = self.vector(
                &r.point,
                &format!("force[{i}].point"),
                symbols,
                Dimension::Length,
            )?;
            let law_name = r.law.get_ref();
            let (selector, law_ids) =
                if let Some(s) = selectors.iter().find(|s| &s.name == law_name) {
                    let ids = s
                        .laws
                        .iter()
                        .map(|o| laws.iter().position(|l| &l.name == o).expect("validated"))
                        .collect();
                    (Some(s.name.clone()), ids)
                } else if let Some(id) = laws.iter().position(|l| &l.name == law_name) {
                    (None, vec![id])
                } else {
                    let names = laws
                        .iter()
                        .map(|l| l.name.as_str())
                        .chain(selectors.iter().map(|s| s.name.as_str()));
                    let mut e = self.err(
                        r.law.span(),
                        &format!("force[{i}].law"),
                        format!("`{law_name}` is neither a force law nor a selector"),
                    );
                    if let Some(n) = nearest(law_name, names) {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    }
                    return Err(e);
                };
            let law = &laws[law_ids[0]];
            let arguments = self.bind_arguments(
                &r.arguments,
                &law.name,
                &law.arguments,
                f.span(),
                &format!("force[{i}]"),
                symbols,
            )?;
            out.push(Force {
                name: r.name.get_ref().clone(),
                frame,
                point,
                selector,
                laws: law_ids,
                arguments,
            });
        }
        Ok(out)
    }
}
