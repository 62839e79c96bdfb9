//! The Vector Field Histogram of Borenstein & Koren (IEEE T-RA 7(3), 1991): the original VFH,
//! not VFH+ (Player's `vfh` driver is VFH+). Behavior OA of SPEC §6.
//!
//! Three stages, each a kernel over plain slices:
//!
//! 1. **Certainty grid, HIMM update** ([`Vfh::update`]). The grid is the caller's `&mut [u8]`
//!    of `rows · cols` cells, row-major, row 0 at the bottom, with [`GridMap`]'s geometry: the
//!    origin is the lower-left corner of cell (0, 0) and cell `k` covers
//!    `[origin + k·cell_m, origin + (k+1)·cell_m)` (a point on an edge belongs to the
//!    upper/right cell). Sensor `i` of a ring of `n` sits at
//!    `pose + ring_radius·(cos φ, sin φ)`, `φ = θ + i·2π/n` (sensor 0 forward, counter-clockwise),
//!    looking along `φ`. A reading `r` below the sensor's maximum range adds `increment` to the
//!    cell containing the point `sensor + r·(cos φ, sin φ)` (saturating at `certainty_max`) and
//!    takes `decrement` from every cell the segment sensor → that point passes through before
//!    it (saturating at 0). A reading equal to the maximum range saw nothing: every cell the
//!    whole segment passes through is decremented and none incremented. Cells outside the grid
//!    are skipped; the segment may start outside or leave the grid.
//! 2. **Polar histogram** ([`Vfh::polar_histogram`]). Over the active window of
//!    `window_cells × window_cells` cells centred on the robot's cell, each cell with certainty
//!    `c > 0` adds the magnitude `m = c²·max(a − b·d, 0)` to the sector of its direction `β`, where
//!    `d` and `β` are the distance and direction (in cells) from the robot's exact position to the
//!    cell centre, `b = a/d_max` and `d_max = √2·(window_cells − 1)/2`. Sectors are absolute
//!    world-frame directions: sector `k` covers `[k·α, (k+1)·α)` counter-clockwise from +x,
//!    `α = 2π/sectors`, decided exactly by cross products with the sector boundaries (see
//!    `Sectors`), not by rounding an angle. The histogram is smoothed as in the paper (eq. 5),
//!    `h'_k = Σ_{i=−(l−1)}^{l−1} (l − |i|)·h_{k+i} / (2l − 1)`, circularly.
//! 3. **Steering** ([`Vfh::steer`]): valleys are circular runs of sectors with `h' < threshold`;
//!    see [`Vfh::steer`] for the choice of valley and heading, and the speed law.
//!
//! The grid traversal is Amanatides–Woo's, exact rather than sampled: the first column (row)
//! edge ahead is crossed at `t = (origin + k·cell_m − sensor_x)/cos φ`, each next one
//! `Δt = cell_m/|cos φ|` later (`t += Δt`, as A&W's tMax += tDelta), and the walk takes the next
//! crossing in `t` order. `t` and `Δt` are rounded once to fixed point (2^-40 cell) and the
//! walk adds integers, so no rounding accumulates along it. Where x and y crossings coincide (the segment runs exactly through a
//! cell corner) the walk steps diagonally: the two cells beside the corner are only touched at a
//! point, not passed through. (`grid_walk` answers a different question, visibility, and visits
//! them.) The walk stops at the hit cell, computed from the end point under the edge
//! convention, so the hit cell is never decremented by its own reading.
//!
//! The per-cycle cost (`benches/vfh.rs`) is a few microseconds: an update walks a few hundred
//! cells, a histogram visits the window's non-zero cells only. No floor, fmod or atan2 libm call
//! sits in an inner loop (the sector search starts from a polynomial estimate, or from the
//! previous cell's sector along a row).
//!
//! Inputs are validated up front (nothing is silently clamped) and an update either happens
//! whole or not at all.
//!
//! [`GridMap`]: crate::grid_map::GridMap

use std::f64::consts::{PI, SQRT_2, TAU};

use crate::error::{bounded, finite, positive, show, Error, Result};
use crate::nomad200::{Nomad200, Pose};
use crate::world::MAX_COORDINATE_M;

/// The smallest cell side a [`Vfh`] accepts, in metres: a certainty grid of sub-millimetre
/// cells is not meaningful, and the bound keeps a reading's traversal short.
pub const MIN_CELL_M: f64 = 1e-3;

/// The most cells a sensor's maximum range may span (`max_range_m / cell_m`); with the Nomad
/// 200's 6.477 m sonar and 0.1 m cells it is 65.
pub const MAX_RANGE_CELLS: f64 = 1e5;

/// The largest active window accepted, in cells per side.
pub const MAX_WINDOW_CELLS: usize = 1001;

/// The most sectors a polar histogram may have.
pub const MAX_SECTORS: usize = 3600;

/// The parameters of the 1991 VFH; `Default` gives SPEC §6's values and the calibrated
/// threshold and density (see `docs/decisions.md`, "VFH").
#[derive(Clone, Debug, PartialEq)]
pub struct VfhParams {
    /// Side of the square active window in cells, `w_s` (33); odd, at least 3.
    pub window_cells: usize,
    /// Number of sectors of the polar histogram, `n` (72, i.e. α = 5°).
    pub sectors: usize,
    /// Half-width `l` of the smoothing filter in sectors (5); `2l − 1 ≤ sectors`.
    pub smoothing_l: usize,
    /// The valley threshold `τ` on the smoothed density: sectors with `h' < τ` are free.
    pub threshold: f64,
    /// `s_max` (18 sectors): valleys wider than this are wide.
    pub s_max_sectors: usize,
    /// HIMM increment on the cell at the measured range (3).
    pub increment: u8,
    /// HIMM decrement on the cells before it (1).
    pub decrement: u8,
    /// Largest certainty value (15).
    pub certainty_max: u8,
    /// `a` of the magnitude `m = c²(a − b·d)` (1: the magnitude scale); `b = a/d_max`.
    pub magnitude_a: f64,
    /// `h_m`: the smoothed density ahead at which the speed falls to `speed_min_fraction`.
    pub density_max: f64,
    /// The turn `|Δθ|` at which the turn factor of the speed reaches 0 (π/2): the heading error
    /// at which a proportional heading controller commands its maximum rate `Ω_max`.
    pub turn_full_rad: f64,
    /// `V_min/V_max` (0): the speed fraction when the sector ahead is at `h_m` or the turn at
    /// `turn_full_rad`.
    pub speed_min_fraction: f64,
}

impl Default for VfhParams {
    fn default() -> Self {
        VfhParams {
            window_cells: 33,
            sectors: 72,
            smoothing_l: 5,
            threshold: DEFAULT_THRESHOLD,
            s_max_sectors: 18,
            increment: 3,
            decrement: 1,
            certainty_max: 15,
            magnitude_a: 1.0,
            density_max: DEFAULT_DENSITY_MAX,
            turn_full_rad: PI / 2.0,
            speed_min_fraction: 0.0,
        }
    }
}

/// Default `τ`, calibrated with `a = 1` (`tests/vfh_calibration.rs`, `docs/decisions.md` "VFH"):
/// every sector within ±10° of a wall 1.0 m or less ahead reads h' ≥ 61, every sector within
/// ±10° of the way through a 1.2 m gap or along a 1.2 m corridor h' ≤ 27; 40 is near their
/// geometric mean, a margin of 1.5 each way.
pub const DEFAULT_THRESHOLD: f64 = 40.0;

/// Default `h_m`, calibrated with `a = 1` (`tests/vfh_calibration.rs`, `docs/decisions.md` "VFH"):
/// the density ahead of a wall 0.5 m ahead (0.24 m from the body, the Nomad's stopping distance
/// at 0.5 m/s and 0.5 m/s²) is at least 93, so the speed reaches V_min there.
pub const DEFAULT_DENSITY_MAX: f64 = 90.0;

fn count_in(field: &str, value: usize, lo: usize, hi: usize) -> Result<()> {
    if value < lo || value > hi {
        return Err(Error::config(field, value, format!("must be in {lo}..={hi}")));
    }
    Ok(())
}

