//! U.S. Standard Atmosphere 1976 up to 86 km geometric height (the seven layers below the
//! geopotential height 84 852 m), with an optional site temperature offset.
//!
//! Constants are those of the 1976 standard (`R* = 8.31432 J/(mol K)`, `M = 0.0289644 kg/mol`,
//! `g0 = 9.80665 m/s^2`, `r0 = 6 356 766 m`), which reproduce its published tables; the layer
//! formulas use the *signed* lapse rate (`dissertation-digest.md` §1.5).
//!
//! **Temperature offset** `dT` ("ISA + dT"): the temperature is `T_std(H) + dT` at every height,
//! the sea-level pressure stays 101 325 Pa and the pressure follows from the hydrostatic law
//! with the shifted temperature (so the base pressures of the upper layers are recomputed); the
//! density then follows from the ideal-gas law `rho = p M / (R* T)`. A warm day therefore gives a
//! lower density near the ground and a slower fall of pressure with height.
//!
//! **Above 86 km** (geopotential 84 852 m) the top layer is extended isothermally at its top
//! temperature: pressure and density keep falling exponentially and never become NaN. Below
//! sea level the first layer is extended downwards, to -5 km (lower heights are clamped there).

use std::sync::{Arc, Mutex, OnceLock};

use crate::error::{Error, Result};

/// Universal gas constant of the 1976 standard, J/(mol K).
pub const R_STAR: f64 = 8.31432;
/// Molar mass of air below 86 km, kg/mol.
pub const MOLAR_MASS_AIR: f64 = 0.028_964_4;
/// Standard gravity of the 1976 standard, m/s^2.
pub const G0_US76: f64 = 9.80665;
/// Earth radius used for the geopotential conversion, m.
pub const EARTH_RADIUS_US76_M: f64 = 6_356_766.0;
/// Sea-level pressure, Pa.
pub const P0_PA: f64 = 101_325.0;
/// Sea-level temperature, K.
pub const T0_K: f64 = 288.15;
/// Ratio of specific heats of air.
pub const GAMMA_AIR: f64 = 1.4;
/// Lowest geometric height evaluated; lower heights are clamped to it, m.
pub const MIN_ALTITUDE_M: f64 = -5000.0;
/// Geopotential height of the top of the seven-layer model, m.
pub const TOP_GEOPOTENTIAL_M: f64 = 84_852.0;

/// `g0 M / R*`, K/m: the hydrostatic constant.
const HYDRO: f64 = G0_US76 * MOLAR_MASS_AIR / R_STAR;

/// Base geopotential heights of the seven layers, m.
const LAYER_BASE_M: [f64; 7] = [
    0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0,
];
/// Geopotential height of the tropopause (top of the lowest layer, which cools with height), m.
pub(crate) const TROPOPAUSE_GEOPOTENTIAL_M: f64 = LAYER_BASE_M[1];
/// Signed lapse rates `dT/dH` of the seven layers, K/m.
const LAPSE_K_PER_M: [f64; 7] = [-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002];

/// Geometric heights of the layer boundaries (the six layer tops below 84 852 m geopotential,
/// and that top itself, above which the isothermal extension starts), m: the density's slope
/// jumps there.
pub(crate) fn layer_boundaries_geometric_m() -> [f64; 7] {
    std::array::from_fn(|i| {
        geometric_height_m(
            LAYER_BASE_M
                .get(i + 1)
                .copied()
                .unwrap_or(TOP_GEOPOTENTIAL_M),
        )
    })
}

/// Geopotential height `H = r0 z / (r0 + z)` of a geometric height `z`, m.
#[must_use]
pub fn geopotential_height_m(geometric_m: f64) -> f64 {
    EARTH_RADIUS_US76_M * geometric_m / (EARTH_RADIUS_US76_M + geometric_m)
}

