//! Process-wide settings of the command-line tools (`isph`, `compare`, `openfoam_cases`).

/// A step allocates and frees arrays of the particle count (neighbour lists, matrices, fields).
/// glibc hands arrays above its mmap threshold back to the kernel on free, so every step
/// page-faults them in again: measured on the paper's mud dam break to 0.2 s, 1 thread,
/// 320,000 minor page faults and 1.6 s of system time in 10.6 s wall; with freed memory kept in
/// the heap, 4,900 faults and 0.3 s. The heap then holds the largest step's arrays until exit.
///
/// One arena for all threads: glibc gives each thread its own, and what a worker frees there
/// (the neighbour search's chunk buffers) serves only that worker's later allocations, so the
/// resident memory is the sum of every arena's own peak. Measured with `isph bench --sizes
/// 256000 --threads 2` (MALLOC_ARENA_MAX=1 in the environment): 2,697 bytes per particle with an
/// arena per thread, 2,435 with one, against a live heap peak of about 2,180 (heaptrack); the
/// step time did not change (767 and 737 ms). The threads allocate per chunk of rows, not per
/// element, so they rarely wait for each other.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn keep_freed_memory() {
    const ONE_GIB: libc::c_int = 1 << 30;
    // SAFETY: mallopt only sets allocator parameters; called once before any thread starts
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, ONE_GIB);
        libc::mallopt(libc::M_TRIM_THRESHOLD, ONE_GIB);
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn keep_freed_memory() {}

/// Rust ignores SIGPIPE, so a `println!` to a closed pipe (`isph run ... | head -1`) panics with
/// "failed printing to stdout: Broken pipe". The default action ends the process quietly
/// instead, as other command-line tools do. A run it ends is a killed run: what it wrote is whole
/// (`output::write_atomic`), and its last checkpoint resumes it.
#[cfg(unix)]
pub fn exit_quietly_on_closed_pipe() {
    // SAFETY: restores the default disposition of one signal; called once at start-up
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
pub fn exit_quietly_on_closed_pipe() {}
