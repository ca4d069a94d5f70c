//! A team of spinning worker threads for the parallel regions of the step loop.
//!
//! A step has four short parallel regions (integration, three colours of the pair
//! pass), each a fraction of a millisecond. Rayon's workers go to sleep between them,
//! and waking a sleeping thread (and, on a virtual machine, its halted virtual CPU) costs
//! tens of microseconds per region: measured here, 2 threads ran a 1000-sphere step
//! slower than 1. The team instead keeps `n - 1` threads spinning (then yielding) on a
//! job counter for the duration of one [`crate::simulation::Simulation::run`] call; the
//! calling thread is member 0. A region costs about a microsecond.
//!
//! Work is split statically by member index ([`Team::run`] gives each member its index
//! and the team size); what a region computes never depends on the split, so results are
//! the same bits with or without a team and for any team size.
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Spins before a waiting member starts yielding its CPU to other threads (rebuilds and
/// analysis run on rayon's pool meanwhile).
const SPINS_BEFORE_YIELD: u32 = 1 << 14;

type Job<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// The shared state of a team (see the module documentation).
pub struct Team {
    size: usize,
    generation: AtomicU64,
    done: AtomicUsize,
    stop: AtomicBool,
    /// Some member's share of the current job panicked.
    panicked: AtomicBool,
    /// One reduction slot per member ([`Team::run_max`]), allocated once.
    maxes: Vec<AtomicU64>,
    /// The current job, as a type-erased pointer; valid while `run` waits for the members.
    job_ptr: std::cell::UnsafeCell<Option<*const (dyn Fn(usize, usize) + Sync + 'static)>>,
}

// SAFETY: `job_ptr` is written by member 0 only between regions (no member reads it then:
// they read it after seeing a new generation, and member 0 does not return from `run`
// until every member is done with it).
unsafe impl Sync for Team {}
unsafe impl Send for Team {}

impl Team {
    /// A team of one: regions run on the calling thread (no threads spawned).
    pub fn serial() -> Self {
        Self::new(1)
    }

    fn new(size: usize) -> Self {
        Self {
            size,
            generation: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            maxes: (0..size).map(|_| AtomicU64::new(0)).collect(),
            job_ptr: std::cell::UnsafeCell::new(None),
        }
    }

    /// Number of members (the calling thread included).
    pub fn size(&self) -> usize {
        self.size
    }

    /// Run `job(member, size)` on every member, the calling thread as member 0, and
    /// return when all are done.
    pub fn run(&self, job: Job<'_>) {
        if self.size == 1 {
            job(0, 1);
            return;
        }
        // SAFETY: the lifetime is erased only for the duration of this call: the members
        // finish with the job before `done` reaches `size - 1`, which is awaited below.
        let erased: *const (dyn Fn(usize, usize) + Sync + 'static) =
            unsafe { std::mem::transmute(job as *const (dyn Fn(usize, usize) + Sync + '_)) };
        unsafe { *self.job_ptr.get() = Some(erased) };
        self.done.store(0, Ordering::Relaxed);
        self.generation.fetch_add(1, Ordering::Release);
        // A panic in member 0's share must not unwind this frame while the other members
        // still use the job (it borrows this caller's stack): catch it, wait, then resume.
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(0, self.size)));
        let mut spins = 0u32;
        while self.done.load(Ordering::Acquire) != self.size - 1 {
            wait(&mut spins);
        }
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if self.panicked.swap(false, Ordering::AcqRel) {
            panic!("a worker thread of the simulation's team panicked (see its message above)");
        }
    }

    /// Run `job(member, size)` on every member like [`Team::run`] and return the largest
    /// of their results, NaN if any is NaN. The maximum is exact in any order, so the
    /// result does not depend on the team size.
    pub fn run_max(&self, job: &(dyn Fn(usize, usize) -> f64 + Sync)) -> f64 {
        self.run(&|m, size| self.maxes[m].store(job(m, size).to_bits(), Ordering::Relaxed));
        // `run` returned: every member's store happened before its Release on `done`.
        self.maxes
            .iter()
            .map(|x| f64::from_bits(x.load(Ordering::Relaxed)))
            .fold(0.0, nan_max)
    }

    /// The loop of member `m > 0`: run each new job until the team stops.
    fn member(&self, m: usize) {
        let mut seen = 0u64;
        loop {
            let mut spins = 0u32;
            let g = loop {
                let g = self.generation.load(Ordering::Acquire);
                if g != seen {
                    break g;
                }
                if self.stop.load(Ordering::Acquire) {
                    return;
                }
                wait(&mut spins);
            };
            seen = g;
            // SAFETY: published before the generation was bumped (Release/Acquire), and
            // kept alive by `run` until this member reports done.
            let job = unsafe { (*self.job_ptr.get()).expect("team job published") };
            // A panicking job still reports done (else member 0 would wait forever); the
            // panic is re-raised on member 0, the caller of `run`.
            if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe {
                (*job)(m, self.size)
            }))
            .is_err()
            {
                self.panicked.store(true, Ordering::Release);
            }
            self.done.fetch_add(1, Ordering::Release);
        }
    }
}

/// `max(a, b)` that propagates NaN (`f64::max` drops it): a non-finite value must not hide.
#[inline(always)]
pub fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

#[inline(always)]
fn wait(spins: &mut u32) {
    if *spins < SPINS_BEFORE_YIELD {
        *spins += 1;
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

/// Run `body` with a team of `size` members (the calling thread and `size - 1` spawned,
/// scoped threads), which stop when `body` returns.
pub fn with_team<R>(size: usize, body: impl FnOnce(&Team) -> R) -> R {
    let team = Team::new(size.max(1));
    if team.size == 1 {
        return body(&team);
    }
    std::thread::scope(|sc| {
        for m in 1..team.size {
            let t = &team;
            sc.spawn(move || t.member(m));
        }
        // Stop the members even if `body` panics, so the scope can join them.
        struct Stop<'a>(&'a Team);
        impl Drop for Stop<'_> {
            fn drop(&mut self) {
                self.0.stop.store(true, Ordering::Release);
            }
        }
        let _stop = Stop(&team);
        body(&team)
    })
}

/// The contiguous share `[a, b)` of `0..n` of member `m` of a team of `size`.
#[inline]
pub fn share(n: usize, m: usize, size: usize) -> (usize, usize) {
    (n * m / size, n * (m + 1) / size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_member_runs_every_job_once() {
        let hits: Vec<AtomicUsize> = (0..64).map(|_| AtomicUsize::new(0)).collect();
        with_team(3, |team| {
            for _ in 0..1000 {
                team.run(&|m, n| {
                    let (a, b) = share(hits.len(), m, n);
                    for h in &hits[a..b] {
                        h.fetch_add(1, Ordering::Relaxed);
                    }
                });
            }
        });
        assert!(hits.iter().all(|h| h.load(Ordering::Relaxed) == 1000));
    }

    #[test]
    fn a_panicking_member_is_reported_to_the_caller_not_deadlocked() {
        for bad in [0usize, 1] {
            let r = std::panic::catch_unwind(|| {
                with_team(2, |team| {
                    team.run(&|m, _| {
                        if m == bad {
                            panic!("member {m} fails");
                        }
                    });
                })
            });
            assert!(r.is_err(), "member {bad}: the panic must reach the caller");
        }
        // The team still works after a caught panic in an earlier team.
        with_team(2, |team| team.run(&|_, _| {}));
    }

    #[test]
    fn run_max_is_the_largest_share_result_and_keeps_nan() {
        for size in 1..4 {
            with_team(size, |team| {
                assert_eq!(team.run_max(&|m, _| m as f64 + 0.5), size as f64 - 0.5);
                assert!(team
                    .run_max(&|m, _| if m == size - 1 { f64::NAN } else { 1.0 })
                    .is_nan());
            });
        }
    }

    #[test]
    fn shares_cover_the_range_once() {
        for n in [0, 1, 7, 1000] {
            for size in 1..5 {
                let mut next = 0;
                for m in 0..size {
                    let (a, b) = share(n, m, size);
                    assert_eq!(a, next);
                    next = b;
                }
                assert_eq!(next, n);
            }
        }
    }
}
