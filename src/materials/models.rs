//! The material models — equations of state, yield models, failure models — each parameter
//! defined once: its deck key, default, check, unit, symbol and slot in `MaterialParams::k`,
//! `::y` or `::d`. From this one table come the deck types (`Eos`, `Strength`, `Damage`,
//! read by serde from decks and library files and validated by `check`), the GPU packing
//! (`pack`), the named slots both backends read (`JC_EPS_DOT0` in Rust and, generated into
//! the WGSL header by `wgsl_constants`, in every kernel), the library listing (`describe`)
//! and the tables in `docs/decks.md` (`docs_table`).

use serde::Deserialize;

/// Entries of `MaterialParams::y`.
pub const N_Y: usize = 12;

fn zero() -> f64 {
    0.0
}
fn one() -> f64 {
    1.0
}
/// Johnson & Cook (1985) fitted their failure data up to σ* ≈ 1.5 (method notes §8.1).
fn triaxiality_max_jc() -> f64 {
    1.5
}
fn softening() -> String {
    "softening".into()
}
/// The value of a default named in the table (for the docs).
fn default_value(name: &str) -> &'static str {
    match name {
        "zero" => "0",
        "one" => "1",
        "triaxiality_max_jc" => "1.5",
        "softening" => "`\"softening\"`",
        _ => "?",
    }
}

/// Parameter checks: Err((key, message)). Every value must also fit the solver's f32.
type Check = Result<(), (&'static str, String)>;
fn fits_f32(key: &'static str, v: f64) -> Check {
    if v.abs() > f32::MAX as f64 {
        Err((
            key,
            format!("{v:e} overflows f32 (the solver's precision, |x| ≤ 3.4e38)"),
        ))
    } else {
        Ok(())
    }
}
fn positive(key: &'static str, v: f64) -> Check {
    fits_f32(key, v)?;
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((key, format!("expected a positive number, got {v}")))
    }
}
fn nonneg(key: &'static str, v: f64) -> Check {
    fits_f32(key, v)?;
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((key, format!("expected a value ≥ 0, got {v}")))
    }
}
fn finite(key: &'static str, v: f64) -> Check {
    fits_f32(key, v)?;
    if v.is_finite() {
        Ok(())
    } else {
        Err((key, "expected a finite number".into()))
    }
}
fn above_one(key: &'static str, v: f64) -> Check {
    fits_f32(key, v)?;
    if v.is_finite() && v > 1.0 {
        Ok(())
    } else {
        Err((key, format!("expected a value > 1, got {v}")))
    }
}
fn check_label(name: &str) -> &'static str {
    match name {
        "positive" => "> 0",
        "above_one" => "> 1",
        "nonneg" => "≥ 0",
        _ => "finite",
    }
}

/// A parameter's value as the library listing prints it (stresses in MPa).
fn shown(v: f64, unit: &str) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        return format!("{v:e} {unit}").trim_end().to_string();
    }
    match unit {
        "Pa" => format!("{} MPa", (v / 1e6 * 1e2).round() / 1e2),
        "" => format!("{v}"),
        u => format!("{v} {u}"),
    }
}

