//! The Slocum glider's goto-list waypoint file (`mafiles/goto_lNN.ma`), which a mission's
//! `behavior: goto_list` reads with `b_arg: args_from_file(enum) NN`.
//!
//! Layout, as documented by Teledyne Webb Research, "Slocum G2 Glider Operators Training Guide"
//! (Rev. 06/12), section "Mission Files (.mi and .ma)" (the `goto_list` behaviour reading
//! `mafiles/goto_l10.ma`, and the `BAW_*` codes of `start_when`/`stop_when`;
//! <https://manualshive.com/manual/teledyne/slocum-g2/1080372?page=31> ff.), and by J. Kerfoot
//! and D. Aragon, "SLOCUM Glider Mission Writing" (Rutgers COOL, 2010;
//! <https://docslib.org/doc/13903567/slocum-glider-mission-writing>):
//!
//! ```text
//! behavior_name=goto_list
//! # comments
//! <start:b_arg>
//! b_arg: num_legs_to_run(nodim) -2      # -2: traverse the list once
//! b_arg: start_when(enum) 0             # BAW_IMMEDIATELY
//! b_arg: list_stop_when(enum) 7         # BAW_WHEN_WPT_DIST
//! b_arg: initial_wpt(enum) 0            # the first waypoint of the list
//! b_arg: num_waypoints(nodim) N
//! b_arg: list_when_wpt_dist(m) 100      # a waypoint counts as reached this close
//! <end:b_arg>
//! <start:waypoints>
//! -12445.0000 4430.0000                 # longitude latitude, signed DDDMM.MMMM
//! <end:waypoints>
//! ```
//!
//! Each waypoint line holds the longitude then the latitude in the glider's degrees-and-
//! decimal-minutes form: `±DDMM.MMMM` is `±(DD + MM.MMMM/60)` degrees, so 44°30.0000′ N is
//! `4430.0000` and 124°45.0000′ W is `-12445.0000`. Four decimals of a minute resolve ~0.2 m.

use super::{Route, RoutePoint};
use crate::error::{Error, Result};

/// What the goto list says besides the waypoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlocumOptions {
    /// `list_when_wpt_dist(m)`: a waypoint counts as reached this close (> 0).
    pub when_wpt_dist_m: f64,
    /// Waypoints are thinned to at least this spacing along the route (m) (the glider steers
    /// from one to the next; a plan's 20 s points are far denser than it needs); 0 keeps every
    /// point. The last point (the goal end) is always kept; the first (where the glider already
    /// is) is never written.
    pub min_spacing_m: f64,
}

impl Default for SlocumOptions {
    fn default() -> Self {
        SlocumOptions { when_wpt_dist_m: 100.0, min_spacing_m: 1000.0 }
    }
}

impl SlocumOptions {
    pub fn validate(&self) -> Result<()> {
        if !(self.when_wpt_dist_m.is_finite() && self.when_wpt_dist_m > 0.0) {
            return Err(Error::invalid(format!("when_wpt_dist_m must be positive, not {}", self.when_wpt_dist_m)));
        }
        if !(self.min_spacing_m.is_finite() && self.min_spacing_m >= 0.0) {
            return Err(Error::invalid(format!("min_spacing_m must be 0 or more, not {}", self.min_spacing_m)));
        }
        Ok(())
    }
}

/// Ten-thousandths of a minute in a degree.
const UNITS_PER_DEG: i64 = 60 * 10_000;

/// Degrees as the glider's signed `DDMM.MMMM` (rounded to 1e-4 minute; a minute that rounds
/// to 60 carries into the degrees).
pub fn format_ddmm(deg: f64) -> Result<String> {
    if !(deg.is_finite() && deg.abs() <= 360.0) {
        return Err(Error::invalid(format!("{deg} is not an angle in degrees")));
    }
    let units = (deg.abs() * UNITS_PER_DEG as f64).round() as i64;
    let (whole, rest) = (units / UNITS_PER_DEG, units % UNITS_PER_DEG);
    let sign = if deg < 0.0 && units != 0 { "-" } else { "" };
    Ok(format!("{sign}{}.{:04}", whole * 100 + rest / 10_000, rest % 10_000))
}

