//! Running a sweep in this process: the journal that makes runs resumable ([`journal`]),
//! the rayon executor ([`local`]), the Parquet tables assembled from task results
//! ([`tables`]) and the figures drawn from those tables ([`figures`]).

pub mod figures;
pub mod journal;
pub mod local;
pub mod tables;
