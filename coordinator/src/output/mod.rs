//! Output tables: a small column builder written to Parquet ([`table`]) and the
//! recorders that fill tables from a running integration ([`trajectory`]).

pub mod durable;
pub mod folder;
pub mod read;
pub mod table;
pub mod trajectory;
