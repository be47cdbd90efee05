// staircase.Sample: a packing's grains and cell as numpy arrays, loaded from and saved to the
// project's files.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <filesystem>

#include <fmt/format.h>

#include "bindings.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/sample_loader.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/lammps_data.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/io/system_validation.hpp"

namespace staircase::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Structure-of-arrays components as one (n, k) array (a copy: the library keeps one array per
// component), or (n,) for a single component.
template <std::size_t K>
Array gather(const std::array<std::vector<double>, K>& components, bool flat_single) {
  const std::size_t n = components[0].size();
  Array out = (K == 1 && flat_single) ? Array(static_cast<py::ssize_t>(n))
                                      : Array({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(K)});
  double* data = out.mutable_data();
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t a = 0; a < K; ++a) data[k * K + a] = components[a][k];
  return out;
}

template <std::size_t K>
void scatter(std::array<std::vector<double>, K>& components, const Array& values, const char* name) {
  const std::size_t n = components[0].size();
  const bool flat = values.ndim() == 1 && K == 1 && static_cast<std::size_t>(values.shape(0)) == n;
  const bool table = values.ndim() == 2 && static_cast<std::size_t>(values.shape(0)) == n &&
                     static_cast<std::size_t>(values.shape(1)) == K;
  if (!flat && !table) throw core::InputError(fmt::format("Sample.{}: an array of shape ({}, {}) is expected", name, n, K));
  const double* data = values.data();
  for (std::size_t k = 0; k < n * K; ++k)
    if (!std::isfinite(data[k])) throw core::InputError(fmt::format("Sample.{}: entry {} is not finite", name, k));
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t a = 0; a < K; ++a) components[a][k] = data[k * K + a];
}

Array vector_copy(const std::vector<double>& v) { return Array(static_cast<py::ssize_t>(v.size()), v.data()); }

template <class F>
auto visit(Sample& sample, F&& f) {
  return std::visit(std::forward<F>(f), sample.system);
}

template <int D>
state::System<D> built(const io::Config& config) {
  state::System<D> s = experiment::build_system<D>(config);
  dynamics::prepare(s);
  return s;
}

Sample load(const std::string& path, const py::object& config) {
  const io::Config c = experiment::with_sample_from_resolved(
      config_from_python(config.is_none() ? py::dict() : config, {"sample.from=" + fmt::format("\"{}\"", path)}), {});
  Sample sample;
  if (c.dim() == 2) sample.system = built<2>(c);
  else sample.system = built<3>(c);
  return sample;
}

template <int D>
state::System<D> from_arrays(const Array& positions, const Array& radii, const std::vector<double>& box, double density,
                             const io::Config& c) {
  const auto n = static_cast<std::size_t>(radii.size());
  if (positions.ndim() != 2 || static_cast<std::size_t>(positions.shape(0)) != n || positions.shape(1) != D)
    throw core::InputError(fmt::format("make_sample: positions must have shape ({}, {})", n, D));
  if (box.size() != static_cast<std::size_t>(D))
    throw core::InputError(fmt::format("make_sample: box must give {} lengths", D));
  io::LammpsData data;
  for (std::size_t k = 0; k < n; ++k) {
    data.id.push_back(static_cast<std::int64_t>(k) + 1);
    data.type.push_back(1);
    data.diameter.push_back(2.0 * radii.data()[k]);
    data.density.push_back(density);
    Vec<3> x = Vec<3>::Zero();
    for (int a = 0; a < D; ++a) x[a] = positions.data()[k * D + static_cast<std::size_t>(a)];
    data.position.push_back(x);
    data.velocity.push_back(Vec<3>::Zero());
    data.spin.push_back(Vec<3>::Zero());
  }
  for (int a = 0; a < D; ++a) data.box_hi[a] = box[static_cast<std::size_t>(a)];
  if (D == 2) {
    data.box_lo[2] = -0.5;
    data.box_hi[2] = 0.5;
  }
  state::System<D> s = io::system_from_lammps<D>(data);
  s.contact = experiment::contact_model_from(c);
  s.neighbors.skin = c.real("integration.skin") * experiment::largest_diameter(s);
  io::validate_system(s, "make_sample");
  dynamics::prepare(s);
  return s;
}

}  // namespace

Sample sample_from_text(const std::string& text, int dim, const std::string& source) {
  Sample sample;
  if (dim == 2) {
    auto s = io::parse_sample<2>(text, source);
    dynamics::prepare(s);
    sample.system = std::move(s);
  } else {
    auto s = io::parse_sample<3>(text, source);
    dynamics::prepare(s);
    sample.system = std::move(s);
  }
  return sample;
}

