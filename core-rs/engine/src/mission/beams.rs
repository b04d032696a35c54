//! The Home Base's IR signals as the robot's IR receivers report them: the omnidirectional one in
//! packet 17 on both models, and on the Create 2 also the left and right ones (52, 53). Each is a code
//! whose low bits say which of the red buoy, green buoy and force field it receives — 240–254 for the
//! Create's base, 160–173 for the Roomba 600's; the model's `HomeBaseCodes` (emss-oi's model table)
//! is the one place that says which, and this module only decodes with it.
//! Seen from the base looking out, the red buoy covers the base's left, the green buoy its right,
//! both overlap in a narrow strip on the centre line, and the force field is short-range.

use crate::sensing::TaskContext;
use emss_oi::{HomeBaseCodes, Model};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Beams {
    pub red: bool,
    pub green: bool,
    pub field: bool,
}

impl Beams {
    /// Decodes the original Create's packet 17; anything that is not a Home Base code (remote
    /// buttons, 255) is no beam.
    pub fn from_ir_byte(code: u8) -> Beams {
        Beams::decode(&Model::Create.spec().home_base, code)
    }

    /// Decodes one receiver's byte with a model's Home Base codes.
    pub fn decode(codes: &HomeBaseCodes, code: u8) -> Beams {
        match codes.beams(code) {
            Some((red, green, field)) => Beams { red, green, field },
            None => Beams::default(),
        }
    }

    /// What the robot's receivers see together (omni, then left and right where it has them).
    pub fn seen(codes: &HomeBaseCodes, bytes: &[u8]) -> Beams {
        bytes.iter().map(|&b| Beams::decode(codes, b)).fold(Beams::default(), |a, b| Beams {
            red: a.red || b.red,
            green: a.green || b.green,
            field: a.field || b.field,
        })
    }

    /// What the robot's receivers see this tick, decoded with its model's codes.
    pub fn of(ctx: &TaskContext) -> Beams {
        match ctx.ir_bytes_side {
            Some((l, r)) => Beams::seen(&ctx.home_base_codes, &[ctx.ir_byte, l, r]),
            None => Beams::decode(&ctx.home_base_codes, ctx.ir_byte),
        }
    }

    pub fn any(self) -> bool {
        self.red || self.green || self.field
    }

    /// Both buoys: on the base's centre line.
    pub fn centred(self) -> bool {
        self.red && self.green
    }

    /// Which side of the centre line, seen from the base: +1 its left (red only), −1 its right
    /// (green only), 0 centred or unknown.
    pub fn side(self) -> i32 {
        match (self.red, self.green) {
            (true, false) => 1,
            (false, true) => -1,
            _ => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_oi_codes_decode_as_the_spec_lists_them() {
        // Create OI, packet 17: 240 reserved, 248 red, 244 green, 242 force field, 252 red + green,
        // 250 red + field, 246 green + field, 254 all three; 255 nothing; 129–143 remote buttons.
        assert_eq!(Beams::from_ir_byte(248), Beams { red: true, green: false, field: false });
        assert_eq!(Beams::from_ir_byte(244), Beams { red: false, green: true, field: false });
        assert_eq!(Beams::from_ir_byte(242), Beams { red: false, green: false, field: true });
        assert_eq!(Beams::from_ir_byte(252), Beams { red: true, green: true, field: false });
        assert_eq!(Beams::from_ir_byte(254), Beams { red: true, green: true, field: true });
        assert_eq!(Beams::from_ir_byte(250).side(), 1);
        assert_eq!(Beams::from_ir_byte(246).side(), -1);
        assert!(Beams::from_ir_byte(252).centred());
        for nothing in [255, 240, 129, 137, 143, 0] {
            assert!(!Beams::from_ir_byte(nothing).any(), "{nothing}");
        }
    }

    #[test]
    fn the_roomba_600_codes_decode_with_the_create_2_table() {
        // Create 2 OI: 160 reserved, 161 force field, 164 green, 165 green + field, 168 red,
        // 169 red + field, 172 red + green, 173 all three.
        let c2 = Model::Create2.spec().home_base;
        assert_eq!(Beams::decode(&c2, 168), Beams { red: true, green: false, field: false });
        assert_eq!(Beams::decode(&c2, 164), Beams { red: false, green: true, field: false });
        assert_eq!(Beams::decode(&c2, 161), Beams { red: false, green: false, field: true });
        assert_eq!(Beams::decode(&c2, 173), Beams { red: true, green: true, field: true });
        assert_eq!(Beams::decode(&c2, 169).side(), 1);
        assert_eq!(Beams::decode(&c2, 165).side(), -1);
        for nothing in [0, 160, 255, 248, 252, 137] {
            assert!(!Beams::decode(&c2, nothing).any(), "{nothing}");
        }
        // Left sees red, right sees green: together centred.
        assert!(Beams::seen(&c2, &[0, 168, 164]).centred());
    }
}
