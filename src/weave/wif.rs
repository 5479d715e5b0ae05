//! The WIF reader (Weaving Information File, versions 1.0 and 1.1): from a file's sections to a
//! [`Draft`]. Read: `[WEAVING]` (Shafts, Treadles, Rising Shed), `[WARP]` and `[WEFT]` (Threads,
//! Color, Spacing, Thickness, Units), `[THREADING]`, `[TIEUP]`, `[TREADLING]`, `[LIFTPLAN]`,
//! `[COLOR PALETTE]` (Range, Entries), `[COLOR TABLE]`, `[WARP COLORS]`, `[WEFT COLORS]`,
//! `[WARP SPACING]`, `[WEFT SPACING]`, `[WARP THICKNESS]`, `[WEFT THICKNESS]`, and `[TEXT]`'s
//! Title; every other section (`[WIF]`, `[CONTENTS]`, `[NOTES]`, private ones) is skipped.
//!
//! Tolerant where real files differ: any case, `;` comments (also after a number), sparse row
//! sections (ends and picks not listed are on no shaft / press no treadle / keep the default
//! colour), several shafts per end and treadles per pick, `index,r,g,b` colour references, a
//! missing `Rising Shed` (rising), missing counts (taken from the rows). When a file has both a
//! tie-up with a treadling and a liftplan, the tie-up and treadling are used (they are the loom's).
//! Strict where a file contradicts itself: a shaft beyond `Shafts`, a treadle beyond `Treadles`,
//! an end or pick beyond `Threads`, an unknown colour, a value that is not a number, a key given
//! twice with different values. Every error is `file:line: message`.

use super::draft::{Draft, Lift, Number, Place, Yarns};
use super::ini::{self, Ini, Line, Section};
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// Most ends or picks a file may hold.
pub const MAX_THREADS: usize = 100_000;
/// Most cells (ends × picks) a drawdown may hold.
pub const MAX_CELLS: usize = 1 << 26;
/// Most shafts or treadles a loom may have.
pub const MAX_SHAFTS: usize = 4096;

/// A draft read from a WIF file, with its title.
#[derive(Clone, Debug)]
pub struct Wif {
    /// The draft.
    pub draft: Draft,
    /// `[TEXT]` Title, if any.
    pub title: Option<String>,
}

/// Reads the WIF file at `path` (errors name it as written).
pub fn read(path: &Path) -> Result<Wif> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| anyhow!("{name}: cannot read: {e}"))?;
    parse(&ini::decode(&bytes), &name)
}

/// Reads WIF text; `name` is the file name errors give.
pub fn parse(text: &str, name: &str) -> Result<Wif> {
    Reader {
        ini: Ini::parse(text),
        name,
    }
    .read()
}

struct Reader<'a> {
    ini: Ini,
    name: &'a str,
}

/// Rows of one indexed section: value lists by 0-based index, and the line of each.
struct Rows {
    values: Vec<Vec<Number>>,
    lines: Vec<usize>,
}

const USED: [&str; 17] = [
    "WEAVING",
    "WARP",
    "WEFT",
    "THREADING",
    "TIEUP",
    "TREADLING",
    "LIFTPLAN",
    "COLOR PALETTE",
    "COLOR TABLE",
    "WARP COLORS",
    "WEFT COLORS",
    "WARP SPACING",
    "WEFT SPACING",
    "WARP THICKNESS",
    "WEFT THICKNESS",
    "TEXT",
    "WIF",
];

fn get<'s>(s: Option<&'s Section>, key: &str) -> Option<&'s Line> {
    s.and_then(|s| s.get(key))
}

