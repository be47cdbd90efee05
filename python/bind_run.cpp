// staircase.run: one experiment, as `staircase run` runs it, with its curve and summary read back.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <variant>

#include <unistd.h>

#include <fmt/format.h>

#include "bindings.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/experiment/run_experiment.hpp"
#include "staircase/experiment/sample_loader.hpp"
#include "staircase/io/sample_file.hpp"

namespace staircase::python {
namespace {

// A TOML literal of a Python value: repr of a float round-trips, so the dict and its TOML twin
// give the same double.
std::string toml_literal(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (py::isinstance<py::float_>(value)) {
    const double x = value.cast<double>();
    if (!std::isfinite(x)) throw core::InputError(fmt::format("key '{}' = {}: not a finite number", key, x));
    return py::repr(value).cast<std::string>();
  }
  if (py::isinstance<py::str>(value)) {
    std::string out = "\"";
    for (const char ch : value.cast<std::string>()) {
      if (ch == '"' || ch == '\\') out += '\\';
      if (static_cast<unsigned char>(ch) < 0x20) {
        out += fmt::format("\\u{:04x}", static_cast<int>(ch));
        continue;
      }
      out += ch;
    }
    return out + "\"";
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::string out = "[";
    bool first = true;
    for (const auto& item : value) {
      out += (first ? "" : ", ") + toml_literal(item, key);
      first = false;
    }
    return out + "]";
  }
  throw core::InputError(fmt::format("key '{}': a value of Python type {} is not a configuration value (bool, int, "
                                     "float, str or a list of them)", key,
                                     py::str(value.get_type().attr("__name__")).cast<std::string>()));
}

void dict_overrides(const py::dict& dict, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [name, value] : dict) {
    if (!py::isinstance<py::str>(name))
      throw core::InputError(fmt::format("configuration dict{}: the keys are names (str)", prefix.empty() ? "" : " " + prefix));
    const std::string key = prefix.empty() ? name.cast<std::string>() : prefix + "." + name.cast<std::string>();
    if (py::isinstance<py::dict>(value)) dict_overrides(value.cast<py::dict>(), key, out);
    else out.push_back(key + "=" + toml_literal(value, key));
  }
}

// One curve.csv column: numbers as float64, true/false as bool, anything else as str.
py::object column_array(const std::vector<std::string>& cells) {
  bool numbers = true, booleans = true;
  std::vector<double> values(cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const std::string& cell = cells[k];
    booleans = booleans && (cell == "true" || cell == "false");
    char* end = nullptr;
    values[k] = std::strtod(cell.c_str(), &end);
    numbers = numbers && !cell.empty() && end == cell.c_str() + cell.size();
  }
  if (numbers) return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
  const py::module_ numpy = py::module_::import("numpy");
  if (booleans) {
    py::array_t<bool> out(static_cast<py::ssize_t>(cells.size()));
    auto view = out.mutable_unchecked<1>();
    for (std::size_t k = 0; k < cells.size(); ++k) view(static_cast<py::ssize_t>(k)) = cells[k] == "true";
    return py::object(std::move(out));
  }
  return numpy.attr("array")(py::cast(cells));
}

py::dict read_curve(const std::filesystem::path& file) {
  py::dict curve;
  std::ifstream in(file);
  if (!in) return curve;
  std::string line;
  if (!std::getline(in, line)) return curve;
  const auto split = [](const std::string& text) {
    std::vector<std::string> out;
    std::stringstream stream(text);
    std::string cell;
    while (std::getline(stream, cell, ',')) out.push_back(cell);
    if (!text.empty() && text.back() == ',') out.emplace_back();
    return out;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::vector<std::string>> columns(header.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != header.size()) break;  // a row being written when the run was stopped
    for (std::size_t k = 0; k < cells.size(); ++k) columns[k].push_back(cells[k]);
  }
  for (std::size_t k = 0; k < header.size(); ++k) curve[py::str(header[k])] = column_array(columns[k]);
  return curve;
}

struct RunResult {
  py::dict curve;
  py::dict summary;
  py::object out_dir = py::none();
  int status = 0;
  int dim = 2;
  std::string final_sample;  // final.sample's text, empty if the run wrote none
};

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::atomic<unsigned> g_run_counter{0};

}  // namespace

std::string experiment_file_of(const py::object& config) {
  if (config.is_none() || py::isinstance<py::dict>(config)) return {};
  const py::module_ os = py::module_::import("os");
  if (py::isinstance(config, os.attr("PathLike"))) return os.attr("fspath")(config).cast<std::string>();
  if (!py::isinstance<py::str>(config)) return {};
  const std::string text = config.cast<std::string>();
  const bool is_path = text.find('\n') == std::string::npos && text.ends_with(".toml");
  return is_path ? text : std::string();
}

io::Config config_from_python(const py::object& config, const std::vector<std::string>& sets) {
  if (config.is_none()) return io::Config::parse(io::embedded_default_experiment(), "<embedded default>", sets);
  if (py::isinstance<py::dict>(config)) {
    std::vector<std::string> overrides;
    dict_overrides(config.cast<py::dict>(), "", overrides);
    overrides.insert(overrides.end(), sets.begin(), sets.end());
    return io::Config::parse("", "<dict>", overrides);
  }
  if (const std::string path = experiment_file_of(config); !path.empty()) return io::Config::from_file(path, sets);
  if (py::isinstance<py::str>(config)) return io::Config::parse(config.cast<std::string>(), "<string>", sets);
  throw core::InputError("config: a path, TOML text, a dict or None (the embedded default)");
}

