//! Progress lines on stderr for long runs.

/// A progress spinner (`{spinner} {elapsed} {msg}`) on stderr. All spinners
/// of one process share a `MultiProgress`, so the points of a scan running
/// in parallel each keep their own line; like every indicatif bar they hide
/// themselves when stderr is not a terminal.
pub fn spinner() -> indicatif::ProgressBar {
    static MULTI: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    let bar = MULTI
        .get_or_init(indicatif::MultiProgress::new)
        .add(indicatif::ProgressBar::new_spinner());
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .expect("a valid template"),
    );
    bar
}
