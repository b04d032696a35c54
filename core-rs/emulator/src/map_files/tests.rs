//! Round trips (export → import) for every format, the frame convention on a hand-made L-shaped map,
//! and bad files of every kind.

use emss_engine::maps::exploration::{Cell, ExplorationMap};
use emss_engine::maps::heat::{HeatChannel, HeatMap};
use proptest::prelude::*;

use super::export::{heat_map_png, robot_map_pgm_yaml, robot_map_png, robot_map_yaml};
use super::floor_plan::{from_files, FloorPlan};
use super::{pgm, MapFileError, MapMeta, Occupancy, OccupancyGrid};
use crate::physical::{Cell as WorldCell, MapError};

/// An L of obstacle cells (100 mm): a vertical bar x 500…600 mm, y −300…500, and a foot to the right
/// at y 400…500, x 600…1100; free space left of the bar; the rest unknown. Nothing about it is symmetric.
fn l_shape() -> ExplorationMap {
    let mut m = ExplorationMap::new(100.0).unwrap();
    for r in -3..5 {
        m.set(5, r, Cell::Obstacle);
        for c in -2..5 {
            m.set(c, r, if c % 2 == 0 { Cell::Open } else { Cell::SeenFree });
        }
    }
    for c in 6..11 {
        m.set(c, 4, Cell::Obstacle);
    }
    m
}

/// map_server's placement of a pixel, written out here from its documentation rather than through
/// `OccupancyGrid`: x = ox + (col + ½)·res, y = oy + (height − row − ½)·res.
fn map_server_xy(meta: &MapMeta, height_px: u32, col: u32, row: u32) -> (f64, f64) {
    (meta.origin[0] + (f64::from(col) + 0.5) * meta.resolution_m, meta.origin[1] + (f64::from(height_px - row) - 0.5) * meta.resolution_m)
}

#[test]
fn the_l_shapes_foot_lands_where_the_robot_saw_it_after_export_and_after_import() {
    let map = l_shape();
    let (pgm_bytes, yaml) = robot_map_pgm_yaml(&map, "l.pgm");
    let meta = MapMeta::parse(&yaml).unwrap();
    let img = pgm::decode(&pgm_bytes).unwrap();
    // Bounds: cols −2…10, rows −3…4 → 13 × 8 px; the foot's right end, our cell (10, 4), is the image's
    // bottom-right pixel.
    assert_eq!((img.width_px, img.height_px), (13, 8));
    assert_eq!(img.samples[(7 * 13 + 12) as usize], 0, "the foot's end is black");
    assert_eq!(img.samples[(7 * 13 + 11) as usize], 0);
    assert_eq!(img.samples[(6 * 13 + 12) as usize], 205, "above the foot is unknown");
    assert_eq!(img.samples[0], 254, "the top-left cell (−2, −3) was driven over");
    // Our cell (10, 4) has its centre at (1050, 450) mm, y down; map_server must put it at (1.05, −0.45) m.
    let (x, y) = map_server_xy(&meta, img.height_px, 12, 7);
    assert!((x - 1.05).abs() < 1e-9 && (y + 0.45).abs() < 1e-9, "({x}, {y})");
    // The bar's top end, our (5, −3) centre (550, −250) mm, is (0.55, +0.25) m: up in the y-up world.
    assert_eq!(img.samples[7], 0);
    let (x, y) = map_server_xy(&meta, img.height_px, 7, 0);
    assert!((x - 0.55).abs() < 1e-9 && (y - 0.25).abs() < 1e-9, "({x}, {y})");
    // Imported as a floor plan, the same world point is a wall pixel: image mm from the top-left.
    let plan = from_files(&yaml, &[("l.pgm", &pgm_bytes)]).unwrap();
    assert_eq!(plan.mm_per_px, 100.0);
    let (ix, iy) = plan.grid.world_m_to_image_mm(1.05, -0.45);
    assert!((ix - 1250.0).abs() < 1e-6 && (iy - 750.0).abs() < 1e-6, "({ix}, {iy})");
    let world = plan.physical_map().unwrap();
    assert_eq!(world.cell_at(ix, iy), WorldCell::Obstacle);
    assert_eq!(world.cell_at(50.0, 50.0), WorldCell::Free, "the top-left was free");
    // Unknown is wall for the emulator (it cannot drive where nobody looked).
    assert_eq!(world.cell_at(1250.0, 650.0), WorldCell::Obstacle);
    // Left of the bar is free floor, right of it above the foot unknown.
    assert_eq!(world.cell_at(650.0, 350.0), WorldCell::Free);
}

