// `staircase ensemble`: K samples of one experiment, each a `staircase run` child process in
// DIR/samples/NNNN with its own seed (study/sample_seed.hpp), J at a time on this machine and, under
// mpirun, on every rank (task_farm.hpp); finished samples are kept, statistics written at the end.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ensemble_display.hpp"
#include "sample_process.hpp"
#include "staircase/experiment/checkpoint.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/io/config.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/study/ensemble_folder.hpp"
#include "staircase/study/sample_seed.hpp"
#include "task_farm.hpp"

namespace staircase::cli {
namespace {

namespace fs = std::filesystem;
using study::sample_folder;
using study::sample_name;

// In sample.from, replaced by the sample's index (0007): an ensemble of tests on the samples of another.
constexpr const char* kSamplePlaceholder = "{sample}";

volatile std::sig_atomic_t g_stop = 0;
extern "C" void request_stop(int signal_number) { g_stop = signal_number; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

io::Config load_config(const EnsembleArgs& args) {
  return args.experiment.empty() ? io::Config::parse(io::embedded_default_experiment(), "<embedded default>", args.sets)
                                 : io::Config::from_file(args.experiment, args.sets);
}

// A rerun into a folder made with another configuration would mix two ensembles.
void check_same_configuration(const fs::path& dir, const std::string& resolved) {
  const auto path = dir / "config.resolved.toml";
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  const std::string differences = experiment::config_differences(read_text(path), resolved, "ensemble");
  if (!differences.empty())
    throw core::InputError(fmt::format("--out {}: holds an ensemble of another configuration ({}): {}; give the same "
                                     "experiment and --set options to extend or resume it, or another --out",
                                     dir.string(), path.string(), differences));
}

struct SampleState {
  std::string status;  // complete, incomplete, failed, pending
  nlohmann::json status_file;
};

SampleState sample_state(const fs::path& dir, long long k) {
  const auto folder = sample_folder(dir, k);
  SampleState s;
  if (const auto summary = study::finished_summary(folder)) {
    s.status = summary->value("complete", true) ? "complete" : "incomplete";
  } else {
    std::error_code ec;
    s.status = fs::exists(folder / study::kSampleStatus, ec) ? "failed" : "pending";
  }
  try {
    s.status_file = nlohmann::json::parse(read_text(folder / study::kSampleStatus));
  } catch (const nlohmann::json::exception&) {
  }
  return s;
}

// The child's progress line without its equilibrium residuals: stage, step, q/P or eps_1, time left.
std::string compact_progress(const std::string& line) {
  std::string out;
  std::size_t start = 0;
  while (start <= line.size()) {
    auto end = line.find(" | ", start);
    if (end == std::string::npos) end = line.size();
    const std::string part = line.substr(start, end - start);
    if (part.rfind("stress error", 0) != 0 && part.rfind("max force", 0) != 0 && !part.empty())
      out += (out.empty() ? "" : " | ") + part;
    start = end + 3;
  }
  return out;
}

std::string last_line(const fs::path& path) {
  std::string text = read_text(path);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const auto nl = text.find_last_of("\r\n");
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

class Ensemble {
 public:
  Ensemble(const EnsembleArgs& args, TaskFarm& farm) : args_(args), farm_(farm), dir_(args.out) {}

  int run() {
    // Every rank reads and checks the same command line; rank 0 alone writes the ensemble's files.
    const io::Config config = load_config(args_);
    if (args_.samples < 1) throw core::InputError(fmt::format("--samples {}: expected at least 1", args_.samples));
    from_pattern_ = config.text("sample.from");
    if (!from_pattern_.empty() && from_pattern_.find(kSamplePlaceholder) == std::string::npos)
      throw core::InputError(fmt::format("sample.from = \"{}\": an ensemble generates its samples from seeds; every sample "
                                       "would start from the same file (leave sample.from empty, or put {} in it for "
                                       "the sample's index, e.g. ens/samples/{}/final.sample)",
                                       from_pattern_, kSamplePlaceholder, kSamplePlaceholder));
    base_seed_ = static_cast<std::uint64_t>(config.integer("sample.seed"));
    jobs_ = args_.jobs > 0 ? args_.jobs
                           : (farm_.ranks() > 1 ? 1 : std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
    threads_given_ = config.integer("integration.threads") > 0 || std::getenv("OMP_NUM_THREADS") != nullptr;
    for (long long k = 0; k < args_.samples; ++k) seeds_.push_back(study::sample_seed(base_seed_, static_cast<std::uint64_t>(k)));

    int go = 0;
    std::string error;
    if (farm_.rank() == 0) {
      try {
        prepare(config);
      } catch (const core::InputError& e) {
        error = e.what();
        go = 2;
      } catch (const std::exception& e) {  // the machine (a folder that cannot be written): the other ranks stop too
        error = e.what();
        go = 1;
      }
    }
    if (farm_.broadcast(go) != 0) {
      if (go == 2 && !error.empty()) throw core::InputError(error);
      if (!error.empty()) throw std::runtime_error(error);
      return go;
    }
    loop();
    int code = 0;
    if (farm_.rank() == 0) {
      try {
        code = conclude();
      } catch (const core::InputError& e) {  // e.g. a --grid column the curves lack: the samples are kept
        std::fprintf(stderr, "staircase: error: statistics: %s\n", e.what());
        code = 2;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "staircase: internal error: statistics: %s\n", e.what());
        code = 1;
      }
    }
    return farm_.broadcast(code);
  }

 private:
  void prepare(const io::Config& config) {
    std::error_code ec;
    if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec))
      throw core::InputError(fmt::format("--out {}: exists and is not a folder", dir_.string()));
    const std::string resolved = config.resolved_toml();
    check_same_configuration(dir_, resolved);
    fs::create_directories(dir_ / "samples");
    io::remove_stale_temporaries(dir_);  // from a killed run
    io::write_file_atomically(dir_ / "config.resolved.toml", resolved);
    display_ = std::make_unique<EnsembleDisplay>(dir_ / study::kEnsembleLog);
    std::deque<long long> queue;
    for (long long k = 0; k < args_.samples; ++k)
      if (!study::finished_summary(sample_folder(dir_, k))) queue.push_back(k);
    kept_ = args_.samples - static_cast<long long>(queue.size());
    to_run_ = static_cast<long long>(queue.size());
    farm_.set_queue(std::move(queue));
    farm_.on_assign = [this](long long k, int rank) {
      running_[k] = {rank, std::chrono::steady_clock::now()};
      display_->event(fmt::format("sample {} started (seed {}){}", sample_name(k), seeds_[static_cast<std::size_t>(k)],
                                  farm_.ranks() > 1 ? fmt::format(" on rank {}", rank) : ""),
                      !display_->terminal());
    };
    farm_.on_outcome = [this](const SampleOutcome& o) { ended(o); };
    for (long long k = 0; k < args_.samples; ++k) states_.push_back(sample_state(dir_, k));
    write_manifest();
    display_->event(fmt::format("ensemble {}: {} samples, {} finished before, {} to run, {} at a time{}", dir_.string(),
                                args_.samples, kept_, to_run_, jobs_,
                                farm_.ranks() > 1 ? fmt::format(" on each of {} MPI ranks", farm_.ranks()) : ""));
  }

  // The child's command line: what a user would type to make this sample alone (with --resume,
  // to continue it from its checkpoint).
  std::vector<std::string> command(long long k, bool resume) const {
    std::vector<std::string> argv = {self_executable(), "run"};
    if (!args_.experiment.empty()) argv.push_back(args_.experiment);
    argv.insert(argv.end(), {resume ? "--resume" : "--out", sample_folder(dir_, k).string()});
    for (const auto& s : args_.sets) argv.insert(argv.end(), {"--set", s});
    argv.insert(argv.end(), {"--set", fmt::format("sample.seed={}", seeds_[static_cast<std::size_t>(k)])});
    if (!from_pattern_.empty()) {
      std::string from = from_pattern_;
      for (auto at = from.find(kSamplePlaceholder); at != std::string::npos; at = from.find(kSamplePlaceholder))
        from.replace(at, std::string_view(kSamplePlaceholder).size(), sample_name(k));
      argv.insert(argv.end(), {"--set", "sample.from=" + from});
    }
    return argv;
  }

  struct Child {
    long long index;
    std::unique_ptr<SampleProcess> process;
    std::vector<std::string> argv;
    bool resumed = false;
  };

  // A sample killed with a checkpoint (output.checkpoint_interval > 0) continues from it; any other
  // unfinished sample starts again in an emptied folder.
  void start(long long k, bool fresh = false) {
    const auto folder = sample_folder(dir_, k);
    std::error_code ec;
    const bool resume = !fresh && fs::exists(folder / experiment::kCheckpointFileName, ec);
    if (!resume) {
      fs::remove_all(folder, ec);  // what a killed or failed run left: start clean
      fs::create_directories(folder);
    } else {
      fs::remove(folder / study::kSampleStatus, ec);
    }
    std::vector<std::string> extra = {"STAIRCASE_PROGRESS_FILE=" + (folder / study::kSampleProgress).string()};
    if (!threads_given_) {
      const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
      extra.push_back(fmt::format("OMP_NUM_THREADS={}", std::max(1, cores / (busy_slots() * farm_.local_ranks()))));
    }
    Child child{k, nullptr, command(k, resume), resume};
    child.process = std::make_unique<SampleProcess>(child.argv, child_environment(extra), (folder / study::kSampleLog).string());
    children_.push_back(std::move(child));
  }

  // Samples that run at once on this machine: with fewer samples to run than --jobs, the cores of
  // the slots that stay empty go to the samples' threads (a one-sample ensemble gets every core).
  // Under mpirun a rank does not know how many samples it will get: there every slot counts.
  int busy_slots() const {
    if (farm_.ranks() > 1) return jobs_;
    return static_cast<int>(std::clamp<long long>(to_run_, 1, jobs_));
  }

  void reap(Child& child, const ProcessEnd& end) {
    const auto folder = sample_folder(dir_, child.index);
    SampleOutcome o{child.index, end.exit_code, end.signal, child.process->seconds(), farm_.rank()};
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    nlohmann::json status = {{"index", child.index},
                             {"seed", seeds_[static_cast<std::size_t>(child.index)]},
                             {"exit_code", end.signal ? nlohmann::json(nullptr) : nlohmann::json(end.exit_code)},
                             {"signal", end.signal},
                             {"seconds", o.seconds},
                             {"rank", farm_.rank()},
                             {"host", std::string(host)},
                             {"command", child.argv}};
    io::write_json_file(folder / study::kSampleStatus, status);
    std::error_code ec;
    fs::remove(folder / study::kSampleProgress, ec);
    fs::remove(folder / (std::string(study::kSampleProgress) + ".tmp"), ec);  // a run killed while writing it
    farm_.report(o);
  }

  void loop() {
    struct sigaction action {};
    action.sa_handler = request_stop;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    bool closed = false;
    while (true) {
      if (g_stop) {
        for (auto& c : children_) c.process->terminate();
        for (auto& c : children_) c.process->wait();
        children_.clear();
        if (display_) display_->event(fmt::format("ensemble stopped by signal {}: unfinished samples run again next time", g_stop));
        std::signal(static_cast<int>(g_stop), SIG_DFL);
        raise(static_cast<int>(g_stop));
        return;
      }
      farm_.serve();
      while (!closed && static_cast<int>(children_.size()) < jobs_) {
        const auto k = farm_.take();
        if (!k) {
          closed = true;
          break;
        }
        start(*k);
      }
      for (auto it = children_.begin(); it != children_.end();) {
        if (const auto end = it->process->poll()) {
          const long long k = it->index;
          const bool refused = it->resumed && end->exit_code == 2;
          if (!refused) reap(*it, *end);
          it = children_.erase(it);
          if (refused) {  // the checkpoint cannot be continued (see log.txt): from scratch
            if (display_) display_->event(fmt::format("sample {}: its checkpoint was refused, started again", sample_name(k)));
            start(k, true);
            it = children_.begin();
          }
        } else {
          ++it;
        }
      }
      if (display_) show_running();
      if (closed && children_.empty() && farm_.finish()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  void show_running() {
    std::vector<std::string> lines;
    for (const auto& [k, r] : running_) {
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
      const std::string progress = compact_progress(last_line(sample_folder(dir_, k) / study::kSampleProgress));
      lines.push_back(fmt::format("  sample {}{} {:>6.0f} s | {}", sample_name(k),
                                  farm_.ranks() > 1 ? fmt::format(" [rank {}]", r.rank) : "", seconds,
                                  progress.empty() ? "running (no progress line yet)" : progress));
    }
    std::string left;
    if (done_ > 0 && done_ < to_run_) {
      // Mean time of the samples done so far, over the slots of every rank.
      const double slots = static_cast<double>(jobs_) * farm_.ranks();
      left = fmt::format(", about {:.0f} s left", seconds_done_ / static_cast<double>(done_) *
                                                      std::ceil(static_cast<double>(to_run_ - done_) / slots));
    }
    lines.push_back(fmt::format("  {} of {} done, {} running, {} failed{}", done_, to_run_, running_.size(), failed_.size(), left));
    display_->running(lines);
  }

  void ended(const SampleOutcome& o) {
    running_.erase(o.index);
    ++done_;
    seconds_done_ += o.seconds;
    const auto state = states_[static_cast<std::size_t>(o.index)] = sample_state(dir_, o.index);
    const auto folder = sample_folder(dir_, o.index);
    if (state.status == "complete" || state.status == "incomplete") {
      if (state.status == "incomplete") incomplete_.push_back(o.index);
      display_->event(fmt::format("sample {} {} in {:.1f} s", sample_name(o.index), state.status, o.seconds));
    } else {
      failed_.push_back(o.index);
      const std::string why = o.signal ? fmt::format("killed by signal {}", o.signal) : fmt::format("exit code {}", o.exit_code);
      display_->event(fmt::format("sample {} FAILED in {:.1f} s: {}; log {}: {}", sample_name(o.index), o.seconds, why,
                                  (folder / study::kSampleLog).string(), last_line(folder / study::kSampleLog)));
    }
    write_manifest();
  }

  // From the states read at the start and updated at each outcome (not every summary again).
  void write_manifest() const {
    nlohmann::json samples = nlohmann::json::array();
    std::map<std::string, long long> counts = {{"complete", 0}, {"incomplete", 0}, {"failed", 0}, {"pending", 0}};
    for (long long k = 0; k < args_.samples; ++k) {
      const auto& s = states_[static_cast<std::size_t>(k)];
      ++counts[s.status];
      nlohmann::json entry = {{"index", k}, {"seed", seeds_[static_cast<std::size_t>(k)]},
                              {"folder", "samples/" + sample_name(k)}, {"status", s.status}};
      if (s.status_file.is_object()) {
        entry["exit_code"] = s.status_file.value("exit_code", nlohmann::json(nullptr));
        entry["signal"] = s.status_file.value("signal", 0);
        entry["seconds"] = s.status_file.value("seconds", 0.0);
        entry["rank"] = s.status_file.value("rank", 0);
      }
      samples.push_back(entry);
    }
    const nlohmann::json manifest = {
        {"format", study::kEnsembleFormat},
        {"experiment", args_.experiment},
        {"sets", args_.sets},
        {"sample_count", args_.samples},
        {"base_seed", base_seed_},
        {"seed_rule", "splitmix64: x = base_seed + (k + 1) * 0x9E3779B97F4A7C15 (mod 2^64); "
                      "z = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9; z = (z ^ (z >> 27)) * 0x94D049BB133111EB; "
                      "z ^= z >> 31; seed_k = z >> 1"},
        {"jobs", jobs_},
        {"ranks", farm_.ranks()},
        {"counts", counts},
        {"samples", samples}};
    io::write_json_file(dir_ / study::kEnsembleManifest, manifest);
  }

  int conclude() {
    write_manifest();
    study::StatisticsChoice choice;
    choice.grid.column = args_.grid;
    choice.grid.from = args_.grid_from.value_or(std::nan(""));
    choice.grid.to = args_.grid_to.value_or(std::nan(""));
    choice.grid.step = args_.grid_step;
    choice.fluctuation_eps_1_max = args_.fluctuation_max;
    const auto record = study::write_ensemble_statistics(dir_, choice);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::string failed;
    for (long long k = 0; k < args_.samples; ++k) {  // in index order, whatever order they ended in
      if (states_[static_cast<std::size_t>(k)].status != "failed") continue;
      if (!failed.empty()) failed += ' ';
      failed += sample_name(k);
    }
    // Failures of earlier runs that this run did not retry are none: every unfinished sample was retried.
    const auto manifest = nlohmann::json::parse(read_text(dir_ / study::kEnsembleManifest));
    const auto& counts = manifest.at("counts");
    display_->event(fmt::format("ensemble {}: {} samples: {} complete, {} incomplete, {} failed{}, {} pending; {} run now "
                                "in {:.1f} s, {} finished before; statistics over {} samples in {}",
                                dir_.string(), args_.samples, counts.at("complete").get<long long>(),
                                counts.at("incomplete").get<long long>(), counts.at("failed").get<long long>(),
                                failed.empty() ? "" : " (" + failed + ")", counts.at("pending").get<long long>(), done_,
                                seconds, kept_, record.samples, (dir_ / "statistics").string()));
    if (counts.at("failed").get<long long>() > 0 || counts.at("pending").get<long long>() > 0) return kEnsembleFailures;
    if (counts.at("incomplete").get<long long>() > 0) return 3;
    return 0;
  }

  struct Running {
    int rank;
    std::chrono::steady_clock::time_point start;
  };

  const EnsembleArgs& args_;
  TaskFarm& farm_;
  fs::path dir_;
  std::uint64_t base_seed_ = 0;
  std::string from_pattern_;
  int jobs_ = 1;
  bool threads_given_ = false;
  std::vector<std::uint64_t> seeds_;
  std::unique_ptr<EnsembleDisplay> display_;
  std::vector<SampleState> states_;  // rank 0: each sample's status, as in the manifest
  std::vector<Child> children_;
  std::map<long long, Running> running_;
  long long kept_ = 0, to_run_ = 0, done_ = 0;
  double seconds_done_ = 0.0;
  std::vector<long long> failed_, incomplete_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

int ensemble_command(const EnsembleArgs& args) {
  const auto farm = make_task_farm();
  Ensemble ensemble(args, *farm);
  return ensemble.run();
}

}  // namespace staircase::cli
