// The training curves of a PPO run (codex/rl/training_log.hpp) as one PNG: mean return, validation
// success, policy entropy and approximate KL per update, against training episodes, drawn by
// MuJoCo's figure renderer in the offscreen GL context (no plotting library needed).
#pragma once

#include "offscreen_renderer.hpp"

#include <codex/rl/training_log.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace codex::mujoco {

namespace detail {
// One line of (episodes, value) points, evenly thinned to MuJoCo's mjMAXLINEPNT per line.
inline void set_figure_line(mjvFigure& fig, const std::vector<std::pair<double, double>>& xy) {
  const std::size_t n = xy.size(), keep = std::min<std::size_t>(n, mjMAXLINEPNT);
  for (std::size_t k = 0; k < keep; ++k) {
    const std::size_t i = keep > 1 ? k * (n - 1) / (keep - 1) : 0;
    fig.linedata[0][2 * k] = static_cast<float>(xy[i].first);
    fig.linedata[0][2 * k + 1] = static_cast<float>(xy[i].second);
  }
  fig.linepnt[0] = static_cast<int>(keep);
}

inline std::unique_ptr<mjvFigure> make_figure(const char* title, const float rgb[3]) {
  auto fig = std::make_unique<mjvFigure>();  // 800 KB of line buffers: on the heap
  mjv_defaultFigure(fig.get());
  std::snprintf(fig->title, sizeof(fig->title), "%s", title);
  std::snprintf(fig->xlabel, sizeof(fig->xlabel), "%s", "training episodes");
  std::snprintf(fig->xformat, sizeof(fig->xformat), "%s", "%.0f");
  std::snprintf(fig->yformat, sizeof(fig->yformat), "%s", "%.2g");
  fig->flg_ticklabel[0] = fig->flg_ticklabel[1] = 1;
  fig->flg_legend = 0;
  fig->gridsize[0] = 4;
  fig->gridsize[1] = 4;
  fig->linewidth = 2;
  for (int c = 0; c < 3; ++c) fig->linergb[0][c] = rgb[c];
  const float white[4] = {1, 1, 1, 1}, pane[4] = {0.97f, 0.97f, 0.97f, 1};
  std::memcpy(fig->figurergba, white, sizeof(white));
  std::memcpy(fig->panergba, pane, sizeof(pane));
  const float text[3] = {0.1f, 0.1f, 0.1f}, grid[3] = {0.75f, 0.75f, 0.75f};
  std::memcpy(fig->textrgb, text, sizeof(text));
  std::memcpy(fig->gridrgb, grid, sizeof(grid));
  return fig;
}
}  // namespace detail

// PNG bytes of the 2 x 2 panel of curves (the renderer's image size). An empty log is an error.
inline std::string training_curves_png(OffscreenRenderer& renderer, const TrainingLog& log) {
  if (log.empty()) throw Error("training_curves_png: the training log has no rows");
  std::vector<std::pair<double, double>> ret, val, ent, kl;
  for (const auto& r : log.rows()) {
    const double x = static_cast<double>(r.episodes);
    ret.emplace_back(x, r.mean_return);
    if (r.validation_success) val.emplace_back(x, 100 * *r.validation_success);
    ent.emplace_back(x, r.entropy);
    kl.emplace_back(x, r.approx_kl);
  }
  const float blue[3] = {0.1f, 0.35f, 0.8f}, green[3] = {0.1f, 0.6f, 0.2f},
              orange[3] = {0.9f, 0.45f, 0.05f}, red[3] = {0.8f, 0.1f, 0.15f};
  auto f_ret = detail::make_figure("mean return", blue);
  auto f_val = detail::make_figure("validation success (%)", green);
  auto f_ent = detail::make_figure("policy entropy", orange);
  auto f_kl = detail::make_figure("approx. KL per update", red);
  detail::set_figure_line(*f_ret, ret);
  detail::set_figure_line(*f_val, val);
  detail::set_figure_line(*f_ent, ent);
  detail::set_figure_line(*f_kl, kl);
  // Every panel spans the whole run; success on a fixed 0-100 % axis so that runs compare at a
  // glance (MuJoCo's automatic range needs the data at its first call, so the ranges are given).
  const float x_max = static_cast<float>(std::max<long>(1, log.rows().back().episodes));
  for (mjvFigure* f : {f_ret.get(), f_val.get(), f_ent.get(), f_kl.get()}) {
    f->range[0][0] = 0;
    f->range[0][1] = x_max;
    f->flg_extend = 1;
  }
  f_val->range[1][0] = 0;
  f_val->range[1][1] = 100;
  std::snprintf(f_val->yformat, sizeof(f_val->yformat), "%s", "%.0f");
  const auto rgb = renderer.render_figures({f_ret.get(), f_val.get(), f_ent.get(), f_kl.get()}, 2);
  return encode_png(rgb, renderer.width(), renderer.height());
}

}  // namespace codex::mujoco
