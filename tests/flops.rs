//! The flop counter (src/flops.rs) behind the roofline table of `ballista bench`: a run in
//! `Counted` is the f32 run bit for bit (so its tallies are those of the production path,
//! branches included), and the tallies are exact (a pass whose arithmetic is known by hand).

use ballista::bench;
use ballista::flops::Counted;
use ballista::scene::Scene;
use ballista::solver::{Backend, CpuBackend};

fn scene(text: String) -> Scene {
    let (d, src) = ballista::deck::parse("bench", text, None).unwrap();
    Scene::build(d, &src).unwrap()
}

#[test]
fn a_counted_run_is_the_f32_run_bit_for_bit() {
    // Three materials with strength, damage and slivers: every pass of a 2D step.
    let s = scene(bench::bench_multimaterial_deck(64, 100));
    let mut plain = CpuBackend::<f32>::new(&s);
    let mut counted = CpuBackend::<Counted>::new(&s);
    plain.advance_to(s.deck.time.t_end_s, 6);
    counted.advance_to(s.deck.time.t_end_s, 6);
    let (a, b) = (plain.state_arrays(), counted.state_arrays());
    assert_eq!(a.len(), b.len());
    for ((ka, va), (kb, vb)) in a.iter().zip(&b) {
        assert_eq!(ka, kb);
        assert!(
            va == vb,
            "array {ka} differs between the f32 and the counted run"
        );
    }
    assert!(plain.pass_ops.is_empty(), "plain f32 counts nothing");
    // On the shared pool (several threads) the tally would miss the parallel work: none.
    if rayon::current_num_threads() > 1 {
        assert!(
            counted.pass_ops.is_empty(),
            "a partial count on {} threads",
            rayon::current_num_threads()
        );
    }
}

#[test]
fn flux_calc_counts_what_its_formula_does() {
    // F = dt · A · ¼ (u⁰ + u¹ + u⁰' + u¹'): 3 adds and 3 multiplies per face, on the
    // (n+1)·n faces of each direction of an n² grid: 12 (n+1)/n flops per cell-step.
    let n = 64;
    let s = scene(bench::bench_deck(n, 100));
    let c = bench::count_ops(&s).unwrap();
    let per_cell = c.flops("flux_calc");
    let want = 12.0 * (n + 1) as f64 / n as f64;
    assert_eq!(
        per_cell, want,
        "flux_calc: {per_cell} flops/cell-step, by hand {want}"
    );
    let o = c.by_pass["flux_calc"];
    assert_eq!((o.div, o.sqrt, o.transcendental), (0, 0, 0));
    // The whole hydro step: 458 measured at 480², 488 at 64² (more boundary per cell).
    let total = c.total_flops();
    assert!((450.0..520.0).contains(&total), "{total} flops/cell-step");
}