macro_rules! param_models {
    (
        $(#[$edoc:meta])*
        pub enum $Enum:ident : $arr:literal [$n:ident] {
            $(
                $(#[$vdoc:meta])*
                $variant:ident = $kind:literal, $code:ident = $codev:literal, $title:literal, $eq:literal {
                    $( $field:ident : $check:ident $(= $default:literal)?, $unit:literal, $symbol:literal,
                       $slot:ident = $slotv:literal; )*
                }
                $( + keys { $( $xfield:ident : $xty:ty = $xdefault:literal, $xvalues:literal; )* } )?
            )*
        }
    ) => {
        $(
            #[doc = concat!("Kind code of ", $title, " (", $eq, ").")]
            pub const $code: u32 = $codev;
            $( #[doc = concat!("Slot of ", $symbol, " (", $title, ") in `MaterialParams::", $arr, "`.")]
               pub const $slot: usize = $slotv; )*
        )*

        $(#[$edoc])*
        #[derive(Deserialize, Debug, Clone, PartialEq)]
        #[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
        pub enum $Enum {
            $(
                $(#[$vdoc])*
                $variant {
                    $( $(#[serde(default = $default)])? $field: f64, )*
                    $( $( #[serde(default = $xdefault)] $xfield: $xty, )* )?
                },
            )*
        }

        impl $Enum {
            /// The kind code both backends switch on.
            pub fn code(&self) -> u32 {
                match self { $( $Enum::$variant { .. } => $code, )* }
            }
            /// The deck's `kind`.
            pub fn kind(&self) -> &'static str {
                match self { $( $Enum::$variant { .. } => $kind, )* }
            }
            /// Every parameter into its slot of the parameter block.
            pub fn pack(&self) -> [f32; $n] {
                let mut y = [0f32; $n];
                match self {
                    $( $Enum::$variant { $($field,)* .. } => { $( y[$slot] = *$field as f32; )* } )*
                }
                y
            }
            /// Each parameter against its check, then the model's own relations.
            pub fn check(&self) -> Check {
                match self {
                    $( $Enum::$variant { $($field,)* .. } => { $( $check(stringify!($field), *$field)?; )* } )*
                }
                self.relations()
            }
            /// One line for `ballista materials`.
            pub fn describe(&self) -> String {
                match self {
                    $( $Enum::$variant { $($field,)* $( $($xfield,)* )? } => {
                        #[allow(unused_mut)]
                        let mut parts: Vec<String> =
                            vec![$( format!("{} = {}", $symbol, shown(*$field, $unit)) ),*];
                        $( $( parts.push(format!("{} = {:?}", stringify!($xfield), $xfield)); )* )?
                        format!("{}: {}", $title, parts.join(", "))
                    } )*
                }
            }
            /// The kind codes and slots as WGSL constants (the generated header carries them).
            pub fn wgsl_constants() -> String {
                let mut s = String::new();
                $(
                    s += &format!("const {}: u32 = {}u;\n", stringify!($code), $codev);
                    $( s += &format!("const {}: u32 = {}u;\n", stringify!($slot), $slotv); )*
                )*
                s
            }
            /// Every (kind, key, slot) in table order.
            pub fn slots() -> Vec<(&'static str, &'static str, usize)> {
                vec![ $( $( ($kind, stringify!($field), $slotv), )* )* ]
            }
            /// The table of models and parameters for `docs/decks.md`.
            pub fn docs_table() -> String {
                let mut s = String::from(
                    "| `kind` | model | key | symbol | unit | check | default |\n|---|---|---|---|---|---|---|\n",
                );
                $(
                    let mut first = true;
                    $(
                        let (model, title) = if first {
                            (format!("`{}`", $kind), format!("{} ({})", $title, $eq))
                        } else {
                            (String::new(), String::new())
                        };
                        first = false;
                        let default: &str = {
                            #[allow(unused_mut, unused_assignments)]
                            let mut d = "required";
                            $( d = default_value($default); )?
                            d
                        };
                        s += &format!(
                            "| {model} | {title} | `{}` | {} | {} | {} | {default} |\n",
                            stringify!($field),
                            $symbol,
                            $unit,
                            check_label(stringify!($check))
                        );
                    )*
                    $( $(
                        s += &format!(
                            "|  |  | `{}` | — |  | {} | {} |\n",
                            stringify!($xfield),
                            $xvalues,
                            default_value($xdefault)
                        );
                    )* )?
                    let _ = first;
                )*
                s
            }
        }
    };
}

param_models! {
    /// Yield model of a solid as decks and library files give it (all stresses in Pa,
    /// temperatures in K; unknown keys are errors); `check` validates it.
    pub enum Strength: "y" [N_Y] {
        /// Y = Y0 + H ε_p (H = 0: perfectly plastic).
        ElasticPlastic = "elastic_plastic", STRENGTH_ELASTIC_PLASTIC = 1, "elastic-plastic",
        "Y = Y0 + H ε_p" {
            yield_stress: positive, "Pa", "Y0", EPP_Y0 = 0;
            hardening: nonneg = "zero", "Pa", "H", EPP_H = 1;
        }
        /// (A + B ε_p^n)(1 + C ln ε̇*)(1 − T*^m), ε̇* = max(ε̇/ε̇0, 1).
        JohnsonCook = "johnson_cook", STRENGTH_JOHNSON_COOK = 2, "Johnson-Cook",
        "seed eq 3.22; needs `thermal.t_melt`" {
            a: nonneg, "Pa", "A", JC_A = 0;
            b: nonneg, "Pa", "B", JC_B = 1;
            n: nonneg, "", "n", JC_N = 2;
            c: nonneg, "", "C", JC_C = 3;
            m: positive, "", "m", JC_M = 4;
            eps_dot0: positive = "one", "1/s", "ε̇0", JC_EPS_DOT0 = 7;
        }
        /// Y0 [1 + β(ε_p + ε_i)]^n ≤ Y_max, times G/G0; G from pressure and temperature.
        SteinbergGuinan = "steinberg_guinan", STRENGTH_STEINBERG_GUINAN = 3, "Steinberg-Guinan",
        "seed eq 3.25; y_max ≥ y0; melt from its own curve" {
            y0: positive, "Pa", "Y0", SG_Y0 = 0;
            y_max: finite, "Pa", "Y_max", SG_Y_MAX = 1;
            beta: nonneg, "", "β", SG_BETA = 2;
            n: nonneg, "", "n", SG_N = 3;
            eps_i: nonneg = "zero", "", "ε_i", SG_EPS_I = 4;
            gp: finite, "1/Pa", "G'p/G0", SG_GP = 5;
            gt: finite, "1/K", "G'T/G0", SG_GT = 6;
            t_m0: positive, "K", "T_m0", SG_T_M0 = 7;
            gamma0: finite, "", "Γ0", SG_GAMMA0 = 8;
            a: finite, "", "a", SG_A = 9;
        }
        /// C0 + C1 exp(−C3 T + C4 T ln ε̇) + C5 ε_p^n, ε̇ ≥ 1/s.
        ZerilliArmstrongBcc = "zerilli_armstrong_bcc", STRENGTH_ZERILLI_ARMSTRONG_BCC = 4,
        "Zerilli-Armstrong (bcc)", "seed eq 3.23; needs `thermal.t_melt`" {
            c0: nonneg, "Pa", "C0", ZAB_C0 = 0;
            c1: nonneg, "Pa", "C1", ZAB_C1 = 1;
            c3: nonneg, "1/K", "C3", ZAB_C3 = 2;
            c4: nonneg, "1/K", "C4", ZAB_C4 = 3;
            c5: nonneg, "Pa", "C5", ZAB_C5 = 4;
            n: nonneg, "", "n", ZAB_N = 5;
        }
        /// C0 + C2 ε_p^{1/2} exp(−C3 T + C4 T ln ε̇), ε̇ ≥ 1/s.
        ZerilliArmstrongFcc = "zerilli_armstrong_fcc", STRENGTH_ZERILLI_ARMSTRONG_FCC = 5,
        "Zerilli-Armstrong (fcc)", "seed eq 3.24; needs `thermal.t_melt`" {
            c0: nonneg, "Pa", "C0", ZAF_C0 = 0;
            c2: nonneg, "Pa", "C2", ZAF_C2 = 1;
            c3: nonneg, "1/K", "C3", ZAF_C3 = 2;
            c4: nonneg, "1/K", "C4", ZAF_C4 = 3;
        }
    }
}

param_models! {
    /// Equation of state as decks and library files give it; `check` validates it.
    pub enum Eos: "k" [N_K] {
        /// p = (γ − 1) ρ e.
        IdealGas = "ideal_gas", EOS_IDEAL_GAS = 0, "ideal gas", "p = (γ − 1) ρ e" {
            gamma: above_one, "", "γ", IG_GAMMA = 0;
        }
        /// LS-DYNA *EOS_LINEAR_POLYNOMIAL: p = C0 + C1 μ + C2 μ² + C3 μ³ + (C4 + C5 μ + C6 μ²) ρ0 e,
        /// μ = ρ/ρ0 − 1, with C2 = C6 = 0 in expansion.
        Polynomial = "polynomial", EOS_POLYNOMIAL = 1, "linear polynomial",
        "LS-DYNA *EOS_LINEAR_POLYNOMIAL; c1 is the bulk modulus" {
            c0: finite = "zero", "Pa", "C0", PL_C0 = 0;
            c1: positive, "Pa", "C1", PL_C1 = 1;
            c2: finite = "zero", "Pa", "C2", PL_C2 = 2;
            c3: finite = "zero", "Pa", "C3", PL_C3 = 3;
            c4: finite = "zero", "", "C4", PL_C4 = 4;
            c5: finite = "zero", "", "C5", PL_C5 = 5;
            c6: finite = "zero", "", "C6", PL_C6 = 6;
        }
        /// Mie-Grüneisen on a linear Us = c0 + s up Hugoniot (seed eq 3.16); slot MG_K0 holds
        /// the derived ρ0 c0² (`Material::params`).
        MieGruneisen = "mie_gruneisen", EOS_MIE_GRUNEISEN = 2, "Mie-Grüneisen", "seed eq 3.16" {
            c0: positive, "m/s", "c0", MG_C0 = 0;
            s: nonneg, "", "s", MG_S = 1;
            gamma0: nonneg, "", "Γ0", MG_GAMMA0 = 2;
        }
    }
}

param_models! {
    /// Failure model of a solid as decks and library files give it; `check` validates it.
    pub enum Damage: "d" [N_D] {
        /// ε_f = [D1 + D2 exp(D3 σ*)][1 + D4 ln ε̇*][1 + D5 T*], σ* ≤ σ*_max; ΔD = Δε_p/ε_f.
        /// `mode`: operator-split softening (1 − D)σy (seed 4.4.1), or discrete failure at
        /// D = 1 (`kind_code`).
        JohnsonCook = "johnson_cook", DAMAGE_JC_SOFTENING = 1, "Johnson-Cook failure",
        "seed eqs 3.32–3.33" {
            d1: finite, "", "D1", JCD_D1 = 0;
            d2: finite, "", "D2", JCD_D2 = 1;
            d3: finite, "", "D3", JCD_D3 = 2;
            d4: finite = "zero", "", "D4", JCD_D4 = 3;
            d5: finite = "zero", "", "D5", JCD_D5 = 4;
            eps_dot0: positive = "one", "1/s", "ε̇0", JCD_EPS_DOT0 = 5;
            triaxiality_max: finite = "triaxiality_max_jc", "", "σ*_max", JCD_TRIAX_MAX = 6;
        }
        + keys { mode: String = "softening", "`\"softening\"` or `\"discrete\"`"; }
    }
}

/// `damage_kind` of Johnson-Cook failure in mode "discrete": no effect until D = 1.
pub const DAMAGE_JC_DISCRETE: u32 = 2;
/// Entries of `MaterialParams::d`.
pub const N_D: usize = 8;

impl Damage {
    /// Discrete failure at D = 1 rather than softening?
    pub fn discrete(&self) -> bool {
        matches!(self, Damage::JohnsonCook { mode, .. } if mode == "discrete")
    }
    /// The `damage_kind` both backends switch on (the mode picks one of two).
    pub fn kind_code(&self) -> u32 {
        if self.discrete() {
            DAMAGE_JC_DISCRETE
        } else {
            self.code()
        }
    }
    fn relations(&self) -> Check {
        match self {
            Damage::JohnsonCook { mode, .. } if mode != "softening" && mode != "discrete" => Err((
                "mode",
                format!("expected \"softening\" or \"discrete\", got \"{mode}\""),
            )),
            _ => Ok(()),
        }
    }
    /// All WGSL constants of the failure models.
    pub fn wgsl_all() -> String {
        Damage::wgsl_constants()
            + &format!("const DAMAGE_JC_DISCRETE: u32 = {DAMAGE_JC_DISCRETE}u;\n")
    }
}

/// Entries of `MaterialParams::k`.
pub const N_K: usize = 8;
/// Slot of the Mie-Grüneisen bulk modulus K0 = ρ0 c0² (derived, not a deck key).
pub const MG_K0: usize = 3;

impl Eos {
    /// Relations between a model's parameters (none beyond the per-key checks).
    fn relations(&self) -> Check {
        Ok(())
    }
    /// All WGSL constants of the EOS, the derived slot included.
    pub fn wgsl_all() -> String {
        Eos::wgsl_constants() + &format!("const MG_K0: u32 = {MG_K0}u;\n")
    }
}

impl Strength {
    /// Does the model need `thermal.t_melt` (it has no melt curve of its own)?
    pub fn needs_t_melt(&self) -> bool {
        !matches!(
            self,
            Strength::ElasticPlastic { .. } | Strength::SteinbergGuinan { .. }
        )
    }
    /// Relations between a model's parameters.
    fn relations(&self) -> Check {
        match self {
            Strength::SteinbergGuinan { y0, y_max, .. } if y_max < y0 => {
                Err(("y_max", format!("expected y_max ≥ y0 ({y_max} < {y0})")))
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_are_distinct_within_a_model_and_fit() {
        let mut eos = Eos::slots();
        eos.push(("mie_gruneisen", "K0 (derived)", MG_K0));
        // Kinds are unique within a family only (Johnson-Cook names a yield and a failure
        // model), so each family is checked against its own array.
        for (s, n) in [(Strength::slots(), N_Y), (eos, N_K), (Damage::slots(), N_D)] {
            for (kind, field, slot) in &s {
                assert!(*slot < n, "{kind}.{field}");
                let same = s
                    .iter()
                    .filter(|(k, _, sl)| k == kind && sl == slot)
                    .count();
                assert_eq!(same, 1, "{kind}: slot {slot} twice");
            }
        }
    }

    #[test]
    fn pack_puts_each_parameter_in_its_slot() {
        let jc = Strength::JohnsonCook {
            a: 1.0,
            b: 2.0,
            n: 3.0,
            c: 4.0,
            m: 5.0,
            eps_dot0: 6.0,
        };
        let y = jc.pack();
        assert_eq!(
            [y[JC_A], y[JC_B], y[JC_N], y[JC_C], y[JC_M], y[JC_EPS_DOT0]],
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
        );
        assert_eq!((y[5], y[6]), (0.0, 0.0));
        assert_eq!(jc.code(), STRENGTH_JOHNSON_COOK);
        let bad = Strength::JohnsonCook {
            a: 1.0,
            b: 2.0,
            n: 3.0,
            c: 4.0,
            m: 0.0,
            eps_dot0: 6.0,
        };
        assert_eq!(bad.check().unwrap_err().0, "m");
    }

    #[test]
    fn defaults_come_from_the_table() {
        let t: Strength = toml::from_str(
            "kind = \"johnson_cook\"\na = 1.0\nb = 2.0\nn = 0.5\nc = 0.01\nm = 1.0\n",
        )
        .unwrap();
        assert!(matches!(t, Strength::JohnsonCook { eps_dot0, .. } if eps_dot0 == 1.0));
        assert!(Strength::docs_table().contains("| `eps_dot0` | ε̇0 | 1/s | > 0 | 1 |"));
    }
}
