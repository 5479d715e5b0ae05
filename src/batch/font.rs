//! Text for contact sheets: the bitmap font of [`crate::film::text`], and line wrapping for the
//! cells' labels.

pub use crate::film::text::{draw, width, GLYPH};

/// Splits `text` into at most `lines` lines of at most `chars` characters, at spaces where it
/// can; the last line ends in `..` when text was cut.
pub fn wrap(text: &str, chars: usize, lines: usize) -> Vec<String> {
    let chars = chars.max(1);
    let mut out: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        let mut word: Vec<char> = word.chars().collect();
        loop {
            let used = cur.chars().count();
            let need = word.len() + usize::from(used > 0);
            if used + need <= chars {
                if used > 0 {
                    cur.push(' ');
                }
                cur.extend(word.iter());
                break;
            }
            if used > 0 {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            let rest = word.split_off(chars);
            out.push(word.iter().collect());
            word = rest;
            if word.is_empty() {
                break;
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    if out.len() > lines {
        out.truncate(lines);
        let last = out.last_mut().expect("lines ≥ 1");
        let mut kept: Vec<char> = last.chars().collect();
        kept.truncate(chars.saturating_sub(2));
        *last = kept.into_iter().collect::<String>() + "..";
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_at_spaces_and_marks_cuts() {
        assert_eq!(
            wrap("alpha_u 0.1 alpha_v 0.3", 11, 2),
            ["alpha_u 0.1", "alpha_v 0.3"]
        );
        assert_eq!(wrap("abcdefghij", 4, 3), ["abcd", "efgh", "ij"]);
        assert_eq!(wrap("a b c d e f", 3, 2), ["a b", "c.."]);
    }
}
