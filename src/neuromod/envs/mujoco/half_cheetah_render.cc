// `neuromod env cheetah-* --render`: a side view of the current state as a stick figure (every
// capsule projected onto the x-z plane), drawn with the project's PNG canvas. MuJoCo's own
// renderer needs an OpenGL context, which a headless machine does not have.
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>

#include "neuromod/envs/mujoco/half_cheetah.h"
#include "neuromod/report/png_canvas.h"

namespace neuromod::envs::mujoco {

std::vector<env::RgbImage> HalfCheetahEnv::RenderImages() const {
  constexpr int kWidth = 480, kHeight = 300;
  constexpr double kPixelsPerMetre = 160.0, kGroundY = 250.0;
  const mjModel* m = model_->get();
  // Fresh kinematics of the current qpos on scratch data (the env's own data stays untouched).
  mjData* scratch = mj_makeData(m);
  std::copy(data_->qpos, data_->qpos + m->nq, scratch->qpos);
  mj_kinematics(m, scratch);
  const double centre_x = scratch->xpos[3 * model_->torso_body()];
  auto project = [&](double x, double z) {
    return report::Point{kWidth / 2.0 + (x - centre_x) * kPixelsPerMetre,
                         kGroundY - z * kPixelsPerMetre};
  };
  report::Canvas canvas(kWidth, kHeight, report::kWhite);
  canvas.DrawLine({0, kGroundY}, {double(kWidth), kGroundY}, report::Rgb255(90, 120, 90), 2.0);
  // Ground ticks every 0.5 m show the motion between frames.
  for (double x = std::floor(centre_x * 2.0 - 4.0) / 2.0; x < centre_x + 2.0; x += 0.5) {
    const auto p = project(x, 0.0);
    canvas.DrawLine(p, {p.x, p.y + 6.0}, report::Rgb255(90, 120, 90), 1.0);
  }
  const report::Color body = report::Rgb255(204, 153, 102);
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_type[g] != mjGEOM_CAPSULE) continue;
    const mjtNum* p = scratch->geom_xpos + 3 * g;
    const mjtNum* r = scratch->geom_xmat + 9 * g;
    const double half = m->geom_size[3 * g + 1], radius = m->geom_size[3 * g];
    const double ax = r[2] * half, az = r[8] * half;  // the capsule's local z axis in world x, z
    const auto a = project(p[0] - ax, p[2] - az), b = project(p[0] + ax, p[2] + az);
    const double width = 2.0 * radius * kPixelsPerMetre;
    canvas.DrawLine(a, b, body, width);
    canvas.FillCircle(a, width / 2.0, body);
    canvas.FillCircle(b, width / 2.0, body);
  }
  mj_deleteData(scratch);
  char caption[160];
  std::snprintf(caption, sizeof(caption), "%s  task %.3g  x %.2f m  step %lld",
                std::string(name()).c_str(), task_value_, data_->qpos[0],
                static_cast<long long>(steps_));
  report::TextStyle style;
  style.size = 14.0;
  canvas.DrawText({10.0, 22.0}, caption, style);

  const report::RasterImage raster = canvas.Snapshot();
  env::RgbImage image;
  image.label = caption;
  image.width = raster.width;
  image.height = raster.height;
  image.rgb.resize(static_cast<size_t>(raster.width) * raster.height * 3);
  for (int y = 0; y < raster.height; ++y) {
    for (int x = 0; x < raster.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        image.rgb[(static_cast<size_t>(y) * raster.width + x) * 3 + c] =
            raster.At(x, y, raster.channels >= 3 ? c : 0);
      }
    }
  }
  return {image};
}

}  // namespace neuromod::envs::mujoco
