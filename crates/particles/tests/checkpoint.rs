//! A simulation saved and restored mid-run continues exactly as the one that
//! was never stopped: same records, same clusters, same counters.

use rand::SeedableRng;
use smolsed_particles::{Monomer, Simulation};

fn run_to(sim: &mut Simulation, collisions: u64) {
    while sim.counters().collisions < collisions {
        sim.step();
    }
}

#[test]
fn a_restored_simulation_continues_bit_for_bit() {
    let rng = || rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(77);
    let mut straight = Simulation::new(Monomer::Rosettes, 3000, 0.55, 1.0, rng());
    run_to(&mut straight, 2500);

    let mut first = Simulation::new(Monomer::Rosettes, 3000, 0.55, 1.0, rng());
    run_to(&mut first, 1200);
    let bytes = postcard::to_allocvec(&first).unwrap();
    drop(first);
    let mut resumed: Simulation = postcard::from_bytes(&bytes).unwrap();
    run_to(&mut resumed, 2500);

    assert_eq!(resumed.counters(), straight.counters());
    assert_eq!(resumed.t().to_bits(), straight.t().to_bits());
    assert_eq!(resumed.records(), straight.records());
    let (a, b): (Vec<_>, Vec<_>) = (resumed.live().collect(), straight.live().collect());
    assert_eq!(a, b);
}
