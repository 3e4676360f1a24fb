//! Named initial spectra (`--init exponential:MEAN`, `gamma:SHAPE:MEAN`,
//! `lognormal:MEDIAN:SIGMA`): a continuous number spectrum f(m) over the
//! mass m (monomer units) made a start of whole masses, as the engines
//! hold them. The number of the spectrum in [k − ½, k + ½) goes to the
//! whole mass k (k ≥ 1: masses below ½ do not exist, and the spectrum is
//! renormalised over m ≥ ½), so the start's number is the spectrum's
//! exactly and its mass that of the spectrum binned at unit width (the
//! exponential of mean μ gives the mean 1/(1 − e^{−1/μ}) ≈ μ + ½).
//!
//! - `exponential:μ`: f(m) ∝ e^{−m/μ};
//! - `gamma:k:μ`: f(m) ∝ m^{k−1} e^{−k m/μ} (mean μ on m ≥ 0; k = 1 is the
//!   exponential);
//! - `lognormal:m50:σ`: f(m) ∝ exp[−(ln m − ln m50)²/(2σ²)]/m (median m50).
//!
//! Each unit interval is integrated by 5-point Gauss–Legendre (exact to
//! ~10⁻¹² of its number for these smooth spectra over a unit interval; the
//! exponential is tested against its closed form). The masses run until
//! the rest of the spectrum holds less than [`TAIL`] of the number, at most
//! [`MAX_POINTS`] of them.

use crate::{Result, invalid};

/// The share of the number a start may leave out at its large-mass end.
pub const TAIL: f64 = 1e-15;

/// The most whole masses a named start may hold.
pub const MAX_POINTS: usize = 1 << 20;

/// The Gauss–Legendre nodes and weights of order 5 on [−1, 1].
const NODES: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// A named spectrum: its density up to a constant, and a mass past which
/// it decreases (so the tail test may start there).
struct Spectrum {
    /// ln f(m), up to a constant.
    ln_f: Box<dyn Fn(f64) -> f64>,
    /// The mode (or a mass past it).
    past_mode: f64,
}

/// The parameters of `name:a[:b]`, each finite and positive.
/// Its mass parameter (the mean or median) must be at least 1: masses
/// below ½ do not exist, so a smaller one would be a nearly monodisperse
/// start whose mean is not the one asked for.
///
/// The mass parameter may instead be a size with a unit (`300um`) when
/// `size` is the monomer's size D₁ in m (a physical run): the monomer
/// habit's crystals have m ∝ D, so a spectrum of mean size D in D is the
/// spectrum of mean mass D/D₁ in monomer masses.
fn parameters(
    text: &str,
    name: &str,
    count: usize,
    what: &str,
    size: Option<f64>,
) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').skip(1).collect();
    let at = if name == "gamma" { 1 } else { 0 };
    let mut values = Vec::with_capacity(parts.len());
    for (k, p) in parts.iter().enumerate() {
        let p = p.trim();
        if let Ok(v) = p.parse::<f64>() {
            values.push(v);
            continue;
        }
        let sized = k == at && p.starts_with(|c: char| c.is_ascii_digit() || c == '.');
        match (sized, size) {
            (true, Some(d1)) => {
                let d =
                    smolsed_cloud::units::parse(smolsed_cloud::units::Quantity::SpectrumSize, p)
                        .map_err(|e| match e {
                            smolsed_cloud::CloudError::Unparsable { .. } => invalid(
                                "init",
                                format!(
                                    "'{text}': '{p}' is no size: give a length in m, cm, mm or um (e.g. 300um), or a bare number, which is in monomer masses"
                                ),
                            ),
                            e => invalid("init", format!("'{text}': {e}")),
                        })?;
                values.push(d / d1);
            }
            (true, None) => {
                return Err(invalid(
                    "init",
                    format!(
                        "'{text}': a size with a unit needs a physical run (the cloud options, which give the monomer's size); without them give the mass in monomer masses, e.g. {name}:20"
                    ),
                ));
            }
            _ => {}
        }
    }
    let example = match name {
        "exponential" => "exponential:20",
        "gamma" => "gamma:2:20",
        _ => "lognormal:20:0.5",
    };
    if parts.len() != count
        || values.len() != count
        || values.iter().any(|v| !(v.is_finite() && *v > 0.0))
    {
        return Err(invalid(
            "init",
            format!(
                "{name} takes {what}, each a finite number > 0 (for example {example}), got '{text}'"
            ),
        ));
    }
    let mass = if name == "gamma" {
        values[1]
    } else {
        values[0]
    };
    if mass < 1.0 {
        return Err(invalid(
            "init",
            format!(
                "'{text}': its mass {mass} is below the monomer's 1: masses below ½ do not exist, so the start would be nearly all monomers (use monodisperse, or a mass ≥ 1)"
            ),
        ));
    }
    Ok(values)
}

