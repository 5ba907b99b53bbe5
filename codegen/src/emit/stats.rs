//! Operation counts: per emitted function, and in total, for the header of
//! the generated module and the cost study.

/// Arithmetic counted in the emitted code, per evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpCount {
    pub additions: usize,
    pub multiplications: usize,
    pub divisions: usize,
    /// sin, cos, sqrt, atan2, abs, sign, ...
    pub functions: usize,
}

impl OpCount {
    pub fn total(&self) -> usize {
        self.additions + self.multiplications + self.divisions + self.functions
    }

    pub fn add(&mut self, other: OpCount) {
        self.additions += other.additions;
        self.multiplications += other.multiplications;
        self.divisions += other.divisions;
        self.functions += other.functions;
    }
}

/// Operation counts of each emitted function.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    /// A function over the forces counts the costliest option of each
    /// selector; where the default options cost less, a second entry
    /// `NAME (default laws)` follows.
    pub functions: Vec<(String, OpCount)>,
}

impl Stats {
    pub(crate) fn push(&mut self, name: &str, ops: OpCount, default_ops: OpCount) {
        self.functions.push((name.into(), ops));
        if default_ops != ops {
            self.functions
                .push((format!("{name} (default laws)"), default_ops));
        }
    }
}
