// The compiled module: the library's refusals as staircase.InputError, then each part's bindings.
#include "bindings.hpp"

#include "staircase/core/errors.hpp"

PYBIND11_MODULE(staircase, m) {
  m.doc() = "staircase: quasistatic mechanics of granular materials (DEM, the static elastoplastic method, limit "
            "analysis). Units are those of the experiment (SI or any consistent system); stresses and the deviator "
            "q = sigma_1 - sigma_2 (compression positive) are in units of sample.pressure P where a name says "
            "'over_p'. See docs/python.md.";
  pybind11::register_exception<staircase::core::InputError>(m, "InputError", PyExc_ValueError);
  staircase::python::bind_run(m);
  staircase::python::bind_sample(m);
  staircase::python::bind_statics(m);
}
