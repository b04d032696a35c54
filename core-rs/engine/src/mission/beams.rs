//! The Home Base's IR signals as the robot's omnidirectional receiver reports them in packet 17: a
//! code in 240–254 whose low bits say which of the red buoy, green buoy and force field it receives.
//! Seen from the base looking out, the red buoy covers the base's left, the green buoy its right,
//! both overlap in a narrow strip on the centre line, and the force field is short-range.

/// Packet 17's flags of the Home Base codes (Create OI).
const HOME_BASE: u8 = 240;
const FORCE_FIELD: u8 = 2;
const GREEN_BUOY: u8 = 4;
const RED_BUOY: u8 = 8;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Beams {
    pub red: bool,
    pub green: bool,
    pub field: bool,
}

impl Beams {
    /// Decodes packet 17; anything that is not a Home Base code (remote buttons, 255) is no beam.
    pub fn from_ir_byte(code: u8) -> Beams {
        if code == 255 || code & 0xF0 != HOME_BASE || code & 1 != 0 {
            return Beams::default();
        }
        Beams { red: code & RED_BUOY != 0, green: code & GREEN_BUOY != 0, field: code & FORCE_FIELD != 0 }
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
}
