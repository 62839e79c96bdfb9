//! Loading and saving occupancy grids in the ROS map_server format (a YAML file plus an image).
//!
//! The YAML holds `image` (path relative to the YAML's directory, or absolute), `resolution`
//! (m/pixel), `origin` `[x, y, yaw]` of the lower-left pixel, `occupied_thresh`, `free_thresh`,
//! `negate` and an optional `mode` (`trinary`, the default, `scale` or `raw`). Only yaw = 0 is
//! accepted. The image is PGM (binary P5 or ASCII P2, comment lines allowed) or PNG (grey, grey +
//! alpha, RGB or RGBA, 8 bit; other sample depths are converted to 8-bit RGBA first).
//!
//! Conversion of a pixel, following Nav2's `nav2_map_server/src/map_io.cpp` where ROS 1 and
//! Nav2 agree and where this module must choose:
//! - grey value `x` = the mean of the colour channels (ROS 1 `image_loader.cpp`; Nav2 takes the
//!   same mean of R, G and B). Alpha is never averaged in (ROS 1 and Nav2 average it in for
//!   trinary maps with an alpha channel; here alpha only matters in scale mode);
//! - occupancy `p = (255 − x)/255`, or `x/255` when `negate`;
//! - *trinary*: `p ≥ occupied_thresh` → 100, `p ≤ free_thresh` → 0, else −1 (Nav2's current
//!   comparisons, as SPEC §2 asks);
//! - *scale*: alpha < 255 → −1; else `p ≥ occupied_thresh` → 100; `p ≤ free_thresh` → 0; else
//!   `rint(100 · (p − free)/(occ − free))` with ties to even, Nav2's formula (ROS 1 uses 99·);
//! - *raw*: the value is `x` itself, `negate` ignored (as in Nav2): `x` in 0..=100 is kept,
//!   255 → −1, anything else (including a non-integer RGB mean) is refused, naming the pixel.
//!
//! Image rows are flipped: the image's bottom row becomes grid row 0.
//!
//! [`save`] writes what Nav2's map_saver writes for trinary maps (100 → 0, 0 → 254, −1 → 205,
//! thresholds 0.65 and 0.196) or a lossless raw map, so that [`load`] gives the grid back
//! exactly.

use crate::error::{Error, Result};
use crate::grid_map::{GridMap, FREE, OCCUPIED, UNKNOWN};
use image::DynamicImage;
use std::io::Write;
use std::path::{Path, PathBuf};
use yaml_rust2::{Yaml, YamlLoader};

/// How pixels become cell values (the YAML's `mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LoadMode {
    Trinary,
    Scale,
    Raw,
}

/// How [`save`] encodes cell values in the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaveMode {
    /// map_saver's trinary image: 100 → 0 (black), 0 → 254 (white), −1 → 205 (grey), with
    /// `occupied_thresh: 0.65`, `free_thresh: 0.196`. Only grids holding nothing but −1, 0 and
    /// 100 can be saved this way.
    Trinary,
    /// `mode: raw`: the pixel is the value itself (0..=100), −1 → 255. Lossless for any grid.
    Raw,
}

/// A short rendering of a YAML node for error messages.
fn render(y: &Yaml) -> String {
    match y {
        Yaml::Real(s) => s.clone(),
        Yaml::Integer(i) => i.to_string(),
        Yaml::String(s) => format!("{s:?}"),
        Yaml::Boolean(b) => b.to_string(),
        Yaml::Array(a) => format!("a list of {}", a.len()),
        Yaml::Hash(_) => "a mapping".to_string(),
        Yaml::Alias(_) => "an alias".to_string(),
        Yaml::Null => "null".to_string(),
        Yaml::BadValue => "nothing".to_string(),
    }
}

/// The node of a required key, or a Map error naming it.
fn required<'a>(path: &Path, doc: &'a Yaml, key: &str) -> Result<&'a Yaml> {
    let node = &doc[key];
    if node.is_badvalue() {
        Err(Error::map(path, key, "missing required key"))
    } else {
        Ok(node)
    }
}

/// A finite number (real or integer) from a node, else a Map error naming `field`.
fn number(path: &Path, node: &Yaml, field: &str) -> Result<f64> {
    let v = match node {
        Yaml::Real(_) => node.as_f64(),
        Yaml::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match v {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(Error::map(path, field, format!("must be a finite number, got {}", render(node)))),
    }
}

/// A threshold in [0, 1].
fn threshold(path: &Path, doc: &Yaml, key: &str) -> Result<f64> {
    let v = number(path, required(path, doc, key)?, key)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(Error::map(path, key, format!("{v} is outside [0, 1]")))
    }
}

