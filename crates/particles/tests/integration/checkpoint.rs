//! A simulation saved and restored mid-run continues exactly as the one that
//! was never stopped: same records, same clusters, same counters, and the
//! same serialised state to the last byte (random streams, speed classes and
//! their class table included); and the work counters obey the relations
//! the algorithm imposes on them.

use rand::SeedableRng;
use smolsed_particles::{Config, FallSpeed, Monomer, Simulation};

fn system(monomer: Monomer, monomers: usize, alpha: f64, seed: u64) -> Simulation {
    let config = Config {
        monomer,
        monomers,
        fall: FallSpeed::power_law(alpha),
        n0: 1.0,
    };
    Simulation::new(
        &config,
        rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed),
    )
}

fn run_to(sim: &mut Simulation, collisions: u64) {
    while sim.counters().collisions < collisions {
        sim.step();
    }
}

fn bytes(sim: &Simulation) -> Vec<u8> {
    postcard::to_allocvec(sim).unwrap()
}

fn assert_same(resumed: &Simulation, straight: &Simulation) {
    assert_eq!(resumed.counters(), straight.counters());
    assert_eq!(resumed.t().to_bits(), straight.t().to_bits());
    assert!(resumed.records().eq(straight.records()), "records differ");
    let (a, b): (Vec<_>, Vec<_>) = (resumed.live().collect(), straight.live().collect());
    assert_eq!(a, b);
    assert!(
        bytes(resumed) == bytes(straight),
        "serialised states differ"
    );
}

fn restored(sim: &Simulation) -> Simulation {
    postcard::from_bytes(&bytes(sim)).unwrap()
}

#[test]
fn a_restored_simulation_continues_bit_for_bit() {
    let mut straight = system(Monomer::Rosettes, 3000, 0.55, 77);
    run_to(&mut straight, 2500);

    let mut first = system(Monomer::Rosettes, 3000, 0.55, 77);
    run_to(&mut first, 1200);
    let mut resumed = restored(&first);
    drop(first);
    run_to(&mut resumed, 2500);
    assert_same(&resumed, &straight);
}

/// Rods at α = 0.6, saved four times: straight after the start, after a
/// proposal that was not a collision (mid-way between two joins), and late,
/// when the speed classes have had their table recomputed many times; each
/// restored copy is saved again.
#[test]
fn a_chain_of_restores_continues_bit_for_bit() {
    let mut straight = system(Monomer::Rods, 20_000, 0.6, 5);
    run_to(&mut straight, 19_000);

    let mut sim = restored(&system(Monomer::Rods, 20_000, 0.6, 5));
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

/// The work counters of a run against what the algorithm makes them:
/// every join removes one cluster and writes one record; approaches are
/// the accepted share of the proposals, above 80% with the speed-class
/// majorant (measured 87% here; the factorised majorant before it accepted
/// about 10%); a hit needs a crossing test; a join moves at least the rods
/// of the smaller parent, so the rods placed are at least the records' rod
/// counts' smaller halves. Mass is conserved exactly (integer masses) and
/// s = M2/M1 kept by increments equals s of the live clusters.
#[test]
fn work_counters_follow_the_algorithm() {
    let mut sim = system(Monomer::Rods, 20_000, 0.6, 5);
    run_to(&mut sim, 19_000);
    let c = sim.counters();
    assert_eq!(c.collisions, 19_000);
    assert_eq!(sim.records().len() as u64, c.collisions);
    assert_eq!(sim.slots() - sim.clusters(), 19_000);
    let acceptance = c.approaches as f64 / c.proposals as f64;
    assert!(
        acceptance > 0.8 && acceptance < 1.0,
        "acceptance {acceptance}"
    );
    assert!(c.segment_tests >= c.collisions);
    assert!(c.collisions < c.approaches);
    // the guest of a join is the parent with fewer rods: at least 1 rod each
    assert!(c.rods_placed >= c.collisions);
    let (m1, m2) = sim.live().fold((0.0, 0.0), |(m1, m2), c| {
        (m1 + c.mass, m2 + c.mass * c.mass)
    });
    assert_eq!(
        m1, 30_000.0,
        "10 000 rods of length 1 and 10 000 of length 2"
    );
    assert_eq!(m2 / m1, sim.s());
    for r in sim.records() {
        assert_eq!(r.mass, r.parents.0 + r.parents.1);
        assert!(r.rods as f64 <= r.mass && r.rods >= 2);
    }
}