impl Reader<'_> {
    fn err(&self, line: usize, msg: impl std::fmt::Display) -> anyhow::Error {
        anyhow!("{}:{line}: {msg}", self.name)
    }

    fn section(&self, name: &str) -> Option<&Section> {
        self.ini.section(name)
    }

    fn read(&self) -> Result<Wif> {
        if let Some((n, text)) = self.ini.preamble.first() {
            return Err(self.err(*n, format!("expected a [SECTION] header, got {text:?}")));
        }
        for name in USED.iter().filter(|n| !["TEXT", "WIF"].contains(n)) {
            if let Some(s) = self.ini.sections.get(*name) {
                if let Some((n, text)) = s.stray.first() {
                    return Err(
                        self.err(*n, format!("expected KEY=VALUE in [{name}], got {text:?}"))
                    );
                }
                self.no_conflicts(s, name)?;
            }
        }
        let threading_s = self.section("THREADING").ok_or_else(|| {
            self.err(
                1,
                "not a weaving draft: the file has no [THREADING] section",
            )
        })?;
        let weaving = self.section("WEAVING");
        let warp_s = self.section("WARP");
        let weft_s = self.section("WEFT");
        let warp_threads = self.count(get(warp_s, "THREADS"), "[WARP] Threads", MAX_THREADS)?;
        let weft_threads = self.count(get(weft_s, "THREADS"), "[WEFT] Threads", MAX_THREADS)?;
        let shafts_decl = self.count(get(weaving, "SHAFTS"), "Shafts", MAX_SHAFTS)?;
        let treadles_decl = self.count(get(weaving, "TREADLES"), "Treadles", MAX_SHAFTS)?;
        let rising = match get(weaving, "RISING SHED") {
            None => true,
            Some(l) => self.boolean(l)?,
        };
        let threading = self.rows(
            threading_s,
            "THREADING",
            "end",
            warp_threads,
            "[WARP] Threads",
        )?;
        let ends = warp_threads.map_or(threading.values.len(), |(n, _)| n);
        let (tieup, treadling, liftplan) = (
            self.section("TIEUP"),
            self.section("TREADLING"),
            self.section("LIFTPLAN"),
        );
        let weft_limit = weft_threads;
        let (lift, lift_rows, tieup_rows) = match (tieup, treadling, liftplan) {
            (Some(tu), Some(tr), _) => {
                let tu = self.rows(tu, "TIEUP", "treadle", treadles_decl, "Treadles")?;
                let tr = self.rows(tr, "TREADLING", "pick", weft_limit, "[WEFT] Threads")?;
                (None, tr, Some(tu))
            }
            (_, _, Some(lp)) => {
                let lp = self.rows(lp, "LIFTPLAN", "pick", weft_limit, "[WEFT] Threads")?;
                (Some(()), lp, None)
            }
            (None, Some(tr), None) => {
                return Err(self.err(
                    tr.line,
                    "a [TREADLING] needs a [TIEUP] (which shafts each treadle moves), or give a [LIFTPLAN]",
                ))
            }
            (Some(tu), None, None) => {
                return Err(self.err(
                    tu.line,
                    "a [TIEUP] needs a [TREADLING] (which treadles each pick presses), or give a [LIFTPLAN]",
                ))
            }
            (None, None, None) => {
                return Err(self.err(
                    threading_s.line,
                    "no [TIEUP] with [TREADLING] and no [LIFTPLAN]: nothing says which shafts each pick moves",
                ))
            }
        };
        let picks = weft_threads.map_or(lift_rows.values.len(), |(n, _)| n);
        if ends == 0 || picks == 0 {
            return Err(self.err(threading_s.line, "the draft has no ends or no picks"));
        }
        if ends.saturating_mul(picks) > MAX_CELLS {
            return Err(self.err(
                threading_s.line,
                format!("{ends} ends × {picks} picks is more than {MAX_CELLS} cells"),
            ));
        }
        let pad = |mut r: Vec<Vec<Number>>, n: usize| {
            r.resize(n, Vec::new());
            r
        };
        let max_of =
            |rows: &[Vec<Number>]| rows.iter().flatten().copied().max().unwrap_or(0) as usize;
        let mut shafts_used = max_of(&threading.values);
        let lift = match (lift, tieup_rows.as_ref()) {
            (Some(()), _) => {
                shafts_used = shafts_used.max(max_of(&lift_rows.values));
                Lift::Liftplan(pad(lift_rows.values.clone(), picks))
            }
            (None, Some(tu)) => {
                shafts_used = shafts_used.max(max_of(&tu.values));
                let treadles = treadles_decl
                    .map_or(tu.values.len().max(max_of(&lift_rows.values)), |(n, _)| n);
                Lift::Treadles {
                    tieup: pad(tu.values.clone(), treadles),
                    treadling: pad(lift_rows.values.clone(), picks),
                }
            }
            (None, None) => unreachable!("a treadling always comes with a tie-up"),
        };
        let treadles = match &lift {
            Lift::Treadles { tieup, .. } => tieup.len(),
            Lift::Liftplan(_) => treadles_decl.map_or(0, |(n, _)| n),
        };
        let shafts = shafts_decl.map_or(shafts_used, |(n, _)| n);
        let draft = Draft {
            shafts,
            treadles,
            rising,
            threading: pad(threading.values.clone(), ends),
            lift,
            warp: self.yarns("WARP", ends)?,
            weft: self.yarns("WEFT", picks)?,
        };
        if let Err(p) = draft.check() {
            let (rows, what) = match p.place {
                Place::Threading(i) => (&threading, i),
                Place::Tieup(t) => (tieup_rows.as_ref().unwrap_or(&threading), t),
                Place::Treadling(j) | Place::Liftplan(j) => (&lift_rows, j),
            };
            let line = rows.lines.get(what).copied().unwrap_or(0);
            let decl = match p.place {
                Place::Treadling(_) => treadles_decl,
                _ => shafts_decl,
            };
            let said = decl.map_or(String::new(), |(_, l)| format!("; see line {l}"));
            return Err(self.err(line, format!("{}{said}", p.message)));
        }
        let title = get(self.section("TEXT"), "TITLE").map(|l| l.value.clone());
        Ok(Wif { draft, title })
    }

    /// A key given twice with different values is a contradiction (the same value twice is not).
    fn no_conflicts(&self, s: &Section, name: &str) -> Result<()> {
        let mut seen: BTreeMap<&str, &Line> = BTreeMap::new();
        for l in &s.lines {
            if let Some(first) = seen.get(l.key.as_str()) {
                if ini::strip_comment(&first.value) != ini::strip_comment(&l.value) {
                    return Err(self.err(
                        l.line,
                        format!(
                            "[{name}] {} is given again with another value (first on line {})",
                            l.key, first.line
                        ),
                    ));
                }
            }
            seen.insert(&l.key, l);
        }
        Ok(())
    }

    /// A count (`Threads`, `Shafts`, `Treadles`): a whole number in [0, max], with its line.
    fn count(&self, l: Option<&Line>, what: &str, max: usize) -> Result<Option<(usize, usize)>> {
        let Some(l) = l else { return Ok(None) };
        let v = ini::strip_comment(&l.value);
        match v.parse::<usize>() {
            Ok(n) if n <= max => Ok(Some((n, l.line))),
            Ok(n) => Err(self.err(
                l.line,
                format!("{what}={n} is more than Lustre reads ({max})"),
            )),
            Err(_) => Err(self.err(
                l.line,
                format!("{what}: expected a whole number, got {v:?}"),
            )),
        }
    }

    fn boolean(&self, l: &Line) -> Result<bool> {
        let v = ini::strip_comment(&l.value).to_ascii_lowercase();
        match v.as_str() {
            "true" | "yes" | "on" | "1" => Ok(true),
            "false" | "no" | "off" | "0" => Ok(false),
            _ => Err(self.err(
                l.line,
                format!("Rising Shed: expected true or false (yes/no, 1/0), got {v:?}"),
            )),
        }
    }

    /// The 1-based index a row line's key names, at most `limit` (the count and its line).
    fn index(
        &self,
        l: &Line,
        section: &str,
        what: &str,
        limit: Option<(usize, usize)>,
        count: &str,
    ) -> Result<usize> {
        let k: usize = l.key.parse().map_err(|_| {
            self.err(
                l.line,
                format!(
                    "[{section}]: expected {what} numbers as keys (1=…), got {:?}",
                    l.key
                ),
            )
        })?;
        if k == 0 {
            return Err(self.err(
                l.line,
                format!("[{section}]: {what}s are numbered from 1, got 0"),
            ));
        }
        match limit {
            Some((n, line)) if k > n => {
                Err(self.err(l.line, format!("{what} {k}, but {count}={n} (line {line})")))
            }
            None if k > MAX_THREADS => {
                Err(self.err(l.line, format!("{what} {k} is beyond {MAX_THREADS}")))
            }
            _ => Ok(k - 1),
        }
    }

    /// A comma-separated list of whole numbers; 0 and empty items mean none.
    fn numbers(&self, l: &Line) -> Result<Vec<Number>> {
        let mut out = Vec::new();
        for item in ini::strip_comment(&l.value).split(',').map(str::trim) {
            if item.is_empty() {
                continue;
            }
            match item.parse::<Number>() {
                Ok(0) => {}
                Ok(n) if (n as usize) <= MAX_SHAFTS => out.push(n),
                _ => {
                    return Err(self.err(
                        l.line,
                        format!("expected whole numbers from 0 to {MAX_SHAFTS} separated by commas, got {item:?}"),
                    ))
                }
            }
        }
        Ok(out)
    }

    /// An indexed section (threading, tie-up, treadling, liftplan) as rows.
    fn rows(
        &self,
        s: &Section,
        section: &str,
        what: &str,
        limit: Option<(usize, usize)>,
        count: &str,
    ) -> Result<Rows> {
        let mut rows = Rows {
            values: Vec::new(),
            lines: Vec::new(),
        };
        for l in &s.lines {
            let k = self.index(l, section, what, limit, count)?;
            if rows.values.len() <= k {
                rows.values.resize(k + 1, Vec::new());
                rows.lines.resize(k + 1, 0);
            }
            rows.values[k] = self.numbers(l)?;
            rows.lines[k] = l.line;
        }
        Ok(rows)
    }

    /// A real number > 0.
    fn positive(&self, l: &Line, what: &str) -> Result<f64> {
        let v = ini::strip_comment(&l.value);
        match v.parse::<f64>() {
            Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
            _ => Err(self.err(l.line, format!("{what}: expected a number > 0, got {v:?}"))),
        }
    }

    /// The colour table, sRGB in [0, 1] by index, scaled from the palette's Range.
    fn color_table(&self) -> Result<BTreeMap<usize, [f32; 3]>> {
        let palette = self.section("COLOR PALETTE");
        let (lo, hi) = match palette.and_then(|p| p.get("RANGE")) {
            None => (0.0, 255.0),
            Some(l) => {
                let v = ini::strip_comment(&l.value);
                let r: Vec<f64> = v.split(',').filter_map(|x| x.trim().parse().ok()).collect();
                match r[..] {
                    [a, b] if a < b && a.is_finite() && b.is_finite() => (a, b),
                    _ => {
                        return Err(self.err(
                            l.line,
                            format!("Range: expected min,max with min < max, got {v:?}"),
                        ))
                    }
                }
            }
        };
        let entries = self.count(palette.and_then(|p| p.get("ENTRIES")), "Entries", 1 << 20)?;
        let mut table = BTreeMap::new();
        if let Some(s) = self.section("COLOR TABLE") {
            for l in &s.lines {
                let k = self.index(
                    l,
                    "COLOR TABLE",
                    "colour",
                    entries,
                    "[COLOR PALETTE] Entries",
                )?;
                let v = ini::strip_comment(&l.value);
                let c: Vec<f64> = v
                    .split(',')
                    .map(|x| x.trim().parse().unwrap_or(f64::NAN))
                    .collect();
                let ok = c.len() == 3 && c.iter().all(|x| *x >= lo && *x <= hi);
                if !ok {
                    return Err(self.err(
                        l.line,
                        format!("colour {}: expected r,g,b each in the palette's Range [{lo}, {hi}], got {v:?}", k + 1),
                    ));
                }
                let s = |x: f64| ((x - lo) / (hi - lo)) as f32;
                table.insert(k + 1, [s(c[0]), s(c[1]), s(c[2])]);
            }
        }
        Ok(table)
    }

    /// The colour a `Color=` value or a colour row refers to (its first number).
    fn color_ref(&self, l: &Line, table: &BTreeMap<usize, [f32; 3]>) -> Result<[f32; 3]> {
        let v = ini::strip_comment(&l.value);
        let first = v.split(',').next().unwrap_or_default().trim();
        let k: usize = first
            .parse()
            .map_err(|_| self.err(l.line, format!("expected a colour number, got {v:?}")))?;
        table.get(&k).copied().ok_or_else(|| {
            if table.is_empty() {
                self.err(
                    l.line,
                    format!("colour {k}, but the file has no [COLOR TABLE]"),
                )
            } else {
                self.err(l.line, format!("colour {k} is not in the [COLOR TABLE]"))
            }
        })
    }

    /// Millimetres per unit of a `Units=` line.
    fn units(&self, l: Option<&Line>, side: &str, line_of_use: usize) -> Result<f64> {
        let Some(l) = l else {
            return Err(self.err(
                line_of_use,
                format!("spacing or thickness given, but [{side}] has no Units"),
            ));
        };
        let v = ini::strip_comment(&l.value).to_ascii_lowercase();
        match v.as_str() {
            "decipoints" => Ok(25.4 / 720.0),
            "inches" => Ok(25.4),
            "centimeters" | "centimetres" => Ok(10.0),
            _ => Err(self.err(
                l.line,
                format!("Units: expected Decipoints, Inches or Centimeters, got {v:?}"),
            )),
        }
    }

    /// Per-thread reals of `section` (`WARP SPACING`), defaulting to `default`, in mm.
    fn lengths(&self, side: &str, what: &str, n: usize) -> Result<Option<Vec<f64>>> {
        let head = self.section(side);
        let key = what.to_ascii_uppercase();
        let default = head.and_then(|h| h.get(&key));
        let rows = self.section(&format!("{side} {key}"));
        if default.is_none() && rows.is_none() {
            return Ok(None);
        }
        let use_line = default.map_or_else(|| rows.map_or(0, |r| r.line), |l| l.line);
        let mm = self.units(head.and_then(|h| h.get("UNITS")), side, use_line)?;
        let mut given: Vec<Option<f64>> = vec![None; n];
        if let Some(rows) = rows {
            let section = format!("{side} {key}");
            for l in &rows.lines {
                let k = self.thread_index(l, &section, side, head, n)?;
                given[k] = Some(self.positive(l, &format!("[{section}] {}", k + 1))?);
            }
        }
        let fallback = match default {
            Some(l) => self.positive(l, &format!("[{side}] {what}"))?,
            None => {
                let v: Vec<f64> = given.iter().flatten().copied().collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            }
        };
        Ok(Some(
            given
                .into_iter()
                .map(|g| g.unwrap_or(fallback) * mm)
                .collect(),
        ))
    }

    /// The 0-based thread of a `[WARP …]` / `[WEFT …]` per-thread line, checked against the
    /// side's `n` threads (the line of its `Threads` key, when given, for the message).
    fn thread_index(
        &self,
        l: &Line,
        section: &str,
        side: &str,
        head: Option<&Section>,
        n: usize,
    ) -> Result<usize> {
        let count = head.and_then(|h| h.get("THREADS")).map(|t| (n, t.line));
        self.index(
            l,
            section,
            "thread",
            count.or(Some((n, 0))),
            &format!("[{side}] Threads"),
        )
    }

    /// The warp's or weft's yarns: colours, spacing and thickness of `n` threads.
    fn yarns(&self, side: &str, n: usize) -> Result<Yarns> {
        let table = self.color_table()?;
        let head = self.section(side);
        let default = match head.and_then(|h| h.get("COLOR")) {
            Some(l) => Some(self.color_ref(l, &table)?),
            None => None,
        };
        let mut colors = vec![default; n];
        let section = format!("{side} COLORS");
        if let Some(s) = self.section(&section) {
            for l in &s.lines {
                let k = self.thread_index(l, &section, side, head, n)?;
                colors[k] = Some(self.color_ref(l, &table)?);
            }
        }
        Ok(Yarns {
            colors,
            spacing: self.lengths(side, "Spacing", n)?,
            thickness: self.lengths(side, "Thickness", n)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWILL: &str = "[WIF]\nVersion=1.1\n[WEAVING]\nShafts=4\nTreadles=4\nRising Shed=true\n\
        [WARP]\nThreads=4\nColor=1\n[WEFT]\nThreads=4\nColor=2\n[COLOR PALETTE]\nRange=0,999\n\
        [COLOR TABLE]\n1=0,0,999\n2=999,999,999\n[THREADING]\n1=1\n2=2\n3=3\n4=4\n\
        [TIEUP]\n1=1,2\n2=2,3\n3=3,4\n4=4,1\n[TREADLING]\n1=1\n2=2\n3=3\n4=4\n";

    #[test]
    fn a_twill_reads_with_scaled_colours() {
        let w = parse(TWILL, "t.wif").unwrap();
        assert_eq!(w.draft.ends(), 4);
        assert_eq!(w.draft.warp.colors[0], Some([0.0, 0.0, 1.0]));
        assert_eq!(w.draft.weft.colors[3], Some([1.0, 1.0, 1.0]));
        assert_eq!(
            w.draft.drawdown().rows(),
            vec![
                vec![1, 1, 0, 0],
                vec![0, 1, 1, 0],
                vec![0, 0, 1, 1],
                vec![1, 0, 0, 1]
            ]
        );
    }

    #[test]
    fn contradictions_name_the_line() {
        let bad = TWILL.replace("3=3,4\n4=4,1\n[TREADLING]", "3=3,5\n4=4,1\n[TREADLING]");
        let e = parse(&bad, "t.wif").unwrap_err().to_string();
        assert!(e.starts_with("t.wif:26: tied to shaft 5"), "{e}");
        let bad = TWILL.replace("[TREADLING]\n1=1", "[TREADLING]\n1=9");
        let e = parse(&bad, "t.wif").unwrap_err().to_string();
        assert!(e.starts_with("t.wif:29: treadle 9 does not exist"), "{e}");
    }
}
