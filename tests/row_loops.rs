//! The CPU path's row loops (docs/performance.md, "CPU: row loops the compiler
//! vectorises") do the per-cell code's arithmetic in the same order: with them switched
//! off every pass takes its per-cell code, and a run ends on the same bits, every array of
//! the solver included, scratch too. The decks cover the row loops' conditions: one fluid
//! without void in 1D, planar 2D with open sides and axisymmetric 2D (every row loop),
//! void (advect_mom's, accelerate's), several gases in 1D, strength.
//! The row loops' wide (AVX2) copies change no bit either: a third run takes the
//! baseline (SSE2) copies (`cpu::wide::set_wide(false)`).

mod common;
use ballista::solver::{Backend, CpuBackend};
use common::*;

fn run(name: &str, steps: u64, row_loops: bool, wide: bool) -> ballista::checkpoint::Arrays {
    ballista::cpu::set_row_loops(row_loops);
    ballista::cpu::wide::set_wide(wide);
    let s = scene(name, &[]);
    let mut b = CpuBackend::<f32>::new(&s);
    b.advance_to(s.deck.time.t_end_s, steps);
    ballista::cpu::set_row_loops(true);
    ballista::cpu::wide::set_wide(true);
    b.state_arrays()
}

// One test: the switch is global to this test binary.
#[test]
fn row_loops_change_no_bit() {
    for (name, steps) in [
        ("sod.toml", 60),
        ("open_box_sod.toml", 30),
        ("closed_box_axi.toml", 30),
        ("void_block.toml", 30),
        ("sod_two_gases.toml", 60),
        ("taylor_4340.toml", 20),
    ] {
        let a = run(name, steps, true, true);
        let others = [
            ("per-cell", run(name, steps, false, true)),
            ("baseline width", run(name, steps, true, false)),
        ];
        for (what, b) in &others {
            assert_bitwise(&format!("{name}, {what}"), &a, b);
        }
    }
}
