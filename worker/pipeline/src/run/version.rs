//! PDDL versions: every draft and correction is kept, numbered, with why it was made and a
//! line diff against the version before (what a minimal correction changed).

use serde::{Deserialize, Serialize};

use crate::reply::PddlPair;
use crate::run::stage::Stage;

/// One version of the domain and problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Version {
    /// Its number: 0 is the first draft (or the user's own files).
    pub number: usize,
    /// The check whose failure it corrects (`None`: the first draft).
    pub corrects: Option<Stage>,
    /// The files.
    pub files: PddlPair,
    /// The change from the previous version, per file: `-`/`+` lines with their line
    /// numbers (empty for the first version).
    pub diff: Vec<DiffLine>,
}

/// A changed line.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiffLine {
    /// `domain` or `problem`.
    pub file: String,
    /// `-` (removed: line number in the old file) or `+` (added: in the new file).
    pub op: char,
    /// The 1-based line number.
    pub line: usize,
    /// The text.
    pub text: String,
}

/// The lines removed from `old` and added in `new` (a longest-common-subsequence diff).
pub fn diff_lines(file: &str, old: &str, new: &str) -> Vec<DiffLine> {
    let a: Vec<&str> = old.lines().collect();
    let b: Vec<&str> = new.lines().collect();
    // Common prefix and suffix first: corrections are small, so the table stays small.
    let prefix = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let suffix =
        a[prefix..].iter().rev().zip(b[prefix..].iter().rev()).take_while(|(x, y)| x == y).count();
    let (a_mid, b_mid) = (&a[prefix..a.len() - suffix], &b[prefix..b.len() - suffix]);
    let (n, m) = (a_mid.len(), b_mid.len());
    let mut out = Vec::new();
    if n * m > 4_000_000 {
        // Too different to align cheaply: all old lines out, all new lines in.
        out.extend(a_mid.iter().enumerate().map(|(i, t)| line(file, '-', prefix + i + 1, t)));
        out.extend(b_mid.iter().enumerate().map(|(j, t)| line(file, '+', prefix + j + 1, t)));
        return out;
    }
    let mut lcs = vec![0u32; (n + 1) * (m + 1)];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i * (m + 1) + j] = if a_mid[i] == b_mid[j] {
                lcs[(i + 1) * (m + 1) + j + 1] + 1
            } else {
                lcs[(i + 1) * (m + 1) + j].max(lcs[i * (m + 1) + j + 1])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    while i < n || j < m {
        if i < n && j < m && a_mid[i] == b_mid[j] {
            i += 1;
            j += 1;
        } else if j < m && (i == n || lcs[i * (m + 1) + j + 1] >= lcs[(i + 1) * (m + 1) + j]) {
            out.push(line(file, '+', prefix + j + 1, b_mid[j]));
            j += 1;
        } else {
            out.push(line(file, '-', prefix + i + 1, a_mid[i]));
            i += 1;
        }
    }
    out
}

fn line(file: &str, op: char, line: usize, text: &str) -> DiffLine {
    DiffLine { file: file.to_string(), op, line, text: text.to_string() }
}

/// The versions of a run, in order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// Every version.
    pub versions: Vec<Version>,
}

impl History {
    /// Adds `files` as the next version, correcting `corrects`; returns its number.
    pub fn push(&mut self, files: PddlPair, corrects: Option<Stage>) -> usize {
        let number = self.versions.len();
        let diff = match self.versions.last() {
            Some(prev) => {
                let mut d = diff_lines("domain", &prev.files.domain, &files.domain);
                d.extend(diff_lines("problem", &prev.files.problem, &files.problem));
                d
            }
            None => Vec::new(),
        };
        self.versions.push(Version { number, corrects, files, diff });
        number
    }

    /// The latest version.
    pub fn latest(&self) -> Option<&Version> {
        self.versions.last()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_change_is_a_small_diff() {
        let old = "a\nb\nc\nd\n";
        let new = "a\nb2\nc\nd\ne\n";
        let d = diff_lines("domain", old, new);
        let ops: Vec<(char, usize, &str)> =
            d.iter().map(|l| (l.op, l.line, l.text.as_str())).collect();
        assert_eq!(ops, [('+', 2, "b2"), ('-', 2, "b"), ('+', 5, "e")]);
        assert!(diff_lines("domain", old, old).is_empty());
    }
}