/// Geometric height `z = r0 H / (r0 - H)` of a geopotential height `H`, m.
#[must_use]
pub fn geometric_height_m(geopotential_m: f64) -> f64 {
    EARTH_RADIUS_US76_M * geopotential_m / (EARTH_RADIUS_US76_M - geopotential_m)
}

/// The state of the air at one height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereState {
    /// Temperature, K.
    pub temperature_k: f64,
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Speed of sound `sqrt(gamma R* T / M)`, m/s.
    pub speed_of_sound_m_s: f64,
}

/// The U.S. Standard Atmosphere 1976 with an optional temperature offset (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StandardAtmosphere {
    offset_k: f64,
    /// Temperature at each layer base, offset included, K.
    base_t: [f64; 8],
    /// Pressure at each layer base (index 7: the top, 84 852 m), Pa.
    base_p: [f64; 8],
}

impl Default for StandardAtmosphere {
    fn default() -> Self {
        Self::build(0.0)
    }
}

impl StandardAtmosphere {
    /// The standard day (no temperature offset).
    #[must_use]
    pub fn standard() -> Self {
        Self::default()
    }

    /// The standard atmosphere shifted by `temperature_offset_k` at every height.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless the offset is finite and within -100..=100 K (the coldest
    /// standard temperature is 186.9 K, so the air stays well above 0 K).
    pub fn new(temperature_offset_k: f64) -> Result<Self> {
        if !(temperature_offset_k.is_finite() && temperature_offset_k.abs() <= 100.0) {
            return Err(Error::OutOfRange {
                name: "temperature offset",
                value: temperature_offset_k,
                allowed: "finite, -100 K to 100 K",
            });
        }
        Ok(Self::build(temperature_offset_k))
    }

    fn build(offset_k: f64) -> Self {
        let mut base_t = [0.0; 8];
        let mut base_p = [0.0; 8];
        base_t[0] = T0_K + offset_k;
        base_p[0] = P0_PA;
        for i in 0..7 {
            let top = if i == 6 {
                TOP_GEOPOTENTIAL_M
            } else {
                LAYER_BASE_M[i + 1]
            };
            let dh = top - LAYER_BASE_M[i];
            base_t[i + 1] = base_t[i] + LAPSE_K_PER_M[i] * dh;
            base_p[i + 1] = layer_pressure(base_p[i], base_t[i], LAPSE_K_PER_M[i], dh);
        }
        Self {
            offset_k,
            base_t,
            base_p,
        }
    }

    /// The temperature offset, K.
    #[must_use]
    pub fn temperature_offset_k(&self) -> f64 {
        self.offset_k
    }

    /// The layer index (0..=6, or 7 above the top) and the height above its base.
    fn layer(h_geo: f64) -> (usize, f64) {
        if h_geo >= TOP_GEOPOTENTIAL_M {
            return (7, h_geo - TOP_GEOPOTENTIAL_M);
        }
        let i = LAYER_BASE_M.partition_point(|&b| b <= h_geo).max(1) - 1;
        (i, h_geo - LAYER_BASE_M[i])
    }

    /// Temperature and pressure at a geopotential height, K and Pa.
    pub(crate) fn temperature_pressure_geo(&self, h_geo: f64) -> (f64, f64) {
        let (i, dh) = Self::layer(h_geo);
        let lapse = if i == 7 { 0.0 } else { LAPSE_K_PER_M[i] };
        let t = self.base_t[i] + lapse * dh;
        (t, layer_pressure(self.base_p[i], self.base_t[i], lapse, dh))
    }

    /// Density at a geopotential height, kg/m^3 (exact formulas).
    #[cfg(test)]
    fn density_geo(&self, h_geo: f64) -> f64 {
        let (t, p) = self.temperature_pressure_geo(h_geo);
        p * MOLAR_MASS_AIR / (R_STAR * t)
    }

