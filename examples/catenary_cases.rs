//! Prints the turbine mooring line's catenary solution at five spans as CSV, for
//! `python/tests/test_catenary_moorpy.py` to compare with MoorPy.
//!
//! Columns: XF,ZF,L,w,EA,HF,VF,LB (m, m, m, N/m, N, N, N, m), a header line first. Values are
//! printed with Rust's shortest round-trip formatting, so they parse back to the same f64.

use dual_rotor_oct::physics::mooring::catenary::{solve, CatenaryLine};

/// Unstretched length [m], wet weight (46 − 20.6 kg/m)·g rounded [N/m], EA [N].
const LINE: CatenaryLine = CatenaryLine {
    length: 607.0,
    weight_per_length: 249.0,
    axial_stiffness: 3.91e8,
    seabed_friction: 0.0,
};
/// Seabed at 325 m depth, fairlead at 75 m.
const ZF: f64 = 250.0;
/// Slack (HF = 0), two with seabed contact, one nearly lifting off, one taut and stretched.
const SPANS: [f64; 5] = [200.0, 400.0, 480.0, 530.0, 560.0];

fn main() {
    println!("XF,ZF,L,w,EA,HF,VF,LB");
    for xf in SPANS {
        let s = solve(xf, ZF, &LINE).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "{xf},{ZF},{},{},{},{},{},{}",
            LINE.length, LINE.weight_per_length, LINE.axial_stiffness, s.hf, s.vf, s.seabed_length
        );
    }
}
