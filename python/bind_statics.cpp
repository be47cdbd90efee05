// The statics of a state: its contacts and the stiffness matrix of its contact network (theory 10.2)
// as the arrays scipy.sparse.csc_matrix takes.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include "bindings.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/limit/indeterminacy.hpp"
#include "staircase/sem/contact_network.hpp"
#include "staircase/sem/elastic_moduli.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase::python {
namespace {

template <class T>
py::array_t<T> array_of(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

template <int D>
py::dict contacts_of(const state::System<D>& s) {
  std::vector<std::int64_t> i, j, wall;
  std::vector<double> normal, tangential;
  std::vector<std::int32_t> image;
  std::vector<bool> sliding;
  const auto add = [&](std::int64_t a, std::int64_t b, std::int64_t w, const auto& history, std::size_t k,
                       const std::array<std::int32_t, D>& img) {
    if (!(history.normal_force[k] > 0.0)) return;  // not touching at the last force evaluation
    i.push_back(a);
    j.push_back(b);
    wall.push_back(w);
    normal.push_back(history.normal_force[k]);
    for (int d = 0; d < D; ++d) tangential.push_back(history.tangential_force[d][k]);
    for (int d = 0; d < D; ++d) image.push_back(img[d]);
    sliding.push_back(history.sliding[k] != 0);
  };
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    std::array<std::int32_t, D> img{};
    for (int d = 0; d < D; ++d) img[d] = s.pairs.image[d][k];
    add(s.pairs.i[k], s.pairs.j[k], -1, s.pairs.history, k, img);
  }
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k)
    add(s.wall_contacts.particle[k], -1, s.wall_contacts.wall[k], s.wall_contacts.history, k, {});
  const auto n = static_cast<py::ssize_t>(i.size());
  py::array_t<double> ft({n, static_cast<py::ssize_t>(D)});
  std::copy(tangential.begin(), tangential.end(), ft.mutable_data());
  py::array_t<std::int32_t> im({n, static_cast<py::ssize_t>(D)});
  std::copy(image.begin(), image.end(), im.mutable_data());
  py::array_t<bool> sl(n);
  for (py::ssize_t k = 0; k < n; ++k) sl.mutable_at(k) = sliding[static_cast<std::size_t>(k)];
  py::dict out;
  out["i"] = array_of(i);
  out["j"] = array_of(j);
  out["wall"] = array_of(wall);
  out["image"] = im;
  out["normal_force"] = array_of(normal);
  out["tangential_force"] = ft;
  out["sliding"] = sl;
  return out;
}

template <int D>
py::dict stiffness_of(state::System<D>& s, const std::string& rule, bool spring, bool geometric, bool load,
                      bool remove_rattlers) {
  sem::StiffnessParts parts;
  parts.spring = spring;
  parts.geometric = geometric;
  parts.load = load;
  if (rule == "non-associated") parts.sliding_rule = sem::SlidingRule::non_associated;
  else if (rule == "associated") parts.sliding_rule = sem::SlidingRule::associated;
  else throw core::InputError(fmt::format("sliding_rule = \"{}\": \"non-associated\" or \"associated\"", rule));
  sem::NetworkOptions options;
  options.remove_rattlers = remove_rattlers;
  const sem::ContactNetwork<D> network = sem::build_network(s, options);
  Eigen::SparseMatrix<double> k = sem::assemble_stiffness(s, network, parts, dynamics::axis_stress(s));
  k.makeCompressed();
  const auto nnz = static_cast<py::ssize_t>(k.nonZeros());
  const auto cols = static_cast<py::ssize_t>(k.cols());
  py::array_t<std::int64_t> indptr(cols + 1), indices(nnz);
  py::array_t<double> data(nnz);
  for (py::ssize_t c = 0; c <= cols; ++c) indptr.mutable_at(c) = k.outerIndexPtr()[c];
  for (py::ssize_t e = 0; e < nnz; ++e) {
    indices.mutable_at(e) = k.innerIndexPtr()[e];
    data.mutable_at(e) = k.valuePtr()[e];
  }
  std::vector<int> walls(network.dofs.wall.begin(), network.dofs.wall.end());
  std::vector<std::string> status;
  for (const auto st : network.status)
    status.emplace_back(st == sem::ContactStatus::sticking ? "sticking" : st == sem::ContactStatus::sliding ? "sliding" : "open");
  py::dict dofs;
  dofs["translation"] = array_of(network.dofs.translation);
  dofs["rotation"] = array_of(network.dofs.rotation);
  dofs["wall"] = array_of(walls);
  py::dict net;
  std::vector<std::int64_t> i(network.grain_i.begin(), network.grain_i.end()), j, wall(network.wall.begin(), network.wall.end());
  for (std::size_t c = 0; c < network.size(); ++c) j.push_back(network.is_wall(c) ? -1 : network.grain_j[c]);
  net["i"] = array_of(i);
  net["j"] = array_of(j);
  net["wall"] = array_of(wall);
  net["status"] = status;
  py::dict out;
  out["indptr"] = indptr;
  out["indices"] = indices;
  out["data"] = data;
  out["shape"] = py::make_tuple(k.rows(), k.cols());
  out["dofs"] = dofs;
  out["contacts"] = net;
  return out;
}

