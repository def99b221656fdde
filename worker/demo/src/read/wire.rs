//! The structure of a demo's files as serde types: what a section of `demo.json` or a field
//! of a trajectory line must look like. A section is decoded by serde on its own
//! ([`super::Check::decode`]); its first structural defect (a missing field, a value that is
//! not the object or array the format has there, an array of the wrong length) stops it and
//! is reported with its path (`serde_path_to_error`). A leaf of the wrong kind does not stop
//! it: it is kept, [`Checked`], for the validation to report in its place along with the
//! section's other defects. Every defect is in the reader's words ("is a string, expected a
//! number"), not serde's: each type here says what it expected.

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::value::MapAccessDeserializer;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::Value;

use crate::format::FRAMES_DIR;

/// How a defect names the kind of a JSON value.
pub(super) fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The defect of a value of kind `kind` where `expected` was expected.
fn wrong<E: de::Error>(kind: &str, expected: &str) -> E {
    E::custom(format!("is {kind}, expected {expected}"))
}

/// What a structured wire type accepts (an object, an array, a text); a value of any other
/// kind is a defect that names its kind.
trait Accept<'de>: Sized {
    /// The decoded value.
    type Value;

    /// What it expects, in a defect's words (`an object`).
    fn expected(&self) -> String;

    /// Decodes an object.
    fn map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        drop(map);
        Err(wrong("an object", &self.expected()))
    }

    /// Decodes an array.
    fn seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
        drop(seq);
        Err(wrong("an array", &self.expected()))
    }

    /// Decodes a text.
    fn text<E: de::Error>(self, text: &str) -> Result<Self::Value, E> {
        let _ = text;
        Err(wrong("a string", &self.expected()))
    }
}

/// The visitor of an [`Accept`] type: every kind of value reaches it (`deserialize_any`).
struct Shaped<X>(X);

impl<'de, X: Accept<'de>> Visitor<'de> for Shaped<X> {
    type Value = X::Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0.expected())
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<X::Value, E> {
        Err(wrong("a boolean", &self.0.expected()))
    }

    fn visit_i64<E: de::Error>(self, _: i64) -> Result<X::Value, E> {
        Err(wrong("a number", &self.0.expected()))
    }

    fn visit_u64<E: de::Error>(self, _: u64) -> Result<X::Value, E> {
        Err(wrong("a number", &self.0.expected()))
    }

    fn visit_f64<E: de::Error>(self, _: f64) -> Result<X::Value, E> {
        Err(wrong("a number", &self.0.expected()))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<X::Value, E> {
        self.0.text(v)
    }

    fn visit_unit<E: de::Error>(self) -> Result<X::Value, E> {
        Err(wrong("null", &self.0.expected()))
    }

    fn visit_none<E: de::Error>(self) -> Result<X::Value, E> {
        Err(wrong("null", &self.0.expected()))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<X::Value, A::Error> {
        self.0.seq(seq)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<X::Value, A::Error> {
        self.0.map(map)
    }
}

/// A JSON object holding a `T` (serde's derived structs would also take an array).
pub(super) struct Obj<T>(pub T);

struct ObjOf<T>(PhantomData<T>);

impl<'de, T: Deserialize<'de>> Accept<'de> for ObjOf<T> {
    type Value = T;

    fn expected(&self) -> String {
        "an object".into()
    }

    fn map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(MapAccessDeserializer::new(map))
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Obj<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Obj<T>, D::Error> {
        d.deserialize_any(Shaped(ObjOf(PhantomData))).map(Obj)
    }
}

/// A leaf decoded on its own: its value, or its defect (the message; the validation reports
/// it at the leaf's path), so that a bad leaf does not stop its section.
pub(super) struct Checked<T>(pub Result<T, String>);

impl<'de, T: for<'v> Deserialize<'v>> Deserialize<'de> for Checked<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Checked<T>, D::Error> {
        // Absent, it is a missing field (serde's), which stops the section.
        let v = Value::deserialize(d)?;
        Ok(Checked(T::deserialize(&v).map_err(|e| e.to_string())))
    }
}

