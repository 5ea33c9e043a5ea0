//! The two-matrix eigenvalue kernel (`eig::eigenvalues_pair_in_place`) and the CPU screen that
//! uses it give the one-matrix kernel's bits on the screen's own state matrices: the shipped
//! Goland, Loring and Pazy wings (3 and 6 modes, SQU and unsteady: orders 6 to 24) at
//! consecutive speeds, as `goland_doe` screens them.

mod common;

use barchain::aero::StripTheory;
use barchain::eig::{self, EigError};
use barchain::flutter::Flow;
use barchain::screen::{ScaledModel, ScreenPoint};
use barchain::WingModel;

/// The one-matrix kernel on `a`: its result and eigenvalues as bits.
fn single(a: &[f64], n: usize) -> (Result<usize, EigError>, Vec<u64>) {
    let (mut a, mut re, mut im) = (a.to_vec(), vec![0.0; n], vec![0.0; n]);
    let r = eig::eigenvalues_in_place(&mut a, n, &mut re, &mut im);
    (r, re.iter().chain(&im).map(|v| v.to_bits()).collect())
}

fn scaled_models() -> Vec<(String, ScaledModel)> {
    let mut out = Vec::new();
    for name in ["goland", "loring", "pazy"] {
        for modes in ["3", "6"] {
            let wing = WingModel::build(&common::case(name, &[&format!("analysis.modes={modes}")]), StripTheory::Sst).expect("wing builds");
            for flow in [Flow::Squ, Flow::Unsteady] {
                out.push((format!("{name}, {modes} modes, {flow:?}"), ScaledModel::new(&wing.model, flow).expect("scales")));
            }
        }
    }
    out
}

#[test]
fn pairs_of_consecutive_speeds_give_the_single_kernel_s_bits() {
    let speeds = common::speeds(2.0, 400.0, 2.0);
    for (what, scaled) in scaled_models() {
        let n = scaled.state_size();
        let matrices: Vec<Vec<f64>> = speeds.iter().map(|&u| scaled.state_matrix(u).transpose().as_slice().to_vec()).collect();
        for (k, two) in matrices.chunks_exact(2).enumerate() {
            let [mut a0, mut a1] = [two[0].clone(), two[1].clone()];
            let [mut re0, mut re1, mut im0, mut im1] = [(); 4].map(|()| vec![0.0; n]);
            let [r0, r1] = eig::eigenvalues_pair_in_place([&mut a0, &mut a1], n, [&mut re0, &mut re1], [&mut im0, &mut im1]);
            let got = |r, re: &[f64], im: &[f64]| (r, re.iter().chain(im).map(|v| v.to_bits()).collect::<Vec<_>>());
            assert_eq!(got(r0, &re0, &im0), single(&two[0], n), "{what}: U = {}", speeds[2 * k]);
            assert_eq!(got(r1, &re1, &im1), single(&two[1], n), "{what}: U = {}", speeds[2 * k + 1]);
        }
    }
}

#[test]
fn the_screen_gives_the_single_kernel_s_points_and_stops_where_told() {
    let speeds = common::speeds(2.0, 400.0, 2.0);
    for (what, scaled) in scaled_models() {
        let n = scaled.state_size();
        let want: Vec<ScreenPoint> = speeds
            .iter()
            .map(|&u| {
                let (mut a, mut re, mut im) = (scaled.state_matrix(u).transpose().as_slice().to_vec(), vec![0.0; n], vec![0.0; n]);
                match eig::eigenvalues_in_place(&mut a, n, &mut re, &mut im) {
                    Ok(_) => ScreenPoint::from_scaled_eigenvalues(re.into_iter().zip(im), scaled.omega_ref_rad_s),
                    Err(_) => ScreenPoint::unconverged(),
                }
            })
            .collect();
        // NaN-free comparison: every point here converges.
        assert!(want.iter().all(|p| p.converged), "{what}");
        assert_eq!(scaled.screen(&speeds), want, "{what}");
        // A stop on the first point, on the first and on the second of a pair, at the end.
        for stop_at in [0, 1, 2, 3, 4, speeds.len() - 1] {
            let mut points = Vec::new();
            let done = scaled.screen_until(&speeds, &mut points, |p| *p == want[stop_at]);
            assert_eq!((done, &points[..]), (stop_at + 1, &want[..=stop_at]), "{what}: stop at {stop_at}");
        }
    }
}
