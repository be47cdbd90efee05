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
// Grains of a generated sample: at most kMaxGrains, and kBytesPerGrain each (state, neighbour
// list, contacts, SEM tables) within the machine's memory.
inline constexpr double kMaxGrains = 1.0e8;
inline constexpr double kBytesPerGrain = 4096.0;
// Solid fraction of the initial gas: a more dilute one takes a volume strain of several to compress.
inline constexpr double kMinGasFraction = 0.05;
// Every non-zero real key lies within these magnitudes.
inline constexpr double kMinRealMagnitude = 1.0e-100;
inline constexpr double kMaxRealMagnitude = 1.0e100;
inline constexpr double kMaxSicIncrements = 1.0e6;  // load increments of a biaxial_sic program
// The integration time step, as a fraction of the shortest contact period: velocity Verlet loses
// stability near 1/pi of it for one contact, and a grain with several contacts sooner.
inline constexpr double kMaxTimeStepFraction = 0.1;
// The longest FIRE step (test.fire_time_step_factor times the time step), as that fraction.
inline constexpr double kMaxFireTimeStepFraction = 0.2;
// Inertial number of a triaxial_src test (test.inertial_number, or that of test.strain_rate):
// beyond it the test is a dense flow, not a quasistatic one.
inline constexpr double kMaxTestInertialNumber = 0.1;
// Inertial number of the preparation's servo compression (sample.compression_inertial_number).
inline constexpr double kMaxCompressionInertialNumber = 1.0;
// Contact deflection at the force P a^(d-1), as a fraction of the largest diameter: a softer law
// (kappa below about 5) lets grains pass through one another.
inline constexpr double kMaxReferenceOverlap = 0.2;

class Config {
 public:
  // Parses TOML text (origin names the file in messages), then applies "section.key=value"
  // overrides; throws core::InputError naming the key, the value and what was expected.
  static Config parse(const std::string& toml_text, const std::string& origin,
                      const std::vector<std::string>& overrides = {});
  static Config from_file(const std::string& path, const std::vector<std::string>& overrides = {});
  // This configuration with more "section.key=value" overrides, applied after those it has (the
  // TOML text is not read again), and validated again.
  Config with_overrides(const std::vector<std::string>& overrides) const;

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
  void apply_override(const std::string& item);
  void validate() const;
};

// The experiment that `staircase run` runs when no file is given (docs/cli.md, "The embedded default").
const std::string& embedded_default_experiment();

}  // namespace staircase::io
