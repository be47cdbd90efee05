// The LAMMPS data reader (atom_style sphere), then the system built from what it read.
#include "fuzz_input.hpp"
#include "staircase/io/lammps_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace staircase;
  fuzz::refused_or_read([&] { (void)io::parse_lammps_data(fuzz::text_of(data, size), "fuzz.data"); });
  return 0;
}
