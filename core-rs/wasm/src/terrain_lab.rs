//! Terrain Lab (report 5.4.6, "Terrain Map"): a hand-painted status grid, flooded into a height map,
//! cut at a level, the cut points sorted and thinned into a path. All of it is `discovery`; this file
//! only converts to and from JS.
//!
//! `compute(level)` answers JSON:
//! `{ cols, rows, robot: [c,r], heights: [h…] (row-major, −1 = never reached), status: [0|1|2 …]
//!   (row-major painted state: 0 unknown, 1 discovered, 2 obstacle), max_height (highest height
//!   present, 0 when none), cap (the max-height setting), peak: [c,r] | null, level, cut_points: [[c,r]…]
//!   (cells at exactly `level`, row-major), path: [[c,r]…] (those points sorted nearest-neighbour from the
//!   robot and thinned to the cut-point distance), task_level: the level the Spline Discovery Task would
//!   use from `level` (lowered until min_points points exist) or null, explored: bool }`.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use emss_engine::discovery::cut_level::{cut_lowering, cut_points, is_explored, Termination};
use emss_engine::discovery::height_map::{flood, FloodMode, Status, StatusGrid, MAX_HEIGHT_LIMIT};
use emss_engine::discovery::path_sort::{sort_nearest_neighbour, thin, Pt};

/// The lab's state, plain Rust so it can be tested natively.
#[derive(Debug, Clone)]
pub struct TerrainLabModel {
    grid: StatusGrid,
    robot: (usize, usize),
    max_height: u32,
    cut_point_distance_cells: f64,
    min_points: usize,
    mode: FloodMode,
    termination_level: i32,
}

#[derive(Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[cfg_attr(test, ts(rename = "TerrainLabResult"))]
pub(crate) struct LabResult {
    cols: usize,
    rows: usize,
    robot: [usize; 2],
    heights: Vec<i32>,
    status: Vec<u8>,
    max_height: i32,
    cap: u32,
    peak: Option<[usize; 2]>,
    level: i32,
    cut_points: Vec<[usize; 2]>,
    path: Vec<[f64; 2]>,
    task_level: Option<i32>,
    explored: bool,
}

impl TerrainLabModel {
    pub fn new(cols: u32, rows: u32) -> Result<Self, String> {
        let grid = StatusGrid::new(cols as usize, rows as usize).map_err(|e| e.to_string())?;
        Ok(Self {
            robot: (cols as usize / 2, rows as usize / 2),
            grid,
            max_height: 30,
            cut_point_distance_cells: 2.0,
            min_points: 3,
            mode: FloodMode::Report,
            termination_level: 0,
        })
    }

    pub fn set_cell(&mut self, col: i32, row: i32, kind: &str) -> Result<(), String> {
        let s = match kind {
            "obstacle" => Status::Obstacle,
            "discovered" => Status::Discovered,
            "unknown" => Status::Unknown,
            other => return Err(format!("cell kind '{other}' is not one of \"obstacle\", \"discovered\", \"unknown\"")),
        };
        self.grid.set(col as i64, row as i64, s).map_err(|e| e.to_string())
    }

    pub fn set_robot(&mut self, col: i32, row: i32) -> Result<(), String> {
        let (cols, rows) = (self.grid.cols(), self.grid.rows());
        if col < 0 || row < 0 || col as usize >= cols || row as usize >= rows {
            return Err(format!("robot cell ({col}, {row}) is outside the grid 0..{cols} × 0..{rows}"));
        }
        self.robot = (col as usize, row as usize);
        Ok(())
    }

    pub fn set_max_height(&mut self, max_height: u32) -> Result<(), String> {
        if max_height == 0 || max_height > MAX_HEIGHT_LIMIT {
            return Err(format!("max height {max_height} is outside the allowed range 1..={MAX_HEIGHT_LIMIT}"));
        }
        self.max_height = max_height;
        Ok(())
    }

    pub fn set_cut_point_distance(&mut self, cells: f64) -> Result<(), String> {
        if !cells.is_finite() || !(0.0..=1000.0).contains(&cells) {
            return Err(format!("cut point distance {cells} cells is outside the allowed range 0..=1000"));
        }
        self.cut_point_distance_cells = cells;
        Ok(())
    }

    pub fn set_flood_mode(&mut self, mode: &str) -> Result<(), String> {
        self.mode = match mode {
            "report" => FloodMode::Report,
            "block" => FloodMode::ObstaclesBlock,
            other => return Err(format!("flood mode '{other}' is not one of \"report\", \"block\"")),
        };
        Ok(())
    }

    pub fn clear(&mut self) {
        for r in 0..self.grid.rows() as i64 {
            for c in 0..self.grid.cols() as i64 {
                let _ = self.grid.set(c, r, Status::Unknown);
            }
        }
    }

