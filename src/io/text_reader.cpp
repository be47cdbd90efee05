#include "text_reader.hpp"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

namespace staircase::io::detail {

std::string_view trim(std::string_view text) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; };
  while (!text.empty() && space(text.front())) text.remove_prefix(1);
  while (!text.empty() && space(text.back())) text.remove_suffix(1);
  return text;
}

bool LineReader::next(std::string_view& line) {
  if (position_ >= text_.size()) return false;
  previous_position_ = position_;
  const std::size_t end = text_.find('\n', position_);
  const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
  line = text_.substr(position_, stop - position_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  position_ = end == std::string_view::npos ? text_.size() : end + 1;
  ++line_;
  return true;
}

void LineReader::unread() {
  position_ = previous_position_;
  --line_;
}

void LineReader::fail(const std::string& message) const { fail_at(line_, message); }

void LineReader::fail_at(std::size_t line, const std::string& message) const {
  throw core::InputError(fmt::format("{}:{}: {}", source_, line, message));
}

Fields::Fields(std::string_view line, const LineReader& reader) : reader_(reader) {
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r')) ++k;
    const std::size_t start = k;
    while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r') ++k;
    if (k > start) fields_.push_back(line.substr(start, k - start));
  }
}

std::string_view Fields::peek() const { return next_ < fields_.size() ? fields_[next_] : std::string_view{}; }

void Fields::fail(std::string_view what, std::string_view expected, std::string_view found) const {
  reader_.fail(fmt::format("{}: expected {}, found {}", what, expected,
                           found.empty() ? std::string("the end of the line") : fmt::format("'{}'", found)));
}

std::string_view Fields::word(std::string_view what) {
  if (next_ >= fields_.size()) fail(what, "a word", "");
  return fields_[next_++];
}

void Fields::keyword(std::string_view expected) {
  const std::string_view found = peek();
  if (found != expected) fail(fmt::format("field {}", next_ + 1), fmt::format("'{}'", expected), found);
  ++next_;
}

double Fields::real(std::string_view what) {
  const std::string_view token = peek();
  double value = 0.0;
  if (token.empty()) fail(what, "a number", token);
  if (!parse_real(token, value)) fail(what, "a number", token);
  if (!std::isfinite(value)) fail(what, "a finite number", token);
  ++next_;
  return value;
}

std::int64_t Fields::integer(std::string_view what, std::int64_t lowest, std::int64_t highest) {
  const std::string_view token = peek();
  std::int64_t value = 0;
  if (!parse_integer(token, value)) fail(what, "an integer", token);
  if (value < lowest || value > highest)
    fail(what, fmt::format("an integer in [{}, {}]", lowest, highest), token);
  ++next_;
  return value;
}

void Fields::expect_end(std::string_view what_was_expected) {
  if (next_ < fields_.size())
    reader_.fail(fmt::format("expected {} ({} fields), found {} fields; first extra field '{}'", what_was_expected,
                             next_, fields_.size(), fields_[next_]));
}

bool parse_real(std::string_view token, double& value) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  bool negative = false;
  if (*first == '+' || *first == '-') {
    negative = *first == '-';
    ++first;
  }
  if (first == last || *first == '+' || *first == '-') return false;
  std::chars_format format = std::chars_format::general;
  if (last - first > 2 && first[0] == '0' && (first[1] == 'x' || first[1] == 'X')) {
    first += 2;
    format = std::chars_format::hex;
  }
  const auto [end, error] = std::from_chars(first, last, value, format);
  if (error != std::errc() || end != last) return false;
  if (negative) value = -value;
  return true;
}

bool parse_integer(std::string_view token, std::int64_t& value) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') {
    ++first;
    if (first == last || *first == '-') return false;
  }
  const auto [end, error] = std::from_chars(first, last, value);
  return error == std::errc() && end == last;
}

}  // namespace staircase::io::detail

#include <cstring>
#include <fstream>
#include <sstream>

namespace staircase::io::detail {

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw core::InputError(fmt::format("{}: is a folder, not a file", path.string()));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(fmt::format("{}: cannot open the file: {}", path.string(), std::strerror(errno)));
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw core::InputError(fmt::format("{}: cannot read the file", path.string()));
  return std::move(content).str();
}

}  // namespace staircase::io::detail
