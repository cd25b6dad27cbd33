//! VTK XML image data (`.vti`) of every cell field, for ParaView / VisIt. Cell data on the
//! uniform grid (1D and 2D runs are one cell thick in the missing directions), each array
//! inline as base64 binary Float32 with a UInt32 byte-count header (the VTK XML "binary"
//! encoding), little-endian.

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::time_tag;
use crate::derived::{Derived, STRENGTH_NAMES};
use crate::layout::GHOST;
use crate::scene::Scene;

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648) with padding.
pub fn base64(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = ((b[0] as u32) << 16) | ((b[1] as u32) << 8) | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(B64[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// One DataArray: header (byte count) and Float32 data in one base64 block.
fn data_array(name: &str, components: usize, values: &[f32]) -> String {
    let mut bytes = Vec::with_capacity(4 + 4 * values.len());
    bytes.extend_from_slice(&((4 * values.len()) as u32).to_le_bytes());
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    format!(
        "        <DataArray type=\"Float32\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"binary\">\n          {}\n        </DataArray>\n",
        base64(&bytes)
    )
}

/// The cell arrays of a `.vti` (name, components, values): density, pressure, energy,
/// velocity, each material's volume fraction and density, and the strength fields when
/// the scene has them, over the interior cells `cols` × `rows` (0 the first) of `d`'s
/// scene.
fn cell_arrays(
    d: &Derived,
    cols: &Range<usize>,
    rows: &Range<usize>,
) -> Vec<(String, usize, Vec<f32>)> {
    let (scene, f) = (d.scene, d.raw);
    let l = &scene.layout;
    // The derived fields hold the interior cells row by row.
    let pick = |v: &[f64]| -> Vec<f32> {
        rows.clone()
            .flat_map(|j| cols.clone().map(move |i| v[i + l.nx * j] as f32))
            .collect()
    };
    let mut out = Vec::new();
    for name in ["density", "pressure", "energy"] {
        out.push((name.to_string(), 1, pick(&d.field(name, 0))));
    }
    // The cell velocity of the derived view (the corner average; ¼ of an f32 sum is exact,
    // so the f32 values are those the file always held).
    let mut vel = Vec::with_capacity(3 * cols.len() * rows.len());
    for j in rows.clone() {
        for i in cols.clone() {
            let k = i + l.nx * j;
            let uy = if l.dim > 1 { d.uy[k] as f32 } else { 0.0 };
            vel.extend_from_slice(&[d.ux[k] as f32, uy, 0.0]);
        }
    }
    out.push(("velocity".to_string(), 3, vel));
    for (m, mat) in scene.deck.materials.iter().enumerate() {
        out.push((
            format!("vf_{}", mat.name),
            1,
            pick(&d.field("volume_fraction", m)),
        ));
        let rho: Vec<f32> = rows
            .clone()
            .flat_map(|j| cols.clone().map(move |i| (i + GHOST, j + GHOST)))
            .map(|(i, j)| f.rho[m * l.n + l.idx(i, j)])
            .collect();
        out.push((format!("density_{}", mat.name), 1, rho));
    }
    if l.strength {
        for name in STRENGTH_NAMES {
            out.push((name.to_string(), 1, pick(&d.field(name, 0))));
        }
    }
    out
}

/// The whole grid's image: extent in cells, origin and spacing (1D and 2D runs are one
/// cell thick in the missing directions).
fn image(whole: &Scene) -> ([usize; 2], String) {
    let l = &whole.layout;
    let g = &whole.deck.grid;
    let ny = if l.dim > 1 { l.ny } else { 1 };
    let dy = if l.dim > 1 { l.dy as f64 } else { l.dx as f64 };
    let y0 = if l.dim > 1 { g.lower_m[1] } else { 0.0 };
    let geometry = format!(
        "Origin=\"{x0:e} {y0:e} 0\" Spacing=\"{dx:e} {dy:e} {dz:e}\"",
        x0 = g.lower_m[0],
        dx = l.dx as f64,
        dz = l.dx as f64,
    );
    ([l.nx, ny], geometry)
}

/// A `.vti` of the cells `cols` × `rows` of `d` (interior cells, 0 the first), which are
/// the whole grid's from `at` on, in the image of `whole`.
fn vti_xml(
    d: &Derived,
    whole: &Scene,
    (cols, rows): (&Range<usize>, &Range<usize>),
    at: [usize; 2],
    t: f64,
) -> String {
    let ([nx, ny], geometry) = image(whole);
    let mut arrays = String::new();
    for (name, components, values) in cell_arrays(d, cols, rows) {
        arrays += &data_array(&name, components, &values);
    }
    let (x0, x1) = (cols.start + at[0], cols.end + at[0]);
    let (y0, y1) = if whole.layout.dim > 1 {
        (rows.start + at[1], rows.end + at[1])
    } else {
        (0, 1)
    };
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n  <!-- {title}, t = {t:e} s -->\n  <ImageData WholeExtent=\"0 {nx} 0 {ny} 0 1\" {geometry}>\n    <Piece Extent=\"{x0} {x1} {y0} {y1} 0 1\">\n      <CellData Scalars=\"density\" Vectors=\"velocity\">\n{arrays}      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n",
        title = whole.deck.title.replace("--", "-"),
    )
}

/// Write `fields_t<time>.vti` with density, pressure, energy, velocity, each material's
/// volume fraction and density, and the strength fields when the scene has them.
pub fn write_vti(d: &Derived, t: f64, dir: &Path) -> Result<PathBuf, String> {
    let l = &d.scene.layout;
    let xml = vti_xml(d, d.scene, (&(0..l.nx), &(0..l.ny)), [0, 0], t);
    let path = dir.join(format!("fields_t{}.vti", time_tag(t)));
    super::write_atomic(&path, xml.as_bytes())?;
    Ok(path)
}

/// Write piece `k` of the fields at `t`, `fields_t<time>_p<k>.vti`: the interior cells
/// `cells` (x, y; 0 the first) of `d` (a block of a decomposed grid, `decomp`), which are
/// the whole grid's from `at` on, in the image of the whole grid `whole`.
pub fn write_vti_piece(
    d: &Derived,
    whole: &Scene,
    cells: &[Range<usize>; 2],
    at: [usize; 2],
    k: usize,
    t: f64,
    dir: &Path,
) -> Result<PathBuf, String> {
    let xml = vti_xml(d, whole, (&cells[0], &cells[1]), at, t);
    let path = dir.join(piece_name(t, k));
    super::write_atomic(&path, xml.as_bytes())?;
    Ok(path)
}

/// The file of piece `k` of the fields at `t`.
pub fn piece_name(t: f64, k: usize) -> String {
    format!("fields_t{}_p{k}.vti", time_tag(t))
}

/// Write `fields_t<time>.pvti`, which joins the pieces (`write_vti_piece`) of the fields
/// at `t`: piece k covers the whole grid's cells `extents[k]` (x, y).
pub fn write_pvti(
    d: &Derived,
    whole: &Scene,
    extents: &[[Range<usize>; 2]],
    t: f64,
    dir: &Path,
) -> Result<PathBuf, String> {
    let ([nx, ny], geometry) = image(whole);
    let mut arrays = String::new();
    for (name, components, _) in cell_arrays(d, &(0..0), &(0..0)) {
        arrays += &format!(
            "      <PDataArray type=\"Float32\" Name=\"{name}\" NumberOfComponents=\"{components}\"/>\n"
        );
    }
    let mut pieces = String::new();
    for (k, [x, y]) in extents.iter().enumerate() {
        let (y0, y1) = if whole.layout.dim > 1 {
            (y.start, y.end)
        } else {
            (0, 1)
        };
        pieces += &format!(
            "    <Piece Extent=\"{} {} {y0} {y1} 0 1\" Source=\"{}\"/>\n",
            x.start,
            x.end,
            piece_name(t, k)
        );
    }
    let xml = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n  <!-- {title}, t = {t:e} s -->\n  <PImageData WholeExtent=\"0 {nx} 0 {ny} 0 1\" GhostLevel=\"0\" {geometry}>\n    <PCellData Scalars=\"density\" Vectors=\"velocity\">\n{arrays}    </PCellData>\n{pieces}  </PImageData>\n</VTKFile>\n",
        title = whole.deck.title.replace("--", "-"),
    );
    let path = dir.join(format!("fields_t{}.pvti", time_tag(t)));
    super::write_atomic(&path, xml.as_bytes())?;
    Ok(path)
}
