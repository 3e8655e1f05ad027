//! What the spec's text says beyond its values: the one-paragraph message of a YAML
//! parse error (naming the key on its line), and the km/h hint for `speed_mps` values.

use crate::error::{Loc, SpecError};

/// A `speed_mps` above this is likely km/h.
const SPEED_HINT_MPS: f64 = 70.0;

/// Warnings for `speed_mps` values above [`SPEED_HINT_MPS`] (252 km/h): likely km/h.
/// Read from the text (each number after a `speed_mps:` key, in a list or alone).
pub(super) fn speed_warnings(file: &str, text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut rest = line;
        while let Some(at) = rest.find("speed_mps:") {
            let col = line.len() - rest.len() + at + "speed_mps:".len();
            let value = &line[col..];
            let end = value.find(['}', '\n']).unwrap_or(value.len());
            let value = &value[..end];
            let value = value.split(']').next().unwrap_or(value);
            for v in value
                .trim()
                .trim_start_matches('[')
                .split([',', ' '])
                .filter_map(|v| v.trim().parse::<f64>().ok())
                .filter(|v| *v > SPEED_HINT_MPS)
            {
                out.push(format!(
                    "{file}:{}:{}: speed_mps = {v} is in m/s ({:.0} km/h); did you mean {v} km/h = {:.3} m/s?",
                    i + 1,
                    col + 2,
                    v * 3.6,
                    v / 3.6
                ));
            }
            rest = &line[col..];
        }
    }
    out
}

/// Turns a serde-saphyr error into a one-paragraph message naming the key on that line.
pub(super) fn yaml_error(file: &str, text: &str, e: &serde_saphyr::Error) -> SpecError {
    let location = e.location();
    let mut line = location.map(|l| l.line()).filter(|l| *l > 0);
    let column = location.map(|l| l.column()).filter(|_| line.is_some());
    let src = line.and_then(|l| text.lines().nth(l as usize - 1));
    // The key whose value is at the column (`simulation: {seed: -1}` -> `seed`), else the
    // key the line starts with.
    let before = src.zip(column).and_then(|(src, c)| {
        let end = src
            .char_indices()
            .nth(c.saturating_sub(1) as usize)
            .map_or(src.len(), |(i, _)| i);
        let mut head = src[..end].trim_end().trim_end_matches('[').trim_end();
        // A tag before the value (`!!str 0.001`) is not the key.
        if let Some((h, tag)) = head.rsplit_once(' ') {
            if tag.starts_with('!') {
                head = h.trim_end();
            }
        }
        let head = head.strip_suffix(':')?;
        let k = head.rsplit(['{', ',', ' ', '[']).next()?.trim();
        (!k.is_empty()).then(|| k.to_string())
    });
    let first = src.and_then(|src| {
        let t = src.trim_start().trim_start_matches("- ");
        let (k, _) = t.split_once(':')?;
        let k = k.trim().trim_start_matches('{').trim();
        (!k.is_empty() && !k.contains(' ')).then(|| k.to_string())
    });
    let key_name = before.or(first);
    let mut key = key_name
        .as_ref()
        .map(|k| format!("at `{k}`: "))
        .unwrap_or_default();
    // The parser's message may carry its own location and a snippet: keep the first line.
    let full = e.to_string();
    let mut message = full.lines().next().unwrap_or("").trim();
    message = message.strip_prefix("error: ").unwrap_or(message);
    if message.starts_with("line ") {
        if let Some((_, rest)) = message.split_once(": ") {
            message = rest;
        }
    }
    // The parser's words, in the user's.
    let message = if let Some(k) = message.strip_prefix("duplicate mapping key: ") {
        let k = k.split(',').next().unwrap_or(k).trim();
        key.clear();
        format!("`{k}` is given twice in one mapping: give each key once")
    } else if message.contains("multiple YAML documents") {
        key.clear();
        "the file holds more than one YAML document (a `---` line between two specs?): a spec is one document".into()
    } else if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        key.clear();
        line = None;
        if field == "roads" {
            "the spec needs a `roads:` list, e.g. `roads: [step: {amplitude_m: 0.05}]` (see README, Spec reference)".into()
        } else {
            format!("the key `{field}` is missing")
        }
    } else if message.starts_with("invalid u64") || message.starts_with("invalid u32") {
        "expected a whole number >= 0 here".into()
    } else if message.starts_with("invalid floating point") {
        "expected a number here (e.g. 0.001 or 1e-3)".into()
    } else if message.starts_with("expected mapping start") {
        "expected a mapping of keys here, e.g. `step: {amplitude_m: 0.05}` (`{}` for all defaults)"
            .into()
    } else if message.starts_with("expected string scalar") {
        "expected a word or a number here, not a list or a mapping".into()
    } else if message.starts_with("budget breached") {
        key.clear();
        "the spec is too large (more than 250000 YAML nodes): a spec names values, and long ranges are grids `{start, stop, steps}`".into()
    } else {
        message.to_string()
    };
    SpecError::Yaml {
        loc: Loc {
            file: file.into(),
            line,
            column: column.filter(|_| line.is_some()),
        },
        key,
        message,
    }
}
