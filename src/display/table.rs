//! The video lookup table as text: an aligned table for people and CSV for
//! programs.
//!
//! The table (`scanline lut --format table`) has a commented header naming
//! the levels, the monitor curve and the bit depth, then one row per level:
//! level k, intensity I_k, voltage V_k and the stored value; real numbers
//! are decimals with at least 6 significant digits. When the channels
//! differ (per-channel I_0, γ or a) each gets its own three columns. The CSV
//! (`--format csv`) always has the three channels' columns, with numbers in
//! Rust's shortest exact (round-trip) form. Both are plain ASCII.
//!
//! What it does not do: draw (`crate::plot::lut_figure`) or write files (the caller).

use std::fmt::Write as _;

use super::levels::Spacing;
use super::{Display, Gamma};

/// `x` as a decimal with at least `digits` (≥ 1) significant digits, never
/// in exponent form: 0.125 → "0.125000", 1 → "1.00000" for 6 digits.
#[must_use]
pub fn decimal(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return format!("{:.*}", digits - 1, 0.0);
    }
    // The decimal exponent, from Rust's own correctly rounded formatting.
    let sci = format!("{:.*e}", digits - 1, x);
    let exp: i64 = sci
        .rsplit_once('e')
        .and_then(|(_, e)| e.parse().ok())
        .unwrap_or(0);
    let decimals = (digits as i64 - 1 - exp).max(0) as usize;
    format!("{x:.decimals$}")
}

/// The commented header lines shared by the table and the CSV.
fn header(display: &Display) -> Vec<String> {
    let lut = display.lut();
    let levels = display.levels();
    let set = display.settings();
    let ch = |v: [f64; 3]| -> String {
        if v[0] == v[1] && v[1] == v[2] {
            decimal(v[0], 6)
        } else {
            format!(
                "{} / {} / {} (R/G/B)",
                decimal(v[0], 6),
                decimal(v[1], 6),
                decimal(v[2], 6)
            )
        }
    };
    let mut lines = vec!["scanline video lookup table".to_owned()];
    lines.push(match levels[0].spacing() {
        Spacing::Linear => format!("{} linear levels I_k = k/n", lut.len()),
        Spacing::Logarithmic { .. } => format!(
            "{} logarithmic levels I_k = r^k * I_0: I_0 = {}, r = {}",
            lut.len(),
            ch([0, 1, 2].map(|c| levels[c].min())),
            ch([0, 1, 2].map(|c| levels[c].ratio().unwrap_or(1.0)))
        ),
    });
    lines.push(match set.gamma {
        Gamma::Power(g) => format!(
            "monitor I = a * V^gamma, gamma = {}, a = {}; voltage V = (I/a)^(1/gamma)",
            ch(g),
            ch(set.a)
        ),
        Gamma::Srgb => format!(
            "monitor I = a * sRGB_decode(V), a = {}; voltage V = sRGB_encode(I/a)",
            ch(set.a)
        ),
    });
    lines.push(format!(
        "stored value = round(V * {}), {}-bit",
        lut.max_code(),
        lut.bit_depth()
    ));
    lines
}

