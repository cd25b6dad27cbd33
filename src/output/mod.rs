//! Outputs people read: PNG slices / line plots, lineout CSVs, history.csv, summary.json.

pub mod png;
pub mod vtk;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::deck::Geometry;
use crate::derived::{von_mises, Derived};
use crate::layout::{GHOST, S_DMG, S_EPS, S_XX, S_XY, S_YY};
use crate::scene::Scene;

/// Field name, label, unit.
pub fn field_label(name: &str) -> (&'static str, &'static str) {
    match name {
        "density" => ("density", "kg/m³"),
        "pressure" => ("pressure", "Pa"),
        "velocity" => ("velocity", "m/s"),
        "energy" => ("specific internal energy", "J/kg"),
        "plastic_strain" => ("equivalent plastic strain", "-"),
        "von_mises" => ("von Mises stress", "Pa"),
        "temperature" => ("temperature", "K"),
        "damage" => ("damage", "-"),
        _ => ("volume fraction", "-"),
    }
}

pub(crate) fn time_tag(t: f64) -> String {
    format!("{:.4e}", t).replace('+', "")
}

/// The exact solution of the deck's diagnostic along x for a 1D plot, if it has one.
fn exact_profile(scene: &Scene, field: &str, x: &[f64], t: f64) -> Option<(String, Vec<f64>)> {
    let d = &scene.deck.diagnostics;
    if let Some(r) = &d.riemann {
        let st = crate::diagnostics::riemann::star(r.gamma, r.left, r.right);
        let k = match field {
            "density" => 0,
            "velocity" => 1,
            "pressure" => 2,
            "energy" => 3,
            _ => return None,
        };
        let v = x
            .iter()
            .map(|xx| {
                let s = crate::diagnostics::riemann::sample(
                    r.gamma,
                    r.left,
                    r.right,
                    st,
                    (xx - r.diaphragm_m) / t.max(1e-300),
                );
                if k == 3 {
                    s[2] / ((r.gamma - 1.0) * s[0])
                } else {
                    s[k]
                }
            })
            .collect();
        return Some(("exact Riemann solution".into(), v));
    }
    if let Some(h) = &d.hugoniot {
        let mat = &scene.mats[h.material];
        let rho0 = scene.deck.materials[h.material].rho0_kg_m3;
        let j = crate::diagnostics::hugoniot::jump(mat, rho0, 0.0, h.particle_velocity_m_s);
        let xs = h.origin_m + (h.upstream_velocity_m_s + j.us_m_s) * (t - h.t_origin_s);
        let p0 = crate::materials::eos::eos_pressure::<f64>(mat, rho0, 0.0);
        let (behind, ahead) = match field {
            "density" => (j.rho1_kg_m3, rho0),
            "pressure" => (j.p1_pa, p0),
            "velocity" => (
                h.upstream_velocity_m_s + h.particle_velocity_m_s,
                h.upstream_velocity_m_s,
            ),
            "energy" => (j.e1_j_kg, 0.0),
            _ => return None,
        };
        let v = x
            .iter()
            .map(|xx| if *xx < xs { behind } else { ahead })
            .collect();
        return Some(("Rankine-Hugoniot jump".into(), v));
    }
    None
}

