//! Tables that several models share but with a few keys only some of them have.
//!
//! Such a table is one struct, generic over the model (the case type, e.g.
//! `Column<DemCase>`); a key group that a model lacks is typed [`Absent`] there, so the
//! model's code cannot read it, `show-case` never writes it, and a case file that sets it
//! gets the same "unknown field" message (line, caret and the model's own key list) as any
//! other unknown key. serde's `flatten` cannot do this: it does not go with
//! `deny_unknown_fields` and loses the line of a bad value.
//!
//! A table opts in with `#[serde(remote = "Self")]`, which makes the derived impls inherent
//! functions, and `model_table!` for the trait impls that call them, deserialising
//! through `Without`.

use std::fmt::{self, Debug};

use serde::de::{self, DeserializeOwned, DeserializeSeed, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// The value of a key the model's table does not have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Absent;

impl Serialize for Absent {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // never reached: the tables skip absent keys (`skip_serializing_if = "absent::<T, _>"`)
        serializer.serialize_unit()
    }
}

impl<'de> Deserialize<'de> for Absent {
    fn deserialize<D: Deserializer<'de>>(_: D) -> Result<Self, D::Error> {
        // never reached: `Without` refuses the key first
        Err(de::Error::custom("a key this model does not have"))
    }
}

/// A type that a key of a shared table holds.
pub trait Field: Clone + Debug + PartialEq + Serialize + DeserializeOwned {}

impl Field for f64 {}

/// The value of a key that some models have: `T` itself where the model has the key,
/// [`Absent`] where it does not.
pub trait Slot<T>: Clone + Debug + PartialEq + Serialize + DeserializeOwned {
    /// Whether the model lacks the key.
    const ABSENT: bool;
    /// The slot of a default value (dropped where the model lacks the key).
    fn new(value: T) -> Self;
    /// The value, where the model has the key.
    fn get(&self) -> Option<&T>;
}

impl<T: Field> Slot<T> for T {
    const ABSENT: bool = false;
    fn new(value: T) -> T {
        value
    }
    fn get(&self) -> Option<&T> {
        Some(self)
    }
}

impl<T> Slot<T> for Absent {
    const ABSENT: bool = true;
    fn new(_: T) -> Absent {
        Absent
    }
    fn get(&self) -> Option<&T> {
        None
    }
}

/// `skip_serializing_if` of a slot: absent keys are not written.
pub fn absent<T, S: Slot<T>>(_: &S) -> bool {
    S::ABSENT
}

/// `group` where slot type `S` is absent (the keys to refuse), nothing otherwise.
pub(super) fn lacking<T, S: Slot<T>>(group: &'static [&'static str]) -> &'static [&'static str] {
    if S::ABSENT { group } else { &[] }
}

/// The `Serialize` and `Deserialize` impls of a `#[serde(remote = "Self")]` table generic
/// over its model `M`: the derived functions, with the keys that `$lacking` (an expression
/// of `M`, a `Vec<&'static str>`) names refused as unknown.
macro_rules! model_table {
    ($table:ident<M: $model:ident>, $lacking:expr) => {
        impl<M: $model> serde::Serialize for $table<M> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                Self::serialize(self, serializer)
            }
        }

        impl<'de, M: $model> serde::Deserialize<'de> for $table<M> {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let lacking: Vec<&'static str> = $lacking;
                Self::deserialize($crate::case::keys::Without::new(deserializer, lacking))
            }
        }
    };
}
pub(super) use model_table;

/// A deserializer that hands a struct only the keys it accepts for this model.
pub(super) struct Without<D> {
    inner: D,
    lacking: Vec<&'static str>,
}

impl<D> Without<D> {
    /// `deserializer`, with the keys of `lacking` refused as unknown (and left out of the
    /// message's list of accepted keys).
    pub(super) fn new(deserializer: D, lacking: Vec<&'static str>) -> Self {
        Without {
            inner: deserializer,
            lacking,
        }
    }
}

impl<'de, D: Deserializer<'de>> Deserializer<'de> for Without<D> {
    type Error = D::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, D::Error> {
        self.inner.deserialize_any(visitor)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, D::Error> {
        let keys = fields
            .iter()
            .copied()
            .filter(|f| !self.lacking.contains(f))
            .collect();
        self.inner
            .deserialize_struct(name, fields, Known { visitor, keys })
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// The struct's own visitor, given a map that refuses the keys the model lacks.
struct Known<V> {
    visitor: V,
    keys: Vec<&'static str>,
}

impl<'de, V: Visitor<'de>> Visitor<'de> for Known<V> {
    type Value = V::Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        self.visitor.expecting(f)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
        self.visitor.visit_map(KnownMap {
            map,
            keys: self.keys,
        })
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<V::Value, A::Error> {
        self.visitor.visit_seq(seq)
    }
}

struct KnownMap<A> {
    map: A,
    keys: Vec<&'static str>,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for KnownMap<A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        // refused inside the key's own deserialisation, so toml marks the key
        self.map.next_key_seed(KnownKey {
            seed,
            keys: &self.keys,
        })
    }

    fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, A::Error> {
        self.map.next_value_seed(seed)
    }

    fn size_hint(&self) -> Option<usize> {
        self.map.size_hint()
    }
}

