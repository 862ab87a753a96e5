//! Files: the output folder shared with its user ([`folder`]: lock, manifest, checksums;
//! [`names`]: the one list of the tables and figures written into it),
//! durable writes ([`durable`]), a small column builder written to Parquet ([`table`]),
//! the Parquet reader the figures and `inspect` use ([`read`]), and the recorder that fills
//! `simulate`'s tables from a running integration ([`trajectory`]).

pub mod durable;
pub mod folder;
pub mod names;
pub mod read;
pub mod table;
pub mod trajectory;
