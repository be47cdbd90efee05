// The staircase sample reader, 2D and 3D. A sample file ends in a checksum of its body: the
// target signs the input as the body, so that the parser behind the checksum is reached, and also
// reads the input as it is (the checksum line and its refusals).
#include <fmt/format.h>

#include "fuzz_input.hpp"
#include "staircase/io/sample_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace staircase;
  const std::string body = fuzz::text_of(data, size);
  const std::string signed_text = body + fmt::format("checksum fnv1a64 {:016x}\n", io::fnv1a64(body));
  for (const std::string* text : {&body, &signed_text}) {
    fuzz::refused_or_read([&] { (void)io::parse_sample<2>(*text, "fuzz.sample"); });
    fuzz::refused_or_read([&] { (void)io::parse_sample<3>(*text, "fuzz.sample"); });
  }
  return 0;
}
