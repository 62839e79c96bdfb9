//! Behavior LO on the experiment's own inputs, without Python: replays the calls that
//! `benches/bench_localize.py record` saved from fuzzy runs and `export` wrote as text, checks
//! every result against the recorded one bit for bit (pose, quality, margin, found, cluster
//! size, candidates, hits), then times `repeats` passes over all of them.
//!
//! `cargo bench -p fuzzynav-core --bench localize_replay -- <calls.txt> [repeats]`; with 0
//! repeats it only checks, which is what to run under `valgrind --tool=callgrind` (the
//! binary is `target/release/deps/localize_replay-*`).

#![allow(clippy::expect_used, clippy::unwrap_used, missing_docs)]

use fuzzynav_core::grid_map::GridMap;
use fuzzynav_core::localization::{Localization, Localizer, LocalizerParams};
use fuzzynav_core::nomad200::{Nomad200, Pose};
use std::time::Instant;

struct Call {
    grid: usize,
    believed: Pose,
    sonar_m: Vec<f64>,
    ir_m: Vec<f64>,
    want: Vec<f64>,
}

fn parse(text: &str) -> (Vec<GridMap>, Vec<Call>) {
    let mut grids = Vec::new();
    let mut calls: Vec<Call> = Vec::new();
    let mut lines = text.lines();
    let num = |s: &str| s.parse::<f64>().expect("number");
    while let Some(line) = lines.next() {
        let f: Vec<&str> = line.split_whitespace().collect();
        match f.first().copied() {
            Some("grid") => {
                let (rows, cols): (usize, usize) = (f[1].parse().unwrap(), f[2].parse().unwrap());
                let mut occ = Vec::with_capacity(rows * cols);
                for _ in 0..rows {
                    occ.extend(lines.next().unwrap().split_whitespace().map(|v| v.parse::<i8>().unwrap()));
                }
                grids.push(GridMap::new(rows, cols, num(f[3]), [num(f[4]), num(f[5])], occ).expect("grid"));
            }
            Some("call") => {
                let (g, ns, ni): (usize, usize, usize) =
                    (f[1].parse().unwrap(), f[2].parse().unwrap(), f[3].parse().unwrap());
                let v: Vec<f64> = f[4..].iter().map(|s| num(s)).collect();
                calls.push(Call {
                    grid: g,
                    believed: [v[0], v[1], v[2]],
                    sonar_m: v[3..3 + ns].to_vec(),
                    ir_m: v[3 + ns..3 + ns + ni].to_vec(),
                    want: Vec::new(),
                });
            }
            Some("want") => calls.last_mut().unwrap().want = f[1..].iter().map(|s| num(s)).collect(),
            _ => {}
        }
    }
    (grids, calls)
}

fn outcome(l: &Localization) -> Vec<f64> {
    vec![
        l.pose[0],
        l.pose[1],
        l.pose[2],
        l.quality,
        l.margin,
        l.found as u8 as f64,
        l.cluster_size as f64,
        l.candidates as f64,
        l.hits as f64,
    ]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let path = args.first().expect("usage: localize_replay <calls.txt> [repeats]");
    let repeats: usize = args.get(1).map_or(3, |r| r.parse().expect("repeats"));
    let (grids, calls) = parse(&std::fs::read_to_string(path).expect("read calls"));
    let robot = Nomad200::default();
    let localizers: Vec<Localizer> =
        grids.iter().map(|g| Localizer::new(g, &robot, LocalizerParams::default()).expect("localizer")).collect();
    let mut differ = 0;
    for (n, c) in calls.iter().enumerate() {
        let got = outcome(&localizers[c.grid].localize(c.believed, &c.sonar_m, &c.ir_m).expect("localize"));
        let same = got.len() == c.want.len() && got.iter().zip(&c.want).all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            differ += 1;
            if differ <= 5 {
                eprintln!("call {n}: recorded {:?}\n          replayed {got:?}", c.want);
            }
        }
    }
    println!("{} calls on {} grids: {differ} differ from the recording", calls.len(), grids.len());
    if differ > 0 {
        std::process::exit(1);
    }
    let mut ms = Vec::new();
    for _ in 0..repeats {
        let start = Instant::now();
        for c in &calls {
            std::hint::black_box(localizers[c.grid].localize(c.believed, &c.sonar_m, &c.ir_m).expect("localize"));
        }
        ms.push(start.elapsed().as_secs_f64() * 1e3 / calls.len() as f64);
    }
    if !ms.is_empty() {
        let best = ms.iter().copied().fold(f64::INFINITY, f64::min);
        let worst = ms.iter().copied().fold(0.0, f64::max);
        println!("ms per call over {repeats} passes: best {best:.3}, worst {worst:.3}");
    }
}