/// The table of `display`'s lookup table, aligned, one row per level.
#[must_use]
pub fn lut_table(display: &Display) -> String {
    let lut = display.lut();
    let grey = lut.is_grey();
    let mut rows: Vec<Vec<String>> = Vec::with_capacity(lut.len() + 1);
    let channels: &[usize] = if grey { &[0] } else { &[0, 1, 2] };
    let mut head = vec!["level".to_owned()];
    for &c in channels {
        let suffix = if grey { "" } else { ["_r", "_g", "_b"][c] };
        head.extend(["intensity", "voltage", "stored"].map(|h| format!("{h}{suffix}")));
    }
    rows.push(head);
    for row in lut.rows() {
        let mut cells = vec![row.level.to_string()];
        for &c in channels {
            cells.push(decimal(row.intensity[c], 6));
            cells.push(decimal(row.voltage[c], 6));
            cells.push(row.stored[c].to_string());
        }
        rows.push(cells);
    }
    let ncols = rows[0].len();
    let widths: Vec<usize> = (0..ncols)
        .map(|i| rows.iter().map(|r| r[i].len()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for line in header(display) {
        let _ = writeln!(out, "# {line}");
    }
    for cells in &rows {
        let mut line = String::new();
        for (i, cell) in cells.iter().enumerate() {
            if i > 0 {
                line.push_str("  ");
            }
            // Right-aligned, headers too, so they stand over the numbers.
            let _ = write!(line, "{cell:>w$}", w = widths[i]);
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The lookup table as CSV: a commented header, then
/// `level,intensity_r,voltage_r,stored_r,…_g,…_b` per level.
#[must_use]
pub fn lut_csv(display: &Display) -> String {
    let lut = display.lut();
    let mut out = String::new();
    for line in header(display) {
        let _ = writeln!(out, "# {line}");
    }
    out.push_str("level");
    for c in ["r", "g", "b"] {
        let _ = write!(out, ",intensity_{c},voltage_{c},stored_{c}");
    }
    out.push('\n');
    for row in lut.rows() {
        let _ = write!(out, "{}", row.level);
        for c in 0..3 {
            let _ = write!(
                out,
                ",{},{},{}",
                row.intensity[c], row.voltage[c], row.stored[c]
            );
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::display::DisplaySettings;

    #[test]
    fn decimals_have_six_significant_digits() {
        assert_eq!(decimal(0.125, 6), "0.125000");
        assert_eq!(decimal(1.0, 6), "1.00000");
        assert_eq!(decimal(0.0, 6), "0.00000");
        assert_eq!(decimal(0.010_182_5, 6), "0.0101825");
        assert_eq!(decimal(0.388_601_570_442_729_86, 6), "0.388602");
        assert_eq!(decimal(1.0e-7, 6), "0.000000100000");
        assert_eq!(decimal(255.0, 6), "255.000");
        assert_eq!(decimal(0.999_999_6, 6), "1.00000");
        assert_eq!(decimal(-0.5, 3), "-0.500");
    }

    fn reference() -> Display {
        let s = DisplaySettings {
            levels: Some(4),
            min_intensity: Some([0.125; 3]),
            gamma: Gamma::Power([2.2; 3]),
            ..DisplaySettings::default()
        };
        Display::new(&s).unwrap()
    }

    #[test]
    fn table_of_the_reference_example() {
        let t = lut_table(&reference());
        let expected = "\
# scanline video lookup table
# 4 logarithmic levels I_k = r^k * I_0: I_0 = 0.125000, r = 2.00000
# monitor I = a * V^gamma, gamma = 2.20000, a = 1.00000; voltage V = (I/a)^(1/gamma)
# stored value = round(V * 255), 8-bit
level  intensity   voltage  stored
    0   0.125000  0.388602      99
    1   0.250000  0.532521     136
    2   0.500000  0.729740     186
    3    1.00000   1.00000     255
";
        assert_eq!(t, expected);
    }

    #[test]
    fn per_channel_table_and_csv() {
        let s = DisplaySettings {
            levels: Some(3),
            min_intensity: Some([0.01, 0.02, 0.04]),
            gamma: Gamma::Srgb,
            ..DisplaySettings::default()
        };
        let d = Display::new(&s).unwrap();
        let t = lut_table(&d);
        assert!(
            t.contains("I_0 = 0.0100000 / 0.0200000 / 0.0400000 (R/G/B)"),
            "{t}"
        );
        assert!(
            t.contains("level  intensity_r  voltage_r  stored_r  intensity_g"),
            "{t}"
        );
        assert_eq!(t.lines().count(), 4 + 1 + 3);
        let csv = lut_csv(&d);
        let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(
            lines[0],
            "level,intensity_r,voltage_r,stored_r,intensity_g,voltage_g,stored_g,intensity_b,voltage_b,stored_b"
        );
        assert_eq!(lines.len(), 4);
        assert!(lines[1].starts_with("0,0.01,"), "{}", lines[1]);
        assert!(lines[3].ends_with(",1,255"), "{}", lines[3]);
    }
}
