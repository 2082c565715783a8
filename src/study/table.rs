//! A study as tables: CSV (rows in cross-product order), Markdown (rows by
//! time, the Pareto-optimal ones marked), and the answers read off them
//! (the Pareto front, the fastest setting within an error).
//!
//! Numbers are written with a fixed number of decimals (times 3, RMSE and
//! mean 4, PSNR 3, fractions 6; `inf` for an infinite PSNR, nothing for a
//! lit-state fraction that does not apply), so every column but the times
//! is the same bytes on every run. CSV fields with a comma, quote or line
//! break are quoted (RFC 4180).
//!
//! What it does not do: measure (the parent module) or draw (module
//! `figure`).

use super::{Row, Study};
use crate::plot::pareto_front;

/// The CSV header after the keys' columns.
pub const COLUMNS: [&str; 15] = [
    "time_ms",
    "rmse",
    "mean_abs",
    "max_abs",
    "p99",
    "psnr",
    "over_1_level",
    "lit_differs",
    "triangles",
    "prepare_ms",
    "vertex_ms",
    "raster_ms",
    "shadow_ms",
    "transparency_ms",
    "display_ms",
];

/// A field of a CSV line, quoted where it must be.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn psnr(v: f64) -> String {
    if v.is_infinite() {
        "inf".to_string()
    } else {
        format!("{v:.3}")
    }
}

/// A row's measured columns, formatted, in [`COLUMNS`] order.
fn cells(r: &Row) -> [String; 15] {
    let e = &r.error;
    let s = &r.stages;
    [
        format!("{:.3}", r.time_ms),
        format!("{:.4}", e.rmse),
        format!("{:.4}", e.mean_abs),
        e.max_abs.to_string(),
        e.p99.to_string(),
        psnr(e.psnr),
        format!("{:.6}", e.over_1_level),
        e.lit_differs
            .map_or_else(String::new, |v| format!("{v:.6}")),
        r.triangles.to_string(),
        format!("{:.3}", s.prepare_ms),
        format!("{:.3}", s.vertex_ms),
        format!("{:.3}", s.raster_ms),
        format!("{:.3}", s.shadow_ms),
        format!("{:.3}", s.transparency_ms),
        format!("{:.3}", s.display_ms),
    ]
}

impl Study {
    /// The table as CSV: one column per varied key (named as given), then
    /// [`COLUMNS`]; rows in cross-product order.
    #[must_use]
    pub fn csv(&self) -> String {
        let mut out = String::new();
        let header: Vec<String> = self
            .keys
            .iter()
            .map(|k| csv_field(k))
            .chain(COLUMNS.iter().map(|c| (*c).to_string()))
            .collect();
        out.push_str(&header.join(","));
        out.push('\n');
        for r in &self.rows {
            let line: Vec<String> = r
                .values
                .iter()
                .map(|v| csv_field(v))
                .chain(cells(r))
                .collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }

    /// For each row, whether it is on the Pareto front of (time, RMSE): no
    /// other row is at least as fast and at least as accurate and better
    /// in one ([`pareto_front`]; of equal rows the first).
    #[must_use]
    pub fn pareto(&self) -> Vec<bool> {
        let pts: Vec<(f64, f64)> = self
            .rows
            .iter()
            .map(|r| (r.time_ms, r.error.rmse))
            .collect();
        let mut on = vec![false; pts.len()];
        for i in pareto_front(&pts) {
            on[i] = true;
        }
        on
    }

    /// The row indices by time (ties by order).
    #[must_use]
    pub fn by_time(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.rows.len()).collect();
        order.sort_by(|&a, &b| {
            self.rows[a]
                .time_ms
                .total_cmp(&self.rows[b].time_ms)
                .then(a.cmp(&b))
        });
        order
    }

    /// The fastest row whose RMSE is at most `max_rmse` levels.
    #[must_use]
    pub fn fastest_within(&self, max_rmse: f64) -> Option<usize> {
        self.by_time()
            .into_iter()
            .find(|&i| self.rows[i].error.rmse <= max_rmse)
    }

