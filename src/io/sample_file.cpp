#include "staircase/io/sample_file.hpp"

#include <cctype>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"
#include "text_reader.hpp"

namespace staircase::io {
namespace {

using detail::Fields;
using detail::LineReader;

constexpr std::string_view kMagic = "staircase-sample";
constexpr std::string_view kChecksumKey = "checksum fnv1a64 ";

const char* const kAxisName[] = {"x", "y", "z"};

template <int D>
std::string particle_columns() {
  std::string c = "id radius mass inertia";
  for (int a = 0; a < D; ++a) c += fmt::format(" {}", kAxisName[a]);
  for (int a = 0; a < D; ++a) c += fmt::format(" v{}", kAxisName[a]);
  if constexpr (D == 2) c += " w";
  else c += " wx wy wz";
  c += " angle";
  for (int a = 0; a < D; ++a) c += fmt::format(" f{}", kAxisName[a]);
  if constexpr (D == 2) c += " torque";
  else c += " tx ty tz";
  return c;
}

// Version 2 has no plastic overlap column (hp).
template <int D>
std::string history_columns(int version = kSampleFormatVersion) {
  std::string c;
  for (int a = 0; a < D; ++a) c += fmt::format(" ft{}", kAxisName[a]);
  return c + (version >= 3 ? " fn kt hp sliding" : " fn kt sliding");
}

template <int D>
std::string pair_columns(int version = kSampleFormatVersion) {
  std::string c = "i j";
  for (int a = 0; a < D; ++a) c += fmt::format(" image{}", kAxisName[a]);
  return c + history_columns<D>(version);
}

template <int D>
std::string wall_columns(int version = kSampleFormatVersion) {
  return "particle wall" + history_columns<D>(version);
}

const char* boundary_name(geometry::AxisBoundary b) { return b == geometry::AxisBoundary::periodic ? "periodic" : "walls"; }
const char* control_name(geometry::AxisControl c) { return c == geometry::AxisControl::strain_rate ? "strain_rate" : "stress"; }

using Out = std::back_insert_iterator<fmt::memory_buffer>;

void hex(Out to, double x) { fmt::format_to(to, " {:a}", x); }

template <int D>
void matrix(Out to, const Mat<D>& m) {
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) hex(to, m(a, b));
}

template <int D>
void history_entry(Out to, const neighbor::ContactHistory<D>& h, std::size_t k) {
  for (int a = 0; a < D; ++a) hex(to, h.tangential_force[a][k]);
  hex(to, h.normal_force[k]);
  hex(to, h.tangential_stiffness[k]);
  hex(to, h.plastic_overlap[k]);
  fmt::format_to(to, " {}\n", static_cast<int>(h.sliding[k]));
}

// Line-by-line reading of the body (everything before the checksum line).
class Parser {
 public:
  Parser(std::string_view body, const std::string& source, int version) : r_(body, source), version_(version) {}
  int version() const { return version_; }

