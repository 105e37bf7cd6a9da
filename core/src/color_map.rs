//! Colour maps: a scalar in, an RGB triple in [0, 1] out (the course's map is one instance).

/// A piecewise-linear colour map over ascending breakpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorMap {
    /// Ascending breakpoints; `colors[i]` sits at `breakpoints[i]`.
    pub breakpoints: Vec<f64>,
    /// Colours as bytes (the course writes them so), divided by 255 when mapped.
    pub colors: Vec<[f64; 3]>,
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
        }
    }

    /// A viridis approximation (9 stops of matplotlib's viridis) over [0, 1].
    pub fn viridis() -> ColorMap {
        let stops = [
            [68.0, 1.0, 84.0],
            [71.0, 44.0, 122.0],
            [59.0, 81.0, 139.0],
            [44.0, 113.0, 142.0],
            [33.0, 144.0, 141.0],
            [39.0, 173.0, 129.0],
            [92.0, 200.0, 99.0],
            [170.0, 220.0, 50.0],
            [253.0, 231.0, 37.0],
        ];
        let n = stops.len() - 1;
        ColorMap {
            breakpoints: (0..=n).map(|i| i as f64 / n as f64).collect(),
            colors: stops.to_vec(),
        }
    }

    /// Black to white over [0, 1].
    pub fn gray() -> ColorMap {
        ColorMap {
            breakpoints: vec![0.0, 1.0],
            colors: vec![[0.0; 3], [255.0; 3]],
        }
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
        }
    }

    /// `[first, last)` breakpoints.
    pub fn range(&self) -> (f64, f64) {
        (self.breakpoints[0], *self.breakpoints.last().unwrap())
    }

    /// Maps `v` (SPEC §4): for `lo <= v < hi`, `p = (v - lo) / (hi - lo)` and
    /// `channel = (from + p * (to - from)) / 255`. The course casts its scalar to `f32` first;
    /// callers do that (see [`crate::scene`]).
    pub fn lookup(&self, v: f64) -> Lookup {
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
