//! How many tasks a remote worker's thread is leased at once: tasks from the front of the
//! queue until their measured cost reaches [`protocol::LEASE_GROUP_SECS`], bounded so the
//! sweep's tail stays spread over every thread. Pure: the cost is measured from times the
//! caller passes in. The group depends on timing; the tasks and their results do not.

use std::time::Instant;

use lbsweep::protocol;

/// Weight of the latest measurement in the cost per run (an exponential average: the
/// cost drifts, e.g. from the discovery pass's full runs to the early exit's short ones).
const COST_WEIGHT: f64 = 0.05;

/// Seconds per run, lease to result, as measured (None before a result).
#[derive(Debug, Clone, Copy, Default)]
pub struct Cost(pub Option<f64>);

impl Cost {
    /// The results of a lease group of `runs` runs, leased at `start`, arrived at `at`
    /// (before they were written): the time per run is one sample of the average. A
    /// group of no runs (a task taken back by a renewal, not leased) is not measured.
    pub fn measure(&mut self, start: Instant, at: Instant, runs: usize) {
        if runs == 0 {
            return;
        }
        let sample = at.saturating_duration_since(start).as_secs_f64() / runs as f64;
        self.0 = Some(match self.0 {
            Some(c) => c + COST_WEIGHT * (sample - c),
            None => sample,
        });
    }

    /// The size of the next group from the runs of the pending tasks in queue order
    /// (`pending_runs`, `pending` of them) over `threads` live remote threads: tasks until
    /// their cost reaches [`protocol::LEASE_GROUP_SECS`]; at most
    /// [`protocol::MAX_LEASE_GROUP`] and half of what is pending per thread (so the tail
    /// of a sweep is spread over every thread); one task until a cost is measured.
    pub fn group_size(&self, pending: usize, pending_runs: impl Iterator<Item = usize>, threads: usize) -> usize {
        let Some(cost) = self.0 else { return 1 };
        let share = pending / (2 * threads.max(1));
        let mut secs = 0.0;
        let mut n = 0;
        for runs in pending_runs.take(share.clamp(1, protocol::MAX_LEASE_GROUP)) {
            n += 1;
            secs += cost * runs as f64;
            if secs >= protocol::LEASE_GROUP_SECS {
                break;
            }
        }
        n.max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn one_task_until_a_cost_is_measured_then_about_two_seconds_of_it() {
        let mut c = Cost::default();
        assert_eq!(c.group_size(1000, std::iter::repeat(1), 1), 1);
        let t0 = Instant::now();
        c.measure(t0, t0 + Duration::from_secs(1), 4);
        assert_eq!(c.0, Some(0.25), "the first sample is the cost");
        // 0.25 s per run, one run per task: 8 tasks make 2 s; two runs per task: 4.
        assert_eq!(c.group_size(1000, std::iter::repeat(1), 1), 8);
        assert_eq!(c.group_size(1000, std::iter::repeat(2), 1), 4);
    }

    #[test]
    fn the_average_moves_a_twentieth_of_the_way_and_an_unmeasured_group_is_skipped() {
        let mut c = Cost(Some(1.0));
        let t0 = Instant::now();
        c.measure(t0, t0 + Duration::from_secs(3), 1);
        assert_eq!(c.0, Some(1.0 + COST_WEIGHT * 2.0));
        let before = c.0;
        c.measure(t0, t0 + Duration::from_secs(3), 0);
        assert_eq!(c.0, before, "a group of no runs measures nothing");
    }

    #[test]
    fn cheap_tasks_are_capped_and_the_tail_is_shared() {
        let c = Cost(Some(1e-6));
        assert_eq!(c.group_size(1000, std::iter::repeat(1), 1), protocol::MAX_LEASE_GROUP);
        assert_eq!(c.group_size(100, std::iter::repeat(1), 5), 10, "half the pending per thread");
        assert_eq!(c.group_size(3, std::iter::repeat(1), 64), 1, "at least one");
    }
}
