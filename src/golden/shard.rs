//! Splitting a golden suite over CI machines, and JUnit XML for the CI
//! system's test view: `scanline check --shard K/N --junit FILE`.
//!
//! A scene belongs to shard `1 + h(stem) mod N`, where `h` is 64-bit
//! FNV-1a over the UTF-8 bytes of its file stem, written out here (not
//! std's hasher, which is randomly seeded per process). So a scene's shard
//! depends on its own name and `N` only: adding or removing other scenes
//! never moves it, every scene is in exactly one of the `N` shards, and a
//! shard may be empty.
//!
//! What it does not do: run, render or compare anything, or write files
//! (the command does, through the crate's file writing).

use std::fmt::Write as _;

use crate::error::{Error, Location, Result};

/// One share of a suite: shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1..=count.
    pub index: u64,
    /// How many shards the suite is split into, at least 1.
    pub count: u64,
}

impl Shard {
    /// The whole suite: shard 1 of 1.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` (1 ≤ K ≤ N). Errors name the flag `--shard`.
    ///
    /// ```
    /// use scanline::golden::shard::Shard;
    /// assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    /// assert!(Shard::parse("0/3").is_err());
    /// assert!(Shard::parse("4/3").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = |why: &str| {
            Error::input(
                Location::default().field("shard"),
                format!("--shard {text:?}: {why}"),
            )
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 1/4"))?;
        let number = |s: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| bad("K and N must be whole numbers"))
        };
        let (index, count) = (number(k)?, number(n)?);
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(bad("K must be from 1 to N (shards are numbered from 1)"));
        }
        Ok(Shard { index, count })
    }

    /// Whether the scene with file stem `stem` is in this shard.
    #[must_use]
    pub fn takes(&self, stem: &str) -> bool {
        shard_of(stem, self.count) == self.index
    }
}

/// 64-bit FNV-1a of `bytes` (offset basis 0xcbf29ce484222325, prime
/// 0x100000001b3).
///
/// ```
/// use scanline::golden::shard::fnv1a;
/// // The published FNV-1a test vectors.
/// assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
/// assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
/// assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
/// ```
#[must_use]
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The shard (1-based, of `count`) the scene `stem` belongs to.
#[must_use]
pub fn shard_of(stem: &str, count: u64) -> u64 {
    1 + fnv1a(stem.as_bytes()) % count.max(1)
}

/// How one test case ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Passed (or was blessed).
    Passed,
    /// Compared and failed: the metrics.
    Failed(String),
    /// Could not be read, rendered or compared: the error.
    Error(String),
}

/// One `<testcase>`: a scene of the shard.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The scene's file stem.
    pub name: String,
    /// Seconds it took.
    pub seconds: f64,
    /// How it ended.
    pub outcome: Outcome,
    /// The check's line for it (its metrics), as `<system-out>`.
    pub output: String,
}

/// A JUnit XML document: one `<testsuite name="suite">` holding one
/// `<testcase name="STEM" classname="scanline.check">` per case, with a
/// `<failure>` (or `<error>`) carrying the metrics where it did not pass.
///
/// ```
/// use scanline::golden::shard::{junit_xml, Case, Outcome};
/// let xml = junit_xml("scenes (shard 1/2)", &[Case {
///     name: "a<b".into(), seconds: 0.5, outcome: Outcome::Failed("3 pixels".into()), output: String::new(),
/// }]);
/// assert!(xml.contains(r#"<testcase name="a&lt;b" classname="scanline.check" time="0.500">"#));
/// assert!(xml.contains(r#"<failure message="3 pixels">3 pixels</failure>"#));
/// ```
#[must_use]
pub fn junit_xml(suite: &str, cases: &[Case]) -> String {
    let failures = cases
        .iter()
        .filter(|c| matches!(c.outcome, Outcome::Failed(_)))
        .count();
    let errors = cases
        .iter()
        .filter(|c| matches!(c.outcome, Outcome::Error(_)))
        .count();
    let time: f64 = cases.iter().map(|c| c.seconds).sum();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<testsuites name=\"scanline check\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{time:.3}\">",
        cases.len()
    );
    let _ = writeln!(
        out,
        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"0\" time=\"{time:.3}\">",
        escape(suite),
        cases.len()
    );
    for c in cases {
        let _ = write!(
            out,
            "    <testcase name=\"{}\" classname=\"scanline.check\" time=\"{:.3}\">",
            escape(&c.name),
            c.seconds
        );
        match &c.outcome {
            Outcome::Passed => {}
            Outcome::Failed(m) => {
                let _ = write!(out, "<failure message=\"{0}\">{0}</failure>", escape(m));
            }
            Outcome::Error(m) => {
                let _ = write!(out, "<error message=\"{0}\">{0}</error>", escape(m));
            }
        }
        if !c.output.is_empty() {
            let _ = write!(out, "<system-out>{}</system-out>", escape(&c.output));
        }
        out.push_str("</testcase>\n");
    }
    out.push_str("  </testsuite>\n</testsuites>\n");
    out
}

/// `s` with XML's special characters escaped and the characters XML 1.0
/// cannot hold (controls other than tab and newline) left out.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '\u{22}' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' => out.push(c),
            c if u32::from(c) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_any_set_of_names_and_do_not_move_as_names_are_added() {
        let names: Vec<String> = (0..200).map(|i| format!("scene-{i}")).collect();
        for n in 1..=7 {
            let mut seen = vec![0; names.len()];
            for k in 1..=n {
                let shard = Shard { index: k, count: n };
                for (i, name) in names.iter().enumerate() {
                    if shard.takes(name) {
                        seen[i] += 1;
                    }
                }
            }
            assert!(seen.iter().all(|s| *s == 1), "N = {n}");
        }
        // A name's shard depends on the name and N only.
        let before = shard_of("shadows-spot", 4);
        assert_eq!(before, shard_of("shadows-spot", 4));
        // 200 names over 4 shards: none is empty, none holds over half
        // (FNV-1a spreads short similar names).
        for k in 1..=4 {
            let c = names.iter().filter(|n| shard_of(n, 4) == k).count();
            assert!(c > 0 && c < 100, "shard {k}: {c}");
        }
    }

    #[test]
    fn bad_shard_flags_are_input_errors() {
        for bad in ["", "1", "a/2", "1/0", "0/1", "3/2", "-1/2", "1/2/3"] {
            assert!(
                matches!(Shard::parse(bad), Err(Error::Input { .. })),
                "{bad:?}"
            );
        }
        assert_eq!(Shard::parse("1/1").unwrap(), Shard::ALL);
    }

    #[test]
    fn junit_has_one_testcase_per_case_and_escapes() {
        let cases = [
            Case {
                name: "a".into(),
                seconds: 1.0,
                outcome: Outcome::Passed,
                output: "exact".into(),
            },
            Case {
                name: "b".into(),
                seconds: 0.25,
                outcome: Outcome::Error("x & \u{1} y".into()),
                output: String::new(),
            },
        ];
        let xml = junit_xml("s", &cases);
        assert_eq!(xml.matches("<testcase ").count(), 2);
        assert!(xml.contains("tests=\"2\" failures=\"0\" errors=\"1\""));
        assert!(xml.contains("<error message=\"x &amp;  y\">"));
        assert!(xml.contains("<system-out>exact</system-out>"));
        assert!(junit_xml("s", &[]).contains("tests=\"0\""));
    }
}
