//! The grey-box beam's modes (a compliant clamp and a tip body) against what does not
//! come from its frequency equation: the textbook tip-mass equation, orthogonality in the
//! mass inner product, the statically determinate beam's closed forms, the ideal beam as
//! the limit, and the finite-element rig.

mod common;
mod fe_beam;

use common::{integrate, rel};
use dynfts::beam::{self, Beam, Boundary};
use fe_beam::FeBeam;

fn steel(boundary: Boundary) -> Beam {
    Beam {
        boundary,
        ..beam::steel().beam
    }
}

/// The FE rig's compliant clamp and a tip cap, as the grey-box beam's ends.
fn rig_boundary(fe: &FeBeam) -> Boundary {
    Boundary::from_stiffness(
        fe.clamp_rotation,
        fe.clamp_translation,
        fe.tip_mass,
        fe.tip_inertia,
    )
}

fn rig() -> FeBeam {
    FeBeam::issue25_strip()
}

#[test]
fn a_tip_mass_alone_satisfies_the_textbook_frequency_equation() {
    // 1 + cos x cosh x + r x (cos x sinh x - sin x cosh x) = 0, r = M / (m L), divided
    // by cosh x so that it stays finite.
    let b = beam::steel().beam;
    for r in [0.05, 0.5, 3.0] {
        let tip_mass = r * b.mass_per_length * b.length;
        let grey = steel(Boundary {
            tip_mass,
            ..Boundary::IDEAL
        });
        let modes = grey.modes(8).unwrap();
        for (omega, mode) in &modes {
            let x = mode.beta * b.length;
            let f = 1.0 / x.cosh() + x.cos() + r * x * (x.cos() * x.tanh() - x.sin());
            assert!(f.abs() < 1e-10, "r = {r}, mode {}: residual {f}", mode.k);
            let speed = (b.ei / b.mass_per_length).sqrt();
            assert!(rel(*omega, mode.beta * mode.beta * speed) < 1e-15);
        }
        // One root per interval: the frequencies rise and none is skipped (the
        // tip-mass roots lie between the pinned-free and clamped-free ones).
        for (k, (_, mode)) in modes.iter().enumerate() {
            let x = mode.beta * b.length;
            let lo = (k as f64 + 0.25) * std::f64::consts::PI - 0.8;
            assert!(
                x > lo.max(0.0) && x < beam::beta_l(k + 1) + 1e-12,
                "r = {r}, k = {k}: {x}"
            );
        }
    }
}

#[test]
fn the_modes_are_orthonormal_in_the_mass_inner_product_with_the_tip_body() {
    let fe = rig();
    let grey = steel(rig_boundary(&fe));
    let b = grey.boundary;
    let modes = grey.modes(10).unwrap();
    for (i, (_, a)) in modes.iter().enumerate() {
        for (j, (_, c)) in modes.iter().enumerate().skip(i) {
            let beam_part = grey.mass_per_length
                * integrate(|x| a.eval(x)[0] * c.eval(x)[0], 0.0, grey.length, 200);
            let (ta, tc) = (a.eval(grey.length), c.eval(grey.length));
            let inner = beam_part + b.tip_mass * ta[0] * tc[0] + b.tip_inertia * ta[1] * tc[1];
            let want = if i == j { 1.0 } else { 0.0 };
            assert!(
                (inner - want).abs() < 1e-9,
                "({}, {}): {inner}",
                i + 1,
                j + 1
            );
        }
    }
}

#[test]
fn the_ends_hold_their_boundary_conditions() {
    let fe = rig();
    let grey = steel(rig_boundary(&fe));
    let (ei, l, b) = (grey.ei, grey.length, grey.boundary);
    let unit = (grey.mass_per_length * l).sqrt().recip();
    for (omega, mode) in grey.modes(10).unwrap() {
        // Both sides of each condition agree to 1e-9 of the larger term (or of the
        // mode's own scale of that derivative, where both are near zero).
        let close = |lhs: f64, rhs: f64, order: i32| {
            let floor = 1e-3 * unit * mode.beta.powi(order);
            (lhs - rhs).abs() <= 1e-9 * lhs.abs().max(rhs.abs()).max(floor)
        };
        let [y0, s0, c0, v0] = mode.eval(0.0);
        let [yl, sl, cl, vl] = mode.eval(l);
        let w2 = omega * omega;
        // y'(0) = EI y''(0) / k_r, y(0) = -EI y'''(0) / k_t.
        assert!(
            close(s0, ei * c0 * b.clamp_rotation_compliance, 1),
            "mode {}",
            mode.k
        );
        assert!(
            close(y0, -ei * v0 * b.clamp_translation_compliance, 0),
            "mode {}",
            mode.k
        );
        // EI y''(L) = omega^2 J y'(L), EI y'''(L) = -omega^2 M y(L).
        assert!(
            close(cl, w2 * b.tip_inertia * sl / ei, 2),
            "mode {}",
            mode.k
        );
        assert!(close(vl, -w2 * b.tip_mass * yl / ei, 3), "mode {}", mode.k);
    }
}

