#include "staircase/experiment/sample_loader.hpp"

#include <filesystem>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/lammps_data.hpp"
#include "staircase/io/sample_file.hpp"

namespace staircase::experiment {
namespace {

bool is_sample_file(const std::string& path) {
  return path.size() >= 7 && path.compare(path.size() - 7, 7, ".sample") == 0;
}

}  // namespace

io::Config with_sample_from_resolved(const io::Config& config, const std::string& experiment_file) {
  std::string from = config.text("sample.from");
  if (from.empty()) return config;
  std::vector<std::string> resolved;
  const std::filesystem::path path(from);
  if (path.is_relative() && !std::filesystem::exists(path) && !experiment_file.empty()) {
    const auto beside = std::filesystem::path(experiment_file).parent_path() / path;
    if (std::filesystem::exists(beside)) {
      from = beside.lexically_normal().string();
      resolved.push_back("sample.from=\"" + from + "\"");
    }
  }
  // The file decides the dimension unless the experiment says it (and with it the defaults).
  if (!config.is_set("sample.dim")) resolved.push_back("sample.dim=" + std::to_string(detect_sample_dimension(from)));
  return resolved.empty() ? config : config.with_overrides(resolved);
}

int detect_sample_dimension(const std::string& path) {
  if (is_sample_file(path)) return io::sample_dimension(path);
  const io::LammpsData data = io::read_lammps_data(path);
  for (const auto& x : data.position)
    if (x[2] != 0.0) return 3;
  return 2;
}

contact::ContactModel apply_contact_overrides(contact::ContactModel base, const io::Config& c) {
  const contact::ContactModel fresh = contact_model_from(c);
  if (c.is_set("contact.law") && fresh.elastic.index() != base.elastic.index()) {
    base.elastic = fresh.elastic;  // another law: every elastic parameter from the experiment
  } else if (auto* linear = std::get_if<contact::LinearSpring>(&base.elastic)) {
    // Only the keys the experiment sets; the others keep the sample's values.
    const auto& wanted = std::get<contact::LinearSpring>(fresh.elastic);
    const double ratio = linear->normal_stiffness > 0.0 ? linear->tangential_stiffness / linear->normal_stiffness : 0.0;
    if (c.is_set("contact.kappa") || c.is_set("contact.normal_stiffness")) linear->normal_stiffness = wanted.normal_stiffness;
    linear->tangential_stiffness = (c.is_set("contact.stiffness_ratio") ? c.real("contact.stiffness_ratio") : ratio) *
                                   linear->normal_stiffness;
  } else if (auto* hertz = std::get_if<contact::HertzMindlin>(&base.elastic)) {
    if (c.is_set("contact.young_modulus")) hertz->young_modulus = c.real("contact.young_modulus");
    if (c.is_set("contact.poisson_ratio")) hertz->poisson_ratio = c.real("contact.poisson_ratio");
  }
  if (c.is_set("contact.friction")) base.friction_coefficient = fresh.friction_coefficient;
  if (c.is_set("contact.wall_friction")) base.wall_friction_coefficient = fresh.wall_friction_coefficient;
  if (c.is_set("contact.damping")) base.damping_ratio = fresh.damping_ratio;
  if (c.is_set("contact.clip_attraction")) base.clip_attraction = fresh.clip_attraction;
  return base;
}

template <int D>
void load_sample_into(const std::string& path, const io::Config& c, state::System<D>& s) {
  const int dim = detect_sample_dimension(path);
  if (dim != D)
    throw core::InputError(fmt::format("sample.from = \"{}\": the file holds a {}D sample but the experiment is {}D "
                                 "(sample.dim)", path, dim, D));
  if (is_sample_file(path)) {
    s = io::load_sample<D>(path);
    s.contact = apply_contact_overrides(s.contact, c);
  } else {
    s = system_from_lammps<D>(io::read_lammps_data(path));
    s.contact = contact_model_from(c);
  }
  // A perturbation at the level of rounding: what a result must not depend on (docs/theory.md 7).
  if (const double jitter = c.real("sample.position_jitter"); jitter > 0.0) {
    std::mt19937_64 random(static_cast<std::uint64_t>(c.integer("sample.seed")));
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double amplitude = jitter * 2.0 * s.particles.largest_radius();
    for (int a = 0; a < D; ++a)
      for (double& x : s.particles.x[a]) x += amplitude * unit(random);
  }
}

template void load_sample_into(const std::string&, const io::Config&, state::System<2>&);
template void load_sample_into(const std::string&, const io::Config&, state::System<3>&);

}  // namespace staircase::experiment
