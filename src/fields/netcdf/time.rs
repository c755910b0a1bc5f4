//! CF time coordinates as Unix seconds: `"<unit> since <date>"` in the standard (mixed
//! Julian/Gregorian), gregorian (the same), proleptic_gregorian and julian calendars, whose
//! days are real days, and in the model calendars noleap/365_day, all_leap/366_day and 360_day
//! (see [`CfTime`] for how their dates become real time); and CROCO's time since
//! initialisation (`second`, no date) from a chosen or a documented artificial epoch.
//!
//! In the real calendars values are elapsed time after the reference date, so only the
//! reference date itself depends on the calendar: in the standard calendar a date before
//! 1582-10-15 is a Julian date (as in CF and cftime); the days 1582-10-05 to 1582-10-14 do not
//! exist there.

/// The calendars of CF time coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Calendar {
    /// Julian before 1582-10-15, Gregorian from then on (`standard`, `gregorian`).
    Standard,
    ProlepticGregorian,
    Julian,
    /// 365 days every year (`noleap`, `365_day`).
    NoLeap,
    /// 366 days every year (`all_leap`, `366_day`).
    AllLeap,
    /// Twelve months of 30 days (`360_day`).
    Day360,
}

impl Calendar {
    fn parse(name: Option<&str>) -> Result<Calendar, TimeError> {
        let name = name.map(|c| c.trim().to_ascii_lowercase()).unwrap_or_else(|| "standard".into());
        Ok(match name.as_str() {
            "standard" | "gregorian" | "" => Calendar::Standard,
            "proleptic_gregorian" => Calendar::ProlepticGregorian,
            "julian" => Calendar::Julian,
            "noleap" | "no_leap" | "365_day" => Calendar::NoLeap,
            "all_leap" | "366_day" => Calendar::AllLeap,
            "360_day" => Calendar::Day360,
            other => {
                return Err(TimeError::Unsupported(format!(
                    "calendar `{other}` is not supported (standard, gregorian, proleptic_gregorian, julian, noleap, 365_day, all_leap, 366_day and 360_day are)"
                )))
            }
        })
    }

    /// Whether the calendar's days are the real days one after the other (so elapsed time
    /// maps to Unix time linearly).
    fn is_real(self) -> bool {
        matches!(self, Calendar::Standard | Calendar::ProlepticGregorian | Calendar::Julian)
    }

    /// Days of `month` (1-12) in a model calendar.
    fn month_days(self, month: i64) -> i64 {
        const DAYS: [i64; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
        match self {
            Calendar::Day360 => 30,
            Calendar::AllLeap if month == 2 => 29,
            _ => DAYS[(month - 1) as usize],
        }
    }

    fn year_days(self) -> i64 {
        (1..=12).map(|m| self.month_days(m)).sum()
    }

    /// Days from year 0 of a date in a model calendar.
    fn model_days(self, y: i64, m: i64, d: i64) -> i64 {
        y * self.year_days() + (1..m).map(|k| self.month_days(k)).sum::<i64>() + d - 1
    }

    /// The date `(y, m, d)` of a day count from year 0 in a model calendar.
    fn model_date(self, days: i64) -> (i64, i64, i64) {
        let y = days.div_euclid(self.year_days());
        let mut doy = days.rem_euclid(self.year_days());
        let mut m = 1;
        while doy >= self.month_days(m) {
            doy -= self.month_days(m);
            m += 1;
        }
        (y, m, doy + 1)
    }
}

/// A decoded CF time axis. In the real calendars (standard, proleptic Gregorian, Julian)
/// `unix_s = epoch_unix_s + value · seconds_per_unit`. In the model calendars (noleap, all_leap,
/// 360_day) a value is first turned into the model's date and time of day, which then stands
/// for the same month of the real (Gregorian) calendar at the same fraction of the month: a
/// model's month starts when the real month starts, its dates agree with the real ones
/// wherever their months have the same length, and time never runs backwards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CfTime {
    pub seconds_per_unit: f64,
    /// Unix time of the reference date (its label read in the Gregorian calendar for model
    /// calendars).
    pub epoch_unix_s: f64,
    pub calendar: Calendar,
    /// Model calendars: seconds from the model's year 0 to the reference date.
    model_epoch_s: f64,
    /// The units named no reference date: values count from an epoch the caller chose (or the
    /// default, [`RELATIVE_EPOCH_UNIX_S`]).
    pub relative: bool,
}

