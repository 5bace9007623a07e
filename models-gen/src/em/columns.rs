//! Column selection: comma-separated names or globs (`*` any run, `?` one character) matched
//! against a CSV header, in the order the patterns are given (header order within one glob).

use super::error::TrainError;

/// Whether `name` matches the glob `pattern` (`*` matches any run of characters, `?` one).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let s: Vec<char> = name.chars().collect();
    // Iterative matcher with backtracking to the last `*`.
    let (mut pi, mut si) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while si < s.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == s[si]) {
            pi += 1;
            si += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi, si));
            pi += 1;
        } else if let Some((sp, ss)) = star {
            pi = sp + 1;
            si = ss + 1;
            star = Some((sp, ss + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

/// Resolves a comma-separated list of names and globs against `header`; returns header indices.
///
/// A plain name must exist ([`TrainError::MissingColumn`]); a glob must match at least one
/// column ([`TrainError::NoMatch`]). Empty items (`a,,b`) are ignored.
pub fn select(spec: &str, header: &[String], path: &str) -> Result<Vec<usize>, TrainError> {
    let mut out = Vec::new();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if item.contains(['*', '?']) {
            let hits: Vec<usize> = (0..header.len())
                .filter(|&j| glob_match(item, &header[j]))
                .collect();
            if hits.is_empty() {
                return Err(TrainError::NoMatch {
                    path: path.to_owned(),
                    pattern: item.to_owned(),
                });
            }
            out.extend(hits);
        } else {
            let j =
                header
                    .iter()
                    .position(|h| h == item)
                    .ok_or_else(|| TrainError::MissingColumn {
                        path: path.to_owned(),
                        name: item.to_owned(),
                    })?;
            out.push(j);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Vec<String> {
        ["task", "ee_x", "ee_y", "base_x", "mass", "Fx"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    #[test]
    fn globs_match_like_a_shell() {
        assert!(glob_match("ee_*", "ee_pose_x"));
        assert!(glob_match("*_x", "ee_pose_x"));
        assert!(glob_match("e?_*x", "ee_pose_x"));
        assert!(glob_match("*", ""));
        assert!(!glob_match("ee_*", "base_x"));
        assert!(!glob_match("?", ""));
        assert!(glob_match("a*b*c", "aXbYbZc"));
        assert!(!glob_match("a*b*c", "aXbYbZ"));
    }

    #[test]
    fn select_keeps_pattern_order_then_header_order() {
        let h = header();
        assert_eq!(
            select("mass, ee_*,base_*", &h, "f").unwrap(),
            vec![4, 1, 2, 3]
        );
    }

    #[test]
    fn select_names_the_missing_column_and_the_empty_glob() {
        let h = header();
        let e = select("ee_*,Fz", &h, "f.csv").unwrap_err().to_string();
        assert_eq!(e, "f.csv: no column named 'Fz' in the header");
        let e = select("arm_*", &h, "f.csv").unwrap_err().to_string();
        assert_eq!(e, "f.csv: the pattern 'arm_*' matches no column");
    }
}
