//! A team of worker threads for the parallel regions of the step loop.
//!
//! A step has four short parallel regions (integration, three colours of the pair
//! pass), each a fraction of a millisecond. Rayon's workers go to sleep between them,
//! and waking a sleeping thread (and, on a virtual machine, its halted virtual CPU) costs
//! tens of microseconds per region: measured here, 2 threads ran a 1000-sphere step
//! slower than 1. The team instead keeps `n - 1` threads for the duration of one
//! [`crate::simulation::Simulation::run`] call, the calling thread being member 0. A
//! waiting member spins for [`SPIN`] (the gap between two regions of a step is a few
//! microseconds, so on an idle machine a region starts in about a microsecond), then
//! parks on a condition variable: during a neighbour-list rebuild or analysis, and on a
//! machine whose other processes take cores, no member holds a core it does not use.
//! Parking matters beyond saving CPU: a member descheduled behind another process while
//! it holds work is moved by the kernel to a core that went idle, which only happens if
//! the members waiting for it do go idle.
//!
//! Work is handed out in chunks (an atomic counter, [`Team::chunks_max`]) or split by
//! member index ([`Team::run`]); what a region computes never depends on who runs which
//! part, so results are the same bits with or without a team and for any team size.
use std::sync::atomic::{fence, AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// How long a waiting member spins before it parks.
pub const SPIN: Duration = Duration::from_micros(20);

type Job<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// A condition waited for by spinning, then parking (see the module documentation).
/// The waited-for state lives in atomics outside; whoever changes it calls
/// [`Event::notify`] afterwards.
struct Event {
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    cv: Condvar,
}

impl Event {
    fn new() -> Self {
        Self {
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            cv: Condvar::new(),
        }
    }

    /// Return once `ready()` holds: spin for [`SPIN`], then sleep until notified.
    fn wait_until(&self, ready: impl Fn() -> bool) {
        let mut start = None;
        let mut spins = 0u32;
        while !ready() {
            std::hint::spin_loop();
            spins += 1;
            // The clock is read every 64 spins only (a read costs tens of spins).
            if spins % 64 == 0 && start.get_or_insert_with(Instant::now).elapsed() > SPIN {
                self.park(&ready);
                return;
            }
        }
    }

    #[cold]
    fn park(&self, ready: &impl Fn() -> bool) {
        let mut g = self.lock.lock().unwrap_or_else(PoisonError::into_inner);
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        // Pairs with the fence in `notify`: either this load sees the new state, or the
        // notifier sees this sleeper (and takes the lock, so it cannot notify before
        // this thread waits).
        fence(Ordering::SeqCst);
        while !ready() {
            g = self.cv.wait(g).unwrap_or_else(PoisonError::into_inner);
        }
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
    }

    /// Wake the sleepers, if any, after the waited-for state changed (a store before
    /// this call).
    #[inline]
    fn notify(&self) {
        fence(Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            drop(self.lock.lock().unwrap_or_else(PoisonError::into_inner));
            self.cv.notify_all();
        }
    }
}

/// The shared state of a team (see the module documentation).
pub struct Team {
    size: usize,
    generation: AtomicU64,
    done: AtomicUsize,
    stop: AtomicBool,
    /// Some member's share of the current job panicked.
    panicked: AtomicBool,
    /// Members wait here for a new generation (or the stop).
    work: Event,
    /// Member 0 waits here for the other members to finish the job.
    finished: Event,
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
            work: Event::new(),
            finished: Event::new(),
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
        self.work.notify();
        // A panic in member 0's share must not unwind this frame while the other members
        // still use the job (it borrows this caller's stack): catch it, wait, then resume.
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(0, self.size)));
        self.finished
            .wait_until(|| self.done.load(Ordering::Acquire) == self.size - 1);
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

    /// Run `chunk(k)` for every `k` in `0..count`, each member taking the next free chunk
    /// (a member slowed by the host holds up the others by one chunk at most), and return
    /// the largest result, NaN if any is NaN (exact in any order: the same for any team).
    pub fn chunks_max(&self, count: usize, chunk: &(dyn Fn(usize) -> f64 + Sync)) -> f64 {
        let next = AtomicUsize::new(0);
        self.run_max(&|_, _| {
            let mut mx = 0.0f64;
            loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= count {
                    return mx;
                }
                mx = nan_max(mx, chunk(k));
            }
        })
    }

    /// The loop of member `m > 0`: run each new job until the team stops.
    fn member(&self, m: usize) {
        let mut seen = 0u64;
        loop {
            self.work.wait_until(|| {
                self.generation.load(Ordering::Acquire) != seen || self.stop.load(Ordering::Acquire)
            });
            let g = self.generation.load(Ordering::Acquire);
            if g == seen {
                return; // stopped, and no job left unseen
            }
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
            if self.done.fetch_add(1, Ordering::Release) + 1 == self.size - 1 {
                self.finished.notify();
            }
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
                self.0.work.notify();
            }
        }
        let _stop = Stop(&team);
        body(&team)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contiguous share `[a, b)` of `0..n` of member `m` of a team of `size`.
    fn share(n: usize, m: usize, size: usize) -> (usize, usize) {
        (n * m / size, n * (m + 1) / size)
    }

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
    fn members_parked_between_jobs_wake_for_every_job() {
        // Gaps longer than the spin make the members park; a lost wake-up would hang here.
        let hits = AtomicUsize::new(0);
        with_team(3, |team| {
            for k in 0..200 {
                if k % 2 == 0 {
                    std::thread::sleep(SPIN * 3);
                }
                team.run(&|_, _| {
                    hits.fetch_add(1, Ordering::Relaxed);
                });
            }
        });
        assert_eq!(hits.load(Ordering::Relaxed), 600);
    }

    #[test]
    fn the_caller_parks_while_a_member_is_slow() {
        with_team(2, |team| {
            for _ in 0..20 {
                team.run(&|m, _| {
                    if m == 1 {
                        std::thread::sleep(SPIN * 4);
                    }
                });
            }
        });
    }

    /// CPU time of the calling thread [s] (user + system; 10 ms ticks), Linux only.
    fn thread_cpu_seconds() -> Option<f64> {
        let s = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
        let f: Vec<&str> = s[s.rfind(')')? + 2..].split_whitespace().collect();
        let t = |k: usize| f.get(k)?.parse::<f64>().ok();
        Some((t(11)? + t(12)?) / 100.0)
    }

    #[test]
    fn waiting_members_hold_no_core_between_jobs() {
        // Member 0 sleeps between two jobs (as during a rebuild or analysis): a spinning
        // member would burn up to 0.4 s of CPU meanwhile; a parked one burns none. Each
        // member reads its own thread's CPU time (other tests share the process).
        let cpu: Vec<Mutex<Option<f64>>> = (0..3).map(|_| Mutex::new(None)).collect();
        let read = |m: usize, _| *cpu[m].lock().unwrap() = thread_cpu_seconds();
        with_team(3, |team| {
            team.run(&read);
            let before: Vec<Option<f64>> = cpu.iter().map(|c| *c.lock().unwrap()).collect();
            std::thread::sleep(Duration::from_millis(400));
            team.run(&read);
            for m in 1..3 {
                let (Some(b), Some(a)) = (before[m], *cpu[m].lock().unwrap()) else {
                    return; // no /proc/thread-self here
                };
                assert!(
                    a - b < 0.05,
                    "member {m} used {} s of CPU while waiting",
                    a - b
                );
            }
        });
    }

    #[test]
    fn chunks_max_takes_every_chunk_once() {
        let hits: Vec<AtomicUsize> = (0..37).map(|_| AtomicUsize::new(0)).collect();
        for size in 1..4 {
            with_team(size, |team| {
                let mx = team.chunks_max(hits.len(), &|k| {
                    hits[k].fetch_add(1, Ordering::Relaxed);
                    k as f64
                });
                assert_eq!(mx, 36.0);
                assert!(team
                    .chunks_max(5, &|k| if k == 3 { f64::NAN } else { 1.0 })
                    .is_nan());
                assert_eq!(team.chunks_max(0, &|_| 1.0), 0.0);
            });
        }
        assert!(hits.iter().all(|h| h.load(Ordering::Relaxed) == 3));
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