void bind_sample(py::module_& m) {
  py::class_<Sample>(m, "Sample",
                     "A packing: grains and cell. The arrays are copies (the library stores one array per "
                     "component); assigning one writes it back and evaluates the forces again.")
      .def_property_readonly("dim", &Sample::dim, "space dimension, 2 (disks) or 3 (spheres)")
      .def("__len__", [](Sample& s) { return visit(s, [](auto& sys) { return sys.particles.size(); }); })
      .def_property(
          "positions", [](Sample& s) { return visit(s, [](auto& sys) { return gather(sys.particles.x, false); }); },
          [](Sample& s, const Array& v) {
            visit(s, [&](auto& sys) {
              scatter(sys.particles.x, v, "positions");
              dynamics::prepare(sys);
            });
          },
          "centres, shape (n, dim) [length]; in a periodic cell as stored (not wrapped)")
      .def_property(
          "velocities", [](Sample& s) { return visit(s, [](auto& sys) { return gather(sys.particles.v, false); }); },
          [](Sample& s, const Array& v) { visit(s, [&](auto& sys) { scatter(sys.particles.v, v, "velocities"); }); },
          "velocities, shape (n, dim) [length/time]; in a periodic cell the fluctuation about the mean flow")
      .def_property(
          "spins", [](Sample& s) { return visit(s, [](auto& sys) { return gather(sys.particles.w, true); }); },
          [](Sample& s, const Array& v) { visit(s, [&](auto& sys) { scatter(sys.particles.w, v, "spins"); }); },
          "angular velocities [1/time]: shape (n,) in 2D (about z), (n, 3) in 3D")
      .def_property_readonly("radii", [](Sample& s) { return visit(s, [](auto& sys) { return vector_copy(sys.particles.radius); }); },
                             "radii, shape (n,) [length]")
      .def_property_readonly("masses", [](Sample& s) { return visit(s, [](auto& sys) { return vector_copy(sys.particles.mass); }); },
                             "masses, shape (n,) [mass; per unit thickness in 2D]")
      .def_property_readonly("ids",
                             [](Sample& s) {
                               return visit(s, [](auto& sys) {
                                 const auto& id = sys.particles.id;
                                 return py::array_t<std::int64_t>(static_cast<py::ssize_t>(id.size()), id.data());
                               });
                             },
                             "stable grain identifiers (kept through files), shape (n,)")
      .def_property_readonly("cell",
                             [](Sample& s) {
                               return visit(s, [](auto& sys) {
                                 constexpr int D = std::decay_t<decltype(sys)>::dimension;
                                 Array h({D, D});
                                 for (int a = 0; a < D; ++a)
                                   for (int b = 0; b < D; ++b) h.mutable_at(a, b) = sys.cell.h(a, b);
                                 return h;
                               });
                             },
                             "the cell matrix H, shape (dim, dim) [length]: its columns are the cell vectors (with "
                             "walls, H is diagonal and H[k, k] is the position of the mobile wall of axis k)")
      .def_property_readonly("boundary",
                             [](Sample& s) {
                               return visit(s, [](auto& sys) {
                                 std::vector<std::string> out;
                                 for (const auto b : sys.cell.boundary)
                                   out.push_back(b == geometry::AxisBoundary::walls ? "walls" : "periodic");
                                 return out;
                               });
                             },
                             "per axis: 'walls' or 'periodic'")
      .def_property_readonly("time", [](Sample& s) { return visit(s, [](auto& sys) { return sys.time; }); })
      .def_property_readonly("steps", [](Sample& s) { return visit(s, [](auto& sys) { return sys.steps; }); })
      .def(
          "save",
          [](Sample& s, const py::object& path) {
            const std::string file = py::module_::import("os").attr("fspath")(path).cast<std::string>();
            visit(s, [&](auto& sys) { io::save_sample(file, sys); });
          },
          py::arg("path"), "write a staircase sample file (.sample: the whole state, contact springs included), atomically")
      .def(
          "save_lammps_data",
          [](Sample& s, const py::object& path) {
            const std::string file = py::module_::import("os").attr("fspath")(path).cast<std::string>();
            visit(s, [&](auto& sys) { io::write_lammps_data(file, sys); });
          },
          py::arg("path"), "write the grains as a LAMMPS data file (atom_style sphere; no contact state)")
      .def("__repr__", [](Sample& s) {
        return visit(s, [&](auto& sys) {
          return fmt::format("<staircase.Sample {}D, {} grains>", s.dim(), sys.particles.size());
        });
      });

  m.def(
      "load_sample",
      [](const py::object& path, const py::object& config) {
        return load(py::module_::import("os").attr("fspath")(path).cast<std::string>(), config);
      },
      py::arg("path"), py::arg("config") = py::none(),
      R"(Load a sample as an experiment's sample.from does: a staircase .sample file (the whole state) or a
LAMMPS data file (atom_style sphere, grains only; 2D when every z is 0). config (dict or TOML, as for
staircase.run) gives the contact keys: a .sample keeps its own contact model but for the keys set.
Raises staircase.InputError on a malformed file or an invalid state.)");

  m.def(
      "make_sample",
      [](const Array& positions, const Array& radii, const std::vector<double>& box, double density, const py::object& config) {
        const io::Config c = config_from_python(config.is_none() ? py::dict() : config,
                                                {"sample.dim=" + std::to_string(positions.ndim() == 2 ? positions.shape(1) : 0)});
        Sample sample;
        if (c.dim() == 2) sample.system = from_arrays<2>(positions, radii, box, density, c);
        else sample.system = from_arrays<3>(positions, radii, box, density, c);
        return sample;
      },
      py::arg("positions"), py::arg("radii"), py::arg("box"), py::arg("density") = 1.0, py::arg("config") = py::none(),
      R"(A periodic sample from arrays: positions (n, dim) in the box [0, box[k]), radii (n,), the box
lengths, the grain density (mass per area in 2D), and the contact model of config (dict or TOML;
the defaults of its dimension otherwise). Forces are evaluated.)");
}

}  // namespace staircase::python