    /// A row's setting as `KEY=V KEY=V …` (the keys and values as given).
    #[must_use]
    pub fn setting(&self, row: usize) -> String {
        self.keys
            .iter()
            .zip(&self.rows[row].values)
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The table as Markdown: a heading naming `title`, what the rows were
    /// measured against, then the rows sorted by time with the columns of
    /// the CSV and a last column marking the Pareto-optimal rows (✓).
    #[must_use]
    pub fn markdown(&self, title: &str) -> String {
        let pareto = self.pareto();
        let bits = self.rows.first().map_or(8, |r| r.error.bit_depth);
        let mut out = format!(
            "# Error against time: {title}\n\n\
             {} settings measured against the reference: {} ({} distinct). \
             Times: median of {} run{} on {} thread{}, milliseconds; `time_ms` is \
             preparation and frame (no display stage, no PNG). Errors in levels of the \
             stored {bits}-bit image. ✓: on the Pareto front (nothing is both at \
             least as fast and at least as accurate).\n\n",
            self.rows.len(),
            self.reference,
            self.references,
            self.runs,
            if self.runs == 1 { "" } else { "s" },
            self.threads,
            if self.threads == 1 { "" } else { "s" },
        );
        let header: Vec<&str> = self
            .keys
            .iter()
            .map(String::as_str)
            .chain(COLUMNS)
            .chain(["pareto"])
            .collect();
        out.push_str(&format!("| {} |\n", header.join(" | ")));
        let rule: Vec<&str> = header
            .iter()
            .enumerate()
            .map(|(i, _)| if i < self.keys.len() { "---" } else { "---:" })
            .collect();
        out.push_str(&format!("|{}|\n", rule.join("|")));
        for i in self.by_time() {
            let r = &self.rows[i];
            let mut line: Vec<String> = r.values.iter().map(|v| v.replace('|', "\\|")).collect();
            line.extend(cells(r));
            line.push(if pareto[i] { "✓" } else { "" }.to_string());
            out.push_str(&format!("| {} |\n", line.join(" | ")));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::{ErrorMetrics, Stages};
    use super::*;

    fn row(values: &[&str], time_ms: f64, rmse: f64) -> Row {
        Row {
            values: values.iter().map(|v| (*v).to_string()).collect(),
            time_ms,
            error: ErrorMetrics {
                bit_depth: 8,
                rmse,
                mean_abs: rmse / 2.0,
                max_abs: 10,
                p99: 3,
                psnr: f64::INFINITY,
                over_1_level: 0.25,
                lit_differs: None,
            },
            triangles: 12,
            stages: Stages::default(),
        }
    }

    fn study(rows: Vec<Row>) -> Study {
        Study {
            keys: vec!["shading".into(), "background".into()],
            rows,
            reference: "exact".into(),
            references: 1,
            runs: 1,
            threads: 1,
        }
    }

    #[test]
    fn pareto_marking() {
        // (time, RMSE): b is faster and better than a; c is slowest but
        // best; d is as fast as b but worse; e is as good as c but slower.
        let s = study(vec![
            row(&["a", "0"], 3.0, 2.0),
            row(&["b", "0"], 2.0, 1.5),
            row(&["c", "0"], 5.0, 0.5),
            row(&["d", "0"], 2.0, 1.8),
            row(&["e", "0"], 6.0, 0.5),
            row(&["f", "0"], 1.0, 4.0),
        ]);
        assert_eq!(s.pareto(), [false, true, true, false, false, true]);
        assert_eq!(s.by_time(), [5, 1, 3, 0, 2, 4]);
        assert_eq!(s.fastest_within(1.5), Some(1));
        assert_eq!(s.fastest_within(0.6), Some(2));
        assert_eq!(s.fastest_within(0.4), None);
        assert_eq!(s.setting(2), "shading=c background=0");
        let md = s.markdown("t");
        let lines: Vec<&str> = md.lines().filter(|l| l.starts_with("| ")).collect();
        // Header, then the rows by time, the front marked.
        assert!(lines[0].starts_with("| shading | background | time_ms |"));
        assert!(lines[0].ends_with("| pareto |"));
        assert!(lines[1].starts_with("| f | 0 | 1.000 |") && lines[1].ends_with("| ✓ |"));
        assert!(lines[3].starts_with("| d |") && lines[3].ends_with("|  |"));
        assert_eq!(lines.len(), 7);
    }

    #[test]
    fn csv_is_quoted_and_fixed() {
        let s = study(vec![row(&["phong", "[0, 0, 0]"], 1.23456, 0.5)]);
        let csv = s.csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            format!("shading,background,{}", COLUMNS.join(","))
        );
        assert_eq!(
            lines[1],
            "phong,\"[0, 0, 0]\",1.235,0.5000,0.2500,10,3,inf,0.250000,,12,\
             0.000,0.000,0.000,0.000,0.000,0.000"
        );
    }
}
