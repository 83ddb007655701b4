//! A dimensioned value of a design file, `"<number> <unit>"`, read into SI. Each key names its
//! one unit; angles may also be given in degrees. build/main.rs includes this file to take the
//! design parameters' start values from `designs/seed.toml`, so it uses nothing but std.

/// The value of `text` in `unit`, or why it is not one.
pub fn parse(text: &str, unit: &str) -> Result<f64, String> {
    let mut words = text.split_whitespace();
    let (Some(number), given, None) = (words.next(), words.next(), words.next()) else {
        return Err(format!("{text:?} is not \"<number> {unit}\""));
    };
    let value: f64 = number
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("{number:?} is not a finite number"))?;
    match given {
        Some(u) if u == unit => Ok(value),
        // Left to right, as `x * PI / 180.0` is written elsewhere, so 4 deg is 4° to the bit.
        Some("deg") if unit == "rad" => Ok(value * std::f64::consts::PI / 180.0),
        Some(u) => Err(format!(
            "unit {u:?} is not {unit:?}{}",
            if unit == "rad" { " (or \"deg\")" } else { "" }
        )),
        None => Err(format!("{text:?} has no unit: write \"{number} {unit}\"")),
    }
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn numbers_with_their_unit_and_nothing_else() {
        assert_eq!(parse("15 m", "m"), Ok(15.0));
        assert_eq!(parse(" 3.91e8  N ", "N"), Ok(3.91e8));
        assert_eq!(
            parse("4 deg", "rad"),
            Ok(4.0 * std::f64::consts::PI / 180.0)
        );
        assert_eq!(parse("0.1 rad", "rad"), Ok(0.1));
        assert!(parse("15 ft", "m")
            .unwrap_err()
            .contains("\"ft\" is not \"m\""));
        assert!(parse("15", "m").unwrap_err().contains("has no unit"));
        assert!(parse("fifteen m", "m")
            .unwrap_err()
            .contains("not a finite number"));
        assert!(parse("inf m", "m").is_err());
        assert!(parse("1 m m", "m").is_err());
        assert!(parse("4 deg", "m").is_err());
    }
}
