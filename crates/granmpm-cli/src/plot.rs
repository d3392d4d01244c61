//! `granmpm plot OUT`: charts of a run's outputs, as SVG files in OUT/plots/.

use crate::Failure;
use anyhow::{anyhow, Context as _};
use granmpm_plot::{Legend, Plot, Series};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// A CSV file the run wrote, read line by line (a run's points files may
/// be far larger than what the charts keep of them) and checked: every row
/// ends with a line end (a row without one was cut short while written) and
/// has as many values as the header has columns.
struct Table {
    path: PathBuf,
    columns: BTreeMap<String, usize>,
    width: usize,
    reader: BufReader<std::fs::File>,
}

/// One row of a [`Table`]: its line number and its values.
struct Line<'a> {
    number: usize,
    values: Vec<&'a str>,
}

impl Table {
    /// The file at `path`, its header read.
    fn open(path: &Path) -> Result<Self, Failure> {
        let file = std::fs::File::open(path)
            .with_context(|| format!("{}: cannot read", path.display()))
            .map_err(Failure::Input)?;
        let mut reader = BufReader::new(file);
        let mut header = String::new();
        reader
            .read_line(&mut header)
            .with_context(|| format!("{}: cannot read", path.display()))
            .map_err(Failure::Input)?;
        if !header.ends_with('\n') {
            return Err(Failure::Input(anyhow!(
                "{}: has no whole header line",
                path.display()
            )));
        }
        let header = header.trim_end();
        Ok(Self {
            path: path.to_path_buf(),
            columns: header
                .split(',')
                .enumerate()
                .map(|(i, c)| (c.trim().to_string(), i))
                .collect(),
            width: header.split(',').count(),
            reader,
        })
    }

    fn column(&self, name: &str) -> Result<usize, Failure> {
        self.columns
            .get(name)
            .copied()
            .ok_or_else(|| Failure::Input(anyhow!("{}: no column {name}", self.path.display())))
    }

    /// `each(self, line)` for every row after the header, in order; the
    /// first row that is not whole, or that `each` refuses, stops it.
    fn for_each_row(
        mut self,
        mut each: impl FnMut(&Self, &Line<'_>) -> Result<(), Failure>,
    ) -> Result<(), Failure> {
        let bad = |message: String| Failure::Input(anyhow!("{}: {message}", self.path.display()));
        let mut text = String::new();
        for number in 2.. {
            text.clear();
            let read = self
                .reader
                .read_line(&mut text)
                .with_context(|| format!("{}: cannot read", self.path.display()))
                .map_err(Failure::Input)?;
            if read == 0 {
                break;
            }
            if !text.ends_with('\n') {
                return Err(bad(format!(
                    "line {number} is cut short (no line end): the file was being written, or was truncated"
                )));
            }
            let values: Vec<&str> = text.trim_end().split(',').collect();
            if values.len() != self.width {
                return Err(bad(format!(
                    "line {number} has {} values; the header has {} columns",
                    values.len(),
                    self.width
                )));
            }
            each(&self, &Line { number, values })?;
        }
        Ok(())
    }

    fn bad(&self, line: usize, column: usize, what: &str) -> Failure {
        let name = self
            .columns
            .iter()
            .find(|(_, &i)| i == column)
            .map_or("?", |(n, _)| n.as_str());
        Failure::Input(anyhow!(
            "{} line {line}: {name} is not {what}",
            self.path.display()
        ))
    }

    /// The value in `column` of `line`: a finite number.
    fn number(&self, line: &Line<'_>, column: usize) -> Result<f64, Failure> {
        line.values[column]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.bad(line.number, column, "a finite number"))
    }

    /// The value in `column` of `line`: a whole number >= 0.
    fn count<T: std::str::FromStr>(&self, line: &Line<'_>, column: usize) -> Result<T, Failure> {
        line.values[column]
            .parse::<T>()
            .map_err(|_| self.bad(line.number, column, "a whole number >= 0"))
    }
}

/// One row of a points file: what the charts use.
struct Row {
    step: u64,
    time: f64,
    id: usize,
    field: u32,
    position: [f64; 3],
}

/// At most this many points get a trajectory in the 1D chart.
const MOST_TRAJECTORIES: usize = 200;

