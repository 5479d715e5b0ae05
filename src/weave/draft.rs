//! The draft model: how a loom is set up (threading; tie-up and treadling, or a liftplan; the
//! shed) and the yarns (colour, spacing, thickness of each end and pick), and the weaving rule
//! that turns it into a drawdown.
//!
//! The rule: on pick j the loom moves a set of shafts — the liftplan's row j, or the union of the
//! tie-up columns of the treadles pressed on pick j. With a rising shed the moved shafts rise and
//! warp end i lies on top of pick j when one of its shafts is moved; with a sinking shed they sink
//! and end i is on top when none of its shafts is moved. An end on no shaft is never lifted.

/// Shaft and treadle numbers, 1-based as in WIF.
pub type Number = u32;

/// How the shafts are chosen on each pick.
#[derive(Clone, Debug, PartialEq)]
pub enum Lift {
    /// A tie-up (per treadle, the shafts it moves) and a treadling (per pick, the treadles).
    Treadles {
        /// Per treadle (index t = treadle t + 1), the shafts it is tied to.
        tieup: Vec<Vec<Number>>,
        /// Per pick, the treadles pressed (empty: none).
        treadling: Vec<Vec<Number>>,
    },
    /// Per pick, the shafts moved.
    Liftplan(Vec<Vec<Number>>),
}

/// The yarns of one direction (warp ends or weft picks), one entry per thread.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Yarns {
    /// Colour of each thread as sRGB in [0, 1], when the draft gives one.
    pub colors: Vec<Option<[f32; 3]>>,
    /// Centre-to-centre spacing of each thread in mm, when the draft gives it.
    pub spacing: Option<Vec<f64>>,
    /// Visible width of each thread in mm, when the draft gives it.
    pub thickness: Option<Vec<f64>>,
}

/// A weaving draft.
#[derive(Clone, Debug, PartialEq)]
pub struct Draft {
    /// Number of shafts.
    pub shafts: usize,
    /// Number of treadles (0 for a liftplan).
    pub treadles: usize,
    /// Rising shed (moved shafts rise) or sinking shed (they sink).
    pub rising: bool,
    /// Per warp end, its shafts (empty: the end is on no shaft).
    pub threading: Vec<Vec<Number>>,
    /// The shafts of each pick.
    pub lift: Lift,
    /// The warp ends' yarns.
    pub warp: Yarns,
    /// The weft picks' yarns.
    pub weft: Yarns,
}

/// Where in a draft a problem lies: the reader that built the draft names it (a line of a WIF
/// file, a key path of a Lua table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// Warp end i (0-based) of the threading.
    Threading(usize),
    /// Treadle t (0-based) of the tie-up.
    Tieup(usize),
    /// Pick j (0-based) of the treadling.
    Treadling(usize),
    /// Pick j (0-based) of the liftplan.
    Liftplan(usize),
}

/// A contradiction inside a draft, with where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Where.
    pub place: Place,
    /// What.
    pub message: String,
}

/// The woven pattern: for each pick (row) and end (column), whether the warp lies on top.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawdown {
    /// Number of warp ends (columns).
    pub ends: usize,
    /// Number of picks (rows).
    pub picks: usize,
    /// Row-major, `picks` rows of `ends`: `true` where the warp is on top.
    pub warp_up: Vec<bool>,
}

impl Drawdown {
    /// Whether end `i` lies on top of pick `j` (0-based).
    pub fn up(&self, i: usize, j: usize) -> bool {
        self.warp_up[j * self.ends + i]
    }

    /// The drawdown as rows of 0/1 (1 = warp on top), pick 1 first.
    pub fn rows(&self) -> Vec<Vec<u8>> {
        self.warp_up
            .chunks(self.ends.max(1))
            .map(|r| r.iter().map(|&b| u8::from(b)).collect())
            .collect()
    }
}

impl Draft {
    /// Number of warp ends.
    pub fn ends(&self) -> usize {
        self.threading.len()
    }

    /// Number of picks.
    pub fn picks(&self) -> usize {
        match &self.lift {
            Lift::Treadles { treadling, .. } => treadling.len(),
            Lift::Liftplan(rows) => rows.len(),
        }
    }