/// PNG slices (or 1D line plots) of the deck's fields at time t; returns the files written.
pub fn write_pngs(d: &Derived, t: f64, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let scene = d.scene;
    let l = &scene.layout;
    let g = &scene.deck.grid;
    let mut files = Vec::new();
    let axes = match g.geometry {
        Geometry::Axisymmetric => ("r [m]", "z [m]"),
        Geometry::Planar => ("x [m]", "y [m]"),
    };
    // Material boundaries over every slice, wherever two materials or void meet.
    let contours: Vec<Vec<f64>> = if scene.layout.nmat > 1 || scene.has_void {
        (0..l.nmat)
            .map(|m| d.field("volume_fraction", m).into_owned())
            .collect()
    } else {
        Vec::new()
    };
    // Found once for every slice of this time (png::ContourPixels), as is the void mask.
    let edges = png::ContourPixels::default();
    let mask = material_mask(scene, &contours);
    if l.dim > 1 && !contours.is_empty() {
        files.push(material_map(scene, t, dir, &contours, &edges)?);
    }
    let jobs: Vec<(&String, usize)> = scene
        .deck
        .output
        .fields
        .iter()
        .flat_map(|name| {
            let n = if name == "volume_fraction" { l.nmat } else { 1 };
            (0..n).map(move |m| (name, m))
        })
        .collect();
    // The slices are independent: one per thread of the pool.
    use rayon::prelude::*;
    let written: Vec<PathBuf> = jobs
        .par_iter()
        .map(|&(name, m)| -> Result<PathBuf, String> {
            let vals = match contours.get(m) {
                Some(vf) if name == "volume_fraction" => vf.clone(),
                _ => d.field(name, m).into_owned(),
            };
            let (label, unit) = field_label(name);
            let suffix = if name == "volume_fraction" {
                format!("{}_{}", name, scene.deck.materials[m].name)
            } else {
                name.clone()
            };
            let label = if name == "volume_fraction" {
                format!("{label} of {}", scene.deck.materials[m].name)
            } else if name == "velocity" && l.dim > 1 {
                "speed |u|".to_string()
            } else {
                label.to_string()
            };
            let path = dir.join(format!("{suffix}_t{}.png", time_tag(t)));
            let title = format!("{label} at t = {t:.4e} s");
            if l.dim == 1 {
                let x: Vec<f64> = (GHOST..GHOST + l.nx).map(|i| l.x_cell(i) as f64).collect();
                let reference = exact_profile(scene, name, &x, t);
                png::line_plot(
                    &path,
                    &title,
                    axes.0,
                    &format!("{label} [{unit}]"),
                    &x,
                    &vals,
                    reference.as_ref().map(|(n, v)| (n.as_str(), v.as_slice())),
                )?;
            } else {
                let grid = slice_grid(scene, &contours, &edges);
                let (range, full) = match name.as_str() {
                    // Fractions and damage have their own scale.
                    "volume_fraction" | "damage" => {
                        ((0.0, 1.0), png::robust_range(&vals, mask.as_deref()).1)
                    }
                    _ => png::robust_range(&vals, mask.as_deref()),
                };
                let (scale, unit) = readable_unit(unit, range.0.abs().max(range.1.abs()));
                let vals: Vec<f64> = vals.iter().map(|x| x / scale).collect();
                let range = (range.0 / scale, range.1 / scale);
                let full = (full.0 / scale, full.1 / scale);
                let what = if mask.is_some() { "material" } else { "cells" };
                let all = format!("all {} … {}", tick3(full.0), tick3(full.1));
                let note = if matches!(name.as_str(), "volume_fraction" | "damage") {
                    vec![format!("{what}:"), all]
                } else {
                    vec![format!("shown: P1–P99 of {what}"), all]
                };
                png::slice_plot(
                    &path,
                    &title,
                    &grid,
                    png::SliceKind::Field {
                        unit,
                        values: &vals,
                        range,
                        mask: mask.as_deref(),
                        note: &note,
                    },
                )?;
            }
            Ok(path)
        })
        .collect::<Result<_, _>>()?;
    files.extend(written);
    Ok(files)
}

/// Cells holding material (Σ volume fractions above hydro.volume_fraction_min), row-major
/// nx × ny; None where no cell is void (nothing to mask).
fn material_mask(scene: &Scene, contours: &[Vec<f64>]) -> Option<Vec<bool>> {
    if !scene.has_void || contours.is_empty() {
        return None;
    }
    let vf_min = scene.deck.hydro.volume_fraction_min;
    let n = contours[0].len();
    Some(
        (0..n)
            .map(|k| contours.iter().map(|v| v[k]).sum::<f64>() > vf_min)
            .collect(),
    )
}

/// A unit whose numbers read without exponents: stresses and pressures in MPa or GPa,
/// specific energies in kJ/kg or MJ/kg, by the largest magnitude shown. (scale, unit).
fn readable_unit(unit: &'static str, magnitude: f64) -> (f64, &'static str) {
    match unit {
        "Pa" if magnitude >= 1e9 => (1e9, "GPa"),
        "Pa" if magnitude >= 1e6 => (1e6, "MPa"),
        "J/kg" if magnitude >= 1e6 => (1e6, "MJ/kg"),
        "J/kg" if magnitude >= 1e3 => (1e3, "kJ/kg"),
        _ => (1.0, unit),
    }
}

