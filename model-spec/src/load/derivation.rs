//! `[derivation]`: which route derives the equations, with its defaults.

use super::Loader;
use crate::raw::RawSpec;
use crate::{CROSS_CHECK_MAX_FRAMES, Derivation, Route, SpecError};

impl Loader<'_> {
    /// `[derivation]`: the recursive route unless the spec asks for the
    /// closed form (it grows linearly with the chain, and is the faster
    /// evaluation for every robot measured: docs/performance.md); the other
    /// route as a cross-check while the closed form is affordable.
    pub(super) fn derivation(&self, raw: &RawSpec, frames: usize) -> Result<Derivation, SpecError> {
        let table = raw.derivation.as_ref().map(|d| d.get_ref());
        let stated = table.is_some_and(|d| d.route.is_some());
        let route = match table.and_then(|d| d.route.as_ref()) {
            None => Route::Recursive,
            Some(r) => match r.get_ref().as_str() {
                "recursive" => Route::Recursive,
                "closed-form" => Route::ClosedForm,
                other => {
                    return Err(self
                        .err(
                            r.span(),
                            "derivation.route",
                            format!("unknown route `{other}`"),
                        )
                        .with_help("expected `recursive` or `closed-form`"));
                }
            },
        };
        let cross_check = table
            .and_then(|d| d.cross_check.as_ref())
            .map_or(frames <= CROSS_CHECK_MAX_FRAMES, |c| *c.get_ref());
        Ok(Derivation {
            route,
            cross_check,
            stated,
        })
    }
}
