//! Local mode's executor: `threads` rayon threads that lease tasks from the
//! [`Scheduler`] in this process, compute them, and hand back their result records, as a
//! remote worker does over the network. Tasks are pure, so the thread count changes the
//! wall time and nothing else.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::Duration;

use lbsweep::protocol::{self, Ack};
use lbsweep::record::RecordKind;
use lbsweep::sweep::execute_with;

use super::scheduler::{Leased, Scheduler};
use crate::error::Error;

/// Starts `threads` local workers on their own rayon pool; they return when the
/// scheduler has nothing more to hand out. Join the handle after [`Scheduler::wait`].
pub fn spawn(sched: Arc<Scheduler>, threads: usize) -> Result<std::thread::JoinHandle<()>, Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|k| format!("lbsweep-local-{k}"))
        .build()
        .map_err(Error::internal)?;
    Ok(std::thread::spawn(move || {
        pool.broadcast(|ctx| work(&sched, &format!("local-{}", ctx.index())));
    }))
}

fn work(sched: &Scheduler, me: &str) {
    loop {
        match sched.lease_wait(me, Duration::from_millis(500)) {
            Leased::Done => return,
            Leased::Wait => continue,
            Leased::Tasks(ids) => {
                for i in ids {
                    let task = sched.leased_task(i);
                    match catch_unwind(AssertUnwindSafe(|| execute_with(&task, &|o| sched.orbit_computed(o.mach)))) {
                        Ok(r) => {
                            // A result the scheduler refuses (too large to be a record) is a
                            // failure of the task, not something to wait for.
                            let outcome = protocol::frame(RecordKind::TaskResult, sched.plan_fp, &r)
                                .map_err(|e| e.to_string())
                                .map(|rec| sched.complete(me, &rec));
                            match outcome {
                                Ok(Ack::Rejected(why)) | Err(why) => {
                                    sched.fail(me, task.id, &why);
                                }
                                // The journal cannot be written: the sweep is ending.
                                Ok(Ack::Retry(_)) => {}
                                Ok(_) => {}
                            }
                        }
                        Err(p) => {
                            sched.fail(me, task.id, &lbsweep::sweep::task::panic_text(p.as_ref()));
                        }
                    }
                }
            }
        }
    }
}