/// A number to 3 significant figures for a note (integers kept whole below 10⁵).
fn tick3(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// Slices of grids smaller than this [m] are drawn in millimetres (ballistic scenes).
const MM_AXES_BELOW_M: f64 = 0.5;

fn slice_grid<'a>(
    scene: &'a Scene,
    contours: &'a [Vec<f64>],
    edges: &'a png::ContourPixels,
) -> png::SliceGrid<'a> {
    let g = &scene.deck.grid;
    let size = (g.upper_m[0] - g.lower_m[0]).max(g.upper_m[1] - g.lower_m[1]);
    let mm = size < MM_AXES_BELOW_M;
    let k = if mm { 1e3 } else { 1.0 };
    png::SliceGrid {
        extent: [
            k * g.lower_m[0],
            k * g.upper_m[0],
            k * g.lower_m[1],
            k * g.upper_m[1],
        ],
        nx: scene.layout.nx,
        ny: scene.layout.ny,
        axes: match (g.geometry, mm) {
            (Geometry::Axisymmetric, true) => ("r [mm]", "z [mm]"),
            (Geometry::Planar, true) => ("x [mm]", "y [mm]"),
            (Geometry::Axisymmetric, false) => ("r [m]", "z [m]"),
            (Geometry::Planar, false) => ("x [m]", "y [m]"),
        },
        width: scene.deck.output.png_width,
        contours,
        edges,
    }
}

/// The material map: each cell coloured by its largest-fraction material (void where the
/// void share is the largest), with the material boundaries drawn on top.
fn material_map(
    scene: &Scene,
    t: f64,
    dir: &Path,
    contours: &[Vec<f64>],
    edges: &png::ContourPixels,
) -> Result<PathBuf, String> {
    let l = &scene.layout;
    let nm = l.nmat;
    let index: Vec<usize> = (0..l.cells())
        .map(|c| {
            let mut best = (nm, 1.0 - (0..nm).map(|m| contours[m][c]).sum::<f64>());
            for (m, vf) in contours.iter().enumerate() {
                if vf[c] > best.1 {
                    best = (m, vf[c]);
                }
            }
            best.0
        })
        .collect();
    let mut legend: Vec<(String, plotters::style::RGBColor)> = scene
        .deck
        .materials
        .iter()
        .enumerate()
        .map(|(m, mat)| (mat.name.clone(), png::material_colour(m)))
        .collect();
    legend.push(("void".into(), png::VOID_COLOUR));
    let path = dir.join(format!("materials_t{}.png", time_tag(t)));
    png::slice_plot(
        &path,
        &format!("materials at t = {t:.4e} s"),
        &slice_grid(scene, contours, edges),
        png::SliceKind::Categories {
            index: &index,
            legend: &legend,
        },
    )?;
    Ok(path)
}

/// Lineout CSVs (position and every field along a grid line) at time t.
pub fn write_lineouts(d: &Derived, t: f64, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let (scene, f) = (d.scene, d.raw);
    let l = &scene.layout;
    let mut files = Vec::new();
    for (k, lo) in scene.deck.output.lineouts.iter().enumerate() {
        let path = dir.join(format!("lineout{k}_t{}.csv", time_tag(t)));
        let mut s = String::from(
            "position_m,density_kg_m3,pressure_pa,velocity_x_m_s,velocity_y_m_s,energy_j_kg",
        );
        for m in &scene.deck.materials {
            s += &format!(",vf_{}", m.name);
        }
        if l.strength {
            for m in &scene.deck.materials {
                let n = &m.name;
                s += &format!(",sxx_{n}_pa,syy_{n}_pa,sxy_{n}_pa,von_mises_{n}_pa,plastic_strain_{n},damage_{n}");
            }
        }
        s.push('\n');
        let (n_along, other) = if lo.along == 0 {
            (l.nx, l.ny)
        } else {
            (l.ny, l.nx)
        };
        let d_other = if lo.along == 0 { l.dy } else { l.dx } as f64;
        let o0 = if lo.along == 0 { l.y0 } else { l.x0 } as f64;
        let idx_other = if l.dim == 1 {
            0
        } else {
            (((lo.at_m - o0) / d_other) as usize).min(other - 1)
        };
        for a in 0..n_along {
            let (i, j) = if lo.along == 0 {
                (GHOST + a, GHOST + idx_other)
            } else {
                (GHOST + idx_other, GHOST + a)
            };
            let c = l.idx(i, j);
            let a = d.at(i, j);
            let (rho, e, p) = (d.density[a], d.energy[a], d.pressure[a]);
            let (ux, uy) = (d.ux[a], d.uy[a]);
            let pos = if lo.along == 0 {
                l.x_cell(i)
            } else {
                l.y_cell(j)
            } as f64;
            s += &format!("{pos:.9e},{rho:.9e},{p:.9e},{ux:.9e},{uy:.9e},{e:.9e}");
            for m in 0..l.nmat {
                s += &format!(",{:.6e}", f.vf[m * l.n + c]);
            }
            if l.strength {
                for m in 0..l.nmat {
                    // A fluid carries no strength state: its columns read zero.
                    let q = |k: usize| {
                        if l.solid(m) {
                            f.sv[l.sidx(k, m, c)] as f64
                        } else {
                            0.0
                        }
                    };
                    let (sxx, syy, sxy) = (q(S_XX), q(S_YY), q(S_XY));
                    s += &format!(
                        ",{sxx:.6e},{syy:.6e},{sxy:.6e},{:.6e},{:.6e},{:.6e}",
                        von_mises(sxx, syy, sxy),
                        q(S_EPS),
                        q(S_DMG)
                    );
                }
            }
            s.push('\n');
        }
        write_atomic(&path, s.as_bytes())?;
        files.push(path);
    }
    Ok(files)
}