    /// Density (kg/m^3) and its derivative with geometric height (kg/m^4), exact formulas:
    /// `d ln rho / dH = -(g0 M / R* + L) / T` and `dH/dz = (r0/(r0+z))^2`.
    pub(crate) fn density_slope(&self, altitude_m: f64) -> (f64, f64) {
        let z = altitude_m.clamp(MIN_ALTITUDE_M, 1e12);
        let h_geo = geopotential_height_m(z);
        let (i, _) = Self::layer(h_geo);
        let lapse = if i == 7 { 0.0 } else { LAPSE_K_PER_M[i] };
        let (t, p) = self.temperature_pressure_geo(h_geo);
        let rho = p * MOLAR_MASS_AIR / (R_STAR * t);
        let r = EARTH_RADIUS_US76_M / (EARTH_RADIUS_US76_M + z);
        (rho, -rho * (HYDRO + lapse) / t * r * r)
    }

    /// The state of the air at a geometric height above sea level (clamped below at -5 km;
    /// NaN only for a NaN height).
    #[must_use]
    pub fn at(&self, altitude_m: f64) -> AtmosphereState {
        // Above 1e12 m nothing changes any more (the density has long underflowed to 0).
        let h_geo = geopotential_height_m(altitude_m.clamp(MIN_ALTITUDE_M, 1e12));
        let (t, p) = self.temperature_pressure_geo(h_geo);
        AtmosphereState {
            temperature_k: t,
            pressure_pa: p,
            density_kg_m3: p * MOLAR_MASS_AIR / (R_STAR * t),
            speed_of_sound_m_s: speed_of_sound(t),
        }
    }

    /// Density at a geometric height above sea level, kg/m^3.
    #[must_use]
    pub fn density(&self, altitude_m: f64) -> f64 {
        self.at(altitude_m).density_kg_m3
    }
}

/// Speed of sound at temperature `t`, m/s.
#[must_use]
pub fn speed_of_sound(temperature_k: f64) -> f64 {
    (GAMMA_AIR * R_STAR / MOLAR_MASS_AIR * temperature_k).sqrt()
}

/// Pressure `dh` above the base of a layer with base pressure `p_b`, base temperature `t_b`
/// and signed lapse rate `lapse` (hydrostatic law).
fn layer_pressure(p_b: f64, t_b: f64, lapse: f64, dh: f64) -> f64 {
    if lapse == 0.0 {
        p_b * (-HYDRO * dh / t_b).exp()
    } else {
        p_b * ((t_b + lapse * dh) / t_b).powf(-HYDRO / lapse)
    }
}

/// Cells of the fast table: 250 m of geometric height each, from -2 km to 86 km.
const CELL_M: f64 = 250.0;
const TABLE_MIN_M: f64 = -2000.0;
const CELLS: usize = 352;
/// Polynomial degree per cell (5 coefficients): the relative error is below 1e-12.
const COEFFS: usize = 5;

/// One polynomial piece in `x = (z - center) * scale`, `x` in [-1, 1] on its interval.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    center: f64,
    scale: f64,
    density: [f64; COEFFS],
    sound: [f64; COEFFS],
}

/// A table cell: one piece, or two split at a layer boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    split: f64,
    below: Piece,
    above: Piece,
}

/// Density and speed of sound as piecewise polynomials in **geometric** height, for the hot
/// loop of the integrator: no `powf`, no division (the geopotential conversion is folded into
/// the fit). Cells holding a layer boundary are split there, so every piece is smooth. Outside
/// -2..86 km the exact formulas are used.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DensityTable {
    atmosphere: StandardAtmosphere,
    cells: Vec<Cell>,
}

/// Estrin's scheme for a degree-4 polynomial (short dependency chain).
#[inline(always)]
fn poly4(c: &[f64; COEFFS], x: f64) -> f64 {
    // Plain multiply-adds: `f64::mul_add` is a slow library call without the FMA target feature.
    let x2 = x * x;
    let lo = c[1] * x + c[0];
    let mid = c[3] * x + c[2];
    (c[4] * x2 + mid) * x2 + lo
}

