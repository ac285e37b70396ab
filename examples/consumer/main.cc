// Steps the registered CT-graph along its optimal path, through the installed library.
#include <cstddef>
#include <iostream>
#include <vector>

#include "neuromod/env/registry.h"

int main() {
  auto env = neuromod::env::MakeEnvironment("ctgraph", {{"goal", 5}});
  std::vector<std::byte> obs(env->observation_space().bytes());
  env->Reset(0, obs);
  double total = 0;
  const auto info = env->Describe();
  for (const auto& a : info["optimal_actions"]) {
    total += env->Step(neuromod::env::Action::Discrete(a.get<int64_t>()), obs).reward;
  }
  std::cout << "return " << total << "\n";
  return total == 1.0 ? 0 : 1;
}
