//! `granmpm plot OUT`: charts of a run's outputs, as SVG files in OUT/plots/.

use crate::Failure;
use anyhow::{anyhow, Context as _};
use granmpm_plot::{Legend, Plot, Series};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// The columns of a CSV file's header, by name.
fn columns(header: &str) -> BTreeMap<String, usize> {
    header
        .split(',')
        .enumerate()
        .map(|(i, c)| (c.trim().to_string(), i))
        .collect()
}

/// The lines of `path` after its header, with the header's columns.
fn open_csv(
    path: &Path,
) -> Result<(BTreeMap<String, usize>, impl Iterator<Item = String>), Failure> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("{}: cannot read", path.display()))
        .map_err(Failure::Input)?;
    let mut lines = BufReader::new(file).lines().map_while(Result::ok);
    let header = lines
        .next()
        .ok_or_else(|| Failure::Input(anyhow!("{}: empty", path.display())))?;
    Ok((columns(&header), lines))
}

fn column(cols: &BTreeMap<String, usize>, path: &Path, name: &str) -> Result<usize, Failure> {
    cols.get(name)
        .copied()
        .ok_or_else(|| Failure::Input(anyhow!("{}: no column {name}", path.display())))
}

/// One row of `points.csv`: what the charts use.
struct Row {
    step: u64,
    time: f64,
    id: usize,
    field: u32,
    position: [f64; 3],
}

/// At most this many points get a trajectory in the 1D chart.
const MOST_TRAJECTORIES: usize = 200;

/// Write the charts of the run in `out` into `out/plots/`: the points
/// coloured by velocity field at `steps` (default: the first, middle and last
/// output steps), the trajectories `x(t)` in 1D as in the paper's figures,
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
    let points = out.join("points.csv");
    if points.exists() {
        let (cols, lines) = open_csv(&points)?;
        let idx = |n: &str| column(&cols, &points, n);
        let (c_step, c_time, c_id, c_field) =
            (idx("step")?, idx("time")?, idx("id")?, idx("field")?);
        let axes: Vec<usize> = ["x", "y", "z"]
            .iter()
            .filter_map(|a| cols.get(*a).copied())
            .collect();
        let d = axes.len();
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let c: Vec<&str> = line.split(',').collect();
            let parse = |i: usize| -> Result<f64, Failure> {
                c.get(i).and_then(|v| v.parse().ok()).ok_or_else(|| {
                    Failure::Input(anyhow!(
                        "{} line {}: a value is missing",
                        points.display(),
                        k + 2
                    ))
                })
            };
            let mut position = [0.0; 3];
            for (a, &i) in axes.iter().enumerate() {
                position[a] = parse(i)?;
            }
            rows.push(Row {
                step: parse(c_step)? as u64,
                time: parse(c_time)?,
                id: parse(c_id)? as usize,
                field: parse(c_field)? as u32,
                position,
            });
        }
        let mut all_steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
        all_steps.dedup();
        if all_steps.is_empty() {
            return Err(Failure::Input(anyhow!(
                "{}: holds no output step yet",
                points.display()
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
                    points.display(),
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
        let (cols, lines) = open_csv(&summary)?;
        let idx = |n: &str| column(&cols, &summary, n);
        let (c_time, c_fields, c_gas, c_kin, c_strain) = (
            idx("time")?,
            idx("fields")?,
            idx("gas_points")?,
            idx("kinetic_energy")?,
            idx("strain_energy")?,
        );
        let mut table: Vec<[f64; 5]> = Vec::new();
        for line in lines {
            let c: Vec<f64> = line
                .split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect();
            let at = |i: usize| c.get(i).copied().unwrap_or(f64::NAN);
            table.push([at(c_time), at(c_kin), at(c_strain), at(c_fields), at(c_gas)]);
        }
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
            "{}: holds no points.csv or summary.csv to plot",
            out.display()
        )));
    }
    Ok(written)
}