/// Tables kept by [`DensityTable::shared`]: most recently used last.
const SHARED_TABLES: usize = 16;

impl DensityTable {
    /// The table of an atmosphere from a process-wide cache keyed by the temperature offset:
    /// the fit costs about 200 µs (716 pieces, each from exact `powf` evaluations), far more
    /// than one flight, so every [`crate::flight::FlightModel`] of the same offset shares one.
    /// The cache holds the last [`SHARED_TABLES`] offsets (about 70 kB each).
    pub(crate) fn shared(atmosphere: &StandardAtmosphere) -> Arc<Self> {
        static CACHE: OnceLock<Mutex<Vec<Arc<DensityTable>>>> = OnceLock::new();
        let key = atmosphere.offset_k.to_bits();
        let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
        // A panic elsewhere while the lock was held cannot leave the list inconsistent (every
        // entry is complete), so a poisoned lock is still usable.
        let mut list = cache
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(i) = list
            .iter()
            .position(|t| t.atmosphere.offset_k.to_bits() == key)
        {
            let table = list.remove(i);
            list.push(Arc::clone(&table));
            return table;
        }
        // Built under the lock: concurrent first calls for one offset build it once.
        let table = Arc::new(Self::new(atmosphere));
        if list.len() >= SHARED_TABLES {
            list.remove(0);
        }
        list.push(Arc::clone(&table));
        table
    }

    pub(crate) fn new(atmosphere: &StandardAtmosphere) -> Self {
        let boundaries: Vec<f64> = LAYER_BASE_M[1..]
            .iter()
            .map(|&h| geometric_height_m(h))
            .collect();
        let piece = |lo: f64, hi: f64| fit_piece(atmosphere, lo, hi);
        let cells = (0..CELLS)
            .map(|i| {
                let lo = TABLE_MIN_M + i as f64 * CELL_M;
                let hi = lo + CELL_M;
                if let Some(&b) = boundaries.iter().find(|&&b| b > lo && b < hi) {
                    Cell {
                        split: b,
                        below: piece(lo, b),
                        above: piece(b, hi),
                    }
                } else {
                    let p = piece(lo, hi);
                    Cell {
                        split: hi,
                        below: p,
                        above: p,
                    }
                }
            })
            .collect();
        Self {
            atmosphere: atmosphere.clone(),
            cells,
        }
    }

    /// The piece holding geometric height `z` and its local coordinate, if inside the table.
    ///
    /// The cell index comes without a float-to-integer conversion: adding `2^52` to
    /// `u - 1/2` (`u` the height in cells) rounds it to `floor(u)` (a tie at a cell edge may
    /// pick either neighbour, both valid there) in the low mantissa bits, and subtracting the
    /// bits of `2^52` leaves the index; below the table, above it, for infinities and NaN the
    /// difference wraps to a huge value, so one bounds check decides in or out.
    #[inline(always)]
    fn piece(&self, z: f64) -> Option<(&Piece, f64)> {
        const ROUND: f64 = 4_503_599_627_370_496.0; // 2^52
        let u = (z - (TABLE_MIN_M + 0.5 * CELL_M)) * (1.0 / CELL_M);
        let index = (u + ROUND).to_bits().wrapping_sub(ROUND.to_bits());
        let cell = self.cells.get(usize::try_from(index).ok()?)?;
        let p = if z < cell.split {
            &cell.below
        } else {
            &cell.above
        };
        Some((p, (z - p.center) * p.scale))
    }

    /// Density (kg/m^3) and its height derivative (kg/m^4) at geometric height `z`.
    #[inline(always)]
    pub(crate) fn density_slope(&self, z: f64) -> (f64, f64) {
        match self.piece(z) {
            Some((p, x)) => {
                let c = &p.density;
                let x2 = x * x;
                let value = poly4(c, x);
                let slope = ((2.0 * c[2]) * x + c[1]) + x2 * ((4.0 * c[4]) * x + 3.0 * c[3]);
                (value, slope * p.scale)
            }
            None => self.atmosphere.density_slope(z),
        }
    }

