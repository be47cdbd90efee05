#pragma once
// Loading the grains of an experiment from sample.from: a staircase sample (.sample, the whole
// state with contact springs) or a LAMMPS data file (.data or any other name; grains only). The
// contact model of a .sample file is kept, except for the contact keys the experiment sets
// explicitly; a LAMMPS file gets the experiment's contact model (glass Hertz-Mindlin by default in 3D).
#include <string>

#include "staircase/io/config.hpp"
#include "staircase/state/system.hpp"

namespace staircase::experiment {

// The configuration with sample.from resolved as `staircase run` reads it: a relative path that does
// not exist from the current folder is taken from the experiment file's folder (if that one exists;
// experiment_file empty: none), and sample.dim, unless set, is the file's.
io::Config with_sample_from_resolved(const io::Config& config, const std::string& experiment_file);

// Space dimension of a sample or data file (a data file is 2D when every z is 0).
int detect_sample_dimension(const std::string& path);

template <int D>
void load_sample_into(const std::string& path, const io::Config& config, state::System<D>& system);

// The experiment's contact model with only its explicitly set keys applied over base (a different
// contact.law replaces the elastic law with the experiment's parameters).
contact::ContactModel apply_contact_overrides(contact::ContactModel base, const io::Config& config);

}  // namespace staircase::experiment