/// The map's parameters as read from the YAML.
struct MapParams {
    image: PathBuf,
    resolution_m: f64,
    origin_xy: [f64; 2],
    occupied_thresh: f64,
    free_thresh: f64,
    negate: bool,
    mode: LoadMode,
}

fn parse_yaml(path: &Path, text: &str) -> Result<MapParams> {
    let docs = YamlLoader::load_from_str(text).map_err(|e| Error::map(path, "yaml", format!("not valid YAML: {e}")))?;
    let doc = match docs.first() {
        Some(d @ Yaml::Hash(_)) => d,
        Some(d) => return Err(Error::map(path, "yaml", format!("must be a mapping of keys, got {}", render(d)))),
        None => return Err(Error::map(path, "yaml", "the file holds no YAML document")),
    };

    let image = match required(path, doc, "image")? {
        Yaml::String(s) if !s.is_empty() => PathBuf::from(s),
        other => return Err(Error::map(path, "image", format!("must be a non-empty path, got {}", render(other)))),
    };
    let image =
        if image.is_absolute() { image } else { path.parent().map_or_else(|| image.clone(), |dir| dir.join(&image)) };

    let resolution_m = number(path, required(path, doc, "resolution")?, "resolution")?;
    if resolution_m <= 0.0 {
        return Err(Error::map(path, "resolution", format!("{resolution_m} must be > 0")));
    }

    let origin_node = required(path, doc, "origin")?;
    let origin = match origin_node {
        Yaml::Array(a) if a.len() == 3 => a,
        other => {
            return Err(Error::map(
                path,
                "origin",
                format!("must be a list [x, y, yaw] of 3 numbers, got {}", render(other)),
            ))
        }
    };
    let x = number(path, &origin[0], "origin")?;
    let y = number(path, &origin[1], "origin")?;
    let yaw = number(path, &origin[2], "origin")?;
    if yaw != 0.0 {
        return Err(Error::map(path, "origin", format!("yaw = {yaw} is not supported: only yaw = 0 maps")));
    }

    let occupied_thresh = threshold(path, doc, "occupied_thresh")?;
    let free_thresh = threshold(path, doc, "free_thresh")?;
    if free_thresh >= occupied_thresh {
        return Err(Error::map(
            path,
            "free_thresh",
            format!("{free_thresh} must be < occupied_thresh = {occupied_thresh}"),
        ));
    }

    let negate = match required(path, doc, "negate")? {
        Yaml::Integer(0) | Yaml::Boolean(false) => false,
        Yaml::Integer(1) | Yaml::Boolean(true) => true,
        other => return Err(Error::map(path, "negate", format!("must be 0, 1, true or false, got {}", render(other)))),
    };

    let mode = match &doc["mode"] {
        Yaml::BadValue => LoadMode::Trinary,
        Yaml::String(s) if s == "trinary" => LoadMode::Trinary,
        Yaml::String(s) if s == "scale" => LoadMode::Scale,
        Yaml::String(s) if s == "raw" => LoadMode::Raw,
        other => {
            return Err(Error::map(path, "mode", format!("must be trinary, scale or raw, got {}", render(other))));
        }
    };

    Ok(MapParams { image, resolution_m, origin_xy: [x, y], occupied_thresh, free_thresh, negate, mode })
}

/// Reads and decodes an image, errors naming its path.
fn read_image(path: &Path) -> Result<DynamicImage> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| Error::map(path, "image", format!("cannot open the image: {e}")))?
        .with_guessed_format()
        .map_err(|e| Error::map(path, "image", format!("cannot read the image: {e}")))?;
    reader.decode().map_err(|e| Error::map(path, "image", format!("cannot decode the image: {e}")))
}