  Fields line(std::string_view expected) {
    std::string_view text;
    if (!r_.next(text)) r_.fail(fmt::format("the file ends early: expected {}", expected));
    return Fields(text, r_);
  }
  // Row k (from 0) of a section of n rows; rows begin with a number, so a word means the section
  // is shorter than the counts line says.
  Fields row(std::string_view section, const std::string& columns, std::size_t k, std::size_t n) {
    Fields f = line(fmt::format("row {} of {} of section '{}' ({})", k + 1, n, section, columns));
    const std::string_view first = f.peek();
    if (first.empty() || !(std::isdigit(static_cast<unsigned char>(first.front())) || first.front() == '-'))
      r_.fail(fmt::format("section '{}' ends after {} rows, expected {} (the counts line); found '{}'", section, k, n,
                          first));
    return f;
  }
  // A line "key value" holding one finite double.
  double real_line(std::string_view key) {
    Fields f = line(fmt::format("'{} <value>'", key));
    f.keyword(key);
    const double v = f.real(key);
    f.expect_end(fmt::format("'{} <value>'", key));
    return v;
  }
  bool flag(Fields& f, std::string_view what) { return f.integer(what, 0, 1) == 1; }
  template <int D>
  Mat<D> matrix(Fields& f, std::string_view name) {
    Mat<D> m;
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b) m(a, b) = f.real(fmt::format("{}({}, {})", name, a, b));
    return m;
  }
  template <int D>
  void history_entry(Fields& f, neighbor::ContactHistory<D>& h, std::size_t k) {
    for (int a = 0; a < D; ++a) h.tangential_force[a][k] = f.real(fmt::format("ft{}", kAxisName[a]));
    h.normal_force[k] = f.real("fn");
    h.tangential_stiffness[k] = f.real("kt");
    if (version_ >= 3) h.plastic_overlap[k] = f.real("hp");
    h.sliding[k] = static_cast<std::uint32_t>(f.integer("sliding", 0, 1));
  }
  void section_header(std::string_view name, const std::string& columns) {
    const std::string expected = fmt::format("'{} {}'", name, columns);
    Fields f = line(expected);
    f.keyword(name);
    std::string found;
    while (f.remaining() > 0) {
      if (!found.empty()) found += ' ';
      found += f.word("column");
    }
    if (found != columns)
      r_.fail(fmt::format("section '{}': expected the columns '{}', found '{}'", name, columns, found));
  }
  [[noreturn]] void fail(const std::string& message) const { r_.fail(message); }
  const std::string& source() const { return r_.source(); }
  bool at_end() const { return r_.at_end(); }

 private:
  LineReader r_;
  int version_;
};

struct Counts {
  std::size_t particles = 0, pairs = 0, wall_contacts = 0;
};

// Splits off and verifies the checksum line; returns the body it covers. Checks the version first,
// so that a file of another version is reported as such rather than as corrupted.
std::string_view verified_body(std::string_view text, const std::string& source, int* version_read = nullptr) {
  LineReader first(text, source);
  std::string_view line;
  if (!first.next(line))
    first.fail_at(1, fmt::format("empty file: expected the first line '{} {}'", kMagic, kSampleFormatVersion));
  {
    Fields f(line, first);
    if (f.peek() != kMagic) first.fail(fmt::format("not a staircase sample: expected the first line '{} {}', found '{}'",
                                                   kMagic, kSampleFormatVersion, line));
    f.word("magic");
    const std::int64_t version = f.integer("format version", 0, std::numeric_limits<int>::max());
    if (version < kOldestSampleFormatVersion || version > kSampleFormatVersion)
      first.fail(fmt::format("format version {}: expected {} (this build reads versions {} to {})", version,
                             kSampleFormatVersion, kOldestSampleFormatVersion, kSampleFormatVersion));
    f.expect_end(fmt::format("'{} {}'", kMagic, version));
    if (version_read) *version_read = static_cast<int>(version);
  }
  std::size_t lines = 0;
  for (char c : text) lines += c == '\n';
  if (text.back() != '\n')
    first.fail_at(lines + 1, "the last line has no newline: the file is truncated (expected a final checksum line)");
  const std::size_t start = text.rfind('\n', text.size() - 2) + 1;  // npos + 1 == 0
  const std::string_view last = text.substr(start, text.size() - 1 - start);
  if (last.substr(0, kChecksumKey.size()) != kChecksumKey)
    first.fail_at(lines, fmt::format("expected the final line 'checksum fnv1a64 <16 hex digits>', found '{}': the "
                                     "file is truncated or was not written by staircase",
                                     last.substr(0, 60)));
  const std::string_view digits = last.substr(kChecksumKey.size());
  std::uint64_t stated = 0;
  bool ok = digits.size() == 16;
  for (char c : digits) {
    int v = -1;
    if (c >= '0' && c <= '9') v = c - '0';
    else if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
    if (v < 0) ok = false;
    else stated = stated << 4 | static_cast<std::uint64_t>(v);
  }
  if (!ok) first.fail_at(lines, fmt::format("checksum: expected 16 lowercase hex digits, found '{}'", digits));
  const std::string_view body = text.substr(0, start);
  const std::uint64_t actual = fnv1a64(body);
  if (actual != stated)
    first.fail_at(lines, fmt::format("checksum mismatch: the file states {:016x} but its content gives {:016x}; the "
                                     "file was modified or corrupted",
                                     stated, actual));
  return body;
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ull;
  }
  return hash;
}

