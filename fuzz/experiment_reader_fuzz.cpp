// The experiment reader: an experiment file (TOML) and --set overrides, as `staircase run` takes
// them. The input is the file, then after a line "--set" one override per line.
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "staircase/io/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace staircase;
  const std::string input = fuzz::text_of(data, size);
  const auto split = input.find("\n--set\n");
  const std::string file = input.substr(0, split);
  std::vector<std::string> sets;
  if (split != std::string::npos) {
    std::istringstream lines(input.substr(split + 7));
    for (std::string line; std::getline(lines, line);) sets.push_back(line);
  }
  fuzz::refused_or_read([&] {
    const io::Config c = io::Config::parse(file, "fuzz.toml", sets);
    (void)c.resolved_toml();
  });
  return 0;
}