/// Per pixel (row-major, top row first): the grey value (mean of the colour channels) and alpha.
fn grey_alpha(img: DynamicImage) -> Vec<(f64, u8)> {
    match img {
        DynamicImage::ImageLuma8(b) => b.into_raw().into_iter().map(|v| (f64::from(v), 255)).collect(),
        DynamicImage::ImageLumaA8(b) => b.pixels().map(|p| (f64::from(p[0]), p[1])).collect(),
        DynamicImage::ImageRgb8(b) => {
            b.pixels().map(|p| ((f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0, 255)).collect()
        }
        other => other
            .into_rgba8()
            .pixels()
            .map(|p| ((f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0, p[3]))
            .collect(),
    }
}

/// Loads a ROS map_server map (YAML + PGM/PNG image) as a [`GridMap`].
///
/// See the module docs for the conversion of pixels. Refused (as [`Error::Map`]): an
/// unreadable or invalid YAML; a missing, ill-typed or out-of-range key, named in the error
/// (`resolution` must be > 0, thresholds in [0, 1] with `free_thresh < occupied_thresh`,
/// `origin` exactly 3 numbers with yaw = 0, `negate` 0/1/true/false, `mode` trinary, scale or
/// raw); a missing or undecodable image (the error names the image's path); in raw mode, a pixel
/// that is neither 0..=100 nor 255 (named by its image row, top = 0, and column).
pub fn load(yaml_path: &Path) -> Result<GridMap> {
    let text = std::fs::read_to_string(yaml_path)
        .map_err(|e| Error::map(yaml_path, "yaml", format!("cannot read the file: {e}")))?;
    let params = parse_yaml(yaml_path, &text)?;
    let img = read_image(&params.image)?;
    let (cols, rows) = (img.width() as usize, img.height() as usize);
    if rows == 0 || cols == 0 {
        return Err(Error::map(&params.image, "image", format!("the image is empty ({cols} × {rows} px)")));
    }
    let pixels = grey_alpha(img);
    let mut occupancy = vec![UNKNOWN; rows * cols];
    for (i, &(x, alpha)) in pixels.iter().enumerate() {
        let (img_row, col) = (i / cols, i % cols);
        let p = if params.negate { x / 255.0 } else { (255.0 - x) / 255.0 };
        let value = match params.mode {
            LoadMode::Trinary => {
                if p >= params.occupied_thresh {
                    OCCUPIED
                } else if p <= params.free_thresh {
                    FREE
                } else {
                    UNKNOWN
                }
            }
            LoadMode::Scale => {
                if alpha < 255 {
                    UNKNOWN
                } else if p >= params.occupied_thresh {
                    OCCUPIED
                } else if p <= params.free_thresh {
                    FREE
                } else {
                    let v = (100.0 * (p - params.free_thresh) / (params.occupied_thresh - params.free_thresh))
                        .round_ties_even();
                    v.clamp(0.0, 100.0) as i8
                }
            }
            LoadMode::Raw => {
                if x == 255.0 {
                    UNKNOWN
                } else if (0.0..=100.0).contains(&x) && x.fract() == 0.0 {
                    x as i8
                } else {
                    return Err(Error::map(
                        &params.image,
                        format!("pixel (row {img_row}, col {col})"),
                        format!("value {x} is not a raw occupancy: raw maps hold 0..=100, or 255 for unknown"),
                    ));
                }
            }
        };
        occupancy[(rows - 1 - img_row) * cols + col] = value;
    }
    GridMap::new(rows, cols, params.resolution_m, params.origin_xy, occupancy)
        .map_err(|e| Error::map(yaml_path, "map", e.to_string()))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, then a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let fail = |e: std::io::Error| Error::map(path, "file", format!("cannot write: {e}"));
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    tmp.as_file().sync_all().map_err(fail)?;
    tmp.persist(path).map_err(|e| fail(e.error))?;
    Ok(())
}

/// A YAML scalar for a file name: plain when safe, else single-quoted.
fn yaml_string(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
        && !s.starts_with('-')
        && Yaml::from_str(s).as_str().is_some();
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "''"))
    }
}

