//! Domain decomposition (src/decomp.rs): a grid cut along x or y into blocks with deep
//! halos, stepping in lockstep in one process, ends every step with the owned cells of
//! every grid array, scratch included, bitwise the undivided run's: in f32 and f64, 1D,
//! planar and axisymmetric 2D, one to four materials with void, strength and damage,
//! quiet-tile skipping on, for 2 to 6 blocks (some ending in a partial tile).

mod common;
use ballista::decomp::{Decomposed, GpuPick, Local, Split};
use ballista::real::Real;
use ballista::solver::{Backend, CpuBackend};
use common::*;

fn check<R: Real>(deck: &str, sets: &[&str], steps: u64, blocks: &[usize], axis: usize) {
    let grids: Vec<[usize; 2]> = blocks
        .iter()
        .map(|&n| if axis == 0 { [n, 1] } else { [1, n] })
        .collect();
    check_grid::<R>(deck, sets, steps, &grids);
}

fn check_grid<R: Real>(deck: &str, sets: &[&str], steps: u64, grids: &[[usize; 2]]) {
    let s = scene(deck, sets);
    let t_end = s.deck.time.t_end_s;
    let mut whole = CpuBackend::<R>::new(&s);
    whole.advance_to(t_end, steps);
    let want = Assembled::of(&mut whole);
    for &g in grids {
        let mut d = Decomposed::<R>::with_transport(&s, g, Split::Even, Box::new(Local))
            .unwrap_or_else(|e| panic!("{deck}: {e}"));
        d.advance_to(t_end, steps);
        let what = format!("{deck}, {} x {} blocks, {steps} steps", g[0], g[1]);
        want.same(&Assembled::of(&mut d), &what);
        println!("{what}: state, control block, sums and books bitwise equal");
    }
}

/// What the driver reads of a backend, as bits: every array of the state (a checkpoint,
/// the control block and the boundary books included), the sums, the books, the inflow
/// and the fields.
struct Assembled {
    state: Vec<(String, Vec<u8>)>,
    step: u64,
    sums: Vec<u64>,
}

impl Assembled {
    fn of(b: &mut dyn Backend) -> Self {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let mut sums = bits(&b.sums());
        sums.extend(bits(&b.booked()));
        sums.extend(bits(&b.inflow().concat()));
        sums.push(b.inflow_energy().to_bits());
        let f = b.fields();
        for a in [&f.vf, &f.rho, &f.e, &f.ux, &f.uy, &f.sv] {
            sums.extend(a.iter().map(|x| x.to_bits() as u64));
        }
        Assembled {
            state: b.state_arrays(),
            step: b.control().step,
            sums,
        }
    }
    fn same(&self, got: &Assembled, what: &str) {
        assert_eq!(got.step, self.step, "{what}: steps");
        assert_eq!(got.state.len(), self.state.len(), "{what}: arrays");
        for ((k, v), (kw, w)) in got.state.iter().zip(&self.state) {
            assert_eq!(k, kw, "{what}: array order");
            assert_eq!(v.len(), w.len(), "{what}: {k} length");
            let bad = v.iter().zip(w).position(|(a, b)| a != b);
            assert!(bad.is_none(), "{what}: {k} differs at byte {bad:?}");
        }
        let bad = got.sums.iter().zip(&self.sums).position(|(a, b)| a != b);
        assert_eq!(
            got.sums.len(),
            self.sums.len(),
            "{what}: sums and fields length"
        );
        assert!(
            bad.is_none(),
            "{what}: sums, books or fields differ at {bad:?}"
        );
    }
}