    /// Density at geometric height `z`, kg/m^3.
    #[inline(always)]
    pub(crate) fn density(&self, z: f64) -> f64 {
        match self.piece(z) {
            Some((p, x)) => poly4(&p.density, x),
            None => self.atmosphere.density(z),
        }
    }

    /// Speed of sound at geometric height `z`, m/s.
    #[inline(always)]
    pub(crate) fn speed_of_sound(&self, z: f64) -> f64 {
        match self.piece(z) {
            Some((p, x)) => poly4(&p.sound, x),
            None => self.atmosphere.at(z).speed_of_sound_m_s,
        }
    }
}

/// Interpolates density and speed of sound at the Chebyshev points of `[lo, hi]` and returns
/// the interpolating polynomials in monomial form in the local coordinate.
fn fit_piece(atmosphere: &StandardAtmosphere, lo: f64, hi: f64) -> Piece {
    let center = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    let n = COEFFS;
    let nodes: Vec<f64> = (0..n)
        .map(|k| (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).cos())
        .collect();
    let fit = |f: &dyn Fn(f64) -> f64| {
        let values: Vec<f64> = nodes.iter().map(|&x| f(center + half * x)).collect();
        // Chebyshev coefficients, then the monomial form (T0..T4 expanded).
        let mut t = [0.0; COEFFS];
        for (j, tj) in t.iter_mut().enumerate() {
            let s: f64 = (0..n)
                .map(|k| {
                    values[k]
                        * (std::f64::consts::PI * j as f64 * (k as f64 + 0.5) / n as f64).cos()
                })
                .sum();
            *tj = 2.0 * s / n as f64;
        }
        t[0] *= 0.5;
        // T2 = 2x^2 - 1, T3 = 4x^3 - 3x, T4 = 8x^4 - 8x^2 + 1.
        [
            t[0] - t[2] + t[4],
            t[1] - 3.0 * t[3],
            2.0 * t[2] - 8.0 * t[4],
            4.0 * t[3],
            8.0 * t[4],
        ]
    };
    Piece {
        center,
        scale: 1.0 / half,
        density: fit(&|z| atmosphere.density(z)),
        sound: fit(&|z| atmosphere.at(z).speed_of_sound_m_s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_pressures_match_the_standard_chain() {
        // dissertation-digest §1.4: the chain recomputed with R* = 8.31432.
        let atm = StandardAtmosphere::standard();
        let expected = [22632.06, 5474.889, 868.0186, 110.9063, 66.93887, 3.956420];
        for (i, e) in expected.iter().enumerate() {
            let rel = (atm.base_p[i + 1] / e - 1.0).abs();
            assert!(
                rel < 2e-6,
                "layer {} base pressure {} vs {e}",
                i + 1,
                atm.base_p[i + 1]
            );
        }
        // Top of layer 7 (digest: 186.946 K, 0.37339 Pa).
        assert!((atm.base_t[7] - 186.946).abs() < 1e-3);
        assert!((atm.base_p[7] / 0.37339 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn continuous_at_layer_boundaries() {
        let atm = StandardAtmosphere::standard();
        for &b in &LAYER_BASE_M[1..] {
            let below = atm.density_geo(b - 1e-6);
            let above = atm.density_geo(b + 1e-6);
            assert!((below / above - 1.0).abs() < 1e-9, "jump at {b}");
        }
    }

    #[test]
    fn isothermal_above_the_top_never_nan() {
        let atm = StandardAtmosphere::standard();
        let top = atm.at(geometric_height_m(TOP_GEOPOTENTIAL_M));
        let s = atm.at(120_000.0);
        assert_eq!(s.temperature_k, top.temperature_k);
        assert!(s.density_kg_m3 > 0.0 && s.density_kg_m3 < top.density_kg_m3);
        for z in [1e6, 1e9, f64::MAX, f64::INFINITY] {
            let s = atm.at(z);
            assert!(s.density_kg_m3 >= 0.0 && s.pressure_pa >= 0.0, "{z}: {s:?}");
        }
    }

    #[test]
    fn offset_shifts_temperature_and_keeps_sea_level_pressure() {
        let warm = StandardAtmosphere::new(15.0).unwrap();
        let std = StandardAtmosphere::standard();
        let s = warm.at(0.0);
        assert_eq!(s.pressure_pa, P0_PA);
        assert!((s.temperature_k - 303.15).abs() < 1e-12);
        // Ideal gas at fixed pressure: rho scales as 1/T.
        assert!((s.density_kg_m3 / std.at(0.0).density_kg_m3 - 288.15 / 303.15).abs() < 1e-12);
        // Warmer air: pressure falls more slowly with height.
        assert!(warm.at(5000.0).pressure_pa > std.at(5000.0).pressure_pa);
        assert!(StandardAtmosphere::new(f64::NAN).is_err());
        assert!(StandardAtmosphere::new(-150.0).is_err());
    }

    #[test]
    fn shared_tables_are_built_once_per_offset_and_equal_a_fresh_fit() {
        let warm = StandardAtmosphere::new(12.5).unwrap();
        let a = DensityTable::shared(&warm);
        let b = DensityTable::shared(&warm);
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(*a, DensityTable::new(&warm));
        // Another offset gets its own table, fitted to its own atmosphere.
        let cold = StandardAtmosphere::new(-12.5).unwrap();
        let c = DensityTable::shared(&cold);
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(*c, DensityTable::new(&cold));
        // More offsets than the cache holds: still correct, the oldest are rebuilt on demand.
        for i in 0..(SHARED_TABLES + 2) {
            let atm = StandardAtmosphere::new(i as f64).unwrap();
            assert_eq!(DensityTable::shared(&atm).atmosphere, atm);
        }
        assert_eq!(*DensityTable::shared(&warm), DensityTable::new(&warm));
    }

    #[test]
    fn fast_table_matches_exact_formulas() {
        for offset in [0.0, -20.0, 30.0] {
            let atm = StandardAtmosphere::new(offset).unwrap();
            let table = DensityTable::new(&atm);
            let mut worst: f64 = 0.0;
            let mut worst_a: f64 = 0.0;
            let mut z = -1999.0;
            while z < 90_000.0 {
                let exact = atm.at(z);
                worst = worst.max((table.density(z) / exact.density_kg_m3 - 1.0).abs());
                worst_a =
                    worst_a.max((table.speed_of_sound(z) / exact.speed_of_sound_m_s - 1.0).abs());
                z += 3.7;
            }
            // The slope against a central difference of the exact density.
            for z in [
                -1500.0, 300.0, 5000.0, 15_000.0, 25_000.0, 60_000.0, 95_000.0,
            ] {
                let (_, slope) = table.density_slope(z);
                let fd = (atm.density(z + 0.5) - atm.density(z - 0.5)) / 1.0;
                assert!(
                    (slope / fd - 1.0).abs() < 1e-6,
                    "slope at {z}: {slope} vs {fd}"
                );
            }
            // Also right at the layer boundaries.
            for &b in &LAYER_BASE_M[1..] {
                for z in [geometric_height_m(b) - 1e-7, geometric_height_m(b) + 1e-7] {
                    let exact = atm.at(z);
                    worst = worst.max((table.density(z) / exact.density_kg_m3 - 1.0).abs());
                }
            }
            assert!(worst < 1e-11, "density table error {worst:e}");
            assert!(worst_a < 1e-12, "speed-of-sound table error {worst_a:e}");
        }
    }
}
