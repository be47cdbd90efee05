#include "staircase/io/config.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "staircase/core/errors.hpp"

namespace staircase::io {
namespace {

const KeyInfo* find_key(const std::string& key) {
  for (const auto& info : config_schema())
    if (info.key == key) return &info;
  return nullptr;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string unknown_key_message(const std::string& key, const std::string& origin) {
  std::string best;
  std::size_t best_distance = 4;
  for (const auto& info : config_schema()) {
    const std::size_t d = edit_distance(key, info.key);
    if (d < best_distance) {
      best_distance = d;
      best = info.key;
    }
  }
  std::string msg = fmt::format("{}: unknown key '{}'", origin, key);
  if (!best.empty()) msg += fmt::format(" (did you mean '{}'?)", best);
  return msg + "; `staircase keys` lists every key";
}

const char* type_name(ValueType t) {
  switch (t) {
    case ValueType::boolean: return "true or false";
    case ValueType::integer: return "an integer";
    case ValueType::real: return "a number";
    case ValueType::text: return "a string";
  }
  return "?";
}

std::string show(const ConfigValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using X = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<X, bool>) return x ? "true" : "false";
        else if constexpr (std::is_same_v<X, long long>) return std::to_string(x);
        else if constexpr (std::is_same_v<X, double>) {
          std::string s = fmt::format("{}", x);
          if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
          return s;
        } else {
          std::string quoted = "\"";
          for (char c : x) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
          return quoted + "\"";
        }
      },
      v);
}

// Converts a TOML node to the key's type, or explains what was expected.
ConfigValue convert(const toml::node& node, const KeyInfo& info, const std::string& where) {
  auto fail = [&]() -> ConfigValue {
    std::ostringstream got;
    node.visit([&](auto&& leaf) { got << leaf; });
    throw core::InputError(fmt::format("{}: key '{}' = {} must be {}", where, info.key, got.str(), type_name(info.type)));
  };
  switch (info.type) {
    case ValueType::boolean:
      if (auto b = node.as_boolean()) return b->get();
      return fail();
    case ValueType::integer:
      if (auto i = node.as_integer()) return static_cast<long long>(i->get());
      return fail();
    case ValueType::real:
      if (auto f = node.as_floating_point()) return f->get();
      if (auto i = node.as_integer()) return static_cast<double>(i->get());
      return fail();
    case ValueType::text:
      if (auto s = node.as_string()) return s->get();
      return fail();
  }
  return fail();
}

void check_range(const KeyInfo& info, const ConfigValue& v, const std::string& where) {
  double x = 0.0;
  if (const auto* d = std::get_if<double>(&v)) x = *d;
  else if (const auto* i = std::get_if<long long>(&v)) x = static_cast<double>(*i);
  else if (const auto* s = std::get_if<std::string>(&v)) {
    if (!info.choices.empty() && std::find(info.choices.begin(), info.choices.end(), *s) == info.choices.end()) {
      std::string options;
      for (const auto& c : info.choices) options += (options.empty() ? "" : ", ") + c;
      throw core::InputError(fmt::format("{}: key '{}' = \"{}\" must be one of: {}", where, info.key, *s, options));
    }
    return;
  } else return;
  if (!std::isfinite(x)) throw core::InputError(fmt::format("{}: key '{}' = {} must be finite", where, info.key, x));
  if (std::holds_alternative<double>(v) && x != 0.0 && !(std::abs(x) >= kMinRealMagnitude && std::abs(x) <= kMaxRealMagnitude))
    throw core::InputError(fmt::format("{}: key '{}' = {} lies outside the magnitudes [{:g}, {:g}] of a physical quantity in "
                                 "any unit system (products of such values overflow)",
                                 where, info.key, show(v), kMinRealMagnitude, kMaxRealMagnitude));
  if (info.positive && !(x > 0.0))
    throw core::InputError(fmt::format("{}: key '{}' = {} must be positive", where, info.key, show(v)));
  if (info.non_negative && !(x >= 0.0))
    throw core::InputError(fmt::format("{}: key '{}' = {} must not be negative", where, info.key, show(v)));
}

// 0 where the system does not say.
double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

}  // namespace

