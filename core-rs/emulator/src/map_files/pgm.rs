//! Netpbm greyscale images: P5 (binary, 1 or 2 bytes a sample) and P2 (ASCII) read, P5 written.
//! The header is checked against the map-limits table before any sample is allocated.

use super::MapFileError;
use crate::physical::{check_size, MapError, MAX_FILE_BYTES};

/// A decoded greyscale image: `samples` row-major from the top-left, each 0…=`max_value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pgm {
    pub width_px: u32,
    pub height_px: u32,
    pub max_value: u16,
    pub samples: Vec<u16>,
}

impl Pgm {
    /// The sample at (col, row) as a brightness 0.0 (black) …1.0 (white).
    pub fn shade(&self, col: u32, row: u32) -> f64 {
        f64::from(self.samples[(row as usize) * (self.width_px as usize) + col as usize]) / f64::from(self.max_value)
    }
}

/// True when the bytes start like a PGM (`P5` or `P2`).
pub fn looks_like_pgm(bytes: &[u8]) -> bool {
    bytes.len() >= 2 && bytes[0] == b'P' && (bytes[1] == b'5' || bytes[1] == b'2')
}

/// Reads the next header token, skipping whitespace and `#` comments; returns it and the index after it.
fn token(bytes: &[u8], mut i: usize) -> Option<(&[u8], usize)> {
    loop {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == b'#' {
            while i < bytes.len() && bytes[i] != b'\n' && bytes[i] != b'\r' {
                i += 1;
            }
            continue;
        }
        break;
    }
    let start = i;
    while i < bytes.len() && !bytes[i].is_ascii_whitespace() && bytes[i] != b'#' {
        i += 1;
    }
    (i > start).then(|| (&bytes[start..i], i))
}

fn number(bytes: &[u8], i: usize, what: &str) -> Result<(u64, usize), MapFileError> {
    let (t, next) = token(bytes, i).ok_or_else(|| MapFileError::NotPgm(format!("the header ends before its {what}")))?;
    let text = String::from_utf8_lossy(t);
    let v = text
        .parse::<u64>()
        .map_err(|_| MapFileError::NotPgm(format!("its {what} {text:?} is not a whole number")))?;
    Ok((v, next))
}

/// Decodes a P5 or P2 PGM. Trailing bytes after the first image are ignored (Netpbm allows several).
pub fn decode(bytes: &[u8]) -> Result<Pgm, MapFileError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(MapError::FileTooLarge { bytes: bytes.len() as u64, max_bytes: MAX_FILE_BYTES }.into());
    }
    if !looks_like_pgm(bytes) {
        let magic: String = bytes.iter().take(2).map(|&b| if b.is_ascii_graphic() { b as char } else { '?' }).collect();
        return Err(MapFileError::NotPgm(format!("it starts with {magic:?}; allowed P5 (binary) or P2 (ASCII)")));
    }
    let ascii = bytes[1] == b'2';
    let (w, i) = number(bytes, 2, "width")?;
    let (h, i) = number(bytes, i, "height")?;
    let (max, i) = number(bytes, i, "maximum value")?;
    let (width_px, height_px) = (u32::try_from(w).unwrap_or(u32::MAX), u32::try_from(h).unwrap_or(u32::MAX));
    check_size(width_px, height_px)?;
    if !(1..=65535).contains(&max) {
        return Err(MapFileError::NotPgm(format!("its maximum value {max} is outside 1…65535")));
    }
    let max_value = max as u16;
    let n = u64::from(width_px) * u64::from(height_px);
    let samples = if ascii {
        let mut out = Vec::with_capacity(n as usize);
        let mut at = i;
        while (out.len() as u64) < n {
            let Some((t, next)) = token(bytes, at) else {
                return Err(MapFileError::PgmTruncated { expected: n, got: out.len() as u64 });
            };
            let text = String::from_utf8_lossy(t);
            let v = text.parse::<u32>().ok().filter(|v| *v <= u32::from(max_value)).ok_or_else(|| {
                MapFileError::NotPgm(format!("sample {} is {text:?}; allowed a whole number 0…{max_value}", out.len()))
            })?;
            out.push(v as u16);
            at = next;
        }
        out
    } else {
        // Exactly one whitespace byte separates the maximum value from the raster.
        if i >= bytes.len() || !bytes[i].is_ascii_whitespace() {
            return Err(MapFileError::PgmTruncated { expected: n, got: 0 });
        }
        let raster = &bytes[i + 1..];
        let wide = max_value > 255;
        let per = if wide { 2 } else { 1 };
        let have = raster.len() as u64 / per;
        if have < n {
            return Err(MapFileError::PgmTruncated { expected: n, got: have });
        }
        let raster = &raster[..(n * per) as usize];
        let out: Vec<u16> =
            if wide { raster.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect() } else { raster.iter().map(|&b| u16::from(b)).collect() };
        if let Some((k, v)) = out.iter().enumerate().find(|(_, v)| **v > max_value) {
            return Err(MapFileError::NotPgm(format!("sample {k} is {v}, above the header's maximum value {max_value}")));
        }
        out
    };
    Ok(Pgm { width_px, height_px, max_value, samples })
}

