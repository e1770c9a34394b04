//! The parts of a sharded study (`ir converge --shard K/N`) and their merge
//! (`ir converge merge`).
//!
//! A part is two files in its output directory: `S.part.csv`, its rows in the CSV format of
//! the whole run, and `S.part.json`, the manifest: the study's settings, `K`, `N`, the length
//! of the study's work list and, for each of the part's units, its index and number of rows.
//! The merge checks that the parts are the `N` parts of one run (same settings, each `K` once,
//! each with exactly the units `i mod N = K − 1`, each unit once), puts the rows back in unit
//! order and writes what the unsharded run writes.

use super::{Study, Summary, finish};
use crate::output::OutputSet;
use anyhow::{Context, Result, bail};
use radiosity::convergence::Row;
use radiosity::convergence::parts::PartRows;
use radiosity::convergence::to_csv;
use radiosity::shard::Shard;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Tag of a part manifest.
const FORMAT: &str = "ir-converge-part";

/// `ir converge merge`: combine the parts of sharded studies.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The parts' output directories (each with `S.part.csv` and `S.part.json` per study).
    #[arg(required = true, value_name = "DIR")]
    pub parts: Vec<PathBuf>,
    /// Output directory of the merged study (created if missing).
    #[arg(short, long)]
    pub out: PathBuf,
    /// Write CSV and JSON only.
    #[arg(long)]
    pub no_plots: bool,
}

/// Writes one part of a study into `dir`.
pub(super) fn write_part(
    dir: &Path,
    name: &str,
    quick: bool,
    settings: Value,
    shard: Shard,
    part: &PartRows,
    elapsed: f64,
) -> Result<()> {
    let rows: Vec<Row> = part.units.iter().flat_map(|u| u.rows.clone()).collect();
    let csv = to_csv(&rows);
    // The CSV and its manifest together: a part is read by its JSON, which must describe
    // the CSV beside it.
    let mut set = OutputSet::new();
    set.add(&dir.join(format!("{name}.part.csv")), |w| {
        Ok(w.write_all(csv.as_bytes())?)
    })?;
    let units: Vec<Value> = part
        .units
        .iter()
        .map(|u| json!([u.unit, u.rows.len()]))
        .collect();
    let doc = json!({
        "format": FORMAT,
        "study": name,
        "quick": quick,
        "settings": settings,
        "k": shard.number(),
        "n": shard.count(),
        "units_total": part.units_total,
        "units": units,
        "wall_s": elapsed,
    });
    set.add(&dir.join(format!("{name}.part.json")), |w| {
        Ok(serde_json::to_writer_pretty(w, &doc)?)
    })?;
    set.commit()
}

/// One part as read back.
struct Part {
    dir: PathBuf,
    quick: bool,
    settings: Value,
    k: u32,
    n: u32,
    units_total: usize,
    /// (unit, rows) in file order.
    units: Vec<(usize, usize)>,
    wall_s: f64,
}

fn read_manifest(dir: &Path, file: &Path) -> Result<(String, Part)> {
    let text = crate::limits::read_text_input(file)?;
    let v: Value =
        serde_json::from_str(&text).with_context(|| format!("'{}' is not JSON", file.display()))?;
    let bad = || anyhow::anyhow!("'{}' is not a part manifest of ir converge", file.display());
    if v["format"] != FORMAT {
        return Err(bad());
    }
    let int = |key: &str| v[key].as_u64().ok_or_else(bad);
    let units = v["units"]
        .as_array()
        .ok_or_else(bad)?
        .iter()
        .map(|u| match (u[0].as_u64(), u[1].as_u64()) {
            (Some(i), Some(c)) => Ok((i as usize, c as usize)),
            _ => Err(bad()),
        })
        .collect::<Result<Vec<_>>>()?;
    let study = v["study"].as_str().ok_or_else(bad)?.to_string();
    let part = Part {
        dir: dir.to_path_buf(),
        quick: v["quick"].as_bool().ok_or_else(bad)?,
        settings: v["settings"].clone(),
        k: u32::try_from(int("k")?)?,
        n: u32::try_from(int("n")?)?,
        units_total: usize::try_from(int("units_total")?)?,
        units,
        wall_s: v["wall_s"].as_f64().unwrap_or(0.0),
    };
    Ok((study, part))
}

/// The first setting where two settings objects differ, as `key = a` / `key = b`.
fn difference(a: &Value, b: &Value) -> Option<(String, String, String)> {
    if let (Some(a), Some(b)) = (a.as_object(), b.as_object()) {
        let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        for k in keys {
            let (x, y) = (a.get(k), b.get(k));
            if x != y {
                let show = |v: Option<&Value>| v.map_or("(absent)".to_string(), Value::to_string);
                return Some((k.clone(), show(x), show(y)));
            }
        }
        return None;
    }
    (a != b).then(|| ("settings".into(), a.to_string(), b.to_string()))
}

