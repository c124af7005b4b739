//! The per-instance call guard: a second call on an instance while a first one runs (from
//! another thread, or nested from a callback) is refused instead of racing.
//!
//! The plain way, a compare-exchange on entry, costs a locked instruction per FMI call, and on
//! x86 a locked instruction also waits for every earlier store and holds back every later load
//! (BENCHMARKS.md has what it costs a controller tick). Nearly every importer calls an instance
//! from one thread, so the guard is *biased* to the thread that created the instance (on 64-bit
//! x86-64 Linux, where the kernel offers the asymmetric barrier this needs):
//!
//! * the owner enters with plain stores and loads: if `owner_busy` is already set this is a
//!   nested call (from a logger or step-finished callback) and is refused, the bias kept; else
//!   `owner_busy = true`, then it reads `owner` again; if that is still itself it runs the call,
//!   else it undoes the store and takes the shared path;
//! * any other thread, before its first call, *revokes* the bias for good: `owner = REVOKING`,
//!   then `membarrier(MEMBARRIER_CMD_PRIVATE_EXPEDITED)`, which makes every running thread of
//!   the process execute a full memory barrier before it returns, then `owner = REVOKED`;
//! * the shared path (every thread once the bias is revoked): compare-exchange on `busy`, and
//!   then, if `owner_busy` is set, the owner's last fast-path call is still running: refused.
//!
//! Why no two calls can run at once. An owner's fast-path call stores `owner_busy = true` and
//! then loads `owner`. The revoker stores REVOKING before its barrier; the barrier runs in the
//! owner's thread at some point P (or the thread is not running, and the kernel's switch away
//! from it was a full barrier). If the owner's load comes after P it sees REVOKING or REVOKED
//! and does not run on the fast path. If it came before P, so did its store, which the barrier
//! has made visible to every thread by the time `owner = REVOKED` is published; a shared-path
//! caller reads `owner == REVOKED` (acquire) before it reads `owner_busy`, so it sees
//! `owner_busy = true` until the owner's call has returned, and refuses. Two shared-path callers
//! exclude each other by the compare-exchange on `busy`. The argument rests on three
//! assumptions, stated with why they hold for the importers we support in ARCHITECTURE.md:
//! membarrier is a full barrier on every running thread of the process; every thread has its
//! own thread pointer (`%fs` base), as pthreads give; the target is 64-bit x86-64 Linux.
//!
//! Without a usable `membarrier` at creation (other systems, kernels before 4.14, seccomp
//! filters) nothing is biased: every call takes the shared path. If the barrier fails *after* a
//! successful registration (a seccomp filter installed after the first instance was created,
//! say), the revoker reports it through `barrier_failed` (the caller logs it), waits
//! [`GRACE`] for the owner's store to drain from its store buffer, and publishes REVOKED: from
//! then on every call takes the shared path. That wait is the one step that rests on how x86
//! behaves (a store leaves the store buffer within nanoseconds, and on every interrupt), not on
//! the memory model.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering, compiler_fence};
use std::time::Duration;

/// The two revoked states of `owner` (a guard starts owned by its creator). Thread ids are
/// addresses of thread control blocks, never 0 or 1.
const REVOKING: usize = 0;
const REVOKED: usize = 1;

/// How long a revoker whose barrier failed waits before it publishes REVOKED (module comment):
/// once per instance, in a process where the barrier stopped working.
pub const GRACE: Duration = Duration::from_millis(10);

/// This thread's id, unique among live threads: see [`barrier::thread_id`].
#[inline(always)]
fn thread_id() -> usize {
    barrier::thread_id()
}

/// The guard of one instance.
pub struct Guard {
    /// The thread the guard is biased to, or [`REVOKING`] / [`REVOKED`].
    owner: AtomicUsize,
    /// Set by the owner, with plain stores, while it runs a call on the fast path.
    owner_busy: AtomicBool,
    /// The lock of the shared path.
    busy: AtomicBool,
}

/// Held while a call runs; releases the guard when dropped (on return and on unwinding).
pub struct CallGuard<'a>(&'a AtomicBool);