/// A binary (P5) 8-bit PGM of `samples` (row-major from the top-left, `width_px`×`height_px`).
pub fn encode_p5(width_px: u32, height_px: u32, samples: &[u8]) -> Vec<u8> {
    let header = format!("P5\n# emss\n{width_px} {height_px}\n255\n");
    let mut out = Vec::with_capacity(header.len() + samples.len());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(samples);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn reads_a_hand_written_p2_with_comments_and_a_p5_of_two_byte_samples() {
        let p2 = b"P2\n# a comment\n3 2 # trailing\n15\n0 7 15\n15 7 0\n";
        let g = decode(p2).unwrap();
        assert_eq!((g.width_px, g.height_px, g.max_value), (3, 2, 15));
        assert_eq!(g.samples, vec![0, 7, 15, 15, 7, 0]);
        assert_eq!(g.shade(2, 0), 1.0);
        let mut p5 = b"P5 2 1 1000\n".to_vec();
        p5.extend_from_slice(&[0x03, 0xE8, 0x01, 0xF4]);
        let g = decode(&p5).unwrap();
        assert_eq!(g.samples, vec![1000, 500]);
        assert_eq!(g.shade(1, 0), 0.5);
    }

    #[test]
    fn refuses_truncated_huge_and_garbage_files_by_name() {
        let e = decode(b"P5\n4 4\n255\n\x00\x01").unwrap_err();
        assert_eq!(e, MapFileError::PgmTruncated { expected: 16, got: 2 });
        assert!(e.to_string().contains("promises 16 samples, the file holds 2"), "{e}");
        let e = decode(b"P2 2 2 255 1 2 3").unwrap_err();
        assert_eq!(e, MapFileError::PgmTruncated { expected: 4, got: 3 });
        let e = decode(b"P5 100000 100000 255 ").unwrap_err();
        assert!(e.to_string().contains("too large") && e.to_string().contains("16384"), "{e}");
        let e = decode(b"GIF89a").unwrap_err();
        assert!(e.to_string().contains("\"GI\"") && e.to_string().contains("P5"), "{e}");
        let e = decode(b"P5 2 x 255").unwrap_err();
        assert!(e.to_string().contains("height \"x\""), "{e}");
        let e = decode(b"P5 2 2 0 ").unwrap_err();
        assert!(e.to_string().contains("maximum value 0 is outside 1…65535"), "{e}");
        let e = decode(b"P5 0 2 255 ").unwrap_err();
        assert!(e.to_string().contains("at least 1 px"), "{e}");
        let e = decode(b"P2 1 1 9 10").unwrap_err();
        assert!(e.to_string().contains("allowed a whole number 0…9"), "{e}");
    }

    proptest! {
        #[test]
        fn p5_round_trips(w in 1u32..40, h in 1u32..40, seed in any::<u64>()) {
            let samples: Vec<u8> = (0..w * h).map(|i| (seed.wrapping_mul(u64::from(i) + 7) >> 13) as u8).collect();
            let g = decode(&encode_p5(w, h, &samples)).unwrap();
            prop_assert_eq!((g.width_px, g.height_px, g.max_value), (w, h, 255));
            prop_assert_eq!(g.samples, samples.iter().map(|&s| u16::from(s)).collect::<Vec<_>>());
        }

        #[test]
        fn garbage_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..200), p2 in any::<bool>()) {
            let mut b = if p2 { b"P2 ".to_vec() } else { b"P5 ".to_vec() };
            b.extend_from_slice(&bytes);
            let _ = decode(&b);
            let _ = decode(&bytes);
        }
    }
}
