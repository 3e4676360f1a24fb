//! A simulation saved and restored mid-run continues exactly as the one that
//! was never stopped: same records, same clusters, same counters, and the
//! same serialised state to the last byte (random stream, speed classes,
//! their trees and class table included).

use rand::SeedableRng;
use smolsed_particles::{Monomer, Simulation};

fn run_to(sim: &mut Simulation, collisions: u64) {
    while sim.counters().collisions < collisions {
        sim.step();
    }
}

fn assert_same(resumed: &Simulation, straight: &Simulation) {
    assert_eq!(resumed.counters(), straight.counters());
    assert_eq!(resumed.t().to_bits(), straight.t().to_bits());
    assert_eq!(resumed.records(), straight.records());
    let (a, b): (Vec<_>, Vec<_>) = (resumed.live().collect(), straight.live().collect());
    assert_eq!(a, b);
    assert_eq!(
        postcard::to_allocvec(resumed).unwrap(),
        postcard::to_allocvec(straight).unwrap(),
        "serialised states differ"
    );
}

fn restored(sim: &Simulation) -> Simulation {
    let bytes = postcard::to_allocvec(sim).unwrap();
    postcard::from_bytes(&bytes).unwrap()
}

#[test]
fn a_restored_simulation_continues_bit_for_bit() {
    let rng = || rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(77);
    let mut straight = Simulation::new(Monomer::Rosettes, 3000, 0.55, 1.0, rng());
    run_to(&mut straight, 2500);

    let mut first = Simulation::new(Monomer::Rosettes, 3000, 0.55, 1.0, rng());
    run_to(&mut first, 1200);
    let mut resumed = restored(&first);
    drop(first);
    run_to(&mut resumed, 2500);
    assert_same(&resumed, &straight);
}

/// Rods at α = 0.6, saved four times: straight after the start, after a
/// proposal that was not a collision (mid-way between two joins), and late,
/// when the speed classes have had their trees rebuilt and their table
/// recomputed many times; each restored copy is saved again.
#[test]
fn a_chain_of_restores_continues_bit_for_bit() {
    let rng = || rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
    let mut straight = Simulation::new(Monomer::Rods, 20_000, 0.6, 1.0, rng());
    run_to(&mut straight, 19_000);

    let mut sim = restored(&Simulation::new(Monomer::Rods, 20_000, 0.6, 1.0, rng()));
    run_to(&mut sim, 3000);
    // a few proposals more, none of them a join
    let mut k = 0;
    while k < 7 {
        let before = sim.counters().collisions;
        sim.step();
        if sim.counters().collisions == before {
            k += 1;
        } else {
            break;
        }
    }
    let mut sim = restored(&sim);
    run_to(&mut sim, 15_000);
    let mut sim = restored(&sim);
    run_to(&mut sim, 19_000);
    assert_same(&sim, &straight);
}

/// The work counters of a fixed run, pinned so that a change of the
/// engine's behaviour shows in review; and the sampler's acceptance, which
/// the speed classes keep above 80% (the factorised majorant of before
/// accepted about 10%).
#[test]
fn work_counters_of_a_fixed_run() {
    let rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
    let mut sim = Simulation::new(Monomer::Rods, 20_000, 0.6, 1.0, rng);
    run_to(&mut sim, 19_000);
    let c = sim.counters();
    eprintln!("{c:?}");
    let acceptance = c.approaches as f64 / c.proposals as f64;
    assert!(acceptance > 0.8, "acceptance {acceptance}");
    assert_eq!(
        (
            c.proposals,
            c.approaches,
            c.collisions,
            c.segment_tests,
            c.rods_placed
        ),
        (132_434, 118_246, 19_000, 269_044, 9_686_803)
    );
}
