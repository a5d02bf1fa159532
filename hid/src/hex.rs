//! Hex text for descriptors and recorded reports (test data, `monitor --dump`): whitespace- or
//! comma-separated byte pairs; `//` and `#` start a comment to the end of the line.

/// Parses annotated hex text into bytes. Errors name the 1-based line and the bad token.
pub fn parse_hex(text: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line
            .split("//")
            .next()
            .unwrap_or("")
            .split('#')
            .next()
            .unwrap_or("");
        for tok in code
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|t| !t.is_empty())
        {
            let t = tok.trim_start_matches("0x");
            let b = u8::from_str_radix(t, 16)
                .ok()
                .filter(|_| t.len() == 2)
                .ok_or_else(|| {
                    format!(
                        "line {}: `{tok}` is not a hex byte (expected two hex digits)",
                        n + 1
                    )
                })?;
            out.push(b);
        }
    }
    Ok(out)
}

/// Bytes as space-separated hex pairs.
pub fn to_hex(bytes: &[u8]) -> String {
    bytes
        .iter()
        .map(|b| format!("{b:02X}"))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_comments_and_reports_bad_tokens() {
        assert_eq!(
            parse_hex("05 01 // page\n09 04 # usage\n0xA1,01").unwrap(),
            vec![5, 1, 9, 4, 0xA1, 1]
        );
        assert_eq!(
            parse_hex("05\n0G").unwrap_err(),
            "line 2: `0G` is not a hex byte (expected two hex digits)"
        );
        assert_eq!(to_hex(&[0x0F, 0xA0]), "0F A0");
    }
}
