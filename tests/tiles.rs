//! Quiet-tile skipping (src/cpu/tiles.rs): a run that skips the tiles of untouched void
//! ends bitwise where the same run without skipping ends — every array of the solver,
//! scratch included — on decks with void of every kind the code has (axisymmetric and
//! planar, one to five materials, strength and damage, walls, an axis, clamped and
//! transmitting sides, a grid of no whole number of tiles with a velocity side switching on
//! during the run), and it does skip. On every GPU adapter the same holds, and the GPU
//! skips exactly the CPU path's tiles: the same count of live tiles, step by step summed.

mod common;
use ballista::solver::{Backend, CpuBackend};
use common::*;

/// The deck `name` with quiet-tile skipping on or off and the `sets`.
fn skip_scene(name: &str, skip: bool, sets: &[&str]) -> ballista::scene::Scene {
    let set = format!("hydro.skip_quiet_tiles={skip}");
    let mut all = vec![set.as_str()];
    all.extend_from_slice(sets);
    scene(name, &all)
}

/// The arrays after `steps` and the share of live tiles, on the GPU adapter `adapter`.
/// With skipping, the CPU path runs alongside, and after every step the GPU's live flags
/// must be the CPU's; halfway, both stop at a time half a step ahead (a step cut short,
/// then one the clock stops in, as at an output time). Returns also the steps in which
/// some tile was skipped.
fn run_gpu(
    adapter: &str,
    name: &str,
    steps: u64,
    skip: bool,
    sets: &[&str],
) -> (ballista::checkpoint::Arrays, Option<f64>, f64, u64) {
    let s = skip_scene(name, skip, sets);
    let t_end = s.deck.time.t_end_s;
    let mut g = ballista::gpu::GpuBackend::new(&s, Some(adapter)).unwrap();
    let mut c = CpuBackend::<f32>::new(&s);
    let mut skipped_steps = 0;
    for k in 0..steps {
        if k == steps / 2 {
            let ctl = c.control();
            let t_stop = ctl.t + 0.5 * ctl.dt;
            let (gs, cs) = (g.advance_to(t_stop, 5), c.advance_to(t_stop, 5));
            // One step cut short to t_stop, then one the clock stops in.
            assert_eq!(gs.step, cs.step);
            assert_eq!(
                cs.step,
                ctl.step + 1,
                "{name}: the stop took more than one step"
            );
            assert!(!gs.running && !cs.running, "{name}: the clock did not stop");
        }
        g.advance_to(t_end, 1);
        c.advance_to(t_end, 1);
        assert_eq!(g.failure(), None);
        let flags = g.tile_live_flags();
        assert_eq!(
            flags,
            c.tiles.live_flags(),
            "{name}: live tiles after step {k}"
        );
        skipped_steps += flags.iter().any(|&x| !x) as u64;
    }
    assert_eq!(g.control().step, c.control().step);
    (
        g.state_arrays(),
        g.live_tile_share(),
        c.tiles.live_share(),
        skipped_steps,
    )
}

fn run(
    name: &str,
    steps: u64,
    skip: bool,
    sets: &[&str],
) -> (ballista::checkpoint::Arrays, f64, f64) {
    let s = skip_scene(name, skip, sets);
    let mut b = CpuBackend::<f32>::new(&s);
    let t0 = std::time::Instant::now();
    b.advance_to(s.deck.time.t_end_s, steps);
    let wall = t0.elapsed().as_secs_f64();
    (b.state_arrays(), b.tiles.live_share(), wall)
}

#[test]
fn skipping_quiet_tiles_changes_no_bit() {
    // (deck, steps, most live share: 1.5× the measured 54, 57, 82, 97, –, –, 88 and 89 %,
    // capped below 1)
    for (k, (deck, steps, most_live)) in [
        ("ballistic/ss109_on_5.0mm.toml", 400, 0.8),
        ("ballistic/ss109_sheet_1.0mm_gap16_5.0mm.toml", 300, 0.85),
        ("ballistic/copper_rod_steel_axi.toml", 300, 0.99),
        ("void_block.toml", 400, 0.99),
        ("translate_disc.toml", 106, 0.99),
        ("void_block.toml", 400, 0.99),
        ("impact_cu_al.toml", 600, 0.99),
        ("ballistic/ss109_on_5.0mm.toml", 300, 0.99),
    ]
    .iter()
    .enumerate()
    {
        // The second void_block: a grid of no whole number of tiles, and a velocity side
        // that switches on during the run (its tiles and their neighbours stay live).
        // The 1D case: a copper slab that leaves the tiles it started in, through void, so
        // their ghosts go quiet (a 1D step ends by copying state copy 1 whole, ghosts
        // included, into copy 0; halo_state must not skip them there).
        let sets: &[&str] = match k {
            5 => &[
                "grid.cells=[81, 41]",
                "boundary.x_high={ velocity = -50.0, t_start = 1.0e-5 }",
            ],
            6 => &[
                "region.0.lower=[0.002]",
                "region.0.upper=[0.006]",
                "region.0.velocity=[2000.0]",
            ],
            // Four materials with a velocity side through the plate's rim: its tiles
            // count every material as live.
            7 => &["boundary.x_high={ velocity = 0.0 }"],
            _ => &[],
        };
        let (deck, steps, most_live) = (*deck, *steps, *most_live);
        let (a, share, wall_skip) = run(deck, steps, true, sets);
        let (b, share_off, wall) = run(deck, steps, false, sets);
        println!(
            "{deck}: {steps} steps, {:.0} % of the tiles live, {wall_skip:.2} s with skipping, {wall:.2} s without",
            100.0 * share
        );
        assert_eq!(share_off, 1.0);
        assert!(share <= most_live, "{deck}: {share} of the tiles live");
        assert_bitwise(deck, &a, &b);
    }
}

