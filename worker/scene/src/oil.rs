//! The oil in a scene file's engine, and its level gauge.

use serde::{Deserialize, Serialize};

/// Oil in the engine.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OilSpec {
    /// Oil in the engine initially, litres.
    pub engine_l: f32,
    /// The level that counts as full, litres.
    pub full_l: f32,
    /// Flow while pouring, litres per second.
    pub flow_l_per_s: f32,
    /// Where the oil level gauge is drawn, if anywhere.
    #[serde(default)]
    pub gauge: Option<GaugeSpec>,
}

/// An oil level gauge on a fixture's face: a vertical scale 16 cm high.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaugeSpec {
    /// The scale's centre, metres.
    pub center_m: [f32; 3],
    /// The outward normal of the face it is on.
    pub facing: [f32; 3],
}
