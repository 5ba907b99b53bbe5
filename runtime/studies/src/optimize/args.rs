//! What `boxfish optimize` is asked for, and its check before anything runs.

use std::path::PathBuf;

use crate::optimize::objective::{Constraint, Objective, Vary, check_key};
use crate::scenario::{Scenario, settable_names_of};

/// What `boxfish optimize` is asked for.
#[derive(Debug, Clone)]
pub struct OptimizeArgs {
    pub base: Scenario,
    pub vary: Vec<Vary>,
    pub objective: Objective,
    pub constraints: Vec<Constraint>,
    /// Most evaluations.
    pub budget: usize,
    /// Runs at a time; 0: one per core.
    pub jobs: usize,
    pub seed: u64,
    /// The output folder.
    pub out: PathBuf,
}

/// Check the arguments before anything runs (names, keys, budget): the
/// error is an input error's message.
pub fn check(args: &OptimizeArgs) -> Result<(), String> {
    if args.vary.is_empty() {
        return Err("optimize needs at least one --vary NAME=LOW:HIGH".into());
    }
    let known = settable_names_of(&args.base.model);
    for (i, v) in args.vary.iter().enumerate() {
        if !known.contains(&v.name) {
            let hint = boxfish_model_spec::nearest(&v.name, known.iter().map(String::as_str))
                .map_or_else(
                    || "; `boxfish simulate --help` lists the names".to_string(),
                    |n| format!("; did you mean `{n}`?"),
                );
            return Err(format!(
                "--vary {}: unknown name `{}`{hint}",
                v.name, v.name
            ));
        }
        if args.vary[..i].iter().any(|w| w.name == v.name) {
            return Err(format!("--vary names `{}` twice", v.name));
        }
    }
    check_key(args.objective.key(), "--objective")?;
    for c in &args.constraints {
        check_key(&c.key, &format!("--constraint {}", c.describe()))?;
    }
    if args.budget < 2 {
        return Err(format!("--budget {}: at least 2 evaluations", args.budget));
    }
    Ok(())
}