/// The epoch of time axes without a reference date (CROCO's "seconds since initialisation")
/// when the caller gives none: Unix time 0, 1970-01-01 00:00 UTC, so that a field's Unix
/// times are the model's own times.
pub(crate) const RELATIVE_EPOCH_UNIX_S: f64 = 0.0;

impl CfTime {
    /// Parses the `units` and `calendar` attributes (no calendar means "standard"). The error
    /// is a message for [`crate::Error::Unsupported`] or a format problem.
    pub fn parse(units: &str, calendar: Option<&str>) -> Result<CfTime, TimeError> {
        Self::parse_dated(units, calendar)
    }

    /// As [`CfTime::parse`], and also accepts units without a reference date (`second`,
    /// `days`: time since the model's initialisation, as CROCO writes) counting from
    /// `reference_unix_s`, or from [`RELATIVE_EPOCH_UNIX_S`] when `None` (the axis is then
    /// marked relative). A reference given for units that name their own date is refused.
    pub fn parse_relative(units: &str, calendar: Option<&str>, reference_unix_s: Option<f64>) -> Result<CfTime, TimeError> {
        let lower = units.trim().to_ascii_lowercase();
        if lower.contains(" since ") {
            if let Some(r) = reference_unix_s {
                return Err(TimeError::Conflict(format!(
                    "time units `{units}` name their own reference date; the time reference {r} (Unix s) is for files whose times have none"
                )));
            }
            return Self::parse_dated(units, calendar);
        }
        let seconds_per_unit = unit_seconds(lower.trim()).ok_or_else(|| {
            TimeError::Unsupported(format!(
                "time units `{units}` name no reference date and no known unit (CF wants `<unit> since <date>`)"
            ))
        })?;
        let epoch = reference_unix_s.unwrap_or(RELATIVE_EPOCH_UNIX_S);
        Ok(CfTime {
            seconds_per_unit,
            epoch_unix_s: epoch,
            calendar: Calendar::ProlepticGregorian,
            model_epoch_s: 0.0,
            relative: reference_unix_s.is_none(),
        })
    }

    fn parse_dated(units: &str, calendar: Option<&str>) -> Result<CfTime, TimeError> {
        let calendar = Calendar::parse(calendar)?;
        let lower = units.trim().to_ascii_lowercase();
        let Some((unit, date)) = lower.split_once(" since ") else {
            return Err(TimeError::Unsupported(format!("time units `{units}` name no reference date (CF wants `<unit> since <date>`)")));
        };
        let seconds_per_unit = unit_seconds(unit.trim()).ok_or_else(|| {
            TimeError::Unsupported(format!("time unit `{}` in `{units}` is not supported (seconds, minutes, hours, days are)", unit.trim()))
        })?;
        let date = parse_date(date.trim()).map_err(|m| TimeError::Format(format!("time units `{units}`: {m}")))?;
        let (y, m, d) = (date.year, date.month, date.day);
        let day_check = |leap: bool| check_day(y, m, d, leap).map_err(|e| TimeError::Format(format!("time units `{units}`: {e}")));
        let (epoch_unix_s, model_epoch_s) = match calendar {
            Calendar::Standard if (y, m, d) < (1582, 10, 15) => {
                if (y, m, d) >= (1582, 10, 5) {
                    return Err(TimeError::Format(format!(
                        "time units `{units}`: {y}-{m:02}-{d:02} does not exist in the standard calendar (1582-10-05 to 1582-10-14 were skipped)"
                    )));
                }
                day_check(julian_leap(y))?;
                (julian_days_to_unix(y, m, d) as f64 * 86400.0 + date.seconds_utc, 0.0)
            }
            Calendar::Standard | Calendar::ProlepticGregorian => {
                day_check(gregorian_leap(y))?;
                (gregorian_days_to_unix(y, m, d) as f64 * 86400.0 + date.seconds_utc, 0.0)
            }
            Calendar::Julian => {
                day_check(julian_leap(y))?;
                (julian_days_to_unix(y, m, d) as f64 * 86400.0 + date.seconds_utc, 0.0)
            }
            model => {
                if d > model.month_days(m) {
                    return Err(TimeError::Format(format!(
                        "time units `{units}`: {y}-{m:02}-{d:02} does not exist in the {model:?} calendar"
                    )));
                }
                let model_s = model.model_days(y, m, d) as f64 * 86400.0 + date.seconds_utc;
                (0.0, model_s)
            }
        };
        let mut axis = CfTime { seconds_per_unit, epoch_unix_s, calendar, model_epoch_s, relative: false };
        if !calendar.is_real() {
            axis.epoch_unix_s = axis.to_unix_s(0.0);
        }
        Ok(axis)
    }

