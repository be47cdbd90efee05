// Builds a small 2D sample from the library's defaults and checks what it holds: the grains asked
// for, with diameters in [ratio a, a], inside the cell. Exit 0 when it holds.
#include <cstdio>

#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"

int main() {
  using namespace staircase;
  const auto config = io::Config::parse("", "consumer", {"sample.n=50", "sample.seed=3"});
  const auto s = experiment::build_system<2>(config);
  if (s.particles.size() != 50) return 1;
  for (std::size_t g = 0; g < s.particles.size(); ++g) {
    const double d = 2.0 * s.particles.radius[g];
    if (!(d >= 0.5 - 1e-12 && d <= 1.0 + 1e-12)) return 2;
    for (int a = 0; a < 2; ++a)
      if (!(s.particles.x[a][g] > 0.0 && s.particles.x[a][g] < s.cell.h(a, a))) return 3;
  }
  std::printf("consumer: %zu grains in a %.3g x %.3g cell\n", s.particles.size(), s.cell.h(0, 0), s.cell.h(1, 1));
  return 0;
}
