//! Domain decomposition (src/decomp.rs): a grid cut along x or y into blocks with deep
//! halos, stepping in lockstep in one process, ends every step with the owned cells of
//! every grid array, scratch included, bitwise the undivided run's: in f32 and f64, 1D,
//! planar and axisymmetric 2D, one to four materials with void, strength and damage,
//! quiet-tile skipping on, for 2 to 6 blocks (some ending in a partial tile).

mod common;
use ballista::decomp::Decomposed;
use ballista::real::Real;
use ballista::solver::{Backend, CpuBackend};
use common::*;

fn check<R: Real>(deck: &str, sets: &[&str], steps: u64, blocks: &[usize], axis: usize) {
    let s = scene(deck, sets);
    let t_end = s.deck.time.t_end_s;
    let mut whole = CpuBackend::<R>::new(&s);
    whole.advance_to(t_end, steps);
    let step = whole.control().step;
    let want: Vec<(String, Vec<R>)> = whole
        .f
        .arrays()
        .into_iter()
        .map(|(n, b)| (n.to_string(), b.to_vec()))
        .collect();
    for &n in blocks {
        let mut d = Decomposed::<R>::new(&s, n, axis).unwrap_or_else(|e| panic!("{deck}: {e}"));
        d.advance_to(t_end, steps);
        assert_eq!(d.blocks[0].backend.control().step, step, "{deck}: steps");
        let got = d.owned_arrays();
        // Every array on the grid (not the boundary books) is compared.
        let n_grid = s.layout.n;
        let on_grid = want
            .iter()
            .filter(|(k, v)| !v.is_empty() && v.len() % n_grid == 0 && k != "bflux" && k != "bnode")
            .count();
        assert_eq!(got.len(), on_grid, "{deck}: arrays compared");
        for (name, v) in &got {
            let w = &want.iter().find(|(k, _)| k == name).expect("array").1;
            assert_eq!(v.len(), w.len(), "{deck}, {n} blocks: {name} length");
            let bad = v
                .iter()
                .zip(w)
                .position(|(a, b)| a.to_bits64() != b.to_bits64());
            assert!(
                bad.is_none(),
                "{deck}, {n} blocks along axis {axis}, {steps} steps: {name} differs at entry {bad:?}"
            );
        }
        println!(
            "{deck} {sets:?}: {n} blocks along {}, {step} steps, {} arrays bitwise equal",
            ["x", "y"][axis],
            got.len()
        );
    }
}

trait Bits {
    fn to_bits64(self) -> u64;
}
impl<R: Real> Bits for R {
    fn to_bits64(self) -> u64 {
        let b = bytemuck::bytes_of(&self);
        let mut x = [0u8; 8];
        x[..b.len()].copy_from_slice(b);
        u64::from_le_bytes(x)
    }
}

#[test]
fn blocks_end_bitwise_as_the_whole_grid() {
    // SS109 on 5.0 mm (axisymmetric, four materials with strength and damage, void,
    // clamped rim, transmitting ends): the bullet crosses the cuts along y; along x the
    // cuts run through the plate and the bullet's radius, the axis in the first block.
    let coarse = ["grid.cells=[30, 120]"];
    check::<f32>("ballistic/ss109_on_5.0mm.toml", &coarse, 300, &[2, 3, 5], 1);
    check::<f64>("ballistic/ss109_on_5.0mm.toml", &coarse, 150, &[3], 1);
    check::<f32>("ballistic/ss109_on_5.0mm.toml", &[], 200, &[2, 4], 0);
    check::<f64>("ballistic/ss109_on_5.0mm.toml", &[], 100, &[3], 0);
    // Planar, one material in void, a velocity side (a partial last tile both ways).
    let grid = ["grid.cells=[81, 41]"];
    check::<f32>("void_block.toml", &grid, 200, &[2, 3], 1);
    check::<f32>("void_block.toml", &grid, 200, &[2, 6], 0);
    // A disc carried through void (planar, transport across the cuts).
    check::<f32>("translate_disc.toml", &[], 106, &[2, 4], 1);
    check::<f32>("translate_disc.toml", &[], 106, &[3], 0);
    // The Taylor bar in air (axisymmetric, strength, two materials, no void).
    check::<f32>("taylor_4340_air.toml", &[], 200, &[3], 1);
    check::<f32>("taylor_4340_air.toml", &[], 200, &[2], 0);
    // 1D: copper onto aluminium (two materials, strength), and Sod (one gas, the row
    // loops), cut along x.
    check::<f32>("impact_cu_al.toml", &[], 300, &[2, 3], 0);
    check::<f64>("sod.toml", &[], 200, &[2, 4], 0);
}

#[test]
fn a_halo_carries_the_state_a_step_reads_first() {
    // From the pass table: the arrays whose first access in a step is a read.
    for (deck, sets) in [
        (
            "ballistic/ss109_on_5.0mm.toml",
            &["grid.cells=[30, 120]"][..],
        ),
        ("void_block.toml", &[][..]),
        ("taylor_4340_air.toml", &[][..]),
    ] {
        let s = scene(deck, sets);
        let b = CpuBackend::<f32>::new(&s);
        let inputs = ballista::decomp::step_inputs(&b.schedule, &b.layout);
        println!("{deck}: {inputs:?}");
        for must in ["vf0", "rho0", "e0", "ux0", "uy0"] {
            assert!(
                inputs.contains(&must),
                "{deck}: {must} not an input: {inputs:?}"
            );
        }
    }
}