#[test]
fn the_gpu_skips_the_cpu_paths_tiles_and_changes_no_bit() {
    let adapters = ballista::gpu::adapters();
    assert!(
        !adapters.is_empty(),
        "no GPU adapter (CI has lavapipe and llvmpipe)"
    );
    // Fewer steps than the CPU test (the software adapters are slow), with the bullet
    // still inside the tiles it started in and the grid of no whole number of tiles with
    // its velocity side switched on from the start.
    let cases: [(&str, u64, &[&str]); 3] = [
        (
            "ballistic/ss109_on_5.0mm.toml",
            40,
            &["grid.cells=[30, 120]"],
        ),
        ("translate_disc.toml", 40, &[]),
        (
            "void_block.toml",
            40,
            &[
                "grid.cells=[161, 81]",
                "boundary.x_high={ velocity = -50.0, t_start = 0.0 }",
            ],
        ),
    ];
    for adapter in &adapters {
        for (deck, steps, sets) in cases {
            let (a, share, cpu_share, skipped) = run_gpu(adapter, deck, steps, true, sets);
            let (b, share_off, _, _) = run_gpu(adapter, deck, steps, false, sets);
            let share = share.expect("the GPU counts live tiles when it skips");
            println!(
                "{deck} on {adapter}: {steps} steps, {:.1} % of the tiles live (CPU {:.1} %), some skipped in {skipped} steps",
                100.0 * share,
                100.0 * cpu_share
            );
            assert_eq!(share_off, None);
            // The same tiles every step, counted alike (the cut and the stopped step too).
            assert_eq!(share, cpu_share, "{deck} on {adapter}: live share");
            assert!(
                skipped >= steps / 2,
                "{deck} on {adapter}: skipped in {skipped} steps"
            );
            assert_bitwise(deck, &a, &b);
        }
    }
}

/// The invariant the remap sweep's per-material skip rests on (src/cpu/tiles.rs, "Per
/// material"): after every step, a material that was not live in a tile holds +0 in every
/// state word of the tile's cells in both copies (fraction, density, energy, strength
/// state), whatever the other passes did there. Returns the shares of live tiles and of
/// live (material, tile) pairs.
fn not_live_materials_hold_zeros<R: ballista::real::Real>(
    deck: &str,
    steps: u64,
    sets: &[&str],
) -> (f64, f64) {
    let s = skip_scene(deck, true, sets);
    let mut b = CpuBackend::<R>::new(&s);
    let l = b.layout.clone();
    let (tx, ty) = l.tiles_xy();
    let wr = std::mem::size_of::<R>();
    for k in 0..steps {
        b.advance_to(s.deck.time.t_end_s, 1);
        let flags = b.tiles.live_material_flags();
        let live = b.tiles.live_flags();
        let arrays: std::collections::BTreeMap<_, _> = b.state_arrays().into_iter().collect();
        for t in (0..tx * ty).filter(|&t| live[t]) {
            let (a, bt) = (t % tx, t / tx);
            for m in (0..l.nmat).filter(|m| flags[t] & (1 << m) == 0) {
                let mut planes: Vec<(&str, usize)> = Vec::new();
                for name in ["vf", "rho", "e"] {
                    planes.push((name, m * l.n));
                }
                if l.solid(m) {
                    for q in l.sidx_all(m, 0) {
                        planes.push(("sv", q));
                    }
                }
                for (name, base) in planes {
                    for copy in 0..2 {
                        let arr = format!("{name}{copy}");
                        for j in 2 + bt * 16..(2 + bt * 16 + 16).min(2 + l.ny) {
                            for i in 2 + a * 16..(2 + a * 16 + 16).min(2 + l.nx) {
                                let at = wr * (base + l.idx(i, j));
                                let word = &arrays[arr.as_str()][at..at + wr];
                                assert!(
                                    word.iter().all(|&x| x == 0),
                                    "{deck}, step {k}: material {m} not live in tile {t} but {arr} of cell ({i}, {j}) holds {word:?}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    (b.tiles.live_share(), b.tiles.live_material_share())
}

/// The zeros of `not_live_materials_hold_zeros`, in f32 and f64, on the four-material SS109
/// deck and on it with a velocity side through the plate's rim (its tiles count every
/// material as live); and the sweep does skip: most live tiles hold fewer than all four.
#[test]
fn a_material_not_live_holds_zeros() {
    let rim = ["boundary.x_high={ velocity = 0.0 }"];
    for (deck, steps, sets, most) in [
        // Measured: 54.4 % of the tiles and 27.3 % of the pairs, two of the four
        // materials per live tile (at most 1.5× that; every material of every live tile
        // would be 54 %).
        ("ballistic/ss109_on_5.0mm.toml", 400, &[][..], 0.41),
        // Measured: 89.2 % of the tiles (the rim's column and the next are live) and
        // 73.8 % of the pairs (below the tiles' share: some still skip).
        ("ballistic/ss109_on_5.0mm.toml", 200, &rim[..], 0.85),
    ] {
        let (tiles, share) = not_live_materials_hold_zeros::<f32>(deck, steps, sets);
        println!(
            "{deck} {sets:?}: {steps} steps, {:.1} % of the tiles live, {:.1} % of (material, tile) pairs",
            100.0 * tiles,
            100.0 * share
        );
        assert!(share < most, "{deck}: live (material, tile) share {share}");
    }
    let (_, share64) =
        not_live_materials_hold_zeros::<f64>("ballistic/ss109_on_5.0mm.toml", 200, &[]);
    println!("f64, 200 steps: {:.1} % of the pairs", 100.0 * share64);
}
