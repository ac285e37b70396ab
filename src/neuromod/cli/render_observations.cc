#include "neuromod/cli/render_observations.h"

#include <algorithm>

#include "neuromod/core/error.h"
#include "neuromod/report/plots.h"

namespace neuromod::cli {

void RenderObservations(const env::Environment& environment,
                        const std::vector<env::LabelledObservation>& observations,
                        const std::string& png_path) {
  (void)observations;  // the environment's RenderImages() already draws them
  const auto images = environment.RenderImages();
  if (images.empty()) {
    throw RuntimeFailure("environment '" + std::string(environment.name()) +
                         "' has nothing to render");
  }
  report::ImageGrid grid;
  grid.title = std::string(environment.name()) + " (" + std::to_string(images.size()) +
               (images.size() == 1 ? " picture)" : " pictures)");
  int widest = 1;
  for (const auto& img : images) {
    report::RasterImage r;
    r.width = img.width;
    r.height = img.height;
    r.channels = 3;
    r.pixels = img.rgb;
    grid.images.push_back(std::move(r));
    grid.captions.push_back(img.label);
    widest = std::max(widest, img.width);
  }
  // Aim for cells about 96 pixels wide whatever the observation size.
  grid.scale = std::max(1, 96 / widest);
  grid.columns = static_cast<int>(std::min<size_t>(images.size(), widest > 40 ? 2 : 9));
  report::RenderImageGrid(grid, png_path);
}

}  // namespace neuromod::cli
