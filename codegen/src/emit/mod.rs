//! Emission: the derived equations as a formatted Rust module, and the
//! same equations for people.

pub mod closed_form;
pub mod cse;
pub mod emitter;
pub mod generic;
pub mod interface;
pub mod law_calls;
pub mod law_functions;
pub mod lower_instructions;
pub mod math;
pub mod module;
pub mod names;
pub mod printing;
pub mod recursion_page;
pub mod recursive;
pub mod signatures;
pub mod stats;
pub mod types;
