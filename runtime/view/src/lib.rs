//! boxfish's browser view: a run, a sweep or an optimisation as one
//! self-contained HTML page that opens offline in any browser.
//!
//! Data flows down: [`table`] the run's samples (its CSV table),
//! [`shapes`] and [`scene`] what is drawn and where, [`run_page`],
//! [`sweep_page`] and [`optimize_page`] each page's data, [`encode`] how its
//! numbers are stored, [`page`] the HTML around them.

pub mod encode;
pub mod optimize_page;
pub mod page;
pub mod run_page;
pub mod scene;
pub mod shapes;
pub mod sweep_page;
pub mod table;

pub use page::html;
pub use run_page::{RunContext, run_data};
pub use table::SampleTable;
