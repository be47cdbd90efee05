#include "staircase/experiment/unload_points.hpp"

#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"

namespace staircase::experiment {

std::vector<double> unload_points(const io::Config& c) {
  std::vector<double> points;
  const std::string& text = c.text("test.unload_at");
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    std::string item = text.substr(begin, end - begin);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    char* stop = nullptr;
    const double x = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(x) || x <= 0.0 || (!points.empty() && x <= points.back()))
      throw core::InputError(fmt::format("test.unload_at = \"{}\": expected positive numbers in ascending order, "
                                       "separated by commas (at \"{}\")", text, item));
    points.push_back(x);
    begin = end + 1;
  }
  if (const auto last = text.find_last_not_of(" \t"); last != std::string::npos && text[last] == ',')
    throw core::InputError(fmt::format("test.unload_at = \"{}\": a comma with no number after it", text));
  if (!points.empty() && !(c.real("test.unload_by") > 0.0))
    throw core::InputError("test.unload_at is set: test.unload_by must be > 0");
  return points;
}

}  // namespace staircase::experiment
