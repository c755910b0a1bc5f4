//! CF time coordinates: `"<unit> since <date>"` with the standard (mixed Julian/Gregorian),
//! gregorian (the same) and proleptic_gregorian calendars, as Unix seconds.
//!
//! Values are elapsed time after the reference date, so only the reference date itself depends
//! on the calendar: in the standard calendar a date before 1582-10-15 is a Julian date (as in
//! CF and cftime); the days 1582-10-05 to 1582-10-14 do not exist there.

/// A decoded CF time axis: `unix_s = epoch_unix_s + value · seconds_per_unit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CfTime {
    pub seconds_per_unit: f64,
    pub epoch_unix_s: f64,
}

impl CfTime {
    /// Parses the `units` and `calendar` attributes (no calendar means "standard"). The error
    /// is a message for [`crate::Error::Unsupported`] or a format problem.
    pub fn parse(units: &str, calendar: Option<&str>) -> Result<CfTime, TimeError> {
        let calendar = calendar.map(|c| c.trim().to_ascii_lowercase()).unwrap_or_else(|| "standard".into());
        let mixed = match calendar.as_str() {
            "standard" | "gregorian" | "" => true,
            "proleptic_gregorian" => false,
            other => {
                return Err(TimeError::Unsupported(format!(
                    "calendar `{other}` is not supported (standard, gregorian and proleptic_gregorian are)"
                )))
            }
        };
        let lower = units.trim().to_ascii_lowercase();
        let Some((unit, date)) = lower.split_once(" since ") else {
            return Err(TimeError::Unsupported(format!("time units `{units}` name no reference date (CF wants `<unit> since <date>`)")));
        };
        let seconds_per_unit = match unit.trim() {
            "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
            "minutes" | "minute" | "mins" | "min" => 60.0,
            "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
            "days" | "day" | "d" => 86400.0,
            other => {
                return Err(TimeError::Unsupported(format!(
                    "time unit `{other}` in `{units}` is not supported (seconds, minutes, hours, days are)"
                )))
            }
        };
        let epoch_unix_s = parse_date(date.trim(), mixed).map_err(|m| TimeError::Format(format!("time units `{units}`: {m}")))?;
        Ok(CfTime { seconds_per_unit, epoch_unix_s })
    }

    pub fn to_unix_s(&self, value: f64) -> f64 {
        self.epoch_unix_s + value * self.seconds_per_unit
    }
}

/// Why a time axis could not be decoded.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TimeError {
    /// Valid CF that this library does not handle (a calendar, a unit).
    Unsupported(String),
    /// Not a valid date.
    Format(String),
}

/// Unix seconds of a CF reference date "Y-M-D[( |T)h[:m[:s[.f]]]][ ]?[Z|UTC|GMT|±hh[:mm]|±hhmm]".
fn parse_date(text: &str, mixed: bool) -> Result<f64, String> {
    let text = text.trim();
    let (date, rest) = match text.find(|c: char| c == ' ' || c == 'T' || c == 't') {
        Some(k) => (&text[..k], text[k + 1..].trim()),
        None => (text, ""),
    };
    let parts: Vec<&str> = date.split('-').collect();
    // A leading '-' would be a negative year: not supported.
    if parts.len() != 3 || parts.iter().any(|p| p.is_empty() || !p.bytes().all(|b| b.is_ascii_digit())) {
        return Err(format!("reference date `{date}` is not Y-M-D"));
    }
    let year: i64 = parts[0].parse().map_err(|_| format!("bad year `{}`", parts[0]))?;
    let month: i64 = parts[1].parse().map_err(|_| format!("bad month `{}`", parts[1]))?;
    let day: i64 = parts[2].parse().map_err(|_| format!("bad day `{}`", parts[2]))?;
    if !(1..=12).contains(&month) || day < 1 || day > 31 {
        return Err(format!("reference date `{date}` is not a valid date"));
    }
    // Time of day and time zone.
    let (clock, zone) = split_zone(rest)?;
    let mut seconds_of_day = 0.0;
    if !clock.is_empty() {
        let fields: Vec<&str> = clock.split(':').collect();
        if fields.len() > 3 {
            return Err(format!("time of day `{clock}` is not h:m:s"));
        }
        let scale = [3600.0, 60.0, 1.0];
        for (k, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| format!("time of day `{clock}` is not h:m:s"))?;
            if !v.is_finite() || v < 0.0 || (k == 0 && v > 24.0) || (k > 0 && v >= 60.0 + f64::from(k == 2)) {
                return Err(format!("time of day `{clock}` is out of range"));
            }
            seconds_of_day += v * scale[k];
        }
    }
    let days = if mixed && (year, month, day) < (1582, 10, 15) {
        if (year, month, day) >= (1582, 10, 5) {
            return Err(format!("{date} does not exist in the standard calendar (1582-10-05 to 1582-10-14 were skipped)"));
        }
        check_day(year, month, day, julian_leap(year))?;
        julian_days_to_unix(year, month, day)
    } else {
        check_day(year, month, day, gregorian_leap(year))?;
        gregorian_days_to_unix(year, month, day)
    };
    Ok(days as f64 * 86400.0 + seconds_of_day - zone)
}

