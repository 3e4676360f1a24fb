//! The memory a particle ensemble needs, estimated before it starts, and
//! the memory this machine has for it.
//!
//! A run holds its system ([`MemoryEstimate`]: at most ~174 bytes a rod)
//! and, from each output on, one random projection of every cluster alive
//! there (24 bytes each); a finished run keeps only its records (44 bytes a
//! join) and projections. At the end the tables are built run by run from
//! them: 64 bytes a record in `clusters.csv`'s table, 56 a projection. How
//! many clusters are alive at an output depends on α: for α ≤ ⅔ the
//! distribution scales and the clusters left at s fall as a power of s
//! ([`clusters_left`]); above ⅔ a runaway cluster takes the mass and most
//! clusters survive to every output, so every one of them is counted.
//!
//! Runs go at most as many at a time as there are threads, and fewer if
//! that many do not fit: the results do not depend on it.

use crate::problem::ParticleProblem;
use smolsed_particles::MemoryEstimate;

/// Bytes of one projection while a run holds it (mass, D, D_w).
pub const BYTES_PER_HELD_PROJECTION: u64 = 24;
/// Bytes of one projection in the projections table (run, t, cluster,
/// mass, D, D_w, D_w/D).
pub const BYTES_PER_PROJECTION_ROW: u64 = 56;
/// Bytes of one record in the clusters table (run, t, mass, rods, R_g,
/// r_enc, the parents' masses).
pub const BYTES_PER_CLUSTER_ROW: u64 = 64;
/// Bytes of one record while a run holds it.
pub const BYTES_PER_HELD_RECORD: u64 = 44;
/// Address space a thread reserves beyond what it uses (the allocator's
/// per-thread arena, 64 MiB on 64-bit glibc, and its stack).
pub const ADDRESS_SPACE_PER_THREAD: u64 = 66 << 20;

/// The share of the initial clusters alive at s (monomer units) for
/// α ≤ ⅔: an upper bound A s^−β on measured runs, with the smallest β
/// (the slowest fall, at α = 0.65: the share 0.67, 0.57, 0.46, 0.36 at
/// s = 10, 25, 75, 200 with 125 000 rods) and the largest A over them and
/// α = 0.6 with 1.6·10⁷ rods (0.53 at s = 20 … 0.036 at s = 25 600);
/// checked against runs at α = 0.4, 0.6 and 0.65 by the particle tests.
/// (An earlier bound, 1.6 s^−½, fell below the measured share by up to
/// 3× and the estimate of 1.6·10⁷ rods with it.) 1 for α > ⅔, where the
/// largest cluster runs away with the mass and most clusters are left at
/// every output.
pub fn clusters_left(alpha: f64, s: f64) -> f64 {
    if alpha > 2.0 / 3.0 {
        return 1.0;
    }
    (CLUSTERS_LEFT_A / s.powf(CLUSTERS_LEFT_BETA)).min(1.0)
}

/// The prefactor of [`clusters_left`].
pub const CLUSTERS_LEFT_A: f64 = 1.4;
/// The exponent of [`clusters_left`].
pub const CLUSTERS_LEFT_BETA: f64 = 0.25;

/// Hands the memory freed since the last call back to the system (glibc's
/// `malloc_trim`; nothing elsewhere). A finished run frees its system —
/// millions of rod lists of a few hundred bytes, which glibc keeps in its
/// heap for reuse — just before the tables are built in large new blocks
/// that cannot reuse them: without this the resident memory at the tables
/// is the system's and the tables' together (4·10⁶ rods at α = 0.6 to
/// s = 6400: a peak of 1.23 GB against 0.79 GB while running).
pub fn release_freed() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        unsafe extern "C" {
            fn malloc_trim(pad: usize) -> i32;
        }
        // SAFETY: malloc_trim only returns free pages of glibc's heaps to
        // the kernel; it takes no pointer and has no precondition
        unsafe {
            malloc_trim(0);
        }
    }
}

/// What a particle ensemble needs, before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnsembleMemory {
    /// Runs at a time.
    pub at_once: usize,
    /// One run's system.
    pub run: MemoryEstimate,
    /// Projections a run records over its outputs (estimated).
    pub projections: u64,
    /// Resident bytes while the runs go.
    pub running: u64,
    /// Resident bytes while the tables are built.
    pub tables: u64,
    /// The larger of the two.
    pub peak: u64,
    /// Address space at the peak (the records' reserved room and the
    /// threads' arenas added).
    pub address_space: u64,
}

