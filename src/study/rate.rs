//! `ballista rate`: a target stack against every threat of a standard, each at the top of
//! its velocity window at normal incidence: stopped or perforated per class, the residual
//! velocity, and the highest class stopped (with every class below it stopped too).
//!
//! EN 1063 (bullet-resistant glazing) as the thesis applies it to vehicle armour [Adams06,
//! Table 1.1; EN1063], with two corrections of the thesis's table (docs/ballistic_scenes.md).

use std::path::Path;

use serde::Serialize;
use serde_json::{json, Value};

use super::{lookup, study_bar, write_study, Runner, Variant};

/// One class of a standard: the bullet of the library and its velocity window [m/s].
#[derive(Clone, Debug, Serialize)]
pub struct Threat {
    pub class: &'static str,
    pub bullet: &'static str,
    pub window_m_s: [f64; 2],
    /// Where the thesis's table says otherwise.
    pub seed_differs: Option<&'static str>,
}

/// EN 1063 BR1–BR7 (the thesis's Table 1.1 with EN 1063's BR1 and BR4 velocities).
pub const EN1063: [Threat; 7] = [
    Threat {
        class: "BR1",
        bullet: "lr22",
        window_m_s: [350.0, 370.0],
        seed_differs: Some("the thesis's table gives 320–340 m/s"),
    },
    Threat {
        class: "BR2",
        bullet: "luger_9mm",
        window_m_s: [390.0, 410.0],
        seed_differs: None,
    },
    Threat {
        class: "BR3",
        bullet: "magnum_357",
        window_m_s: [420.0, 440.0],
        seed_differs: None,
    },
    Threat {
        class: "BR4",
        bullet: "magnum_44",
        window_m_s: [430.0, 450.0],
        seed_differs: Some(
            "the thesis's table gives 420–440 m/s and names it .357 Magnum (its 15.55 g is the .44 Rem Mag)",
        ),
    },
    Threat {
        class: "BR5",
        bullet: "ss109",
        window_m_s: [940.0, 960.0],
        seed_differs: None,
    },
    Threat {
        class: "BR6",
        bullet: "ball_762_fj1",
        window_m_s: [820.0, 840.0],
        seed_differs: None,
    },
    Threat {
        class: "BR7",
        bullet: "ap_762",
        window_m_s: [810.0, 830.0],
        seed_differs: None,
    },
];

/// Space kept behind the bullet's tail inside the grid [m].
pub const TAIL_CLEARANCE_M: f64 = 1.0e-3;

/// The settings that put a threat into the stack's deck: the bullet and its speed, the grid
/// lengthened (same cell size) where the bullet would not fit, and t_end scaled by the
/// deck's own speed over the threat's (a slower bullet takes longer to decide).
pub fn threat_sets(deck: &crate::deck::Deck, t: &Threat) -> Result<Vec<String>, String> {
    let spec = deck
        .ballistic
        .as_ref()
        .ok_or("`rate` needs a ballistic deck ([[projectile]] and [[plate]])")?;
    let lib = crate::ballistic::bullet::library()?;
    let b = lib
        .iter()
        .find(|(n, _)| n == t.bullet)
        .map(|(_, b)| b)
        .ok_or_else(|| format!("the bullet library has no `{}`", t.bullet))?;
    let v = t.window_m_s[1];
    let mut sets = vec![
        format!("projectile.0.bullet=\"{}\"", t.bullet),
        format!("projectile.0.velocity={v}"),
    ];
    let g = &deck.grid;
    let dy = (g.upper_m[1] - g.lower_m[1]) / g.cells[1] as f64;
    let need = spec.nose_at_m + b.length + TAIL_CLEARANCE_M;
    if need > g.upper_m[1] {
        let ny = ((need - g.lower_m[1]) / dy).ceil() as usize;
        let top = g.lower_m[1] + ny as f64 * dy;
        sets.push(format!("grid.upper=[{}, {top}]", g.upper_m[0]));
        sets.push(format!("grid.cells=[{}, {ny}]", g.cells[0]));
    }
    if v < spec.velocity_m_s {
        sets.push(format!(
            "time.t_end={}",
            deck.time.t_end_s * spec.velocity_m_s / v
        ));
    }
    Ok(sets)
}

#[derive(Clone, Debug, Serialize)]
pub struct Rating {
    pub class: String,
    pub bullet: String,
    pub velocity_m_s: f64,
    pub stopped: bool,
    /// "stopped", "perforated", or "undecided" (neither by the time cap: not credited).
    pub outcome: String,
    pub residual_m_s: f64,
    pub verdict: String,
    pub wall_s: f64,
}

