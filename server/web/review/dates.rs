//! Dates and times as the review pages write and read them: UTC, `YYYY-MM-DD` for a day and
//! `YYYY-MM-DD HH:MM:SS` for a moment; stored times are ms since the Unix epoch. Plain
//! calendar arithmetic (Howard Hinnant's days-from-civil), no time zone database.

const DAY_MS: i64 = 86_400_000;

/// The first ms of a `YYYY-MM-DD` day (UTC); `None` if it is not a real date.
pub(crate) fn parse_day(text: &str) -> Option<i64> {
    let mut parts = text.trim().splitn(3, '-');
    let year: i64 = parts.next()?.parse().ok()?;
    let month: u32 = parts.next()?.parse().ok()?;
    let day: u32 = parts.next()?.parse().ok()?;
    if !(1..=9999).contains(&year) || !(1..=12).contains(&month) || day < 1 {
        return None;
    }
    if day > days_in_month(year, month) {
        return None;
    }
    Some(days_from_civil(year, month, day) * DAY_MS)
}

/// The `YYYY-MM-DD` of a moment.
pub(crate) fn day(ms: i64) -> String {
    let (y, m, d) = civil_from_days(ms.div_euclid(DAY_MS));
    format!("{y:04}-{m:02}-{d:02}")
}

/// The `YYYY-MM-DD HH:MM:SS` of a moment.
pub(crate) fn moment(ms: i64) -> String {
    let secs = ms.rem_euclid(DAY_MS) / 1000;
    format!(
        "{} {:02}:{:02}:{:02}",
        day(ms),
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

pub(crate) const fn day_ms() -> i64 {
    DAY_MS
}

fn days_in_month(year: i64, month: u32) -> u32 {
    match month {
        2 if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn days_read_back_as_written() {
        let ms = parse_day("2026-12-13").unwrap();
        assert_eq!(ms, 1_797_120_000_000);
        assert_eq!(day(ms), "2026-12-13");
        assert_eq!(moment(ms + 3_723_000), "2026-12-13 01:02:03");
        assert_eq!(day(parse_day("2024-02-29").unwrap()), "2024-02-29");
    }

    #[test]
    fn impossible_dates_are_refused() {
        for bad in ["2026-02-30", "2026-13-01", "yesterday", "2026-1", ""] {
            assert_eq!(parse_day(bad), None, "{bad}");
        }
    }
}
