#pragma once
// Private to the io module: line-by-line reading of our text formats with error messages that name
// the file, the line, the field, the value found and what was expected. Numbers are parsed with
// std::from_chars (locale independent, exact for decimal and hexadecimal floats).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "staircase/core/errors.hpp"

namespace staircase::io::detail {

std::string_view trim(std::string_view text);

class LineReader {
 public:
  LineReader(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {}

  // Next line (without its newline); false at the end of the text.
  bool next(std::string_view& line);
  // Pushes the last line back so that the next call to next() returns it again.
  void unread();
  std::size_t line_number() const { return line_; }
  const std::string& source() const { return source_; }
  bool at_end() const { return position_ >= text_.size(); }

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_at(std::size_t line, const std::string& message) const;

 private:
  std::string_view text_;
  std::string source_;
  std::size_t position_ = 0;
  std::size_t previous_position_ = 0;
  std::size_t line_ = 0;
};

// Whitespace-separated fields of one line, consumed left to right.
class Fields {
 public:
  Fields(std::string_view line, const LineReader& reader);

  std::size_t size() const { return fields_.size(); }
  std::size_t remaining() const { return fields_.size() - next_; }
  std::string_view peek() const;
  std::string_view word(std::string_view what);
  void keyword(std::string_view expected);
  // A finite double; decimal, or hexadecimal as written by "%a" ("-0x1.8p+3").
  double real(std::string_view what);
  std::int64_t integer(std::string_view what, std::int64_t lowest, std::int64_t highest);
  void expect_end(std::string_view what_was_expected);

  [[noreturn]] void fail(std::string_view what, std::string_view expected, std::string_view found) const;

 private:
  std::vector<std::string_view> fields_;
  std::size_t next_ = 0;
  const LineReader& reader_;
};

// Parses a whole token as a double (decimal or hex float); false when it is not a number.
bool parse_real(std::string_view token, double& value);
bool parse_integer(std::string_view token, std::int64_t& value);

}  // namespace staircase::io::detail

#include <filesystem>

namespace staircase::io::detail {

// The whole file; a file that cannot be opened is bad input (core::InputError naming the path).
std::string read_text_file(const std::filesystem::path& path);

}  // namespace staircase::io::detail
