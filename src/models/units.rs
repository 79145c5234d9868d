//! The SI units the models of this project use, for `<UnitDefinitions>`.

use fmi_exporter::{BaseUnit, DisplayUnit, Unit};

const DEGREES_PER_RADIAN: f64 = 180.0 / std::f64::consts::PI;

const fn base(kg: i32, m: i32, s: i32, rad: i32) -> BaseUnit {
    BaseUnit { kg, m, s, rad, ..BaseUnit::NONE }
}

/// Every unit a model of this project may use (each model's spec carries
/// this table). A variable naming a unit not listed here is refused by
/// `ModelSpec::check_declaration`.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "rad",
        base: base(0, 0, 0, 1),
        display_units: &[DisplayUnit { name: "deg", factor: DEGREES_PER_RADIAN }],
    },
    Unit {
        name: "rad/s",
        base: base(0, 0, -1, 1),
        display_units: &[DisplayUnit { name: "deg/s", factor: DEGREES_PER_RADIAN }],
    },
    Unit { name: "rad/s2", base: base(0, 0, -2, 1), display_units: &[] },
    Unit { name: "rad/s3", base: base(0, 0, -3, 1), display_units: &[] },
    Unit { name: "rad/s4", base: base(0, 0, -4, 1), display_units: &[] },
    Unit { name: "1/s", base: base(0, 0, -1, 0), display_units: &[] },
    Unit { name: "1/s2", base: base(0, 0, -2, 0), display_units: &[] },
    Unit { name: "1/s3", base: base(0, 0, -3, 0), display_units: &[] },
    Unit { name: "s", base: base(0, 0, 1, 0), display_units: &[DisplayUnit { name: "ms", factor: 1000.0 }] },
    Unit { name: "kg", base: base(1, 0, 0, 0), display_units: &[] },
    Unit { name: "m", base: base(0, 1, 0, 0), display_units: &[] },
    Unit { name: "m/s2", base: base(0, 1, -2, 0), display_units: &[] },
    Unit { name: "kg.m2", base: base(1, 2, 0, 0), display_units: &[] },
    Unit { name: "N.m", base: base(1, 2, -2, 0), display_units: &[] },
    Unit { name: "N.m/rad", base: base(1, 2, -2, -1), display_units: &[] },
    Unit { name: "N.m.s/rad", base: base(1, 2, -1, -1), display_units: &[] },
];