/// The rigid bodies' outlines at output step `step`, from the run's
/// `bodies_<step>.vtp` (none when the run wrote none: no bodies, or no
/// ParaView series).
fn outlines(out: &Path, step: u64) -> Result<Vec<granmpm_io::Outline>, Failure> {
    let path = out.join(granmpm_io::bodies_vtp_name(step));
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: cannot read", path.display()))
        .map_err(Failure::Input)?;
    granmpm_io::read_outlines(&text).ok_or_else(|| {
        Failure::Input(anyhow!(
            "{}: is not a bodies file granmpm wrote",
            path.display()
        ))
    })
}

/// The run's points files, `points_<step>.csv`, in step order.
fn points_files(out: &Path) -> Result<Vec<(u64, PathBuf)>, Failure> {
    let mut files = Vec::new();
    let entries = std::fs::read_dir(out)
        .with_context(|| format!("{}: cannot read the folder", out.display()))
        .map_err(Failure::Input)?;
    for entry in entries {
        let entry = entry
            .with_context(|| format!("{}: cannot read the folder", out.display()))
            .map_err(Failure::Input)?;
        let name = entry.file_name();
        if let Some(step) = name
            .to_str()
            .and_then(|n| granmpm_io::step_of_file(n, "points_", ".csv"))
        {
            files.push((step, entry.path()));
        }
    }
    files.sort();
    Ok(files)
}

/// The rows of the points files `files` (each checked whole, each with the
/// first one's columns, each the step its name says), and the dimension.
fn point_rows(files: &[(u64, PathBuf)]) -> Result<(Vec<Row>, usize), Failure> {
    let mut rows = Vec::new();
    let mut header: Option<BTreeMap<String, usize>> = None;
    let mut d = 0;
    for (step, path) in files {
        let table = Table::open(path)?;
        match &header {
            Some(h) if *h != table.columns => {
                return Err(Failure::Input(anyhow!(
                    "{}: its columns are not those of {}",
                    path.display(),
                    files[0].1.display()
                )))
            }
            Some(_) => {}
            None => header = Some(table.columns.clone()),
        }
        let (c_step, c_time, c_id, c_field) = (
            table.column("step")?,
            table.column("time")?,
            table.column("id")?,
            table.column("field")?,
        );
        let axes: Vec<usize> = ["x", "y", "z"]
            .iter()
            .filter_map(|a| table.columns.get(*a).copied())
            .collect();
        d = axes.len();
        table.for_each_row(|table, row| {
            let mut position = [0.0; 3];
            for (a, &i) in axes.iter().enumerate() {
                position[a] = table.number(row, i)?;
            }
            let r = Row {
                step: table.count(row, c_step)?,
                time: table.number(row, c_time)?,
                id: table.count(row, c_id)?,
                field: table.count(row, c_field)?,
                position,
            };
            if r.step != *step {
                return Err(Failure::Input(anyhow!(
                    "{} line {}: step {} in the file of step {step}",
                    table.path.display(),
                    row.number,
                    r.step
                )));
            }
            rows.push(r);
            Ok(())
        })?;
    }
    Ok((rows, d))
}