template <int D>
std::string format_sample(const state::System<D>& s) {
  constexpr int R = kRotationDofs<D>;
  fmt::memory_buffer out;
  auto to = std::back_inserter(out);
  const auto& p = s.particles;
  fmt::format_to(to, "{} {}\n", kMagic, kSampleFormatVersion);
  fmt::format_to(to, "dimension {}\n", D);
  fmt::format_to(to, "counts particles {} pairs {} wall_contacts {}\n", p.size(), s.pairs.size(), s.wall_contacts.size());
  fmt::format_to(to, "time {:a}\ntime_step {:a}\nsteps {}\n", s.time, s.time_step, s.steps);
  fmt::format_to(to,
                 "energy boundary_work {:a} damping_dissipation {:a} friction_dissipation {:a} boundary_dissipation {:a} "
                 "relaxation_dissipation {:a}\n",
                 s.energy.boundary_work, s.energy.damping_dissipation, s.energy.friction_dissipation,
                 s.energy.boundary_dissipation, s.energy.relaxation_dissipation);
  fmt::format_to(to, "neighbors skin {:a} frozen {}\n", s.neighbors.skin, s.neighbors.frozen() ? 1 : 0);
  const std::pair<const char*, const Mat<D>*> matrices[] = {{"h", &s.cell.h}, {"h_dot", &s.cell.h_dot}, {"h_start", &s.cell.h_start}};
  for (const auto& [name, m] : matrices) {
    fmt::format_to(to, "cell {}", name);
    matrix<D>(to, *m);
    fmt::format_to(to, "\n");
  }
  for (int a = 0; a < D; ++a) {
    const auto& d = s.cell.driver[a];
    fmt::format_to(to, "axis {} boundary {} control {} strain_rate {:a} target_stress {:a} mass {:a} damping {:a}\n", a,
                   boundary_name(s.cell.boundary[a]), control_name(d.control), d.strain_rate, d.target_stress, d.mass,
                   d.damping);
  }
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if constexpr (std::is_same_v<Law, contact::LinearSpring>)
          fmt::format_to(to, "contact linear_spring normal_stiffness {:a} tangential_stiffness {:a}\n",
                         law.normal_stiffness, law.tangential_stiffness);
        else
          fmt::format_to(to, "contact hertz_mindlin young_modulus {:a} poisson_ratio {:a}\n", law.young_modulus,
                         law.poisson_ratio);
      },
      s.contact.elastic);
  fmt::format_to(to, "friction {:a}\nwall_friction {:a}\ndamping_ratio {:a}\nclip_attraction {}\nassociated_sliding {}\n",
                 s.contact.friction_coefficient, s.contact.wall_friction_coefficient, s.contact.damping_ratio,
                 s.contact.clip_attraction ? 1 : 0, s.contact.associated_sliding ? 1 : 0);
  fmt::format_to(to, "wall_force lower");
  for (int a = 0; a < D; ++a) hex(to, s.wall_force_lower[a]);
  fmt::format_to(to, " upper");
  for (int a = 0; a < D; ++a) hex(to, s.wall_force_upper[a]);
  fmt::format_to(to, "\nstress current {}", s.stress_current ? 1 : 0);
  matrix<D>(to, s.stress);
  fmt::format_to(to, "\n");

  fmt::format_to(to, "particles {}\n", particle_columns<D>());
  for (std::size_t k = 0; k < p.size(); ++k) {
    fmt::format_to(to, "{}", p.id[k]);
    hex(to, p.radius[k]);
    hex(to, p.mass[k]);
    hex(to, p.inertia[k]);
    for (int a = 0; a < D; ++a) hex(to, p.x[a][k]);
    for (int a = 0; a < D; ++a) hex(to, p.v[a][k]);
    for (int a = 0; a < R; ++a) hex(to, p.w[a][k]);
    hex(to, p.angle[k]);
    for (int a = 0; a < D; ++a) hex(to, p.f[a][k]);
    for (int a = 0; a < R; ++a) hex(to, p.torque[a][k]);
    fmt::format_to(to, "\n");
  }
  fmt::format_to(to, "pairs {}\n", pair_columns<D>());
  // In (i, j) order: the file does not depend on how the engine groups its list.
  for (const std::uint32_t k : s.pairs.key_order()) {
    fmt::format_to(to, "{} {}", s.pairs.i[k], s.pairs.j[k]);
    for (int a = 0; a < D; ++a) fmt::format_to(to, " {}", static_cast<int>(s.pairs.image[a][k]));
    history_entry<D>(to, s.pairs.history, k);
  }
  fmt::format_to(to, "wall_contacts {}\n", wall_columns<D>());
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
    fmt::format_to(to, "{} {}", s.wall_contacts.particle[k], static_cast<int>(s.wall_contacts.wall[k]));
    history_entry<D>(to, s.wall_contacts.history, k);
  }
  std::string text = fmt::to_string(out);
  text += fmt::format("{}{:016x}\n", kChecksumKey, fnv1a64(text));
  return text;
}

