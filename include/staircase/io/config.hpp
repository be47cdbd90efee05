#pragma once
// Experiment files. One table (config_schema()) declares every key with its type, unit, default and
// meaning; it drives the TOML parser (unknown keys are rejected by name), the `staircase keys`
// listing, config.resolved.toml and docs/config.md. Defaults may differ between 2D and 3D
// (sample.dim decides which applies).
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace staircase::io {

using ConfigValue = std::variant<bool, long long, double, std::string>;

enum class ValueType { boolean, integer, real, text };

struct KeyInfo {
  std::string key;      // "section.name"
  ValueType type;
  std::string unit;     // "-" when dimensionless
  ConfigValue default_2d;
  ConfigValue default_3d;
  std::string doc;
  std::vector<std::string> choices = {};  // for text keys with a closed set of values
  bool positive = false;                  // numbers: must be > 0
  bool non_negative = false;              // numbers: must be >= 0
};

const std::vector<KeyInfo>& config_schema();

// Plausibility limits of the experiment keys (Config::validate, docs/config.md): a test that would
// go past them is refused before any work.
inline constexpr double kMaxSicIncrements = 1.0e6;  // load increments of a biaxial_sic program

class Config {
 public:
  // Parses TOML text (origin names the file in messages), then applies "section.key=value"
  // overrides; throws io::InputError naming the key, the value and what was expected.
  static Config parse(const std::string& toml_text, const std::string& origin,
                      const std::vector<std::string>& overrides = {});
  static Config from_file(const std::string& path, const std::vector<std::string>& overrides = {});

  int dim() const { return static_cast<int>(integer("sample.dim")); }
  bool is_set(const std::string& key) const { return explicit_.count(key) > 0; }
  double real(const std::string& key) const;
  long long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& text(const std::string& key) const;

  // Every key with its final value, grouped by section, with units and docs as comments.
  std::string resolved_toml() const;

 private:
  std::map<std::string, ConfigValue> explicit_;
  const ConfigValue& value(const std::string& key, ValueType type) const;
  ConfigValue default_for(const KeyInfo& info) const;
  void validate() const;
};

// The experiment that `staircase run` runs when no file is given (docs/cli.md, "The embedded default").
const std::string& embedded_default_experiment();

}  // namespace staircase::io