/// Write the charts of the run in `out` into `out/plots/`: the points
/// coloured by velocity field at `steps` (default: the first, middle and last
/// output steps), with the rigid bodies' outlines in 2D, the trajectories
/// `x(t)` in 1D as in the paper's figures,
/// the energies, and the number of fields and gas points over time. Returns
/// the files written.
pub fn plot(out: &Path, steps: Option<Vec<u64>>) -> Result<Vec<PathBuf>, Failure> {
    let dir = out.join("plots");
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("{}: cannot make the folder", dir.display()))
        .map_err(Failure::Input)?;
    let mut written = Vec::new();
    let mut write = |plot: Plot| -> Result<(), Failure> {
        let path = dir.join(format!("{}.svg", plot.name));
        plot.write_svg(&path)
            .map_err(|e| Failure::Run(anyhow!(e)))?;
        written.push(path);
        Ok(())
    };
    let files = points_files(out)?;
    if !files.is_empty() {
        let (rows, d) = point_rows(&files)?;
        let mut all_steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
        all_steps.dedup();
        if all_steps.is_empty() {
            return Err(Failure::Input(anyhow!(
                "{}: its points files hold no points",
                out.display()
            )));
        }
        let chosen = steps.unwrap_or_else(|| {
            let mut s = vec![
                all_steps[0],
                all_steps[all_steps.len() / 2],
                all_steps[all_steps.len() - 1],
            ];
            s.dedup();
            s
        });
        for step in chosen {
            let at: Vec<&Row> = rows.iter().filter(|r| r.step == step).collect();
            if at.is_empty() {
                return Err(Failure::Input(anyhow!(
                    "{}: no output at step {step} (the steps written: {})",
                    out.display(),
                    all_steps
                        .iter()
                        .map(u64::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
            let mut by_field: BTreeMap<u32, Vec<(f64, f64)>> = BTreeMap::new();
            for r in &at {
                let xy = match d {
                    1 => (r.position[0], r.field as f64),
                    _ => (r.position[0], r.position[d - 1]),
                };
                by_field.entry(r.field).or_default().push(xy);
            }
            let fields = by_field.len();
            let (y_label, what) = match d {
                1 => ("velocity field", "each point at its field's number"),
                2 => ("y (m)", "coloured by velocity field"),
                _ => ("z (m)", "seen along y, coloured by velocity field"),
            };
            let mut chart = Plot::new(
                &format!("fields-{step:08}"),
                &format!(
                    "Step {step}, t = {} s: {} points in {fields} velocity field{}, {what}",
                    at[0].time,
                    at.len(),
                    if fields == 1 { "" } else { "s" }
                ),
                "x (m)",
                y_label,
            )
            .legend(if fields <= 8 {
                Legend::UpperRight
            } else {
                Legend::None
            });
            for (f, pts) in by_field {
                chart.push(Series::markers(format!("field {f}"), pts));
            }
            if d == 2 {
                for (body, outline) in outlines(out, step)? {
                    let line = outline.iter().map(|x| (x[0], x[1])).collect();
                    chart.push(Series::line(format!("body {body}"), line));
                }
            }
            write(chart)?;
        }
        if d == 1 {
            let ids = rows.iter().map(|r| r.id).max().map_or(0, |m| m + 1);
            let every = ids.div_ceil(MOST_TRAJECTORIES).max(1);
            let mut paths: BTreeMap<usize, Vec<(f64, f64)>> = BTreeMap::new();
            for r in rows.iter().filter(|r| r.id % every == 0) {
                paths.entry(r.id).or_default().push((r.time, r.position[0]));
            }
            let mut chart = Plot::new(
                "trajectories",
                &format!(
                    "Trajectories x(t){}",
                    if every > 1 {
                        format!(", every {every}th point")
                    } else {
                        String::new()
                    }
                ),
                "time t (s)",
                "position x (m)",
            )
            .legend(if paths.len() <= 8 {
                Legend::UpperRight
            } else {
                Legend::None
            });
            for (id, path) in paths {
                chart.push(Series::line(format!("point {id}"), path));
            }
            write(chart)?;
        }
    }
    let summary = out.join("summary.csv");
    if summary.exists() {
        let csv = Table::open(&summary)?;
        let columns = [
            csv.column("time")?,
            csv.column("kinetic_energy")?,
            csv.column("strain_energy")?,
            csv.column("fields")?,
            csv.column("gas_points")?,
        ];
        let mut table: Vec<[f64; 5]> = Vec::new();
        csv.for_each_row(|csv, row| {
            let mut values = [0.0; 5];
            for (v, &c) in values.iter_mut().zip(&columns) {
                *v = csv.number(row, c)?;
            }
            table.push(values);
            Ok(())
        })?;
        let series = |k: usize| table.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
        write(
            Plot::new(
                "energy",
                "Energy",
                "time t (s)",
                "energy (J; per unit thickness in 2D, per unit area in 1D)",
            )
            .with(Series::line("kinetic", series(1)))
            .with(Series::line("strain", series(2)))
            .with(Series::dashed(
                "kinetic + strain",
                table.iter().map(|r| (r[0], r[1] + r[2])).collect(),
            )),
        )?;
        write(
            Plot::new(
                "fields",
                "Velocity fields and gas points",
                "time t (s)",
                "count",
            )
            .with(Series::line("velocity fields", series(3)))
            .with(Series::line("gas points", series(4))),
        )?;
    }
    if written.is_empty() {
        return Err(Failure::Input(anyhow!(
            "{}: holds no points_<step>.csv or summary.csv to plot",
            out.display()
        )));
    }
    Ok(written)
}
