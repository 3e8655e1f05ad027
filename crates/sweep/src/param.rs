//! A parameter's values in a spec: a number, a list, an inclusive grid, or words.

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// A numeric parameter: `0.7e6`, `[0.1, 0.2]` or `{start: a, stop: b, steps: n}`.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// One value.
    Scalar(f64),
    /// Explicit values, in order.
    List(Vec<f64>),
    /// `start + i (stop - start) / (steps - 1)`, `i = 0..steps`, inclusive of both ends.
    Grid {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// Number of values (>= 1; 1 only when start == stop).
        steps: u64,
    },
    /// A word or a list of words, for a parameter written as words (`contact`).
    Words(Vec<String>),
}

impl Values {
    /// Number of values, without expanding.
    pub fn len(&self) -> u64 {
        match self {
            Values::Scalar(_) => 1,
            Values::List(v) => v.len() as u64,
            Values::Grid { steps, .. } => *steps,
            Values::Words(w) => w.len() as u64,
        }
    }

    /// Whether there are no values (an empty list or a zero-step grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Expands to the values. A grid point is `start + i (stop - start) / (steps - 1)`
    /// computed exactly, in decimal, from `start` and `stop` as written (their shortest
    /// decimals), and rounded once to the nearest double: `{start: 0.1, stop: 0.5, steps:
    /// 5}` gives 0.3, not the 0.30000000000000004 of float arithmetic, so that filtering
    /// a column on the value written finds it. (When the exact decimal does not fit 128-bit
    /// integers, as for ends 600 decades apart, the float formula is used, never
    /// accumulating a step.) The grid ends exactly at `stop`. Words have no numeric
    /// values (empty); a word parameter maps them through the registry.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Values::Words(_) => Vec::new(),
            Values::Scalar(v) => vec![*v],
            Values::List(v) => v.clone(),
            Values::Grid { start, stop, steps } => {
                let n = *steps;
                (0..n)
                    .map(|i| {
                        if i + 1 == n {
                            *stop
                        } else {
                            exact_grid_point(*start, *stop, i, n).unwrap_or_else(|| {
                                start + i as f64 * (stop - start) / (n - 1) as f64
                            })
                        }
                    })
                    .collect()
            }
        }
    }
}

/// `x` as `m * 10^e` with `m` the digits of its shortest round-trip decimal.
fn shortest_decimal(x: f64) -> Option<(i128, i32)> {
    if !x.is_finite() {
        return None;
    }
    let text = format!("{x:e}");
    let (mantissa, exp) = text.split_once('e')?;
    let exp: i32 = exp.parse().ok()?;
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: i128 = format!("{int}{frac}").parse().ok()?;
    Some((digits, exp - frac.len() as i32))
}

/// Grid point `i` of `n` between `start` and `stop`, exact in decimal and rounded once:
/// `None` when the integers involved overflow.
fn exact_grid_point(start: f64, stop: f64, i: u64, n: u64) -> Option<f64> {
    let (ms, es) = shortest_decimal(start)?;
    let (mt, et) = shortest_decimal(stop)?;
    let e = es.min(et);
    let scale =
        |m: i128, from: i32| m.checked_mul(10i128.checked_pow(u32::try_from(from - e).ok()?)?);
    let (s, t) = (scale(ms, es)?, scale(mt, et)?);
    let d = i128::from(n - 1);
    // value = (s d + i (t - s)) / d * 10^e
    let num = s
        .checked_mul(d)?
        .checked_add(t.checked_sub(s)?.checked_mul(i128::from(i))?)?;
    let (q, mut r) = (
        num.unsigned_abs() / d as u128,
        num.unsigned_abs() % d as u128,
    );
    let mut text = format!("{}{q}.", if num < 0 { "-" } else { "" });
    // 40 digits of the quotient (d <= 1e8, so at most 8 of them are leading zeros):
    // beyond the 17 that decide a double.
    for _ in 0..40 {
        if r == 0 {
            break;
        }
        r *= 10;
        text.push(char::from(b'0' + (r / d as u128) as u8));
        r %= d as u128;
    }
    text.push_str(&format!("e{e}"));
    text.parse().ok()
}

impl<'de> Deserialize<'de> for Values {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ParamVisitor)
    }
}

struct ParamVisitor;