impl Drop for CallGuard<'_> {
    #[inline(always)]
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

impl Guard {
    /// A guard biased to the calling thread when the system supports revoking the bias.
    pub fn new() -> Guard {
        Guard::with_bias(barrier::available())
    }

    fn with_bias(biased: bool) -> Guard {
        Guard {
            owner: AtomicUsize::new(if biased { thread_id() } else { REVOKED }),
            owner_busy: AtomicBool::new(false),
            busy: AtomicBool::new(false),
        }
    }

    /// Enter a call, or `None` if another call is running on this instance (or this is a call
    /// nested in one). `barrier_failed` is called, on the thread that revokes the bias, if the
    /// process-wide barrier failed (the call then still goes on, on the shared path).
    #[inline(always)]
    pub fn enter(&self, barrier_failed: impl FnOnce(&std::io::Error)) -> Option<CallGuard<'_>> {
        let me = thread_id();
        // While the bias holds `owner_busy` is written by the owner alone: plain loads tell it
        // whether it is already inside a call.
        if self.owner.load(Ordering::Relaxed) == me {
            if self.owner_busy.load(Ordering::Relaxed) {
                return None; // nested (a callback calling back in): refused, the bias kept
            }
            // Tests only: lets a test revoke the bias right here, where only the re-check
            // below stops the owner (a relaxed load of a static when no test asks for it).
            #[cfg(test)]
            tests::before_owner_store(self);
            self.owner_busy.store(true, Ordering::Relaxed);
            // Keeps the compiler from moving the load above the store; the hardware may still
            // let it pass the store, which the revoker's barrier accounts for (module comment).
            compiler_fence(Ordering::SeqCst);
            if self.owner.load(Ordering::Relaxed) == me {
                return Some(CallGuard(&self.owner_busy));
            }
            self.owner_busy.store(false, Ordering::Release);
        }
        self.enter_shared(barrier_failed)
    }

    /// The shared path: revoke the bias if not yet done, then the compare-exchange. Out of
    /// line: where guards are biased it is the rare path; elsewhere one call more per entry.
    #[cold]
    #[inline(never)]
    fn enter_shared(&self, barrier_failed: impl FnOnce(&std::io::Error)) -> Option<CallGuard<'_>> {
        if self.owner.load(Ordering::Acquire) != REVOKED {
            self.revoke(barrier_failed);
        }
        self.busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .ok()?;
        let held = CallGuard(&self.busy);
        // The owner's last fast-path call, if still running, is concurrent with this one.
        if self.owner_busy.load(Ordering::Acquire) {
            return None; // `held` releases `busy`
        }
        Some(held)
    }

    /// Revoke the bias (see the module comment). If the barrier fails, say so and wait
    /// [`GRACE`] instead: the bias is revoked either way, never left at REVOKING.
    fn revoke(&self, barrier_failed: impl FnOnce(&std::io::Error)) {
        // Tests only: `Barrier::Skip` leaves the barrier out as if deleted (decided before
        // the store, so that nothing but the stores is left between them).
        #[cfg(test)]
        let skip = tests::skip_barrier();
        #[cfg(not(test))]
        let skip = false;
        self.owner.store(REVOKING, Ordering::SeqCst);
        if !skip {
            if let Err(e) = barrier::process_wide() {
                barrier_failed(&e);
                std::thread::sleep(GRACE);
            }
        }
        self.owner.store(REVOKED, Ordering::Release);
    }
}

impl Guard {
    /// Whether `held` was handed out by this guard.
    pub fn issued(&self, held: &CallGuard<'_>) -> bool {
        std::ptr::eq(held.0, &self.busy) || std::ptr::eq(held.0, &self.owner_busy)
    }
}

impl Default for Guard {
    fn default() -> Self {
        Self::new()
    }
}

