//! Sweeps: scene keys given several values (`--set key=v1,v2,...`, or a Python dict of
//! lists) and the parameter points they make — the cartesian product of the values of every
//! key, the first key varying slowest, or (`--zip`) the k-th values of every key together.
use super::RunSpec;
use crate::error::{Error, Result};

/// The values of `v1,v2,...`: split at the commas outside brackets, braces and quotes, so
/// that a TOML array (`[1.0, 2.0]`) or a string with a comma stays one value.
pub(crate) fn split_values(text: &str) -> Vec<String> {
    let (mut out, mut cur) = (Vec::new(), String::new());
    let (mut depth, mut quote) = (0i32, None::<char>);
    for c in text.chars() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

/// Keys with their values, in order; a key with one value is set in every point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sweep {
    pub keys: Vec<(String, Vec<String>)>,
    /// The swept keys change together (the k-th values of each make point k: both piers'
    /// positions for a gap), instead of every combination.
    pub zipped: bool,
}

impl Sweep {
    /// From `--set` pairs (key, `v1,v2,...`); a key given twice is an error.
    pub fn from_pairs(pairs: &[(String, String)]) -> Result<Sweep> {
        let mut keys: Vec<(String, Vec<String>)> = Vec::new();
        for (k, v) in pairs {
            if keys.iter().any(|(seen, _)| seen == k) {
                return Err(Error::arg(
                    "--set",
                    format!("{k}={v}"),
                    "each key once (give all its values in one --set, separated by commas)",
                ));
            }
            let values = split_values(v);
            if values.iter().any(String::is_empty) {
                return Err(Error::arg(
                    k,
                    v,
                    "one or more TOML values separated by commas, none empty",
                ));
            }
            keys.push((k.clone(), values));
        }
        Ok(Sweep {
            keys,
            zipped: false,
        })
    }

    /// The same keys, swept together: every swept key must have the same number of values.
    pub fn zipped(mut self) -> Result<Sweep> {
        let counts: Vec<(String, usize)> = self
            .keys
            .iter()
            .filter(|(_, v)| v.len() > 1)
            .map(|(k, v)| (k.clone(), v.len()))
            .collect();
        if counts.windows(2).any(|w| w[0].1 != w[1].1) {
            let said: Vec<String> = counts.iter().map(|(k, n)| format!("{k}: {n}")).collect();
            return Err(Error::arg(
                "--zip",
                said.join(", "),
                "the same number of values for every swept key",
            ));
        }
        self.zipped = true;
        Ok(self)
    }

    /// The keys with more than one value (the swept parameters).
    pub fn swept(&self) -> Vec<&str> {
        self.keys
            .iter()
            .filter(|(_, v)| v.len() > 1)
            .map(|(k, _)| k.as_str())
            .collect()
    }

    /// Every parameter point: one (key, value) per key, the first key varying slowest.
    pub(crate) fn points(&self) -> Vec<Vec<(String, String)>> {
        if self.zipped {
            let n = self.keys.iter().map(|(_, v)| v.len()).max().unwrap_or(1);
            return (0..n)
                .map(|k| {
                    self.keys
                        .iter()
                        .map(|(key, v)| (key.clone(), v[if v.len() > 1 { k } else { 0 }].clone()))
                        .collect()
                })
                .collect();
        }
        let mut points = vec![Vec::new()];
        for (key, values) in &self.keys {
            points = points
                .into_iter()
                .flat_map(|p| {
                    values.iter().map(move |v| {
                        let mut q = p.clone();
                        q.push((key.clone(), v.clone()));
                        q
                    })
                })
                .collect();
        }
        points
    }

    /// The runs: for each point, seeds `first .. first + n`.
    pub fn specs(&self, first_seed: u64, seeds: usize) -> Vec<RunSpec> {
        self.points()
            .iter()
            .flat_map(|p| super::seed_specs(first_seed, seeds, p))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(v: &[(&str, &str)]) -> Vec<(String, String)> {
        v.iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    #[test]
    fn values_split_outside_brackets_and_quotes() {
        assert_eq!(split_values("2, 4,8"), ["2", "4", "8"]);
        assert_eq!(split_values("[1, 2],[3]"), ["[1, 2]", "[3]"]);
        assert_eq!(split_values("\"a,b\",'c'"), ["\"a,b\"", "'c'"]);
        assert_eq!(split_values("{ x = 1, y = 2 }"), ["{ x = 1, y = 2 }"]);
        assert_eq!(split_values("5"), ["5"]);
    }

    #[test]
    fn points_are_the_product_first_key_slowest() {
        let s = Sweep::from_pairs(&pairs(&[("a", "1,2"), ("b", "x"), ("c", "3,4,5")])).unwrap();
        assert_eq!(s.swept(), ["a", "c"]);
        let p = s.points();
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], pairs(&[("a", "1"), ("b", "x"), ("c", "3")]));
        assert_eq!(p[1], pairs(&[("a", "1"), ("b", "x"), ("c", "4")]));
        assert_eq!(p[5], pairs(&[("a", "2"), ("b", "x"), ("c", "5")]));
        let specs = s.specs(10, 2);
        assert_eq!(specs.len(), 12);
        assert_eq!((specs[0].seed, specs[1].seed, specs[2].seed), (10, 11, 10));
        assert_eq!(specs[2].overrides, p[1]);
        assert_eq!(
            Sweep::default().points(),
            vec![Vec::<(String, String)>::new()]
        );
    }

    #[test]
    fn zipped_keys_change_together() {
        let s = Sweep::from_pairs(&pairs(&[("a", "-2,-3"), ("b", "x"), ("c", "2,3")]))
            .unwrap()
            .zipped()
            .unwrap();
        let p = s.points();
        assert_eq!(p.len(), 2);
        assert_eq!(p[1], pairs(&[("a", "-3"), ("b", "x"), ("c", "3")]));
        let e = Sweep::from_pairs(&pairs(&[("a", "1,2"), ("c", "1,2,3")]))
            .unwrap()
            .zipped()
            .unwrap_err();
        assert!(e.to_string().contains("a: 2, c: 3"), "{e}");
    }

    #[test]
    fn a_key_twice_or_an_empty_value_is_refused() {
        let e = Sweep::from_pairs(&pairs(&[("a", "1"), ("a", "2")])).unwrap_err();
        assert!(e.to_string().contains("a=2"), "{e}");
        let e = Sweep::from_pairs(&pairs(&[("a", "1,,2")])).unwrap_err();
        assert!(e.to_string().contains("1,,2"), "{e}");
    }
}