impl EnsembleMemory {
    /// The estimate for `plan` with `at_once` runs at a time on `threads`
    /// threads.
    pub fn of(plan: &ParticleProblem, at_once: usize, threads: usize) -> Self {
        let run = MemoryEstimate::of(&super::particles::config(plan));
        let n = plan.monomers as f64;
        let projections: u64 = plan
            .s_values
            .iter()
            // the share left is fitted from the 1:2 start's s0 = 5/3: a
            // spectrum start of larger s0 is that much earlier at a given s
            .map(|&s| match plan.start {
                Some(_) => s * (5.0 / 3.0) / plan.s0(),
                None => s,
            })
            .map(|s| (n * clusters_left(plan.alpha, s)).ceil() as u64)
            .sum();
        let runs = plan.runs as u64;
        let at_once = at_once.clamp(1, plan.runs.max(1)) as u64;
        let records = plan.monomers.saturating_sub(1) as u64;
        let finished = records * BYTES_PER_HELD_RECORD + projections * BYTES_PER_HELD_PROJECTION;
        let running = at_once * (run.peak + projections * BYTES_PER_HELD_PROJECTION)
            + (runs - at_once) * finished;
        let tables = runs
            * (records * BYTES_PER_CLUSTER_ROW + projections * BYTES_PER_PROJECTION_ROW)
            + finished
            + MemoryEstimate::FIXED;
        let peak = running.max(tables);
        let address_space =
            peak + at_once * run.records + (threads as u64 + 1) * ADDRESS_SPACE_PER_THREAD;
        EnsembleMemory {
            at_once: at_once as usize,
            run,
            projections,
            running,
            tables,
            peak,
            address_space,
        }
    }

    /// The most runs at a time (up to `threads`) whose estimate fits in
    /// `available`, with the estimate; `None` if even one run at a time
    /// does not fit.
    pub fn fitting(plan: &ParticleProblem, threads: usize, available: &Available) -> (Self, bool) {
        let mut at_once = threads.clamp(1, plan.runs.max(1));
        loop {
            let e = Self::of(plan, at_once, threads);
            if available.fits(&e) {
                return (e, true);
            }
            if at_once == 1 {
                return (e, false);
            }
            at_once -= 1;
        }
    }
}

/// The memory this process can have: the least of the machine's available
/// memory (MemAvailable of /proc/meminfo), what its control group's limit
/// leaves, and the address-space limit (`ulimit -v`, the soft limit of
/// /proc/self/limits). `None` where a source is absent or unlimited.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Available {
    /// MemAvailable, bytes.
    pub mem_available: Option<u64>,
    /// The control group's limit less its usage, bytes.
    pub cgroup: Option<u64>,
    /// The address-space limit, bytes.
    pub address_space: Option<u64>,
}

impl Available {
    /// This machine's, now.
    pub fn now() -> Self {
        Available {
            mem_available: mem_available(),
            cgroup: cgroup_room(),
            address_space: address_space_limit(),
        }
    }

    /// The resident memory available: the smaller of MemAvailable and the
    /// control group's room.
    pub fn resident(&self) -> Option<u64> {
        match (self.mem_available, self.cgroup) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Whether the estimate fits: its resident peak in the resident memory
    /// available, its address space under the limit.
    pub fn fits(&self, e: &EnsembleMemory) -> bool {
        self.resident().is_none_or(|r| e.peak <= r)
            && self.address_space.is_none_or(|l| e.address_space <= l)
    }

    /// The sources, for a message: `MemAvailable 21.2 GiB, address-space
    /// limit 3.8 GiB`.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(b) = self.mem_available {
            parts.push(format!("MemAvailable {}", gib(b)));
        }
        if let Some(b) = self.cgroup {
            parts.push(format!("the control group's limit leaves {}", gib(b)));
        }
        if let Some(b) = self.address_space {
            parts.push(format!("address-space limit {}", gib(b)));
        }
        if parts.is_empty() {
            "no limit known".into()
        } else {
            parts.join(", ")
        }
    }
}

/// Bytes as GiB with two decimals.
pub fn gib(bytes: u64) -> String {
    format!("{:.2} GiB", bytes as f64 / (1u64 << 30) as f64)
}

fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A limit file's value; `None` for "max" or the "no limit" of cgroup v1
/// (a number near 2⁶³).
fn limit_value(text: &str) -> Option<u64> {
    let v: u64 = text.trim().parse().ok()?;
    (v < 1 << 62).then_some(v)
}

fn read_number(path: &std::path::Path) -> Option<u64> {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.trim().parse().ok())
}