void bind_run(py::module_& m) {
  py::class_<RunResult>(m, "Result", "The result of staircase.run.")
      .def_readonly("curve", &RunResult::curve,
                    "curve.csv as a dict of numpy arrays keyed by its column names (docs/formats.md): numbers as "
                    "float64, true/false as bool, text (stage) as str")
      .def_readonly("summary", &RunResult::summary, "summary.json as a dict (docs/formats.md)")
      .def_readonly("out_dir", &RunResult::out_dir, "the result folder, or None when the run used a temporary one")
      .def_readonly("status", &RunResult::status,
                    "the CLI's exit status: 0 complete, 3 ended before its goal (summary['reason'] says why)")
      .def_property_readonly("complete", [](const RunResult& r) { return r.status == 0; })
      .def(
          "final_sample",
          [](const RunResult& r) -> py::object {
            if (r.final_sample.empty()) return py::none();
            return py::cast(sample_from_text(r.final_sample, r.dim, "final.sample"));
          },
          "the state the run ended in (final.sample) as a staircase.Sample, or None if it wrote none")
      .def("__repr__", [](const RunResult& r) {
        return fmt::format("<staircase.Result status={} rows={}>", r.status,
                           r.curve.empty() ? 0 : py::len(r.curve.begin()->second));
      });

  m.def(
      "run",
      [](const py::object& config, const py::object& out_dir, const py::object& progress, const std::vector<std::string>& sets,
         const py::object& sample) {
        const bool temporary = out_dir.is_none();
        std::filesystem::path out;
        if (temporary) {
          out = std::filesystem::temp_directory_path() /
                fmt::format("staircase-run-{}-{}-{}", ::getpid(), g_run_counter++,
                            std::chrono::steady_clock::now().time_since_epoch().count());
        } else {
          out = py::module_::import("os").attr("fspath")(out_dir).cast<std::string>();
        }
        // A Sample given as the start: saved beside the run, named as sample.from.
        const std::filesystem::path start = std::filesystem::temp_directory_path() /
            fmt::format("staircase-start-{}-{}.sample", ::getpid(), g_run_counter++);
        std::vector<std::string> all_sets = sets;
        if (!sample.is_none()) {
          const Sample& given = sample.cast<const Sample&>();
          std::visit([&](const auto& s) { io::save_sample(start, s); }, given.system);
          all_sets.push_back(fmt::format("sample.from=\"{}\"", start.string()));
        }
        const auto cleanup = [&] {
          std::error_code ec;
          if (temporary) std::filesystem::remove_all(out, ec);
          if (!sample.is_none()) std::filesystem::remove(start, ec);
        };
        io::Config resolved = io::Config::parse("", "<none>");
        try {
          resolved = experiment::with_sample_from_resolved(config_from_python(config, all_sets), experiment_file_of(config));
        } catch (...) {
          cleanup();
          throw;
        }
        // The run releases the GIL; the observer takes it back about ten times a second to show
        // the progress line and to let Ctrl-C (or any exception of the callback) stop the run.
        const experiment::ProgressLine::Observer observer = [&progress](const std::string& line) {
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          if (!progress.is_none()) progress(line);
        };
        RunResult result;
        try {
          py::gil_scoped_release release;
          result.status = experiment::run_experiment(resolved, out, {}, observer);
        } catch (...) {
          cleanup();
          throw;
        }
        result.curve = read_curve(out / "curve.csv");
        result.summary = py::module_::import("json").attr("loads")(read_text(out / "summary.json"));
        result.dim = resolved.dim();
        if (std::filesystem::exists(out / "final.sample")) result.final_sample = read_text(out / "final.sample");
        cleanup();
        if (!temporary) result.out_dir = py::module_::import("pathlib").attr("Path")(out.string());
        return result;
      },
      py::arg("config") = py::none(), py::arg("out_dir") = py::none(), py::arg("progress") = py::none(),
      py::arg("sets") = std::vector<std::string>{}, py::arg("sample") = py::none(),
      R"(Run one experiment, as `staircase run` does, and read its results back.

config: None (the embedded default experiment), a path (os.PathLike, or a str ending in .toml),
    TOML text, or a dict with the CLI's keys, nested by section ({"sample": {"n": 64}}) or named
    in full ({"sample.n": 64}); the same refusals as the CLI, raised as staircase.InputError
    naming the key.
out_dir: the result folder (curve.csv, summary.json, final.sample, ...); None: a temporary
    folder, removed once read.
progress: None, or a callable that gets the progress line (a str) about ten times a second.
sets: more "section.key=value" overrides, applied last (the CLI's --set).
sample: a staircase.Sample to start from (as sample.from; it overrides the config's).

The GIL is released while the experiment runs; Ctrl-C (KeyboardInterrupt) stops it within about
0.1 s and leaves out_dir as a killed run would (no summary.json).
Returns a staircase.Result (.curve, .summary, .status, .out_dir, .final_sample()).)");

  m.def(
      "prepare",
      [](const py::object& config, const py::object& out_dir, const py::object& progress, const std::vector<std::string>& sets) {
        std::vector<std::string> all = sets;
        all.push_back("test.kind=\"compress\"");
        const RunResult r = py::module_::import("staircase").attr("run")(config, out_dir, progress, all).cast<RunResult>();
        if (r.status != 0)
          throw std::runtime_error("staircase.prepare: the preparation did not converge: " +
                                   py::str(r.summary["reason"]).cast<std::string>());
        return sample_from_text(r.final_sample, r.dim, "final.sample");
      },
      py::arg("config") = py::none(), py::arg("out_dir") = py::none(), py::arg("progress") = py::none(),
      py::arg("sets") = std::vector<std::string>{},
      R"(Prepare a packing as test.kind = "compress" does (sample.state, sample.pressure ...), and return it
as a staircase.Sample. Arguments as for staircase.run; raises RuntimeError, with the summary's
reason, when the preparation ends without reaching equilibrium.)");
}

}  // namespace staircase::python
