#include "staircase/experiment/test_kind.hpp"

#include <array>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"

namespace staircase::experiment {
namespace {

constexpr std::array<std::pair<TestKind, std::string_view>, 9> kNames{{
    {TestKind::measure, "measure"},
    {TestKind::compress, "compress"},
    {TestKind::set_pressure, "set_pressure"},
    {TestKind::biaxial_sic, "biaxial_sic"},
    {TestKind::triaxial_src, "triaxial_src"},
    {TestKind::run, "run"},
    {TestKind::sem, "sem"},
    {TestKind::moduli, "moduli"},
    {TestKind::yield, "yield"},
}};

}  // namespace

TestKind test_kind(const io::Config& config) {
  const std::string& text = config.text("test.kind");
  for (const auto& [kind, name] : kNames)
    if (name == text) return kind;
  throw core::InputError(fmt::format("key 'test.kind' = \"{}\": not a test kind", text));  // the schema refuses it first
}

std::string_view to_string(TestKind kind) {
  for (const auto& [k, name] : kNames)
    if (k == kind) return name;
  return "?";
}

}  // namespace staircase::experiment
