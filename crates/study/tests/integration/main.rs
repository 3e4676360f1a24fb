//! The integration tests of this crate, one module per file, linked into one
//! binary so that their tests share the cores (`cargo test --test integration MODULE::`).

mod columns;
mod library;

use smolsed_study::{ParticleProblem, RunData, RunOptions};

/// The particle run of options `o` in memory, as a front end makes it: no
/// checkpoints, no deadline, no progress and no images.
fn particles_in_memory(o: &RunOptions) -> RunData {
    let plan = ParticleProblem::resolve(o).unwrap();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let ctl = smolsed_study::engines::particles::Control {
        checkpoints: None,
        every: None,
        deadline: None,
        stop: &stop,
        progress: &|_| {},
        images: None,
    };
    smolsed_study::run_particles(&plan, None, &ctl, vec![]).unwrap()
}
