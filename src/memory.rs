//! Memory a run needs, from the layout alone, checked against what the machine has before
//! anything large is allocated: a grid too big for the machine is refused with the sizes,
//! never met by an allocation failure.

use crate::layout::Layout;

/// Bytes by where they live.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Estimate {
    /// The scene's initial fields (f32), kept for the run.
    pub scene_bytes: u64,
    /// The backend's field arrays on the host (CPU path) — none for a GPU.
    pub fields_bytes: u64,
    /// One f32 readback of the state (outputs, diagnostics, the outcome tracker).
    pub readback_bytes: u64,
    /// Storage buffers on the device (GPU backend).
    pub device_bytes: u64,
    /// The host copy of the whole state a checkpoint (or an interrupt) is written from.
    pub checkpoint_bytes: u64,
}

impl Estimate {
    pub fn host_bytes(&self) -> u64 {
        self.scene_bytes + self.fields_bytes + self.readback_bytes + self.checkpoint_bytes
    }
}

/// Length of every field array of a run, by the GPU's buffer names; the CPU path allocates
/// exactly these (cpu::Fields::new, checked in its test) and the GPU the same in f32.
pub fn array_lengths(l: &Layout) -> Vec<(&'static str, usize)> {
    crate::passes::Arr::fields()
        .map(|a| (a.name(), a.stored_len(l)))
        .collect()
}

/// Entries of all field arrays.
pub fn field_entries(l: &Layout) -> u64 {
    array_lengths(l).iter().map(|(_, k)| *k as u64).sum()
}

/// What a run of this layout needs on a backend ("cpu"/"gpu") of `real_bytes` per value.
pub fn estimate(l: &Layout, gpu: bool, real_bytes: u64) -> Estimate {
    let (n, nm) = (l.n as u64, (l.n * l.nmat) as u64);
    let state = 3 * nm + 2 * n;
    let sv = if l.strength {
        l.strength_len() as u64
    } else {
        0
    };
    let fields = field_entries(l);
    Estimate {
        scene_bytes: 4 * state,
        fields_bytes: if gpu { 0 } else { real_bytes * fields },
        readback_bytes: 4 * (state + sv),
        // The reductions' per-workgroup partials and the geometry table are small
        // (cells/64 and a row of the grid); 2 % covers them.
        device_bytes: if gpu { 4 * fields * 102 / 100 } else { 0 },
        checkpoint_bytes: if gpu {
            4 * fields * 102 / 100
        } else {
            real_bytes * fields
        },
    }
}

/// Host memory available now [bytes] (Linux: MemAvailable; None where unknown).
pub fn host_available() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Bytes in GiB/MiB for people.
pub fn human(b: u64) -> String {
    let b = b as f64;
    if b >= 1024.0_f64.powi(3) {
        format!("{:.1} GiB", b / 1024.0_f64.powi(3))
    } else {
        format!("{:.1} MiB", b / 1024.0_f64.powi(2))
    }
}

/// Refuse a run whose host memory will not fit in what is available; `scene_resident`:
/// the scene is already allocated (and so already out of what is available).
pub fn check_host(
    e: &Estimate,
    cells: usize,
    what: &str,
    scene_resident: bool,
) -> Result<(), String> {
    match host_available() {
        Some(avail) => check_host_against(e, cells, what, scene_resident, avail),
        None => Ok(()),
    }
}

/// `check_host` against a given number of available bytes.
pub fn check_host_against(
    e: &Estimate,
    cells: usize,
    what: &str,
    scene_resident: bool,
    avail: u64,
) -> Result<(), String> {
    let (need, parts) = if scene_resident {
        (
            e.fields_bytes + e.readback_bytes + e.checkpoint_bytes,
            format!(
                "{what}: fields {}, readback {}, checkpoint copy {}; the scene's {} is already allocated",
                human(e.fields_bytes),
                human(e.readback_bytes),
                human(e.checkpoint_bytes),
                human(e.scene_bytes)
            ),
        )
    } else {
        (
            e.scene_bytes + e.readback_bytes,
            format!(
                "{what}: scene {}, readback {}",
                human(e.scene_bytes),
                human(e.readback_bytes)
            ),
        )
    };
    if need > avail {
        return Err(format!(
            "{cells} cells need {} more of host memory ({parts}), {} available; reduce grid.cells, or run on a GPU, whose fields live on the device",
            human(need),
            human(avail)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(text: &str) -> Layout {
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("decks");
        let (deck, _) = crate::deck::parse("t.toml", text.into(), Some(dir)).unwrap();
        Layout::new(&deck)
    }

    /// Bytes per cell of the SS109 stack (4 materials, strength, damage, 2D), and a grid
    /// that does not fit refused with its sizes.
    #[test]
    fn estimate_and_refusal() {
        let text = std::fs::read_to_string(
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("decks/ballistic/ss109_on_5.0mm.toml"),
        )
        .unwrap();
        let l = layout(&text);
        assert_eq!(l.nmat, 4);
        let e = estimate(&l, false, 4);
        // Per padded entry: per material (4 solids) 6 state copies, 2 pressures, 10
        // strength components (4 × 18); 16 cell and node words (c, q, half-step p, 4
        // velocity copies, 2 volume fluxes, the KE defect, 3 booked, 3 half-step stress);
        // Δε_p (4 per cell) in the half-step stress' storage, grown by the one word it
        // lacks; the mass flux, post-sweep mass and the velocity between the sweeps in
        // other arrays' storage (passes::ALIASES): 72 + 16 + 1 = 89 values, and the
        // boundary tallies (0.2 here).
        let per_entry = field_entries(&l) as f64 / l.n as f64;
        assert!((per_entry - 89.0).abs() < 0.5, "{per_entry}");
        assert_eq!(e.fields_bytes, 4 * field_entries(&l));
        let err =
            check_host_against(&e, l.cells(), "CPU f32", true, e.fields_bytes / 2).unwrap_err();
        assert!(
            err.contains("14400 cells need") && err.contains("available"),
            "{err}"
        );
        assert!(check_host_against(&e, l.cells(), "CPU f32", true, 2 * e.host_bytes()).is_ok());
    }
}
