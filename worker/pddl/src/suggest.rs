//! "Did you mean ...?": the closest declared name to a misspelt one.

/// The candidate closest to `name`, if one is close enough to be a likely typo: edit distance
/// (with transpositions) at most a third of the length, `_` and `-` and case not counted.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let target = normalize(name);
    let mut best: Option<(usize, &'a str)> = None;
    for cand in candidates {
        let norm = normalize(cand);
        if norm == target {
            return Some(cand);
        }
        let d = distance(&target, &norm);
        let limit = (target.chars().count().max(norm.chars().count()) / 3).max(1);
        let contains = norm.len() >= 3
            && target.len() >= 3
            && (norm.contains(target.as_str()) || target.contains(norm.as_str()));
        let score = if contains { d.min(limit) } else { d };
        if score <= limit && best.is_none_or(|(b, _)| score < b) {
            best = Some((score, cand));
        }
    }
    best.map(|(_, c)| c)
}

/// `did you mean `x`?` for the closest candidate, if any.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    closest(name, candidates).map(|c| format!("did you mean `{c}`?"))
}

fn normalize(s: &str) -> String {
    s.chars().map(|c| if c == '_' { '-' } else { c.to_ascii_lowercase() }).collect()
}

/// Optimal string alignment distance (Levenshtein with adjacent transpositions).
fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return n.max(m);
    }
    let mut prev2 = vec![0usize; m + 1];
    let mut prev: Vec<usize> = (0..=m).collect();
    let mut cur = vec![0usize; m + 1];
    for i in 1..=n {
        cur[0] = i;
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(prev2[j - 2] + 1);
            }
            cur[j] = v;
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[m]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(name: &str, candidates: &[&str], expected: Option<&str>) {
        assert_eq!(closest(name, candidates.iter().copied()), expected, "for {name}");
    }

    #[test]
    fn finds_typos() {
        let preds = ["holding", "clear", "on-table", "handempty", "on"];
        check("holdin", &preds, Some("holding"));
        check("hodling", &preds, Some("holding"));
        check("on_table", &preds, Some("on-table"));
        check("ONTABLE", &preds, Some("on-table"));
        check("is-holding", &preds, Some("holding"));
        check("xyz", &preds, None);
        check("at", &["at", "on"], Some("at"));
        check(
            "negative-precondition",
            &["negative-preconditions", "typing"],
            Some("negative-preconditions"),
        );
    }

    #[test]
    fn distance_counts_transpositions_once() {
        assert_eq!(distance("abcd", "abdc"), 1);
        assert_eq!(distance("", "abc"), 3);
        assert_eq!(distance("kitten", "sitting"), 3);
    }
}