template <int D>
void save_sample(const std::filesystem::path& path, const state::System<D>& system) {
  write_file_atomically(path, format_sample(system));
}

template <int D>
void checkpoint(const std::filesystem::path& path, state::System<D>& s) {
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  save_sample(path, s);
}

int sample_dimension(const std::filesystem::path& path) {
  const std::string text = detail::read_text_file(path);
  int version = 0;
  const std::string_view body = verified_body(text, path.string(), &version);
  Parser in(body, path.string(), version);
  in.line("the version line");
  Fields f = in.line("'dimension 2' or 'dimension 3'");
  f.keyword("dimension");
  const auto d = static_cast<int>(f.integer("dimension", 2, 3));
  f.expect_end("'dimension <2|3>'");
  return d;
}

template <int D>
state::System<D> parse_sample(std::string_view text, const std::string& source) {
  constexpr int R = kRotationDofs<D>;
  constexpr std::int64_t kMaxIndex = std::numeric_limits<std::uint32_t>::max();
  int version = 0;
  const std::string_view body = verified_body(text, source, &version);
  Parser in(body, source, version);
  state::System<D> s;
  in.line("the version line");  // checked by verified_body
  {
    Fields f = in.line("'dimension <2|3>'");
    f.keyword("dimension");
    const std::int64_t d = f.integer("dimension", 2, 3);
    if (d != D) in.fail(fmt::format("dimension {}: expected {} (read this file with load_sample<{}>)", d, D, d));
    f.expect_end("'dimension <2|3>'");
  }
  Counts n;
  {
    Fields f = in.line("'counts particles <N> pairs <M> wall_contacts <W>'");
    f.keyword("counts");
    f.keyword("particles");
    n.particles = static_cast<std::size_t>(f.integer("particle count", 0, kMaxIndex));
    f.keyword("pairs");
    n.pairs = static_cast<std::size_t>(f.integer("pair count", 0, kMaxIndex));
    f.keyword("wall_contacts");
    n.wall_contacts = static_cast<std::size_t>(f.integer("wall contact count", 0, kMaxIndex));
    f.expect_end("'counts particles <N> pairs <M> wall_contacts <W>'");
    // Every row takes two characters at least: counts that the file cannot hold (a typo, a
    // truncated file) are refused before the arrays are allocated.
    const double rows = static_cast<double>(n.particles) + static_cast<double>(n.pairs) +
                        static_cast<double>(n.wall_contacts);
    if (2.0 * rows > static_cast<double>(body.size()))
      in.fail(fmt::format("the counts line announces {} rows, more than a file of {} bytes can hold", rows,
                          body.size()));
  }
  s.time = in.real_line("time");
  s.time_step = in.real_line("time_step");
  {
    Fields f = in.line("'steps <count>'");
    f.keyword("steps");
    s.steps = f.integer("steps", 0, std::numeric_limits<std::int64_t>::max());
    f.expect_end("'steps <count>'");
  }
  {
    const char* expected = "'energy boundary_work <> damping_dissipation <> friction_dissipation <> boundary_dissipation <> relaxation_dissipation <>'";
    Fields f = in.line(expected);
    f.keyword("energy");
    f.keyword("boundary_work");
    s.energy.boundary_work = f.real("boundary_work");
    f.keyword("damping_dissipation");
    s.energy.damping_dissipation = f.real("damping_dissipation");
    f.keyword("friction_dissipation");
    s.energy.friction_dissipation = f.real("friction_dissipation");
    f.keyword("boundary_dissipation");
    s.energy.boundary_dissipation = f.real("boundary_dissipation");
    f.keyword("relaxation_dissipation");
    s.energy.relaxation_dissipation = f.real("relaxation_dissipation");
    f.expect_end(expected);
  }
  bool frozen = false;
  {
    Fields f = in.line("'neighbors skin <length> frozen <0|1>'");
    f.keyword("neighbors");
    f.keyword("skin");
    s.neighbors.skin = f.real("skin");
    if (!(s.neighbors.skin >= 0.0)) f.fail("skin", "a length >= 0", fmt::format("{}", s.neighbors.skin));
    f.keyword("frozen");
    frozen = in.flag(f, "frozen");
    f.expect_end("'neighbors skin <length> frozen <0|1>'");
  }
  const std::pair<const char*, Mat<D>*> matrices[] = {{"h", &s.cell.h}, {"h_dot", &s.cell.h_dot}, {"h_start", &s.cell.h_start}};
  for (const auto& [name, m] : matrices) {
    const std::string expected = fmt::format("'cell {} <{} numbers, row by row>'", name, D * D);
    Fields f = in.line(expected);
    f.keyword("cell");
    f.keyword(name);
    *m = in.matrix<D>(f, name);
    f.expect_end(expected);
  }
  for (int a = 0; a < D; ++a) {
    const char* expected =
        "'axis <k> boundary <periodic|walls> control <strain_rate|stress> strain_rate <> target_stress <> mass <> "
        "damping <>'";
    Fields f = in.line(expected);
    f.keyword("axis");
    f.keyword(std::to_string(a));
    f.keyword("boundary");
    const std::string_view boundary = f.peek();
    if (boundary == "periodic") s.cell.boundary[a] = geometry::AxisBoundary::periodic;
    else if (boundary == "walls") s.cell.boundary[a] = geometry::AxisBoundary::walls;
    else f.fail("boundary", "'periodic' or 'walls'", boundary);
    f.word("boundary");
    f.keyword("control");
    auto& d = s.cell.driver[a];
    const std::string_view control = f.peek();
    if (control == "strain_rate") d.control = geometry::AxisControl::strain_rate;
    else if (control == "stress") d.control = geometry::AxisControl::stress;
    else f.fail("control", "'strain_rate' or 'stress'", control);
    f.word("control");
    f.keyword("strain_rate");
    d.strain_rate = f.real("strain_rate");
    f.keyword("target_stress");
    d.target_stress = f.real("target_stress");
    f.keyword("mass");
    d.mass = f.real("mass");
    f.keyword("damping");
    d.damping = f.real("damping");
    f.expect_end(expected);
  }
  {
    const char* expected = "'contact linear_spring normal_stiffness <> tangential_stiffness <>' or 'contact hertz_mindlin young_modulus <> poisson_ratio <>'";
    Fields f = in.line(expected);
    f.keyword("contact");
    const std::string_view law = f.peek();
    if (law == "linear_spring") {
      f.word("law");
      contact::LinearSpring l;
      f.keyword("normal_stiffness");
      l.normal_stiffness = f.real("normal_stiffness");
      f.keyword("tangential_stiffness");
      l.tangential_stiffness = f.real("tangential_stiffness");
      s.contact.elastic = l;
    } else if (law == "hertz_mindlin") {
      f.word("law");
      contact::HertzMindlin l;
      f.keyword("young_modulus");
      l.young_modulus = f.real("young_modulus");
      f.keyword("poisson_ratio");
      l.poisson_ratio = f.real("poisson_ratio");
      s.contact.elastic = l;
    } else {
      f.fail("contact law", "'linear_spring' or 'hertz_mindlin'", law);
    }
    f.expect_end(expected);
  }
  s.contact.friction_coefficient = in.real_line("friction");
  s.contact.wall_friction_coefficient = in.real_line("wall_friction");
  s.contact.damping_ratio = in.real_line("damping_ratio");
  {
    Fields f = in.line("'clip_attraction <0|1>'");
    f.keyword("clip_attraction");
    s.contact.clip_attraction = in.flag(f, "clip_attraction");
    f.expect_end("'clip_attraction <0|1>'");
  }
  if (in.version() >= 3) {
    Fields f = in.line("'associated_sliding <0|1>'");
    f.keyword("associated_sliding");
    s.contact.associated_sliding = in.flag(f, "associated_sliding");
    f.expect_end("'associated_sliding <0|1>'");
    if (s.contact.associated_sliding && s.cell.any_walls())
      in.fail("associated_sliding 1 in a cell with walls: associated sliding is that of grain pairs in a periodic cell");
  }
  {
    const std::string expected = fmt::format("'wall_force lower <{} numbers> upper <{} numbers>'", D, D);
    Fields f = in.line(expected);
    f.keyword("wall_force");
    f.keyword("lower");
    for (int a = 0; a < D; ++a) s.wall_force_lower[a] = f.real(fmt::format("lower[{}]", a));
    f.keyword("upper");
    for (int a = 0; a < D; ++a) s.wall_force_upper[a] = f.real(fmt::format("upper[{}]", a));
    f.expect_end(expected);
  }
  {
    const std::string expected = fmt::format("'stress current <0|1> <{} numbers, row by row>'", D * D);
    Fields f = in.line(expected);
    f.keyword("stress");
    f.keyword("current");
    s.stress_current = in.flag(f, "current");
    s.stress = in.matrix<D>(f, "stress");
    f.expect_end(expected);
  }

  auto& p = s.particles;
  in.section_header("particles", particle_columns<D>());
  p.resize(n.particles);
  const std::string particle_row = fmt::format("a particle row '{}'", particle_columns<D>());
  for (std::size_t k = 0; k < n.particles; ++k) {
    Fields f = in.row("particles", particle_columns<D>(), k, n.particles);
    p.id[k] = f.integer("id", std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
    p.radius[k] = f.real("radius");
    if (!(p.radius[k] > 0.0)) f.fail("radius", "a positive length", fmt::format("{:a}", p.radius[k]));
    const double mass = f.real("mass");
    if (!(mass > 0.0)) f.fail("mass", "a positive mass", fmt::format("{:a}", mass));
    const double inertia = f.real("inertia");
    if (!(inertia > 0.0)) f.fail("inertia", "a positive moment of inertia", fmt::format("{:a}", inertia));
    p.mass[k] = mass;
    p.inertia[k] = inertia;
    p.inv_mass[k] = 1.0 / mass;  // as in Particles::set_mass
    p.inv_inertia[k] = 1.0 / inertia;
    for (int a = 0; a < D; ++a) p.x[a][k] = f.real(kAxisName[a]);
    for (int a = 0; a < D; ++a) p.v[a][k] = f.real(fmt::format("v{}", kAxisName[a]));
    for (int a = 0; a < R; ++a) p.w[a][k] = f.real(D == 2 ? std::string("w") : fmt::format("w{}", kAxisName[a]));
    p.angle[k] = f.real("angle");
    for (int a = 0; a < D; ++a) p.f[a][k] = f.real(fmt::format("f{}", kAxisName[a]));
    for (int a = 0; a < R; ++a) p.torque[a][k] = f.real(D == 2 ? std::string("torque") : fmt::format("t{}", kAxisName[a]));
    f.expect_end(particle_row);
  }

  in.section_header("pairs", pair_columns<D>(in.version()));
  auto& pairs = s.pairs;
  pairs.i.resize(n.pairs);
  pairs.j.resize(n.pairs);
  for (auto& a : pairs.image) a.resize(n.pairs);
  pairs.history.resize(n.pairs);
  const std::string pair_row = fmt::format("a pair row '{}'", pair_columns<D>(in.version()));
  for (std::size_t k = 0; k < n.pairs; ++k) {
    Fields f = in.row("pairs", pair_columns<D>(in.version()), k, n.pairs);
    const auto top = static_cast<std::int64_t>(n.particles) - 1;
    pairs.i[k] = static_cast<std::uint32_t>(f.integer("i", 0, top));
    pairs.j[k] = static_cast<std::uint32_t>(f.integer("j", pairs.i[k] + 1, top));
    for (int a = 0; a < D; ++a)
      pairs.image[a][k] = static_cast<std::int32_t>(f.integer(fmt::format("image{}", kAxisName[a]), -128, 127));
    in.history_entry<D>(f, pairs.history, k);
    f.expect_end(pair_row);
    if (k > 0 && pairs.key(k) <= pairs.key(k - 1))
      in.fail(fmt::format("pair ({}, {}) after ({}, {}): expected pairs sorted by (i, j), each once", pairs.i[k],
                          pairs.j[k], pairs.i[k - 1], pairs.j[k - 1]));
  }

  in.section_header("wall_contacts", wall_columns<D>(in.version()));
  auto& walls = s.wall_contacts;
  walls.particle.resize(n.wall_contacts);
  walls.wall.resize(n.wall_contacts);
  walls.history.resize(n.wall_contacts);
  const std::string wall_row = fmt::format("a wall contact row '{}'", wall_columns<D>(in.version()));
  for (std::size_t k = 0; k < n.wall_contacts; ++k) {
    Fields f = in.row("wall_contacts", wall_columns<D>(in.version()), k, n.wall_contacts);
    walls.particle[k] = static_cast<std::uint32_t>(f.integer("particle", 0, static_cast<std::int64_t>(n.particles) - 1));
    const auto wall = static_cast<std::uint8_t>(f.integer("wall", 0, 2 * D - 1));
    if (!s.cell.walled(wall / 2))
      f.fail("wall", fmt::format("a wall of a walled axis (axis {} is periodic)", wall / 2), std::to_string(wall));
    walls.wall[k] = wall;
    in.history_entry<D>(f, walls.history, k);
    f.expect_end(wall_row);
    if (k > 0 && walls.key(k) <= walls.key(k - 1))
      in.fail("wall contacts out of order: expected them sorted by (particle, wall), each once");
  }
  if (!in.at_end()) {
    Fields f = in.line("");
    in.fail(fmt::format("unexpected line after the last section, starting '{}': expected the checksum line",
                        f.remaining() > 0 ? f.peek() : std::string_view{}));
  }

  try {
    s.cell.validate();
    s.contact.validate();
  } catch (const std::invalid_argument& e) {
    throw core::InputError(fmt::format("{}: {}", source, e.what()));
  }
  if (frozen) s.neighbors.freeze(s.pairs, s.wall_contacts);
  return s;
}

template <int D>
state::System<D> load_sample(const std::filesystem::path& path) {
  return parse_sample<D>(detail::read_text_file(path), path.string());
}

template <int D>
void resume(state::System<D>& s) {
  s.cell.validate();
  s.contact.validate();
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
}

template std::string format_sample<2>(const state::System<2>&);
template std::string format_sample<3>(const state::System<3>&);
template void save_sample<2>(const std::filesystem::path&, const state::System<2>&);
template void save_sample<3>(const std::filesystem::path&, const state::System<3>&);
template void checkpoint<2>(const std::filesystem::path&, state::System<2>&);
template void checkpoint<3>(const std::filesystem::path&, state::System<3>&);
template state::System<2> parse_sample<2>(std::string_view, const std::string&);
template state::System<3> parse_sample<3>(std::string_view, const std::string&);
template state::System<2> load_sample<2>(const std::filesystem::path&);
template state::System<3> load_sample<3>(const std::filesystem::path&);
template void resume<2>(state::System<2>&);
template void resume<3>(state::System<3>&);

}  // namespace staircase::io
