// Composes an environment's pictures (Environment::RenderImages) into one labelled PNG.
#ifndef NEUROMOD_CLI_RENDER_OBSERVATIONS_H_
#define NEUROMOD_CLI_RENDER_OBSERVATIONS_H_

#include <string>
#include <vector>

#include "neuromod/env/environment.h"

namespace neuromod::cli {

void RenderObservations(const env::Environment& environment,
                        const std::vector<env::LabelledObservation>& observations,
                        const std::string& png_path);

}  // namespace neuromod::cli

#endif  // NEUROMOD_CLI_RENDER_OBSERVATIONS_H_
