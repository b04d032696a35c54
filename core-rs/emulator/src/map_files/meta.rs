//! The map_server YAML: which image, its scale, where its lower-left pixel lies, and how to read its
//! shades (`negate`, `occupied_thresh`, `free_thresh`, `mode`). Parsed with yaml-rust2, checked
//! field by field.

use serde_json::Value;
use yaml_rust2::{Yaml, YamlLoader};

use super::MapFileError;
use crate::physical::MM_PER_PX_RANGE;

/// How the image's shades become cells (map_server's `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMode {
    /// Occupied, free or unknown (the default).
    Trinary,
    /// Between the thresholds a probability; a floor plan has no use for one, so it counts as unknown.
    Scale,
}

/// The YAML's fields. `origin` is (x m, y m, yaw rad) of the lower-left pixel's lower-left corner in
/// map_server's y-up world.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMeta {
    pub image: String,
    pub resolution_m: f64,
    pub origin: [f64; 3],
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    pub mode: MapMode,
}

/// The thresholds map_saver writes: with unknown = 205, (255 − 205) / 255 = 0.19608 > 0.196, so the
/// unknown grey reads back as unknown, not free.
pub const OCCUPIED_THRESH: f64 = 0.65;
pub const FREE_THRESH: f64 = 0.196;

/// The YAML document as JSON (what the page's YAML reader hands over too), so one checker serves both.
fn yaml_to_json(y: &Yaml) -> Value {
    match y {
        Yaml::Real(_) => y.as_f64().and_then(serde_json::Number::from_f64).map(Value::Number).unwrap_or_else(|| Value::String(format!("{y:?}"))),
        Yaml::Integer(i) => Value::from(*i),
        Yaml::String(s) => Value::String(s.clone()),
        Yaml::Boolean(b) => Value::Bool(*b),
        Yaml::Array(a) => Value::Array(a.iter().map(yaml_to_json).collect()),
        Yaml::Hash(h) => Value::Object(
            h.iter()
                .map(|(k, v)| {
                    let key = match k {
                        Yaml::String(s) => s.clone(),
                        Yaml::Integer(i) => i.to_string(),
                        other => format!("{other:?}"),
                    };
                    (key, yaml_to_json(v))
                })
                .collect(),
        ),
        _ => Value::Null,
    }
}

fn number(doc: &Value, key: &'static str, allowed: &'static str) -> Result<f64, MapFileError> {
    match doc.get(key) {
        None => Err(MapFileError::MissingKey { key, allowed }),
        Some(Value::Number(n)) => n.as_f64().ok_or_else(|| bad(key, &doc[key], allowed)),
        Some(other) => Err(bad(key, other, allowed)),
    }
}

fn shown(y: &Value) -> String {
    match y {
        Value::String(s) => format!("{s:?}"),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Null => "empty".into(),
        Value::Array(a) => format!("a list of {} items", a.len()),
        Value::Object(_) => "a mapping".into(),
    }
}

fn bad(key: &'static str, y: &Value, allowed: &str) -> MapFileError {
    MapFileError::BadValue { key, value: shown(y), allowed: allowed.to_string() }
}

impl MapMeta {
    /// The metadata map_saver would write for `image` at `resolution_m` with this origin.
    pub fn new(image: &str, resolution_m: f64, origin: [f64; 3]) -> MapMeta {
        MapMeta { image: image.to_string(), resolution_m, origin, negate: false, occupied_thresh: OCCUPIED_THRESH, free_thresh: FREE_THRESH, mode: MapMode::Trinary }
    }

    /// Reads map_server YAML text.
    pub fn parse(text: &str) -> Result<MapMeta, MapFileError> {
        let docs = YamlLoader::load_from_str(text).map_err(|e| MapFileError::Yaml(e.to_string()))?;
        let doc = docs.into_iter().next().ok_or_else(|| MapFileError::Yaml("the file is empty".into()))?;
        MapMeta::from_json(&yaml_to_json(&doc))
    }

