#include "neuromod/systems/penna/penna_run.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/strings.h"
#include "neuromod/evolution/genome_io.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/experiment/run_directory.h"
#include "neuromod/experiment/run_summary.h"

namespace neuromod::systems::penna {
namespace fs = std::filesystem;
using experiment::RunStatus;

namespace {

constexpr const char* kCsvHeader =
    "generation,best_fitness,mean_fitness,median_fitness,worst_fitness,std_fitness,"
    "optimal_fitness,ae_loss,episodes,steps,seconds_encode,seconds_evaluate,seconds_reproduce,"
    "seconds_train_ae,seconds_wall";

std::string Number(double v) {
  if (std::isnan(v)) return "nan";
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof(buffer), v);  // shortest round trip
  return std::string(buffer, r.ptr);
}

double ParseNumber(const std::string& text, const std::string& where) {
  if (text == "nan") return std::nan("");
  double v = 0.0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) {
    throw RuntimeFailure(where + ": '" + text + "' is not a number");
  }
  return v;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

Json RowToJson(const GenerationRow& r) {
  return Json::array({r.generation, r.best, r.mean, r.median, r.worst, r.std, r.optimal,
                      std::isnan(r.extractor_loss) ? Json(nullptr) : Json(r.extractor_loss),
                      r.episodes, r.steps, r.seconds_encode, r.seconds_evaluate,
                      r.seconds_reproduce, r.seconds_train, r.seconds_wall});
}

GenerationRow RowFromJson(const Json& j, const std::string& file) {
  if (!j.is_array() || j.size() != 15) {
    throw RuntimeFailure("checkpoint " + file + ": a row of 'rows' is malformed");
  }
  GenerationRow r;
  try {
    r.generation = j[0].get<int>();
    r.best = j[1].get<double>();
    r.mean = j[2].get<double>();
    r.median = j[3].get<double>();
    r.worst = j[4].get<double>();
    r.std = j[5].get<double>();
    r.optimal = j[6].get<double>();
    r.extractor_loss = j[7].is_null() ? std::nan("") : j[7].get<double>();
    r.episodes = j[8].get<int64_t>();
    r.steps = j[9].get<int64_t>();
    r.seconds_encode = j[10].get<double>();
    r.seconds_evaluate = j[11].get<double>();
    r.seconds_reproduce = j[12].get<double>();
    r.seconds_train = j[13].get<double>();
    r.seconds_wall = j[14].get<double>();
  } catch (const Json::exception& e) {
    throw RuntimeFailure("checkpoint " + file + ": a row of 'rows' is malformed: " + e.what());
  }
  return r;
}

class Runner {
 public:
  explicit Runner(const PennaRunSpec& spec)
      : spec_(spec),
        e_(*spec.experiment),
        comm_(*spec.comm),
        writer_(comm_.rank() == 0),
        checkpoint_(spec.dir) {}

