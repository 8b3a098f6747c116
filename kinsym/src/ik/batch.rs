//! Batches of IK queries for `kinsym ik --targets` and the benchmark: the target file format
//! and the summary of a batch (solve rate, time statistics).

use serde_json::Value;

/// Reads a JSON array of targets: each a matrix (array of rows), a flat array of numbers, or an
/// object whose key `target` holds one of those. The targets' numbers, row-major.
pub fn parse_targets(text: &str) -> Result<Vec<Vec<f64>>, String> {
    let value: Value = serde_json::from_str(text)
        .map_err(|e| format!("not JSON: {e} (line {}, column {})", e.line(), e.column()))?;
    let Value::Array(items) = value else {
        return Err("expected a JSON array of targets".to_owned());
    };
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let target = match item {
                Value::Object(map) => map.get("target").ok_or_else(|| {
                    format!("target {}: an object without the key \"target\"", i + 1)
                })?,
                other => other,
            };
            let mut numbers = Vec::new();
            flatten(target, &mut numbers).map_err(|e| format!("target {}: {e}", i + 1))?;
            Ok(numbers)
        })
        .collect()
}

/// Appends the numbers of `v` (a number or nested arrays of numbers) to `out`.
fn flatten(v: &Value, out: &mut Vec<f64>) -> Result<(), String> {
    match v {
        Value::Number(n) => {
            out.push(n.as_f64().ok_or_else(|| format!("{n} is not a number kinsym reads"))?);
            Ok(())
        }
        Value::Array(items) => items.iter().try_for_each(|item| flatten(item, out)),
        other => Err(format!("{other} is not a number or an array of numbers")),
    }
}

/// Solve rate and time statistics of a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Queries.
    pub queries: usize,
    /// Queries solved.
    pub solved: usize,
    /// Solved queries that reached G = 0.
    pub extremal: usize,
    /// Mean time per query, failures included (seconds).
    pub mean: f64,
    /// Median time (seconds).
    pub median: f64,
    /// 99th percentile of the time (seconds, nearest rank).
    pub p99: f64,
}

impl Summary {
    /// The summary of queries with these times (seconds) and outcomes (`Some(extremal)` when
    /// solved).
    pub fn of(times: &[f64], outcomes: &[Option<bool>]) -> Summary {
        let mut sorted = times.to_vec();
        sorted.sort_by(f64::total_cmp);
        let rank = |p: f64| {
            if sorted.is_empty() {
                f64::NAN
            } else {
                // Nearest rank: the smallest value with at least p of the values at or below it.
                let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
                sorted[k - 1]
            }
        };
        Summary {
            queries: outcomes.len(),
            solved: outcomes.iter().filter(|o| o.is_some()).count(),
            extremal: outcomes.iter().filter(|o| **o == Some(true)).count(),
            mean: if times.is_empty() {
                f64::NAN
            } else {
                times.iter().sum::<f64>() / times.len() as f64
            },
            median: rank(0.5),
            p99: rank(0.99),
        }
    }

    /// The solve rate in [0, 1].
    pub fn rate(&self) -> f64 {
        if self.queries == 0 {
            0.0
        } else {
            self.solved as f64 / self.queries as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_come_as_matrices_flat_arrays_or_objects() {
        let text =
            r#"[[[1,0,0,0.5],[0,1,0,0],[0,0,1,0.2],[0,0,0,1]], [1,2,3], {"target": [[4,5]]}]"#;
        let t = parse_targets(text).unwrap();
        assert_eq!(
            t[0],
            vec![1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.2, 0.0, 0.0, 0.0, 1.0]
        );
        assert_eq!(t[1], vec![1.0, 2.0, 3.0]);
        assert_eq!(t[2], vec![4.0, 5.0]);
        assert!(parse_targets("{}").unwrap_err().contains("array"));
        assert!(parse_targets(r#"[{"pose": 1}]"#).unwrap_err().contains("target 1"));
        assert!(parse_targets(r#"[[1, "x"]]"#).unwrap_err().contains("target 1"));
        assert!(parse_targets("[1,").unwrap_err().contains("line 1"));
    }

    #[test]
    fn the_summary_counts_and_ranks() {
        let times: Vec<f64> = (1..=200).map(f64::from).collect();
        let mut outcomes = vec![Some(true); 200];
        outcomes[0] = None;
        outcomes[1] = Some(false);
        let s = Summary::of(&times, &outcomes);
        assert_eq!((s.queries, s.solved, s.extremal), (200, 199, 198));
        assert_eq!(s.mean, 100.5);
        // Nearest rank: the 100th and the 198th of 200 sorted values.
        assert_eq!((s.median, s.p99), (100.0, 198.0));
        assert!((s.rate() - 0.995).abs() < 1e-15);
    }
}
