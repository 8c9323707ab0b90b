//! The run record: a folder's state judged against an expected configuration, and the
//! run-group folder names.

mod group;
mod state;