#[test]
fn the_modal_sums_give_the_static_closed_forms() {
    // Tip deflection per newton L^3/(3 EI) + 1/k_t + L^2/k_r, curvature at h per newton
    // (L - h)/EI and per newton metre at the tip 1/EI: the springs and the tip body
    // change the modes, not the statics.
    let fe = rig();
    let grey = steel(rig_boundary(&fe));
    let modes = grey.modes(60).unwrap();
    let (l, h) = (grey.length, 0.03);
    let tip: f64 = modes
        .iter()
        .map(|(w, m)| m.eval(l)[0].powi(2) / (w * w))
        .sum();
    let want = l.powi(3) / (3.0 * grey.ei) + 1.0 / fe.clamp_translation + l * l / fe.clamp_rotation;
    assert!(rel(tip, want) < 1e-6, "{tip} vs {want}");
    assert!(rel(grey.boundary.static_tip_compliance(l, grey.ei), want) < 1e-14);
    let curvature: f64 = modes
        .iter()
        .map(|(w, m)| m.eval(h)[2] * m.eval(l)[0] / (w * w))
        .sum();
    assert!(rel(curvature, (l - h) / grey.ei) < 2e-3, "{curvature}");
    let moment: f64 = modes
        .iter()
        .map(|(w, m)| m.eval(h)[2] * m.eval(l)[1] / (w * w))
        .sum();
    assert!(rel(moment, 1.0 / grey.ei) < 2e-2, "{moment}");
}

#[test]
fn a_nearly_ideal_boundary_gives_the_closed_form_modes() {
    let ideal = beam::steel().beam;
    let grey = steel(Boundary {
        // Each shifts omega_k by about 1e-14 (beta_k L)^n, within 1e-9 up to mode 12.
        clamp_rotation_compliance: 1e-14 * ideal.length / ideal.ei,
        clamp_translation_compliance: 1e-14 * ideal.length.powi(3) / ideal.ei,
        tip_mass: 1e-14 * ideal.mass_per_length * ideal.length,
        tip_inertia: 1e-14 * ideal.mass_per_length * ideal.length.powi(3),
    });
    let closed = ideal.modes(12).unwrap();
    for ((w, m), (w0, m0)) in grey.modes(12).unwrap().iter().zip(&closed) {
        assert!(rel(*w, *w0) < 1e-9, "mode {}", m.k);
        for x in [0.0, 0.03, 0.1, 0.17, 0.2] {
            let (a, b) = (m.eval(x), m0.eval(x));
            for d in 0..4 {
                let scale = m0.beta.powi(d as i32) / (ideal.mass_per_length * ideal.length).sqrt();
                assert!(
                    (a[d] - b[d]).abs() < 1e-7 * scale,
                    "mode {} x {x} d {d}: {} vs {}",
                    m.k,
                    a[d],
                    b[d]
                );
            }
        }
    }
    // The ideal beam's modes are the closed form itself.
    for (k, (w, m)) in closed.iter().enumerate() {
        assert_eq!(*w, ideal.natural_frequency(k + 1));
        assert_eq!(m.eval(0.1), ideal.mode(k + 1).eval(0.1));
    }
}

#[test]
fn the_grey_box_beam_matches_the_finite_element_rig() {
    let fe = rig();
    let modes_fe = fe.modes();
    let grey = steel(rig_boundary(&fe));
    let modes = grey.modes(6).unwrap();
    for (k, (omega, mode)) in modes.iter().enumerate() {
        // The FE eigenproblem itself is good to about 2e-6 at 200 elements (at 100 and
        // 400 it moves by 1e-6 and 5e-5: the Cholesky reduction's conditioning).
        assert!(
            rel(*omega, modes_fe.omega[k]) < 1e-5,
            "mode {}: {omega} vs {}",
            k + 1,
            modes_fe.omega[k]
        );
        // Sign-free products: the gauge's response to a tip force and to a tip moment.
        let [tip, slope, _, _] = mode.eval(grey.length);
        let strain = fe.c * mode.eval(fe.h)[2];
        let (force_fe, moment_fe) = (
            modes_fe.tip[k] * modes_fe.strain[k],
            modes_fe.tip_slope[k] * modes_fe.strain[k],
        );
        // The FE curvature is linear along an element: off by about (beta le)^2 / 12.
        let le = fe.length / fe.elements as f64;
        let tol = 0.25 * (mode.beta * le).powi(2) + 1e-5;
        assert!(
            rel(tip * strain, force_fe) < tol,
            "mode {}: {} vs {force_fe}",
            k + 1,
            tip * strain
        );
        assert!(
            rel(slope * strain, moment_fe) < tol,
            "mode {}: {} vs {moment_fe}",
            k + 1,
            slope * strain
        );
    }
    // The clamp lowers the first mode from the ideal 40.8 Hz.
    let f1 = modes[0].0 / (2.0 * std::f64::consts::PI);
    assert!(
        f1 < 0.95 * beam::steel().beam.natural_frequency(1) / (2.0 * std::f64::consts::PI),
        "{f1}"
    );
}

#[test]
fn a_negative_or_infinite_boundary_is_refused_by_name() {
    for (b, name) in [
        (
            Boundary {
                tip_mass: -1e-3,
                ..Boundary::IDEAL
            },
            "tip mass",
        ),
        (
            Boundary {
                clamp_rotation_compliance: f64::NAN,
                ..Boundary::IDEAL
            },
            "clamp rotational compliance",
        ),
        (
            Boundary {
                tip_inertia: f64::INFINITY,
                ..Boundary::IDEAL
            },
            "tip rotary inertia",
        ),
    ] {
        let e = steel(b).validate().unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    // A rigid clamp given as infinite stiffness is the ideal one.
    assert!(Boundary::from_stiffness(f64::INFINITY, f64::INFINITY, 0.0, 0.0).is_ideal());
}