    /// Checks the YAML's document given as JSON (the page parses the YAML itself), field by field.
    pub fn from_json(doc: &Value) -> Result<MapMeta, MapFileError> {
        if !doc.is_object() {
            return Err(MapFileError::Yaml(format!("the document is {}, not a mapping of keys (image, resolution, origin, …)", shown(doc))));
        }
        let image = match doc.get("image") {
            None => return Err(MapFileError::MissingKey { key: "image", allowed: "the image's file name" }),
            Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(other) => return Err(bad("image", other, "the image's file name")),
        };
        let resolution_m = number(&doc, "resolution", "metres per pixel, a number > 0")?;
        let (lo, hi) = (MM_PER_PX_RANGE.0 / 1000.0, MM_PER_PX_RANGE.1 / 1000.0);
        if !resolution_m.is_finite() || !(lo..=hi).contains(&resolution_m) {
            return Err(MapFileError::BadValue { key: "resolution", value: resolution_m.to_string(), allowed: format!("metres per pixel in {lo}…{hi}") });
        }
        let origin = match doc.get("origin") {
            None => return Err(MapFileError::MissingKey { key: "origin", allowed: "[x, y, yaw] of the lower-left pixel, m and rad" }),
            Some(Value::Array(a)) if a.len() == 3 => {
                let mut o = [0.0; 3];
                for (k, y) in a.iter().enumerate() {
                    o[k] = y.as_f64().unwrap_or(f64::NAN);
                    if !o[k].is_finite() {
                        return Err(bad("origin", &doc["origin"], "[x, y, yaw]: three finite numbers (m, m, rad)"));
                    }
                }
                o
            }
            Some(other) => return Err(bad("origin", other, "[x, y, yaw]: three finite numbers (m, m, rad)")),
        };
        let negate = match doc.get("negate") {
            None => return Err(MapFileError::MissingKey { key: "negate", allowed: "0 or 1" }),
            Some(Value::Bool(b)) => *b,
            Some(Value::Number(n)) if n.as_f64() == Some(0.0) => false,
            Some(Value::Number(n)) if n.as_f64() == Some(1.0) => true,
            Some(other) => return Err(bad("negate", other, "0 or 1 (or false / true)")),
        };
        let occupied_thresh = number(&doc, "occupied_thresh", "a number in 0…1")?;
        let free_thresh = number(&doc, "free_thresh", "a number in 0…1")?;
        for (key, v) in [("occupied_thresh", occupied_thresh), ("free_thresh", free_thresh)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(MapFileError::BadValue { key, value: v.to_string(), allowed: "a number in 0…1".into() });
            }
        }
        if occupied_thresh <= free_thresh {
            return Err(MapFileError::BadValue {
                key: "occupied_thresh",
                value: occupied_thresh.to_string(),
                allowed: format!("a number above free_thresh ({free_thresh})"),
            });
        }
        let mode = match doc.get("mode") {
            None => MapMode::Trinary,
            Some(Value::String(s)) if s == "trinary" => MapMode::Trinary,
            Some(Value::String(s)) if s == "scale" => MapMode::Scale,
            Some(other) => return Err(bad("mode", other, "trinary or scale (raw holds no occupancy for a floor plan)")),
        };
        Ok(MapMeta { image, resolution_m, origin, negate, occupied_thresh, free_thresh, mode })
    }

    /// The YAML text, in map_saver's layout.
    pub fn to_yaml(&self) -> String {
        let mode = match self.mode {
            MapMode::Trinary => "trinary",
            MapMode::Scale => "scale",
        };
        // `{:?}` on f64 keeps a decimal point and round-trips exactly.
        format!(
            "image: {}\nmode: {mode}\nresolution: {:?}\norigin: [{:?}, {:?}, {:?}]\nnegate: {}\noccupied_thresh: {:?}\nfree_thresh: {:?}\n",
            yaml_string(&self.image),
            self.resolution_m,
            self.origin[0],
            self.origin[1],
            self.origin[2],
            u8::from(self.negate),
            self.occupied_thresh,
            self.free_thresh
        )
    }
}

