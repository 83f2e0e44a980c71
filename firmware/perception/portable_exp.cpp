// Compiled with -ffp-contract=off (CMakeLists.txt): a fused multiply-add would change
// the rounding on aarch64 and break cross-platform identity.
#include "firmware/perception/portable_exp.hpp"

#include <cmath>

namespace parallax::perception {

double portable_exp(double x) {
  if (x < -708.0) return 0.0;
  if (x > 709.0) return HUGE_VAL;
  // fdlibm's split of ln 2: k * kLn2Hi is exact for |k| < 2^20.
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kInvLn2 = 1.44269504088896338700e+00;
  const double k = std::floor(x * kInvLn2 + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;  // |r| <= ~0.35
  double p = 1.0;
  for (int n = 13; n >= 1; --n)
    p = 1.0 + p * r / n;  // Horner form of sum r^n / n!
  return std::ldexp(p, static_cast<int>(k));
}

}  // namespace parallax::perception