    /// Painted state per cell, row-major: 0 unknown, 1 discovered, 2 obstacle.
    fn status_bytes(&self) -> Vec<u8> {
        let (cols, rows) = (self.grid.cols(), self.grid.rows());
        (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (c, r)))
            .map(|(c, r)| match self.grid.get(c, r) {
                Some(Status::Discovered) => 1,
                Some(Status::Obstacle) => 2,
                _ => 0,
            })
            .collect()
    }

    pub fn compute(&self, level: f64) -> Result<String, String> {
        if !level.is_finite() || !(0.0..=MAX_HEIGHT_LIMIT as f64).contains(&level) {
            return Err(format!("cut level {level} is outside the allowed range 0..={MAX_HEIGHT_LIMIT}"));
        }
        let level = level.round() as i32;
        let h = flood(&self.grid, self.robot, self.max_height, self.mode).map_err(|e| e.to_string())?;
        let cuts = cut_points(&h, level);
        let pts: Vec<Pt> = cuts.iter().map(|&(c, r)| [c as f64, r as f64]).collect();
        let sorted = sort_nearest_neighbour(&pts, Some([self.robot.0 as f64, self.robot.1 as f64]));
        let path = thin(&sorted, self.cut_point_distance_cells).to_vec();
        let res = LabResult {
            cols: h.cols,
            rows: h.rows,
            robot: [self.robot.0, self.robot.1],
            max_height: h.max_height(),
            cap: self.max_height,
            peak: h.peak.map(|(c, r)| [c, r]),
            level,
            cut_points: cuts.iter().map(|&(c, r)| [c, r]).collect(),
            path,
            task_level: cut_lowering(&h, level, self.min_points).map(|c| c.level),
            explored: is_explored(&h, Termination::AtOrBelow(self.termination_level)),
            heights: h.heights,
            status: self.status_bytes(),
        };
        serde_json::to_string(&res).map_err(|e| e.to_string())
    }
}

/// The Terrain Lab's binding (contract: `new(cols, rows)`, `set_cell(col, row, kind)`, `compute(level)`).
#[wasm_bindgen]
pub struct TerrainLab {
    model: TerrainLabModel,
}

#[wasm_bindgen]
impl TerrainLab {
    #[wasm_bindgen(constructor)]
    pub fn new(cols: u32, rows: u32) -> Result<TerrainLab, JsError> {
        Ok(TerrainLab { model: TerrainLabModel::new(cols, rows).map_err(|e| JsError::new(&e))? })
    }

    /// `kind`: "obstacle" | "discovered" | "unknown".
    pub fn set_cell(&mut self, col: i32, row: i32, kind: &str) -> Result<(), JsError> {
        self.model.set_cell(col, row, kind).map_err(|e| JsError::new(&e))
    }

    /// Robot cell (default: the centre, cols/2, rows/2).
    pub fn set_robot(&mut self, col: i32, row: i32) -> Result<(), JsError> {
        self.model.set_robot(col, row).map_err(|e| JsError::new(&e))
    }

    pub fn set_max_height(&mut self, max_height: u32) -> Result<(), JsError> {
        self.model.set_max_height(max_height).map_err(|e| JsError::new(&e))
    }

    /// Minimum distance between kept path points, in cells.
    pub fn set_cut_point_distance(&mut self, cells: f64) -> Result<(), JsError> {
        self.model.set_cut_point_distance(cells).map_err(|e| JsError::new(&e))
    }

    /// "report" (obstacles seed the flood, as the report) | "block" (the flood stops at obstacles).
    pub fn set_flood_mode(&mut self, mode: &str) -> Result<(), JsError> {
        self.model.set_flood_mode(mode).map_err(|e| JsError::new(&e))
    }

    pub fn clear(&mut self) {
        self.model.clear();
    }

    pub fn compute(&self, level: f64) -> Result<String, JsError> {
        self.model.compute(level).map_err(|e| JsError::new(&e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    #[test]
    fn json_has_the_contract_fields_and_values() {
        let mut lab = TerrainLabModel::new(5, 5).unwrap();
        lab.set_cell(0, 0, "obstacle").unwrap();
        let v: Value = serde_json::from_str(&lab.compute(2.0).unwrap()).unwrap();
        assert_eq!(v["heights"].as_array().unwrap().len(), 25);
        assert_eq!(v["heights"][0], 0, "obstacle pinned to 0");
        assert_eq!(v["status"][0], 2);
        assert_eq!(v["status"][1], 0);
        assert_eq!(v["heights"][12], 0, "robot cell");
        assert_eq!(v["heights"][4], 2);
        assert_eq!(v["max_height"], 2);
        assert_eq!(v["peak"], serde_json::json!([2, 0]), "first height-2 cell row-major: (0,0) is the obstacle, (1,0) is 1");
        assert_eq!(v["cut_points"].as_array().unwrap().len(), 13, "16-ring minus the obstacle and its two neighbours at 1");
        let path = v["path"].as_array().unwrap();
        assert!(!path.is_empty() && path.len() < 13, "thinned to 2 cells");
        assert_eq!(v["task_level"], 2);
    }

    #[test]
    fn painting_changes_heights_and_bad_input_is_an_error() {
        let mut lab = TerrainLabModel::new(9, 1).unwrap();
        let before: Value = serde_json::from_str(&lab.compute(3.0).unwrap()).unwrap();
        assert_eq!(before["heights"], serde_json::json!([4, 3, 2, 1, 0, 1, 2, 3, 4]));
        lab.set_cell(7, 0, "discovered").unwrap();
        let after: Value = serde_json::from_str(&lab.compute(3.0).unwrap()).unwrap();
        assert_eq!(after["heights"], serde_json::json!([4, 3, 2, 1, 0, 1, 1, 0, 1]));
        assert_eq!(after["cut_points"], serde_json::json!([[1, 0]]));
        assert_eq!(after["task_level"], 1, "lowered until 3 points: level 1 has (3,0),(5,0),(6,0),(8,0)");
        assert!(lab.set_cell(9, 0, "obstacle").unwrap_err().contains("(9, 0)"));
        assert!(lab.set_cell(0, 0, "wall").unwrap_err().contains("wall"));
        assert!(lab.compute(f64::NAN).is_err());
        assert!(TerrainLabModel::new(0, 4).is_err());
    }
}
