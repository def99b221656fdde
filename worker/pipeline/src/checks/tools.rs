//! PredicateEvalVLM's tools: the proximity inspection tool (distance, contact and relative
//! position of two entities at a keyframe, against a threshold the model chooses) and the
//! temporal tool (the most recent observed truth value of a grounded atom up to a plan step,
//! on the demonstration and on the execution, from the predicate tables of the steps
//! evaluated before).

use serde_json::{Value, json};
use vlm::{ToolSet, ToolSpec};

use demo::Demo;
use scene::{PlaceKind, SceneSpec};
use sim::Execution;
use sim::geometry::ToPose;

use crate::checks::predicate_table::{Observations, Seen};
use crate::checks::symbolic::Symbolic;
use crate::question::FrameRef;

/// The name of the proximity tool.
pub const PROXIMITY: &str = "proximity";
/// The name of the temporal tool.
pub const TEMPORAL: &str = "temporal";

/// The tools' specs, as models are shown them.
pub fn specs() -> Vec<ToolSpec> {
    vec![
        ToolSpec::new(
            PROXIMITY,
            "Geometry of two entities (the gripper, an object, or a place such as a tube, mount, surface or container) at a keyframe: their distance, whether they are within your threshold, and where the second is relative to the first. Choose the threshold for the predicate you are checking (e.g. 0.03 m for holding, 0.10 m for near).",
            json!({
                "type": "object",
                "properties": {
                    "entities": {"type": "array", "items": {"type": "string"}, "minItems": 2, "maxItems": 2},
                    "keyframe": {"type": "object", "description": "{\"of\": \"demo\", \"index\": I, \"sample\": S} or {\"of\": \"execution\", \"sample\": S}, as given in the question"},
                    "threshold_m": {"type": "number", "exclusiveMinimum": 0}
                },
                "required": ["entities", "keyframe", "threshold_m"]
            }),
        ),
        ToolSpec::new(
            TEMPORAL,
            "The most recent observed truth value of a grounded atom, e.g. \"(holding cup)\", in the state after plan step `step` (0 = the initial state): on the demonstration and on the execution, as the predicate evaluation of earlier steps recorded it (null: not observed up to then), and its value in the problem's :init.",
            json!({
                "type": "object",
                "properties": {
                    "atom": {"type": "string"},
                    "step": {"type": "integer", "minimum": 0}
                },
                "required": ["atom", "step"]
            }),
        ),
    ]
}

/// The tools over one run's data.
pub struct Tools<'a> {
    /// The demonstration.
    pub demo: &'a Demo,
    /// The execution.
    pub execution: Option<&'a Execution>,
    /// The scene (places), if known.
    pub scene: Option<&'a SceneSpec>,
    /// The plan's symbolic trajectory (the temporal tool reads its initial state).
    pub symbolic: Option<&'a Symbolic>,
    /// The predicate tables of the steps evaluated so far (the temporal tool's answers).
    pub observed: Option<&'a Observations>,
}