fn grid_of(map: &ExplorationMap) -> Vec<Occupancy> {
    OccupancyGrid::from_exploration(map).cells
}

#[test]
fn pgm_yaml_and_png_yaml_round_trip_the_l_shape() {
    let map = l_shape();
    let (pgm_bytes, yaml) = robot_map_pgm_yaml(&map, "l.pgm");
    let plan = from_files(&yaml, &[("other.png", b"x"), ("l.pgm", &pgm_bytes)]).unwrap();
    assert_eq!(plan.grid, OccupancyGrid::from_exploration(&map));
    let png = robot_map_png(&map).unwrap();
    let yaml_png = robot_map_yaml(&map, "l.png");
    let plan2 = from_files(&yaml_png, &[("l.png", &png)]).unwrap();
    assert_eq!(plan2.grid.cells, grid_of(&map));
    assert_eq!(plan2.grid.origin, plan.grid.origin);
    assert_eq!(plan2.rgba, plan.rgba);
}

#[test]
fn a_p2_pgm_a_negated_map_and_an_rgba_png_read_as_map_server_reads_them() {
    // P2, max 15: 0 → occupied, 15 → free, 12 → occ 0.2 → unknown with 0.65 / 0.196.
    let yaml = "image: a.pgm\nresolution: 0.02\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let plan = from_files(yaml, &[("dir/a.pgm", b"P2 3 1 15 0 15 12")]).unwrap();
    assert_eq!(plan.grid.cells, vec![Occupancy::Occupied, Occupancy::Free, Occupancy::Unknown]);
    assert_eq!(plan.mm_per_px, 20.0);
    let neg = yaml.replace("negate: 0", "negate: 1");
    let plan = from_files(&neg, &[("a.pgm", b"P2 3 1 15 0 15 12")]).unwrap();
    assert_eq!(plan.grid.cells, vec![Occupancy::Free, Occupancy::Occupied, Occupancy::Occupied]);
    // RGBA in trinary mode: opacity is averaged in as a fourth channel (nav2 map_io).
    let rgba = [0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 0];
    let png = crate::physical::encode_png_rgba(3, 1, &rgba).unwrap();
    let plan = from_files(&yaml.replace("a.pgm", "a.png"), &[("a.png", &png)]).unwrap();
    // Opaque black: (0+0+0+255)/4 → occ 0.75 occupied; opaque white free; transparent white (765/4)/255 → occ 0.25 unknown.
    assert_eq!(plan.grid.cells, vec![Occupancy::Occupied, Occupancy::Free, Occupancy::Unknown]);
    // In scale mode the opacity stays out of the mean: transparent white is white, free.
    let scale = format!("{}mode: scale\n", yaml.replace("a.pgm", "a.png"));
    let plan = from_files(&scale, &[("a.png", &png)]).unwrap();
    assert_eq!(plan.grid.cells, vec![Occupancy::Occupied, Occupancy::Free, Occupancy::Free]);
}

