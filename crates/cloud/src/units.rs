//! Physical inputs as text with a unit suffix (`-45C`, `300hPa`, `100um`,
//! `10/L`, `30min`, `917kg/m3`), turned into SI values and range-checked.
//!
//! A bare number is in the SI unit of its quantity. Units are case
//! sensitive (as SI prefixes are), except the litre (`L` or `l`); a space
//! may separate number and unit. NaN, infinities and values outside the
//! quantity's range are refused, with the quantity, the value and the range
//! in the message. The ranges catch a wrong unit (a width given in µm
//! without its suffix is 10⁶ m) while admitting every cloud:
//!
//! | quantity | range (SI) | why |
//! |---|---|---|
//! | temperature | 150–300 K | below the coldest tropopause (~180 K) with margin, up to the warm standard atmospheres; Sutherland's law is within 1% of measured air viscosity over it |
//! | pressure | 1000–110000 Pa | 10 hPa (the mean free path, ~7 µm at 220 K, still below the smallest crystal) to above the highest sea-level pressures |
//! | monomer length, width; a spectrum's mean size | 10⁻⁶–10⁻² m | 1 µm to 1 cm: every ice crystal |
//! | number concentration | 10⁻²–10¹⁰ m⁻³ | 10⁻⁵ to 10⁷ per litre: sparse precipitation to homogeneous freezing |
//! | duration | 10⁻³–10⁷ s | up to about four months |
//! | ice density | 100–1000 kg m⁻³ | porous to bulk ice (917) |
//! | air density | 0.01–3 kg m⁻³ | the gas law over the temperature and pressure ranges |
//! | air viscosity | 5×10⁻⁶–5×10⁻⁵ Pa s | Sutherland's law over the temperature range (1.03–1.85×10⁻⁵) with margin |

use crate::CloudError;

/// A physical input quantity: its name in messages, its SI unit, the
/// suffixes it accepts and its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Air temperature, K (`K`, `C`, `°C`).
    Temperature,
    /// Air pressure, Pa (`Pa`, `hPa`, `kPa`, `mb`, `mbar`).
    Pressure,
    /// Monomer length (column length, rosette arm length), m (`m`, `cm`, `mm`, `um`, `µm`).
    MonomerLength,
    /// Monomer width across the hexagon's corners, m (as the length).
    MonomerWidth,
    /// A size spectrum's mean or median size (a named start of a physical
    /// run, `exponential:300um`), m (as the length).
    SpectrumSize,
    /// Number concentration, m⁻³ (`/m3`, `/L`, `/cm3`, and `m-3`, `L-1`, `cm-3`).
    NumberConcentration,
    /// Duration, s (`s`, `min`, `h`).
    Duration,
    /// Ice density, kg m⁻³ (`kg/m3`, `kg/m^3`, `g/cm3`).
    IceDensity,
    /// Air density, kg m⁻³ (as the ice density).
    AirDensity,
    /// Dynamic viscosity of air, Pa s (`Pa s`, `Pa.s`, `kg/m/s`).
    AirViscosity,
}

/// How a unit's number becomes SI: multiplied or divided by an exact
/// power of ten (division by 10^k rounds once, where multiplying by the
/// inexact 10^−k would round twice), or shifted (°C to K).
#[derive(Debug, Clone, Copy)]
enum Conv {
    Mul(f64),
    Div(f64),
    Add(f64),
}

impl Conv {
    fn apply(self, v: f64) -> f64 {
        match self {
            Conv::Mul(f) => v * f,
            Conv::Div(f) => v / f,
            Conv::Add(a) => v + a,
        }
    }
}

struct Spec {
    name: &'static str,
    si: &'static str,
    min: f64,
    max: f64,
    units: &'static [(&'static str, Conv)],
    expected: &'static str,
}

const ONE: Conv = Conv::Mul(1.0);
const LENGTH_UNITS: &[(&str, Conv)] = &[
    ("m", ONE),
    ("cm", Conv::Div(1e2)),
    ("mm", Conv::Div(1e3)),
    ("um", Conv::Div(1e6)),
    ("\u{b5}m", Conv::Div(1e6)),
    ("\u{3bc}m", Conv::Div(1e6)),
];
const LENGTH_EXPECTED: &str =
    "a length in m, cm, mm or um (e.g. 100um, 0.1mm, 1e-4m; a bare number is in m)";
const DENSITY_UNITS: &[(&str, Conv)] = &[
    ("kg/m3", ONE),
    ("kg/m^3", ONE),
    ("kg m-3", ONE),
    ("g/cm3", Conv::Mul(1e3)),
    ("g/cm^3", Conv::Mul(1e3)),
];
const DENSITY_EXPECTED: &str =
    "a density in kg/m3 or g/cm3 (e.g. 917kg/m3, 0.917g/cm3; a bare number is in kg/m3)";

