//! A minimal JSON object writer for `diff --json` and `check` output.
//!
//! Writes one flat or nested object, keys in the order given. Numbers are
//! written with Rust's shortest round-trip formatting, which is valid JSON
//! for every finite `f64`; non-finite numbers are written as `null` (JSON
//! has no infinity; callers say so in a separate key). Strings are escaped
//! as RFC 8259 requires. It does not parse JSON.

use std::fmt::Write as _;

/// A JSON object being written.
#[derive(Debug, Default)]
pub(crate) struct JsonObject {
    buf: String,
}

impl JsonObject {
    /// An empty object.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    fn key(&mut self, key: &str) {
        self.buf.push(if self.buf.is_empty() { '{' } else { ',' });
        write_string(&mut self.buf, key);
        self.buf.push(':');
    }

    /// `"key": "value"`.
    pub(crate) fn string(&mut self, key: &str, value: &str) -> &mut Self {
        self.key(key);
        write_string(&mut self.buf, value);
        self
    }

    /// `"key": 123`.
    pub(crate) fn uint(&mut self, key: &str, value: u64) -> &mut Self {
        self.key(key);
        let _ = write!(self.buf, "{value}");
        self
    }

    /// `"key": 1.5`, or `null` if the number is not finite.
    pub(crate) fn number(&mut self, key: &str, value: f64) -> &mut Self {
        self.key(key);
        write_number(&mut self.buf, value);
        self
    }

    /// `"key": true`.
    pub(crate) fn boolean(&mut self, key: &str, value: bool) -> &mut Self {
        self.key(key);
        self.buf.push_str(if value { "true" } else { "false" });
        self
    }

    /// `"key": null`.
    pub(crate) fn null(&mut self, key: &str) -> &mut Self {
        self.key(key);
        self.buf.push_str("null");
        self
    }

    /// `"key": <already written JSON>`.
    pub(crate) fn raw(&mut self, key: &str, json: &str) -> &mut Self {
        self.key(key);
        self.buf.push_str(json);
        self
    }

    /// The finished object.
    pub(crate) fn finish(&mut self) -> String {
        let mut out = std::mem::take(&mut self.buf);
        if out.is_empty() {
            out.push('{');
        }
        out.push('}');
        out
    }
}

/// A JSON number, `null` when not finite.
pub(crate) fn write_number(buf: &mut String, value: f64) {
    if value.is_finite() {
        // `{}` never uses exponent notation for f64 and always prints a
        // digit before any point: valid JSON. -0 is written as 0.
        let v = if value == 0.0 { 0.0 } else { value };
        let _ = write!(buf, "{v}");
    } else {
        buf.push_str("null");
    }
}

/// A JSON string literal.
pub(crate) fn write_string(buf: &mut String, s: &str) {
    buf.push('"');
    for c in s.chars() {
        match c {
            '"' => buf.push_str("\\\""),
            '\\' => buf.push_str("\\\\"),
            '\n' => buf.push_str("\\n"),
            '\r' => buf.push_str("\\r"),
            '\t' => buf.push_str("\\t"),
            c if u32::from(c) < 0x20 => {
                let _ = write!(buf, "\\u{:04x}", u32::from(c));
            }
            c => buf.push(c),
        }
    }
    buf.push('"');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects() {
        let json = JsonObject::new()
            .string("name", "a \"b\"\\\n\u{1}é")
            .uint("n", 42)
            .number("x", 0.1)
            .number("big", 1e300)
            .number("tiny", 1e-300)
            .number("inf", f64::INFINITY)
            .number("neg0", -0.0)
            .boolean("ok", true)
            .null("nothing")
            .raw("inner", &JsonObject::new().uint("k", 1).finish())
            .finish();
        assert!(json.starts_with(r#"{"name":"a \"b\"\\\n\u0001é","n":42,"x":0.1,"big":1000"#));
        assert!(json.contains(r#","tiny":0.000"#));
        assert!(json.ends_with(r#","inf":null,"neg0":0,"ok":true,"nothing":null,"inner":{"k":1}}"#));
        assert_eq!(JsonObject::new().finish(), "{}");
    }
}
