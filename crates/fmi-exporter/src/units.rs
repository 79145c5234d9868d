//! Unit definitions for `<UnitDefinitions>`: each unit's exponents of the
//! base units, and the display units offered for it. Each model's spec
//! carries the table of the units its variables may name.

/// Exponents of the SI base units (and rad) that make up a unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    /// Ampere.
    pub a: i32,
    /// Kelvin.
    pub k: i32,
    pub mol: i32,
    /// Candela.
    pub cd: i32,
    pub rad: i32,
}

impl BaseUnit {
    /// A dimensionless unit; set the exponents that differ with `..BaseUnit::NONE`.
    pub const NONE: BaseUnit = BaseUnit { kg: 0, m: 0, s: 0, a: 0, k: 0, mol: 0, cd: 0, rad: 0 };

    /// The exponents with their attribute names, in the order of the FMI schema.
    pub fn exponents(&self) -> [(&'static str, i32); 8] {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
    }
}

/// A display unit: value_in_display_unit = factor * value + offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub base: BaseUnit,
    pub display_units: &'static [DisplayUnit],
}

/// The unit named `name` in `table`.
pub fn find<'a>(table: &'a [Unit], name: &str) -> Option<&'a Unit> {
    table.iter().find(|u| u.name == name)
}
