//! The schedule: which passes one step of this scene dispatches, in order. Both backends
//! execute the same list. A pass the scene does not need is not in it: no tile passes
//! without void or with skipping off, no y sweeps in 1D, no KE fix when switched off (and, with the
//! strength and damage issues, no plasticity or damage pass without strength or failure).

use crate::scene::Scene;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    /// Which 16 × 16 tiles hold any state at the start of the step, then which the passes
    /// compute (cpu/tiles.rs, shaders/tiles.wgsl); only in scenes that skip quiet tiles.
    TileOccupancy,
    TileLive,
    /// EOS, artificial viscosity (when the deck has one) and the stable-step reduction, in
    /// one sweep over the cells.
    EosQDt {
        q: bool,
    },
    DtFinalize,
    PdvPredict,
    Accelerate,
    /// Ghost nodes of velocity copy k (0: uⁿ, 1: Lagrangian, 2: scratch).
    HaloNodes(usize),
    FluxCalc,
    PdvCorrect,
    StressPredict,
    Plasticity,
    Damage,
    /// Ghost cells of state copy k.
    HaloState(usize),
    AdvectCell {
        dir: usize,
        first: bool,
        src: usize,
    },
    HaloSweep {
        dir: usize,
    },
    AdvectMom {
        dir: usize,
        src: usize,
        dst: usize,
        first: bool,
    },
    /// Copy state 1 → 0 (a 1D step has one sweep, which ends in copy 1).
    CopyState,
    KeFix,
    /// Sliver cleanup (cpu/sliver.rs): pick targets, gather, clear.
    SliverTarget,
    SliverGather,
    SliverClear,
    Advance,
}

impl Pass {
    pub fn name(&self) -> &'static str {
        match self {
            Pass::TileOccupancy => "tile_occupancy",
            Pass::TileLive => "tile_live",
            Pass::EosQDt { .. } => "eos_q_dt",
            Pass::DtFinalize => "dt_finalize",
            Pass::PdvPredict => "pdv_predict",
            Pass::Accelerate => "accelerate",
            Pass::HaloNodes(_) => "halo_nodes",
            Pass::FluxCalc => "flux_calc",
            Pass::PdvCorrect => "pdv_correct",
            Pass::StressPredict => "stress_predict",
            Pass::Plasticity => "plasticity",
            Pass::Damage => "damage",
            Pass::HaloState(_) => "halo_state",
            Pass::AdvectCell { .. } => "advect_cell",
            Pass::HaloSweep { .. } => "halo_sweep",
            Pass::AdvectMom { .. } => "advect_mom",
            Pass::CopyState => "copy_state",
            Pass::KeFix => "ke_fix",
            Pass::SliverTarget => "sliver_target",
            Pass::SliverGather => "sliver_gather",
            Pass::SliverClear => "sliver_clear",
            Pass::Advance => "advance",
        }
    }
}

pub struct Schedule {
    /// Passes of an even and of an odd step (the sweep order alternates: x,y then y,x).
    pub steps: [Vec<Pass>; 2],
}

impl Schedule {
    /// Each step's table rows, in order (`passes::row`).
    pub fn rows(&self, l: &crate::layout::Layout) -> Vec<Vec<crate::passes::Row>> {
        self.steps
            .iter()
            .map(|s| s.iter().map(|p| crate::passes::row(*p, l)).collect())
            .collect()
    }

    /// Check the scratch arrays that share storage against this schedule
    /// (`passes::check_aliases`).
    pub fn check_aliases(&self, l: &crate::layout::Layout) -> Result<(), String> {
        crate::passes::check_aliases(&self.rows(l), l)
    }

    pub fn build(scene: &Scene) -> Schedule {
        let deck = &scene.deck;
        let dim = scene.layout.dim;
        let with_q = deck.hydro.q_quadratic > 0.0 || deck.hydro.q_linear > 0.0;
        let ke = deck.hydro.kinetic_energy_fix;
        let make = |parity: usize| {
            let mut p = Vec::new();
            if scene.skips_quiet_tiles() {
                p.extend([Pass::TileOccupancy, Pass::TileLive]);
            }
            p.extend([
                Pass::EosQDt { q: with_q },
                Pass::DtFinalize,
                Pass::PdvPredict,
            ]);
            if scene.layout.strength {
                p.push(Pass::StressPredict);
            }
            p.extend([Pass::Accelerate, Pass::HaloNodes(1), Pass::FluxCalc]);
            // Plasticity adds the deviatoric work with sⁿ, then updates s; it reads the
            // state at tⁿ, so it runs before pdv_correct.
            if scene.layout.strength {
                p.push(Pass::Plasticity);
            }
            if scene.layout.damage {
                p.push(Pass::Damage);
            }
            p.push(Pass::PdvCorrect);
            let dirs: Vec<usize> = if dim == 1 {
                vec![0]
            } else if parity == 0 {
                vec![0, 1]
            } else {
                vec![1, 0]
            };
            let nsweep = dirs.len();
            for (k, &dir) in dirs.iter().enumerate() {
                let src = k % 2;
                let first = k == 0;
                // Velocity copies: Lagrangian (1) → scratch (2) → uⁿ (0); a 1D sweep goes 1 → 0.
                let (usrc, udst) = if nsweep == 1 {
                    (1, 0)
                } else if k == 0 {
                    (1, 2)
                } else {
                    (2, 0)
                };
                p.push(Pass::HaloState(src));
                p.push(Pass::AdvectCell { dir, first, src });
                p.push(Pass::HaloSweep { dir });
                p.push(Pass::AdvectMom {
                    dir,
                    src: usrc,
                    dst: udst,
                    first,
                });
                p.push(Pass::HaloNodes(udst));
            }
            if nsweep == 1 {
                p.push(Pass::CopyState);
            }
            if ke {
                p.push(Pass::KeFix);
            }
            // One material without void cannot leave a sliver.
            if !scene.layout.pure1 {
                p.extend([Pass::SliverTarget, Pass::SliverGather, Pass::SliverClear]);
            }
            p.push(Pass::HaloState(0));
            p.push(Pass::Advance);
            p
        };
        Schedule {
            steps: [make(0), make(1)],
        }
    }
}
