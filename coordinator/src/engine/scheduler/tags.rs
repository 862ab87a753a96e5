//! Lease tags: a keyed hash (SipHash-2-4) of (plan, task, worker) under a secret kept in
//! the journal folder, so that only this coordinator, or one restarted on the same folder,
//! can make one. A renewal must show a task's tag to take back a task that is pending
//! again, so a client cannot take tasks it was never leased by naming them. Pure.

/// The secret and the plan leases are signed for.
#[derive(Debug, Clone, Copy)]
pub struct Tags {
    key: [u64; 2],
    plan_fp: u64,
}

impl Tags {
    pub fn new(key: [u64; 2], plan_fp: u64) -> Tags {
        Tags { key, plan_fp }
    }

    /// The tag of task `i`'s lease to `worker`.
    pub fn tag(&self, i: usize, worker: &str) -> u64 {
        use std::hash::{Hash, Hasher};
        #[allow(deprecated)] // std's SipHasher is the keyed PRF needed here; only deprecated as a HashMap hasher.
        let mut h = std::hash::SipHasher::new_with_keys(self.key[0], self.key[1]);
        (self.plan_fp, i as u64, worker).hash(&mut h);
        h.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tag_names_its_task_worker_plan_and_key() {
        let t = Tags::new([1, 2], 7);
        let tag = t.tag(3, "w");
        assert_eq!(tag, Tags::new([1, 2], 7).tag(3, "w"), "a restarted coordinator makes the same tag");
        for other in [t.tag(4, "w"), t.tag(3, "v"), Tags::new([1, 3], 7).tag(3, "w"), Tags::new([1, 2], 8).tag(3, "w")] {
            assert_ne!(tag, other);
        }
    }
}
