//! The one place where the paper's imperial figures become SI units.

/// Metres in one inch.
pub const METRES_PER_INCH: f64 = 0.0254;

/// `inches` in metres.
///
/// # Examples
/// ```
/// assert_eq!(fuzzynav_core::units::inches(100.0), 2.54);
/// ```
pub const fn inches(inches: f64) -> f64 {
    inches * METRES_PER_INCH
}

/// `degrees` in radians.
pub const fn degrees(degrees: f64) -> f64 {
    degrees * (std::f64::consts::PI / 180.0)
}