/// Run every threat of the standard against the stack; writes rate.json, rate.md and
/// rate.png (the decided state of each threat side by side).
pub fn rate(runner: &Runner, threats: &[Threat]) -> Result<Value, String> {
    let (deck, _) =
        crate::deck::load(&runner.deck, &runner.base_sets).map_err(|e| e.to_string())?;
    let mut variants = Vec::new();
    for (i, t) in threats.iter().enumerate() {
        variants.push(Variant {
            name: format!("{i:02}_{}_{}", t.class, t.bullet),
            sets: threat_sets(&deck, t)?,
        });
    }
    let bar = study_bar(variants.len(), runner.progress);
    let records = runner.run_all(&variants, &bar);
    bar.finish_and_clear();
    write_study(&runner.out, &runner.deck, &runner.base_sets, &records)?;
    let mut ratings = Vec::new();
    for (t, r) in threats.iter().zip(&records) {
        let s = r.summary.as_ref().ok_or_else(|| {
            format!(
                "{} ({}) failed: {}",
                t.class,
                t.bullet,
                r.error.clone().unwrap_or_default()
            )
        })?;
        let perforated = lookup(s, "results.impact.perforated")
            .and_then(Value::as_bool)
            .ok_or("a run without results.impact")?;
        let stop = s.get("stop_reason").and_then(Value::as_str).unwrap_or("");
        ratings.push(Rating {
            class: t.class.into(),
            bullet: t.bullet.into(),
            velocity_m_s: t.window_m_s[1],
            // Undecided at the cap counts as not stopped: a rating must not credit it.
            stopped: !perforated && stop == "stopped",
            outcome: if perforated {
                "perforated"
            } else if stop == "stopped" {
                "stopped"
            } else {
                "undecided"
            }
            .into(),
            residual_m_s: lookup(s, "results.impact.residual_velocity_m_s")
                .and_then(Value::as_f64)
                .unwrap_or(0.0),
            verdict: s
                .get("verdict")
                .and_then(Value::as_str)
                .unwrap_or("")
                .into(),
            wall_s: s.get("wall_s").and_then(Value::as_f64).unwrap_or(0.0),
        });
    }
    let highest = ratings
        .iter()
        .take_while(|r| r.stopped)
        .last()
        .map(|r| r.class.clone());
    let report = json!({
        "deck": runner.deck.display().to_string(),
        "standard": "EN 1063",
        "highest_class_stopped": highest,
        "threats": threats,
        "ratings": ratings,
        "machine": super::machine(),
    });
    crate::output::write_json(&runner.out.join("rate.json"), &report)?;
    let mut md = format!(
        "EN 1063 rating of `{}`: **{}**\n\n| class | bullet | velocity [m/s] | outcome | residual [m/s] | verdict | run [s] |\n|---|---|---|---|---|---|---|\n",
        runner.deck.display(),
        highest
            .as_deref()
            .map_or("below BR1".to_string(), |c| format!("{c} (every class up to it stopped)"))
    );
    for r in &ratings {
        md += &format!(
            "| {} | {} | {:.0} | {} | {:.0} | {} | {:.1} |\n",
            r.class, r.bullet, r.velocity_m_s, r.outcome, r.residual_m_s, r.verdict, r.wall_s
        );
    }
    md += "\nThreats at the top of each EN 1063 window, normal incidence, one shot each (EN 1063 asks for three hits on each of three pieces: a deterministic run stands for one).";
    for t in threats {
        if let Some(d) = t.seed_differs {
            md += &format!(
                "\n{} at {:.0}–{:.0} m/s: {d}.",
                t.class, t.window_m_s[0], t.window_m_s[1]
            );
        }
    }
    md += "\n";
    let p = runner.out.join("rate.md");
    std::fs::write(&p, &md).map_err(|e| format!("{}: {e}", p.display()))?;
    let pictures: Vec<(String, std::path::PathBuf)> = records
        .iter()
        .zip(&ratings)
        .filter_map(|(r, g)| {
            let files = r.summary.as_ref()?.get("files")?.as_array()?;
            let last = files
                .iter()
                .filter_map(Value::as_str)
                .rfind(|f| f.starts_with("materials_t"))?;
            Some((
                format!("{} {}: {}", g.class, g.bullet, g.outcome),
                r.dir.join(last),
            ))
        })
        .collect();
    side_by_side(&runner.out.join("rate.png"), &pictures)?;
    super::say(&bar, &md);
    Ok(report)
}

/// The pictures in one row, each scaled to the same height, captioned above.
fn side_by_side(path: &Path, pictures: &[(String, std::path::PathBuf)]) -> Result<(), String> {
    use plotters::prelude::*;
    const HEIGHT: u32 = 480;
    const CAPTION: u32 = 28;
    let mut imgs = Vec::new();
    for (cap, p) in pictures {
        let im = image::open(p).map_err(|e| format!("{}: {e}", p.display()))?;
        let w = (im.width() as f64 * HEIGHT as f64 / im.height().max(1) as f64).round() as u32;
        imgs.push((
            cap,
            im.resize_exact(w.max(1), HEIGHT, image::imageops::FilterType::Triangle)
                .to_rgb8(),
        ));
    }
    if imgs.is_empty() {
        return Ok(());
    }
    let total_w: u32 = imgs.iter().map(|i| i.1.width()).sum();
    let mut canvas = image::RgbImage::from_pixel(total_w, HEIGHT + CAPTION, image::Rgb([255; 3]));
    let mut x = 0;
    for (_, im) in &imgs {
        image::imageops::overlay(&mut canvas, im, x as i64, CAPTION as i64);
        x += im.width();
    }
    let (w, h) = canvas.dimensions();
    let mut buf = canvas.into_raw();
    {
        crate::output::png::init_font();
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let mut x = 0i32;
        for (cap, im) in &imgs {
            root.draw(&Text::new(
                cap.as_str(),
                (x + 6, 6),
                ("sans-serif", 16).into_font().color(&BLACK),
            ))
            .map_err(|e| format!("{e:?}"))?;
            x += im.width() as i32;
        }
        root.present().map_err(|e| format!("{e:?}"))?;
    }
    crate::output::write_png_rgb(path, &buf, w, h)
}