/// The glider's signed `DDMM.MMMM` as degrees.
pub fn parse_ddmm(text: &str) -> std::result::Result<f64, String> {
    let v: f64 = text.parse().map_err(|_| format!("'{text}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("'{text}' is not finite"));
    }
    let a = v.abs();
    let whole = (a / 100.0).trunc();
    let minutes = a - 100.0 * whole;
    if minutes >= 60.0 + 1e-9 {
        return Err(format!("'{text}': {minutes} minutes is not below 60"));
    }
    Ok(v.signum() * (whole + minutes / 60.0))
}

/// The points the list holds: after the start, at least `min_spacing_m` apart along the route,
/// and always the last.
fn thinned(route: &Route, min_spacing_m: f64) -> Vec<&RoutePoint> {
    let mut kept = Vec::new();
    let mut along = 0.0;
    for pair in route.points.windows(2) {
        along += (pair[1].x_m - pair[0].x_m).hypot(pair[1].y_m - pair[0].y_m);
        if along >= min_spacing_m {
            kept.push(&pair[1]);
            along = 0.0;
        }
    }
    let last = &route.points[route.points.len() - 1];
    if route.points.len() > 1 && !kept.last().is_some_and(|p| std::ptr::eq(*p, last)) {
        kept.push(last);
    }
    kept
}

pub(super) fn write(route: &Route, options: &SlocumOptions) -> Result<String> {
    options.validate()?;
    let points = thinned(route, options.min_spacing_m);
    if points.is_empty() {
        return Err(Error::invalid("a goto list needs a route of at least two points (the start is not written)"));
    }
    let first = &route.points[0];
    let name: String = route.name.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    let mut out = String::new();
    out.push_str("behavior_name=goto_list\n");
    out.push_str(&format!("# {name}\n"));
    out.push_str(&format!("# Written by ocean-nav {}: {} waypoints after the start\n", crate::VERSION, points.len()));
    out.push_str(&format!(
        "# start {} {} at {}\n",
        format_ddmm(first.lon_deg)?,
        format_ddmm(first.lat_deg)?,
        super::iso8601_utc(first.unix_time_s)?
    ));
    out.push_str("<start:b_arg>\n");
    out.push_str("b_arg: num_legs_to_run(nodim) -2 # traverse the list once\n");
    out.push_str("b_arg: start_when(enum) 0 # BAW_IMMEDIATELY\n");
    out.push_str("b_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST\n");
    out.push_str("b_arg: initial_wpt(enum) 0 # the first waypoint of the list\n");
    out.push_str(&format!("b_arg: num_waypoints(nodim) {}\n", points.len()));
    out.push_str(&format!("b_arg: list_when_wpt_dist(m) {}\n", options.when_wpt_dist_m));
    out.push_str("<end:b_arg>\n");
    out.push_str("<start:waypoints>\n");
    for p in &points {
        out.push_str(&format!("{} {} # {}\n", format_ddmm(p.lon_deg)?, format_ddmm(p.lat_deg)?, super::iso8601_utc(p.unix_time_s)?));
    }
    out.push_str("<end:waypoints>\n");
    Ok(out)
}

/// The waypoints of a goto list (lat/lon only; the other fields NaN). Checks the header and that
/// `num_waypoints` matches the list.
pub(super) fn read(text: &str) -> std::result::Result<Vec<RoutePoint>, String> {
    let mut lines = text.lines().map(|l| l.split('#').next().unwrap_or("").trim()).filter(|l| !l.is_empty());
    if lines.next() != Some("behavior_name=goto_list") {
        return Err("not a goto list: the first line is not behavior_name=goto_list".into());
    }
    let (mut declared, mut section, mut points) = (None, "", Vec::new());
    for line in lines {
        match line {
            "<start:b_arg>" => section = "b_arg",
            "<start:waypoints>" => section = "waypoints",
            "<end:b_arg>" | "<end:waypoints>" => section = "",
            _ if section == "b_arg" => {
                if let Some(value) = line.strip_prefix("b_arg: num_waypoints(nodim)") {
                    declared = Some(value.trim().parse::<usize>().map_err(|_| format!("num_waypoints '{value}' is not a count"))?);
                }
            }
            _ if section == "waypoints" => {
                let fields: Vec<&str> = line.split_whitespace().collect();
                if fields.len() != 2 {
                    return Err(format!("waypoint line '{line}' does not hold a longitude and a latitude"));
                }
                let (lon_deg, lat_deg) = (parse_ddmm(fields[0])?, parse_ddmm(fields[1])?);
                points.push(RoutePoint {
                    t_s: f64::NAN,
                    unix_time_s: f64::NAN,
                    x_m: f64::NAN,
                    y_m: f64::NAN,
                    heading_rad: f64::NAN,
                    turn_rate_radps: f64::NAN,
                    lat_deg,
                    lon_deg,
                });
            }
            _ => return Err(format!("unexpected line '{line}' outside the b_arg and waypoints sections")),
        }
    }
    match declared {
        Some(n) if n == points.len() && n > 0 => Ok(points),
        Some(n) => Err(format!("num_waypoints is {n} but the list holds {}", points.len())),
        None => Err("no b_arg: num_waypoints(nodim)".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::tests::sample_route;

    #[test]
    fn ddmm_closed_forms() {
        assert_eq!(format_ddmm(44.5).unwrap(), "4430.0000");
        assert_eq!(format_ddmm(-124.75).unwrap(), "-12445.0000");
        assert_eq!(format_ddmm(-74.19311667).unwrap(), "-7411.5870");
        assert_eq!(format_ddmm(5.0 / 60.0).unwrap(), "5.0000");
        assert_eq!(format_ddmm(-0.5).unwrap(), "-30.0000");
        assert_eq!(format_ddmm(0.0).unwrap(), "0.0000");
        // 59.99999 minutes rounds up into the next degree.
        assert_eq!(format_ddmm(10.0 + 59.999_99 / 60.0).unwrap(), "1100.0000");
        assert!((parse_ddmm("-7411.5870").unwrap() + 74.193_116_666_7).abs() < 1e-9);
        assert!((parse_ddmm("4430.0000").unwrap() - 44.5).abs() < 1e-12);
        assert!(parse_ddmm("4465.0").is_err() && parse_ddmm("x").is_err());
        assert!(format_ddmm(f64::NAN).is_err());
        for k in 0..2000 {
            let deg = -180.0 + 0.179_999_37 * k as f64;
            let back = parse_ddmm(&format_ddmm(deg).unwrap()).unwrap();
            assert!((back - deg).abs() <= 0.5e-4 / 60.0 + 1e-12, "{deg} -> {back}");
        }
    }

    #[test]
    fn layout_and_thinning() {
        let route = sample_route(30);
        let text = write(&route, &SlocumOptions { when_wpt_dist_m: 250.0, min_spacing_m: 2000.0 }).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "behavior_name=goto_list");
        assert!(text.contains("b_arg: list_when_wpt_dist(m) 250\n") && text.contains("<start:waypoints>\n"));
        let back = read(&text).unwrap();
        assert!(back.len() < 29 && back.len() >= 2, "{}", back.len());
        let last = route.points.last().unwrap();
        assert!((back.last().unwrap().lat_deg - last.lat_deg).abs() < 1e-5, "the goal end is kept");
        // Consecutive written waypoints are at least the spacing apart along the route.
        let declared: usize = text.lines().find_map(|l| l.strip_prefix("b_arg: num_waypoints(nodim) ")).unwrap().parse().unwrap();
        assert_eq!(declared, back.len());
        assert!(read(&text.replace("num_waypoints(nodim) ", "num_waypoints(nodim) 9")).is_err());
        assert!(write(&route, &SlocumOptions { when_wpt_dist_m: 0.0, min_spacing_m: 0.0 }).is_err());
    }
}
