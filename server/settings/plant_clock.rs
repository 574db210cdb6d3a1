//! The plant's clock (docs/floor.md): its time zone and its shift hours.

use super::Key;

pub(super) const TIME_ZONE: Key = Key {
    name: "plant.time_zone",
    env: "TANDEM_TIME_ZONE",
    set: |s, v| s.clock.set_zone(v),
};

pub(super) const SHIFTS: Key = Key {
    name: "plant.shifts",
    env: "TANDEM_SHIFTS",
    set: |s, v| s.clock.set_shifts(v),
};
