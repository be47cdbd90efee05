#include <cstdio>
#include <string>
#include <variant>

#include <fmt/format.h>

#include "commands.hpp"
#include "staircase/io/config.hpp"

namespace staircase::cli {
namespace {

std::string show(const io::ConfigValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using X = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<X, bool>) return x ? "true" : "false";
        else if constexpr (std::is_same_v<X, std::string>) return "\"" + x + "\"";
        else return fmt::format("{}", x);
      },
      v);
}

}  // namespace

int keys_command(bool markdown) {
  if (markdown) std::printf("| key | unit | default (2D) | default (3D) | meaning |\n|---|---|---|---|---|\n");
  for (const auto& k : io::config_schema()) {
    std::string doc = k.doc;
    if (!k.choices.empty()) {
      doc += " (one of:";
      for (const auto& c : k.choices) doc += " " + c;
      doc += ")";
    }
    if (markdown)
      std::printf("| `%s` | %s | `%s` | `%s` | %s |\n", k.key.c_str(), k.unit.c_str(), show(k.default_2d).c_str(),
                  show(k.default_3d).c_str(), doc.c_str());
    else
      std::printf("%-28s [%s] default %s (2D), %s (3D)\n    %s\n", k.key.c_str(), k.unit.c_str(),
                  show(k.default_2d).c_str(), show(k.default_3d).c_str(), doc.c_str());
  }
  if (markdown) {
    // The plausibility limits (io/config.hpp), from the constants the checks use.
    std::printf("\n## Limits\n\nAn experiment beyond these is refused before any work (exit 2, the key named):\n\n");
    std::printf("| limit | value |\n|---|---|\n");
    std::printf("| magnitude of every non-zero real key | [%g, %g] |\n", io::kMinRealMagnitude, io::kMaxRealMagnitude);
    std::printf("| `sample.n` of a generated sample | at most %g, and %g bytes each within the machine's memory |\n",
                io::kMaxGrains, io::kBytesPerGrain);
    std::printf("| `sample.gas_fraction` | at least %g |\n", io::kMinGasFraction);
    std::printf("| time step (`integration.time_step`, or `time_step_fraction` of the shortest contact period) | at "
                "most %g of that period |\n", io::kMaxTimeStepFraction);
    std::printf("| FIRE's longest step (`test.fire_time_step_factor` times the time step) | at most %g of the shortest "
                "contact period |\n", io::kMaxFireTimeStepFraction);
    std::printf("| contact deflection at the force P a^(d-1) (`contact.kappa`, `normal_stiffness`, `young_modulus`) | at "
                "most %g a |\n", io::kMaxReferenceOverlap);
    std::printf("| inertial number of a triaxial_src test (`test.inertial_number`, or that of `test.strain_rate`) | at "
                "most %g |\n", io::kMaxTestInertialNumber);
    std::printf("| `sample.compression_inertial_number` | at most %g |\n", io::kMaxCompressionInertialNumber);
    std::printf("| load increments of a biaxial_sic program (`test.dq_over_p`, with its unloading branches) | at most "
                "%g |\n", io::kMaxSicIncrements);
    std::printf("\nA run whose state blows up all the same (a force, position, stress or cell length that is not "
                "finite, or a grain that crosses the whole cell between two neighbour builds) ends at once, incomplete "
                "(exit 3): `summary.json` gives the step, the grain and the quantity (`reason`, `blown_up_at_step`), "
                "`curve.csv` keeps the rows before it, and no state is saved. Step budgets (`test.max_steps`) are "
                "exact, whatever `test.check_interval`.\n");
  }
  return 0;
}

}  // namespace staircase::cli