const C: Conv = Conv::Add(273.15);
const TEMPERATURE: Spec = Spec {
    name: "temperature",
    si: "K",
    min: 150.0,
    max: 300.0,
    units: &[("K", ONE), ("C", C), ("\u{b0}C", C), ("degC", C)],
    expected: "a temperature in K or C (e.g. 228.15K, -45C; a bare number is in K)",
};
const PRESSURE: Spec = Spec {
    name: "pressure",
    si: "Pa",
    min: 1000.0,
    max: 110000.0,
    units: &[
        ("Pa", ONE),
        ("hPa", Conv::Mul(1e2)),
        ("mb", Conv::Mul(1e2)),
        ("mbar", Conv::Mul(1e2)),
        ("kPa", Conv::Mul(1e3)),
    ],
    expected: "a pressure in Pa, hPa, mb or kPa (e.g. 300hPa, 30000Pa, 30kPa; a bare number is in Pa)",
};
const fn length(name: &'static str) -> Spec {
    Spec {
        name,
        si: "m",
        min: 1e-6,
        max: 1e-2,
        units: LENGTH_UNITS,
        expected: LENGTH_EXPECTED,
    }
}
const NUMBER: Spec = Spec {
    name: "number concentration",
    si: "m^-3",
    min: 1e-2,
    max: 1e10,
    units: &[
        ("/m3", ONE),
        ("/m^3", ONE),
        ("m-3", ONE),
        ("/L", Conv::Mul(1e3)),
        ("/l", Conv::Mul(1e3)),
        ("L-1", Conv::Mul(1e3)),
        ("/cm3", Conv::Mul(1e6)),
        ("/cm^3", Conv::Mul(1e6)),
        ("cm-3", Conv::Mul(1e6)),
    ],
    expected: "a number per volume in /m3, /L or /cm3 (e.g. 10/L, 1e4/m3, 10/cm3; a bare number is per m3)",
};
const DURATION: Spec = Spec {
    name: "duration",
    si: "s",
    min: 1e-3,
    max: 1e7,
    units: &[
        ("s", ONE),
        ("min", Conv::Mul(60.0)),
        ("h", Conv::Mul(3600.0)),
    ],
    expected: "a duration in s, min or h (e.g. 1800s, 30min, 2h; a bare number is in s)",
};
const fn density(name: &'static str, min: f64, max: f64) -> Spec {
    Spec {
        name,
        si: "kg/m^3",
        min,
        max,
        units: DENSITY_UNITS,
        expected: DENSITY_EXPECTED,
    }
}
const VISCOSITY: Spec = Spec {
    name: "air viscosity",
    si: "Pa s",
    min: 5e-6,
    max: 5e-5,
    units: &[("Pa s", ONE), ("Pa.s", ONE), ("Pa*s", ONE), ("kg/m/s", ONE)],
    expected: "a dynamic viscosity in Pa s (e.g. 1.5e-5Pa s; a bare number is in Pa s)",
};

impl Quantity {
    fn spec(self) -> Spec {
        match self {
            Quantity::Temperature => TEMPERATURE,
            Quantity::Pressure => PRESSURE,
            Quantity::MonomerLength => length("monomer length"),
            Quantity::MonomerWidth => length("monomer width"),
            Quantity::SpectrumSize => length("spectrum size"),
            Quantity::NumberConcentration => NUMBER,
            Quantity::Duration => DURATION,
            Quantity::IceDensity => density("ice density", 100.0, 1000.0),
            Quantity::AirDensity => density("air density", 0.01, 3.0),
            Quantity::AirViscosity => VISCOSITY,
        }
    }

    /// The quantity's name in messages (`temperature`, `monomer length`, …).
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// Its SI unit as written in messages and by [`format()`].
    pub fn si_unit(self) -> &'static str {
        self.spec().si
    }

    /// The accepted range, in SI units (both ends included).
    pub fn range(self) -> (f64, f64) {
        let s = self.spec();
        (s.min, s.max)
    }
}

/// Splits `text` into the longest leading decimal number (sign, digits,
/// point, exponent) and the rest, trimmed. Words such as `nan` or `inf`
/// are not numbers here.
fn split_number(text: &str) -> (&str, &str) {
    let b = text.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
        i += 1;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            i = j;
        }
    }
    (&text[..i], text[i..].trim())
}

/// Parses `text` as `quantity`: a number and an optional unit, converted
/// to SI and range-checked.
pub fn parse(quantity: Quantity, text: &str) -> Result<f64, CloudError> {
    let spec = quantity.spec();
    let unparsable = || CloudError::Unparsable {
        quantity: spec.name,
        given: text.to_string(),
        expected: spec.expected,
    };
    let (number, unit) = split_number(text.trim());
    let value: f64 = number.parse().map_err(|_| unparsable())?;
    let conv = if unit.is_empty() {
        ONE
    } else {
        spec.units
            .iter()
            .find(|(u, _)| *u == unit)
            .map(|&(_, c)| c)
            .ok_or_else(unparsable)?
    };
    check(quantity, conv.apply(value))
}

/// Checks a value already in SI units (a number from a configuration file
/// or Python): finite and within the quantity's range.
pub fn check(quantity: Quantity, value: f64) -> Result<f64, CloudError> {
    let spec = quantity.spec();
    if !value.is_finite() {
        return Err(CloudError::NotFinite {
            quantity: spec.name,
            value,
        });
    }
    if !(spec.min..=spec.max).contains(&value) {
        return Err(CloudError::OutOfRange {
            quantity: spec.name,
            value,
            unit: spec.si,
            min: spec.min,
            max: spec.max,
        });
    }
    Ok(value)
}

/// The value in SI with its unit suffix (`228.15K`, `30000Pa`, `0.0001m`,
/// `10000.0/m3`, `1800.0s`, `917.0kg/m3`, `1.48e-5Pa s`): shortest digits that
/// read back to the same number, so `parse(q, &format(q, v)) == v`.
pub fn format(quantity: Quantity, value: f64) -> String {
    let unit = match quantity {
        Quantity::NumberConcentration => "/m3",
        Quantity::IceDensity | Quantity::AirDensity => "kg/m3",
        other => other.si_unit(),
    };
    format!("{value:?}{unit}")
}
