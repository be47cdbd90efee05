// The checkpoint reader of `staircase run --resume`, with what a resume reads next from it: the
// experiment it was taken with and the sample it saved.
#include "fuzz_input.hpp"
#include "staircase/experiment/checkpoint.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/sample_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace staircase;
  fuzz::refused_or_read([&] {
    const experiment::Checkpoint c = experiment::parse_checkpoint(fuzz::text_of(data, size), "checkpoint.json");
    fuzz::refused_or_read([&] { (void)io::Config::parse(c.config, "checkpoint.json config", {}); });
    fuzz::refused_or_read([&] { (void)io::parse_sample<2>(c.sample, "checkpoint.json sample"); });
  });
  return 0;
}
