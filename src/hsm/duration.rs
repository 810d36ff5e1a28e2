//! Durations in charts: `250ms`, `1.5s`, `2m`, `1h`, or a bare number of seconds.

/// Parses a chart duration into milliseconds.
pub fn parse_duration_ms(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1e3)
    } else if let Some(n) = t.strip_suffix("min") {
        (n, 60e3)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 60e3)
    } else if let Some(n) = t.strip_suffix('h') {
        (n, 3600e3)
    } else {
        (t, 1e3)
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a duration (expected e.g. `250ms`, `1.5s`, `2m`, `1h`)"))?;
    if !v.is_finite() || v < 0.0 || v * scale > 1e15 {
        return Err(format!("`{text}` is not a non-negative, finite duration"));
    }
    Ok((v * scale).round() as u64)
}

/// Formats milliseconds back to the shortest chart duration.
pub fn format_duration_ms(ms: u64) -> String {
    if ms.is_multiple_of(1000) {
        format!("{}s", ms / 1000)
    } else {
        format!("{ms}ms")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn parses_units() {
        assert_eq!(parse_duration_ms("250ms"), Ok(250));
        assert_eq!(parse_duration_ms("1.5s"), Ok(1500));
        assert_eq!(parse_duration_ms("2m"), Ok(120_000));
        assert_eq!(parse_duration_ms("1h"), Ok(3_600_000));
        assert_eq!(parse_duration_ms("3"), Ok(3000));
        assert!(parse_duration_ms("soon").is_err());
        assert!(parse_duration_ms("-1s").is_err());
        assert_eq!(format_duration_ms(1500), "1500ms");
        assert_eq!(format_duration_ms(30_000), "30s");
    }
}