void Config::apply_override(const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0)
    throw core::InputError(fmt::format("--set '{}': expected section.key=value", item));
  const std::string key = item.substr(0, eq);
  const std::string text = item.substr(eq + 1);
  const KeyInfo* info = find_key(key);
  if (!info) throw core::InputError(unknown_key_message(key, "--set"));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", text}};  // a bare word is a string: --set test.kind=measure
  }
  // A text key takes the words as written when they parse as something else: --set test.unload_at=0.2,0.4
  // or --set test.unload_at=0.2 are lists of numbers in text, not a number.
  if (info->type == ValueType::text && !parsed.get("v")->is_string()) parsed = toml::table{{"v", text}};
  explicit_[key] = convert(*parsed.get("v"), *info, "--set");
  check_range(*info, explicit_[key], "--set");
}

Config Config::with_overrides(const std::vector<std::string>& overrides) const {
  Config cfg = *this;
  for (const auto& item : overrides) cfg.apply_override(item);
  cfg.validate();
  return cfg;
}

Config Config::parse(const std::string& toml_text, const std::string& origin, const std::vector<std::string>& overrides) {
  Config cfg;
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    throw core::InputError(fmt::format("{}:{}:{}: malformed TOML: {}", origin, e.source().begin.line, e.source().begin.column,
                                 e.description()));
  }
  for (auto&& [section_key, section] : root) {
    const std::string section_name(section_key.str());
    const auto* table = section.as_table();
    if (!table)
      throw core::InputError(fmt::format("{}: '{}' must be a [section] (keys are written section.key); `staircase keys` lists them",
                                   origin, section_name));
    for (auto&& [key, node] : *table) {
      const std::string full = section_name + "." + std::string(key.str());
      const KeyInfo* info = find_key(full);
      if (!info) throw core::InputError(unknown_key_message(full, origin));
      const std::string where = fmt::format("{}:{}", origin, node.source().begin.line);
      cfg.explicit_[full] = convert(node, *info, where);
      check_range(*info, cfg.explicit_[full], where);
    }
  }
  for (const auto& item : overrides) cfg.apply_override(item);
  cfg.validate();
  return cfg;
}

Config Config::from_file(const std::string& path, const std::vector<std::string>& overrides) {
  // A folder opens as an empty stream on Linux: it would run the defaults.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw core::InputError(fmt::format("{}: is a folder, not an experiment file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(fmt::format("{}: cannot open the experiment file", path));
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path, overrides);
}

ConfigValue Config::default_for(const KeyInfo& info) const {
  const auto it = explicit_.find("sample.dim");
  const bool three = it != explicit_.end() && std::get<long long>(it->second) == 3;
  return three ? info.default_3d : info.default_2d;
}

const ConfigValue& Config::value(const std::string& key, ValueType type) const {
  const KeyInfo* info = find_key(key);
  if (!info || info->type != type) throw std::logic_error("config: no key '" + key + "' of the requested type");
  const auto it = explicit_.find(key);
  if (it != explicit_.end()) return it->second;
  // The default lives in the schema table, so the reference stays valid (text() hands it out).
  const auto dim = explicit_.find("sample.dim");
  const bool three = dim != explicit_.end() && std::get<long long>(dim->second) == 3;
  return three ? info->default_3d : info->default_2d;
}

double Config::real(const std::string& key) const { return std::get<double>(value(key, ValueType::real)); }
long long Config::integer(const std::string& key) const { return std::get<long long>(value(key, ValueType::integer)); }
bool Config::boolean(const std::string& key) const { return std::get<bool>(value(key, ValueType::boolean)); }
const std::string& Config::text(const std::string& key) const {
  return std::get<std::string>(value(key, ValueType::text));
}