  experiment::RunOutcomeLine Execute() {
    line_.method = "penna";
    line_.seed = spec_.seed;
    const std::string summary_path = spec_.dir + "/summary.json";
    if (spec_.resume && fs::exists(summary_path)) return line_;  // finished before
    if (writer_) {
      fs::create_directories(spec_.dir);
      if (spec_.resume) experiment::RemoveStaleTemporaries(spec_.dir);
      Json config = PennaExperimentSchema().ToJson(e_);
      config["kind"] = "penna";
      config["run_seed"] = spec_.seed;
      config["evolution_seed"] = e_.seed + spec_.seed;
      WriteFileAtomic(spec_.dir + "/config.yaml", ToYaml(config));
    }
    run_ = std::make_unique<PennaRun>(ToPennaOptions(e_, spec_.seed, spec_.threads), comm_);
    if (spec_.resume) LoadCheckpoint();
    const auto start = Clock::now();
    int this_invocation = 0;
    while (!run_->done()) {
      const auto t = Clock::now();
      evolution::GenerationStats s;
      try {
        s = run_->RunGeneration();
      } catch (const RuntimeFailure& error) {
        return Fail(error.what());
      }
      GenerationRow row;
      row.generation = s.generation;
      row.best = s.best;
      row.mean = s.mean;
      row.median = Median(run_->evolution().fitness());
      row.worst = s.worst;
      row.std = s.std;
      row.optimal = s.optimal;
      row.extractor_loss = s.extractor_loss;
      row.episodes = s.episodes;
      row.steps = s.steps;
      row.seconds_encode = s.seconds_encode;
      row.seconds_evaluate = s.seconds_evaluate;
      row.seconds_reproduce = s.seconds_reproduce;
      row.seconds_train = s.seconds_train;
      row.seconds_wall = Seconds(t);
      rows_.push_back(row);
      best_genomes_.push_back(run_->evolution().best_genome());
      if (writer_) WriteFileAtomic(spec_.dir + "/generations.csv", GenerationsCsv(rows_));
      if (spec_.generations_done) spec_.generations_done->fetch_add(1);
      if (spec_.on_generation) spec_.on_generation(row);
      ++this_invocation;
      const double elapsed = previous_seconds_ + Seconds(start);
      const bool stop =
          AnyRank(experiment::StopRequested() ||
                  (e_.stop_after_generations > 0 && this_invocation >= e_.stop_after_generations));
      if (run_->done()) break;
      if (stop || run_->evolution().generation() % e_.checkpoint_interval == 0) {
        SaveCheckpoint(elapsed);
      }
      if (stop) {
        line_.status = RunStatus::kInterrupted;
        line_.message = "stopped after generation " + std::to_string(s.generation) +
                        "; checkpoint kept (continue with --resume)";
        return line_;
      }
    }
    const double wall = previous_seconds_ + Seconds(start);
    SaveCheckpoint(wall);
    if (writer_) Finish(wall);
    return line_;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
  }

  // The ranks agree: one stops, all stop.
  bool AnyRank(bool mine) {
    if (comm_.size() == 1) return mine;
    const int64_t flag = mine ? 1 : 0;
    const auto all = comm_.AllGather(std::span<const int64_t>(&flag, 1));
    return std::any_of(all.begin(), all.end(), [](int64_t f) { return f != 0; });
  }

  experiment::RunOutcomeLine Fail(const std::string& what) {
    line_.status = RunStatus::kFailed;
    const int kept = checkpoint_.Exists() ? last_checkpoint_generation_ : -1;
    line_.message = what + (kept >= 0 ? "; kept the checkpoint after generation " +
                                            std::to_string(kept) + " and generations.csv"
                                      : "; no checkpoint was written yet");
    return line_;
  }

  void SaveCheckpoint(double elapsed) {
    const auto state = run_->evolution().GetState();
    last_checkpoint_generation_ = state.generation - 1;
    if (!writer_) return;
    Json rows = Json::array();
    for (const auto& r : rows_) rows.push_back(RowToJson(r));
    const Json json = {{"generation", state.generation},
                       {"buffer_position", state.buffer_position},
                       {"buffer_level", state.buffer_level},
                       {"wall_seconds", elapsed},
                       {"rows", rows}};
    checkpoint_.Save(json, [&](const std::string& staging) {
      {
        std::ofstream out(staging + "/population.bin", std::ios::binary);
        evolution::WriteGenomes(out, state.population);
      }
      {
        std::ofstream out(staging + "/best_genomes.bin", std::ios::binary);
        evolution::WriteGenomes(out, best_genomes_);
      }
      {
        std::ofstream out(staging + "/buffer.bin", std::ios::binary);
        out.write(reinterpret_cast<const char*>(state.buffer_slots.data()),
                  static_cast<std::streamsize>(state.buffer_slots.size() * sizeof(uint16_t)));
      }
      std::ofstream out(staging + "/autoencoder.pt", std::ios::binary);
      run_->autoencoder().Save(out);
    });
  }

