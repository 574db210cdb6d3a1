//! The plant's clock (docs/floor.md): its time zone and its shift hours. Every page writes
//! times in the plant's zone (`YYYY-MM-DD HH:MM:SS` for a moment, `YYYY-MM-DD` for a day)
//! and reads a day as the plant's; stored times stay ms since 1970 UTC. A shift may cross
//! midnight (22:00-06:00): it belongs to the day it starts on.

use jiff::civil::{Date, Time};
use jiff::tz::TimeZone;
use jiff::{Timestamp, Zoned};

/// One shift's hours, by name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Shift {
    pub name: String,
    pub start: Time,
    pub end: Time,
}

impl Shift {
    /// Ends the next day (22:00-06:00), or at midnight (18:00-00:00).
    fn crosses_midnight(&self) -> bool {
        self.end <= self.start
    }

    /// `HH:MM-HH:MM`.
    pub fn hours(&self) -> String {
        format!(
            "{}-{}",
            self.start.strftime("%H:%M"),
            self.end.strftime("%H:%M")
        )
    }
}

/// A shift on a day: what `/shifts` shows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShiftOn {
    pub day: Date,
    /// Its place in the plant's shift hours.
    pub index: usize,
    /// ms, `[from, until)`.
    pub from: i64,
    pub until: i64,
}

#[derive(Debug, Clone)]
pub struct PlantClock {
    zone: TimeZone,
    shifts: Vec<Shift>,
}

impl Default for PlantClock {
    /// The server's own time zone and three shifts of eight hours from 06:00.
    fn default() -> PlantClock {
        PlantClock {
            zone: TimeZone::system(),
            shifts: parse_shifts("early=06:00-14:00, late=14:00-22:00, night=22:00-06:00")
                .unwrap_or_default(),
        }
    }
}

impl PlantClock {
    pub fn zone(&self) -> &TimeZone {
        &self.zone
    }

    /// The zone's name as pages write it next to times (`Europe/Berlin`, `UTC`).
    pub fn zone_name(&self) -> &str {
        self.zone.iana_name().unwrap_or("UTC")
    }

    /// The zone called `name`; empty: the server's own.
    pub fn set_zone(&mut self, name: &str) -> Result<(), String> {
        if name.is_empty() {
            self.zone = TimeZone::system();
            return Ok(());
        }
        self.zone = TimeZone::get(name).map_err(|_| {
            format!("'{name}' is not a time zone (an IANA name such as Europe/Berlin or UTC)")
        })?;
        Ok(())
    }

    pub fn shifts(&self) -> &[Shift] {
        &self.shifts
    }

    pub fn set_shifts(&mut self, text: &str) -> Result<(), String> {
        self.shifts = parse_shifts(text)?;
        Ok(())
    }

    fn zoned(&self, ms: i64) -> Zoned {
        Timestamp::from_millisecond(ms)
            .unwrap_or(Timestamp::UNIX_EPOCH)
            .to_zoned(self.zone.clone())
    }

    /// The plant's `YYYY-MM-DD` of a moment.
    pub fn day(&self, ms: i64) -> String {
        self.zoned(ms).strftime("%Y-%m-%d").to_string()
    }

    /// The plant's `YYYY-MM-DD HH:MM:SS ZONE` of a moment, the zone's abbreviation last
    /// (`CET`, `EDT`, `UTC`), so a time read off a page or an export says its zone.
    pub fn moment(&self, ms: i64) -> String {
        self.zoned(ms).strftime("%Y-%m-%d %H:%M:%S %Z").to_string()
    }

    /// The plant's `HH:MM` of a moment.
    pub fn clock_time(&self, ms: i64) -> String {
        self.zoned(ms).strftime("%H:%M").to_string()
    }

    /// The date of a moment in the plant.
    pub fn date_of(&self, ms: i64) -> Date {
        self.zoned(ms).date()
    }

    /// `[from, until)` in ms of a plant's `YYYY-MM-DD` day (23 or 25 hours when the clocks
    /// change); `None` if it is not a real date.
    pub fn parse_day(&self, text: &str) -> Option<(i64, i64)> {
        let day: Date = text.trim().parse().ok()?;
        Some((
            self.at(day, Time::midnight())?,
            self.at(day.tomorrow().ok()?, Time::midnight())?,
        ))
    }

    /// The first ms of `time` on `day` in the plant (a time the clocks skip counts as the
    /// moment after the gap).
    fn at(&self, day: Date, time: Time) -> Option<i64> {
        let zoned = day.to_datetime(time).to_zoned(self.zone.clone()).ok()?;
        Some(zoned.timestamp().as_millisecond())
    }

    /// Shift `index` of `day`; `None` past the shifts or the calendar.
    pub fn shift_on(&self, day: Date, index: usize) -> Option<ShiftOn> {
        let shift = self.shifts.get(index)?;
        let end_day = if shift.crosses_midnight() {
            day.tomorrow().ok()?
        } else {
            day
        };
        Some(ShiftOn {
            day,
            index,
            from: self.at(day, shift.start)?,
            until: self.at(end_day, shift.end)?,
        })
    }

