// exp(x) from IEEE-754 basic operations only (Cody-Waite reduction + a degree-13 Taylor
// polynomial, |error| < 2 ulp), so tables built with it are identical on every platform
// whose libm differs. Build tables only; not a fast path.
#pragma once

namespace parallax::perception {

double portable_exp(double x);

}  // namespace parallax::perception