  void LoadCheckpoint() {
    const auto snapshot = checkpoint_.Load();
    if (!snapshot) return;  // never checkpointed: start over
    const std::string file = snapshot->dir + "/state.json";
    experiment::StateReader state(snapshot->state, file);
    const auto& options = run_->evolution().options();
    evolution::Evolution::State s;
    s.generation = static_cast<int>(state.Int("generation", 1, options.generations));
    const int64_t capacity = run_->evolution().buffer().capacity();
    s.buffer_position = state.Int("buffer_position", 0, capacity);
    s.buffer_level = state.Int("buffer_level", 0, capacity);
    previous_seconds_ = state.Number("wall_seconds", 0.0, 1e12);
    const Json& rows = state.Array("rows");
    if (static_cast<int>(rows.size()) != s.generation) {
      state.Fail("rows", "has " + std::to_string(rows.size()) + " rows for generation " +
                             std::to_string(s.generation));
    }
    for (const auto& r : rows) rows_.push_back(RowFromJson(r, file));
    {
      std::ifstream in(snapshot->dir + "/population.bin", std::ios::binary);
      s.population = evolution::ReadGenomes(in, snapshot->dir + "/population.bin");
    }
    {
      std::ifstream in(snapshot->dir + "/best_genomes.bin", std::ios::binary);
      best_genomes_ = evolution::ReadGenomes(in, snapshot->dir + "/best_genomes.bin");
    }
    if (static_cast<int>(best_genomes_.size()) != s.generation || best_genomes_.empty()) {
      throw RuntimeFailure("checkpoint " + snapshot->dir + ": best_genomes.bin does not match");
    }
    s.best = best_genomes_.back();
    {
      const std::string path = snapshot->dir + "/buffer.bin";
      const std::string bytes = ReadFile(path);
      if (bytes.size() != static_cast<size_t>(capacity) * sizeof(uint16_t)) {
        throw RuntimeFailure("checkpoint " + path + " has the wrong size");
      }
      s.buffer_slots.resize(static_cast<size_t>(capacity));
      std::memcpy(s.buffer_slots.data(), bytes.data(), bytes.size());
    }
    try {
      run_->evolution().SetState(std::move(s));
      std::ifstream in(snapshot->dir + "/autoencoder.pt", std::ios::binary);
      run_->autoencoder().Load(in);
    } catch (const std::exception& error) {
      throw RuntimeFailure("checkpoint " + snapshot->dir +
                           " does not match this run's configuration: " + error.what());
    }
    last_checkpoint_generation_ = static_cast<int>(rows_.size()) - 1;
  }

  void Finish(double wall) {
    const double target = e_.target_fraction * MeanOptimal();
    Json best = Json::array(), mean = Json::array(), optimal = Json::array();
    int64_t steps = 0, episodes = 0;
    double encode = 0, evaluate = 0, reproduce = 0, train = 0;
    int first_at_target = -1, max_index = 0;
    for (const auto& r : rows_) {
      best.push_back(r.best);
      mean.push_back(r.mean);
      optimal.push_back(r.optimal);
      steps += r.steps;
      episodes += r.episodes;
      encode += r.seconds_encode;
      evaluate += r.seconds_evaluate;
      reproduce += r.seconds_reproduce;
      train += r.seconds_train;
      if (first_at_target < 0 && r.best >= target) first_at_target = r.generation;
      if (r.best > rows_[static_cast<size_t>(max_index)].best) max_index = r.generation;
    }
    experiment::RunSummary common;
    common.experiment = e_.experiment;
    common.method = "penna";
    common.seed = spec_.seed;
    common.wall_seconds = wall;
    common.env_steps = steps;
    common.single_task_expert = false;
    common.reports_forward_transfer = false;
    common.timing.seconds_env = evaluate;  // evaluation = environment steps + network passes
    common.timing.seconds_update = reproduce + train;
    common.timing.env_steps_per_second = wall > 0 ? static_cast<double>(steps) / wall : 0.0;
    Json summary = Json::object();
    common.WriteTo(summary);
    summary["best_fitness"] = best;
    summary["mean_fitness"] = mean;
    summary["optimal_fitness"] = MeanOptimal();
    summary["optimal_fitness_per_generation"] = optimal;
    summary["target_fraction"] = e_.target_fraction;
    summary["target_fitness"] = target;
    summary["generation_reaching_target"] =
        first_at_target >= 0 ? Json(first_at_target) : Json(nullptr);
    summary["final_best_fitness"] = rows_.back().best;
    summary["final_mean_fitness"] = rows_.back().mean;
    summary["max_best_fitness"] = rows_[static_cast<size_t>(max_index)].best;
    summary["generations"] = static_cast<int>(rows_.size());
    summary["population"] = e_.population;
    summary["episodes"] = episodes;
    summary["evolution_seed"] = e_.seed + spec_.seed;
    summary["time_split"] = {{"seconds_encode", encode},
                             {"seconds_evaluate", evaluate},
                             {"seconds_reproduce", reproduce},
                             {"seconds_train_ae", train}};
    summary["episodes_per_second"] = wall > 0 ? static_cast<double>(episodes) / wall : 0.0;
    summary["generations_per_second"] = wall > 0 ? static_cast<double>(rows_.size()) / wall : 0.0;
    Json genome = evolution::GenomeToJson(best_genomes_.back());
    Json best_file = {{"generation", rows_.back().generation},
                      {"fitness", rows_.back().best},
                      {"genome", genome}};
    WriteFileAtomic(spec_.dir + "/best_genome.json", best_file.dump(1) + "\n");
    WriteFileAtomic(spec_.dir + "/summary.json", summary.dump(2) + "\n");
  }