template <int D>
py::dict moduli_of(const state::System<D>& s) {
  sem::ElasticModuli e;
  {
    py::gil_scoped_release release;
    e = sem::elastic_moduli(s);
  }
  py::array_t<double> c({static_cast<py::ssize_t>(e.stiffness.rows()), static_cast<py::ssize_t>(e.stiffness.cols())});
  for (Eigen::Index a = 0; a < e.stiffness.rows(); ++a)
    for (Eigen::Index b = 0; b < e.stiffness.cols(); ++b) c.mutable_at(a, b) = e.stiffness(a, b);
  py::dict out;
  out["stiffness"] = c;
  out["periodic"] = e.periodic;
  out["bulk_modulus"] = e.bulk_modulus;
  out["shear_modulus"] = e.shear_modulus;
  out["deviatoric_shear_modulus"] = e.deviatoric_shear_modulus;
  out["young_modulus"] = e.young_modulus;
  out["poisson_ratio"] = e.poisson_ratio;
  out["contacts"] = e.contacts;
  out["grains"] = e.grains;
  out["dofs"] = e.dofs;
  return out;
}

template <int D>
py::dict indeterminacy_of(const state::System<D>& s) {
  limit::Indeterminacy h;
  {
    py::gil_scoped_release release;
    h = limit::indeterminacy(s);
  }
  py::dict out;
  out["degree"] = h.degree;
  out["mechanisms"] = h.mechanisms;
  out["unknowns"] = h.unknowns;
  out["dofs"] = h.dofs;
  out["rank"] = h.rank;
  out["contacts"] = h.contacts;
  out["sliding"] = h.sliding;
  out["grains"] = h.grains;
  out["seconds"] = h.seconds;
  return out;
}

}  // namespace

void bind_statics(py::module_& m) {
  m.def(
      "moduli",
      [](Sample& sample) { return std::visit([](auto& s) { return moduli_of(s); }, sample.system); },
      py::arg("sample"),
      R"(The elastic moduli of the sample's contact network from its stiffness matrix (theory 10.4), as
test.kind = "moduli" computes them: a dict with stiffness (the matrix C of the stress increments
on the strain increments [stress]; walls: the normal components, d x d; periodic: d(d+1)/2 square),
bulk_modulus, shear_modulus, deviatoric_shear_modulus, young_modulus, poisson_ratio, and the
network's contacts, grains and DOFs. Raises RuntimeError when the network has floppy modes.)");

  m.def(
      "indeterminacy",
      [](Sample& sample) { return std::visit([](auto& s) { return indeterminacy_of(s); }, sample.system); },
      py::arg("sample"),
      R"(The degree of force indeterminacy h and the number of mechanisms k of the sample's contact
network (theory 13.1): h = N_f - rank(H), k = N_dof - rank(H), with N_f the force unknowns (d per
sticking contact, 1 per sliding one) and H the equilibrium matrix; a dict with degree (h),
mechanisms (k), unknowns, dofs, rank, contacts, sliding, grains and seconds.)");

  m.def(
      "contacts",
      [](Sample& sample) {
        return std::visit([](auto& s) { return contacts_of(s); }, sample.system);
      },
      py::arg("sample"),
      R"(The touching contacts of a sample at its last force evaluation, as a dict of numpy arrays:
i, j (grain indices; j = -1 for a wall contact), wall (-1 for a grain pair, else 2 k for the fixed
wall of axis k and 2 k + 1 for its mobile wall), image (n, dim: the periodic image of j, in cell
vectors), normal_force (n,) [force; per unit thickness in 2D], tangential_force (n, dim) [force:
on j, or on the wall], sliding (n,) bool: on the Coulomb cone.)");

  m.def(
      "stiffness_matrix",
      [](Sample& sample, const std::string& sliding_rule, bool spring, bool geometric, bool load, bool remove_rattlers) {
        return std::visit(
            [&](auto& s) { return stiffness_of(s, sliding_rule, spring, geometric, load, remove_rattlers); },
            sample.system);
      },
      py::arg("sample"), py::arg("sliding_rule") = "non-associated", py::arg("spring") = true,
      py::arg("geometric") = true, py::arg("load") = true, py::arg("remove_rattlers") = true,
      R"(The stiffness matrix K = -d f_int / dU of the sample's contact network (docs/theory.md 10.2),
dF_ext = K dU, with each contact's status from the state (sticking, or sliding where the DEM left
it on its cone). Returns a dict: indptr, indices, data and shape, the arrays of
scipy.sparse.csc_matrix((data, indices, indptr), shape=shape) (explicit zeros kept: the pattern
covers every contact of the network); dofs: translation and rotation (n,), the first DOF of each
grain's translations (dim of them) and rotations (1 in 2D, 3 in 3D), -1 for a grain outside the
network (a rattler), and wall (dim,), the DOF of each axis's mobile wall (its outward normal
displacement), -1 if none; contacts: i, j, wall and status of the network's contacts.
sliding_rule: "non-associated" (dF_T = s mu dF_N) or "associated"; spring, geometric, load: the
parts of K (theory 10.2); remove_rattlers: False keeps every grain that touches (small systems).)");
}

}  // namespace staircase::python