/// Saves `grid` as a ROS map: `<yaml stem>.pgm` (binary P5, top image row = the grid's top row)
/// beside `yaml_path`, and the YAML itself with a relative `image:`.
///
/// `origin` is written as `[x, y, 0.0]` and `resolution` with Rust's shortest round-trip
/// representation, so [`load`] returns a grid equal (`==`) to `grid`. Both files are written
/// atomically (temporary file in the target directory, then rename), the image first.
///
/// Refused (as [`Error::Map`]): a `yaml_path` without a UTF-8 file stem or whose image would be
/// the YAML itself; in [`SaveMode::Trinary`], a grid holding a value other than −1, 0 or 100
/// (it would be lost; the error names the cell and says to use [`SaveMode::Raw`]); I/O failures.
pub fn save(grid: &GridMap, yaml_path: &Path, mode: SaveMode) -> Result<()> {
    let stem = yaml_path
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| Error::map(yaml_path, "yaml_path", "needs a UTF-8 file name"))?;
    let image_name = format!("{stem}.pgm");
    let image_path = yaml_path.with_file_name(&image_name);
    if image_path == yaml_path {
        return Err(Error::map(yaml_path, "yaml_path", "the image would overwrite the YAML: use a .yaml name"));
    }
    let occupancy = grid.occupancy();
    if mode == SaveMode::Trinary {
        if let Some((i, v)) = occupancy.iter().enumerate().find(|(_, v)| !matches!(**v, UNKNOWN | FREE | OCCUPIED)) {
            return Err(Error::map(
                yaml_path,
                format!("occupancy[{i}]"),
                format!("value {v} would be lost in a trinary map (only -1, 0 and 100 survive): use SaveMode::Raw"),
            ));
        }
    }
    let (rows, cols) = (grid.rows(), grid.cols());
    let header = format!("P5\n{cols} {rows}\n255\n");
    let mut pgm = Vec::with_capacity(header.len() + rows * cols);
    pgm.extend_from_slice(header.as_bytes());
    for img_row in 0..rows {
        let row = &occupancy[(rows - 1 - img_row) * cols..(rows - img_row) * cols];
        pgm.extend(row.iter().map(|&v| match (mode, v) {
            (SaveMode::Trinary, OCCUPIED) => 0u8,
            (SaveMode::Trinary, FREE) => 254,
            (SaveMode::Trinary, _) => 205,
            (SaveMode::Raw, UNKNOWN) => 255,
            (SaveMode::Raw, v) => v.clamp(0, 100) as u8,
        }));
    }
    let mode_name = match mode {
        SaveMode::Trinary => "trinary",
        SaveMode::Raw => "raw",
    };
    let [x, y] = grid.origin_xy();
    let yaml = format!(
        "image: {}\nmode: {mode_name}\nresolution: {:?}\norigin: [{x:?}, {y:?}, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n",
        yaml_string(&image_name),
        grid.cell_m(),
    );
    write_atomic(&image_path, &pgm)?;
    write_atomic(yaml_path, yaml.as_bytes())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::fs;

    /// The shared maps, relative to the crate directory.
    const MAPS_REL: &str = "../../../shared/maps";

    fn maps_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(MAPS_REL)
    }

    /// The 3 × 2 px fixture: top row 0, 254, 205; bottom row 100, 128, 255.
    const FIXTURE: [u8; 6] = [0, 254, 205, 100, 128, 255];

    fn write_pgm(path: &Path, width: usize, height: usize, data: &[u8]) {
        let mut bytes = format!("P5\n# a comment line\n{width} {height}\n255\n").into_bytes();
        bytes.extend_from_slice(data);
        fs::write(path, bytes).unwrap();
    }

    fn yaml_text(image: &str, extra: &str) -> String {
        format!(
            "image: {image}\nresolution: 0.1\norigin: [1.5, -2, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
        )
    }

    /// Writes the fixture image and a YAML using it; returns the YAML path.
    fn fixture(dir: &Path, extra: &str) -> PathBuf {
        write_pgm(&dir.join("f.pgm"), 3, 2, &FIXTURE);
        let y = dir.join("f.yaml");
        fs::write(&y, yaml_text("f.pgm", extra)).unwrap();
        y
    }

    /// Grid values as [row 0 (bottom), row 1 (top)].
    fn rows_of(g: &GridMap) -> Vec<Vec<i8>> {
        g.occupancy().chunks(g.cols()).map(|r| r.to_vec()).collect()
    }

    #[test]
    fn trinary_fixture_cell_by_cell() {
        let dir = tempfile::tempdir().unwrap();
        let g = load(&fixture(dir.path(), "negate: 0\n")).unwrap();
        assert_eq!((g.rows(), g.cols(), g.cell_m(), g.origin_xy()), (2, 3, 0.1, [1.5, -2.0]));
        // Bottom image row (100, 128, 255) is grid row 0; 205 → p = 50/255 > 0.196 → unknown.
        assert_eq!(rows_of(&g), vec![vec![-1, -1, 0], vec![100, 0, -1]]);
        // `mode: trinary` explicitly gives the same.
        let g2 = load(&fixture(dir.path(), "negate: 0\nmode: trinary\n")).unwrap();
        assert_eq!(g, g2);
    }

    #[test]
    fn negate_fixture() {
        let dir = tempfile::tempdir().unwrap();
        let g = load(&fixture(dir.path(), "negate: 1\n")).unwrap();
        assert_eq!(rows_of(&g), vec![vec![-1, -1, 100], vec![0, 100, 100]]);
        let g2 = load(&fixture(dir.path(), "negate: true\n")).unwrap();
        assert_eq!(g, g2);
        let g3 = load(&fixture(dir.path(), "negate: false\n")).unwrap();
        assert_eq!(rows_of(&g3), vec![vec![-1, -1, 0], vec![100, 0, -1]]);
    }

    #[test]
    fn scale_fixture() {
        let dir = tempfile::tempdir().unwrap();
        let g = load(&fixture(dir.path(), "negate: 0\nmode: scale\n")).unwrap();
        // 100: p = 155/255, 100·(p − 0.196)/0.454 = 90.7 → 91; 128: 66.5 → 67; 205: 0.017 → 0.
        assert_eq!(rows_of(&g), vec![vec![91, 67, 0], vec![100, 0, 0]]);
    }

    #[test]
    fn scale_alpha_below_255_is_unknown() {
        let dir = tempfile::tempdir().unwrap();
        let img = image::GrayAlphaImage::from_raw(3, 1, vec![0, 255, 0, 254, 254, 255]).unwrap();
        img.save(dir.path().join("a.png")).unwrap();
        let y = dir.path().join("a.yaml");
        fs::write(&y, yaml_text("a.png", "negate: 0\nmode: scale\n")).unwrap();
        assert_eq!(load(&y).unwrap().occupancy(), &[100, -1, 0]);
        // Trinary ignores alpha.
        fs::write(&y, yaml_text("a.png", "negate: 0\n")).unwrap();
        assert_eq!(load(&y).unwrap().occupancy(), &[100, 100, 0]);
    }

    #[test]
    fn raw_fixture_refuses_non_raw_pixel() {
        let dir = tempfile::tempdir().unwrap();
        let e = load(&fixture(dir.path(), "negate: 0\nmode: raw\n")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("f.pgm: pixel (row 0, col 1): value 254"), "{msg}");
    }

    #[test]
    fn raw_values_kept() {
        let dir = tempfile::tempdir().unwrap();
        write_pgm(&dir.path().join("r.pgm"), 3, 2, &[0, 50, 100, 255, 7, 99]);
        let y = dir.path().join("r.yaml");
        fs::write(&y, yaml_text("r.pgm", "negate: 1\nmode: raw\n")).unwrap();
        assert_eq!(rows_of(&load(&y).unwrap()), vec![vec![-1, 7, 99], vec![0, 50, 100]]);
    }

    #[test]
    fn rows_are_flipped() {
        let dir = tempfile::tempdir().unwrap();
        // One column, three rows: top black (occupied), middle grey (unknown), bottom white (free).
        write_pgm(&dir.path().join("c.pgm"), 1, 3, &[0, 205, 254]);
        let y = dir.path().join("c.yaml");
        fs::write(&y, yaml_text("c.pgm", "negate: 0\n")).unwrap();
        let g = load(&y).unwrap();
        assert_eq!(g.occupancy(), &[0, -1, 100]);
        assert_eq!(g.world_to_cell(1.55, -2.0 + 0.25), Some((2, 0)));
        assert!(g.is_occupied(2, 0));
    }

    #[test]
    fn ascii_pgm_with_comments() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join("p2.pgm"), "P2\n# CREATOR: hand\n3 2\n# another\n255\n0 254 205\n100 128 255\n")
            .unwrap();
        let y = dir.path().join("p2.yaml");
        fs::write(&y, yaml_text("p2.pgm", "negate: 0\n")).unwrap();
        assert_eq!(rows_of(&load(&y).unwrap()), vec![vec![-1, -1, 0], vec![100, 0, -1]]);
    }

    #[test]
    fn image_path_relative_to_yaml_dir_or_absolute() {
        let dir = tempfile::tempdir().unwrap();
        fs::create_dir_all(dir.path().join("maps/img")).unwrap();
        write_pgm(&dir.path().join("maps/img/f.pgm"), 3, 2, &FIXTURE);
        let y = dir.path().join("maps/m.yaml");
        fs::write(&y, yaml_text("img/f.pgm", "negate: 0\n")).unwrap();
        let g = load(&y).unwrap();
        assert_eq!(rows_of(&g), vec![vec![-1, -1, 0], vec![100, 0, -1]]);
        let abs = dir.path().join("maps/img/f.pgm");
        let y2 = dir.path().join("abs.yaml");
        fs::write(&y2, yaml_text(abs.to_str().unwrap(), "negate: 0\n")).unwrap();
        assert_eq!(load(&y2).unwrap(), g);
    }

    #[test]
    fn png_gray_rgb_and_rgba() {
        let dir = tempfile::tempdir().unwrap();
        let y = dir.path().join("p.yaml");
        image::GrayImage::from_raw(2, 1, vec![0, 255]).unwrap().save(dir.path().join("g.png")).unwrap();
        fs::write(&y, yaml_text("g.png", "negate: 0\n")).unwrap();
        assert_eq!(load(&y).unwrap().occupancy(), &[100, 0]);
        // RGB: mean of the channels; (255, 0, 0) → 85 → p = 2/3 ≥ 0.65; (255, 255, 0) → 170 → unknown.
        let rgb = vec![255, 0, 0, 255, 255, 0, 255, 255, 255];
        image::RgbImage::from_raw(3, 1, rgb).unwrap().save(dir.path().join("c.png")).unwrap();
        fs::write(&y, yaml_text("c.png", "negate: 0\n")).unwrap();
        assert_eq!(load(&y).unwrap().occupancy(), &[100, -1, 0]);
        let rgba = vec![255, 0, 0, 255, 255, 255, 0, 10, 254, 254, 254, 0, 0, 0, 0, 255];
        image::RgbaImage::from_raw(2, 2, rgba).unwrap().save(dir.path().join("a.png")).unwrap();
        fs::write(&y, yaml_text("a.png", "negate: 0\n")).unwrap();
        // Top image row (red, yellow) becomes grid row 1.
        assert_eq!(load(&y).unwrap().occupancy(), &[0, 100, 100, -1]);
        fs::write(&y, yaml_text("a.png", "negate: 0\nmode: scale\n")).unwrap();
        assert_eq!(load(&y).unwrap().occupancy(), &[-1, 100, 100, -1]);
    }

    #[test]
    fn yaw_other_than_zero_refused() {
        let dir = tempfile::tempdir().unwrap();
        write_pgm(&dir.path().join("f.pgm"), 3, 2, &FIXTURE);
        let y = dir.path().join("y.yaml");
        let text = yaml_text("f.pgm", "negate: 0\n").replace("[1.5, -2, 0.0]", "[1.5, -2, 1.57]");
        fs::write(&y, text).unwrap();
        let e = load(&y).unwrap_err();
        assert!(matches!(&e, Error::Map { field, .. } if field == "origin"));
        assert!(e.to_string().ends_with("origin: yaw = 1.57 is not supported: only yaw = 0 maps"), "{e}");
        // Integers are accepted in the origin.
        let text = yaml_text("f.pgm", "negate: 0\n").replace("[1.5, -2, 0.0]", "[1, -2, 0]");
        fs::write(&y, text).unwrap();
        assert_eq!(load(&y).unwrap().origin_xy(), [1.0, -2.0]);
    }

    #[test]
    fn missing_keys_refused_naming_the_key() {
        let dir = tempfile::tempdir().unwrap();
        write_pgm(&dir.path().join("f.pgm"), 3, 2, &FIXTURE);
        let full = yaml_text("f.pgm", "negate: 0\n");
        let y = dir.path().join("m.yaml");
        for key in ["image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate"] {
            let text: String = full.lines().filter(|l| !l.starts_with(key)).map(|l| format!("{l}\n")).collect();
            fs::write(&y, text).unwrap();
            let e = load(&y).unwrap_err();
            assert!(e.to_string().ends_with(&format!("{key}: missing required key")), "{key}: {e}");
        }
    }

    #[test]
    fn ill_typed_and_out_of_range_keys_refused() {
        let dir = tempfile::tempdir().unwrap();
        write_pgm(&dir.path().join("f.pgm"), 3, 2, &FIXTURE);
        let y = dir.path().join("b.yaml");
        let base = yaml_text("f.pgm", "negate: 0\n");
        let cases = [
            ("resolution: 0.1", "resolution: -0.1", "resolution"),
            ("resolution: 0.1", "resolution: 0", "resolution"),
            ("resolution: 0.1", "resolution: abc", "resolution"),
            ("resolution: 0.1", "resolution: .nan", "resolution"),
            ("origin: [1.5, -2, 0.0]", "origin: [1.5, -2]", "origin"),
            ("origin: [1.5, -2, 0.0]", "origin: [1.5, -2, 0, 0]", "origin"),
            ("origin: [1.5, -2, 0.0]", "origin: [1.5, x, 0]", "origin"),
            ("origin: [1.5, -2, 0.0]", "origin: 3", "origin"),
            ("occupied_thresh: 0.65", "occupied_thresh: 1.5", "occupied_thresh"),
            ("free_thresh: 0.196", "free_thresh: -0.1", "free_thresh"),
            ("free_thresh: 0.196", "free_thresh: 0.65", "free_thresh"),
            ("negate: 0", "negate: 2", "negate"),
            ("negate: 0", "negate: yes please", "negate"),
            ("negate: 0", "negate: 0\nmode: fancy", "mode"),
            ("image: f.pgm", "image: [a]", "image"),
        ];
        for (from, to, key) in cases {
            fs::write(&y, base.replace(from, to)).unwrap();
            match load(&y) {
                Err(Error::Map { field, .. }) => assert_eq!(field, key, "{to}"),
                other => panic!("{to}: {other:?}"),
            }
        }
        fs::write(&y, "- just\n- a list\n").unwrap();
        assert!(load(&y).is_err());
        fs::write(&y, "image: [unclosed\n").unwrap();
        assert!(load(&y).is_err());
    }

    #[test]
    fn missing_or_undecodable_files_name_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let e = load(&dir.path().join("nope.yaml")).unwrap_err();
        assert!(e.to_string().contains("nope.yaml"), "{e}");
        let y = dir.path().join("m.yaml");
        fs::write(&y, yaml_text("absent.pgm", "negate: 0\n")).unwrap();
        let e = load(&y).unwrap_err();
        assert!(e.to_string().contains("absent.pgm: image: cannot open"), "{e}");
        fs::write(dir.path().join("junk.pgm"), b"this is not an image").unwrap();
        fs::write(&y, yaml_text("junk.pgm", "negate: 0\n")).unwrap();
        let e = load(&y).unwrap_err();
        assert!(e.to_string().contains("junk.pgm: image:"), "{e}");
        fs::write(dir.path().join("short.pgm"), b"P5\n3 2\n255\n\x00\x01").unwrap();
        fs::write(&y, yaml_text("short.pgm", "negate: 0\n")).unwrap();
        let e = load(&y).unwrap_err();
        assert!(e.to_string().contains("short.pgm: image:"), "{e}");
    }

    /// (width, height, pixels top row first) of a binary PGM, parsed independently.
    fn parse_pgm(bytes: &[u8]) -> (usize, usize, &[u8]) {
        assert_eq!(&bytes[..2], b"P5");
        let mut pos = 2;
        let mut fields = Vec::new();
        while fields.len() < 3 {
            match bytes[pos] {
                b'#' => {
                    while bytes[pos] != b'\n' {
                        pos += 1;
                    }
                }
                c if c.is_ascii_whitespace() => pos += 1,
                _ => {
                    let start = pos;
                    while bytes[pos].is_ascii_digit() {
                        pos += 1;
                    }
                    fields.push(std::str::from_utf8(&bytes[start..pos]).unwrap().parse::<usize>().unwrap());
                }
            }
        }
        assert_eq!(fields[2], 255);
        pos += 1; // the single whitespace after maxval
        let (w, h) = (fields[0], fields[1]);
        assert_eq!(bytes.len() - pos, w * h);
        (w, h, &bytes[pos..])
    }

    /// Loads a real map and checks it against an independent reading of its PGM.
    fn check_real_map(yaml: &str, pgm: &str, cols: usize, rows: usize, cell_m: f64, origin: [f64; 2], free: f64) {
        let g = load(&maps_dir().join(yaml)).unwrap();
        assert_eq!((g.rows(), g.cols(), g.cell_m(), g.origin_xy()), (rows, cols, cell_m, origin));
        let bytes = fs::read(maps_dir().join(pgm)).unwrap();
        let (w, h, px) = parse_pgm(&bytes);
        assert_eq!((w, h), (cols, rows));
        let classify = |v: u8| {
            let p = (255.0 - f64::from(v)) / 255.0;
            if p >= 0.65 {
                100
            } else if p <= free {
                0
            } else {
                -1
            }
        };
        let (mut n_occ, mut n_free, mut n_unk) = (0, 0, 0);
        for &v in px {
            match classify(v) {
                100 => n_occ += 1,
                0 => n_free += 1,
                _ => n_unk += 1,
            }
        }
        let count = |m: Vec<bool>| m.iter().filter(|&&b| b).count();
        assert_eq!(count(g.occupied_mask()), n_occ, "{yaml} occupied");
        assert_eq!(count(g.free_mask()), n_free, "{yaml} free");
        assert_eq!(count(g.unknown_mask()), n_unk, "{yaml} unknown");
        assert!(n_occ > 0 && n_free > 0, "{yaml}: {n_occ} occupied, {n_free} free");
        // Specific pixels: the first black one and the last of each class, at their flipped cells.
        let first_black = px.iter().position(|&v| v == 0).unwrap();
        let (r, c) = (first_black / w, first_black % w);
        assert!(g.is_occupied(h - 1 - r, c));
        for i in [0, px.len() - 1, px.len() / 2, first_black + 1] {
            let (r, c) = (i / w, i % w);
            assert_eq!(g.occupancy()[(h - 1 - r) * w + c], classify(px[i]), "{yaml} pixel ({r}, {c})");
        }
        // The whole grid, cell by cell.
        for (i, &v) in px.iter().enumerate() {
            let (r, c) = (i / w, i % w);
            assert_eq!(g.occupancy()[(h - 1 - r) * w + c], classify(v));
        }
    }

    #[test]
    fn real_map_depot() {
        check_real_map("depot/depot.yaml", "depot/depot.pgm", 604, 307, 0.05, [0.0, 0.0], 0.25);
    }

    #[test]
    fn real_map_warehouse() {
        check_real_map("warehouse/warehouse.yaml", "warehouse/warehouse.pgm", 1006, 1674, 0.03, [-15.1, -25.0], 0.1);
    }

    #[test]
    fn real_map_turtlebot3_world() {
        check_real_map("turtlebot3_world/map.yaml", "turtlebot3_world/map.pgm", 384, 384, 0.05, [-10.0, -10.0], 0.196);
    }

    #[test]
    fn save_load_round_trip_trinary() {
        let dir = tempfile::tempdir().unwrap();
        let values: Vec<i8> = (0..35).map(|i| [-1, 0, 100][(i * 7 + i / 3) % 3]).collect();
        let g = GridMap::new(5, 7, 0.1 + 0.2, [-15.1, 1.0 / 3.0], values).unwrap();
        let y = dir.path().join("saved.yaml");
        save(&g, &y, SaveMode::Trinary).unwrap();
        assert_eq!(load(&y).unwrap(), g);
        let text = fs::read_to_string(&y).unwrap();
        assert!(text.contains("image: saved.pgm\nmode: trinary\n"), "{text}");
        let pgm = fs::read(dir.path().join("saved.pgm")).unwrap();
        assert!(pgm.starts_with(b"P5\n7 5\n255\n"));
        // The top image row is the grid's top row, in map_saver's values.
        let top: Vec<u8> = g.occupancy()[28..35].iter().map(|&v| [205, 254, 0][((v + 1) as usize).min(2)]).collect();
        assert_eq!(&pgm[pgm.len() - 35..pgm.len() - 28], &top[..]);
        // Loads like the original map would in Nav2: the real depot map survives a round trip.
        let depot = load(&maps_dir().join("depot/depot.yaml")).unwrap();
        let y2 = dir.path().join("depot_copy.yaml");
        save(&depot, &y2, SaveMode::Trinary).unwrap();
        assert_eq!(load(&y2).unwrap(), depot);
        // Overwriting an existing map works.
        save(&depot, &y, SaveMode::Trinary).unwrap();
        assert_eq!(load(&y).unwrap(), depot);
    }

    #[test]
    fn save_load_round_trip_raw() {
        let dir = tempfile::tempdir().unwrap();
        let values: Vec<i8> = (0..102).map(|i| i as i8 - 1).collect();
        let g = GridMap::new(6, 17, 1e-3 / 3.0, [1e-7, -123456.789e3], values).unwrap();
        let y = dir.path().join("raw.yaml");
        save(&g, &y, SaveMode::Raw).unwrap();
        assert_eq!(load(&y).unwrap(), g);
        assert!(fs::read_to_string(&y).unwrap().contains("mode: raw\n"));
    }

    #[test]
    fn trinary_save_refuses_intermediate_values() {
        let dir = tempfile::tempdir().unwrap();
        let g = GridMap::new(1, 3, 0.1, [0.0, 0.0], vec![0, 50, 100]).unwrap();
        let y = dir.path().join("t.yaml");
        let e = save(&g, &y, SaveMode::Trinary).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("occupancy[1]") && msg.contains("50") && msg.contains("use SaveMode::Raw"), "{msg}");
        assert!(!y.exists() && !dir.path().join("t.pgm").exists());
        save(&g, &y, SaveMode::Raw).unwrap();
        assert_eq!(load(&y).unwrap(), g);
    }

    #[test]
    fn save_quotes_unusual_image_names() {
        let dir = tempfile::tempdir().unwrap();
        let g = GridMap::new(1, 2, 0.05, [0.0, 0.0], vec![0, 100]).unwrap();
        let y = dir.path().join("my map: 'v2'.yaml");
        save(&g, &y, SaveMode::Trinary).unwrap();
        assert_eq!(load(&y).unwrap(), g);
        let e = save(&g, &dir.path().join("x.pgm"), SaveMode::Trinary).unwrap_err();
        assert!(e.to_string().contains("yaml_path"), "{e}");
    }
}
