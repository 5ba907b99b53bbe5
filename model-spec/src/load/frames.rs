//! `[[frame]]`: the frame tree, its offsets (terms of numbers and
//! symbols) and its rotations.

use std::collections::{HashMap, HashSet};

use super::{Loader, Symbols};
use crate::raw::{RawSpec, S};
use crate::units::Dimension;
use crate::{Axis, EARTH, Frame, Rotation, SpecError, Term, nearest};

impl Loader<'_> {
    pub(super) fn term(
        &self,
        text: &S<String>,
        field: &str,
        symbols: &Symbols,
        expected: Dimension,
    ) -> Result<Term, SpecError> {
        let s = text.get_ref().trim();
        let bad = |msg: String| self.err(text.span(), field, msg);
        if let Ok(number) = s.parse::<f64>() {
            if !number.is_finite() {
                return Err(bad("the number must be finite".into()));
            }
            return Ok(Term {
                coefficient: number,
                symbol: None,
            });
        }
        let (coefficient, name) = if let Some(rest) = s.strip_prefix('-') {
            (-1.0, rest.trim())
        } else if let Some((k, name)) = s.split_once('*') {
            let k: f64 = k.trim().parse().map_err(|_| {
                bad("expected a number, a name, `-name` or `number*name`".to_string())
            })?;
            (k, name.trim())
        } else {
            (1.0, s)
        };
        let dim = symbols.dimension(name).ok_or_else(|| {
            let mut e = bad(format!("unknown symbol `{name}`"));
            if let Some(n) = nearest(name, symbols.all_names()) {
                e = e.with_help(format!("did you mean `{n}`?"));
            }
            e
        })?;
        if dim != expected {
            return Err(bad(format!(
                "`{name}` is in {}, expected a quantity in {}",
                dim.si_unit(),
                expected.si_unit()
            )));
        }
        Ok(Term {
            coefficient,
            symbol: Some(name.to_string()),
        })
    }

    pub(super) fn vector(
        &self,
        v: &S<Vec<S<String>>>,
        field: &str,
        symbols: &Symbols,
        expected: Dimension,
    ) -> Result<[Term; 3], SpecError> {
        if v.get_ref().len() != 3 {
            return Err(self.err(
                v.span(),
                field,
                format!("expected 3 components, found {}", v.get_ref().len()),
            ));
        }
        let mut terms = Vec::new();
        for (k, c) in v.get_ref().iter().enumerate() {
            terms.push(self.term(c, &format!("{field}[{k}]"), symbols, expected)?);
        }
        Ok(terms.try_into().expect("three terms"))
    }

    pub(super) fn frames(&self, raw: &RawSpec, symbols: &Symbols) -> Result<Vec<Frame>, SpecError> {
        let by_name: HashMap<&str, usize> = raw
            .frame
            .iter()
            .enumerate()
            .map(|(i, f)| (f.get_ref().name.get_ref().as_str(), i))
            .collect();
        for (i, f) in raw.frame.iter().enumerate() {
            let r = f.get_ref();
            self.check_identifier(&r.name, &format!("frame[{i}].name"))?;
            if r.name.get_ref() == EARTH || by_name[r.name.get_ref().as_str()] != i {
                return Err(self.err(
                    r.name.span(),
                    &format!("frame[{i}].name"),
                    format!("duplicated frame name `{}`", r.name.get_ref()),
                ));
            }
            let parent = r.parent.get_ref().as_str();
            if parent != EARTH && !by_name.contains_key(parent) {
                let names = std::iter::once(EARTH).chain(by_name.keys().copied());
                let mut e = self.err(
                    r.parent.span(),
                    &format!("frame[{i}].parent"),
                    format!("parent frame `{parent}` does not exist"),
                );
                if let Some(n) = nearest(parent, names) {
                    e = e.with_help(format!("did you mean `{n}`?"));
                }
                return Err(e);
            }
        }
        // Order parents first; a frame never reached from the earth is on a cycle.
        let mut order: Vec<usize> = Vec::new();
        let mut placed: HashSet<usize> = HashSet::new();
        loop {
            let before = order.len();
            for (i, f) in raw.frame.iter().enumerate() {
                if placed.contains(&i) {
                    continue;
                }
                let parent = f.get_ref().parent.get_ref().as_str();
                if parent == EARTH || placed.contains(&by_name[parent]) {
                    placed.insert(i);
                    order.push(i);
                }
            }
            if order.len() == raw.frame.len() {
                break;
            }
            if order.len() == before {
                let i = (0..raw.frame.len())
                    .find(|i| !placed.contains(i))
                    .unwrap_or(0);
                let f = raw.frame[i].get_ref();
                let mut cycle = vec![f.name.get_ref().clone()];
                let mut cur = f.parent.get_ref().clone();
                while !cycle.contains(&cur) && cur != EARTH {
                    cycle.push(cur.clone());
                    cur = raw.frame[by_name[cur.as_str()]]
                        .get_ref()
                        .parent
                        .get_ref()
                        .clone();
                }
                cycle.push(cur);
                return Err(self.err(
                    f.parent.span(),
                    &format!("frame[{i}].parent"),
                    format!(
                        "the frames form a cycle ({}) and never reach `{EARTH}`",
                        cycle.join(" -> ")
                    ),
                ));
            }
        }
        let new_index: HashMap<usize, usize> = order
            .iter()
            .enumerate()
            .map(|(new, &old)| (old, new))
            .collect();
        let mut frames = Vec::new();
        for &i in &order {
            let r = raw.frame[i].get_ref();
            let offset = self.vector(
                &r.offset,
                &format!("frame[{i}].offset"),
                symbols,
                Dimension::Length,
            )?;
            let mut rotations = Vec::new();
            for (k, rot) in r.rotations.iter().enumerate() {
                let (axis, angle) = rot.get_ref();
                let field = format!("frame[{i}].rotations[{k}]");
                let axis = match axis.get_ref().as_str() {
                    "x" => Axis::X,
                    "y" => Axis::Y,
                    "z" => Axis::Z,
                    _ => {
                        return Err(self.err(axis.span(), &field, "axis must be `x`, `y` or `z`"));
                    }
                };
                let name = angle.get_ref();
                let moving = symbols
                    .coordinates
                    .iter()
                    .chain(symbols.inputs.iter())
                    .any(|v| &v.name == name && v.unit == "rad");
                let constant = symbols
                    .parameters
                    .iter()
                    .any(|p| &p.name == name && p.dimension == Dimension::Angle);
                if !moving && !constant {
                    return Err(self.err(
                        angle.span(),
                        &field,
                        format!(
                            "rotation angle `{name}` must be a coordinate or input in `rad`, or a parameter in `rad` or `deg` (a fixed rotation)"
                        ),
                    ));
                }
                rotations.push(Rotation {
                    axis,
                    angle: name.clone(),
                    constant,
                });
            }
            let parent = r.parent.get_ref().as_str();
            frames.push(Frame {
                name: r.name.get_ref().clone(),
                parent: (parent != EARTH).then(|| new_index[&by_name[parent]]),
                offset,
                rotations,
                doc: r.doc.clone(),
            });
        }
        Ok(frames)
    }
}
