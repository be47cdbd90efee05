#pragma once
// Run summaries (measured moduli, final state, timings) are small JSON documents that scripts read
// while a campaign is still running, so they are written atomically, indented by two spaces, with a
// final newline.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "staircase/io/atomic_file.hpp"

namespace staircase::io {

inline void write_json_file(const std::filesystem::path& path, const nlohmann::json& document) {
  write_file_atomically(path, document.dump(2) + "\n");
}

}  // namespace staircase::io
