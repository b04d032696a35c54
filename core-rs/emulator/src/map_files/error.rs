use thiserror::Error;

use crate::physical::MapError;

/// Why a map file was refused; each names the value and what is allowed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MapFileError {
    #[error("not a PGM image: {0}")]
    NotPgm(String),
    #[error("the PGM is truncated: its header promises {expected} samples, the file holds {got}")]
    PgmTruncated { expected: u64, got: u64 },
    #[error("the map YAML cannot be read: {0}")]
    Yaml(String),
    #[error("the map YAML has no `{key}`; map_server needs it ({allowed})")]
    MissingKey { key: &'static str, allowed: &'static str },
    #[error("the map YAML's `{key}` is {value}; allowed: {allowed}")]
    BadValue { key: &'static str, value: String, allowed: String },
    #[error("the map YAML names the image {image:?}, which is not among the files given ({given})")]
    ImageMissing { image: String, given: String },
    #[error("the image {image:?} is neither a PGM (P5 or P2) nor a PNG; map_server images here must be one of those")]
    ImageFormat { image: String },
    #[error("{0}")]
    Map(#[from] MapError),
}
