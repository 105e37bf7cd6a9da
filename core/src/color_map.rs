//! Colour maps: a scalar in, an RGB triple in [0, 1] out (the course's map is one instance).

mod tables;

/// How a scalar finds its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// The course's rule (SPEC §4): linear between ascending breakpoints, colours as bytes.
    Piecewise,
    /// matplotlib's rule (`Colormap.__call__` after `Normalize`): over the range `[lo, hi]` of
    /// the two breakpoints, `p = (v - lo) / (hi - lo)`, `x = p * N` (N table entries), `x == N`
    /// becomes `N - 1`, and the colour is entry `trunc(x)`; colours are in [0, 1] as they are.
    Binned,
}

/// A colour map: the course's piecewise-linear one or a matplotlib table.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorMap {
    /// Ascending breakpoints; `colors[i]` sits at `breakpoints[i]` ([`Scheme::Piecewise`]), or
    /// the range `[lo, hi]` ([`Scheme::Binned`]).
    pub breakpoints: Vec<f64>,
    /// Colours as bytes (the course writes them so), divided by 255 when mapped
    /// ([`Scheme::Piecewise`]), or the table's entries in [0, 1] ([`Scheme::Binned`]).
    pub colors: Vec<[f64; 3]>,
    /// The lookup rule.
    pub scheme: Scheme,
    /// Binned maps only: `p` is computed on log10 of the value and of the range ends
    /// (matplotlib's `LogNorm`); a value <= 0 is clamped to the low end.
    pub log: bool,
}

/// What a scalar outside the map's range is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lookup {
    /// Inside `[first, last)`.
    Inside([f64; 3]),
    /// Outside the range (or NaN): the colour of the nearer end, and the caller decides whether
    /// that is an error (course mode) or a warning.
    Clamped([f64; 3]),
}

impl Lookup {
    /// The RGB colour in [0, 1], whether it was inside the range or clamped.
    pub fn color(self) -> [f64; 3] {
        match self {
            Lookup::Inside(c) | Lookup::Clamped(c) => c,
        }
    }
}

impl ColorMap {
    /// The course's map (SPEC §4): breakpoints 1, 2, 2.5, 3, 3.5, 4, 5, 6.
    pub fn course() -> ColorMap {
        ColorMap {
            breakpoints: vec![1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0],
            colors: vec![
                [71.0, 71.0, 219.0],
                [0.0, 0.0, 91.0],
                [0.0, 255.0, 255.0],
                [0.0, 128.0, 0.0],
                [255.0, 255.0, 0.0],
                [255.0, 96.0, 0.0],
                [107.0, 0.0, 0.0],
                [224.0, 76.0, 76.0],
            ],
            scheme: Scheme::Piecewise,
            log: false,
        }
    }

    /// A matplotlib map by its name (`viridis`, `plasma`, `inferno`, `magma`, `cividis`,
    /// `turbo`, `coolwarm`, `jet`, `gray`, each also reversed as `NAME_r`) over [0, 1]: the
    /// published 256-entry table, looked up by matplotlib's rule (see [`Scheme::Binned`]).
    pub fn matplotlib(name: &str) -> Option<ColorMap> {
        let (base, reversed) = match name.strip_suffix("_r") {
            Some(b) => (b, true),
            None => (name, false),
        };
        let table: &[[f64; 3]; 256] = match (base, reversed) {
            ("viridis", _) => &tables::VIRIDIS,
            ("plasma", _) => &tables::PLASMA,
            ("inferno", _) => &tables::INFERNO,
            ("magma", _) => &tables::MAGMA,
            ("cividis", _) => &tables::CIVIDIS,
            ("turbo", _) => &tables::TURBO,
            // matplotlib recomputes a reversed segmented map: its own table, not the reverse.
            ("coolwarm", false) => &tables::COOLWARM,
            ("coolwarm", true) => return Some(Self::binned(&tables::COOLWARM_R, false)),
            ("jet", false) => &tables::JET,
            ("jet", true) => return Some(Self::binned(&tables::JET_R, false)),
            ("gray", false) => &tables::GRAY,
            ("gray", true) => return Some(Self::binned(&tables::GRAY_R, false)),
            _ => return None,
        };
        Some(Self::binned(table, reversed))
    }

    fn binned(table: &[[f64; 3]], reversed: bool) -> ColorMap {
        let mut colors = table.to_vec();
        if reversed {
            colors.reverse();
        }
        ColorMap {
            breakpoints: vec![0.0, 1.0],
            colors,
            scheme: Scheme::Binned,
            log: false,
        }
    }

    /// matplotlib's viridis.
    pub fn viridis() -> ColorMap {
        Self::binned(&tables::VIRIDIS, false)
    }

    /// matplotlib's gray (256 levels from black to white).
    pub fn gray() -> ColorMap {
        Self::binned(&tables::GRAY, false)
    }

