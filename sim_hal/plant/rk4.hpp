// Classic fixed-step fourth-order Runge–Kutta for fixed-size Eigen vectors: everything
// lives on the stack, so a step never touches the heap. `f(x)` returns dx/dt; the input is
// held constant over the step (zero-order hold, as a PWM driver's voltage is).
#pragma once

namespace parallax::sim {

template <class Vec, class Deriv>
Vec rk4_step(const Vec& x, double h, const Deriv& f) {
  const Vec k1 = f(x);
  const Vec k2 = f(Vec(x + 0.5 * h * k1));
  const Vec k3 = f(Vec(x + 0.5 * h * k2));
  const Vec k4 = f(Vec(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace parallax::sim