impl VfhParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        count_in("window_cells", self.window_cells, 3, MAX_WINDOW_CELLS)?;
        if self.window_cells.is_multiple_of(2) {
            return Err(Error::config(
                "window_cells",
                self.window_cells,
                "must be odd (the window is centred on a cell)",
            ));
        }
        count_in("sectors", self.sectors, 3, MAX_SECTORS)?;
        count_in("smoothing_l", self.smoothing_l, 1, self.sectors.div_ceil(2))?;
        positive("threshold", self.threshold)?;
        count_in("s_max_sectors", self.s_max_sectors, 1, self.sectors)?;
        count_in("certainty_max", self.certainty_max.into(), 1, 255)?;
        count_in("increment", self.increment.into(), 1, self.certainty_max.into())?;
        count_in("decrement", self.decrement.into(), 0, self.certainty_max.into())?;
        positive("magnitude_a", self.magnitude_a)?;
        positive("density_max", self.density_max)?;
        positive("turn_full_rad", self.turn_full_rad)?;
        if !(0.0..=1.0).contains(&self.speed_min_fraction) {
            return Err(Error::config("speed_min_fraction", show(self.speed_min_fraction), "must be in [0, 1]"));
        }
        Ok(())
    }

    /// `d_max = √2·(w_s − 1)/2` in cells: the distance from the window's centre to the centre
    /// of its corner cells, where the magnitude falls to 0.
    pub fn d_max_cells(&self) -> f64 {
        SQRT_2 * (self.window_cells - 1) as f64 / 2.0
    }

    /// `b = a/d_max`, so that `a − b·d_max = 0`.
    pub fn magnitude_b(&self) -> f64 {
        self.magnitude_a / self.d_max_cells()
    }

    /// The sector width `α = 2π/sectors` in radians.
    pub fn sector_rad(&self) -> f64 {
        TAU / self.sectors as f64
    }
}

/// A valley: its first and last sector, inclusive, counter-clockwise from first to last.
pub type Valley = (usize, usize);

/// The raw and smoothed polar obstacle densities, one value per sector (sector 0 starts at +x).
#[derive(Clone, Debug, PartialEq)]
pub struct PolarHistogram {
    /// `h_k`: the sum of the magnitudes of the window's cells in sector `k`.
    pub raw: Vec<f64>,
    /// `h'_k`: `raw` smoothed by [`smooth`].
    pub smoothed: Vec<f64>,
}

/// The outcome of one steering decision.
#[derive(Clone, Debug, PartialEq)]
pub struct Steering {
    /// The chosen heading, world frame, in (−π, π]; the pose's θ (wrapped) when no valley exists.
    pub heading_rad: f64,
    /// `V/V_max` in [0, 1]; 0 when no valley exists.
    pub speed_fraction: f64,
    /// False when every sector is blocked ("no valley").
    pub found: bool,
    /// `k_t`: the sector of the direction from the robot to the target.
    pub target_sector: usize,
    /// The sector of `heading_rad`.
    pub steer_sector: usize,
    /// The chosen valley `(start, end)`, inclusive, counter-clockwise from start to end;
    /// `(0, sectors − 1)` when every sector is free; `None` when none is.
    pub valley: Option<Valley>,
    /// `h'_c`: the smoothed density in the sector of the current heading θ.
    pub density_ahead: f64,
}

/// A sensor ring: the unit axis of each sensor in the robot frame, and its maximum range.
#[derive(Clone, Debug, PartialEq)]
struct Ring {
    /// `(cos b_i, sin b_i)` for bearing `b_i = i·2π/n`.
    axes: Vec<[f64; 2]>,
    max_range_m: f64,
}

impl Ring {
    fn new(count: usize, max_range_m: f64) -> Ring {
        let axes = (0..count)
            .map(|i| {
                let (s, c) = (TAU * i as f64 / count as f64).sin_cos();
                [c, s]
            })
            .collect();
        Ring { axes, max_range_m }
    }
}

/// The VFH of one robot on one certainty-grid geometry. It holds no certainty values: the
/// grid is the caller's slice, so it can live in a numpy array or a planning map's buffer.
#[derive(Clone, Debug, PartialEq)]
pub struct Vfh {
    params: VfhParams,
    rows: usize,
    cols: usize,
    cell_m: f64,
    origin_xy: [f64; 2],
    ring_radius_m: f64,
    sonar: Ring,
    ir: Ring,
    /// Cached from `params`.
    sectors: Sectors,
    b: f64,
}

/// One cell of travel in the fixed-point times of the grid walk: times are integers in units
/// of `cell_m / 2^40` (about 1e-13 cell), so crossing times closer than that are a tie.
const FIXED_T_ONE: f64 = (1u64 << 40) as f64;

/// The largest fixed-point time: beyond any segment ([`MAX_RANGE_CELLS`] · 2^40 < 2^57).
const FIXED_T_CAP: f64 = (1u64 << 62) as f64;

/// Time `t ≥ 0` (metres along a unit direction) in fixed point, `scale = 2^40/cell_m`:
/// `t·scale` rounded half up, capped at 2^62 (infinity too).
#[inline]
fn fixed_t(t: f64, scale: f64) -> i64 {
    (t * scale + 0.5).min(FIXED_T_CAP) as i64
}

/// The world coordinate of cell edge `k` (any integer) along one axis: GridMap's expression.
#[inline(always)]
fn edge(origin: f64, k: i64, cell_m: f64) -> f64 {
    origin + (k as f64) * cell_m
}

/// The (unbounded) cell index of `v` along one axis under the half-open edge convention:
/// the `k` with `edge(k) ≤ v < edge(k + 1)`, as [`crate::grid_map::GridMap::world_to_cell`].
/// `v` must be finite and within a few million cells of `origin`.
#[inline]
fn axis_index(v: f64, origin: f64, cell_m: f64) -> i64 {
    // Truncation, not floor (a libm call on baseline x86-64): the loops below settle it.
    let mut k = ((v - origin) / cell_m) as i64;
    while edge(origin, k, cell_m) > v {
        k -= 1;
    }
    while edge(origin, k + 1, cell_m) <= v {
        k += 1;
    }
    k
}

/// `angle` wrapped to (−π, π].
#[inline]
fn wrap_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
    }
}

/// `atan2(y, x)` within 1e-5 rad (Abramowitz & Stegun 4.4.49 after octant reduction), about
/// five times cheaper than libm's: it only picks the first sector [`Sectors::of_vector`] tests.
#[inline]
fn approx_atan2(y: f64, x: f64) -> f64 {
    // Written as selects, not branches: the octant of successive cells is unpredictable.
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay > ax;
    let q = if steep { ax / ay } else { ay / ax };
    let q2 = q * q;
    let p = q * (0.999_866 + q2 * (-0.330_299_5 + q2 * (0.180_141 + q2 * (-0.085_133 + q2 * 0.020_835_1))));
    let p = if steep { PI / 2.0 - p } else { p };
    let p = if x < 0.0 { PI - p } else { p };
    p.copysign(y)
}

/// The sectors of the polar histogram: sector `k` is the half-open angular interval
/// `[k·α, (k+1)·α)` counter-clockwise from +x.
///
/// Membership is decided exactly, without angles: direction `d` is in sector `k` when the
/// cross products with the boundary directions `u_k = (cos kα, sin kα)` (as doubles, with
/// `u_n = u_0 = (1, 0)`) satisfy `u_k × d ≥ 0` and `u_{k+1} × d < 0`. Every `d ≠ 0` is in exactly
/// one sector (each boundary's sign is computed once and shared by the two sectors beside it);
/// `d = 0` is put in sector 0, as `atan2(0, 0) = 0` would.
#[derive(Clone, Debug, PartialEq)]
struct Sectors {
    n: usize,
    alpha: f64,
    inv_alpha: f64,
    bounds: Vec<[f64; 2]>,
}

impl Sectors {
    fn new(n: usize) -> Sectors {
        let alpha = TAU / n as f64;
        let mut bounds: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let (s, c) = (k as f64 * alpha).sin_cos();
                [c, s]
            })
            .collect();
        bounds.push(bounds[0]);
        Sectors { n, alpha, inv_alpha: 1.0 / alpha, bounds }
    }

    #[inline(always)]
    fn cross(&self, k: usize, d: [f64; 2]) -> f64 {
        let u = self.bounds[k];
        u[0] * d[1] - u[1] * d[0]
    }

    /// The sector of direction `d` (see the type's docs).
    #[inline]
    fn of_vector(&self, d: [f64; 2]) -> usize {
        if d[0] == 0.0 && d[1] == 0.0 {
            return 0;
        }
        let mut a = approx_atan2(d[1], d[0]);
        if a < 0.0 {
            a += TAU;
        }
        // The estimate is within a sector or two of the answer.
        self.search_from(((a * self.inv_alpha) as usize).min(self.n - 1), d)
    }

    /// The sector of direction `d ≠ 0`, found by stepping from sector `k` toward the one whose
    /// cross products name `d` (the same answer from any start; quick from a near one).
    #[inline]
    fn search_from(&self, mut k: usize, d: [f64; 2]) -> usize {
        let n = self.n;
        for _ in 0..n {
            if self.cross(k, d) < 0.0 {
                k = if k == 0 { n - 1 } else { k - 1 };
            } else if self.cross(k + 1, d) >= 0.0 {
                k = if k + 1 == n { 0 } else { k + 1 };
            } else {
                break;
            }
        }
        k
    }

    /// The sector of the direction at angle `angle` (radians, any real): that of
    /// `(cos angle, sin angle)`.
    #[inline]
    fn of_angle(&self, angle: f64) -> usize {
        let (s, c) = angle.sin_cos();
        self.of_vector([c, s])
    }
}