    pub fn to_unix_s(&self, value: f64) -> f64 {
        if self.calendar.is_real() || self.relative {
            return self.epoch_unix_s + value * self.seconds_per_unit;
        }
        let model_s = self.model_epoch_s + value * self.seconds_per_unit;
        if !model_s.is_finite() || model_s.abs() > 1e15 {
            return f64::NAN;
        }
        let day = (model_s / 86400.0).floor();
        let (y, m, d) = self.calendar.model_date(day as i64);
        // Seconds into the model month, stretched to the real month.
        let into_month_s = (d - 1) as f64 * 86400.0 + (model_s - day * 86400.0);
        let model_len = self.calendar.month_days(m) as f64;
        let real_len = real_month_days(y, m) as f64;
        gregorian_days_to_unix(y, m, 1) as f64 * 86400.0 + into_month_s * real_len / model_len
    }
}

/// Days of a month of the proleptic Gregorian calendar.
fn real_month_days(y: i64, m: i64) -> i64 {
    const DAYS: [i64; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    DAYS[(m - 1) as usize] + i64::from(m == 2 && gregorian_leap(y))
}

fn unit_seconds(unit: &str) -> Option<f64> {
    Some(match unit {
        "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
        "minutes" | "minute" | "mins" | "min" => 60.0,
        "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
        "days" | "day" | "d" => 86400.0,
        _ => return None,
    })
}

/// Why a time axis could not be decoded.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TimeError {
    /// Valid CF that this library does not handle (a calendar, a unit).
    Unsupported(String),
    /// Not a valid date.
    Format(String),
    /// The caller's options contradict the file.
    Conflict(String),
}

/// A parsed reference date: calendar fields and the seconds into that day in UTC (may fall
/// outside `[0, 86400)` after the time zone is applied).
struct RefDate {
    year: i64,
    month: i64,
    day: i64,
    seconds_utc: f64,
}