/// Checks that `parts` are the `N` parts of one run of `study`; returns them ordered by `K`.
fn check_parts(study: &str, mut parts: Vec<Part>) -> Result<Vec<Part>> {
    parts.sort_by_key(|p| p.k);
    let first = &parts[0];
    for p in &parts[1..] {
        let (a, b) = (first.dir.display(), p.dir.display());
        if p.n != first.n {
            bail!(
                "{study}: '{b}' is a part of {} but '{a}' of {}",
                p.n,
                first.n
            );
        }
        if p.quick != first.quick {
            bail!("{study}: '{b}' and '{a}' differ in --quick");
        }
        if let Some((key, x, y)) = difference(&first.settings, &p.settings) {
            bail!("{study}: the parts are of different runs: {key} = {y} in '{b}', {x} in '{a}'");
        }
        if p.units_total != first.units_total {
            bail!("{study}: '{b}' and '{a}' have work lists of different lengths");
        }
    }
    for w in parts.windows(2) {
        if w[0].k == w[1].k {
            bail!(
                "{study}: part {}/{} given twice: '{}' and '{}'",
                w[0].k,
                w[0].n,
                w[0].dir.display(),
                w[1].dir.display()
            );
        }
    }
    let n = first.n;
    let missing: Vec<String> = (1..=n)
        .filter(|k| !parts.iter().any(|p| p.k == *k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!("{study}: part {} missing", missing.join(", "));
    }
    let mut owner: BTreeMap<usize, &Path> = BTreeMap::new();
    for p in &parts {
        let shard = Shard::new(p.k, p.n)?;
        let expected: Vec<usize> = (0..p.units_total).filter(|&u| shard.contains(u)).collect();
        let got: Vec<usize> = p.units.iter().map(|u| u.0).collect();
        for &u in &got {
            if let Some(other) = owner.insert(u, &p.dir) {
                bail!(
                    "{study}: overlapping parts: work unit {u} is in '{}' and '{}'",
                    other.display(),
                    p.dir.display()
                );
            }
        }
        if got != expected {
            bail!(
                "{study}: '{}' does not hold the work units of part {}/{}",
                p.dir.display(),
                p.k,
                p.n
            );
        }
    }
    Ok(parts)
}

/// Parses one row of [`to_csv`].
fn parse_row(line: &str) -> Option<Row> {
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != 11 {
        return None;
    }
    Some(Row {
        study: f[0].into(),
        case: f[1].into(),
        dims: f[2].parse().ok()?,
        sequence: f[3].into(),
        n: f[4].parse().ok()?,
        rep: f[5].parse().ok()?,
        seed: f[6].parse().ok()?,
        estimate: f[7].parse().ok()?,
        exact: f[8].parse().ok()?,
        error: f[9].parse().ok()?,
        wall_s: f[10].parse().ok()?,
    })
}

/// The rows of a part, grouped by unit as its manifest says.
fn read_rows(study: &str, p: &Part) -> Result<Vec<(usize, Vec<Row>)>> {
    let file = p.dir.join(format!("{study}.part.csv"));
    let text = crate::limits::read_text_input(&file)?;
    let mut lines = text.lines();
    if lines.next() != to_csv(&[]).lines().next() {
        bail!("'{}' is not a CSV of ir converge", file.display());
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let row = parse_row(line)
            .with_context(|| format!("'{}' line {}: not a row", file.display(), i + 2))?;
        // The parser must give back the very text it read: the merge copies rows, never
        // rounds them.
        if to_csv(std::slice::from_ref(&row)).lines().nth(1) != Some(line) {
            bail!(
                "'{}' line {}: not written by ir converge",
                file.display(),
                i + 2
            );
        }
        rows.push(row);
    }
    let expected: usize = p.units.iter().map(|u| u.1).sum();
    if rows.len() != expected {
        bail!(
            "'{}' has {} rows, its manifest says {expected}",
            file.display(),
            rows.len()
        );
    }
    let mut it = rows.into_iter();
    Ok(p.units
        .iter()
        .map(|&(u, c)| (u, it.by_ref().take(c).collect()))
        .collect())
}

/// Runs `ir converge merge`.
pub fn merge(args: MergeArgs) -> Result<()> {
    let mut studies: BTreeMap<String, Vec<Part>> = BTreeMap::new();
    for dir in &args.parts {
        let entries = std::fs::read_dir(dir)
            .with_context(|| format!("cannot read the part directory '{}'", dir.display()))?;
        let mut found = false;
        for e in entries {
            let path = e?.path();
            let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            if name.ends_with(".part.json") {
                let (study, part) = read_manifest(dir, &path)?;
                studies.entry(study).or_default().push(part);
                found = true;
            }
        }
        if !found {
            bail!("'{}' holds no part (no S.part.json)", dir.display());
        }
    }
    super::create_dir(&args.out, "output directory")?;
    if !args.no_plots {
        super::plot::register_font()?;
    }
    // Every study is checked before any is written.
    let mut checked = Vec::new();
    for (name, parts) in studies {
        let study = Study::from_name(&name).with_context(|| format!("unknown study '{name}'"))?;
        checked.push((study, check_parts(&name, parts)?));
    }
    for (study, parts) in checked {
        let mut units = Vec::new();
        for p in &parts {
            units.extend(read_rows(study.name(), p)?);
        }
        units.sort_by_key(|u| u.0);
        let rows: Vec<Row> = units.into_iter().flat_map(|u| u.1).collect();
        let doc = Summary {
            study,
            quick: parts[0].quick,
            settings: parts[0].settings.clone(),
            elapsed: parts.iter().map(|p| p.wall_s).sum(),
            shards: Some(parts[0].n),
        };
        finish(&args.out, &doc, &rows, args.no_plots)?;
    }
    println!();
    eprintln!("ir converge merge: wrote {}", args.out.display());
    Ok(())
}
