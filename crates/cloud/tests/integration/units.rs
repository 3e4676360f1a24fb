//! Unit parsing: the suffixes of each quantity against their SI values,
//! round trips through `format`, and one-line refusals that name the
//! quantity, the value and what was expected.

use smolsed_cloud::{CloudError, Quantity, check, format, parse};

const ALL: [Quantity; 9] = [
    Quantity::Temperature,
    Quantity::Pressure,
    Quantity::MonomerLength,
    Quantity::MonomerWidth,
    Quantity::NumberConcentration,
    Quantity::Duration,
    Quantity::IceDensity,
    Quantity::AirDensity,
    Quantity::AirViscosity,
];

fn ulps(a: f64, b: f64) -> f64 {
    (a - b).abs() / (f64::EPSILON * b.abs())
}

/// Every suffix the issue names, against the SI value: exact where the
/// conversion multiplies by an integer, within one rounding (≤ 1 ulp) where
/// it divides by a power of ten or adds 273.15.
#[test]
fn suffixes_against_si_values() {
    use Quantity::*;
    let exact = [
        (Temperature, "228.15K", 228.15),
        (Temperature, "228.15", 228.15),
        (Pressure, "300hPa", 30000.0),
        (Pressure, "30000Pa", 30000.0),
        (Pressure, "30kPa", 30000.0),
        (Pressure, "30000", 30000.0),
        (Pressure, "300 mb", 30000.0),
        (MonomerLength, "100um", 1e-4),
        (MonomerLength, "1e-4m", 1e-4),
        (MonomerLength, "1e-4", 1e-4),
        (MonomerWidth, "30\u{b5}m", 3e-5),
        (NumberConcentration, "10/L", 1e4),
        (NumberConcentration, "1e4/m3", 1e4),
        (NumberConcentration, "10/cm3", 1e7),
        (NumberConcentration, "1e4", 1e4),
        (NumberConcentration, "10 L-1", 1e4),
        (Duration, "30min", 1800.0),
        (Duration, "1800s", 1800.0),
        (Duration, "2h", 7200.0),
        (Duration, "1800", 1800.0),
        (IceDensity, "917kg/m3", 917.0),
        (IceDensity, "917", 917.0),
        (IceDensity, "0.5g/cm3", 500.0),
        (AirDensity, "0.458kg/m^3", 0.458),
        (AirViscosity, "1.5e-5Pa s", 1.5e-5),
    ];
    for (q, text, want) in exact {
        assert_eq!(parse(q, text).unwrap(), want, "{text}");
    }
    let rounded = [
        (Temperature, "-45C", 228.15),
        (Temperature, "-45\u{b0}C", 228.15),
        (MonomerLength, "0.1mm", 1e-4),
        (MonomerLength, "0.01cm", 1e-4),
    ];
    for (q, text, want) in rounded {
        let got = parse(q, text).unwrap();
        assert!(ulps(got, want) <= 1.0, "{text}: {got:e} against {want:e}");
    }
}

/// `format` writes the SI value with its suffix, read back to the same bits,
/// at both ends of every range and in between.
#[test]
fn format_round_trips() {
    for q in ALL {
        let (lo, hi) = q.range();
        for k in 0..=16 {
            let v = lo * (hi / lo).powf(k as f64 / 16.0);
            let v = v.clamp(lo, hi);
            let text = format(q, v);
            assert_eq!(parse(q, &text).unwrap(), v, "{q:?} {text}");
        }
    }
}

/// NaN, infinities, words, negative and zero values, out-of-range values
/// and unknown units are refused; each message is one line with the
/// quantity, the value given and the unit or range expected.
#[test]
fn refusals_name_quantity_value_and_range() {
    use Quantity::*;
    let cases = [
        (Temperature, "nan"),
        (Temperature, "NaN"),
        (Temperature, "inf"),
        (Temperature, "-45F"),
        (Temperature, "0K"),
        (Temperature, "-10"),
        (Temperature, "400K"),
        (Temperature, "30C"),
        (Temperature, ""),
        (Pressure, "300hpa"),
        (Pressure, "3e6Pa"),
        (Pressure, "-300hPa"),
        (MonomerLength, "100"),
        (MonomerLength, "100 microns"),
        (MonomerLength, "0um"),
        (MonomerWidth, "1e-9m"),
        (NumberConcentration, "10/ft3"),
        (NumberConcentration, "0/L"),
        (NumberConcentration, "1e12/m3"),
        (Duration, "0s"),
        (Duration, "30 minutes"),
        (Duration, "-5min"),
        (IceDensity, "2000kg/m3"),
        (IceDensity, "917 kg"),
        (AirDensity, "10"),
        (AirViscosity, "1e-3Pa s"),
        (AirViscosity, "1.5e-5 poise"),
        (MonomerLength, "1e-4m m"),
        (MonomerLength, "1.2.3mm"),
        (MonomerLength, "--1mm"),
    ];
    for (q, text) in cases {
        let e = parse(q, text).expect_err(text);
        let msg = e.to_string();
        assert!(!msg.contains('\n'), "{msg}");
        assert!(msg.starts_with(q.name()), "{text}: {msg}");
        match &e {
            CloudError::Unparsable { given, .. } => {
                assert_eq!(given, text);
                assert!(msg.contains("expected"), "{msg}");
            }
            CloudError::OutOfRange { unit, .. } => {
                assert!(msg.contains("between") && msg.contains(unit), "{msg}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    let e = parse(Temperature, "30C").unwrap_err().to_string();
    assert_eq!(
        e,
        "temperature 303.15 K is out of range: it must be between 150 K and 300 K"
    );
    let e = parse(Pressure, "300hpa").unwrap_err().to_string();
    assert!(e.contains("'300hpa'") && e.contains("hPa"), "{e}");
    assert!(matches!(
        check(Duration, f64::NAN),
        Err(CloudError::NotFinite {
            quantity: "duration",
            ..
        })
    ));
    assert!(check(Duration, f64::INFINITY).is_err());
    assert_eq!(check(Duration, 1800.0).unwrap(), 1800.0);
}