/// The spectrum `text` names, `None` for a name of no spectrum.
fn spectrum(text: &str, size: Option<f64>) -> Result<Option<Spectrum>> {
    let name = text.split(':').next().unwrap_or("");
    Ok(Some(match name {
        "exponential" => {
            let mean = parameters(text, name, 1, "its mean mass μ", size)?[0];
            Spectrum {
                ln_f: Box::new(move |m| -m / mean),
                past_mode: 1.0,
            }
        }
        "gamma" => {
            let p = parameters(text, name, 2, "a shape k and a mean mass μ", size)?;
            let (k, mean) = (p[0], p[1]);
            Spectrum {
                ln_f: Box::new(move |m| (k - 1.0) * m.ln() - k * m / mean),
                past_mode: (mean * (k - 1.0) / k).max(1.0),
            }
        }
        "lognormal" => {
            let p = parameters(text, name, 2, "a median mass and a width σ (of ln m)", size)?;
            let (median, sigma) = (p[0], p[1]);
            Spectrum {
                ln_f: Box::new(move |m| {
                    let z = (m.ln() - median.ln()) / sigma;
                    -0.5 * z * z - m.ln()
                }),
                past_mode: (median * (-sigma * sigma).exp()).max(1.0),
            }
        }
        _ => return Ok(None),
    }))
}

/// The start `text` names as whole masses and number fractions (summing
/// to 1), or `None` if `text` names no spectrum.
pub fn named_start(text: &str) -> Result<Option<Vec<(f64, f64)>>> {
    named_start_sized(text, None)
}

/// [`named_start`] of a physical run whose monomer has the size `size`
/// (m): the mean or median may be a size with a unit (`exponential:300um`,
/// `gamma:2:0.5mm`, `lognormal:400um:0.6`), that many monomer sizes, which
/// are as many monomer masses (m ∝ D); the spectrum in D is then f(D) ∝
/// e^{−D/D̄}, … over D ≥ ½ D₁ (the half-monomer cut of every named start).
pub fn named_start_sized(text: &str, size: Option<f64>) -> Result<Option<Vec<(f64, f64)>>> {
    let Some(s) = spectrum(text, size)? else {
        return Ok(None);
    };
    // the log-density at the mode sets the scale, so no weight overflows
    let scale = (s.ln_f)(s.past_mode.max(1.0));
    let weight = |k: usize| -> f64 {
        let c = k as f64;
        NODES
            .iter()
            .map(|&(x, w)| 0.5 * w * ((s.ln_f)(c + 0.5 * x) - scale).exp())
            .sum()
    };
    let mut points: Vec<(f64, f64)> = Vec::new();
    let mut total = 0.0;
    for k in 1..=MAX_POINTS {
        let w = weight(k);
        if !w.is_finite() {
            return Err(invalid(
                "init",
                format!("'{text}': the spectrum is not finite at mass {k}"),
            ));
        }
        total += w;
        if w > 0.0 {
            points.push((k as f64, w));
        }
        // past the mode the weights fall: the rest is below w/(1 − r) for
        // the ratio r of successive weights, bounded here by 64 × w
        // (r < 0.984) or, for slower tails, by the next 64 masses' sum
        if k as f64 > s.past_mode + 1.0 && w <= TAIL * total / 64.0 {
            let ahead: f64 = (k + 1..=k + 64).map(weight).sum();
            if ahead <= TAIL * total / 64.0 {
                break;
            }
        }
        if k == MAX_POINTS {
            return Err(invalid(
                "init",
                format!(
                    "'{text}': the spectrum still holds more than {TAIL:e} of its number past mass {MAX_POINTS}: give a smaller mean or width"
                ),
            ));
        }
    }
    if total.is_nan() || total <= 0.0 {
        return Err(invalid(
            "init",
            format!("'{text}': the spectrum holds no number at masses ≥ ½"),
        ));
    }
    for p in &mut points {
        p.1 /= total;
    }
    Ok(Some(points))
}

