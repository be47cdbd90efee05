#include "staircase/experiment/checkpoint.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"
#include "staircase/core/errors.hpp"

namespace staircase::experiment {
namespace {

nlohmann::json exact_array(const std::vector<double>& xs) {
  nlohmann::json out = nlohmann::json::array();
  for (double x : xs) out.push_back(exact_double(x));
  return out;
}

// "section.key" -> value text, from the lines "key = value  # [unit] (default) doc" of
// Config::resolved_toml().
struct ResolvedValue {
  std::string value;
  bool is_default = false;  // the resolved file marks a key the configuration left at its default
};

std::map<std::string, ResolvedValue> resolved_entries(const std::string& toml) {
  std::map<std::string, ResolvedValue> values;
  std::istringstream in(toml);
  std::string line;
  std::string section;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    ResolvedValue v;
    v.value = line.substr(eq + 3);
    if (const auto comment = v.value.find("  # ["); comment != std::string::npos) {
      const auto unit_end = v.value.find("] ", comment);
      v.is_default = unit_end != std::string::npos && v.value.compare(unit_end + 2, 9, "(default)") == 0;
      v.value.erase(comment);
    }
    values[section + "." + line.substr(0, eq)] = v;
  }
  return values;
}

}  // namespace

std::map<std::string, std::string> resolved_values(const std::string& toml) {
  std::map<std::string, std::string> values;
  for (const auto& [key, entry] : resolved_entries(toml)) values[key] = entry.value;
  return values;
}

std::string exact_double(double x) { return fmt::format("{:a}", x); }

double parse_exact_double(const nlohmann::json& value, const std::string& what) {
  if (value.is_number()) return value.get<double>();
  if (!value.is_string()) throw core::InputError(fmt::format("checkpoint: {}: expected a number", what));
  const std::string text = value.get<std::string>();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    throw core::InputError(fmt::format("checkpoint: {} = \"{}\": expected a hexadecimal float", what, text));
  return x;
}

std::filesystem::path checkpoint_path(const std::filesystem::path& dir) { return dir / kCheckpointFileName; }

void write_checkpoint(const std::filesystem::path& dir, const Checkpoint& c) {
  nlohmann::json j;
  j["format"] = kCheckpointFormat;
  j["test"] = c.test;
  j["steps"] = c.steps;
  j["wall_seconds"] = c.wall_seconds;
  j["runner"] = c.runner;
  j["frozen"] = c.frozen;
  j["frozen_pairs"] = c.frozen_pairs;
  j["frozen_walls"] = c.frozen_walls;
  j["vtk"] = {{"times", exact_array(c.vtk_times)}, {"next", c.next_vtk}, {"last_step", c.last_vtk_step}};
  j["preparation"] = c.preparation;
  j["config"] = c.config;
  j["curve"] = c.curve;
  j["sample"] = c.sample;
  io::write_file_atomically(checkpoint_path(dir), j.dump(1) + "\n");
}

Checkpoint read_checkpoint(const std::filesystem::path& dir) {
  const auto path = checkpoint_path(dir);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw core::InputError(fmt::format("--resume {}: {}", dir.string(),
                                     std::filesystem::exists(dir, ec) ? "is a file, not the folder of a run" : "no such folder"));
  if (!std::filesystem::exists(path, ec)) {
    const bool finished = std::filesystem::exists(dir / "summary.json", ec);
    throw core::InputError(fmt::format("--resume {}: no checkpoint ({} is missing){}", dir.string(), path.string(),
                                     finished ? ": the folder holds a finished run (summary.json), nothing to resume"
                                              : ": the run wrote none (output.checkpoint_interval = 0, or it was "
                                                "stopped before its first checkpoint); start it again without --resume"));
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw core::InputError(fmt::format("--resume {}: cannot read {}", dir.string(), path.string()));
  return parse_checkpoint(text.str(), path.string());
}

Checkpoint parse_checkpoint(const std::string& text, const std::string& source) {
  Checkpoint c;
  try {
    const auto j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", std::string()) != kCheckpointFormat)
      throw core::InputError(fmt::format("{}: not a checkpoint of this version (expected format \"{}\")", source,
                                       kCheckpointFormat));
    c.test = j.at("test").get<std::string>();
    c.config = j.at("config").get<std::string>();
    c.steps = j.at("steps").get<long long>();
    c.wall_seconds = j.at("wall_seconds").get<double>();
    c.runner = j.at("runner");
    c.frozen = j.at("frozen").get<bool>();
    c.frozen_pairs = j.at("frozen_pairs").get<std::vector<std::uint64_t>>();
    c.frozen_walls = j.at("frozen_walls").get<std::vector<std::uint64_t>>();
    for (const auto& t : j.at("vtk").at("times")) c.vtk_times.push_back(parse_exact_double(t, "vtk.times"));
    c.next_vtk = j.at("vtk").at("next").get<long long>();
    c.last_vtk_step = j.at("vtk").at("last_step").get<long long>();
    c.preparation = j.at("preparation");
    c.curve = j.at("curve").get<std::string>();
    c.sample = j.at("sample").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(fmt::format("{}: not a readable checkpoint: {}", source, e.what()));
  }
  return c;
}

std::string config_differences(const std::string& before_toml, const std::string& now_toml, const std::string& label) {
  const auto before = resolved_entries(before_toml);
  const auto now = resolved_entries(now_toml);
  std::string differences;
  int count = 0;
  auto note = [&](const std::string& key, const std::string& was, const std::string& is) {
    if (key == "output.progress" || key == "integration.threads") return;  // change no result
    if (count++ < 8) differences += fmt::format("{}{} = {} ({}: {})", differences.empty() ? "" : ", ", key, is, label, was);
  };
  for (const auto& [key, value] : now) {
    const auto it = before.find(key);
    // A key absent before and at its default now came with a later version, whose defaults keep
    // the behaviour of the versions before it: the same configuration.
    if (it == before.end()) {
      if (!value.is_default) note(key, "absent", value.value);
    } else if (it->second.value != value.value) {
      note(key, it->second.value, value.value);
    }
  }
  for (const auto& [key, value] : before)
    if (!now.count(key)) note(key, value.value, "absent");
  if (count > 8) differences += fmt::format(" and {} more", count - 8);
  return differences;
}

void check_same_config(const Checkpoint& c, const io::Config& config, const std::filesystem::path& dir) {
  const std::string differences = config_differences(c.config, config.resolved_toml(), "checkpoint");
  if (!differences.empty())
    throw core::InputError(fmt::format("--resume {}: the configuration differs from the one the checkpoint was made with "
                                     "({}/config.resolved.toml): {}; give the same experiment file and --set options",
                                     dir.string(), dir.string(), differences));
}

}  // namespace staircase::experiment