void Config::validate() const {
  const long long d = integer("sample.dim");
  if (d != 2 && d != 3) throw core::InputError(fmt::format("key 'sample.dim' = {} must be 2 or 3", d));
  if (integer("sample.n") < 2 && text("sample.from").empty())
    throw core::InputError(fmt::format("key 'sample.n' = {} must be at least 2", integer("sample.n")));
  if (real("sample.diameter_ratio") > 1.0)
    throw core::InputError(fmt::format("key 'sample.diameter_ratio' = {} must not exceed 1", real("sample.diameter_ratio")));
  const double nu = real("contact.poisson_ratio");
  if (!(nu > -1.0 && nu < 0.5)) throw core::InputError(fmt::format("key 'contact.poisson_ratio' = {} must lie in (-1, 0.5)", nu));
  if (text("test.kind") == "biaxial_sic") {
    // The program's length in double: an integer count overflows for a tiny dq (and gave an empty
    // program reported complete), and a huge one is built in memory before the first increment.
    const double dq = real("test.dq_over_p");
    const double start = real("test.start_q_over_p");
    if (!(start < real("test.max_q_over_p")))
      throw core::InputError(fmt::format("key 'test.start_q_over_p' = {} must be below test.max_q_over_p = {}", start,
                                         real("test.max_q_over_p")));
    if (start > 0.0 && text("sample.from").empty())
      throw core::InputError("key 'test.start_q_over_p' needs sample.from: a state saved under that load");
    double increments = (real("test.max_q_over_p") - start) / dq;
    const std::string& unload = text("test.unload_at");
    if (!unload.empty())
      increments += 2.0 * static_cast<double>(1 + std::count(unload.begin(), unload.end(), ',')) *
                    std::min(std::max(1.0, real("test.unload_by") / dq), increments);
    if (!(increments <= kMaxSicIncrements))
      throw core::InputError(fmt::format("key 'test.dq_over_p' = {:.3g} makes {:.3g} load increments up to test.max_q_over_p "
                                   "(with the unloading branches), more than the {:.0f} a SIC test may take",
                                   dq, increments, kMaxSicIncrements));
  }
  if (const double inertial = real("test.inertial_number"); inertial > kMaxTestInertialNumber)
    throw core::InputError(fmt::format("key 'test.inertial_number' = {:.3g} exceeds {}: a triaxial_src test that fast is a "
                                 "dense flow, not a quasistatic test", inertial, kMaxTestInertialNumber));
  if (const double inertial = real("sample.compression_inertial_number"); inertial > kMaxCompressionInertialNumber)
    throw core::InputError(fmt::format("key 'sample.compression_inertial_number' = {:.3g} exceeds {}: the walls would "
                                 "move faster than the grains can follow", inertial, kMaxCompressionInertialNumber));
  if (text("sample.from").empty()) {
    const auto n = static_cast<double>(integer("sample.n"));
    const double memory = physical_memory_bytes();
    if (n > kMaxGrains || (memory > 0.0 && n * kBytesPerGrain > memory))
      throw core::InputError(fmt::format("key 'sample.n' = {}: more grains than this build runs ({:.0e} at most, and about {} "
                                   "bytes each against the {:.3g} GB of this machine)",
                                   integer("sample.n"), kMaxGrains, kBytesPerGrain, memory / 1e9));
  }
  const double gas = real("sample.gas_fraction");
  if (gas < kMinGasFraction)
    throw core::InputError(fmt::format("key 'sample.gas_fraction' = {:.3g} is below {}: a gas that dilute takes a volume "
                                 "strain of {:.0f} to compress", gas, kMinGasFraction, std::log(0.8 / gas)));
  const double limit = d == 2 ? 0.7 : 0.45;
  if (gas >= limit)
    throw core::InputError(fmt::format("key 'sample.gas_fraction' = {} is too dense for random placement without overlap "
                                 "(must be below {} in {}D)", gas, limit, d));
}

std::string Config::resolved_toml() const {
  std::ostringstream out;
  out << "# Every key of the experiment with the value used (explicit or default).\n";
  std::string section;
  for (const auto& info : config_schema()) {
    const auto dot = info.key.find('.');
    const std::string sec = info.key.substr(0, dot);
    if (sec != section) {
      out << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    const auto it = explicit_.find(info.key);
    const ConfigValue v = it != explicit_.end() ? it->second : default_for(info);
    out << info.key.substr(dot + 1) << " = " << show(v) << "  # [" << info.unit << "] "
        << (it != explicit_.end() ? "" : "(default) ") << info.doc << "\n";
  }
  return out.str();
}

}  // namespace staircase::io
