//! boxfish: simulate swimming robots with the equations of motion generated
//! from their specs, and check them.
//!
//! The layers are crates, each in its own folder under `runtime/`:
//!
//! - `boxfish-sim` (`runtime/sim`): [`cpg`], [`robot`], [`simulate`] — a
//!   generated model driven and integrated;
//! - `boxfish-reference` (`runtime/reference`): [`reference`], [`verify`] —
//!   the independent numeric check, from the spec alone;
//! - `boxfish-studies` (`runtime/studies`): [`analysis`], [`measure`],
//!   [`scenario`], [`catalog`], [`load`], [`control`], [`record`], [`run`],
//!   [`sweep`], [`optimize`];
//! - `boxfish-figures` (`runtime/figures`): [`figures`] — the paper's
//!   figures and the plots of `simulate` and `optimize`, drawn from studies;
//! - `boxfish-view` (`runtime/view`): [`view`] — runs, sweeps and
//!   optimisations as self-contained browser pages;
//! - `boxfish-exchange` (`runtime/exchange`): [`exchange`] — a spec's rigid
//!   robot as MJCF and URDF, and a URDF as a spec;
//! - this crate: the `boxfish` command (`src/cli/`, which alone owns the
//!   argument parsing and the progress bars), and these re-exports so a user
//!   of the library finds every layer in one place.

/// mimalloc serves every allocation of the command, the benchmarks and the
/// Python package: a summary-only run still allocates a state for each of
/// its 2,001 output samples, and with glibc's allocator their allocation
/// and release were some 6 % of a sweep's wall time (docs/performance.md,
/// "Lanes by default, an L D L^T solve, ...", item 5).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

pub use boxfish_exchange as exchange;
pub use boxfish_figures as figures;
pub use boxfish_reference::{reference, verify};
pub use boxfish_sim::{cpg, robot, simulate};
pub use boxfish_studies::{
    Progress, Silent, analysis, catalog, control, load, measure, optimize, record, run, scenario,
    sweep,
};
pub use boxfish_view as view;