/// Splits "hh:mm:ss[zone]" into clock and zone offset (seconds east of UTC).
fn split_zone(rest: &str) -> Result<(&str, f64), String> {
    let rest = rest.trim();
    for suffix in ["utc", "gmt", "z"] {
        if let Some(clock) = rest.strip_suffix(suffix) {
            return Ok((clock.trim(), 0.0));
        }
    }
    // An offset: the last '+' or '-' (the clock itself has neither).
    if let Some(k) = rest.rfind(['+', '-']) {
        let (clock, offset) = (rest[..k].trim(), &rest[k..]);
        let sign = if offset.starts_with('-') { -1.0 } else { 1.0 };
        let digits = offset[1..].trim().replace(':', "");
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.len() > 4 {
            return Err(format!("time zone `{offset}` is not ±hh[:mm]"));
        }
        let (h, m) = if digits.len() <= 2 { (digits.as_str(), "0") } else { digits.split_at(digits.len() - 2) };
        let h: f64 = h.parse().map_err(|_| format!("time zone `{offset}`"))?;
        let m: f64 = m.parse().map_err(|_| format!("time zone `{offset}`"))?;
        return Ok((clock, sign * (h * 3600.0 + m * 60.0)));
    }
    Ok((rest, 0.0))
}

fn check_day(year: i64, month: i64, day: i64, leap: bool) -> Result<(), String> {
    const DAYS: [i64; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    let max = DAYS[(month - 1) as usize] + i64::from(month == 2 && leap);
    if day > max {
        return Err(format!("{year}-{month:02}-{day:02} is not a valid date"));
    }
    Ok(())
}

fn gregorian_leap(y: i64) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

fn julian_leap(y: i64) -> bool {
    y % 4 == 0
}

/// Days from 1970-01-01 of a proleptic Gregorian date (H. Hinnant's `days_from_civil`).
fn gregorian_days_to_unix(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146097 + doe - 719468
}

/// Days from 1970-01-01 of a Julian-calendar date, via its Julian Day Number.
fn julian_days_to_unix(y: i64, m: i64, d: i64) -> i64 {
    let a = (14 - m) / 12;
    let yy = y + 4800 - a;
    let mm = m + 12 * a - 3;
    let jdn = d + (153 * mm + 2) / 5 + 365 * yy + yy.div_euclid(4) - 32083;
    jdn - 2440588
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unix(units: &str, cal: Option<&str>, v: f64) -> f64 {
        CfTime::parse(units, cal).unwrap().to_unix_s(v)
    }

    #[test]
    fn the_two_real_files_decode() {
        // WCOFS: 277520400 s since 2016-01-01 = 2024-10-17 01:00 UTC.
        assert_eq!(unix("seconds since 2016-01-01 00:00:00", Some("proleptic_gregorian"), 277520400.0), 1729126800.0);
        // CMEMS: 5 days since 2024-01-03 = 2024-01-08.
        assert_eq!(unix("days since 2024-01-03 00:00:00", Some("proleptic_gregorian"), 5.0), 1704672000.0);
    }

    #[test]
    fn units_dates_and_zones() {
        assert_eq!(unix("hours since 1970-01-01", None, 1.5), 5400.0);
        assert_eq!(unix("minutes since 1970-1-1 0:0:0", Some("gregorian"), 2.0), 120.0);
        assert_eq!(unix("Seconds since 1970-01-01T00:00:10Z", Some("Standard"), 0.0), 10.0);
        assert_eq!(unix("days since 1970-01-02 00:00:00 UTC", None, 0.0), 86400.0);
        assert_eq!(unix("seconds since 1970-01-01 01:00:00+01:00", None, 0.0), 0.0);
        assert_eq!(unix("seconds since 1970-01-01 00:00:00 -0800", None, 0.0), 28800.0);
        assert_eq!(unix("seconds since 1970-01-01 00:00:0.5", None, 0.0), 0.5);
        assert_eq!(unix("days since 2000-01-01", None, 0.0), 946684800.0);
        assert_eq!(unix("days since 2000-03-01", None, 0.0), 951868800.0);
    }

    #[test]
    fn standard_calendar_is_julian_before_1582() {
        // Julian 0001-01-01 is two days before proleptic-Gregorian 0001-01-01.
        let julian = unix("days since 0001-01-01", Some("standard"), 0.0);
        let prolep = unix("days since 0001-01-01", Some("proleptic_gregorian"), 0.0);
        assert_eq!(prolep, -719162.0 * 86400.0);
        assert_eq!(julian, -719164.0 * 86400.0);
        // The day after Julian 1582-10-04 is Gregorian 1582-10-15.
        assert_eq!(unix("days since 1582-10-04", None, 1.0), unix("days since 1582-10-15", None, 0.0));
        assert!(matches!(CfTime::parse("days since 1582-10-10", None), Err(TimeError::Format(_))));
        assert_eq!(unix("days since 1582-10-10", Some("proleptic_gregorian"), 5.0), unix("days since 1582-10-15", None, 0.0));
    }

    #[test]
    fn unsupported_and_malformed_are_told_apart() {
        for cal in ["noleap", "365_day", "360_day", "julian", "all_leap", "none"] {
            assert!(matches!(CfTime::parse("days since 2000-01-01", Some(cal)), Err(TimeError::Unsupported(_))), "{cal}");
        }
        assert!(matches!(CfTime::parse("months since 2000-01-01", None), Err(TimeError::Unsupported(_))));
        assert!(matches!(CfTime::parse("second", None), Err(TimeError::Unsupported(_))));
        for bad in [
            "days since 2000-13-01",
            "days since 2001-02-29",
            "days since yesterday",
            "days since 2000-01-01 25:00:00",
            "days since 2000-01-01 00:00:00 +x",
        ] {
            assert!(matches!(CfTime::parse(bad, None), Err(TimeError::Format(_))), "{bad}");
        }
        assert!(CfTime::parse("days since 2000-02-29", None).is_ok());
    }
}
