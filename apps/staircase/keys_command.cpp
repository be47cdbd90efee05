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
  return 0;
}

}  // namespace staircase::cli
