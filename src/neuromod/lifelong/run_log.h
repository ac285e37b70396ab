// What a curriculum run records, in memory and as CSV: the lifelong evaluation curve (eval.csv,
// one row per evaluation point, one column per task) and the training log (train.csv, one row
// per PPO iteration). Shared by the protocol (writer) and `neuromod report` (reader).
#ifndef NEUROMOD_LIFELONG_RUN_LOG_H_
#define NEUROMOD_LIFELONG_RUN_LOG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/config.h"

namespace neuromod::lifelong {

struct EvalRow {
  int64_t iteration = 0;        // global training iteration after which the evaluation ran
  int64_t env_steps = 0;        // global environment steps at that point
  int task = 0;                 // index of the task being trained
  std::vector<double> returns;  // mean greedy return per curriculum task (NaN: not evaluated)
};

struct TrainRow {
  int task = 0;
  int64_t iteration = 0;     // global iteration
  int64_t env_steps = 0;     // global environment steps after this iteration
  double mean_return = 0.0;  // mean return of training episodes that ended (NaN if none)
  int episodes = 0;
  std::vector<double> values;  // the agent's named statistics (Agent::StatisticNames order)
};

// CSV cells of names (task names, statistic names) are quoted when they hold a comma, a quote
// or a line break (RFC 4180); the readers undo it.
std::string EvalCsv(const std::vector<EvalRow>& rows, const std::vector<std::string>& task_names);
// Columns: task, iteration, env_steps, mean_return, episodes, then one per statistic name.
std::string TrainCsv(const std::vector<TrainRow>& rows,
                     const std::vector<std::string>& statistic_names);
// Read the files back (throw RuntimeFailure naming the file on malformed content).
std::vector<EvalRow> ReadEvalCsv(const std::string& path, std::vector<std::string>* task_names);
std::vector<TrainRow> ReadTrainCsv(const std::string& path,
                                   std::vector<std::string>* statistic_names = nullptr);

Json ToJson(const EvalRow& row);
EvalRow EvalRowFromJson(const Json& j);
Json ToJson(const TrainRow& row);
TrainRow TrainRowFromJson(const Json& j);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_RUN_LOG_H_