/// A string.
pub(super) struct Text(pub String);

struct TextOf;

impl<'de> Accept<'de> for TextOf {
    type Value = String;

    fn expected(&self) -> String {
        "a string".into()
    }

    fn text<E: de::Error>(self, text: &str) -> Result<String, E> {
        Ok(text.to_string())
    }
}

impl<'de> Deserialize<'de> for Text {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Text, D::Error> {
        d.deserialize_any(Shaped(TextOf)).map(Text)
    }
}

/// A finite number (JSON has no NaN or infinities; a text spelling one is named).
pub(super) struct Finite(pub f64);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Finite, D::Error> {
        match Value::deserialize(d)? {
            Value::Number(n) => match n.as_f64() {
                Some(x) if x.is_finite() => Ok(Finite(x)),
                _ => Err(de::Error::custom(format!("{n} is not a finite number"))),
            },
            Value::String(s)
                if ["nan", "inf", "-inf", "infinity", "-infinity"]
                    .contains(&s.to_ascii_lowercase().as_str()) =>
            {
                Err(de::Error::custom(format!("is `{s}`: every number must be finite")))
            }
            other => Err(wrong(kind(&other), "a number")),
        }
    }
}

/// A whole number ≥ 0 (a defect quotes the value).
pub(super) struct Count(pub u64);

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Count, D::Error> {
        let v = Value::deserialize(d)?;
        match v.as_u64() {
            Some(n) => Ok(Count(n)),
            None => Err(de::Error::custom(format!("is {v}, expected a whole number ≥ 0"))),
        }
    }
}

/// An array of exactly `N` numbers, each [`Checked`] (finite).
pub(super) struct Numbers<const N: usize>(pub Vec<Result<f64, String>>);

struct NumbersOf<const N: usize>;

impl<'de, const N: usize> Accept<'de> for NumbersOf<N> {
    type Value = Vec<Result<f64, String>>;

    fn expected(&self) -> String {
        format!("an array of {N} numbers")
    }

    fn seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let wrong_length =
            |len: usize| de::Error::custom(format!("has {len} numbers, expected {N}"));
        // The length is checked before the numbers (a JSON value's array knows its length).
        if let Some(len) = seq.size_hint()
            && len != N
        {
            return Err(wrong_length(len));
        }
        let mut out = Vec::with_capacity(N);
        while let Some(Checked(x)) = seq.next_element::<Checked<Finite>>()? {
            out.push(x.map(|f| f.0));
        }
        if out.len() == N { Ok(out) } else { Err(wrong_length(out.len())) }
    }
}

impl<'de, const N: usize> Deserialize<'de> for Numbers<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Numbers<N>, D::Error> {
        d.deserialize_any(Shaped(NumbersOf::<N>)).map(Numbers)
    }
}

/// An array of texts, each [`Checked`] (the validation checks that they are names).
pub(super) struct Names(pub Vec<Result<String, String>>);

struct NamesOf;

impl<'de> Accept<'de> for NamesOf {
    type Value = Vec<Result<String, String>>;

    fn expected(&self) -> String {
        "an array of names".into()
    }

    fn seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        while let Some(Checked(t)) = seq.next_element::<Checked<Text>>()? {
            out.push(t.map(|t| t.0));
        }
        Ok(out)
    }
}

impl<'de> Deserialize<'de> for Names {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Names, D::Error> {
        d.deserialize_any(Shaped(NamesOf)).map(Names)
    }
}

/// A task description: a text that is not blank, or the four parts (each [`Checked`]).
pub(super) enum DescriptionWire {
    /// One free text.
    Text(String),
    /// `summary`, `initial_state`, `objects`, `success`.
    Parts(Box<Parts>),
}

/// The four parts of a description.
#[derive(Deserialize)]
pub(super) struct Parts {
    pub summary: Checked<Text>,
    pub initial_state: Checked<Text>,
    pub objects: Checked<Text>,
    pub success: Checked<Text>,
}