/// A plain scalar when safe, otherwise double-quoted.
fn yaml_string(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "._-/".contains(c)) {
        s.to_string()
    } else {
        format!("{s:?}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const TURTLEBOT: &str = "image: map.pgm\nresolution: 0.050000\norigin: [-1.470000, -1.760000, 0.000000]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n";

    #[test]
    fn reads_map_saver_output() {
        let m = MapMeta::parse(TURTLEBOT).unwrap();
        assert_eq!(m, MapMeta { origin: [-1.47, -1.76, 0.0], ..MapMeta::new("map.pgm", 0.05, [0.0; 3]) });
        let m = MapMeta::parse("image: \"my map.png\"\nmode: scale\nresolution: 1\norigin: [0, 2, 0.5]\nnegate: true\noccupied_thresh: 0.9\nfree_thresh: 0.1 # comment\n").unwrap();
        assert_eq!((m.image.as_str(), m.resolution_m, m.origin, m.negate, m.mode), ("my map.png", 1.0, [0.0, 2.0, 0.5], true, MapMode::Scale));
    }

    #[test]
    fn every_bad_field_is_named_with_what_is_allowed() {
        let with = |k: &str, v: &str| {
            TURTLEBOT.lines().map(|l| if l.starts_with(&format!("{k}:")) { format!("{k}: {v}") } else { l.to_string() }).collect::<Vec<_>>().join("\n")
        };
        let without = |k: &str| TURTLEBOT.lines().filter(|l| !l.starts_with(&format!("{k}:"))).collect::<Vec<_>>().join("\n");
        let cases = [
            (with("resolution", "0"), "`resolution` is 0; allowed: metres per pixel in 0.0001…1"),
            (with("resolution", "-0.05"), "`resolution` is -0.05"),
            (with("resolution", "fast"), "`resolution` is \"fast\"; allowed: metres per pixel, a number > 0"),
            (with("free_thresh", "-0.1"), "`free_thresh` is -0.1; allowed: a number in 0…1"),
            (with("occupied_thresh", "1.5"), "`occupied_thresh` is 1.5; allowed: a number in 0…1"),
            (with("occupied_thresh", "0.1"), "`occupied_thresh` is 0.1; allowed: a number above free_thresh (0.196)"),
            (with("negate", "2"), "`negate` is 2; allowed: 0 or 1"),
            (with("origin", "[1, 2]"), "`origin` is a list of 2 items"),
            (with("origin", "[1, a, 0]"), "`origin` is a list of 3 items; allowed: [x, y, yaw]"),
            (with("mode", "raw"), "`mode` is \"raw\""),
            (without("image"), "has no `image`"),
            (without("resolution"), "has no `resolution`"),
            (without("negate"), "has no `negate`"),
            (without("free_thresh"), "has no `free_thresh`"),
            ("just text".to_string(), "not a mapping"),
            ("".to_string(), "the file is empty"),
            ("image: [unclosed".to_string(), "cannot be read"),
        ];
        for (text, needle) in cases {
            let text = if needle.contains("`mode`") { format!("{text}\nmode: raw") } else { text };
            let e = MapMeta::parse(&text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }

    proptest! {
        #[test]
        fn yaml_round_trips(res in 0.001f64..1.0, x in -1e4f64..1e4, y in -1e4f64..1e4, yaw in -3.2f64..3.2, negate in any::<bool>(),
                            free in 0.0f64..0.5, gap in 0.01f64..0.5, name in "[a-z0-9_ .-]{1,12}") {
            let m = MapMeta { image: format!("{name}.pgm"), resolution_m: res, origin: [x, y, yaw], negate, occupied_thresh: free + gap, free_thresh: free, mode: MapMode::Trinary };
            prop_assert_eq!(MapMeta::parse(&m.to_yaml()).unwrap(), m);
        }

        #[test]
        fn garbage_never_panics(text in "\\PC{0,200}") {
            let _ = MapMeta::parse(&text);
        }
    }
}
