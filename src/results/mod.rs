//! What the runs found, kept and shown: the committed records of every run (`results/`), the
//! report that renders them beside the paper's numbers into REPRODUCING.md, and the paper's
//! ablations as pairs of rows. Nothing here trains; it reads run folders
//! and records through [`crate::record`].
//!
//! | module | what |
//! |---|---|
//! | [`records`] | `results/<group>/<row>/`: the committed small files of each run |
//! | [`report`] | result tables and figures in REPRODUCING.md and `docs/` |
//! | [`rows`] | every row's result as its record holds it |
//! | [`section`] | one report section: its data collected once, its markdown |
//! | [`figures`] | the figures of a section: names, captions, drawing |
//! | [`comparisons`] | the paper's ablations as pairs of rows, paper vs ours |
//! | [`component_table`] | the table of what the brightness transform, uncertainty and motion maps did |
//! | [`mask_table`] | the table of the masks against the true occlusion |
//! | [`ledger`] | the wall and CPU time the recorded runs spent |
//! | [`preregistration`] | the pre-registered comparisons over several seeds, decided by the protocol |
//! | [`truth`] | depth against the representation's bounds; learning curves |
//! | [`verdicts`] | the verdict per claim of the paper, with the truth diagnostic beside it |
//! | [`warmups`] | the warm-ups of a profile and the records that started from each |

pub mod comparisons;
pub mod component_table;
pub mod figures;
pub mod ledger;
pub mod mask_table;
pub mod preregistration;
pub mod records;
pub mod report;
pub mod rows;
pub mod section;
pub mod truth;
pub mod verdicts;
pub mod warmups;
