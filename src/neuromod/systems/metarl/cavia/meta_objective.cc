#include "neuromod/systems/metarl/cavia/meta_objective.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "neuromod/core/error.h"
#include "neuromod/rl/conjugate_gradient.h"
#include "neuromod/systems/metarl/engine/row_hash.h"

namespace neuromod::metarl {

namespace {

// out[i] = Σ_r coef[i·u + r]·rows[r] for every task i ([tasks × u] coefficients on the merged
// rows, [u × ctx] per-row context vectors, [tasks × ctx] out): a merged-row quantity per task.
void TaskSumsOfRows(const std::vector<float>& coef, size_t tasks, size_t u, size_t ctx,
                    const float* rows, float* out) {
  for (size_t i = 0; i < tasks; ++i) {
    const float* c = coef.data() + i * u;
    float* d = out + i * ctx;
    std::fill(d, d + ctx, 0.0f);
    for (size_t r = 0; r < u; ++r) {
      if (c[r] == 0.0f) continue;
      const float* g = rows + r * ctx;
      for (size_t k = 0; k < ctx; ++k) d[k] += c[r] * g[k];
    }
  }
}

}  // namespace

MetaAlgorithm ParseMetaAlgorithm(const std::string& name) {
  if (name == "cavia") return MetaAlgorithm::kCavia;
  if (name == "maml") return MetaAlgorithm::kMaml;
  throw UsageError("unknown meta-learning algorithm '" + name + "'; allowed: cavia, maml");
}

std::string MetaAlgorithmName(MetaAlgorithm algorithm) {
  return algorithm == MetaAlgorithm::kCavia ? "cavia" : "maml";
}

HvpMode ParseHvpMode(const std::string& name) {
  if (name == "exact") return HvpMode::kExact;
  if (name == "finite-difference") return HvpMode::kFiniteDifference;
  throw UsageError("unknown Hessian-vector product '" + name +
                   "'; allowed: exact, finite-difference");
}

std::string HvpModeName(HvpMode mode) {
  return mode == HvpMode::kExact ? "exact" : "finite-difference";
}

MixedTerm ParseMixedTerm(const std::string& name) {
  if (name == "auto") return MixedTerm::kAuto;
  if (name == "explicit") return MixedTerm::kExplicit;
  if (name == "operator") return MixedTerm::kOperator;
  if (name == "shared") return MixedTerm::kShared;
  throw UsageError("unknown mixed-term mode '" + name +
                   "'; allowed: auto, explicit, operator, shared");
}

std::string MixedTermName(MixedTerm mode) {
  switch (mode) {
    case MixedTerm::kAuto:
      return "auto";
    case MixedTerm::kExplicit:
      return "explicit";
    case MixedTerm::kOperator:
      return "operator";
    case MixedTerm::kShared:
      return "shared";
  }
  return "?";
}

double InnerStep(MlpEngine& engine, const PolicyHead& head, const float* theta,
                 const float* context, const PackedRows& rows, MetaAlgorithm algorithm, double lr,
                 MlpActivations& act, std::vector<float>& adapted, InnerWorkspace& workspace,
                 bool keep_deltas) {
  const MlpLayout& layout = engine.layout();
  const int64_t p = layout.size(), ctx = layout.spec().context_dim;
  const bool cavia = algorithm == MetaAlgorithm::kCavia;
  NEUROMOD_CHECK(!cavia || ctx > 0, "CAVIA needs a policy with context parameters");
  engine.Forward(theta, cavia ? context : nullptr, rows.obs.data(), rows.rows, act);
  std::vector<float>& d_out = workspace.d_out;
  std::vector<float>& grad = workspace.grad;
  std::vector<double>& log_prob = workspace.log_prob;
  d_out.resize(static_cast<size_t>(rows.rows * layout.out_dim()));
  grad.assign(static_cast<size_t>(cavia ? ctx : p), 0.0f);
  head.LogProbGradient(act.out.data(), rows.actions.data(), rows.coef.data(), rows.rows, theta,
                       d_out.data(), cavia ? nullptr : grad.data());
  engine.Backward(theta, act, d_out.data(), cavia ? nullptr : grad.data(),
                  cavia ? grad.data() : nullptr, keep_deltas);
  log_prob.resize(static_cast<size_t>(rows.rows));
  head.LogProb(act.out.data(), rows.actions.data(), rows.rows, theta, log_prob.data());
  double loss = 0.0;
  for (int64_t r = 0; r < rows.rows; ++r) loss += rows.coef[static_cast<size_t>(r)] * log_prob[r];
  const float* base = cavia ? context : theta;
  adapted.resize(grad.size());
  const auto step = static_cast<float>(lr);
  for (size_t k = 0; k < grad.size(); ++k) adapted[k] = base[k] - step * grad[k];
  return loss;
}

MetaObjective::MetaObjective(MlpEngine& engine, const PolicyHead& head,
                             std::span<const float> theta, std::vector<TaskPass>& tasks,
                             const MetaObjectiveOptions& options)
    : engine_(engine),
      head_(head),
      tasks_(tasks),
      options_(options),
      context_dim_(engine.layout().spec().context_dim) {
  NEUROMOD_CHECK(options.threads >= 1, "meta-objective: threads must be >= 1");
  if (options.threads > 1) pool_ = std::make_unique<ThreadPool>(options.threads);
  Reset(theta);
}

void MetaObjective::Reset(std::span<const float> theta) {
  NEUROMOD_CHECK(static_cast<int64_t>(theta.size()) == engine_.layout().size(),
                 "meta-objective: theta does not match the layout");
  theta_.assign(theta.begin(), theta.end());
  jacobians_ready_ = false;
  hessian_products_ = 0;
  const auto& tasks = tasks_;
  const auto& options = options_;
  explicit_ = false;
  shared_ = false;
  shared_ready_ = false;
  union_rows_ = 0;
  if (cavia() && options.hvp == HvpMode::kExact &&
      (options.mixed_term == MixedTerm::kShared || options.mixed_term == MixedTerm::kAuto) &&
      MergePreRows()) {
    int64_t own = 0;
    for (const TaskPass& t : tasks) own += t.pre_rows.rows;
    shared_ = options.mixed_term == MixedTerm::kShared || 2 * union_rows_ <= own;
  }
  if (cavia() && !shared_) {
    // Forming the Jacobians costs ~context_dim forward-over-reverse passes; applying the operator
    // costs two per product (hessian_products of them) and one for the gradient.
    const double bytes = 4.0 * static_cast<double>(tasks.size()) *
                         static_cast<double>(context_dim_) * static_cast<double>(theta.size());
    const bool cheaper = context_dim_ < 2 * options.hessian_products + 1;
    explicit_ = options.hvp == HvpMode::kExact &&
                (options.mixed_term == MixedTerm::kExplicit ||
                 (options.mixed_term == MixedTerm::kAuto && cheaper && bytes <= 256e6));
  }
  kl_rows_.resize(tasks.size());
  for (KlRows& k : kl_rows_) k.ready = false;
  const size_t lanes = std::min<size_t>(kTaskLanes, std::max<size_t>(tasks.size(), 1));
  while (lanes_.size() < lanes) lanes_.emplace_back(engine_.layout());
  while (lanes_.size() > lanes) lanes_.pop_back();
}

bool MetaObjective::MergePreRows() {
  const size_t n = tasks_.size();
  if (n == 0) return false;
  const std::vector<float>& c0 = tasks_[0].context;
  for (const TaskPass& t : tasks_) {
    if (t.context.size() != c0.size() ||
        !std::equal(t.context.begin(), t.context.end(), c0.begin())) {
      return false;
    }
  }
  const int64_t od = engine_.layout().spec().obs_dim;
  const int64_t av =
      tasks_[0].pre_rows.rows > 0
          ? static_cast<int64_t>(tasks_[0].pre_rows.actions.size()) / tasks_[0].pre_rows.rows
          : 1;
  union_.obs.clear();
  union_.actions.clear();
  std::unordered_multimap<uint64_t, int64_t> seen;
  std::vector<std::vector<std::pair<int64_t, float>>> entries(n);  // (union row, coefficient)
  int64_t u = 0;
  for (size_t i = 0; i < n; ++i) {
    const PackedRows& rows = tasks_[i].pre_rows;
    for (int64_t r = 0; r < rows.rows; ++r) {
      const float* o = rows.obs.data() + r * od;
      const float* a = rows.actions.data() + r * av;
      const uint64_t h = HashFloats(HashFloats(kRowHashSeed, o, od), a, av);
      const int64_t found = FindOrAddRow(seen, h, u, [&](int64_t q) {
        return SameFloats(o, union_.obs.data() + q * od, od) &&
               SameFloats(a, union_.actions.data() + q * av, av);
      });
      if (found == u) {
        ++u;
        union_.obs.insert(union_.obs.end(), o, o + od);
        union_.actions.insert(union_.actions.end(), a, a + av);
      }
      entries[i].emplace_back(found, rows.coef[static_cast<size_t>(r)]);
    }
  }
  union_rows_ = u;
  union_.rows = u;
  union_.steps = u;
  union_.coef.assign(static_cast<size_t>(u), 1.0f);
  task_coef_.assign(n * static_cast<size_t>(u), 0.0f);
  for (size_t i = 0; i < n; ++i) {
    for (const auto& [q, c] : entries[i]) task_coef_[i * static_cast<size_t>(u) + q] += c;
  }
  return true;
}

void MetaObjective::PrepareShared() {
  if (shared_ready_) return;
  shared_ready_ = true;
  MlpEngine& engine = lanes_[0].engine;
  const int64_t out_dim = engine_.layout().out_dim();
  engine.Forward(theta_.data(), tasks_[0].context.data(), union_.obs.data(), union_rows_,
                 union_act_);
  union_d_out_.resize(static_cast<size_t>(union_rows_ * out_dim));
  head_.LogProbGradient(union_act_.out.data(), union_.actions.data(), union_.coef.data(),
                        union_rows_, theta_.data(), union_d_out_.data(), nullptr);
  engine.Backward(theta_.data(), union_act_, union_d_out_.data(), nullptr, nullptr, true);
  task_u_.assign(tasks_.size() * static_cast<size_t>(context_dim_), 0.0f);
  task_dphi_.assign(tasks_.size() * static_cast<size_t>(context_dim_), 0.0f);
}

void MetaObjective::GatherTaskU() {
  evolution::Communicator* comm = options_.comm;
  if (comm == nullptr || comm->size() <= 1) return;
  const size_t n = tasks_.size(), lanes = lanes_.size(), ctx = static_cast<size_t>(context_dim_);
  const auto block = comm->BlockOf(comm->rank(), static_cast<int>(lanes));
  const size_t begin = static_cast<size_t>(block.first) * n / lanes;
  const size_t end = static_cast<size_t>(block.second) * n / lanes;
  const std::vector<double> mine(task_u_.begin() + static_cast<int64_t>(begin * ctx),
                                 task_u_.begin() + static_cast<int64_t>(end * ctx));
  const std::vector<double> all = comm->AllGather(mine);
  NEUROMOD_CHECK(all.size() == n * ctx, "meta-objective: gathered ", all.size(),
                 " context gradients, expected ", n * ctx);
  for (size_t k = 0; k < all.size(); ++k) task_u_[k] = static_cast<float>(all[k]);
}

void MetaObjective::AddSharedInnerTranspose(float* out) {
  // Σ_i (∂φ'_i/∂θ)ᵀ u_i = −α Σ_r D_{w_r} ∇_θ log π(a_r | o_r) with w_r = Σ_i c_i[r] u_i: one
  // forward-over-reverse pass over the merged rows, each with its own context direction.
  const auto alpha = static_cast<float>(options_.fast_lr);
  const size_t n = tasks_.size(), u = static_cast<size_t>(union_rows_);
  const auto ctx = static_cast<size_t>(context_dim_);
  union_rows_ctx_.assign(u * ctx, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    const float* c = task_coef_.data() + i * u;
    const float* ui = task_u_.data() + i * ctx;
    for (size_t r = 0; r < u; ++r) {
      if (c[r] == 0.0f) continue;
      float* w = union_rows_ctx_.data() + r * ctx;
      for (size_t k = 0; k < ctx; ++k) w[k] += c[r] * ui[k];
    }
  }
  for (float& w : union_rows_ctx_) w *= -alpha;
  MlpEngine& engine = lanes_[0].engine;
  MlpTangents& tan = union_tan_;
  engine.TangentForward(theta_.data(), union_act_, nullptr, nullptr, tan, union_rows_ctx_.data());
  union_dd_out_.resize(static_cast<size_t>(union_rows_ * engine_.layout().out_dim()));
  head_.LogProbGradientTangent(union_act_.out.data(), tan.out.data(), union_.actions.data(),
                               union_.coef.data(), union_rows_, theta_.data(), nullptr,
                               union_dd_out_.data(), out);
  engine.TangentBackward(theta_.data(), union_act_, tan, union_dd_out_.data(), nullptr, nullptr,
                         out, nullptr, union_rows_ctx_.data(), nullptr);
}

template <typename Fn>
std::pair<double, double> MetaObjective::ForEachTask(float* out, Fn&& fn) {
  const size_t n = tasks_.size(), lanes = lanes_.size(), p = theta_.size();
  evolution::Communicator* comm = options_.comm;
  const bool distributed = comm != nullptr && comm->size() > 1;
  size_t first = 0, last = lanes;
  if (distributed) {
    const auto block = comm->BlockOf(comm->rank(), static_cast<int>(lanes));
    first = static_cast<size_t>(block.first);
    last = static_cast<size_t>(block.second);
  }
  auto run_lane = [&](size_t l) {
    Lane& lane = lanes_[l];
    lane.loss = 0.0;
    lane.kl = 0.0;
    float* acc = out;
    if (out != nullptr && (l > 0 || distributed)) {
      lane.acc.assign(p, 0.0f);  // lane 0 of one process adds into the zeroed `out` directly
      acc = lane.acc.data();
    }
    for (size_t i = l * n / lanes; i < (l + 1) * n / lanes; ++i) fn(lane, i, acc);
  };
  if (pool_ != nullptr && last - first > 1) {
    pool_->ParallelFor(static_cast<int64_t>(last - first),
                       [&](int64_t l, int) { run_lane(first + static_cast<size_t>(l)); });
  } else {
    for (size_t l = first; l < last; ++l) run_lane(l);
  }
  if (distributed) {
    // Every rank's lanes (loss, kl, sums as doubles: exact for floats), gathered in lane order.
    const size_t width = 2 + (out != nullptr ? p : 0);
    std::vector<double> mine;
    mine.reserve((last - first) * width);
    for (size_t l = first; l < last; ++l) {
      mine.push_back(lanes_[l].loss);
      mine.push_back(lanes_[l].kl);
      if (out != nullptr) mine.insert(mine.end(), lanes_[l].acc.begin(), lanes_[l].acc.end());
    }
    const std::vector<double> all = comm->AllGather(mine);
    NEUROMOD_CHECK(all.size() == lanes * width, "meta-objective: gathered ", all.size(),
                   " values from the ranks, expected ", lanes * width);
    for (size_t l = 0; l < lanes; ++l) {
      const double* v = all.data() + l * width;
      lanes_[l].loss = v[0];
      lanes_[l].kl = v[1];
      if (out == nullptr) continue;
      if (l == 0) {
        for (size_t k = 0; k < p; ++k) out[k] = static_cast<float>(v[2 + k]);
      } else {
        lanes_[l].acc.resize(p);
        for (size_t k = 0; k < p; ++k) lanes_[l].acc[k] = static_cast<float>(v[2 + k]);
      }
    }
  }
  std::pair<double, double> sums{0.0, 0.0};
  for (size_t l = 0; l < lanes; ++l) {
    sums.first += lanes_[l].loss;
    sums.second += lanes_[l].kl;
    if (out != nullptr && l > 0) {
      const float* acc = lanes_[l].acc.data();
      for (size_t k = 0; k < p; ++k) out[k] += acc[k];
    }
  }
  return sums;
}

void MetaObjective::BuildJacobians() {
  if (jacobians_ready_) return;
  jacobians_ready_ = true;
  const auto alpha = static_cast<float>(options_.fast_lr);
  const size_t p = theta_.size();
  jacobians_.resize(tasks_.size());
  ForEachTask(nullptr, [&](Lane& lane, size_t i, float*) {
    const TaskPass& t = tasks_[i];
    std::vector<float>& jac = jacobians_[i];
    jac.assign(static_cast<size_t>(context_dim_) * p, 0.0f);
    lane.dd_out.resize(static_cast<size_t>(t.pre_rows.rows * engine_.layout().out_dim()));
    lane.direction.resize(static_cast<size_t>(context_dim_));
    for (int64_t k = 0; k < context_dim_; ++k) {
      // Row k: ∂φ'_k/∂θ = −α ∂²L_in/∂θ∂φ_k = −α D_{e_k} ∇_θ L_in.
      std::fill(lane.direction.begin(), lane.direction.end(), 0.0f);
      lane.direction[static_cast<size_t>(k)] = -alpha;
      float* row = jac.data() + static_cast<size_t>(k) * p;
      lane.engine.TangentForward(theta_.data(), t.pre_act, nullptr, lane.direction.data(),
                                 lane.tan);
      head_.LogProbGradientTangent(
          t.pre_act.out.data(), lane.tan.out.data(), t.pre_rows.actions.data(),
          t.pre_rows.coef.data(), t.pre_rows.rows, theta_.data(), nullptr, lane.dd_out.data(), row);
      lane.engine.TangentBackward(theta_.data(), t.pre_act, lane.tan, lane.dd_out.data(), nullptr,
                                  lane.direction.data(), row, nullptr);
    }
  });
}

const float* MetaObjective::PostTheta(size_t i) const {
  return cavia() ? theta_.data() : tasks_[i].adapted.data();
}

const float* MetaObjective::PostContext(size_t i) const {
  return cavia() ? tasks_[i].adapted.data() : nullptr;
}

void MetaObjective::AddInnerTranspose(Lane& lane, const float* jacobian, const float* theta,
                                      const MlpActivations& act, const PackedRows& rows,
                                      const float* w, float* out) {
  const auto alpha = static_cast<float>(options_.fast_lr);
  if (jacobian != nullptr) {
    // (∂φ'/∂θ)ᵀ w with the task's Jacobian rows.
    const size_t p = theta_.size();
    for (int64_t k = 0; k < context_dim_; ++k) {
      const float wk = w[k];
      const float* row = jacobian + static_cast<size_t>(k) * p;
      for (size_t j = 0; j < p; ++j) out[j] += wk * row[j];
    }
    return;
  }
  lane.dd_out.resize(static_cast<size_t>(rows.rows * engine_.layout().out_dim()));
  if (cavia()) {
    lane.dphi.resize(static_cast<size_t>(context_dim_));
    for (int64_t k = 0; k < context_dim_; ++k) lane.dphi[static_cast<size_t>(k)] = -alpha * w[k];
    lane.engine.TangentForward(theta, act, nullptr, lane.dphi.data(), lane.tan);
    head_.LogProbGradientTangent(act.out.data(), lane.tan.out.data(), rows.actions.data(),
                                 rows.coef.data(), rows.rows, theta, nullptr, lane.dd_out.data(),
                                 out);
    lane.engine.TangentBackward(theta, act, lane.tan, lane.dd_out.data(), nullptr, lane.dphi.data(),
                                out, nullptr);
    return;
  }
  lane.pvec2.resize(theta_.size());
  for (size_t k = 0; k < theta_.size(); ++k) lane.pvec2[k] = -alpha * w[k];
  lane.engine.TangentForward(theta, act, lane.pvec2.data(), nullptr, lane.tan);
  head_.LogProbGradientTangent(act.out.data(), lane.tan.out.data(), rows.actions.data(),
                               rows.coef.data(), rows.rows, theta, lane.pvec2.data(),
                               lane.dd_out.data(), out);
  lane.engine.TangentBackward(theta, act, lane.tan, lane.dd_out.data(), lane.pvec2.data(), nullptr,
                              out, nullptr);
}

std::pair<const PackedRows*, MlpActivations*> MetaObjective::KlProductRows(Lane& lane, size_t i) {
  TaskPass& t = tasks_[i];
  KlRows& k = kl_rows_[i];
  if (!k.ready) {
    k.ready = true;
    k.merged = false;
    const PackedRows& post = t.post_rows;
    if (options_.kl_rows != RowDedup::kOff && post.rows > 1) {
      // First-occurrence order; κ summed in double in the rows' order.
      const int64_t od = engine_.layout().spec().obs_dim;
      std::unordered_multimap<uint64_t, int64_t> seen;
      std::vector<double> kappa;
      k.rows.obs.clear();
      int64_t u = 0;
      for (int64_t r = 0; r < post.rows; ++r) {
        const float* o = post.obs.data() + r * od;
        const uint64_t h = HashFloats(kRowHashSeed, o, od);
        const int64_t found = FindOrAddRow(
            seen, h, u, [&](int64_t q) { return SameFloats(o, k.rows.obs.data() + q * od, od); });
        if (found == u) {
          ++u;
          k.rows.obs.insert(k.rows.obs.end(), o, o + od);
          kappa.push_back(0.0);
        }
        kappa[static_cast<size_t>(found)] += post.kappa[static_cast<size_t>(r)];
      }
      const bool worth =
          options_.kl_rows == RowDedup::kOn ? u < post.rows : 10 * u <= 9 * post.rows;
      if (worth) {
        k.merged = true;
        k.rows.rows = u;
        k.rows.steps = post.steps;
        k.rows.kappa.assign(kappa.begin(), kappa.end());
        lane.engine.Forward(PostTheta(i), PostContext(i), k.rows.obs.data(), u, k.act);
      }
    }
  }
  if (k.merged) return {&k.rows, &k.act};
  return {&t.post_rows, &t.post_act};
}

int64_t MetaObjective::kl_product_rows() const {
  int64_t n = 0;
  for (size_t i = 0; i < kl_rows_.size() && i < tasks_.size(); ++i) {
    n += kl_rows_[i].ready && kl_rows_[i].merged ? kl_rows_[i].rows.rows : tasks_[i].post_rows.rows;
  }
  return n;
}

const float* MetaObjective::Jacobian(size_t task) const {
  return explicit_ ? jacobians_[task].data() : nullptr;
}

double MetaObjective::LossAndGradient(std::span<float> gradient) {
  if (explicit_) BuildJacobians();
  if (shared_) PrepareShared();
  std::fill(gradient.begin(), gradient.end(), 0.0f);
  const float* theta = theta_.data();
  const size_t p = theta_.size();
  auto task_gradient = [&](Lane& lane, size_t i, float* acc) {
    TaskPass& t = tasks_[i];
    PackedRows& rows = t.post_rows;
    lane.engine.Forward(PostTheta(i), PostContext(i), rows.obs.data(), rows.rows, t.post_act);
    head_.LogProb(t.post_act.out.data(), rows.actions.data(), rows.rows, PostTheta(i),
                  rows.old_log_prob.data());
    for (int64_t r = 0; r < rows.rows; ++r) lane.loss += rows.coef[static_cast<size_t>(r)];
    lane.d_out.resize(static_cast<size_t>(rows.rows * engine_.layout().out_dim()));
    if (cavia()) {
      lane.u.assign(static_cast<size_t>(context_dim_), 0.0f);
      head_.LogProbGradient(t.post_act.out.data(), rows.actions.data(), rows.coef.data(), rows.rows,
                            theta, lane.d_out.data(), acc);
      lane.engine.Backward(theta, t.post_act, lane.d_out.data(), acc, lane.u.data(), false);
      if (shared_) {
        std::copy(lane.u.begin(), lane.u.end(),
                  task_u_.begin() + static_cast<int64_t>(i) * context_dim_);
      } else {
        AddInnerTranspose(lane, Jacobian(i), theta, t.pre_act, t.pre_rows, lane.u.data(), acc);
      }
      return;
    }
    lane.pvec.assign(p, 0.0f);
    head_.LogProbGradient(t.post_act.out.data(), rows.actions.data(), rows.coef.data(), rows.rows,
                          PostTheta(i), lane.d_out.data(), lane.pvec.data());
    lane.engine.Backward(PostTheta(i), t.post_act, lane.d_out.data(), lane.pvec.data(), nullptr,
                         false);
    for (size_t k = 0; k < p; ++k) acc[k] += lane.pvec[k];
    AddInnerTranspose(lane, nullptr, theta, t.pre_act, t.pre_rows, lane.pvec.data(), acc);
  };
  const double loss = ForEachTask(gradient.data(), task_gradient).first;
  if (shared_) {
    GatherTaskU();
    AddSharedInnerTranspose(gradient.data());
  }
  return loss;
}

void MetaObjective::ExactProduct(std::span<const float> v, std::span<float> out) {
  const float* theta = theta_.data();
  const auto alpha = static_cast<float>(options_.fast_lr);
  const int64_t out_dim = engine_.layout().out_dim();
  const size_t p = theta_.size();
  if (shared_) {
    // Every task's dφ'_i = −α Σ_r c_i[r] D_v ∇_φ log π_r from one pass over the merged rows.
    PrepareShared();
    MlpEngine& engine = lanes_[0].engine;
    const size_t u = static_cast<size_t>(union_rows_), ctx = static_cast<size_t>(context_dim_);
    engine.TangentForward(theta, union_act_, v.data(), nullptr, union_tan_);
    union_dd_out_.resize(u * static_cast<size_t>(out_dim));
    head_.LogProbGradientTangent(union_act_.out.data(), union_tan_.out.data(),
                                 union_.actions.data(), union_.coef.data(), union_rows_, theta,
                                 v.data(), union_dd_out_.data(), nullptr);
    union_rows_ctx_.assign(u * ctx, 0.0f);
    engine.TangentBackward(theta, union_act_, union_tan_, union_dd_out_.data(), v.data(), nullptr,
                           nullptr, nullptr, nullptr, union_rows_ctx_.data());
    TaskSumsOfRows(task_coef_, tasks_.size(), u, ctx, union_rows_ctx_.data(), task_dphi_.data());
    for (float& d : task_dphi_) d *= -alpha;
  }
  ForEachTask(out.data(), [&](Lane& lane, size_t i, float* acc) {
    TaskPass& t = tasks_[i];
    const PackedRows& pre = t.pre_rows;
    const auto [kl_rows, kl_act] = KlProductRows(lane, i);
    const PackedRows& post = *kl_rows;
    MlpActivations& post_act = *kl_act;
    lane.dd_out.resize(static_cast<size_t>(pre.rows * out_dim));
    lane.d_out.resize(static_cast<size_t>(post.rows * out_dim));
    // The adapted point's tangent: dφ' = −α D_v ∇_φ L_in (CAVIA), dθ' = v − α D_v ∇_θ L_in (MAML).
    if (cavia()) {
      lane.dphi.resize(static_cast<size_t>(context_dim_));
      if (shared_) {
        std::copy_n(task_dphi_.begin() + static_cast<int64_t>(i) * context_dim_, context_dim_,
                    lane.dphi.begin());
      } else if (explicit_) {
        const float* jac = Jacobian(i);
        for (int64_t k = 0; k < context_dim_; ++k) {
          lane.dphi[static_cast<size_t>(k)] =
              static_cast<float>(rl::Dot({jac + static_cast<size_t>(k) * v.size(), v.size()}, v));
        }
      } else {
        lane.engine.TangentForward(theta, t.pre_act, v.data(), nullptr, lane.tan);
        head_.LogProbGradientTangent(t.pre_act.out.data(), lane.tan.out.data(), pre.actions.data(),
                                     pre.coef.data(), pre.rows, theta, v.data(), lane.dd_out.data(),
                                     nullptr);
        lane.engine.TangentBackward(theta, t.pre_act, lane.tan, lane.dd_out.data(), v.data(),
                                    nullptr, nullptr, lane.dphi.data());
        for (float& d : lane.dphi) d *= -alpha;
      }
      lane.engine.TangentForward(theta, post_act, v.data(), lane.dphi.data(), lane.tan);
      head_.KlFisherProduct(post_act.out.data(), lane.tan.out.data(), post.kappa.data(), post.rows,
                            theta, v.data(), lane.d_out.data(), acc);
      lane.u.assign(static_cast<size_t>(context_dim_), 0.0f);
      lane.engine.Backward(theta, post_act, lane.d_out.data(), acc, lane.u.data(), false);
      if (shared_) {
        std::copy(lane.u.begin(), lane.u.end(),
                  task_u_.begin() + static_cast<int64_t>(i) * context_dim_);
      } else {
        AddInnerTranspose(lane, Jacobian(i), theta, t.pre_act, pre, lane.u.data(), acc);
      }
      return;
    }
    lane.engine.TangentForward(theta, t.pre_act, v.data(), nullptr, lane.tan);
    lane.pvec.assign(p, 0.0f);
    head_.LogProbGradientTangent(t.pre_act.out.data(), lane.tan.out.data(), pre.actions.data(),
                                 pre.coef.data(), pre.rows, theta, v.data(), lane.dd_out.data(),
                                 lane.pvec.data());
    lane.engine.TangentBackward(theta, t.pre_act, lane.tan, lane.dd_out.data(), v.data(), nullptr,
                                lane.pvec.data(), nullptr);
    for (size_t k = 0; k < p; ++k) lane.pvec[k] = v[k] - alpha * lane.pvec[k];
    const float* adapted = PostTheta(i);
    lane.engine.TangentForward(adapted, post_act, lane.pvec.data(), nullptr, lane.tan);
    lane.adapted.assign(p, 0.0f);
    head_.KlFisherProduct(post_act.out.data(), lane.tan.out.data(), post.kappa.data(), post.rows,
                          adapted, lane.pvec.data(), lane.d_out.data(), lane.adapted.data());
    lane.engine.Backward(adapted, post_act, lane.d_out.data(), lane.adapted.data(), nullptr, false);
    for (size_t k = 0; k < p; ++k) acc[k] += lane.adapted[k];
    AddInnerTranspose(lane, nullptr, theta, t.pre_act, pre, lane.adapted.data(), acc);
  });
  if (shared_) {
    GatherTaskU();
    AddSharedInnerTranspose(out.data());
  }
}

void MetaObjective::KlGradient(const float* theta, float* out) {
  std::fill(out, out + theta_.size(), 0.0f);
  const size_t p = theta_.size();
  ForEachTask(out, [&](Lane& lane, size_t i, float* acc) {
    TaskPass& t = tasks_[i];
    const PackedRows& post = t.post_rows;
    std::vector<float>& adapted = lane.fd_adapted;
    InnerStep(lane.engine, head_, theta, cavia() ? t.context.data() : nullptr, t.pre_rows,
              options_.algorithm, options_.fast_lr, lane.pre_scratch, adapted, lane.inner);
    const float* post_theta = cavia() ? theta : adapted.data();
    lane.engine.Forward(post_theta, cavia() ? adapted.data() : nullptr, post.obs.data(), post.rows,
                        lane.post_scratch);
    lane.d_out.resize(static_cast<size_t>(post.rows * engine_.layout().out_dim()));
    if (cavia()) {
      head_.KlGradient(lane.post_scratch.out.data(), t.post_act.out.data(), post.kappa.data(),
                       post.rows, theta, theta_.data(), lane.d_out.data(), acc);
      lane.u.assign(static_cast<size_t>(context_dim_), 0.0f);
      lane.engine.Backward(theta, lane.post_scratch, lane.d_out.data(), acc, lane.u.data(), false);
      AddInnerTranspose(lane, nullptr, theta, lane.pre_scratch, t.pre_rows, lane.u.data(), acc);
    } else {
      lane.pvec.assign(p, 0.0f);
      head_.KlGradient(lane.post_scratch.out.data(), t.post_act.out.data(), post.kappa.data(),
                       post.rows, post_theta, PostTheta(i), lane.d_out.data(), lane.pvec.data());
      lane.engine.Backward(post_theta, lane.post_scratch, lane.d_out.data(), lane.pvec.data(),
                           nullptr, false);
      for (size_t k = 0; k < p; ++k) acc[k] += lane.pvec[k];
      AddInnerTranspose(lane, nullptr, theta, lane.pre_scratch, t.pre_rows, lane.pvec.data(), acc);
    }
  });
}

void MetaObjective::KlHessianVectorProduct(std::span<const float> v, std::span<float> out) {
  ++hessian_products_;
  std::fill(out.begin(), out.end(), 0.0f);
  if (options_.hvp == HvpMode::kExact) {
    ExactProduct(v, out);
    return;
  }
  double norm = 0.0;
  for (float x : theta_) norm += static_cast<double>(x) * x;
  const double eps = options_.finite_difference_eps / (std::sqrt(norm) + 1e-8);
  const size_t n = theta_.size();
  fd_theta_.resize(n);
  fd_plus_.resize(n);
  fd_minus_.resize(n);
  for (size_t k = 0; k < n; ++k) fd_theta_[k] = static_cast<float>(theta_[k] + eps * v[k]);
  KlGradient(fd_theta_.data(), fd_plus_.data());
  for (size_t k = 0; k < n; ++k) fd_theta_[k] = static_cast<float>(theta_[k] - eps * v[k]);
  KlGradient(fd_theta_.data(), fd_minus_.data());
  for (size_t k = 0; k < n; ++k) {
    out[k] = static_cast<float>((static_cast<double>(fd_plus_[k]) - fd_minus_[k]) / (2.0 * eps));
  }
}

void MetaObjective::SharedInnerSteps(const float* theta) {
  MlpEngine& engine = lanes_[0].engine;
  const size_t n = tasks_.size(), u = static_cast<size_t>(union_rows_);
  const auto ctx = static_cast<size_t>(context_dim_);
  engine.Forward(theta, tasks_[0].context.data(), union_.obs.data(), union_rows_, trial_act_);
  trial_d_out_.resize(u * static_cast<size_t>(engine_.layout().out_dim()));
  head_.LogProbGradient(trial_act_.out.data(), union_.actions.data(), union_.coef.data(),
                        union_rows_, theta, trial_d_out_.data(), nullptr);
  trial_grad_rows_.resize(u * ctx);
  engine.Backward(theta, trial_act_, trial_d_out_.data(), nullptr, nullptr, false,
                  trial_grad_rows_.data());
  const auto lr = static_cast<float>(options_.fast_lr);
  shared_adapted_.resize(n * ctx);  // first every task's ∇_φ L_in, then its φ'_i
  TaskSumsOfRows(task_coef_, n, u, ctx, trial_grad_rows_.data(), shared_adapted_.data());
  for (size_t i = 0; i < n; ++i) {
    float* a = shared_adapted_.data() + i * ctx;
    const float* base = tasks_[i].context.data();
    for (size_t k = 0; k < ctx; ++k) a[k] = base[k] - lr * a[k];
  }
}

rl::TrpoEvaluation MetaObjective::Evaluate(std::span<const float> theta) {
  // With merged pre-update rows every task's inner step comes from one pass over them (all tasks
  // start from the same context), instead of one pass per task over its own rows.
  if (shared_) SharedInnerSteps(theta.data());
  const auto sums = ForEachTask(nullptr, [&](Lane& lane, size_t i, float*) {
    TaskPass& t = tasks_[i];
    const PackedRows& post = t.post_rows;
    if (shared_) {
      const float* a = shared_adapted_.data() + i * static_cast<size_t>(context_dim_);
      lane.adapted.assign(a, a + context_dim_);
    } else {
      InnerStep(lane.engine, head_, theta.data(), cavia() ? t.context.data() : nullptr, t.pre_rows,
                options_.algorithm, options_.fast_lr, lane.pre_scratch, lane.adapted, lane.inner,
                /*keep_deltas=*/false);
    }
    const float* post_theta = cavia() ? theta.data() : lane.adapted.data();
    lane.engine.Forward(post_theta, cavia() ? lane.adapted.data() : nullptr, post.obs.data(),
                        post.rows, lane.post_scratch);
    lane.log_prob.resize(static_cast<size_t>(post.rows));
    head_.LogProb(lane.post_scratch.out.data(), post.actions.data(), post.rows, post_theta,
                  lane.log_prob.data());
    for (int64_t r = 0; r < post.rows; ++r) {
      const auto k = static_cast<size_t>(r);
      lane.loss += post.coef[k] * std::exp(lane.log_prob[k] - post.old_log_prob[k]);
    }
    lane.kl += head_.Kl(lane.post_scratch.out.data(), t.post_act.out.data(), post.kappa.data(),
                        post.rows, post_theta, PostTheta(i));
  });
  rl::TrpoEvaluation e;
  e.loss = sums.first;
  e.kl = sums.second;
  return e;
}

}  // namespace neuromod::metarl