#[test]
fn a_checkpoint_continues_on_any_number_of_blocks() {
    // A decomposed run's checkpoint is the whole grid's: SS109 on 2 blocks along y for
    // 150 steps, loaded into 3 blocks along x and into the undivided backend, 150 more
    // steps each, against 300 straight steps.
    let s = scene("ballistic/ss109_on_5.0mm.toml", &["grid.cells=[48, 120]"]);
    let t_end = s.deck.time.t_end_s;
    let mut straight = CpuBackend::<f32>::new(&s);
    straight.advance_to(t_end, 300);
    let want = Assembled::of(&mut straight);
    let mut first = Decomposed::<f32>::new(&s, 2, 1).unwrap();
    first.advance_to(t_end, 150);
    let ckpt: std::collections::BTreeMap<String, Vec<u8>> =
        first.state_arrays().into_iter().collect();
    let mut on_x = Decomposed::<f32>::new(&s, 3, 0).unwrap();
    let mut whole = CpuBackend::<f32>::new(&s);
    for (b, what) in [
        (&mut on_x as &mut dyn Backend, "3 blocks along x"),
        (&mut whole, "the whole grid"),
    ] {
        b.load_state_arrays(&ckpt).unwrap();
        b.advance_to(t_end, 150);
        want.same(&Assembled::of(b), &format!("2 blocks along y, then {what}"));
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
fn blocks_along_both_axes_end_bitwise_as_the_whole_grid() {
    // Cuts along x and y at once: the halos' corners come from the diagonal neighbours.
    check_grid::<f32>(
        "ballistic/ss109_on_5.0mm.toml",
        &["grid.cells=[60, 240]"],
        200,
        &[[2, 2], [3, 2], [2, 5]],
    );
    check_grid::<f64>(
        "ballistic/ss109_on_5.0mm.toml",
        &["grid.cells=[60, 240]"],
        100,
        &[[2, 3]],
    );
    // Partial last tiles both ways, a velocity side.
    check_grid::<f32>(
        "void_block.toml",
        &["grid.cells=[81, 41]"],
        200,
        &[[2, 2], [6, 3]],
    );
    check_grid::<f32>("translate_disc.toml", &[], 106, &[[2, 2]]);
    check_grid::<f32>("taylor_4340_air.toml", &[], 200, &[[2, 2]]);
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

#[test]
fn run_decomp_gives_the_undivided_run() {
    // `ballista run --decomp` (blocks in one process): the same checkpoint state a run
    // continues from (step inputs, books, control block), history and summary as the plain
    // run, and a restart of it on another cut.
    let bin = env!("CARGO_BIN_EXE_ballista");
    let tmp =
        |n: &str| std::env::temp_dir().join(format!("ballista_decomp_{n}_{}", std::process::id()));
    let (plain, split, cont) = (tmp("plain"), tmp("split"), tmp("cont"));
    let sets = [
        "grid.cells=[32, 128]",
        "time.t_end=4.0e-6",
        "output.png_times=[]",
        "output.checkpoint_every=2.0e-6",
        "output.checkpoint_keep=2",
        "output.checkpoint_at_end=true",
    ];
    let run = |out: &std::path::Path, extra: &[&str]| run_ss109(out, &sets, extra);
    run(&plain, &[]);
    run(&split, &["--decomp", "1x3"]);
    let first = ballista::checkpoint::list(&split)
        .into_iter()
        .next()
        .expect("a checkpoint");
    let o = std::process::Command::new(bin)
        .args([
            "run",
            "--quiet",
            "--restart",
            first.to_str().unwrap(),
            "--out",
            cont.to_str().unwrap(),
            "--decomp",
            "2x1",
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "restart: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let last = |d: &std::path::Path| {
        let c = ballista::checkpoint::list(d).pop().unwrap();
        let (meta, _) = ballista::checkpoint::read_meta(&c, false).unwrap();
        ballista::checkpoint::read_arrays(&c, &meta).unwrap()
    };
    let want = last(&plain);
    let s = scene("ballistic/ss109_on_5.0mm.toml", &["grid.cells=[32, 128]"]);
    let b = CpuBackend::<f32>::new(&s);
    let mut keep: Vec<&str> = ballista::decomp::step_inputs(&b.schedule, &b.layout);
    keep.extend(["bflux", "bnode", "ctrl"]);
    let summary = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    for (d, what) in [
        (&split, "--decomp 1x3"),
        (&cont, "then --decomp 2x1 from 2 µs"),
    ] {
        let got = last(d);
        let mut compared = 0;
        for k in &keep {
            if let Some(w) = want.get(*k) {
                assert!(got.get(*k) == Some(w), "{what}: {k} differs");
                compared += 1;
            }
        }
        assert!(compared >= 10, "{what}: {compared} arrays");
        let h = |d: &std::path::Path| std::fs::read_to_string(d.join("history.csv")).unwrap();
        assert!(h(&plain) == h(d), "{what}: history.csv");
        let (a, b) = (summary(&plain), summary(d));
        for k in [
            "steps",
            "mass_kg",
            "kinetic_energy_j",
            "internal_energy_j",
            "mass_error",
            "energy_error",
            "results",
            "verdict",
        ] {
            assert_eq!(a.get(k), b.get(k), "{what}: summary.{k}");
        }
        assert!(
            b["decomposition"]["blocks"].is_u64(),
            "{what}: decomposition"
        );
    }
    for d in [plain, split, cont] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_split_by_load_gives_the_void_more_cells_and_the_same_run() {
    // SS109 at 0.2 mm, 4 blocks along y: 15 mm of void below the plate, the plate, the
    // bullet. By load the void's block holds more rows than by tiles; the run is the same.
    let s = scene("ballistic/ss109_on_5.0mm.toml", &["grid.cells=[60, 240]"]);
    let t_end = s.deck.time.t_end_s;
    let even = Decomposed::<f32>::new(&s, 4, 1).unwrap();
    let mut load =
        Decomposed::<f32>::with_transport(&s, [1, 4], Split::ByLoad, Box::new(Local)).unwrap();
    let own = |d: &Decomposed<f32>| d.parts.iter().map(|p| p.own[1].clone()).collect::<Vec<_>>();
    println!("even {:?}, by load {:?}", own(&even), own(&load));
    assert!(
        load.parts[0].own[1].len() > even.parts[0].own[1].len(),
        "by load {:?}",
        own(&load)
    );
    let mut whole = CpuBackend::<f32>::new(&s);
    whole.advance_to(t_end, 150);
    load.advance_to(t_end, 150);
    Assembled::of(&mut whole).same(&Assembled::of(&mut load), "4 blocks by load");
}

#[test]
fn a_volume_error_is_found_where_the_whole_grid_finds_it() {
    // A state whose control block holds a volume error at one cell (as pdv_correct leaves
    // it): the next step stops with ERR_VOLUME at that cell of the whole grid, undivided
    // and on blocks (which hold the error in the block owning the cell), and a checkpoint
    // then holds the same control block.
    use ballista::layout::{ERR_VOLUME, GHOST};
    let s = scene("ballistic/ss109_on_5.0mm.toml", &["grid.cells=[48, 192]"]);
    let t_end = s.deck.time.t_end_s;
    let mut first = CpuBackend::<f32>::new(&s);
    first.advance_to(t_end, 50);
    let mut ckpt: std::collections::BTreeMap<String, Vec<u8>> =
        first.state_arrays().into_iter().collect();
    let mut c = ballista::cpu::CpuControl::<f32>::from_bytes(&ckpt["ctrl"]).unwrap();
    // In the last block of 2 × 2 and of 1 × 3.
    let cell = s.layout.idx(40 + GHOST, 150 + GHOST) as u32;
    c.vol_err = cell;
    ckpt.insert("ctrl".into(), c.to_bytes());
    let mut whole = CpuBackend::<f32>::new(&s);
    let mut d22 =
        Decomposed::<f32>::with_transport(&s, [2, 2], Split::Even, Box::new(Local)).unwrap();
    let mut d13 = Decomposed::<f32>::new(&s, 3, 1).unwrap();
    let mut want = None;
    for (b, what) in [
        (&mut whole as &mut dyn Backend, "whole"),
        (&mut d22, "2 x 2"),
        (&mut d13, "1 x 3"),
    ] {
        b.load_state_arrays(&ckpt).unwrap();
        let ctrl = b.advance_to(t_end, 5);
        assert_eq!(
            (ctrl.error, ctrl.error_cell, ctrl.step),
            (ERR_VOLUME, cell, 50),
            "{what}"
        );
        let state: Vec<(String, Vec<u8>)> = b.state_arrays();
        let got = state.iter().find(|(k, _)| k == "ctrl").unwrap().1.clone();
        match &want {
            None => want = Some(got),
            Some(w) => assert!(*w == got, "{what}: control block"),
        }
    }
}

/// `ballista run` of the SS109 deck on the CPU into `out`, with `sets` and `extra` args.
fn run_ss109(out: &std::path::Path, sets: &[&str], extra: &[&str]) {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_ballista"));
    let d = deck("ballistic/ss109_on_5.0mm.toml");
    c.args(["run", d.to_str().unwrap(), "--quiet", "--force"]);
    c.args(["--backend", "cpu", "--out", out.to_str().unwrap()]);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.args(extra).output().unwrap();
    assert!(
        o.status.success(),
        "{extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A `.vti` array: name, components, values.
type VtiArray = (String, usize, Vec<f32>);

/// The arrays of a `.vti` and its piece extent (x0, x1, y0, y1).
fn read_vti(path: &std::path::Path) -> (Vec<VtiArray>, [usize; 4]) {
    let text = std::fs::read_to_string(path).unwrap();
    let attr = |s: &str, key: &str| -> String {
        let at = s.find(&format!("{key}=\"")).unwrap() + key.len() + 2;
        s[at..at + s[at..].find('"').unwrap()].to_string()
    };
    let e: Vec<usize> = attr(&text[text.find("<Piece").unwrap()..], "Extent")
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    let mut arrays = Vec::new();
    for chunk in text.split("<DataArray").skip(1) {
        let payload =
            chunk[chunk.find('>').unwrap() + 1..chunk.find("</DataArray>").unwrap()].trim();
        let mut bytes = Vec::new();
        let mut acc = 0u32;
        let mut bits = 0;
        for c in payload.bytes().filter(|&c| c != b'=') {
            let v = match c {
                b'A'..=b'Z' => c - b'A',
                b'a'..=b'z' => c - b'a' + 26,
                b'0'..=b'9' => c - b'0' + 52,
                b'+' => 62,
                _ => 63,
            };
            acc = (acc << 6) | v as u32;
            bits += 6;
            if bits >= 8 {
                bits -= 8;
                bytes.push((acc >> bits) as u8);
            }
        }
        let values: Vec<f32> = bytes[4..]
            .chunks(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        arrays.push((
            attr(chunk, "Name"),
            attr(chunk, "NumberOfComponents").parse().unwrap(),
            values,
        ));
    }
    (arrays, [e[0], e[1], e[2], e[3]])
}

#[test]
fn a_decomposed_run_writes_vtk_pieces_that_join_to_the_whole_field() {
    // `--decomp 3x2`: at an output time a `.vti` piece per block and a `.pvti`; the pieces
    // put together are the plain run's `.vti`, bit for bit.
    let tmp =
        |n: &str| std::env::temp_dir().join(format!("ballista_vti_{n}_{}", std::process::id()));
    let (plain, split) = (tmp("plain"), tmp("split"));
    let sets = [
        "grid.cells=[48, 96]",
        "time.t_end=3.0e-6",
        "output.png_times=[3.0e-6]",
        "output.vtk=true",
    ];
    run_ss109(&plain, &sets, &[]);
    run_ss109(&split, &sets, &["--decomp", "3x2"]);
    let (want, we) = read_vti(&plain.join("fields_t3.0000e-6.vti"));
    let pvti = std::fs::read_to_string(split.join("fields_t3.0000e-6.pvti")).unwrap();
    assert_eq!(pvti.matches("<Piece ").count(), 6, "{pvti}");
    assert_eq!(pvti.matches("<PDataArray").count(), want.len(), "{pvti}");
    let (nx, ny) = (we[1], we[3]);
    let mut got: Vec<Vec<f32>> = want
        .iter()
        .map(|(_, c, _)| vec![f32::NAN; c * nx * ny])
        .collect();
    let mut covered = vec![0u8; nx * ny];
    for k in 0..6 {
        let (arrays, [x0, x1, y0, y1]) =
            read_vti(&split.join(format!("fields_t3.0000e-6_p{k}.vti")));
        assert_eq!(arrays.len(), want.len(), "piece {k}: arrays");
        for (a, (name, comps, values)) in arrays.iter().enumerate() {
            assert_eq!(name, &want[a].0, "piece {k}: array order");
            let mut at = 0;
            for j in y0..y1 {
                for i in x0..x1 {
                    for q in 0..*comps {
                        got[a][comps * (i + nx * j) + q] = values[at];
                        at += 1;
                    }
                    if a == 0 {
                        covered[i + nx * j] += 1;
                    }
                }
            }
        }
    }
    assert!(
        covered.iter().all(|&c| c == 1),
        "the pieces cover every cell once"
    );
    for ((name, _, w), g) in want.iter().zip(&got) {
        assert!(
            w.iter().zip(g).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name} differs"
        );
    }
    for d in [plain, split] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_step_too_large_stops_at_the_same_cell_on_blocks() {
    // `void_block` with CFL numbers of 0.99 and fast dt growth: at step 134 a cell's
    // Lagrangian volume turns non-positive (pdv_correct). The blocks find it in the block
    // that owns it and stop at the same step, cell and state as the undivided grid.
    use ballista::layout::ERR_VOLUME;
    let sets = [
        "time.cfl=0.99",
        "time.cfl_advection=0.99",
        "time.growth=10",
        "output.png_times=[]",
    ];
    let s = scene("void_block.toml", &sets);
    let t_end = s.deck.time.t_end_s;
    let mut whole = CpuBackend::<f32>::new(&s);
    let c = whole.advance_to(t_end, 1000);
    assert_eq!((c.error, c.step), (ERR_VOLUME, 134), "the undivided run");
    let want = Assembled::of(&mut whole);
    for g in [[2, 2], [1, 3], [3, 1]] {
        let mut d = Decomposed::<f32>::with_transport(&s, g, Split::Even, Box::new(Local)).unwrap();
        let got = d.advance_to(t_end, 1000);
        let what = format!("{} x {} blocks", g[0], g[1]);
        assert_eq!(
            (got.error, got.error_cell, got.step),
            (c.error, c.error_cell, c.step),
            "{what}"
        );
        want.same(&Assembled::of(&mut d), &what);
    }
}

/// GPU blocks (`Decomposed::on_gpu`): each block runs the GPU kernels on its own cells
/// (compiled for its own size, skipping quiet tiles as the deck says) and the blocks' dt
/// candidates and volume errors are reduced on the host as on the CPU path, so on the GPU
/// adapter the fields and the boundary books end bitwise as the undivided GPU run's, for
/// 1 × 1, 2 × 2 and 1 × 3 or 3 × 1 blocks; the sums (added on the host in f64 per tile
/// from the f32 state, as for CPU blocks) are the same bits for every block count, a run
/// recut three times on the way (SS109) ends the same, and a checkpoint of 2 × 2 GPU
/// blocks continues on another split to the same state. SS109 at 0.4 mm through the contact (at step ~25), and a block
/// carried through void with a velocity side (quiet tiles in the halos).
#[test]
fn gpu_blocks_end_bitwise_as_the_whole_grid_on_the_gpu() {
    let adapters = ballista::gpu::adapters();
    assert!(
        !adapters.is_empty(),
        "no GPU adapter (CI has lavapipe and llvmpipe)"
    );
    // One adapter: lavapipe where it is (the blocks' kernels are the whole grid's; the
    // undivided run on every adapter is tests/cross_check.rs's).
    let adapter = adapters
        .iter()
        .find(|a| a.contains("Vulkan"))
        .unwrap_or(&adapters[0]);
    let ss = ["grid.cells=[30, 120]"];
    check_gpu(
        adapter,
        "ballistic/ss109_on_5.0mm.toml",
        &ss,
        36,
        [1, 3],
        true,
    );
    let vb = ["grid.cells=[81, 41]"];
    check_gpu(adapter, "void_block.toml", &vb, 120, [3, 1], false);
}

/// `recut`: also a run recut three times on the way (each recut builds the blocks' GPU
/// backends again: seconds on a software adapter).
fn check_gpu(adapter: &str, deck: &str, sets: &[&str], steps: u64, other: [usize; 2], recut: bool) {
    use ballista::gpu::GpuBackend;
    let s = scene(deck, sets);
    let t_end = s.deck.time.t_end_s;
    let mut whole = GpuBackend::new(&s, Some(adapter)).unwrap();
    whole.advance_to(t_end, steps);
    let (want, want_ctl) = (whole.fields(), whole.control());
    let want_inflow = whole.inflow();
    let want_sums = whole.sums();
    let on_gpu = |g: [usize; 2]| {
        Decomposed::<f32>::with_transport(&s, g, Split::Even, Box::new(Local))
            .and_then(|d| d.on_gpu(GpuPick::Adapter(adapter.into())))
            .unwrap_or_else(|e| panic!("{deck} {g:?}: {e}"))
    };
    let same_fields = |d: &mut Decomposed<f32>, what: &str| {
        assert_eq!(d.failure(), None, "{what}");
        let ctl = d.control();
        assert_eq!(
            (ctl.step, ctl.t.to_bits()),
            (want_ctl.step, want_ctl.t.to_bits()),
            "{what}: step and time"
        );
        let f = d.fields();
        for (k, (a, b)) in [
            (&f.vf, &want.vf),
            (&f.rho, &want.rho),
            (&f.e, &want.e),
            (&f.ux, &want.ux),
            (&f.uy, &want.uy),
            (&f.sv, &want.sv),
        ]
        .into_iter()
        .enumerate()
        {
            let bad = a
                .iter()
                .zip(b)
                .position(|(x, y)| x.to_bits() != y.to_bits());
            assert!(bad.is_none(), "{what}: field {k} differs at {bad:?}");
        }
        assert_eq!(d.inflow(), want_inflow, "{what}: boundary books");
    };
    let mut sums_bits: Option<Vec<u64>> = None;
    for g in [[1, 1], [2, 2], other] {
        let what = format!("{deck}: {} x {} GPU blocks, {steps} steps", g[0], g[1]);
        let mut d = on_gpu(g);
        d.advance_to(t_end, steps);
        same_fields(&mut d, &what);
        let mut bits: Vec<u64> = d.sums().iter().map(|x| x.to_bits()).collect();
        bits.extend(d.booked().iter().map(|x| x.to_bits()));
        match &sums_bits {
            None => sums_bits = Some(bits),
            Some(b) => assert_eq!(&bits, b, "{what}: sums differ from 1 x 1's"),
        }
        // The undivided GPU adds f32 partials of 256 cells on the device: log2(256)
        // roundings of 2^-24 each bound its relative error by ~5e-7 (measured: 1.7e-8 in
        // SS109's mass at step 36).
        let sums = d.sums();
        for k in [0, 1, 2] {
            let rel = (sums[k] - want_sums[k]).abs() / want_sums[k].abs().max(1e-30);
            assert!(
                rel < 5e-7,
                "{what}: sum {k} {} against {}",
                sums[k],
                want_sums[k]
            );
        }
        println!(
            "{what}: fields and books bitwise the whole GPU run's ({:.1} % of the tiles live)",
            100.0 * d.live_tile_share().unwrap_or(1.0)
        );
    }
    if recut {
        // Recut at every look, three times: the GPUs given up and taken again.
        let mut d = on_gpu([1, 2]).rebalancing(Some(ballista::decomp::Rebalance {
            every_steps: steps / 3,
            threshold: 0.0,
        }));
        d.advance_to(t_end, steps);
        let what = format!("{deck}: 1 x 2 GPU blocks recut every {} steps", steps / 3);
        same_fields(&mut d, &what);
        assert_eq!(d.decomposition().unwrap()["recuts"], 3, "{what}");
    }
    let mut first = on_gpu([2, 2]);
    first.advance_to(t_end, steps / 2);
    let ckpt: std::collections::BTreeMap<String, Vec<u8>> =
        first.state_arrays().into_iter().collect();
    let mut next = on_gpu(other);
    next.load_state_arrays(&ckpt).unwrap();
    next.advance_to(t_end, steps - steps / 2);
    same_fields(
        &mut next,
        &format!("{deck}: 2 x 2 GPU blocks, then {other:?}"),
    );
}

/// Recutting during a run (`Rebalance`) moves the whole grid's state to blocks of other
/// cuts as a restart would: with a recut at every look (threshold 0), every 60 steps, SS109
/// on 3 blocks along y and on 2 × 2 ends 300 steps bitwise as the undivided run, every
/// array included, and the cuts moved (the measured times weigh the tiles).
#[test]
fn recutting_during_a_run_changes_no_bit() {
    use ballista::decomp::Rebalance;
    let s = scene("ballistic/ss109_on_5.0mm.toml", &["grid.cells=[48, 192]"]);
    let t_end = s.deck.time.t_end_s;
    let mut whole = CpuBackend::<f32>::new(&s);
    whole.advance_to(t_end, 300);
    let want = Assembled::of(&mut whole);
    let every = Rebalance {
        every_steps: 60,
        threshold: 0.0,
    };
    for g in [[1, 3], [2, 2]] {
        let d = Decomposed::<f32>::with_transport(&s, g, Split::ByLoad, Box::new(Local)).unwrap();
        let before: Vec<_> = d.parts.iter().map(|p| p.own.clone()).collect();
        let mut d = d.rebalancing(Some(every));
        d.advance_to(t_end, 300);
        let what = format!("{} x {} blocks recut every 60 steps", g[0], g[1]);
        want.same(&Assembled::of(&mut d), &what);
        let dec = d.decomposition().unwrap();
        assert_eq!(dec["recuts"], 5, "{what}: {dec}");
        let after: Vec<_> = d.parts.iter().map(|p| p.own.clone()).collect();
        println!("{what}: bitwise the undivided run; cuts {before:?} -> {after:?}");
    }
}
