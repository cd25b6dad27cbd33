//! Quiet-tile skipping (src/cpu/tiles.rs): a run that skips the tiles of untouched void
//! ends bitwise where the same run without skipping ends — every array of the solver,
//! scratch included — on decks with void of every kind the code has (axisymmetric and
//! planar, one to five materials, strength and damage, walls, an axis, clamped and
//! transmitting sides), and it does skip.

mod common;
use ballista::solver::{Backend, CpuBackend};
use common::*;

fn run(name: &str, steps: u64, skip: bool) -> (ballista::checkpoint::Arrays, f64, f64) {
    let set = format!("hydro.skip_quiet_tiles={skip}");
    let s = scene(name, &[set.as_str()]);
    let mut b = CpuBackend::<f32>::new(&s);
    let t0 = std::time::Instant::now();
    b.advance_to(s.deck.time.t_end_s, steps);
    let wall = t0.elapsed().as_secs_f64();
    (b.state_arrays(), b.tiles.live_share(), wall)
}

#[test]
fn skipping_quiet_tiles_changes_no_bit() {
    // (deck, steps, most live share: 1.5× the measured 54, 57, 82, 97 and – %, capped below 1)
    for (deck, steps, most_live) in [
        ("ballistic/ss109_on_5.0mm.toml", 400, 0.8),
        ("ballistic/ss109_sheet_1.0mm_gap16_5.0mm.toml", 300, 0.85),
        ("ballistic/copper_rod_steel_axi.toml", 300, 0.99),
        ("void_block.toml", 400, 0.99),
        ("translate_disc.toml", 106, 0.99),
    ] {
        let (a, share, wall_skip) = run(deck, steps, true);
        let (b, share_off, wall) = run(deck, steps, false);
        println!(
            "{deck}: {steps} steps, {:.0} % of the tiles live, {wall_skip:.2} s with skipping, {wall:.2} s without",
            100.0 * share
        );
        assert_eq!(share_off, 1.0);
        assert!(share <= most_live, "{deck}: {share} of the tiles live");
        assert_eq!(a.len(), b.len());
        for ((ka, va), (kb, vb)) in a.iter().zip(&b) {
            assert_eq!(ka, kb);
            let diff = va.iter().zip(vb).position(|(x, y)| x != y);
            assert!(
                diff.is_none(),
                "{deck}: array {ka} differs at byte {:?}",
                diff
            );
        }
    }
}