/// Smooths a circular histogram as the 1991 paper's eq. (5):
/// `out[k] = Σ_{i=−(l−1)}^{l−1} (l − |i|)·raw[(k + i) mod n] / (2l − 1)`.
///
/// `l = 1` copies `raw`. `raw` and `out` must have the same length `n ≥ 1`, and `2l − 1 ≤ n`
/// (else each sector would count a neighbour twice); otherwise `out` is left as it is.
///
/// # Examples
/// ```
/// let mut raw = vec![0.0; 8];
/// raw[0] = 9.0;
/// let mut out = vec![0.0; 8];
/// fuzzynav_core::vfh::smooth(&raw, 2, &mut out);
/// // Weights 1, 2, 1 over 2l − 1 = 3.
/// assert_eq!(out, vec![6.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0]);
/// ```
pub fn smooth(raw: &[f64], l: usize, out: &mut [f64]) {
    let n = raw.len();
    if n == 0 || out.len() != n || l == 0 || 2 * l - 1 > n {
        return;
    }
    let reach = l - 1;
    let denom = (2 * l - 1) as f64;
    // `raw` with `reach` sectors of wrap-around either side: padded[j] = raw[(j − reach) mod n].
    let mut padded = Vec::with_capacity(n + 2 * reach);
    padded.extend_from_slice(&raw[n - reach..]);
    padded.extend_from_slice(raw);
    padded.extend_from_slice(&raw[..reach]);
    // Term by term over all sectors at once (vectorizes); each sector still sums its terms in
    // the order i = −(l−1) ..= l−1.
    out.iter_mut().for_each(|o| *o = 0.0);
    for j in 0..=2 * reach {
        let weight = (l - reach.abs_diff(j)) as f64;
        for (o, h) in out.iter_mut().zip(&padded[j..j + n]) {
            *o += weight * h;
        }
    }
    out.iter_mut().for_each(|o| *o /= denom);
}

/// The valleys of a circular histogram: maximal circular runs of sectors with
/// `smoothed[k] < threshold`, each `(start, end)` inclusive, counter-clockwise, in order of
/// `start`. One run `(0, n − 1)` when every sector is free; none when none is.
///
/// # Examples
/// ```
/// let h = [0.0, 5.0, 5.0, 0.0, 0.0, 0.0];
/// // Sectors 3, 4, 5 and, wrapping round, 0 are free: one valley from 3 to 0.
/// assert_eq!(fuzzynav_core::vfh::valleys(&h, 1.0), vec![(3, 0)]);
/// assert_eq!(fuzzynav_core::vfh::valleys(&[0.0, 5.0, 0.0, 5.0], 1.0), vec![(0, 0), (2, 2)]);
/// ```
pub fn valleys(smoothed: &[f64], threshold: f64) -> Vec<Valley> {
    let n = smoothed.len();
    let free = |k: usize| smoothed[k % n] < threshold;
    let Some(blocked) = (0..n).find(|&k| !free(k)) else {
        return if n == 0 { Vec::new() } else { vec![(0, n - 1)] };
    };
    let mut runs = Vec::new();
    let mut start = None;
    // Walk once around from just after a blocked sector, so no run is split by the wrap.
    for step in 1..=n {
        let k = (blocked + step) % n;
        match (free(k), start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                runs.push((s, (k + n - 1) % n));
                start = None;
            }
            _ => {}
        }
    }
    runs.sort_unstable();
    runs
}