  double MeanOptimal() const {
    double sum = 0.0;
    for (const auto& r : rows_) sum += r.optimal;
    return rows_.empty() ? 0.0 : sum / static_cast<double>(rows_.size());
  }

  const PennaRunSpec& spec_;
  const PennaExperiment& e_;
  evolution::Communicator& comm_;
  const bool writer_;
  experiment::RunCheckpoint checkpoint_;
  std::unique_ptr<PennaRun> run_;
  std::vector<GenerationRow> rows_;
  std::vector<evolution::Genome> best_genomes_;  // the best individual of every generation
  double previous_seconds_ = 0.0;
  int last_checkpoint_generation_ = -1;
  experiment::RunOutcomeLine line_;
};

}  // namespace

std::string GenerationsCsv(const std::vector<GenerationRow>& rows) {
  std::ostringstream out;
  out << kCsvHeader << '\n';
  for (const auto& r : rows) {
    out << r.generation << ',' << Number(r.best) << ',' << Number(r.mean) << ',' << Number(r.median)
        << ',' << Number(r.worst) << ',' << Number(r.std) << ',' << Number(r.optimal) << ','
        << Number(r.extractor_loss) << ',' << r.episodes << ',' << r.steps << ','
        << Number(r.seconds_encode) << ',' << Number(r.seconds_evaluate) << ','
        << Number(r.seconds_reproduce) << ',' << Number(r.seconds_train) << ','
        << Number(r.seconds_wall) << '\n';
  }
  return out.str();
}

std::vector<GenerationRow> ReadGenerationsCsv(const std::string& path) {
  if (!fs::exists(path)) throw RuntimeFailure(path + " does not exist");
  std::istringstream in(ReadFile(path));
  std::string line;
  if (!std::getline(in, line) || line != kCsvHeader) {
    throw RuntimeFailure(path + ": unexpected header (not a penna generations.csv)");
  }
  std::vector<GenerationRow> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const auto cells = Split(line, ',');
    const std::string where = path + " line " + std::to_string(number);
    if (cells.size() != 15) throw RuntimeFailure(where + ": expected 15 columns");
    std::vector<double> v;
    for (const auto& c : cells) v.push_back(ParseNumber(c, where));
    GenerationRow r;
    r.generation = static_cast<int>(v[0]);
    r.best = v[1];
    r.mean = v[2];
    r.median = v[3];
    r.worst = v[4];
    r.std = v[5];
    r.optimal = v[6];
    r.extractor_loss = v[7];
    r.episodes = static_cast<int64_t>(v[8]);
    r.steps = static_cast<int64_t>(v[9]);
    r.seconds_encode = v[10];
    r.seconds_evaluate = v[11];
    r.seconds_reproduce = v[12];
    r.seconds_train = v[13];
    r.seconds_wall = v[14];
    rows.push_back(r);
  }
  return rows;
}

experiment::RunOutcomeLine ExecutePennaRun(const PennaRunSpec& spec) {
  return Runner(spec).Execute();
}

}  // namespace neuromod::systems::penna