struct DescriptionOf;

impl<'de> Accept<'de> for DescriptionOf {
    type Value = DescriptionWire;

    fn expected(&self) -> String {
        "a text or the four parts".into()
    }

    fn text<E: de::Error>(self, text: &str) -> Result<DescriptionWire, E> {
        if text.trim().is_empty() {
            return Err(wrong("a string", &self.expected()));
        }
        Ok(DescriptionWire::Text(text.to_string()))
    }

    fn map<A: MapAccess<'de>>(self, map: A) -> Result<DescriptionWire, A::Error> {
        Ok(DescriptionWire::Parts(Box::new(Parts::deserialize(MapAccessDeserializer::new(map))?)))
    }
}

impl<'de> Deserialize<'de> for DescriptionWire {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<DescriptionWire, D::Error> {
        d.deserialize_any(Shaped(DescriptionOf))
    }
}

/// An optional field that, when present, must decode as `T` (`null` included: serde's
/// `Option` would take `null` for absent).
fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// A pose: `{"xyz_m": [x, y, z], "xyzw": [x, y, z, w]}` (the unit norm is checked after).
#[derive(Deserialize)]
pub(super) struct PoseWire {
    pub xyz_m: Numbers<3>,
    pub xyzw: Numbers<4>,
}

/// `task`.
#[derive(Deserialize)]
pub(super) struct TaskWire {
    #[serde(default, deserialize_with = "present")]
    pub id: Option<Checked<Text>>,
    #[serde(default, deserialize_with = "present")]
    pub scene: Option<Checked<Text>>,
    pub description: DescriptionWire,
    pub actions: Names,
    pub objects: Names,
}

/// `units` (the values are checked after).
#[derive(Deserialize)]
pub(super) struct UnitsWire {
    pub length: Checked<Text>,
    pub angle: Checked<Text>,
    pub quaternion: Checked<Text>,
    pub time: Checked<Text>,
}

/// `camera.intrinsics`.
#[derive(Deserialize)]
pub(super) struct IntrinsicsWire {
    pub fx: Checked<Finite>,
    pub fy: Checked<Finite>,
    pub cx: Checked<Finite>,
    pub cy: Checked<Finite>,
}

/// `camera`.
#[derive(Deserialize)]
pub(super) struct CameraWire {
    pub width_px: Checked<Count>,
    pub height_px: Checked<Count>,
    pub intrinsics: Obj<IntrinsicsWire>,
    pub world_from_camera: Obj<PoseWire>,
}

/// `frames`.
#[derive(Deserialize)]
pub(super) struct FramesWire {
    #[serde(default = "FramesWire::default_dir")]
    pub dir: Checked<Text>,
    pub count: Checked<Count>,
}

impl FramesWire {
    fn default_dir() -> Checked<Text> {
        Checked(Ok(Text(FRAMES_DIR.to_string())))
    }
}

/// One of `keyframes`.
#[derive(Deserialize)]
pub(super) struct KeyframeWire {
    pub sample: Checked<Count>,
    pub t_s: Checked<Finite>,
    #[serde(default, deserialize_with = "present")]
    pub object: Option<Checked<Text>>,
    pub reason: Checked<Text>,
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    /// The first defect of decoding `v` as `T`: its path and message.
    fn defect<T: for<'de> Deserialize<'de>>(v: &Value) -> Option<(String, String)> {
        serde_path_to_error::deserialize::<_, T>(v)
            .err()
            .map(|e| (e.path().to_string(), e.inner().to_string()))
    }

    fn is(path: &str, message: &str) -> Option<(String, String)> {
        Some((path.to_string(), message.to_string()))
    }

    /// The defect kept by a leaf decoded from `v`.
    fn kept<T: for<'de> Deserialize<'de>>(v: Value) -> Option<String> {
        serde_json::from_value::<Checked<T>>(v).ok().and_then(|c| c.0.err())
    }