/// The x86-64 Linux process-wide barrier and thread id. x32 (x86_64 with 32-bit pointers) is
/// excluded: its syscall numbers and thread pointer differ.
#[cfg(all(
    target_os = "linux",
    target_arch = "x86_64",
    target_pointer_width = "64"
))]
mod barrier {
    use std::ffi::c_long;
    use std::sync::OnceLock;

    const SYS_MEMBARRIER: c_long = 324;
    #[cfg(test)]
    pub(super) const MEMBARRIER_CMD_QUERY: c_long = 0;
    pub(super) const MEMBARRIER_CMD_PRIVATE_EXPEDITED: c_long = 1 << 3;
    pub(super) const MEMBARRIER_CMD_REGISTER_PRIVATE_EXPEDITED: c_long = 1 << 4;

    // glibc's (and musl's) syscall(2) wrapper: present since forever, below the 2.17 floor. It
    // reads the number and each argument as a `long`.
    unsafe extern "C" {
        fn syscall(number: c_long, ...) -> c_long;
    }

    /// membarrier(cmd, flags = 0, cpu_id = 0): its return value, or the error.
    pub(super) fn membarrier(cmd: c_long) -> std::io::Result<c_long> {
        // SAFETY: membarrier(cmd, flags, cpu_id) takes integers only; no memory is passed.
        let r = unsafe { syscall(SYS_MEMBARRIER, cmd, 0 as c_long, 0 as c_long) };
        if r < 0 {
            Err(std::io::Error::last_os_error())
        } else {
            Ok(r)
        }
    }

    /// Whether this process could register for expedited private membarriers (Linux >= 4.14,
    /// not filtered by seccomp). Asked once per process.
    pub fn available() -> bool {
        static OK: OnceLock<bool> = OnceLock::new();
        *OK.get_or_init(|| membarrier(MEMBARRIER_CMD_REGISTER_PRIVATE_EXPEDITED).is_ok())
    }

    /// A full memory barrier in every running thread of this process. Registers again and
    /// retries once if refused (registration is idempotent; the kernel keeps it across `fork`
    /// and clears it only on `exec`, which unloads this library too: the retry is a spare).
    pub fn process_wide() -> std::io::Result<()> {
        #[cfg(test)]
        if let Some(r) = super::tests::barrier_override() {
            return r;
        }
        if membarrier(MEMBARRIER_CMD_PRIVATE_EXPEDITED).is_ok() {
            return Ok(());
        }
        membarrier(MEMBARRIER_CMD_REGISTER_PRIVATE_EXPEDITED)?;
        membarrier(MEMBARRIER_CMD_PRIVATE_EXPEDITED).map(|_| ())
    }

    /// The thread pointer: by the x86-64 ELF TLS ABI, the first word of the thread control
    /// block that `%fs` points to is the block's own address (glibc, musl). One load, where a
    /// `thread_local!` in a shared library costs a call of `__tls_get_addr` on every entry.
    #[inline(always)]
    pub fn thread_id() -> usize {
        let tp: usize;
        // SAFETY: reads one word at %fs:0, which the ABI guarantees to be mapped and to hold
        // the thread pointer; no memory is written, the stack and flags are untouched.
        unsafe {
            std::arch::asm!("mov {}, qword ptr fs:[0]", out(reg) tp,
                options(nostack, readonly, preserves_flags, pure));
        }
        tp
    }
}

