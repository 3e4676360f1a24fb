//! The typed columns of every table against the files written from them:
//! a front end's arrays (`Column::as_written`) must be the numbers a
//! reader of the CSV file gets, bit for bit, integers as integers.

use smolsed_study::run_dir::{Column, Csv, RunData, Values, Written};
use smolsed_study::{McProblem, OdeProblem, RunOptions, Windows, analyze};
use std::path::Path;

/// Every column of `columns` equals the column of the same name in the
/// file `path`, in the same order, to the bit.
fn assert_written(columns: &[Column], path: &Path) {
    let csv = Csv::read(path).unwrap();
    let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
    let header = std::fs::read_to_string(path).unwrap();
    assert_eq!(
        header.lines().next().unwrap(),
        names.join(","),
        "{}",
        path.display()
    );
    for c in columns {
        match (c.as_written(), &c.values) {
            (Written::Integer(v), Values::Integer(_)) => {
                let file: Vec<i64> = csv
                    .usize(c.name)
                    .unwrap()
                    .into_iter()
                    .map(|u| u as i64)
                    .collect();
                assert_eq!(v, file, "{} {}", path.display(), c.name);
            }
            (Written::Float(v), Values::Float(..)) => {
                let file = csv.f64(c.name).unwrap();
                assert_eq!(v.len(), file.len());
                for (r, (a, b)) in v.iter().zip(&file).enumerate() {
                    assert!(
                        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                        "{} {} row {r}: {a:e} against the file's {b:e}",
                        path.display(),
                        c.name
                    );
                }
            }
            (w, v) => panic!("{}: {w:?} for {v:?}", c.name),
        }
    }
}

/// Columns as their file holds them, by name.
fn written(columns: &[Column]) -> Vec<(String, Written)> {
    columns
        .iter()
        .map(|c| (c.name.to_string(), c.as_written()))
        .collect()
}

/// A run's tables and its analysis's tables against its directory.
fn check_run(run: &RunData, windows: &Windows) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run.save(Some(&tmp.path().join("run")), false).unwrap();
    assert_written(&run.moments.columns(), &dir.join("moments.csv"));
    assert_written(&run.distribution.columns(), &dir.join("distribution.csv"));
    if let Some(p) = &run.particles {
        assert_written(&p.clusters.columns(), &dir.join("clusters.csv"));
        assert_written(&p.projections.columns(), &dir.join("projections.csv"));
        assert_written(&p.samples.columns(), &dir.join("samples.csv"));
    }
    for (name, table) in &run.extra {
        let csv = Csv::read(&dir.join(name)).unwrap();
        for (column, written) in table.as_written() {
            let Written::Float(v) = written else {
                panic!("{name} {column}: the named tables are real numbers")
            };
            let file = csv.f64(&column).unwrap();
            assert!(
                v.iter()
                    .zip(&file)
                    .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())),
                "{name} {column}"
            );
        }
    }
    // the run rebuilt from its columns as written is the directory's
    let loaded = RunData::load(&dir).unwrap();
    let mut tables: Vec<(&str, Vec<(String, Written)>)> = vec![
        ("moments.csv", written(&run.moments.columns())),
        ("distribution.csv", written(&run.distribution.columns())),
    ];
    if let Some(p) = &run.particles {
        tables.push(("clusters.csv", written(&p.clusters.columns())));
        tables.push(("projections.csv", written(&p.projections.columns())));
        tables.push(("samples.csv", written(&p.samples.columns())));
    }
    for (name, t) in &run.extra {
        tables.push((name.as_str(), t.as_written()));
    }
    let rebuilt = RunData::from_columns(loaded.meta.clone(), &tables).unwrap();
    assert_eq!(rebuilt.moments, loaded.moments);
    assert_eq!(rebuilt.distribution, loaded.distribution);
    // the named tables hold NaN (no Best number without a cloud): compared
    // by their files' digests, which cover every table
    assert_eq!(
        rebuilt.extra.keys().collect::<Vec<_>>(),
        loaded.extra.keys().collect::<Vec<_>>()
    );
    assert_eq!(rebuilt.table_digests(), loaded.table_digests());
    let a = analyze(run, windows).unwrap();
    a.write(&dir).unwrap();
    let tables = a.tables();
    let names: Vec<&str> = tables.iter().map(|t| t.0).collect();
    let mut files = a.files();
    files.retain(|f| *f != "exponents.json");
    assert_eq!(names, files);
    for (name, columns) in &tables {
        assert_written(columns, &dir.join(name));
    }
}

#[test]
fn ode_tables_are_their_files() {
    let o = RunOptions {
        s_values: Some(vec![20.0, 50.0, 150.0]),
        ..Default::default()
    };
    let run = smolsed_study::run_ode(&OdeProblem::resolve(&o).unwrap(), vec![], |_, _| {}).unwrap();
    assert!(run.moments.m3.is_some() && run.distribution.mean_mass.is_some());
    check_run(&run, &Windows::default());
}

#[test]
fn monte_carlo_tables_are_their_files() {
    let o = RunOptions {
        particles: Some(4000),
        runs: Some(2),
        seed: Some(7),
        s_values: Some(vec![3.0, 8.0, 12.0]),
        ..Default::default()
    };
    let run = smolsed_study::run_mc(&McProblem::resolve(&o).unwrap(), vec![], &|_, _| {}).unwrap();
    assert!(run.moments.se.is_some() && run.distribution.count_se.is_some());
    check_run(&run, &Windows::default());
}

#[test]
fn particle_tables_are_their_files() {
    let o = RunOptions {
        monomers: Some(3000),
        runs: Some(2),
        seed: Some(5),
        s_values: Some(vec![4.0, 10.0, 16.0]),
        ..Default::default()
    };
    let run = crate::particles_in_memory(&o);
    let p = run.particles.as_ref().unwrap();
    assert!(!p.clusters.is_empty() && !p.samples.is_empty());
    // fractal.csv, aspect.csv and largest.csv too: a d_f window the
    // clusters of 3000 rods fill
    let windows = Windows {
        df: Some(smolsed_study::Window { lo: 3.0, hi: 40.0 }),
        ..Default::default()
    };
    check_run(&run, &windows);
}
