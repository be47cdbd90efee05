// `staircase reproduce --scale smoke|quick|paper --out DIR`: the studies of docs/studies.md as listed in
// studies/reproduce.toml, each run as `staircase ensemble` (a child process: its per-sample
// progress lines reach the terminal, its plain log stays in DIR/NAME/ensemble.log), then the
// fits of `staircase scaling`, then `staircase report DIR`. Resumable because ensembles are: a
// rerun recomputes no finished sample.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "commands.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "study_files.hpp"

namespace staircase::cli {
namespace {

namespace fs = std::filesystem;

// One ensemble of the plan at the chosen scale.
struct PlannedRun {
  std::string name, study, title, experiment;  // experiment: absolute path
  long long samples = 1;
  std::vector<std::string> sets;
  std::vector<std::string> statistics;  // extra options of the ensemble (--grid ...)
  std::string from;                     // name of the run whose prepared samples this one tests
};

struct PlannedScaling {
  std::string name;
  std::vector<std::string> runs;
};

std::vector<std::string> strings(const toml::node* node, const std::string& where) {
  std::vector<std::string> out;
  if (!node) return out;
  const auto* array = node->as_array();
  if (!array) throw core::InputError(fmt::format("{}: not an array of strings", where));
  for (const auto& e : *array) {
    const auto s = e.value<std::string>();
    if (!s) throw core::InputError(fmt::format("{}: not an array of strings", where));
    out.push_back(*s);
  }
  return out;
}

std::string text(const toml::table& t, const char* key, const std::string& where, bool required = true) {
  const auto v = t[key].value<std::string>();
  if (!v && required) throw core::InputError(fmt::format("{}: missing string key {}", where, key));
  return v.value_or("");
}

struct Plan {
  std::vector<PlannedRun> runs;
  std::vector<PlannedScaling> scalings;
  nlohmann::json as_json;  // the whole plan, for the report
};

Plan read_plan(const fs::path& path, const std::string& scale) {
  toml::table doc;
  try {
    doc = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw core::InputError(fmt::format("{}: {}", path.string(), e.description()));
  }
  Plan plan;
  std::ostringstream json_text;
  json_text << toml::json_formatter{doc};
  plan.as_json = nlohmann::json::parse(json_text.str());
  const auto* runs = doc["run"].as_array();
  if (!runs) throw core::InputError(fmt::format("{}: no [[run]] tables", path.string()));
  std::vector<std::string> names;
  for (const auto& node : *runs) {
    const auto* t = node.as_table();
    if (!t) throw core::InputError(fmt::format("{}: [[run]] entries must be tables", path.string()));
    const std::string where = fmt::format("{}: run {}", path.string(), text(*t, "name", path.string()));
    PlannedRun r;
    r.name = text(*t, "name", where);
    names.push_back(r.name);
    const auto* at_scale = (*t)[scale].as_table();
    if (!at_scale) continue;  // not run at this scale
    r.study = text(*t, "study", where, false);
    r.title = text(*t, "title", where, false);
    r.experiment = (path.parent_path() / text(*t, "experiment", where)).lexically_normal().string();
    if (!fs::exists(r.experiment)) throw core::InputError(fmt::format("{}: no experiment file {}", where, r.experiment));
    r.samples = (*at_scale)["samples"].value<long long>().value_or(1);
    if (r.samples < 1) throw core::InputError(fmt::format("{}.{}: samples must be at least 1", where, scale));
    r.sets = strings((*t)["set"].node(), where + ".set");
    for (auto& s : strings((*at_scale)["set"].node(), where + "." + scale + ".set")) r.sets.push_back(s);
    r.statistics = strings((*t)["statistics"].node(), where + ".statistics");
    for (auto& s : strings((*at_scale)["statistics"].node(), where + "." + scale + ".statistics")) r.statistics.push_back(s);
    r.from = text(*t, "from", where, false);
    if (!r.from.empty() && std::find(names.begin(), names.end(), r.from) == names.end())
      throw core::InputError(fmt::format("{}: from = \"{}\" names no earlier run", where, r.from));
    plan.runs.push_back(r);
  }
  if (const auto* scalings = doc["scaling"].as_array()) {
    for (const auto& node : *scalings) {
      const auto* t = node.as_table();
      if (!t) continue;
      PlannedScaling s;
      s.name = text(*t, "name", path.string() + ": [[scaling]]");
      for (const auto& run : strings((*t)["runs"].node(), path.string() + ": scaling " + s.name))
        for (const auto& r : plan.runs)
          if (r.name == run) s.runs.push_back(run);
      if (s.runs.size() >= 2) plan.scalings.push_back(s);
    }
  }
  return plan;
}

std::vector<std::string> ensemble_argv(const PlannedRun& r, const fs::path& out, int jobs) {
  std::vector<std::string> argv = {"staircase", "ensemble", r.experiment, "--samples", std::to_string(r.samples),
                                   "--out", (out / r.name).string()};
  if (jobs > 0) argv.insert(argv.end(), {"--jobs", std::to_string(jobs)});
  for (const auto& s : r.sets) argv.insert(argv.end(), {"--set", s});
  if (!r.from.empty())
    argv.insert(argv.end(), {"--set", "sample.from=" + (out / r.from / "samples" / "{sample}" / "prepared.sample").string()});
  argv.insert(argv.end(), r.statistics.begin(), r.statistics.end());
  return argv;
}

std::string shell_words(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& a : argv) {
    const bool plain = a.find_first_of(" '\"{}$*?\\") == std::string::npos && !a.empty();
    line += (line.empty() ? "" : " ") + (plain ? a : "'" + a + "'");
  }
  return line;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

int reproduce_command(const ReproduceArgs& args) {
  if (args.scale.empty()) throw core::InputError("reproduce: --scale is empty");
  // Under mpirun every rank would run the whole plan: the ranks are for the ensembles (--list).
  for (const char* size : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(size); v && std::atoi(v) > 1)
      throw core::InputError(fmt::format("reproduce: started under mpirun with {} ranks; run `staircase reproduce --scale {} "
                                       "--list` and each printed `staircase ensemble` under mpirun instead, then "
                                       "`staircase reproduce` once more on one machine for the fits and the report",
                                       v, args.scale));
  const fs::path plan_path = args.plan.empty() ? find_project_file("studies/reproduce.toml") : fs::path(args.plan);
  if (!fs::exists(plan_path)) throw core::InputError(fmt::format("reproduce: no plan file {}", plan_path.string()));
  const Plan plan = read_plan(plan_path, args.scale);
  if (plan.runs.empty())
    throw core::InputError(fmt::format("reproduce: {} has no run at scale \"{}\"", plan_path.string(), args.scale));
  const fs::path out = fs::absolute(args.out.empty() ? fs::path("results") / args.scale : fs::path(args.out));

  if (args.list) {  // the commands, e.g. to run them under mpirun on several machines
    for (const auto& r : plan.runs) std::printf("%s\n", shell_words(ensemble_argv(r, out, args.jobs)).c_str());
    return 0;
  }
  fs::create_directories(out);
  std::ofstream log(out / "reproduce.log", std::ios::app);
  auto note = [&](const std::string& line) {
    std::printf("staircase reproduce: %s\n", line.c_str());
    std::fflush(stdout);
    log << utc_now() << " " << line << "\n";
    log.flush();
  };
  nlohmann::json manifest = {{"format", "staircase reproduce 1"}, {"scale", args.scale},
                             {"plan", plan_path.string()}, {"started", utc_now()}, {"plan_content", plan.as_json},
                             {"runs", nlohmann::json::array()}, {"scalings", nlohmann::json::array()}};
  const auto write_manifest = [&] { io::write_json_file(out / "reproduce.json", manifest); };
  write_manifest();
  note(fmt::format("scale {}: {} ensembles, {} scaling fits, into {}", args.scale, plan.runs.size(),
                   plan.scalings.size(), out.string()));
  const auto start = std::chrono::steady_clock::now();
  int failures = 0;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const auto& r = plan.runs[i];
    const auto argv = ensemble_argv(r, out, args.jobs);
    note(fmt::format("[{}/{}] study {} {}: {} sample(s): {}", i + 1, plan.runs.size(), r.study, r.name, r.samples,
                     shell_words(argv)));
    const auto t0 = std::chrono::steady_clock::now();
    const int code = run_self(argv);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    note(fmt::format("[{}/{}] {} ended with exit code {} after {:.1f} s", i + 1, plan.runs.size(), r.name, code, seconds));
    if (code != 0) ++failures;
    manifest["runs"].push_back({{"name", r.name}, {"study", r.study}, {"title", r.title}, {"experiment", r.experiment},
                                {"samples", r.samples}, {"sets", r.sets}, {"from", r.from}, {"folder", r.name},
                                {"exit_code", code}, {"seconds", seconds}});
    write_manifest();
  }
  for (const auto& s : plan.scalings) {
    std::vector<std::string> argv = {"staircase", "scaling"};
    for (const auto& r : s.runs) argv.push_back((out / r).string());
    argv.insert(argv.end(), {"--out", (out / (s.name + ".json")).string()});
    const int code = run_self(argv);
    note(fmt::format("scaling {} over {}: exit code {}", s.name, s.runs.size(), code));
    if (code != 0) ++failures;
    manifest["scalings"].push_back({{"name", s.name}, {"runs", s.runs}, {"file", s.name + ".json"}, {"exit_code", code}});
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  manifest["seconds"] = total;
  manifest["ended"] = utc_now();
  write_manifest();
  const int report = run_self({"staircase", "report", out.string()});
  note(fmt::format("done in {:.1f} s: {} of {} steps failed; report {} ({})", total, failures,
                   plan.runs.size() + plan.scalings.size(), (out / "report.html").string(),
                   report == 0 ? "written" : fmt::format("failed with exit code {}", report)));
  return failures > 0 ? kEnsembleFailures : (report == 0 ? 0 : report);
}

}  // namespace staircase::cli