    /// Checks that every shaft and treadle named exists (shafts in 1..=shafts, treadles in
    /// 1..=treadles); the first contradiction found.
    pub fn check(&self) -> Result<(), Problem> {
        let shafts = |place, list: &[Number], what: &str| match list
            .iter()
            .find(|&&s| s == 0 || s as usize > self.shafts)
        {
            Some(&s) => Err(Problem {
                place,
                message: format!(
                    "{what} shaft {s}, but the loom has {} shaft{} (1 to {})",
                    self.shafts,
                    if self.shafts == 1 { "" } else { "s" },
                    self.shafts
                ),
            }),
            None => Ok(()),
        };
        for (i, s) in self.threading.iter().enumerate() {
            shafts(Place::Threading(i), s, "threaded on")?;
        }
        match &self.lift {
            Lift::Treadles { tieup, treadling } => {
                for (t, s) in tieup.iter().enumerate() {
                    shafts(Place::Tieup(t), s, "tied to")?;
                }
                for (j, ts) in treadling.iter().enumerate() {
                    if let Some(&t) = ts.iter().find(|&&t| t == 0 || t as usize > self.treadles) {
                        return Err(Problem {
                            place: Place::Treadling(j),
                            message: format!(
                                "treadle {t} does not exist (the loom has {} treadle{})",
                                self.treadles,
                                if self.treadles == 1 { "" } else { "s" }
                            ),
                        });
                    }
                }
            }
            Lift::Liftplan(rows) => {
                for (j, s) in rows.iter().enumerate() {
                    shafts(Place::Liftplan(j), s, "lifts")?;
                }
            }
        }
        Ok(())
    }

    /// The shafts moved on pick `j`, as flags indexed by shaft number (index 0 unused).
    pub fn moved(&self, j: usize) -> Vec<bool> {
        let mut out = vec![false; self.shafts + 1];
        let mut mark = |s: Number| {
            if let Some(f) = out.get_mut(s as usize) {
                *f = true;
            }
        };
        match &self.lift {
            Lift::Treadles { tieup, treadling } => {
                for &t in &treadling[j] {
                    for &s in tieup.get(t as usize - 1).map_or(&[][..], |v| v) {
                        mark(s);
                    }
                }
            }
            Lift::Liftplan(rows) => rows[j].iter().for_each(|&s| mark(s)),
        }
        out
    }

    /// The drawdown by the weaving rule (see the module docs). The draft must have passed
    /// [`Draft::check`]; out-of-range numbers are ignored rather than trusted.
    pub fn drawdown(&self) -> Drawdown {
        let (ends, picks) = (self.ends(), self.picks());
        let mut warp_up = Vec::with_capacity(ends * picks);
        for j in 0..picks {
            let moved = self.moved(j);
            let is_moved = |s: &Number| moved.get(*s as usize).copied().unwrap_or(false);
            for shafts in &self.threading {
                let up = if shafts.is_empty() {
                    false
                } else if self.rising {
                    shafts.iter().any(is_moved)
                } else {
                    !shafts.iter().any(is_moved)
                };
                warp_up.push(up);
            }
        }
        Drawdown {
            ends,
            picks,
            warp_up,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draft(threading: Vec<Vec<Number>>, lift: Lift, rising: bool) -> Draft {
        Draft {
            shafts: 4,
            treadles: 4,
            rising,
            threading,
            lift,
            warp: Yarns::default(),
            weft: Yarns::default(),
        }
    }

    #[test]
    fn a_sinking_shed_inverts_ends_on_shafts_but_not_ends_on_none() {
        // Straight draw on 3 shafts plus an end on no shaft; a liftplan lifting shaft 1, then 2+3.
        let lift = Lift::Liftplan(vec![vec![1], vec![2, 3]]);
        let th = vec![vec![1], vec![2], vec![3], vec![]];
        let rising = draft(th.clone(), lift.clone(), true).drawdown();
        assert_eq!(rising.rows(), vec![vec![1, 0, 0, 0], vec![0, 1, 1, 0]]);
        let sinking = draft(th, lift, false).drawdown();
        assert_eq!(sinking.rows(), vec![vec![0, 1, 1, 0], vec![1, 0, 0, 0]]);
    }

    #[test]
    fn contradictions_name_their_place() {
        let lift = Lift::Treadles {
            tieup: vec![vec![1], vec![5]],
            treadling: vec![vec![1]],
        };
        let p = draft(vec![vec![1]], lift, true).check().unwrap_err();
        assert_eq!(p.place, Place::Tieup(1));
        let lift = Lift::Treadles {
            tieup: vec![vec![1]],
            treadling: vec![vec![1], vec![1, 7]],
        };
        let p = draft(vec![vec![1]], lift, true).check().unwrap_err();
        assert_eq!(p.place, Place::Treadling(1));
        assert!(p.message.contains("treadle 7"), "{}", p.message);
    }
}