/// history.csv: one row per host synchronisation.
pub struct History {
    file: fs::File,
}

impl History {
    /// `extra`: names of further columns the rows will carry (per-material sums and the
    /// projectile's extent on ballistic decks).
    pub fn create(dir: &Path, extra: &[String]) -> Result<History, String> {
        let path = dir.join("history.csv");
        let mut file = fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut head = "step,t_s,dt_s,mass_kg,internal_energy_j,kinetic_energy_j,total_energy_j,momentum_x_kg_m_s,momentum_y_kg_m_s".to_string();
        for x in extra {
            head.push(',');
            head.push_str(x);
        }
        writeln!(file, "{head}").map_err(|e| e.to_string())?;
        Ok(History { file })
    }
    /// Continue `dir/history.csv` (a restart, after the checkpoint's copy is put back).
    pub fn append(dir: &Path) -> Result<History, String> {
        let path = dir.join("history.csv");
        let file = fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(History { file })
    }
    pub fn row(
        &mut self,
        step: u64,
        t: f64,
        dt: f64,
        s: &[f64; 5],
        extra: &[f64],
    ) -> Result<(), String> {
        let mut line = format!(
            "{step},{t:.9e},{dt:.6e},{:.12e},{:.12e},{:.12e},{:.12e},{:.9e},{:.9e}",
            s[0],
            s[1],
            s[2],
            s[1] + s[2],
            s[3],
            s[4]
        );
        for x in extra {
            line.push_str(&format!(",{x:.9e}"));
        }
        // One write per row: a run killed between rows leaves whole rows.
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .map_err(|e| e.to_string())
    }
}

pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), String> {
    let s = serde_json::to_string_pretty(v).map_err(|e| e.to_string())?;
    write_atomic(path, (s + "\n").as_bytes())
}

/// Write a file whole or not at all: into `.<name>.partial` beside it, then renamed over
/// it, so a run killed mid-write leaves the old file or the new one, never half of one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.partial"));
    let e = |x: std::io::Error| format!("{}: {x}", path.display());
    {
        let mut f = fs::File::create(&tmp).map_err(e)?;
        f.write_all(bytes).map_err(e)?;
    }
    fs::rename(&tmp, path).map_err(e)
}

/// Encode an RGB8 image as PNG and write it atomically.
pub fn write_png_rgb(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<(), String> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|x| format!("{}: {x}", path.display()))?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Colour limits: void cells and a few extreme sliver values leave them alone.
    #[test]
    fn colour_limits_follow_the_material() {
        let mut v: Vec<f64> = (0..1000).map(|k| 300.0 + k as f64).collect();
        v[7] = 1.0e7; // one hot sliver
        v.extend([0.0; 500]); // void reads 0
        let mut mask = vec![true; 1000];
        mask.extend([false; 500]);
        let ((lo, hi), (_, max)) = png::robust_range(&v, Some(&mask));
        assert!(
            (lo - 310.0).abs() <= 1.0 && (hi - 1290.0).abs() <= 1.0,
            "{lo} {hi}"
        );
        assert_eq!(max, 1.0e7);
        assert_eq!(readable_unit("Pa", 3.5e9), (1e9, "GPa"));
        assert_eq!(readable_unit("Pa", 2.0e8), (1e6, "MPa"));
        assert_eq!(readable_unit("J/kg", 4.0e5), (1e3, "kJ/kg"));
        assert_eq!(readable_unit("K", 2.0e3), (1.0, "K"));
        assert_eq!(tick3(293.139), "293");
        assert_eq!(tick3(-1.805), "-1.80");
    }
}
