//! Fixed-step classical Runge–Kutta (RK4) on a fixed-size state vector: no allocation.

use nalgebra::SVector;

/// One RK4 step of dx/dt = f(t, x) from (t, x) over h.
#[inline]
pub fn rk4<const N: usize>(
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f(t + h, &(x + k3 * h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Error at t = 10 of the undamped oscillator x'' = −x, x(0) = 1, with step h.
    fn oscillator_error(h: f64) -> f64 {
        let n = (10.0 / h).round() as usize;
        let mut x = Vector2::new(1.0, 0.0);
        for i in 0..n {
            x = rk4(|_, s| Vector2::new(s[1], -s[0]), i as f64 * h, &x, h);
        }
        let t = n as f64 * h;
        (x - Vector2::new(t.cos(), -t.sin())).norm()
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let (e1, e2, e3) = (
            oscillator_error(0.1),
            oscillator_error(0.05),
            oscillator_error(0.025),
        );
        let order1 = (e1 / e2).log2();
        let order2 = (e2 / e3).log2();
        assert!((order1 - 4.0).abs() < 0.1, "observed order {order1}");
        assert!((order2 - 4.0).abs() < 0.1, "observed order {order2}");
    }
}
