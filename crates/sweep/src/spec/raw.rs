//! The raw serde shapes of a spec: what serde-saphyr reads (with line and column)
//! before any value is checked.

use crate::param::Values;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::fmt;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSpec {
    pub name: Option<Spanned<String>>,
    pub simulation: Option<RawSimulation>,
    pub vehicle: Option<RawSection>,
    pub air_spring: Option<RawSection>,
    pub control: Option<RawSection>,
    /// The old name of `control`.
    pub skyhook: Option<RawSection>,
    pub tire: Option<RawSection>,
    pub models: Option<Spanned<RawModels>>,
    pub roads: Spanned<Vec<RawRoad>>,
    pub record: Option<Vec<Spanned<RawRecord>>>,
    pub design: Option<Spanned<RawDesign>>,
}

/// `design:` the points of a sweep other than the grid.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDesign {
    pub kind: Option<Spanned<String>>,
    pub samples: Option<Spanned<u64>>,
    pub seed: Option<Spanned<u64>>,
    pub parameters: Option<Spanned<RawDesignParameters>>,
}

/// `parameters:` sampled parameters in file order, each `section.key: {min, max, scale}`.
#[derive(Debug, Default)]
pub(super) struct RawDesignParameters(pub Vec<(String, Spanned<RawBounds>)>);

impl<'de> Deserialize<'de> for RawDesignParameters {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawDesignParameters;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map of parameter keys to {min, max} ranges")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<RawDesignParameters, A::Error> {
                let mut out = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    out.push((key, map.next_value::<Spanned<RawBounds>>()?));
                }
                Ok(RawDesignParameters(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// One sampled parameter's range.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBounds {
    pub min: Spanned<f64>,
    pub max: Spanned<f64>,
    pub scale: Option<Spanned<String>>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSimulation {
    pub dt_s: Option<Spanned<f64>>,
    pub duration_s: Option<Spanned<f64>>,
    pub warmup_s: Option<Spanned<f64>>,
    pub control: Option<Spanned<String>>,
    pub seed: Option<Spanned<u64>>,
}

pub(super) type P = Option<Spanned<Values>>;

/// `models:` a list of model names, or one word (`all`).
#[derive(Debug)]
pub(super) enum RawModels {
    /// A single word.
    Word(String),
    /// A list of names, each with its place in the file.
    List(Vec<Spanned<String>>),
}

impl<'de> Deserialize<'de> for RawModels {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawModels;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`all` or a list of model names")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawModels, E> {
                Ok(RawModels::Word(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawModels, A::Error> {
                let mut out = Vec::new();
                while let Some(m) = seq.next_element::<Spanned<String>>()? {
                    out.push(m);
                }
                Ok(RawModels::List(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// A parameter section (`vehicle`, `air_spring`, `control`, `tire`): keys in file order, each
/// with its value; the keys are checked against the registry afterwards.
#[derive(Debug, Default)]
pub(super) struct RawSection(pub Vec<(String, Spanned<Values>)>);

impl<'de> Deserialize<'de> for RawSection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawSection;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map of parameter keys to numbers, lists or grids")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawSection, A::Error> {
                let mut out = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    out.push((key, map.next_value::<Spanned<Values>>()?));
                }
                Ok(RawSection(out))
            }
        }
        d.deserialize_map(V)
    }
}

#[derive(Deserialize, Debug)]
#[serde(rename_all = "snake_case")]
pub(super) enum RawRoad {
    Step(RawStep),
    Bump(RawBump),
    Sine(RawSine),
    Iso8608(RawIso),
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStep {
    pub amplitude_m: P,
    pub t0_s: P,
    /// Not a key: read only to say where the window of a step is.
    pub warmup_s: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBump {
    pub height_m: P,
    pub length_m: P,
    pub speed_mps: P,
    pub t0_s: P,
    /// Not a key: read only to say where the window of a bump is.
    pub warmup_s: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSine {
    pub amplitude_m: P,
    pub frequency_hz: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawIso {
    pub class: Option<Spanned<ClassList>>,
    pub gd_n0_m3: P,
    pub speed_mps: P,
    pub replicates: Option<Spanned<u32>>,
    pub cutoff_hz: P,
    pub cutoff_cycles_per_m: P,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRecord {
    pub model: Option<String>,
    pub road: Option<String>,
    pub road_class: Option<String>,
    pub replicate: Option<u32>,
}

/// `class: C` or `class: [A, B, C]`.
#[derive(Debug)]
pub(super) struct ClassList(pub Vec<String>);

impl<'de> Deserialize<'de> for ClassList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ClassList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a road class letter A-H or a list of them")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ClassList, E> {
                Ok(ClassList(vec![v.to_string()]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ClassList, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<String>()? {
                    out.push(v);
                }
                Ok(ClassList(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// Walks the whole document and fails at the first null (`~`, `null` or an empty value):
/// with `Option` fields a null would silently read as "not given, take the default".
pub(super) struct NoNulls;

impl<'de> Deserialize<'de> for NoNulls {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = NoNulls;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a value")
            }
            fn visit_unit<E: de::Error>(self) -> Result<NoNulls, E> {
                Err(E::custom(NULL_MESSAGE))
            }
            fn visit_none<E: de::Error>(self) -> Result<NoNulls, E> {
                Err(E::custom(NULL_MESSAGE))
            }
            fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<NoNulls, D::Error> {
                NoNulls::deserialize(d)
            }
            fn visit_bool<E: de::Error>(self, _: bool) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_i64<E: de::Error>(self, _: i64) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_u64<E: de::Error>(self, _: u64) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_f64<E: de::Error>(self, _: f64) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_i128<E: de::Error>(self, _: i128) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_u128<E: de::Error>(self, _: u128) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_bytes<E: de::Error>(self, _: &[u8]) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_str<E: de::Error>(self, _: &str) -> Result<NoNulls, E> {
                Ok(NoNulls)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<NoNulls, A::Error> {
                while seq.next_element::<NoNulls>()?.is_some() {}
                Ok(NoNulls)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<NoNulls, A::Error> {
                while map.next_key::<de::IgnoredAny>()?.is_some() {
                    map.next_value::<NoNulls>()?;
                }
                Ok(NoNulls)
            }
        }
        d.deserialize_any(V)
    }
}

/// What a null value gets.
pub(super) const NULL_MESSAGE: &str =
    "a null value (`~`, `null` or nothing after the colon) is not a value here: give a value, or remove the key to take its default";