struct KnownKey<'k, K> {
    seed: K,
    keys: &'k [&'static str],
}

impl<'de, K: DeserializeSeed<'de>> DeserializeSeed<'de> for KnownKey<'_, K> {
    type Value = K::Value;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<K::Value, D::Error> {
        let key = String::deserialize(deserializer)?;
        if self.keys.contains(&key.as_str()) {
            self.seed
                .deserialize(de::IntoDeserializer::into_deserializer(key))
        } else {
            Err(de::Error::custom(format_args!(
                "unknown field `{key}`, expected {}",
                OneOf(self.keys)
            )))
        }
    }
}

/// serde's own wording of the accepted keys (`de::Error::unknown_field` wants them static).
struct OneOf<'k>(&'k [&'static str]);

impl fmt::Display for OneOf<'_> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.0 {
            [one] => write!(f, "`{one}`"),
            [a, b] => write!(f, "`{a}` or `{b}`"),
            many => {
                f.write_str("one of ")?;
                for (i, key) in many.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "`{key}`")?;
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use serde::Serialize;
    use serde::de::DeserializeOwned;

    use crate::case::bed::Column;
    use crate::case::common::{Numerics, Shock};
    use crate::case::{CmpPicCase, DemCase, GasCase, InfiltrationCase};

    /// The keys a table accepts, in order, as its unknown-key message lists them.
    fn accepted<T: DeserializeOwned>() -> Vec<String> {
        let message = toml::from_str::<T>("zzz = 1").err().unwrap().to_string();
        let list = message
            .split("expected ")
            .nth(1)
            .unwrap()
            .lines()
            .next()
            .unwrap();
        list.split('`')
            .skip(1)
            .step_by(2)
            .map(String::from)
            .collect()
    }

    /// The keys a table writes, in order.
    fn written<T: Serialize>(table: &T) -> Vec<String> {
        let text = toml::to_string(table).unwrap();
        text.lines()
            .filter_map(|l| l.split_once(" = ").map(|(k, _)| k.to_string()))
            .collect()
    }

    /// Every model's table writes exactly the keys it accepts, in the same order (so the
    /// key groups named for `Without` are the fields typed by the model's slots).
    fn same_keys<T: Serialize + DeserializeOwned>(table: T, expected: &[&str]) {
        assert_eq!(accepted::<T>(), expected);
        assert_eq!(written(&table), expected);
    }

    #[test]
    fn each_model_accepts_and_writes_its_own_keys() {
        let bed = [
            "dimension",
            "length",
            "span",
            "phi0",
            "phi_2d",
            "d_min",
            "d_max",
            "d_p",
            "rho_p",
            "knee",
        ];
        // phi_2d is written where given
        let dem = Column::<DemCase> {
            phi_2d: Some(0.5),
            ..Default::default()
        };
        same_keys(dem, &bed);
        let cmp_pic = Column::<CmpPicCase> {
            phi_2d: Some(0.5),
            ..Default::default()
        };
        same_keys(
            cmp_pic,
            &[
                "dimension",
                "length",
                "upstream",
                "span",
                "phi0",
                "phi_2d",
                "phi_comp",
                "d_min",
                "d_max",
                "d_p",
                "rho_p",
                "knee",
            ],
        );
        same_keys(Shock::<InfiltrationCase>::default(), &["mach", "P_r_bar"]);
        same_keys(
            Shock::<CmpPicCase>::default(),
            &["mach", "P_r_bar", "offset"],
        );
        same_keys(
            Numerics::<GasCase>::default(),
            &["reconstruction", "riemann", "cfl"],
        );
        same_keys(Numerics::<DemCase>::default(), &["dt_fraction", "skin"]);
        same_keys(
            Numerics::<CmpPicCase>::default(),
            &["reconstruction", "riemann", "cfl", "dt_fraction", "skin"],
        );
    }

    #[test]
    fn a_key_of_another_model_is_refused_at_its_line() {
        let text = "mach = 2.0\noffset = 0.01\n";
        let message = toml::from_str::<Shock<InfiltrationCase>>(text)
            .err()
            .unwrap()
            .to_string();
        assert!(message.contains("line 2, column 1"), "{message}");
        assert!(
            message.contains("unknown field `offset`, expected `mach` or `P_r_bar`"),
            "{message}"
        );
        let shock: Shock<CmpPicCase> = toml::from_str(text).unwrap();
        assert_eq!((shock.mach, shock.offset), (2.0, 0.01));
    }

    #[test]
    fn missing_keys_take_the_models_defaults() {
        let dem: Column<DemCase> = toml::from_str("phi0 = 0.55").unwrap();
        let cmp_pic: Column<CmpPicCase> = toml::from_str("phi0 = 0.55").unwrap();
        assert_eq!(
            (dem.phi0, dem.length, dem.span.clone()),
            (0.55, 0.5, vec![0.02])
        );
        assert_eq!(
            (cmp_pic.phi0, cmp_pic.length, cmp_pic.upstream),
            (0.55, 0.1, 0.02)
        );
    }
}
