//! What a run leaves behind: [`columns`] the sample table (CSV),
//! [`summary`] the summary (JSON), and [`files`], which makes sure that a
//! file is either complete or absent.

pub mod columns;
pub mod files;
pub mod summary;

pub use columns::{
    Column, ColumnKind, NonFinite, column_names, columns, cpg_state_names, row, rows, snap_time,
    write_csv,
};
pub use files::{beside, write_atomically};
pub use summary::{Ordered, Summary};