    #[test]
    fn wrong_kinds_are_named_in_the_readers_words() {
        assert_eq!(
            defect::<Obj<PoseWire>>(&json!([1])),
            is(".", "is an array, expected an object")
        );
        assert_eq!(defect::<Text>(&json!(null)), is(".", "is null, expected a string"));
        assert_eq!(defect::<Finite>(&json!(true)), is(".", "is a boolean, expected a number"));
        assert_eq!(
            defect::<Finite>(&json!("-Inf")),
            is(".", "is `-Inf`: every number must be finite")
        );
        let count = r#"is {"a":1}, expected a whole number ≥ 0"#;
        assert_eq!(defect::<Count>(&json!({"a": 1})), is(".", count));
        assert_eq!(
            defect::<Names>(&json!("x")),
            is(".", "is a string, expected an array of names")
        );
        let blank = "is a string, expected a text or the four parts";
        assert_eq!(defect::<DescriptionWire>(&json!("  ")), is(".", blank));
    }

    #[test]
    fn a_bad_leaf_is_kept_for_the_validation() {
        assert_eq!(kept::<Finite>(json!("x")).as_deref(), Some("is a string, expected a number"));
        assert_eq!(kept::<Count>(json!(-1)).as_deref(), Some("is -1, expected a whole number ≥ 0"));
        assert_eq!(kept::<Text>(json!(3)), Some("is a number, expected a string".to_string()));
        let names: Option<Names> = serde_json::from_value(json!(["a", 3, null])).ok();
        let Some(Names(names)) = names else { panic!("names did not decode") };
        assert_eq!(names[0], Ok("a".to_string()));
        assert_eq!(names[1], Err("is a number, expected a string".to_string()));
        assert_eq!(names[2], Err("is null, expected a string".to_string()));
    }

    #[test]
    fn structural_defects_stop_the_section_with_their_path() {
        let pose = json!({"xyz_m": [0, 0, 0], "xyzw": [0, 0, 1]});
        assert_eq!(defect::<Obj<PoseWire>>(&pose), is("xyzw", "has 3 numbers, expected 4"));
        assert_eq!(
            defect::<Obj<PoseWire>>(&json!({"xyz_m": [0, 0, 0]})),
            is(".", "missing field `xyzw`")
        );
        let d = json!({"summary": "s", "initial_state": "i", "success": "x"});
        assert_eq!(defect::<DescriptionWire>(&d), is(".", "missing field `objects`"));
        let camera = json!({"width_px": 1, "height_px": 1, "intrinsics": [],
            "world_from_camera": {"xyz_m": [0, 0, 0], "xyzw": [0, 0, 0, 1]}});
        assert_eq!(
            defect::<Obj<CameraWire>>(&camera),
            is("intrinsics", "is an array, expected an object")
        );
        let t = json!({"id": null, "description": "d", "actions": [], "objects": {}});
        assert_eq!(
            defect::<Obj<TaskWire>>(&t),
            is("objects", "is an object, expected an array of names")
        );
    }

    #[test]
    fn good_sections_decode() {
        let f: Option<Obj<FramesWire>> = serde_json::from_value(json!({"count": 3})).ok();
        let Some(Obj(f)) = f else { panic!("frames did not decode") };
        assert_eq!(f.dir.0.map(|d| d.0).as_deref(), Ok(FRAMES_DIR));
        assert_eq!(f.count.0.map(|c| c.0), Ok(3));
        let k = json!({"sample": 2, "t_s": 0.5, "reason": "near", "object": null});
        let k: Option<Obj<KeyframeWire>> = serde_json::from_value(k).ok();
        let Some(Obj(k)) = k else { panic!("keyframe did not decode") };
        assert!(k.object.is_some_and(|o| o.0.is_err()));
        let n: Option<Numbers<4>> = serde_json::from_value(json!([0, 0, "x", 1])).ok();
        assert!(n.is_some_and(|Numbers(n)| n.len() == 4 && n[2].is_err()));
    }
}