impl<'de> Visitor<'de> for ParamVisitor {
    type Value = Values;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number, a list of numbers, a grid {start, stop, steps}, or words")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Values, E> {
        Ok(Values::Words(vec![v.to_string()]))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Values, E> {
        Ok(Values::Scalar(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Values, E> {
        Ok(Values::Scalar(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Values, E> {
        Ok(Values::Scalar(v as f64))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Values, A::Error> {
        let (mut numbers, mut words) = (Vec::new(), Vec::new());
        while let Some(item) = seq.next_element::<Item>()? {
            match item {
                Item::Number(v) => numbers.push(v),
                Item::Word(w) => words.push(w),
            }
        }
        match (numbers.is_empty(), words.is_empty()) {
            (_, true) => Ok(Values::List(numbers)),
            (true, false) => Ok(Values::Words(words)),
            (false, false) => Err(de::Error::custom(
                "a list of numbers or a list of words, not both",
            )),
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Values, A::Error> {
        let (mut start, mut stop, mut steps) = (None, None, None);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "start" => start = Some(map.next_value::<f64>()?),
                "stop" => stop = Some(map.next_value::<f64>()?),
                "steps" => steps = Some(map.next_value::<u64>()?),
                other => {
                    return Err(de::Error::custom(format!(
                        "unknown grid key `{other}`; a grid has exactly start, stop and steps"
                    )))
                }
            }
        }
        match (start, stop, steps) {
            (Some(start), Some(stop), Some(steps)) => Ok(Values::Grid { start, stop, steps }),
            _ => Err(de::Error::custom(
                "a grid needs all of start, stop and steps, e.g. {start: 0.4e6, stop: 0.9e6, steps: 11}",
            )),
        }
    }
}

/// One element of a list: a number or a word.
enum Item {
    Number(f64),
    Word(String),
}

impl<'de> Deserialize<'de> for Item {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Item;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a word")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Item, E> {
                Ok(Item::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Item, E> {
                Ok(Item::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Item, E> {
                Ok(Item::Number(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Item, E> {
                Ok(Item::Word(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_inclusive_and_exact_at_both_ends() {
        let g = Values::Grid {
            start: 0.4e6,
            stop: 0.9e6,
            steps: 11,
        };
        let v = g.values();
        assert_eq!(v.len(), 11);
        assert_eq!(v[0], 0.4e6);
        assert_eq!(v[10], 0.9e6);
        assert_eq!(v[5], 0.4e6 + 5.0 * 0.5e6 / 10.0);
    }

    #[test]
    fn grid_does_not_accumulate_a_float_step() {
        let g = Values::Grid {
            start: 0.0,
            stop: 1.0,
            steps: 1001,
        };
        for (i, v) in g.values().iter().enumerate() {
            assert_eq!(*v, i as f64 / 1000.0 * 1.0, "i = {i}");
        }
    }

    #[test]
    fn grid_values_are_the_decimals_written_not_float_noise() {
        // Float arithmetic gives 0.1 + 2 * (0.5 - 0.1) / 4 = 0.30000000000000004.
        let g = Values::Grid {
            start: 0.1,
            stop: 0.5,
            steps: 5,
        };
        assert_eq!(g.values(), vec![0.1, 0.2, 0.3, 0.4, 0.5]);
        assert_eq!(g.values()[2].to_string(), "0.3");
        // Across zero, and with ends of different magnitudes.
        let g = Values::Grid {
            start: -1.0,
            stop: 1.0,
            steps: 21,
        };
        // Each the correctly rounded (i - 10) / 10, as the decimal -0.9 ... 0.9 parses.
        let want: Vec<f64> = (0..21).map(|i| (i as f64 - 10.0) / 10.0).collect();
        assert_eq!(g.values(), want);
        let g = Values::Grid {
            start: 0.4e6,
            stop: 0.9e6,
            steps: 6,
        };
        assert_eq!(g.values(), vec![0.4e6, 0.5e6, 0.6e6, 0.7e6, 0.8e6, 0.9e6]);
        // A point with no short decimal is the correctly rounded quotient: 1/3, 2/3.
        let g = Values::Grid {
            start: 0.0,
            stop: 1.0,
            steps: 4,
        };
        assert_eq!(g.values(), vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
        // Ends too far apart for 128-bit integers: the float formula, still ending at stop.
        let g = Values::Grid {
            start: 1e-300,
            stop: 1e300,
            steps: 3,
        };
        assert_eq!(
            g.values(),
            vec![1e-300, 1e-300 + (1e300 - 1e-300) / 2.0, 1e300]
        );
    }

    #[test]
    fn lengths() {
        assert_eq!(Values::Scalar(1.0).len(), 1);
        assert!(Values::List(vec![]).is_empty());
        assert_eq!(
            Values::Grid {
                start: 1.0,
                stop: 1.0,
                steps: 1
            }
            .values(),
            vec![1.0]
        );
    }
}