#[cfg(test)]
mod tests {
    use super::named_start;

    /// The exponential of mean μ binned at unit width is geometric:
    /// p_k = e^{−(k−1)/μ} (1 − e^{−1/μ}), mean 1/(1 − e^{−1/μ}); the
    /// quadrature matches it to 10⁻¹², and gamma with shape 1 is it.
    #[test]
    fn the_exponential_start_is_its_closed_form() {
        for mu in [1.0, 5.0, 80.0] {
            let q = (-1.0f64 / mu).exp();
            let p = named_start(&format!("exponential:{mu}")).unwrap().unwrap();
            let g = named_start(&format!("gamma:1:{mu}")).unwrap().unwrap();
            let mut worst: f64 = 0.0;
            for (k, &(m, f)) in p.iter().enumerate() {
                let exact = q.powi(k as i32) * (1.0 - q);
                assert_eq!(m, (k + 1) as f64);
                if exact > 1e-12 {
                    worst = worst.max((f / exact - 1.0).abs());
                }
                assert!(
                    (g[k].1 - f).abs() <= 1e-14 * f.max(1e-300) + 1e-300,
                    "{mu} {k}"
                );
            }
            assert!(worst < 1e-12, "mu {mu}: {worst:e}");
            let mean: f64 = p.iter().map(|&(m, f)| m * f).sum();
            assert!(
                (mean * (1.0 - q) - 1.0).abs() < 1e-12,
                "mu {mu}: mean {mean}"
            );
            let total: f64 = p.iter().map(|p| p.1).sum();
            assert!((total - 1.0).abs() < 1e-14);
        }
    }

    /// In a physical run a size is that many monomer sizes: exponential of
    /// 300 µm over a monomer of 100 µm is exponential:3 (to the rounding
    /// of 300 µm / 100 µm), and likewise for gamma's mean and the
    /// log-normal's median; a size without a physical run, a size on a
    /// shape or width, and a size out of range are refused.
    #[test]
    fn a_size_in_a_physical_run_is_in_monomer_sizes() {
        use super::named_start_sized;
        for (sized, plain) in [
            ("exponential:300um", "exponential:3"),
            ("gamma:2:0.5mm", "gamma:2:5"),
            ("lognormal:400um:0.6", "lognormal:4:0.6"),
        ] {
            let a = named_start_sized(sized, Some(1e-4)).unwrap().unwrap();
            let b = named_start(plain).unwrap().unwrap();
            assert_eq!(a.len(), b.len(), "{sized}");
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.0, y.0);
                assert!((x.1 - y.1).abs() <= 1e-13 * y.1, "{sized}: {x:?} {y:?}");
            }
        }
        for (bad, size) in [
            ("exponential:300um", None),
            ("gamma:2um:5", Some(1e-4)),
            ("lognormal:400um:0.6um", Some(1e-4)),
            ("exponential:3m", Some(1e-4)),
            ("exponential:300parsec", Some(1e-4)),
        ] {
            let e = named_start_sized(bad, size).unwrap_err().to_string();
            assert!(e.contains("init"), "{bad}: {e}");
        }
    }

    /// A gamma of shape 4 and mean 50 has its mean near 50 (binned at unit
    /// width and cut at ½: within 0.5), a lognormal its median at its
    /// median; bad parameters are refused naming `init`.
    #[test]
    fn gamma_and_lognormal_starts_have_their_mean_and_median() {
        let g = named_start("gamma:4:50").unwrap().unwrap();
        let mean: f64 = g.iter().map(|&(m, f)| m * f).sum();
        assert!((mean - 50.0).abs() < 0.5, "{mean}");
        let l = named_start("lognormal:30:0.8").unwrap().unwrap();
        let mut acc = 0.0;
        let median = l
            .iter()
            .find(|p| {
                acc += p.1;
                acc >= 0.5
            })
            .unwrap()
            .0;
        assert!((median - 30.0).abs() <= 1.0, "{median}");
        assert!(named_start("rods").unwrap().is_none());
        for bad in [
            "exponential",
            "exponential:-1",
            "exponential:0.1",
            "gamma:2",
            "gamma:0:5",
            "lognormal:3:nan",
            "exponential:1e12",
        ] {
            let e = named_start(bad).unwrap_err().to_string();
            assert!(e.contains("init"), "{bad}: {e}");
        }
    }
}