#[test]
fn bad_files_are_refused_naming_what_is_wrong() {
    let (pgm_bytes, yaml) = robot_map_pgm_yaml(&l_shape(), "l.pgm");
    let e = from_files(&yaml, &[("m.pgm", &pgm_bytes)]).unwrap_err();
    assert_eq!(e, MapFileError::ImageMissing { image: "l.pgm".into(), given: "\"m.pgm\"".into() });
    assert!(e.to_string().contains("names the image \"l.pgm\", which is not among the files given"), "{e}");
    let e = from_files(&yaml, &[]).unwrap_err();
    assert!(e.to_string().contains("(none)"), "{e}");
    let e = from_files(&yaml, &[("l.pgm", &pgm_bytes[..pgm_bytes.len() - 5])]).unwrap_err();
    assert!(matches!(e, MapFileError::PgmTruncated { expected: 104, got: 99 }), "{e}");
    let e = from_files(&yaml, &[("l.pgm", b"GIF89a....")]).unwrap_err();
    assert!(matches!(e, MapFileError::ImageFormat { .. }), "{e}");
    // A PNG whose header claims a huge image is refused before decoding (the map-limits table).
    let mut huge = crate::physical::encode_png_rgba(1, 1, &[0, 0, 0, 0]).unwrap();
    huge[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    let e = from_files(&yaml.replace("l.pgm", "l.png"), &[("l.png", &huge)]).unwrap_err();
    assert!(matches!(e, MapFileError::Map(MapError::HeaderTooLarge { .. })), "{e}");
    let e = from_files(&yaml, &[("l.pgm", b"P5 20000 20000 255 \0")]).unwrap_err();
    assert!(matches!(e, MapFileError::Map(MapError::TooLarge { .. })), "{e}");
    let e = from_files(&yaml.replace("0.1", "0.0"), &[("l.pgm", &pgm_bytes)]).unwrap_err();
    assert!(e.to_string().contains("`resolution` is 0"), "{e}");
    let e = from_files("\u{0}\u{1}binary", &[("l.pgm", &pgm_bytes)]).unwrap_err();
    assert!(matches!(e, MapFileError::Yaml(_)), "{e}");
}

#[test]
fn the_heat_map_png_holds_the_painted_tiles() {
    let mut heat = HeatMap::new(20.0).unwrap();
    assert_eq!(heat_map_png(&heat, [0, 200, 0], [200, 0, 0]).unwrap().1, (0, 0));
    heat.register_heat(HeatChannel::CollisionArea, 100.0, 100.0, 1.0, 40.0).unwrap();
    let (png, origin) = heat_map_png(&heat, [0, 200, 0], [200, 0, 0]).unwrap();
    assert_eq!(origin, (0, 0));
    let dec = png::Decoder::new(std::io::Cursor::new(&png));
    let mut r = dec.read_info().unwrap();
    assert_eq!((r.info().width, r.info().height), (64, 64));
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    r.next_frame(&mut buf).unwrap();
    let i = (5 * 64 + 5) * 4; // the cell holding (100, 100) mm
    assert_eq!(&buf[i..i + 3], &[200, 0, 0]);
    assert!(buf[i + 3] > 0);
    assert_eq!(buf[3], 0, "far from the spot nothing is painted");
}

fn any_map() -> impl Strategy<Value = ExplorationMap> {
    proptest::collection::vec((-40i32..40, -40i32..40, 0u8..4), 1..200).prop_map(|cells| {
        let mut m = ExplorationMap::new(50.0).unwrap();
        for (c, r, v) in cells {
            m.set(c, r, [Cell::Unknown, Cell::Open, Cell::SeenFree, Cell::Obstacle][v as usize]);
        }
        m
    })
}

proptest! {
    #[test]
    fn every_exported_map_imports_to_the_same_grid(map in any_map()) {
        let want = OccupancyGrid::from_exploration(&map);
        let (pgm_bytes, yaml) = robot_map_pgm_yaml(&map, "m.pgm");
        let a: FloorPlan = from_files(&yaml, &[("m.pgm", &pgm_bytes)]).unwrap();
        prop_assert_eq!(&a.grid, &want);
        let png = robot_map_png(&map).unwrap();
        let b = from_files(&robot_map_yaml(&map, "m.png"), &[("m.png", &png)]).unwrap();
        prop_assert_eq!(&b.grid, &want);
    }

    #[test]
    fn garbage_images_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), as_png in any::<bool>()) {
        let yaml = "image: g\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let mut b = if as_png { vec![0x89, b'P', b'N', b'G', 13, 10, 26, 10] } else { b"P5 ".to_vec() };
        b.extend_from_slice(&bytes);
        let _ = from_files(yaml, &[("g", &b)]);
        let _ = from_files(yaml, &[("g", &bytes)]);
    }
}
