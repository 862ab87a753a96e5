//! Running a sweep: the [`session`] from file to figures, the [`scheduler`] that leases
//! tasks to whatever computes them (the local executor [`local`], Zenoh workers through
//! [`serve`]), and the [`journal`] that makes runs resumable. The session writes the
//! tables ([`crate::tables`]) and figures ([`crate::figures`]) from the journal once the
//! scheduler is done; nothing here draws or formats a table.

pub mod journal;
pub mod local;
pub mod orbits;
pub mod scheduler;
pub mod serve;
pub mod session;
pub mod status;