/// The control group's memory limit less its usage (cgroup v2
/// `memory.max` − `memory.current`, or v1 `memory.limit_in_bytes` −
/// `memory.usage_in_bytes`), from the group of /proc/self/cgroup.
fn cgroup_room() -> Option<u64> {
    let groups = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let root = std::path::Path::new("/sys/fs/cgroup");
    for line in groups.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        let rel = path.trim_start_matches('/');
        let (dir, limit, usage) = if controllers.is_empty() {
            (root.join(rel), "memory.max", "memory.current")
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                root.join("memory").join(rel),
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
            )
        } else {
            continue;
        };
        let Some(l) = std::fs::read_to_string(dir.join(limit))
            .ok()
            .and_then(|t| limit_value(&t))
        else {
            continue;
        };
        let used = read_number(&dir.join(usage)).unwrap_or(0);
        return Some(l.saturating_sub(used));
    }
    None
}

/// The soft address-space limit of this process (`Max address space` of
/// /proc/self/limits), `None` when unlimited.
fn address_space_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::RunOptions;

    fn plan(monomers: i64, runs: i64, alpha: f64, s: Vec<f64>) -> ParticleProblem {
        ParticleProblem::resolve(&RunOptions {
            monomers: Some(monomers),
            runs: Some(runs),
            alpha: Some(alpha),
            s_values: Some(s),
            ..Default::default()
        })
        .unwrap()
    }

    /// The parts add up as the module says: a run's system at its peak and
    /// its projections while it runs, records and projections of the runs
    /// finished, the tables at the end; one run at a time needs less than
    /// two; above α = ⅔ every cluster counts at every output.
    #[test]
    fn the_estimate_is_the_sum_of_its_parts() {
        let p = plan(1_000_000, 4, 0.6, vec![100.0, 400.0]);
        let e2 = EnsembleMemory::of(&p, 2, 2);
        let e1 = EnsembleMemory::of(&p, 1, 2);
        // 1.4 s^-¼ at s = 100 and 400: 1.4/√10 and 1.4/√20
        let proj =
            (1e6 * 1.4 / 10f64.sqrt()).ceil() as u64 + (1e6 * 1.4 / 20f64.sqrt()).ceil() as u64;
        assert_eq!(e2.projections, proj);
        let finished = 999_999 * 44 + proj * 24;
        assert_eq!(e2.running, 2 * (e2.run.peak + proj * 24) + 2 * finished);
        assert_eq!(e1.running, e1.run.peak + proj * 24 + 3 * finished);
        assert_eq!(
            e2.tables,
            4 * (999_999 * 64 + proj * 56) + finished + MemoryEstimate::FIXED
        );
        assert!(e1.peak < e2.peak);
        let high = plan(1_000_000, 4, 0.8, vec![100.0, 400.0]);
        assert_eq!(EnsembleMemory::of(&high, 2, 2).projections, 2_000_000);
    }

    /// Fewer runs at a time when that many do not fit; none when one does
    /// not; the address-space limit counts the reserved room.
    #[test]
    fn runs_go_as_many_at_a_time_as_fit() {
        let p = plan(1_000_000, 4, 0.6, vec![100.0, 400.0]);
        let (one, two) = (EnsembleMemory::of(&p, 1, 2), EnsembleMemory::of(&p, 2, 2));
        let room = |b: u64| Available {
            mem_available: Some(b),
            ..Default::default()
        };
        assert_eq!(EnsembleMemory::fitting(&p, 2, &room(two.peak)), (two, true));
        assert_eq!(
            EnsembleMemory::fitting(&p, 2, &room(two.peak - 1)),
            (one, true)
        );
        assert_eq!(
            EnsembleMemory::fitting(&p, 2, &room(one.peak - 1)),
            (one, false)
        );
        let limited = Available {
            address_space: Some(one.peak),
            ..Default::default()
        };
        assert!(
            !limited.fits(&one),
            "the address space exceeds the resident peak"
        );
        assert!(one.address_space > one.peak + one.run.records);
    }

    #[test]
    fn limits_are_read_as_numbers_and_no_limit_as_none() {
        assert_eq!(limit_value("4294967296\n"), Some(4 << 30));
        assert_eq!(limit_value("max\n"), None);
        assert_eq!(limit_value("9223372036854771712"), None);
        let a = Available::now();
        assert!(a.mem_available.is_some_and(|b| b > 0), "{a:?}");
        assert_eq!(gib(3 << 29), "1.50 GiB");
    }
}
