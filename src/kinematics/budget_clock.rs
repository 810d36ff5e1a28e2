//! Time budgets measured in wall time or in the calling thread's CPU time.

use std::time::{Duration, Instant};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum BudgetClock {
    #[default]
    Wall,
    /// CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`); wall time where unavailable.
    ThreadCpu,
}

#[derive(Debug, Clone, Copy)]
pub struct Stopwatch {
    clock: BudgetClock,
    wall: Instant,
    cpu_ns: u64,
}

fn thread_cpu_ns() -> Option<u64> {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime only writes the timespec we pass.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return Some(ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64);
        }
    }
    None
}

impl Stopwatch {
    pub fn start(clock: BudgetClock) -> Self {
        let cpu = if clock == BudgetClock::ThreadCpu { thread_cpu_ns() } else { None };
        Self {
            clock: if cpu.is_some() { clock } else { BudgetClock::Wall },
            wall: Instant::now(),
            cpu_ns: cpu.unwrap_or(0),
        }
    }
    pub fn elapsed(&self) -> Duration {
        match self.clock {
            BudgetClock::Wall => self.wall.elapsed(),
            BudgetClock::ThreadCpu => {
                Duration::from_nanos(thread_cpu_ns().map_or(0, |t| t.saturating_sub(self.cpu_ns)))
            }
        }
    }
}
