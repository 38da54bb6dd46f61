//! The grid solver (FLIP and APIC) on the Martin & Moyce 1952 / Koshizuka & Oka 1996 dam break of
//! `dam_break_martin_moyce.rs`: the same quasi-2D slab (a = 0.12 m, 8 cells deep, free-slip walls), 12, 24 and
//! 36 cells across a, nothing fitted. Asserts the measured deviations as regression bounds, convergence, no
//! particle outside the tank, and the liquid volume the grid sees within 1 % of the initial one. Plots the fronts
//! with DFSPH's at 24 across: `target/validation/flip_dam_break_martin_moyce.png`.

mod common;
#[path = "common/martin_moyce.rs"]
mod martin_moyce;

use common::{Series, plot, read_csv_pairs};
use martin_moyce::{Run, Setup, interpolate, max_deviation, simulate, up_to};
use meniscus_sph::{FlipParams, FlipTransfer};
use plotters::style::{BLACK, BLUE, CYAN, GREEN, MAGENTA, RED, RGBColor};

const ORANGE: RGBColor = RGBColor(255, 152, 0);

/// (Martin & Moyce T < 1, Martin & Moyce 1 ≤ T ≤ 3, Koshizuka & Oka T ≤ 3): largest |deviation| and its sign.
fn deviations(run: &Run) -> [(f64, f64); 3] {
    let t_max = run.series.last().unwrap().0;
    let mm = read_csv_pairs("martin_moyce_1952_surge_front.csv");
    let ko = up_to(read_csv_pairs("koshizuka_oka_1996_surge_front.csv"), t_max);
    [
        max_deviation(&run.series, &mm, 0.0..=0.999_999),
        max_deviation(&run.series, &mm, 1.0..=3.0),
        max_deviation(&run.series, &ko, 0.0..=3.0),
    ]
}

fn grid_setup(across: usize, transfer: FlipTransfer) -> Setup {
    Setup { grid: Some(FlipParams { transfer, ..FlipParams::default() }), ..Setup::validation(across) }
}

/// Largest change of Z between two runs over T ≤ 3.
fn change(a: &Run, b: &Run, reference: &[(f64, f64)]) -> f64 {
    reference
        .iter()
        .filter(|&&(t, _)| t <= 3.0)
        .map(|&(t, _)| (interpolate(&a.series, t) - interpolate(&b.series, t)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn grid_solver_dam_break_against_martin_moyce_and_koshizuka_oka() {
    let reference = read_csv_pairs("martin_moyce_1952_surge_front.csv");
    let t_end = reference.last().unwrap().0 + 0.1;
    let ko = up_to(read_csv_pairs("koshizuka_oka_1996_surge_front.csv"), t_end);
    // Regression bounds a little above the values measured when they were set (docs/validation.md).
    let bounds = [
        (FlipTransfer::Flip, [(12, [0.125, 0.16, 0.135]), (24, [0.16, 0.19, 0.155]), (36, [0.165, 0.2, 0.16])]),
        (FlipTransfer::Apic, [(12, [0.16, 0.22, 0.27]), (24, [0.2, 0.245, 0.265]), (36, [0.2, 0.25, 0.265])]),
    ];
    let dfsph = simulate(&Setup::validation(24), t_end, 1.2);
    let mut plotted = Vec::new();
    let mut failures = Vec::new();
    for (transfer, levels) in bounds {
        let runs: Vec<Run> =
            levels.iter().map(|&(across, _)| simulate(&grid_setup(across, transfer), t_end, 1.2)).collect();
        for ((across, bound), run) in levels.iter().zip(&runs) {
            let d = deviations(run);
            let pct = |(w, s): (f64, f64)| format!("{:.1} % ({:+.1} %)", w * 100.0, s * 100.0);
            println!(
                "{transfer:?}, {across} cells across ({} markers): Martin & Moyce T < 1 {}, 1 ≤ T ≤ 3 {}; Koshizuka & \
                 Oka {}; pushed out of walls {} marker-steps ({:.3} %)",
                run.particles,
                pct(d[0]),
                pct(d[1]),
                pct(d[2]),
                run.guarded,
                100.0 * run.guarded as f64 / run.particle_steps as f64
            );
            if run.outside > 0 {
                failures.push(format!("{transfer:?} {across} across: {} markers left the tank", run.outside));
            }
            for (k, name) in ["Martin & Moyce T < 1", "Martin & Moyce 1 ≤ T ≤ 3", "Koshizuka & Oka"].iter().enumerate()
            {
                if d[k].0 >= bound[k] {
                    failures.push(format!("{transfer:?} {across} across: {name} {}", pct(d[k])));
                }
            }
        }
        let (coarse, finer) = (change(&runs[0], &runs[1], &reference), change(&runs[1], &runs[2], &reference));
        println!("{transfer:?}: largest change of Z over T ≤ 3, 12 → 24 across {coarse:.3}, 24 → 36 across {finer:.3}");
        if finer >= coarse {
            failures.push(format!("{transfer:?} not converging: {coarse:.3} from 12 to 24, {finer:.3} from 24 to 36"));
        }
        plotted.push((transfer, runs));
    }
    let flip = &plotted[0].1;
    let apic = &plotted[1].1;
    let png = plot(
        "flip_dam_break_martin_moyce.png",
        "Dam break surge front: FLIP and APIC against DFSPH and the experiments (nothing fitted)",
        "T = t sqrt(2g/a)",
        "Z = z/a",
        &[
            Series { label: "FLIP, 12 across", points: &flip[0].series, color: MAGENTA, markers: false },
            Series { label: "FLIP, 24 across", points: &flip[1].series, color: BLUE, markers: false },
            Series { label: "FLIP, 36 across", points: &flip[2].series, color: CYAN, markers: false },
            Series { label: "APIC, 24 across", points: &apic[1].series, color: ORANGE, markers: false },
            Series { label: "DFSPH, 24 across", points: &dfsph.series, color: BLACK, markers: false },
            Series { label: "Martin & Moyce 1952", points: &reference, color: RED, markers: true },
            Series { label: "Koshizuka & Oka 1996", points: &ko, color: GREEN, markers: true },
        ],
    );
    println!("plot: {}", png.display());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