/// A CF reference date "Y-M-D[( |T)h[:m[:s[.f]]]][ ]?[Z|UTC|GMT|±hh[:mm]|±hhmm]" (the day is
/// checked against its month by the calendar).
fn parse_date(text: &str) -> Result<RefDate, String> {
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
    Ok(RefDate { year, month, day, seconds_utc: seconds_of_day - zone })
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
        for cal in ["none", "islamic", "gregorian_x"] {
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
        // Dates that the model calendars lack, and ones only they have.
        assert!(matches!(CfTime::parse("days since 2000-02-29", Some("noleap")), Err(TimeError::Format(_))));
        assert!(matches!(CfTime::parse("days since 2000-01-31", Some("360_day")), Err(TimeError::Format(_))));
        assert!(CfTime::parse("days since 2000-02-30", Some("360_day")).is_ok());
        assert!(CfTime::parse("days since 2001-02-29", Some("all_leap")).is_ok());
        assert!(CfTime::parse("days since 1900-02-29", Some("julian")).is_ok());
        assert!(matches!(CfTime::parse("days since 1900-02-29", Some("proleptic_gregorian")), Err(TimeError::Format(_))));
    }

    /// Unix time of a proleptic Gregorian date and time of day.
    fn date(y: i64, m: i64, d: i64, hours: f64) -> f64 {
        gregorian_days_to_unix(y, m, d) as f64 * 86400.0 + hours * 3600.0
    }

    #[test]
    fn model_calendars_give_known_dates() {
        // noleap: 365 days after 2000-01-01 is 2001-01-01 (the standard calendar says 2000-12-31).
        for cal in ["noleap", "365_day", "NoLeap"] {
            assert_eq!(unix("days since 2000-01-01", Some(cal), 365.0), date(2001, 1, 1, 0.0), "{cal}");
        }
        assert_eq!(unix("days since 2000-01-01", None, 365.0), date(2000, 12, 31, 0.0));
        // Day 59 of a noleap year is 1 March, also in the leap year 2000.
        assert_eq!(unix("days since 2000-01-01", Some("noleap"), 59.0), date(2000, 3, 1, 0.0));
        assert_eq!(unix("hours since 1999-12-31 12:00:00", Some("noleap"), 36.0), date(2000, 1, 2, 0.0));
        // noleap 2000-02-15 00:00 lies 14/28 into February: the real February has 29 days.
        assert_eq!(unix("days since 2000-01-01", Some("noleap"), 45.0), date(2000, 2, 1, 14.5 * 24.0));
        // all_leap: 2001 has 366 days; its 29 February is squeezed into the real February.
        for cal in ["all_leap", "366_day"] {
            assert_eq!(unix("days since 2001-01-01", Some(cal), 366.0), date(2002, 1, 1, 0.0), "{cal}");
            assert_eq!(unix("days since 2001-01-01", Some(cal), 365.0), date(2001, 12, 31, 0.0), "{cal}");
            assert_eq!(unix("days since 2001-01-01", Some(cal), 60.0), date(2001, 3, 1, 0.0), "{cal}");
        }
        let feb29 = unix("days since 2001-02-29", Some("all_leap"), 0.0);
        assert!((feb29 - date(2001, 2, 1, 28.0 * 24.0 * 28.0 / 29.0)).abs() < 1e-6, "{feb29}");
        // 360_day: twelve months of 30 days; months start with the real ones.
        assert_eq!(unix("days since 2000-01-01", Some("360_day"), 360.0), date(2001, 1, 1, 0.0));
        assert_eq!(unix("days since 2000-01-01", Some("360_day"), 30.0), date(2000, 2, 1, 0.0));
        assert_eq!(unix("days since 2000-01-01", Some("360_day"), 59.0), date(2000, 2, 1, 29.0 * 24.0 * 29.0 / 30.0));
        assert_eq!(unix("days since 2000-01-01", Some("360_day"), 15.0), date(2000, 1, 16, 12.0));
        assert_eq!(unix("days since 2000-02-30", Some("360_day"), 1.0), date(2000, 3, 1, 0.0));
        assert_eq!(unix("days since 1850-01-01", Some("360_day"), 174.0 * 360.0 + 90.0), date(2024, 4, 1, 0.0));
        // Reference dates keep their time of day and zone.
        assert_eq!(unix("seconds since 2000-03-01 06:00:00+02:00", Some("noleap"), 0.0), date(2000, 3, 1, 4.0));
    }

    #[test]
    fn julian_calendar_is_real_time() {
        // Julian 2000-01-01 is Gregorian 2000-01-14; Julian days are real days.
        assert_eq!(unix("days since 2000-01-01", Some("julian"), 0.0), date(2000, 1, 14, 0.0));
        assert_eq!(unix("days since 2000-01-01", Some("julian"), 366.5), date(2001, 1, 14, 12.0));
        // 1900 is a Julian leap year: its 29 February is Gregorian 1900-03-13.
        assert_eq!(unix("days since 1900-02-29", Some("julian"), 0.0), date(1900, 3, 13, 0.0));
        // After 1582-10-15 the standard calendar is Gregorian, the Julian one is not.
        assert_ne!(unix("days since 1900-01-01", Some("julian"), 0.0), unix("days since 1900-01-01", Some("standard"), 0.0));
    }

    #[test]
    fn model_calendar_times_always_increase() {
        for cal in ["noleap", "all_leap", "360_day", "julian"] {
            let axis = CfTime::parse("hours since 1999-06-01", Some(cal)).unwrap();
            let mut last = f64::NEG_INFINITY;
            for h in 0..(4 * 366 * 24) {
                let t = axis.to_unix_s(h as f64);
                assert!(t > last, "{cal}: hour {h} at {t} after {last}");
                // Steps stretch by at most a month-length ratio (28/30 to 31/30).
                if last.is_finite() {
                    assert!(t - last < 3600.0 * 1.1 && t - last > 3600.0 * 0.9, "{cal}: step {} at hour {h}", t - last);
                }
                last = t;
            }
        }
    }

    #[test]
    fn times_since_initialisation() {
        let rel = CfTime::parse_relative("second", None, None).unwrap();
        assert!(rel.relative);
        assert_eq!(rel.to_unix_s(3600.0), RELATIVE_EPOCH_UNIX_S + 3600.0);
        let given = CfTime::parse_relative("days", None, Some(1.7e9)).unwrap();
        assert!(!given.relative);
        assert_eq!(given.to_unix_s(2.0), 1.7e9 + 172800.0);
        assert!(matches!(CfTime::parse_relative("fortnights", None, None), Err(TimeError::Unsupported(_))));
        assert!(matches!(CfTime::parse_relative("days since 2000-01-01", None, Some(0.0)), Err(TimeError::Conflict(_))));
        let dated = CfTime::parse_relative("days since 2000-01-01", None, None).unwrap();
        assert!(!dated.relative);
        assert_eq!(dated.to_unix_s(0.0), 946684800.0);
    }
}