    /// The same map on a log10 scale (matplotlib's `LogNorm`): see [`ColorMap::lookup`]. Only
    /// for a binned map whose range is positive; the caller checks.
    pub fn log_scaled(mut self) -> ColorMap {
        self.log = true;
        self
    }

    /// The same colours over a new range `[lo, hi]` (breakpoints moved linearly).
    pub fn rescaled(&self, lo: f64, hi: f64) -> ColorMap {
        let a = self.breakpoints[0];
        let b = *self.breakpoints.last().unwrap();
        let span = if b > a { b - a } else { 1.0 };
        ColorMap {
            breakpoints: self
                .breakpoints
                .iter()
                .map(|&x| lo + (x - a) / span * (hi - lo))
                .collect(),
            colors: self.colors.clone(),
            scheme: self.scheme,
            log: self.log,
        }
    }

    /// `[first, last)` breakpoints.
    pub fn range(&self) -> (f64, f64) {
        (self.breakpoints[0], *self.breakpoints.last().unwrap())
    }

    /// Maps `v` (SPEC §4): for `lo <= v < hi`, `p = (v - lo) / (hi - lo)` and
    /// `channel = (from + p * (to - from)) / 255`. The course casts its scalar to `f32` first;
    /// callers do that (see [`crate::scene`]).
    ///
    /// A binned map follows [`Scheme::Binned`]: inside for `lo <= v <= hi`, clamped to the
    /// first or last entry outside (NaN: the first).
    pub fn lookup(&self, v: f64) -> Lookup {
        if self.scheme == Scheme::Binned {
            return self.lookup_binned(v);
        }
        let bp = &self.breakpoints;
        let last = bp.len() - 1;
        if v.is_nan() || v < bp[0] {
            return Lookup::Clamped(self.byte_color(0));
        }
        if v >= bp[last] {
            return Lookup::Clamped(self.byte_color(last));
        }
        for i in 0..last {
            if bp[i] <= v && v < bp[i + 1] {
                let p = (v - bp[i]) / (bp[i + 1] - bp[i]);
                let from = self.colors[i];
                let to = self.colors[i + 1];
                return Lookup::Inside([
                    (from[0] + p * (to[0] - from[0])) / 255.0,
                    (from[1] + p * (to[1] - from[1])) / 255.0,
                    (from[2] + p * (to[2] - from[2])) / 255.0,
                ]);
            }
        }
        Lookup::Clamped(self.byte_color(last))
    }

    fn lookup_binned(&self, v: f64) -> Lookup {
        let n = self.colors.len();
        let (lo, hi) = self.range();
        let first = self.colors[0];
        let last = self.colors[n - 1];
        if v.is_nan() {
            return Lookup::Clamped(first);
        }
        // matplotlib's Normalize: `(v - vmin) / (vmax - vmin)`; LogNorm the same on log10s.
        let p = if self.log {
            if v <= 0.0 {
                return Lookup::Clamped(first);
            }
            let (tl, th) = (lo.log10(), hi.log10());
            (v.log10() - tl) / (th - tl)
        } else {
            (v - lo) / (hi - lo)
        };
        let mut x = p * n as f64;
        if x == n as f64 {
            x = (n - 1) as f64;
        }
        if x < 0.0 || x.is_nan() {
            return Lookup::Clamped(first);
        }
        if x >= n as f64 {
            return Lookup::Clamped(last);
        }
        Lookup::Inside(self.colors[x as usize])
    }

    /// The colour drawn for position `t` in [0, 1] along the map (a scalar bar's row), in [0, 1].
    /// A binned map takes entry `trunc(t * N)` (the last for `t >= 1`), whatever its scale.
    pub fn at_fraction(&self, t: f64) -> [f64; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        if self.scheme == Scheme::Binned {
            let n = self.colors.len();
            return self.colors[((t * n as f64) as usize).min(n - 1)];
        }
        let (lo, hi) = self.range();
        self.lookup(lo + t * (hi - lo)).color()
    }

    fn byte_color(&self, i: usize) -> [f64; 3] {
        let c = self.colors[i];
        [c[0] / 255.0, c[1] / 255.0, c[2] / 255.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn course_map_hits_breakpoints_and_midpoints() {
        let m = ColorMap::course();
        assert_eq!(
            m.lookup(1.0),
            Lookup::Inside([71.0 / 255.0, 71.0 / 255.0, 219.0 / 255.0])
        );
        // Halfway between 2 (0,0,91) and 2.5 (0,255,255): (0, 127.5, 173) / 255.
        assert_eq!(
            m.lookup(2.25),
            Lookup::Inside([0.0, 127.5 / 255.0, 173.0 / 255.0])
        );
        assert!(matches!(m.lookup(6.0), Lookup::Clamped(_)));
        assert!(matches!(m.lookup(0.5), Lookup::Clamped(_)));
        assert!(matches!(m.lookup(f64::NAN), Lookup::Clamped(_)));
    }
}
