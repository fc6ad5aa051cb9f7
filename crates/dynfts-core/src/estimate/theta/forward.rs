//! The forward model of eq. (12): the strain a plant integrated by the theta scheme
//! itself produces, which eq. (12) inverts exactly (a test oracle and the kernels' probe).

use crate::model::ModalModel;

/// The strain a plant integrated by the theta scheme of eq. (12) itself produces
/// (`theta = 1/2 + alpha`), from the static equilibrium. Eq. (12) inverts it exactly.
pub fn theta_scheme_strain(model: &ModalModel, tau: f64, alpha: f64, force: &[f64]) -> Vec<f64> {
    use nalgebra::{DMatrix, DVector};
    let theta = 0.5 + alpha;
    let n2 = 2 * model.modes();
    let a = model.a();
    let b = model.b();
    let c = model.c_row();
    let lhs = DMatrix::identity(n2, n2) - &a * (tau * theta);
    let rhs = DMatrix::identity(n2, n2) + &a * (tau * (1.0 - theta));
    let lu = lhs.lu();
    let n = model.modes();
    let mut x = DVector::zeros(n2);
    let mut out = Vec::with_capacity(force.len());
    for (j, u) in force.iter().enumerate() {
        if j == 0 {
            for k in 0..n {
                x[k] = model.input_gain[k] * u / (model.omega[k] * model.omega[k]);
            }
        } else {
            let drive = theta * (u - force[j - 1]) + force[j - 1];
            let r = &rhs * &x + &b * (tau * drive);
            x = lu
                .solve(&r)
                .expect("I - tau theta A is invertible for a damped beam");
        }
        out.push(c.dot(&x));
    }
    out
}
