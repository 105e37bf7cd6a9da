//! The matplotlib colour maps against matplotlib itself (through `MESHSHOT_PYTHON`): at many
//! sample values, inside, on and between bin edges, at and beyond the ends, on a linear and a
//! log scale, each of the 18 maps' colour must equal matplotlib's float for float.

use meshshot_core::framing::MapName;
use meshshot_core::named::Named;
use std::process::Command;

const SCRIPT: &str = r#"
import sys, numpy as np
from matplotlib import colormaps
from matplotlib.colors import Normalize, LogNorm
names = sys.argv[1].split(',')
lo, hi = 0.5, 7.25
vals = list(np.linspace(lo - 0.3, hi + 0.3, 997)) + [lo, hi] + [lo + (hi - lo) * k / 256 for k in range(257)]
for name in names:
    cmap = colormaps[name]
    for log in (0, 1):
        norm = LogNorm(lo, hi) if log else Normalize(lo, hi)
        for v in vals:
            r, g, b, a = cmap(norm(np.float64(v)))
            print(name, log, repr(float(v)), repr(float(r)), repr(float(g)), repr(float(b)))
"#;

#[test]
fn every_map_equals_matplotlib_at_many_values() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (needed for matplotlib's colour maps)");
        return;
    };
    let names: Vec<&str> = MapName::NAMES
        .iter()
        .map(|(n, _)| *n)
        .filter(|n| *n != "course")
        .collect();
    assert_eq!(names.len(), 18);
    let out = Command::new(python)
        .args(["-c", SCRIPT, &names.join(",")])
        .output()
        .expect("running MESHSHOT_PYTHON");
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut checked = 0;
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        let name: MapName = f[0].parse().unwrap();
        let log = f[1] == "1";
        let v: f64 = f[2].parse().unwrap();
        let want: [f64; 3] = [
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
            f[5].parse().unwrap(),
        ];
        let mut map = name.color_map().rescaled(0.5, 7.25);
        if log {
            map = map.log_scaled();
        }
        let got = map.lookup(v).color();
        assert_eq!(got, want, "{} log={log} at {v}", f[0]);
        checked += 1;
    }
    assert_eq!(checked, 18 * 2 * (997 + 2 + 257));
}

#[test]
fn the_course_map_is_unchanged() {
    // SPEC §4 by hand: halfway between 3 (0,128,0) and 3.5 (255,255,0).
    let m = MapName::Course.color_map();
    assert_eq!(m.lookup(3.25).color(), [127.5 / 255.0, 191.5 / 255.0, 0.0]);
}