impl Vfh {
    /// A VFH for a certainty grid of `rows × cols` cells of `cell_m` metres with lower-left
    /// corner `origin_xy` (a [`crate::grid_map::GridMap`]'s geometry), reading `robot`'s sonar
    /// and IR rings (ring radius, counts, maximum ranges).
    ///
    /// Refused (as [`Error::Config`], naming the field): an invalid `robot` or `params`, zero
    /// `rows` or `cols`, `cell_m` below [`MIN_CELL_M`] or not finite, an origin beyond
    /// ±[`MAX_COORDINATE_M`], or a sensor range of more than [`MAX_RANGE_CELLS`] cells.
    ///
    /// # Examples
    /// ```
    /// use fuzzynav_core::nomad200::Nomad200;
    /// use fuzzynav_core::vfh::{Vfh, VfhParams};
    /// let vfh = Vfh::new(100, 100, 0.1, [0.0, 0.0], &Nomad200::default(), VfhParams::default()).unwrap();
    /// let mut certainty = vec![0u8; 100 * 100];
    /// // Sonar 0 sees something 1 m ahead of the robot at (5, 5) facing +x; the others see nothing.
    /// let robot = Nomad200::default();
    /// let mut sonar = vec![robot.sonar_max_range_m; 16];
    /// sonar[0] = 1.0;
    /// vfh.update(&mut certainty, [5.0, 5.0, 0.0], &sonar, None).unwrap();
    /// // The sensor sits at x = 5.225: the hit at x = 6.225 is in column 62, row 50.
    /// assert_eq!(certainty[50 * 100 + 62], 3);
    /// let steering = vfh.steer(&certainty, [5.0, 5.0, 0.0], [9.0, 5.0]).unwrap();
    /// assert!(steering.found);
    /// ```
    pub fn new(
        rows: usize,
        cols: usize,
        cell_m: f64,
        origin_xy: [f64; 2],
        robot: &Nomad200,
        params: VfhParams,
    ) -> Result<Vfh> {
        robot.validate()?;
        params.validate()?;
        if rows == 0 {
            return Err(Error::config("rows", rows, "must be > 0"));
        }
        if cols == 0 {
            return Err(Error::config("cols", cols, "must be > 0"));
        }
        rows.checked_mul(cols).ok_or_else(|| Error::config("cols", cols, "rows · cols overflows"))?;
        if !(cell_m.is_finite() && cell_m >= MIN_CELL_M) {
            return Err(Error::config("cell_m", show(cell_m), format!("must be finite and >= {}", show(MIN_CELL_M))));
        }
        bounded("origin_xy[0]", origin_xy[0], MAX_COORDINATE_M)?;
        bounded("origin_xy[1]", origin_xy[1], MAX_COORDINATE_M)?;
        for (field, range) in [("sonar_max_range_m", robot.sonar_max_range_m), ("ir_max_range_m", robot.ir_max_range_m)]
        {
            if range / cell_m > MAX_RANGE_CELLS {
                return Err(Error::config(
                    field,
                    show(range),
                    format!("spans more than {MAX_RANGE_CELLS} cells of {}", show(cell_m)),
                ));
            }
        }
        Ok(Vfh {
            sectors: Sectors::new(params.sectors),
            b: params.magnitude_b(),
            params,
            rows,
            cols,
            cell_m,
            origin_xy,
            ring_radius_m: robot.sensor_ring_radius_m,
            sonar: Ring::new(robot.sonar_count, robot.sonar_max_range_m),
            ir: Ring::new(robot.ir_count, robot.ir_max_range_m),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &VfhParams {
        &self.params
    }

    /// Number of rows of the certainty grid.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns of the certainty grid.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Side of a cell in metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// World position of the lower-left corner of cell (0, 0).
    pub fn origin_xy(&self) -> [f64; 2] {
        self.origin_xy
    }

    fn check_certainty(&self, len: usize) -> Result<()> {
        let n = self.rows * self.cols;
        if len != n {
            return Err(Error::config(
                "certainty",
                format!("{len} cells"),
                format!("must hold rows · cols = {} · {} = {n} cells", self.rows, self.cols),
            ));
        }
        Ok(())
    }

    fn check_pose(pose: Pose) -> Result<()> {
        bounded("pose.x", pose[0], MAX_COORDINATE_M)?;
        bounded("pose.y", pose[1], MAX_COORDINATE_M)?;
        finite("pose.theta", pose[2])?;
        Ok(())
    }

    fn check_ranges(field: &str, ranges: &[f64], count_field: &str, ring: &Ring) -> Result<()> {
        if ranges.len() != ring.axes.len() {
            return Err(Error::config(
                field,
                format!("{} values", ranges.len()),
                format!("must hold {count_field} = {} values", ring.axes.len()),
            ));
        }
        let max = ring.max_range_m;
        if let Some((i, r)) = ranges.iter().enumerate().find(|(_, &r)| !(0.0..=max).contains(&r)) {
            return Err(Error::config(
                format!("{field}[{i}]"),
                show(*r),
                format!("must be in [0, {}] (the sensor's maximum range)", show(max)),
            ));
        }
        Ok(())
    }

    /// One HIMM update from a scan at `pose` (x, y in metres, θ in radians): each sonar reading
    /// of `sonar_m` (sensor 0 forward, counter-clockwise), then each IR reading of `ir_m` when
    /// given, updates `certainty` as the module docs say, in that order.
    ///
    /// Refused before anything is written (as [`Error::Config`]): `certainty` not of
    /// `rows · cols` cells (`certainty`), a reading count other than the robot's (`sonar_m`,
    /// `ir_m`), a reading that is NaN, negative or above the sensor's maximum range
    /// (`sonar_m[3]`), a non-finite pose or one beyond ±[`MAX_COORDINATE_M`] (`pose.x`).
    /// Values above `certainty_max` already in the grid count as `certainty_max`.
    pub fn update(&self, certainty: &mut [u8], pose: Pose, sonar_m: &[f64], ir_m: Option<&[f64]>) -> Result<()> {
        self.check_certainty(certainty.len())?;
        Self::check_pose(pose)?;
        Self::check_ranges("sonar_m", sonar_m, "sonar_count", &self.sonar)?;
        if let Some(ir) = ir_m {
            Self::check_ranges("ir_m", ir, "ir_count", &self.ir)?;
        }
        let (st, ct) = pose[2].sin_cos();
        let mut ring = |ring: &Ring, ranges: &[f64]| {
            for (&[cb, sb], &r) in ring.axes.iter().zip(ranges) {
                // The sensor's axis: its bearing rotated by θ.
                let dir = [ct * cb - st * sb, st * cb + ct * sb];
                let from = [pose[0] + self.ring_radius_m * dir[0], pose[1] + self.ring_radius_m * dir[1]];
                self.paint(certainty, from, dir, r, r < ring.max_range_m);
            }
        };
        ring(&self.sonar, sonar_m);
        if let Some(ir) = ir_m {
            ring(&self.ir, ir);
        }
        Ok(())
    }

    /// The HIMM update of one reading: −decrement on every cell the segment from `from` along
    /// the unit vector `dir` passes through before the cell holding `from + range_m·dir`,
    /// +increment on that cell when `hit`; without `hit`, −decrement along the whole segment.
    fn paint(&self, certainty: &mut [u8], from: [f64; 2], dir: [f64; 2], range_m: f64, hit: bool) {
        let (cell, [ox, oy]) = (self.cell_m, self.origin_xy);
        let (cols, rows) = (self.cols as i64, self.rows as i64);
        let end = [from[0] + range_m * dir[0], from[1] + range_m * dir[1]];
        // A segment whose bounding box misses the grid grown by a cell touches no grid cell (the
        // margin dwarfs any rounding of the walk).
        let (x0, x1) = (from[0].min(end[0]), from[0].max(end[0]));
        let (y0, y1) = (from[1].min(end[1]), from[1].max(end[1]));
        if x1 < edge(ox, -1, cell)
            || x0 > edge(ox, cols + 1, cell)
            || y1 < edge(oy, -1, cell)
            || y0 > edge(oy, rows + 1, cell)
        {
            return;
        }
        let (max, inc, dec) = (self.params.certainty_max, self.params.increment, self.params.decrement);
        let in_grid = |col: i64, row: i64| (col as u64) < cols as u64 && (row as u64) < rows as u64;
        let index = |col: i64, row: i64| (row * cols + col) as usize;

        let (mut col, mut row) = (axis_index(from[0], ox, cell), axis_index(from[1], oy, cell));
        let hit_cell = if hit { Some((axis_index(end[0], ox, cell), axis_index(end[1], oy, cell))) } else { None };
        // An axis whose reciprocal overflows (a subnormal component: the segment moves less than
        // 1e-300 m along it) is treated as not moving, so no crossing time is ever NaN.
        let step = |d: f64| -> i64 {
            if !(1.0 / d).is_finite() {
                0
            } else if d > 0.0 {
                1
            } else {
                -1
            }
        };
        let (sx, sy) = (step(dir[0]), step(dir[1]));
        // Amanatides–Woo: t of the next column (row) edge crossed, from the exact edge position,
        // then advanced by the t between edges, Δt = cell_m/|cos φ| (cell_m/|sin φ|). Times are
        // fixed point after the first crossing (see `fixed_t`): the walk is exact integer
        // arithmetic with a one-cycle loop-carried chain.
        let (inv_x, inv_y) = (1.0 / dir[0], 1.0 / dir[1]);
        let scale = FIXED_T_ONE / cell;
        let first = |origin: f64, k: i64, start: f64, inv: f64| fixed_t((edge(origin, k, cell) - start) * inv, scale);
        let mut tx = if sx != 0 { first(ox, if sx > 0 { col + 1 } else { col }, from[0], inv_x) } else { i64::MAX };
        let mut ty = if sy != 0 { first(oy, if sy > 0 { row + 1 } else { row }, from[1], inv_y) } else { i64::MAX };
        let (dtx, dty) = (fixed_t(cell * inv_x.abs(), scale), fixed_t(cell * inv_y.abs(), scale));
        let limit = fixed_t(range_m, scale);
        // A bound on the steps that no walk reaches (|Δcol| + |Δrow| + 2 ≤ 2·range/cell + 2).
        let cap = (2.0 * range_m / cell) as usize + 8;
        for _ in 0..cap {
            if hit_cell == Some((col, row)) {
                break;
            }
            if in_grid(col, row) {
                let c = &mut certainty[index(col, row)];
                *c = (*c).min(max).saturating_sub(dec);
            } else if (col >= cols && sx >= 0)
                || (col < 0 && sx <= 0)
                || (row >= rows && sy >= 0)
                || (row < 0 && sy <= 0)
            {
                // Outside and moving away: a straight segment never comes back.
                break;
            }
            // Crossings at or beyond the end are not taken; neither is a non-moving axis's
            // (i64::MAX ≥ limit). No overflow: a time taken is < limit ≤ 2^57 and Δt ≤ 2^62.
            if tx.min(ty) >= limit {
                break;
            }
            // On a tie (a cell corner) both axes step: the diagonal move. Selects, not branches:
            // which axis steps next is unpredictable.
            let (step_x, step_y) = (tx <= ty, ty <= tx);
            col += sx * step_x as i64;
            row += sy * step_y as i64;
            tx += dtx * step_x as i64;
            ty += dty * step_y as i64;
        }
        if let Some((hc, hr)) = hit_cell {
            if in_grid(hc, hr) {
                let c = &mut certainty[index(hc, hr)];
                *c = c.saturating_add(inc).min(max);
            }
        }
    }

    /// The raw polar histogram at `pose` into `raw` (one value per sector), as the module docs
    /// say. Cells are visited row by row, bottom to top, left to right within a row.
    fn histogram_into(&self, certainty: &[u8], pose: Pose, raw: &mut [f64]) {
        raw.iter_mut().for_each(|h| *h = 0.0);
        let (cell, [ox, oy]) = (self.cell_m, self.origin_xy);
        let (u, v) = ((pose[0] - ox) / cell, (pose[1] - oy) / cell);
        let (rc, rr) = (axis_index(pose[0], ox, cell), axis_index(pose[1], oy, cell));
        let half = ((self.params.window_cells - 1) / 2) as i64;
        let clip = |lo: i64, hi: i64, n: usize| (lo.max(0), hi.min(n as i64 - 1));
        let (c0, c1) = clip(rc - half, rc + half, self.cols);
        let (r0, r1) = clip(rr - half, rr + half, self.rows);
        if r0 > r1 || c0 > c1 {
            return;
        }
        let (a, b) = (self.params.magnitude_a, self.b);
        let (c0, c1) = (c0 as usize, c1 as usize);
        for row in r0 as usize..r1 as usize + 1 {
            let dy = (row as f64 + 0.5) - v;
            // The sector and column of the previous cell counted in this row: along a row the
            // direction turns monotonically, so a cell's neighbour's sector is a close start.
            let mut last: Option<(usize, usize)> = None;
            let mut add = |col: usize, c: u8| {
                let dx = (col as f64 + 0.5) - u;
                let d = (dx * dx + dy * dy).sqrt();
                let fall = a - b * d;
                if fall > 0.0 {
                    let k = match last {
                        Some((k, previous)) if previous + 1 == col && (dx != 0.0 || dy != 0.0) => {
                            self.sectors.search_from(k, [dx, dy])
                        }
                        _ => self.sectors.of_vector([dx, dy]),
                    };
                    last = Some((k, col));
                    let cf = c as f64;
                    raw[k] += cf * cf * fall;
                }
            };
            // Eight cells at a time, skipping all-zero runs (most of a window is free space).
            let cells = &certainty[row * self.cols + c0..row * self.cols + c1 + 1];
            let mut col = c0;
            let mut chunks = cells.chunks_exact(8);
            for chunk in &mut chunks {
                if u64::from_ne_bytes([chunk[0], chunk[1], chunk[2], chunk[3], chunk[4], chunk[5], chunk[6], chunk[7]])
                    != 0
                {
                    for (i, &c) in chunk.iter().enumerate() {
                        if c != 0 {
                            add(col + i, c);
                        }
                    }
                }
                col += 8;
            }
            for (i, &c) in chunks.remainder().iter().enumerate() {
                if c != 0 {
                    add(col + i, c);
                }
            }
        }
    }

    /// The raw and smoothed polar histograms at `pose` (see the module docs).
    ///
    /// Refused (as [`Error::Config`]): `certainty` of the wrong size, a bad pose.
    pub fn polar_histogram(&self, certainty: &[u8], pose: Pose) -> Result<PolarHistogram> {
        self.check_certainty(certainty.len())?;
        Self::check_pose(pose)?;
        let mut raw = vec![0.0; self.params.sectors];
        self.histogram_into(certainty, pose, &mut raw);
        let mut smoothed = vec![0.0; self.params.sectors];
        smooth(&raw, self.params.smoothing_l, &mut smoothed);
        Ok(PolarHistogram { raw, smoothed })
    }

    /// The heading and speed toward `target_xy` (the next subgoal, world metres) from `pose`.
    ///
    /// The target sector `k_t` is the sector of the direction from the robot's position to the
    /// target (θ when the target is the robot's position). Valleys are circular runs of sectors
    /// with `h' < threshold` ([`valleys`]).
    ///
    /// - Every sector free: the heading is the exact target direction.
    /// - `k_t` free: the valley holding it. Wide (more than `s_max` sectors) with `k_t` at least
    ///   `s_max/2` sectors from both borders: the exact target direction. Wide with `k_t` nearer
    ///   a border `k_n`: `k_f = k_n ± s_max` into the valley and the heading is the midpoint of
    ///   the centres of `k_n` and `k_f`. Narrow: the centre of the valley.
    /// - `k_t` blocked: the valley whose border `k_n` is circularly nearest `k_t`, then the
    ///   same wide/narrow rule (wide: midpoint of `k_n` and `k_n ± s_max`). Ties go to the
    ///   candidate whose heading is nearer θ, then to the counter-clockwise one.
    /// - No sector free: `found = false`, heading θ, speed 0.
    ///
    /// Speed:
    /// `V/V_max = (1 − min(h'_c, h_m)/h_m)·(1 − min(|Δθ|, turn_full)/turn_full)·(1 − V_min/V_max) + V_min/V_max`,
    /// with `h'_c` the smoothed density in the sector of θ and `Δθ` the turn from θ to the
    /// heading. This is the paper's `V = V'(1 − Ω/Ω_max) + V_min` with `V' = V_max(1 − h''_c/h_m)`,
    /// taking `Ω` as the rate a proportional heading controller commands,
    /// `Ω = Ω_max·min(|Δθ|, turn_full)/turn_full`, and scaled so the result stays within
    /// `[V_min, V_max]`.
    ///
    /// Refused (as [`Error::Config`]): `certainty` of the wrong size, a bad pose, a target that
    /// is not finite or beyond ±[`MAX_COORDINATE_M`] (`target_xy.x`).
    pub fn steer(&self, certainty: &[u8], pose: Pose, target_xy: [f64; 2]) -> Result<Steering> {
        self.check_certainty(certainty.len())?;
        Self::check_pose(pose)?;
        bounded("target_xy.x", target_xy[0], MAX_COORDINATE_M)?;
        bounded("target_xy.y", target_xy[1], MAX_COORDINATE_M)?;
        let n = self.params.sectors;
        let mut raw = vec![0.0; n];
        self.histogram_into(certainty, pose, &mut raw);
        let mut smoothed = vec![0.0; n];
        smooth(&raw, self.params.smoothing_l, &mut smoothed);
        Ok(self.steer_smoothed(&smoothed, pose, target_xy))
    }

    /// [`Vfh::steer`] on a smoothed histogram already computed (inputs assumed valid).
    fn steer_smoothed(&self, smoothed: &[f64], pose: Pose, target_xy: [f64; 2]) -> Steering {
        let (n, alpha) = (self.params.sectors, self.sectors.alpha);
        let theta = wrap_pi(pose[2]);
        let k_c = self.sectors.of_angle(theta);
        let (dx, dy) = (target_xy[0] - pose[0], target_xy[1] - pose[1]);
        // atan2 is in [−π, π]; −π (a target straight behind along −x) is reported as π.
        let (target_rad, k_t) = if dx == 0.0 && dy == 0.0 {
            (theta, k_c)
        } else {
            let t = dy.atan2(dx);
            (if t == -PI { PI } else { t }, self.sectors.of_vector([dx, dy]))
        };
        let density_ahead = smoothed[k_c];
        let runs = valleys(smoothed, self.params.threshold);
        let s_max = self.params.s_max_sectors;
        let half = s_max as f64 / 2.0;
        let len = |(s, e): (usize, usize)| (e + n - s) % n + 1;
        // The heading of a valley seen from border `start` (true) or `end` (false).
        let from_border = |(s, e): (usize, usize), start: bool| -> f64 {
            let angle = if len((s, e)) <= s_max {
                (s as f64 + len((s, e)) as f64 / 2.0) * alpha
            } else if start {
                (s as f64 + 0.5 + half) * alpha
            } else {
                (e as f64 + 0.5 - half) * alpha
            };
            wrap_pi(angle)
        };
        let chosen = match runs.as_slice() {
            [] => None,
            [(0, e)] if *e == n - 1 => Some((target_rad, k_t, (0, n - 1))),
            _ => {
                if let Some(&v) = runs.iter().find(|&&v| (k_t + n - v.0) % n < len(v)) {
                    let (s, e) = v;
                    let (ds, de) = ((k_t + n - s) % n, (e + n - k_t) % n);
                    if len(v) > s_max && ds as f64 >= half && de as f64 >= half {
                        Some((target_rad, k_t, v))
                    } else {
                        let heading = from_border(v, len(v) <= s_max || ds < de);
                        Some((heading, self.sectors.of_angle(heading), v))
                    }
                } else {
                    // Each valley's two borders, ranked by (distance from k_t, |turn|, clockwise)
                    // lexicographically: the start border is the counter-clockwise one.
                    type Rank = (usize, f64, bool);
                    let mut best: Option<(Rank, f64, Valley)> = None;
                    for &v in &runs {
                        let (s, e) = v;
                        for (dist, start) in [((s + n - k_t) % n, true), ((k_t + n - e) % n, false)] {
                            let heading = from_border(v, start);
                            let key = (dist, wrap_pi(heading - theta).abs(), !start);
                            if best.as_ref().is_none_or(|(best_key, _, _)| key < *best_key) {
                                best = Some((key, heading, v));
                            }
                        }
                    }
                    best.map(|(_, heading, v)| (heading, self.sectors.of_angle(heading), v))
                }
            }
        };
        match chosen {
            None => Steering {
                heading_rad: theta,
                speed_fraction: 0.0,
                found: false,
                target_sector: k_t,
                steer_sector: k_c,
                valley: None,
                density_ahead,
            },
            Some((heading, steer_sector, valley)) => {
                let p = &self.params;
                let density = density_ahead.min(p.density_max) / p.density_max;
                let turn = wrap_pi(heading - theta).abs().min(p.turn_full_rad) / p.turn_full_rad;
                let speed = (1.0 - density) * (1.0 - turn) * (1.0 - p.speed_min_fraction) + p.speed_min_fraction;
                Steering {
                    heading_rad: heading,
                    speed_fraction: speed,
                    found: true,
                    target_sector: k_t,
                    steer_sector,
                    valley: Some(valley),
                    density_ahead,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// A robot with one sonar (forward) and no IR, ring radius 0.225 m, sonar range `max`.
    fn one_sonar(max: f64) -> Nomad200 {
        Nomad200 { sonar_count: 1, ir_count: 0, sonar_max_range_m: max, ..Nomad200::default() }
    }

    fn vfh(rows: usize, cols: usize, robot: &Nomad200) -> Vfh {
        Vfh::new(rows, cols, 0.1, [0.0, 0.0], robot, VfhParams::default()).unwrap()
    }

    /// The (row, col) of every cell whose value differs from `base`.
    fn changed(grid: &[u8], cols: usize, base: u8) -> Vec<(usize, usize, u8)> {
        grid.iter().enumerate().filter(|(_, &c)| c != base).map(|(i, &c)| (i / cols, i % cols, c)).collect()
    }

    #[test]
    fn a_reading_along_x_paints_the_cells_before_the_hit_and_the_hit() {
        let robot = one_sonar(6.477);
        let v = vfh(20, 20, &robot);
        let mut grid = vec![5u8; 400];
        // The sensor sits at (0.725, 0.55): column 7, row 5. The hit at x = 1.225 is column 12.
        v.update(&mut grid, [0.5, 0.55, 0.0], &[0.5], None).unwrap();
        let mut want: Vec<(usize, usize, u8)> = (7..12).map(|c| (5, c, 4)).collect();
        want.push((5, 12, 8));
        assert_eq!(changed(&grid, 20, 5), want);
    }

    #[test]
    fn a_max_range_reading_decrements_the_whole_segment() {
        let robot = one_sonar(1.0);
        let v = vfh(20, 20, &robot);
        let mut grid = vec![5u8; 400];
        // From x = 0.725 to 1.725: columns 7..=17, none incremented.
        v.update(&mut grid, [0.5, 0.55, 0.0], &[1.0], None).unwrap();
        assert_eq!(changed(&grid, 20, 5), (7..=17).map(|c| (5, c, 4)).collect::<Vec<_>>());
    }

    #[test]
    fn a_reading_facing_down_and_backwards() {
        // θ = −π/2 rotates the forward sonar to −y. cos(−π/2) is 6e-17, not 0, so the walk
        // still crosses no column edge within 1 m.
        let robot = one_sonar(6.477);
        let v = vfh(20, 20, &robot);
        let mut grid = vec![5u8; 400];
        v.update(&mut grid, [0.55, 1.5, -PI / 2.0], &[0.6], None).unwrap();
        // Sensor at y = 1.275 (row 12), hit at y = 0.675 (row 6).
        let mut want: Vec<(usize, usize, u8)> = vec![(6, 5, 8)];
        want.extend((7..=12).map(|r| (r, 5, 4)));
        assert_eq!(changed(&grid, 20, 5), want);
    }

    #[test]
    fn a_subnormal_heading_moves_along_x_only() {
        // sin θ = −2.2e-313: 1/sin overflows; from a row edge (y = 0.1) the walk must not stall.
        let robot = one_sonar(1.0);
        let v = vfh(2, 20, &robot);
        let mut grid = vec![5u8; 40];
        v.update(&mut grid, [0.0, 0.1, -2.2250738585e-313], &[1.0], None).unwrap();
        // From x = 0.225 to 1.225 along row 1: columns 2..=12, each once.
        assert_eq!(changed(&grid, 20, 5), (2..=12).map(|c| (1, c, 4)).collect::<Vec<_>>());
    }

    #[test]
    fn through_a_corner_the_walk_steps_diagonally() {
        let robot = one_sonar(6.477);
        let v = vfh(10, 10, &robot);
        let mut grid = vec![5u8; 100];
        let d = std::f64::consts::FRAC_1_SQRT_2;
        // From the centre of cell (0, 0) at exactly 45°: x and y crossings coincide at every corner.
        v.paint(&mut grid, [0.05, 0.05], [d, d], 0.5, true);
        // 0.5 m along the diagonal ends at (0.404, 0.404), in cell (4, 4).
        let want = vec![(0, 0, 4), (1, 1, 4), (2, 2, 4), (3, 3, 4), (4, 4, 8)];
        assert_eq!(changed(&grid, 10, 5), want);
    }

    #[test]
    fn cells_outside_the_grid_are_skipped() {
        let robot = one_sonar(6.477);
        let v = vfh(3, 4, &robot);
        let mut grid = vec![5u8; 12];
        // From x = −0.275 (outside) through the whole of row 1 and out: no hit inside.
        v.update(&mut grid, [-0.5, 0.15, 0.0], &[2.0], None).unwrap();
        assert_eq!(changed(&grid, 4, 5), (0..4).map(|c| (1, c, 4)).collect::<Vec<_>>());
        // The hit beyond the right border is skipped too.
        v.update(&mut grid, [-0.5, 0.15, 0.0], &[1.0], None).unwrap();
        assert_eq!(changed(&grid, 4, 5), (0..4).map(|c| (1, c, 3)).collect::<Vec<_>>());
        // Far away and facing away: nothing.
        let before = grid.clone();
        v.update(&mut grid, [900.0, -900.0, 1.0], &[3.0], None).unwrap();
        assert_eq!(grid, before);
    }

    #[test]
    fn certainty_saturates_at_0_and_15() {
        let robot = one_sonar(6.477);
        let v = vfh(20, 20, &robot);
        let mut grid = vec![0u8; 400];
        for k in 1..=10 {
            v.update(&mut grid, [0.5, 0.55, 0.0], &[0.5], None).unwrap();
            assert_eq!(grid[5 * 20 + 12], (3 * k).min(15) as u8);
            assert_eq!(grid[5 * 20 + 11], 0);
        }
        // Garbage above the maximum counts as the maximum.
        grid[5 * 20 + 9] = 200;
        grid[5 * 20 + 12] = 250;
        v.update(&mut grid, [0.5, 0.55, 0.0], &[0.5], None).unwrap();
        assert_eq!((grid[5 * 20 + 9], grid[5 * 20 + 12]), (14, 15));
    }

    #[test]
    fn sonar_then_ir_on_a_ring() {
        let robot = Nomad200 { sonar_count: 4, ir_count: 2, ir_max_range_m: 0.5, ..Nomad200::default() };
        let v = vfh(40, 40, &robot);
        let mut grid = vec![0u8; 1600];
        // Robot at the centre of cell (20, 20); sonar 1 faces +y, IR 1 faces −x.
        let m = robot.sonar_max_range_m;
        v.update(&mut grid, [2.05, 2.05, 0.0], &[m, 0.5, m, m], Some(&[0.5, 0.3])).unwrap();
        // Sonar 1 from y = 2.275 hits y = 2.775 (row 27); IR 1 from x = 1.825 hits x = 1.525 (col 15).
        assert_eq!(changed(&grid, 40, 0), vec![(20, 15, 3), (27, 20, 3)]);
    }

    #[test]
    fn the_walk_visits_the_cells_the_segment_passes_through() {
        // Brute force: a cell is crossed when the segment [0, t_end) meets its open square; the
        // walk must visit exactly those before the hit cell (random, non-degenerate segments).
        let robot = one_sonar(6.477);
        let (rows, cols) = (30usize, 30usize);
        let v = vfh(rows, cols, &robot);
        let mut rng = Rng::new(7);
        let mut tested = 0;
        while tested < 2000 {
            let from = [rng.uniform(-0.5, 3.5), rng.uniform(-0.5, 3.5)];
            let phi = rng.uniform(-PI, PI);
            let (s, c) = phi.sin_cos();
            let r = rng.uniform(0.0, 3.0);
            let end = [from[0] + r * c, from[1] + r * s];
            // Parametric overlap of the segment with each cell's square (Liang–Barsky).
            let span = |row: usize, col: usize| -> Option<(f64, f64)> {
                let (mut t0, mut t1) = (0.0f64, r);
                for (p, d, lo, hi) in [
                    (from[0], c, col as f64 * 0.1, (col + 1) as f64 * 0.1),
                    (from[1], s, row as f64 * 0.1, (row + 1) as f64 * 0.1),
                ] {
                    let (a, b) = ((lo - p) / d, (hi - p) / d);
                    t0 = t0.max(a.min(b));
                    t1 = t1.min(a.max(b));
                }
                (t0 < t1).then_some((t0, t1))
            };
            let near_edge = |p: f64| ((p / 0.1) - (p / 0.1).round()).abs() < 1e-6;
            if near_edge(end[0]) || near_edge(end[1]) {
                continue;
            }
            let hit = (axis_index(end[0], 0.0, 0.1), axis_index(end[1], 0.0, 0.1));
            let mut want = vec![0u8; rows * cols];
            let mut degenerate = false;
            for row in 0..rows {
                for col in 0..cols {
                    if let Some((t0, t1)) = span(row, col) {
                        if t1 - t0 < 1e-6 {
                            degenerate = true;
                        }
                        if (col as i64, row as i64) != hit {
                            want[row * cols + col] = 4;
                        }
                    }
                }
            }
            if degenerate {
                continue;
            }
            if (0..cols as i64).contains(&hit.0) && (0..rows as i64).contains(&hit.1) {
                want[hit.1 as usize * cols + hit.0 as usize] = 8;
            }
            let mut grid = vec![5u8; rows * cols];
            for w in want.iter_mut().filter(|w| **w == 0) {
                *w = 5;
            }
            v.paint(&mut grid, from, [c, s], r, true);
            assert_eq!(grid, want, "from {from:?} phi {phi} r {r}");
            tested += 1;
        }
    }

    #[test]
    fn histogram_of_single_cells_by_hand() {
        let robot = Nomad200::default();
        let v = vfh(41, 41, &robot);
        let mut grid = vec![0u8; 41 * 41];
        // Robot at the centre of cell (20, 20); a cell 5 to the right (β = 0, sector 0) with
        // c = 10 and one at (+4, +3) (d = 5, β = 36.87°, sector 7) with c = 15.
        grid[20 * 41 + 25] = 10;
        grid[23 * 41 + 24] = 15;
        // A cell in the window's corner (d = 22.6 = d_max) contributes nothing.
        grid[36 * 41 + 36] = 15;
        let h = v.polar_histogram(&grid, [2.05, 2.05, 1.0]).unwrap();
        let d_max = SQRT_2 * 16.0;
        assert!((v.params().d_max_cells() - d_max).abs() < 1e-12);
        let m = |c: f64| c * c * (1.0 - 5.0 / d_max);
        for (k, &x) in h.raw.iter().enumerate() {
            let want = match k {
                0 => m(10.0),
                7 => m(15.0),
                _ => 0.0,
            };
            assert!((x - want).abs() < 1e-9, "sector {k}: {x} vs {want}");
        }
        // Outside the 33 × 33 window (17 cells away): nothing.
        let mut far = vec![0u8; 41 * 41];
        far[20 * 41 + 37] = 15;
        assert!(v.polar_histogram(&far, [2.05, 2.05, 0.0]).unwrap().raw.iter().all(|&x| x == 0.0));
    }

    #[test]
    fn sectors_are_floor_of_the_angle_and_independent_of_the_search_start() {
        for n in [3, 8, 72, 360, 3600] {
            let sectors = Sectors::new(n);
            let mut rng = Rng::new(n as u64);
            for _ in 0..2000 {
                let d = [rng.normal(0.0, 5.0), rng.normal(0.0, 5.0)];
                let k = sectors.of_vector(d);
                let q = d[1].atan2(d[0]).rem_euclid(TAU) / sectors.alpha;
                if (q - q.round()).abs() > 1e-9 {
                    assert_eq!(k, q.floor() as usize, "n {n} d {d:?}");
                }
                let start = rng.integer(0, n as i64 - 1) as usize;
                assert_eq!(sectors.search_from(start, d), k);
            }
            // Directions on a boundary start its sector; the zero vector is sector 0.
            assert_eq!(sectors.of_vector([1.0, 0.0]), 0);
            assert_eq!(sectors.of_vector([1.0, -1e-300]), n - 1);
            assert_eq!(sectors.of_vector([0.0, 0.0]), 0);
        }
        let s72 = Sectors::new(72);
        assert_eq!([s72.of_vector([0.0, 1.0]), s72.of_vector([-1.0, 0.0]), s72.of_vector([0.0, -1.0])], [18, 36, 54]);
    }

    #[test]
    fn smoothing_a_delta_gives_the_triangle() {
        let mut raw = vec![0.0; 72];
        raw[3] = 9.0;
        let mut out = vec![0.0; 72];
        smooth(&raw, 5, &mut out);
        let mut want = vec![0.0; 72];
        for i in -4i64..=4 {
            want[(3 + i).rem_euclid(72) as usize] = (5 - i.abs()) as f64;
        }
        assert_eq!(out, want);
        smooth(&raw, 1, &mut out);
        assert_eq!(out, raw);
    }

    #[test]
    fn valleys_are_circular_runs() {
        let h =
            |blocked: &[usize]| -> Vec<f64> { (0..12).map(|k| if blocked.contains(&k) { 1.0 } else { 0.0 }).collect() };
        assert_eq!(valleys(&h(&[]), 0.5), vec![(0, 11)]);
        assert_eq!(valleys(&h(&(0..12).collect::<Vec<_>>()), 0.5), vec![]);
        assert_eq!(valleys(&h(&[3, 4, 8]), 0.5), vec![(5, 7), (9, 2)]);
        assert_eq!(valleys(&h(&[0]), 0.5), vec![(1, 11)]);
        assert_eq!(valleys(&h(&[11]), 0.5), vec![(0, 10)]);
        // Equal to the threshold is blocked.
        assert_eq!(valleys(&[0.5, 0.4], 0.5), vec![(1, 1)]);
    }

    /// A smoothed histogram of 72 sectors: `blocked` sectors at 100, the others 0.
    fn histogram(blocked: impl IntoIterator<Item = usize>) -> Vec<f64> {
        let mut h = vec![0.0; 72];
        for k in blocked {
            h[k % 72] = 100.0;
        }
        h
    }

    fn deg(k: f64) -> f64 {
        wrap_pi(k.to_radians())
    }

    fn close(a: f64, b: f64) -> bool {
        wrap_pi(a - b).abs() < 1e-12
    }

    #[test]
    fn steering_cases() {
        let v = vfh(10, 10, &Nomad200::default());
        let at = |theta: f64| [0.0, 0.0, theta];
        // Target at 30° (sector 6).
        let target = [30f64.to_radians().cos(), 30f64.to_radians().sin()];

        // Every sector free: the exact target direction, full valley.
        let s = v.steer_smoothed(&histogram([]), at(0.0), target);
        assert!(s.found && close(s.heading_rad, deg(30.0)));
        assert_eq!((s.target_sector, s.steer_sector, s.valley), (6, 6, Some((0, 71))));

        // Wide valley 40..=30 (63 sectors), k_t = 6 is 24 from the end 30 and 38 from 40: target.
        let s = v.steer_smoothed(&histogram(31..40), at(0.0), target);
        assert!(s.found && close(s.heading_rad, deg(30.0)));
        assert_eq!(s.valley, Some((40, 30)));

        // Wide valley 0..=10 blocked beyond: 11 sectors, narrow → centre (5.5 sectors = 27.5°).
        let s = v.steer_smoothed(&histogram(11..72), at(0.0), target);
        assert!(close(s.heading_rad, deg(27.5)), "{}", s.heading_rad);
        assert_eq!((s.valley, s.steer_sector), (Some((0, 10)), 5));

        // Wide valley 2..=40 (39 sectors), k_t = 6 is 4 from the start 2: k_n = 2, k_f = 20,
        // heading = centre of sector 11 = 57.5°.
        let s = v.steer_smoothed(&histogram((41..72).chain(0..2)), at(0.0), target);
        assert!(close(s.heading_rad, deg(57.5)), "{}", s.heading_rad.to_degrees());
        assert_eq!(s.valley, Some((2, 40)));
        // The same from the end: valley 50..=8, k_t = 6 is 2 from the end 8: k_n = 8,
        // heading = centre of sector −1 = −2.5°.
        let s = v.steer_smoothed(&histogram(9..50), at(0.0), target);
        assert!(close(s.heading_rad, deg(-2.5)), "{}", s.heading_rad.to_degrees());
        assert_eq!((s.valley, s.steer_sector), (Some((50, 8)), 71));

        // Target blocked (sectors 0..=15 blocked): valleys 16..=40 (25, wide) and 45..=71
        // (27, wide); the nearest border to 6 is 71 (7 clockwise) → heading 71 + 0.5 − 9 = 62.5
        // sectors = 312.5°.
        let s = v.steer_smoothed(&histogram((0..16).chain(41..45)), at(0.0), target);
        assert!(close(s.heading_rad, deg(312.5)), "{}", s.heading_rad.to_degrees());
        assert_eq!(s.valley, Some((45, 71)));
        // Narrow nearest valley: 16..=20 free only → its centre 18.5 sectors = 92.5°.
        let s = v.steer_smoothed(&histogram((0..16).chain(21..72)), at(0.0), target);
        assert!(close(s.heading_rad, deg(92.5)));
        assert_eq!(s.valley, Some((16, 20)));

        // A tie: k_t = 6 blocked in 0..=12, valleys 13..=17 and 67..=71 both at 7 sectors;
        // nearer the current heading wins (θ = 90° → 13..=17's centre, 15.5 sectors = 77.5°;
        // θ = −90° → 67..=71's, 69.5 sectors = −12.5°).
        let tie = histogram((0..13).chain(18..67));
        let s = v.steer_smoothed(&tie, at(PI / 2.0), target);
        assert!(close(s.heading_rad, deg(77.5)));
        let s = v.steer_smoothed(&tie, at(-PI / 2.0), target);
        assert!(close(s.heading_rad, deg(-12.5)));
        assert_eq!(s.valley, Some((67, 71)));

        // No valley: found = false, heading θ, speed 0.
        let s = v.steer_smoothed(&histogram(0..72), at(7.0), target);
        assert!(!s.found && s.valley.is_none() && s.speed_fraction == 0.0);
        assert!(close(s.heading_rad, 7.0));
        assert_eq!(s.steer_sector, v.sectors.of_angle(wrap_pi(7.0)));
    }

    #[test]
    fn speed_falls_with_density_ahead_and_turn() {
        let p = VfhParams { density_max: 50.0, speed_min_fraction: 0.1, ..VfhParams::default() };
        let v = Vfh::new(10, 10, 0.1, [0.0, 0.0], &Nomad200::default(), p).unwrap();
        let mut h = vec![0.0; 72];
        h[0] = 20.0; // below τ = 60, so sector 0 stays free; h'_c = 20 for θ = 0.
        let s = v.steer_smoothed(&h, [0.0, 0.0, 0.0], [1.0, 0.5]);
        let turn = 0.5f64.atan2(1.0);
        let want = (1.0 - 20.0 / 50.0) * (1.0 - turn / (PI / 2.0)) * 0.9 + 0.1;
        assert!((s.speed_fraction - want).abs() < 1e-12);
        assert_eq!(s.density_ahead, 20.0);
        // A turn of π/2 or more: V_min.
        let s = v.steer_smoothed(&h, [0.0, 0.0, 0.0], [-1.0, 0.0]);
        assert!((s.speed_fraction - 0.1).abs() < 1e-12);
    }

    #[test]
    fn target_at_the_robot_is_straight_ahead() {
        let v = vfh(10, 10, &Nomad200::default());
        let s = v.steer_smoothed(&histogram([]), [0.3, 0.4, 1.0], [0.3, 0.4]);
        assert!(close(s.heading_rad, 1.0) && s.speed_fraction == 1.0);
    }

    #[test]
    fn bad_inputs_are_named() {
        let robot = Nomad200::default();
        let v = vfh(10, 10, &robot);
        let mut grid = vec![0u8; 100];
        let mut sonar = vec![1.0; 16];
        let err = |r: Result<()>| r.unwrap_err().to_string();
        sonar[3] = f64::NAN;
        assert!(err(v.update(&mut grid, [0.5; 3], &sonar, None)).starts_with("sonar_m[3] = NaN"));
        sonar[3] = -0.1;
        assert!(err(v.update(&mut grid, [0.5; 3], &sonar, None)).starts_with("sonar_m[3] = -0.1"));
        sonar[3] = 7.0;
        assert!(err(v.update(&mut grid, [0.5; 3], &sonar, None)).starts_with("sonar_m[3] = 7.0"));
        sonar[3] = 1.0;
        assert!(err(v.update(&mut grid, [0.5; 3], &sonar[..5], None)).starts_with("sonar_m = 5 values"));
        let ir = vec![1.0; 16];
        assert!(err(v.update(&mut grid, [0.5; 3], &sonar, Some(&ir))).starts_with("ir_m[0] = 1.0"));
        assert!(err(v.update(&mut grid, [0.5; 3], &sonar, Some(&ir[..2]))).starts_with("ir_m = 2 values"));
        assert!(err(v.update(&mut grid[..99], [0.5; 3], &sonar, None)).starts_with("certainty = 99 cells"));
        assert!(err(v.update(&mut grid, [f64::NAN, 0.0, 0.0], &sonar, None)).starts_with("pose.x = NaN"));
        assert!(err(v.update(&mut grid, [0.0, 2e6, 0.0], &sonar, None)).starts_with("pose.y"));
        assert!(err(v.update(&mut grid, [0.0, 0.0, f64::INFINITY], &sonar, None)).starts_with("pose.theta = inf"));
        // Nothing was written by the refused calls.
        assert!(grid.iter().all(|&c| c == 0));
        let e = v.steer(&grid, [0.5; 3], [f64::NAN, 0.0]).unwrap_err().to_string();
        assert!(e.starts_with("target_xy.x = NaN"), "{e}");
        assert!(v.polar_histogram(&grid[1..], [0.5; 3]).unwrap_err().to_string().starts_with("certainty"));

        let new = |p: VfhParams| Vfh::new(10, 10, 0.1, [0.0, 0.0], &robot, p).unwrap_err().to_string();
        let d = VfhParams::default();
        assert!(new(VfhParams { window_cells: 32, ..d.clone() }).starts_with("window_cells = 32"));
        assert!(new(VfhParams { window_cells: 1, ..d.clone() }).starts_with("window_cells = 1"));
        assert!(new(VfhParams { sectors: 2, ..d.clone() }).starts_with("sectors = 2"));
        assert!(new(VfhParams { smoothing_l: 0, ..d.clone() }).starts_with("smoothing_l = 0"));
        assert!(new(VfhParams { smoothing_l: 37, ..d.clone() }).starts_with("smoothing_l = 37"));
        assert!(new(VfhParams { threshold: 0.0, ..d.clone() }).starts_with("threshold = 0.0"));
        assert!(new(VfhParams { s_max_sectors: 73, ..d.clone() }).starts_with("s_max_sectors = 73"));
        assert!(new(VfhParams { increment: 16, ..d.clone() }).starts_with("increment = 16"));
        assert!(new(VfhParams { decrement: 16, ..d.clone() }).starts_with("decrement = 16"));
        assert!(new(VfhParams { certainty_max: 0, ..d.clone() }).starts_with("certainty_max = 0"));
        assert!(new(VfhParams { magnitude_a: f64::NAN, ..d.clone() }).starts_with("magnitude_a = NaN"));
        assert!(new(VfhParams { density_max: -1.0, ..d.clone() }).starts_with("density_max = -1.0"));
        assert!(new(VfhParams { turn_full_rad: 0.0, ..d.clone() }).starts_with("turn_full_rad = 0.0"));
        assert!(new(VfhParams { speed_min_fraction: 1.5, ..d.clone() }).starts_with("speed_min_fraction = 1.5"));
        let geometry = |rows, cols, cell, origin| {
            Vfh::new(rows, cols, cell, origin, &robot, VfhParams::default()).unwrap_err().to_string()
        };
        assert!(geometry(0, 1, 0.1, [0.0, 0.0]).starts_with("rows = 0"));
        assert!(geometry(1, 0, 0.1, [0.0, 0.0]).starts_with("cols = 0"));
        assert!(geometry(1, 1, 1e-4, [0.0, 0.0]).starts_with("cell_m = 0.0001"));
        assert!(geometry(1, 1, 0.1, [0.0, f64::NAN]).starts_with("origin_xy[1] = NaN"));
        let far = Nomad200 { sonar_max_range_m: 1000.0, ..robot.clone() };
        let e = Vfh::new(1, 1, 0.001, [0.0, 0.0], &far, VfhParams::default()).unwrap_err().to_string();
        assert!(e.starts_with("sonar_max_range_m = 1000.0"), "{e}");
    }
}