#[cfg(not(all(
    target_os = "linux",
    target_arch = "x86_64",
    target_pointer_width = "64"
)))]
mod barrier {
    /// No process-wide barrier used here: guards are never biased.
    pub fn available() -> bool {
        false
    }
    /// Never called (no guard is biased); an error, should it be.
    pub fn process_wide() -> std::io::Result<()> {
        #[cfg(test)]
        if let Some(r) = super::tests::barrier_override() {
            return r;
        }
        Err(std::io::ErrorKind::Unsupported.into())
    }
    /// Unused without a bias (every guard starts revoked); any value is fine.
    pub fn thread_id() -> usize {
        usize::MAX
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::cell::Cell;
    use std::sync::Arc;
    use std::sync::atomic::AtomicUsize;

    /// What [`barrier::process_wide`] does on this thread: the real barrier, a failure (EPERM,
    /// as after a seccomp filter), or nothing at all (the barrier removed: for the test that
    /// shows the stress test can fail). Tests only: no importer can reach it.
    #[derive(Clone, Copy, PartialEq, Eq, Debug)]
    pub(crate) enum Barrier {
        Real,
        Fail,
        Skip,
    }

    thread_local! {
        static BARRIER: Cell<Barrier> = const { Cell::new(Barrier::Real) };
    }

    /// Make `process_wide` on this thread do `b`.
    pub(crate) fn set_barrier(b: Barrier) {
        BARRIER.set(b);
    }

    pub(super) fn barrier_override() -> Option<std::io::Result<()>> {
        match BARRIER.get() {
            Barrier::Real => None,
            Barrier::Fail => Some(Err(std::io::Error::from_raw_os_error(1))), // EPERM
            Barrier::Skip => Some(Ok(())),
        }
    }

    pub(super) fn skip_barrier() -> bool {
        BARRIER.get() == Barrier::Skip
    }

    /// A hook the owner's fast path runs between its check of `owner` and its store, on the
    /// thread that set it ([`set_hook`]); `HOOKED` keeps it one relaxed load elsewhere.
    static HOOKED: AtomicBool = AtomicBool::new(false);
    thread_local! {
        static HOOK: Cell<Option<Box<dyn FnOnce()>>> = const { Cell::new(None) };
    }

    fn set_hook(f: impl FnOnce() + 'static) {
        HOOK.set(Some(Box::new(f)));
        HOOKED.store(true, Ordering::SeqCst);
    }

    pub(super) fn before_owner_store(_: &Guard) {
        if HOOKED.load(Ordering::Relaxed) {
            if let Some(f) = HOOK.take() {
                f();
            }
        }
    }

    /// Whether guards made by `Guard::new` are biased here.
    pub(crate) fn biased() -> bool {
        barrier::available()
    }

    type MakeGuard = fn() -> Guard;

    /// The two modes every guard test runs in: biased (where the barrier exists) and
    /// compare-exchange only (forced, as on systems without a usable membarrier).
    fn modes() -> [(&'static str, MakeGuard); 2] {
        [
            ("biased", Guard::new),
            ("compare-exchange only", || Guard::with_bias(false)),
        ]
    }

    fn enter(g: &Guard) -> Option<CallGuard<'_>> {
        g.enter(|e| panic!("the barrier failed: {e}"))
    }

    /// Enters the guard and, if admitted, checks that no other holder is inside at the same time.
    fn inside(g: &Guard, count: &AtomicUsize) -> bool {
        match enter(g) {
            Some(_h) => {
                assert_eq!(
                    count.fetch_add(1, Ordering::SeqCst),
                    0,
                    "two calls inside at once"
                );
                std::hint::spin_loop();
                count.fetch_sub(1, Ordering::SeqCst);
                true
            }
            None => false,
        }
    }

    /// What the two threads' call bodies tell each other: plain flags, set while inside.
    #[derive(Default)]
    struct Inside {
        owner: AtomicBool,
        other: AtomicBool,
    }

    /// The other thread's call body: its flag set (a full barrier) for `n` pauses, watching the
    /// owner's; true if the owner was inside at the same time.
    fn other_body(inside: &Inside, n: u32) -> bool {
        inside.other.store(true, Ordering::SeqCst);
        let mut seen = false;
        for _ in 0..n {
            std::hint::spin_loop();
            seen |= inside.owner.load(Ordering::Acquire);
        }
        inside.other.store(false, Ordering::Release);
        seen
    }

    /// The owner's call body: its flag set with plain stores for `n` pauses, watching the other
    /// thread's; true if that was inside at the same time. Nothing here is a locked
    /// instruction, which would drain the owner's stores and hide what the guard lets through.
    fn owner_body(inside: &Inside, n: u32) -> bool {
        inside.owner.store(true, Ordering::Relaxed);
        let mut seen = false;
        for _ in 0..n {
            std::hint::spin_loop();
            seen |= inside.other.load(Ordering::Acquire);
        }
        inside.owner.store(false, Ordering::Release);
        seen
    }

    /// The call bodies of [`stress`], in pauses (~40 cycles each on older cores, ~140 on
    /// Skylake and later): the owner's short (its loop should be mostly entries), the other
    /// thread's long enough that it sees an owner's call admitted wrongly beside it.
    const OWNER_PAUSES: u32 = 2;
    const OTHER_PAUSES: u32 = 30;

    /// What [`stress`] saw.
    #[derive(Debug, Default)]
    struct Stress {
        /// Rounds run (fresh guards).
        rounds: usize,
        /// Calls that found another call inside.
        overlaps: usize,
        /// The other thread's one call per round: admitted (else refused).
        admitted: usize,
        /// The owner's admitted calls over all rounds.
        owner_calls: usize,
        /// Times the revoker was told the barrier failed.
        barrier_failures: usize,
    }

    /// Pins the calling thread to the `nth` CPU it may run on (none if there are fewer CPUs)
    /// and returns the mask it had: [`stress`] keeps its two threads on two CPUs, where the
    /// scheduler would often queue them on one, where they never race.
    #[cfg(target_os = "linux")]
    fn pin(nth: usize) -> Option<[u64; 16]> {
        unsafe extern "C" {
            fn sched_getaffinity(pid: i32, size: usize, mask: *mut u64) -> i32;
            fn sched_setaffinity(pid: i32, size: usize, mask: *const u64) -> i32;
        }
        let mut old = [0u64; 16];
        // SAFETY: the mask buffer is 128 bytes, as passed; pid 0 is this thread.
        if unsafe { sched_getaffinity(0, 128, old.as_mut_ptr()) } != 0 {
            return None;
        }
        let cpu = (0..1024)
            .filter(|&c| old[c / 64] >> (c % 64) & 1 == 1)
            .nth(nth)?;
        let mut one = [0u64; 16];
        one[cpu / 64] = 1 << (cpu % 64);
        // SAFETY: as above.
        (unsafe { sched_setaffinity(0, 128, one.as_ptr()) } == 0).then_some(old)
    }

    #[cfg(target_os = "linux")]
    fn unpin(old: Option<[u64; 16]>) {
        unsafe extern "C" {
            fn sched_setaffinity(pid: i32, size: usize, mask: *const u64) -> i32;
        }
        if let Some(old) = old {
            // SAFETY: the mask buffer is 128 bytes; pid 0 is this thread.
            unsafe { sched_setaffinity(0, 128, old.as_ptr()) };
        }
    }

    #[cfg(not(target_os = "linux"))]
    fn pin(_: usize) -> Option<()> {
        None
    }

    #[cfg(not(target_os = "linux"))]
    fn unpin(_: Option<()>) {}

    /// Fresh guards made by `make` on this thread (the owner), one per round, for at most
    /// `rounds` rounds and `budget` of time. Per guard the owner hammers its fast path while
    /// another thread (its barrier doing `barrier`) enters once, after a random number of
    /// pauses, and stays inside for [`OTHER_PAUSES`]; each side's call body watches for the
    /// other's ([`owner_body`], [`other_body`]) and counts the overlaps. Both threads spin while
    /// they wait for each other: they race only while both run.
    fn stress(
        rounds: usize,
        budget: std::time::Duration,
        make: MakeGuard,
        barrier: Barrier,
    ) -> Stress {
        use std::sync::atomic::AtomicPtr;
        const STOP: usize = usize::MAX;
        let slot = AtomicPtr::<Guard>::new(std::ptr::null_mut());
        let go = AtomicUsize::new(0);
        let done = AtomicUsize::new(0);
        let inside = Inside::default();
        let overlaps = AtomicUsize::new(0);
        let mut out = Stress::default();
        let t0 = std::time::Instant::now();
        std::thread::scope(|s| {
            let other = s.spawn(|| {
                pin(1);
                set_barrier(barrier);
                let (mut admitted, mut failures) = (0, 0);
                let mut rng: u64 = 0x9e37_79b9_7f4a_7c15;
                for r in 1.. {
                    let seen = loop {
                        match go.load(Ordering::Acquire) {
                            n if n == r || n == STOP => break n,
                            _ => std::hint::spin_loop(),
                        }
                    };
                    if seen == STOP {
                        break;
                    }
                    // SAFETY: the owner published a live guard for round `r` and keeps it
                    // alive until `done == r`.
                    let g = unsafe { &*slot.load(Ordering::Acquire) };
                    rng ^= rng << 13;
                    rng ^= rng >> 7;
                    rng ^= rng << 17;
                    for _ in 0..rng % 64 {
                        std::hint::spin_loop();
                    }
                    if let Some(_h) = g.enter(|_| failures += 1) {
                        admitted += 1;
                        if other_body(&inside, OTHER_PAUSES) {
                            overlaps.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                    done.store(r, Ordering::Release);
                }
                (admitted, failures)
            });
            let mask = pin(0);
            for r in 1..=rounds {
                let g = make();
                slot.store(&g as *const Guard as *mut Guard, Ordering::Release);
                go.store(r, Ordering::Release);
                while done.load(Ordering::Acquire) != r {
                    if let Some(_h) = enter(&g) {
                        out.owner_calls += 1;
                        if owner_body(&inside, OWNER_PAUSES) {
                            overlaps.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                }
                // After the other thread's call, the guard is shared and still excludes.
                assert!(enter(&g).is_some(), "round {r}: the guard stayed locked");
                assert_eq!(g.owner.load(Ordering::Relaxed), REVOKED, "round {r}");
                out.rounds = r;
                if t0.elapsed() > budget {
                    break;
                }
            }
            unpin(mask);
            go.store(STOP, Ordering::Release);
            (out.admitted, out.barrier_failures) = other.join().unwrap();
        });
        out.overlaps = overlaps.into_inner();
        out
    }

    #[test]
    fn thread_ids_are_per_thread_and_stable() {
        let me = thread_id();
        assert_eq!(me, thread_id());
        if !barrier::available() {
            return; // no bias, no thread ids
        }
        assert!(me > REVOKED);
        let others: Vec<usize> = (0..4)
            .map(|_| std::thread::spawn(thread_id))
            .map(|t| t.join().unwrap())
            .collect();
        // Threads alive at the same time have different ids (the spawned ones ran one by one
        // or together; each differs from this one, which is alive throughout).
        assert!(others.iter().all(|&t| t != me));
    }

    #[test]
    fn the_creator_owns_the_guard_where_the_barrier_exists() {
        let g = Guard::new();
        let owner = g.owner.load(Ordering::Relaxed);
        if barrier::available() {
            assert_eq!(owner, thread_id());
        } else {
            assert_eq!(owner, REVOKED);
        }
        eprintln!("membarrier available: {}", barrier::available());
        assert_eq!(
            Guard::with_bias(false).owner.load(Ordering::Relaxed),
            REVOKED
        );
    }

    /// Issue 20 point 4: the variadic syscall is called with `long`s and its `long` result is
    /// read whole: membarrier's QUERY returns the bit mask of the commands the kernel supports,
    /// which includes the two the guard uses wherever registration succeeded.
    #[cfg(all(
        target_os = "linux",
        target_arch = "x86_64",
        target_pointer_width = "64"
    ))]
    #[test]
    fn membarrier_query_lists_the_commands_the_guard_uses() {
        let Ok(mask) = barrier::membarrier(barrier::MEMBARRIER_CMD_QUERY) else {
            assert!(!barrier::available(), "registered without QUERY");
            return;
        };
        let used = barrier::MEMBARRIER_CMD_PRIVATE_EXPEDITED
            | barrier::MEMBARRIER_CMD_REGISTER_PRIVATE_EXPEDITED;
        assert_eq!(mask & used == used, barrier::available(), "mask {mask:#x}");
        // No bit the kernel could not have set (commands are below 1 << 16).
        assert_eq!(mask >> 16, 0, "mask {mask:#x}");
    }

    /// Issue 20 point 2: a nested call (from a logger or step-finished callback, on the thread
    /// of the call) is refused without revoking the bias.
    #[test]
    fn a_nested_call_is_refused_and_the_owner_keeps_the_bias() {
        for (mode, make) in modes() {
            let g = make();
            let before = g.owner.load(Ordering::Relaxed);
            let h = enter(&g).expect("first call");
            assert!(enter(&g).is_none(), "{mode}: a nested call is concurrent");
            assert_eq!(g.owner.load(Ordering::Relaxed), before, "{mode}: bias lost");
            drop(h);
            let h = enter(&g).expect("the next call");
            assert!(g.issued(&h));
            if before != REVOKED {
                assert!(
                    std::ptr::eq(h.0, &g.owner_busy),
                    "{mode}: not the fast path"
                );
            }
        }
    }

    #[test]
    fn a_call_from_another_thread_during_the_owners_is_refused_then_admitted() {
        for (mode, make) in modes() {
            let g = make();
            let held = enter(&g).expect("the owner's call");
            std::thread::scope(|s| {
                assert!(s.spawn(|| enter(&g).is_none()).join().unwrap(), "{mode}");
            });
            // Revoked now: the owner's next call takes the shared path, so it too is refused
            // while its first call runs.
            assert!(enter(&g).is_none(), "{mode}");
            drop(held);
            std::thread::scope(|s| {
                assert!(s.spawn(|| enter(&g).is_some()).join().unwrap(), "{mode}");
            });
            assert!(enter(&g).is_some(), "{mode}");
            assert_eq!(g.owner.load(Ordering::Relaxed), REVOKED, "{mode}");
        }
    }

    /// The time [`stress`] gets: `HOVERLOAD_GUARD_STRESS_SECONDS`, else `default`.
    fn budget(default: f64) -> std::time::Duration {
        let s = std::env::var("HOVERLOAD_GUARD_STRESS_SECONDS")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(default);
        std::time::Duration::from_secs_f64(s)
    }

    /// The stress test of issue 20, in both modes: no overlap. It can fail: with the
    /// revoker's barrier deleted it finds overlapping calls (the figures are in ARCHITECTURE.md;
    /// `stress_finds_overlaps_without_the_barrier` repeats that without editing the code). Four
    /// seconds biased, one compare-exchange only: how many rounds that is depends on the load
    /// of the machine (the two threads race only while both run), and so does its power.
    #[test]
    fn fresh_guards_revoked_while_the_owner_hammers_never_overlap() {
        for (mode, make) in modes() {
            let t0 = std::time::Instant::now();
            let seconds = if mode == "biased" { 4.0 } else { 1.0 };
            let s = stress(1_000_000, budget(seconds), make, Barrier::Real);
            eprintln!("{mode}: {s:?} in {:.2?}", t0.elapsed());
            assert_eq!(s.overlaps, 0, "{mode}: {s:?}");
            assert_eq!(s.barrier_failures, 0, "{mode}");
            assert!(s.admitted > 0 && s.owner_calls > 0, "{mode}: {s:?}");
        }
    }

    /// The stress test with the barrier left out (`Barrier::Skip`, as if the call were
    /// deleted) finds overlaps. Ignored by default: it asserts that a race is seen within
    /// the budget (60 s), which is likely, not certain, and takes long on a loaded machine:
    /// `cargo test -p hoverload --lib ffi::guard -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn stress_finds_overlaps_without_the_barrier() {
        if !barrier::available() {
            return;
        }
        let t0 = std::time::Instant::now();
        let s = stress(10_000_000, budget(60.0), Guard::new, Barrier::Skip);
        eprintln!("barrier skipped: {s:?} in {:.2?}", t0.elapsed());
        assert!(s.overlaps > 0, "{s:?}");
    }

    /// The window the owner's re-check closes, made deterministic: another thread revokes the
    /// bias and enters between the owner's check of `owner` and its store of `owner_busy`
    /// (a test hook at exactly that point). The re-check sees the revocation and sends the
    /// owner to the shared path, where it is refused; without the re-check both would be in.
    /// (The stress test cannot hit this window: 0 overlaps in 4,785 rounds without the
    /// re-check.)
    #[test]
    fn a_revocation_between_the_owners_check_and_its_store_is_seen_by_the_re_check() {
        use std::sync::mpsc::channel;
        if !barrier::available() {
            return;
        }
        let g = Guard::new();
        let (go_tx, go_rx) = channel::<()>();
        let (in_tx, in_rx) = channel::<bool>();
        let (leave_tx, leave_rx) = channel::<()>();
        let g = &g;
        std::thread::scope(|s| {
            s.spawn(move || {
                go_rx.recv().unwrap();
                let held = enter(g);
                in_tx.send(held.is_some()).unwrap();
                let _ = leave_rx.recv();
            });
            // Dropped on a failed assertion too, which lets the other thread go.
            let leave = leave_tx;
            set_hook(move || {
                go_tx.send(()).unwrap();
                assert!(in_rx.recv().unwrap(), "the other thread was refused");
            });
            let owner = enter(g);
            HOOKED.store(false, Ordering::SeqCst);
            assert!(
                owner.is_none(),
                "the owner entered beside the other thread's call"
            );
            assert_eq!(g.owner.load(Ordering::Relaxed), REVOKED);
            assert!(
                !g.owner_busy.load(Ordering::Relaxed),
                "the owner's store was not undone"
            );
            leave.send(()).unwrap();
        });
        assert!(enter(g).is_some());
    }

    /// Issue 20 point 1: a barrier that fails after registration is reported to the revoker
    /// (once), the bias is revoked anyway (never left at REVOKING), the refusal is for the
    /// owner's running call only, and every later call takes the compare-exchange path.
    #[test]
    fn a_failed_barrier_is_reported_and_falls_back_to_the_shared_path() {
        if !barrier::available() {
            return; // nothing is biased: no barrier to fail
        }
        let g = Guard::new();
        let held = enter(&g).expect("the owner's call");
        let failures = AtomicUsize::new(0);
        let other = |expect_admitted: bool| {
            std::thread::scope(|s| {
                s.spawn(|| {
                    set_barrier(Barrier::Fail);
                    let r = g.enter(|e| {
                        assert_eq!(e.raw_os_error(), Some(1));
                        failures.fetch_add(1, Ordering::SeqCst);
                    });
                    assert_eq!(r.is_some(), expect_admitted);
                });
            })
        };
        other(false); // the owner is inside: refused, but after the fallback
        assert_eq!(failures.load(Ordering::SeqCst), 1);
        assert_eq!(g.owner.load(Ordering::Relaxed), REVOKED);
        drop(held);
        other(true); // no barrier needed any more
        assert_eq!(failures.load(Ordering::SeqCst), 1);
        assert!(enter(&g).is_some(), "the owner, on the shared path");
        // And under load: fresh guards, each revoked by a failing barrier, never overlap.
        let s = stress(30, std::time::Duration::MAX, Guard::new, Barrier::Fail);
        assert_eq!(s.overlaps, 0, "{s:?}");
        assert_eq!(s.barrier_failures, 30, "{s:?}");
    }

    #[test]
    fn contended_shared_path_excludes() {
        for (mode, make) in modes() {
            let g = Arc::new(make());
            let count = Arc::new(AtomicUsize::new(0));
            let threads: Vec<_> = (0..4)
                .map(|_| {
                    let (g, c) = (g.clone(), count.clone());
                    std::thread::spawn(move || (0..20_000).filter(|_| inside(&g, &c)).count())
                })
                .collect();
            let mut own = 0;
            for _ in 0..20_000 {
                own += inside(&g, &count) as usize;
            }
            let total: usize = threads
                .into_iter()
                .map(|t| t.join().unwrap())
                .sum::<usize>()
                + own;
            assert!(total > 0, "{mode}");
        }
    }
}