    /// The shift a moment falls in (a night shift's early hours belong to the day before);
    /// `None` when the shift hours leave it out.
    pub fn shift_at(&self, ms: i64) -> Option<ShiftOn> {
        let today = self.date_of(ms);
        [today.yesterday().ok(), Some(today)]
            .into_iter()
            .flatten()
            .flat_map(|day| (0..self.shifts.len()).filter_map(move |i| self.shift_on(day, i)))
            .find(|s| s.from <= ms && ms < s.until)
    }

    /// The shift before or after `shift` in the plant's order (yesterday's last, tomorrow's
    /// first).
    pub fn neighbour(&self, shift: &ShiftOn, later: bool) -> Option<ShiftOn> {
        let n = self.shifts.len();
        match (later, shift.index) {
            (true, i) if i + 1 < n => self.shift_on(shift.day, i + 1),
            (true, _) => self.shift_on(shift.day.tomorrow().ok()?, 0),
            (false, 0) => self.shift_on(shift.day.yesterday().ok()?, n.checked_sub(1)?),
            (false, i) => self.shift_on(shift.day, i - 1),
        }
    }
}

/// `name=HH:MM-HH:MM, ...` (names optional: shift 1, 2, ...), in the order of the day.
/// Each problem names the shift it is in.
pub fn parse_shifts(text: &str) -> Result<Vec<Shift>, String> {
    let mut shifts = Vec::new();
    for (i, part) in text.split(',').map(str::trim).enumerate() {
        let (name, hours) = match part.split_once('=') {
            Some((name, hours)) => (name.trim().to_string(), hours.trim()),
            None => (format!("shift {}", i + 1), part),
        };
        let problem = |what: &str| format!("shift '{part}': {what}");
        if name.is_empty() || name.len() > 32 || name.chars().any(char::is_control) {
            return Err(problem("a name of 1 to 32 printable characters"));
        }
        let (start, end) = hours
            .split_once('-')
            .ok_or_else(|| problem("hours are written HH:MM-HH:MM"))?;
        let time = |t: &str| {
            Time::strptime("%H:%M", t.trim())
                .map_err(|_| problem(&format!("'{}' is not a time HH:MM", t.trim())))
        };
        let shift = Shift {
            name,
            start: time(start)?,
            end: time(end)?,
        };
        if shift.start == shift.end {
            return Err(problem("a shift ends after it starts"));
        }
        shifts.push(shift);
    }
    if shifts.len() > 8 {
        return Err("at most 8 shifts a day".into());
    }
    Ok(shifts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock(zone: &str) -> PlantClock {
        let mut clock = PlantClock::default();
        clock.set_zone(zone).unwrap();
        clock
    }

    #[test]
    fn moments_are_written_in_the_plant_zone() {
        // 2026-12-13 00:00:00 UTC.
        let ms = 1_797_120_000_000;
        assert_eq!(clock("UTC").moment(ms), "2026-12-13 00:00:00 UTC");
        assert_eq!(
            clock("America/New_York").moment(ms),
            "2026-12-12 19:00:00 EST"
        );
        assert_eq!(clock("Asia/Tokyo").day(ms), "2026-12-13");
        let (from, until) = clock("Europe/Berlin").parse_day("2026-12-13").unwrap();
        assert_eq!((ms - from, until - from), (3_600_000, 86_400_000));
        // The day the clocks go forward has 23 hours.
        let (from, until) = clock("Europe/Berlin").parse_day("2026-03-29").unwrap();
        assert_eq!(until - from, 23 * 3_600_000);
        assert_eq!(clock("UTC").parse_day("2026-02-30"), None);
    }

    #[test]
    fn a_night_shift_belongs_to_the_day_it_starts() {
        let berlin = clock("Europe/Berlin");
        // 2026-12-14 03:00 in Berlin is 02:00 UTC: the night shift of the 13th.
        let ms = 1_797_120_000_000 + 26 * 3_600_000;
        let shift = berlin.shift_at(ms).unwrap();
        assert_eq!(
            (shift.day.to_string(), shift.index),
            ("2026-12-13".into(), 2)
        );
        assert_eq!(berlin.moment(shift.from), "2026-12-13 22:00:00 CET");
        assert_eq!(berlin.moment(shift.until), "2026-12-14 06:00:00 CET");
        let next = berlin.neighbour(&shift, true).unwrap();
        assert_eq!((next.day.to_string(), next.index), ("2026-12-14".into(), 0));
        let back = berlin.neighbour(&next, false).unwrap();
        assert_eq!(back, shift);
    }

    #[test]
    fn shift_hours_are_checked_by_shift() {
        let shifts = parse_shifts("06:00-18:00, night=18:00-06:00").unwrap();
        assert_eq!(shifts[0].name, "shift 1");
        assert_eq!(shifts[1].hours(), "18:00-06:00");
        assert!(
            parse_shifts("a=6-14")
                .unwrap_err()
                .contains("'6' is not a time")
        );
        assert!(parse_shifts("a=06:00").unwrap_err().contains("HH:MM-HH:MM"));
        assert!(
            parse_shifts("a=06:00-06:00")
                .unwrap_err()
                .contains("ends after")
        );
        // Hours the shifts leave out are in no shift.
        let mut clock = clock("UTC");
        clock.set_shifts("day=08:00-16:00").unwrap();
        assert_eq!(clock.shift_at(1_797_120_000_000), None);
    }
}
