#pragma once
// The Python module `staircase` (pybind11): what each part binds, and the one type they share.
// Units and conventions are the library's (docs/theory.md 1): compression positive, stresses in
// units of the experiment's sample.pressure where a column or key says "over P".
#include <pybind11/pybind11.h>

#include <string>
#include <variant>
#include <vector>

#include "staircase/io/config.hpp"
#include "staircase/state/system.hpp"

namespace staircase::python {

namespace py = pybind11;

// A sample as loaded: a 2D or a 3D system, forces evaluated.
struct Sample {
  std::variant<state::System<2>, state::System<3>> system;
  int dim() const { return system.index() == 0 ? 2 : 3; }
};

// A sample file's text (staircase .sample format) as a Sample, forces evaluated.
Sample sample_from_text(const std::string& text, int dim, const std::string& source);

// An experiment's configuration from what Python gives: None (the embedded default), a path (str
// ending in .toml, or os.PathLike), TOML text (any other str), or a dict of sections (nested dicts)
// or of "section.key" names, whose values become the overrides of an empty configuration. `sets`
// are more "section.key=value" overrides, applied last.
io::Config config_from_python(const py::object& config, const std::vector<std::string>& sets = {});
// The experiment file that config names, or "" (TOML text, a dict, None).
std::string experiment_file_of(const py::object& config);

void bind_run(py::module_& m);
void bind_sample(py::module_& m);
void bind_statics(py::module_& m);

}  // namespace staircase::python