impl<'a> Tools<'a> {
    /// The tools over a demonstration alone: no execution, plan or observations yet.
    pub fn demo_only(demo: &'a Demo, scene: Option<&'a SceneSpec>) -> Tools<'a> {
        Tools { demo, execution: None, scene, symbolic: None, observed: None }
    }

    /// Where `entity` is at `frame`, metres.
    fn position(&self, entity: &str, frame: FrameRef) -> Result<[f64; 3], String> {
        let entity = entity.trim().to_ascii_lowercase();
        match frame {
            FrameRef::Demo { sample, .. } => {
                let p = self
                    .demo
                    .trajectory
                    .get(sample)
                    .ok_or_else(|| format!("the demo has no sample {sample}"))?;
                if entity == "gripper" {
                    return Ok(p.ee.xyz_m);
                }
                if let Some(o) = p.objects.get(&entity) {
                    return Ok(o.xyz_m);
                }
            }
            FrameRef::Execution { sample } => {
                let run = self.execution.ok_or("there is no execution yet")?;
                let s = run
                    .samples
                    .get(sample)
                    .ok_or_else(|| format!("the execution has no sample {sample}"))?;
                if entity == "gripper" {
                    return Ok([s.tcp[0], s.tcp[1], s.tcp[2]].map(f64::from));
                }
                if let Some(i) = self.scene.and_then(|sc| sc.object_index(&entity))
                    && let Some(o) = s.objects.get(i)
                {
                    return Ok([o[0], o[1], o[2]].map(f64::from));
                }
            }
        }
        if let Some(c) = self.scene.and_then(|sc| place_center(sc, &entity)) {
            return Ok(c);
        }
        Err(format!("unknown entity `{entity}` (use `gripper`, an object or a place name)"))
    }

    fn proximity(&self, args: &Value) -> Result<Value, String> {
        let entities: Vec<String> = args
            .get("entities")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_str).map(str::to_string).collect())
            .unwrap_or_default();
        let [a, b] = entities.as_slice() else {
            return Err("`entities` must name exactly two entities".into());
        };
        let frame: FrameRef =
            serde_json::from_value(args.get("keyframe").cloned().unwrap_or(Value::Null))
                .map_err(|e| format!("`keyframe` is not a keyframe reference: {e}"))?;
        let threshold = args
            .get("threshold_m")
            .and_then(Value::as_f64)
            .filter(|t| t.is_finite() && *t > 0.0)
            .ok_or("`threshold_m` must be a positive number")?;
        let (pa, pb) = (self.position(a, frame)?, self.position(b, frame)?);
        let rel = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let d = (rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]).sqrt();
        Ok(json!({
            "distance_m": round(d),
            "within_threshold": d <= threshold,
            "relative_position_m": rel.map(round),
            "verdict": if d <= threshold { format!("`{b}` is within {threshold} m of `{a}`") } else { format!("`{b}` is {:.3} m from `{a}`, beyond {threshold} m", d) },
        }))
    }

    fn temporal(&self, args: &Value) -> Result<Value, String> {
        let atom = args
            .get("atom")
            .and_then(Value::as_str)
            .ok_or("`atom` must be a string like \"(holding dipstick)\"")?;
        let step =
            args.get("step").and_then(Value::as_u64).ok_or("`step` must be a whole number")?
                as usize;
        let (demo, execution) = self.observed.map(|o| o.latest(atom, step)).unwrap_or((None, None));
        let initially = self.symbolic.and_then(|s| s.value_at(atom, 0)).map(|(v, _)| v);
        if demo.is_none() && execution.is_none() && initially.is_none() {
            return Err(format!(
                "`{atom}` was not observed up to step {step} and is not an atom of the problem's initial state (static, unreachable or misspelt)"
            ));
        }
        let side = |s: Option<Seen>| match s {
            Some(s) => {
                json!({ "value": s.value, "observed": format!("{} step {}", s.when.word(), s.step) })
            }
            None => Value::Null,
        };
        Ok(json!({
            "atom": atom,
            "step": step,
            "demo": side(demo),
            "execution": side(execution),
            "initial_state": initially,
        }))
    }
}

fn round(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// A place's centre, metres.
fn place_center(scene: &SceneSpec, name: &str) -> Option<[f64; 3]> {
    let place = scene.places.iter().find(|p| p.name.eq_ignore_ascii_case(name))?;
    let c = match &place.kind {
        PlaceKind::Tube { seated, .. } | PlaceKind::Thread { seated, .. } => {
            seated.to_pose().translation.to_array()
        }
        PlaceKind::Surface { center_m, top_z_m, .. } => [center_m[0], center_m[1], *top_z_m],
        PlaceKind::Container { interior_center_m, .. } => *interior_center_m,
        PlaceKind::Area { center_m, .. } => *center_m,
    };
    Some(c.map(f64::from))
}

impl ToolSet for Tools<'_> {
    fn call(&mut self, name: &str, arguments: &Value) -> Option<Result<Value, String>> {
        match name {
            PROXIMITY => Some(self.proximity(arguments)),
            TEMPORAL => Some(self.temporal(arguments)),
            _ => None,
        }
    }

    fn names(&self) -> Vec<String> {
        vec![PROXIMITY.into(), TEMPORAL.into()]
    }
}
