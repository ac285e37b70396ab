#include "neuromod/envs/minigrid/grid.h"

#include <algorithm>
#include <cstring>

#include "neuromod/core/error.h"

namespace neuromod::minigrid {

std::string_view ObjectName(ObjectType type) {
  static constexpr std::string_view kNames[kNumObjectTypes] = {
      "unseen", "empty", "wall", "floor", "door", "key", "ball", "box", "goal", "lava", "agent"};
  const auto i = static_cast<size_t>(type);
  return i < std::size(kNames) ? kNames[i] : "?";
}

std::string_view ColorName(Color color) {
  static constexpr std::string_view kNames[kNumColors] = {"red",    "green",  "blue",
                                                          "purple", "yellow", "grey"};
  const auto i = static_cast<size_t>(color);
  return i < std::size(kNames) ? kNames[i] : "?";
}

std::string_view StateName(DoorState state) {
  static constexpr std::string_view kNames[3] = {"open", "closed", "locked"};
  const auto i = static_cast<size_t>(state);
  return i < std::size(kNames) ? kNames[i] : "?";
}

ViewExtents GetViewExtents(int agent_x, int agent_y, int dir) {
  constexpr int kHalf = kViewSize / 2;
  switch (dir) {
    case 0:
      return {agent_x, agent_y - kHalf};
    case 1:
      return {agent_x - kHalf, agent_y};
    case 2:
      return {agent_x - kViewSize + 1, agent_y - kHalf};
    case 3:
      return {agent_x - kHalf, agent_y - kViewSize + 1};
    default:
      NEUROMOD_CHECK(false, "invalid direction ", dir);
  }
  return {};
}

namespace {

// process_vis for a compile-time width (the loops unroll); rows as in ProcessVis.
template <int kWidth>
void ProcessVisRows(const uint32_t* see_behind, int height, int agent_x, int agent_y,
                    uint32_t* visible) {
  for (int j = 0; j < height; ++j) visible[j] = 0;
  visible[agent_y] = 1U << agent_x;
  for (int j = height - 1; j >= 0; --j) {
    uint32_t mask = visible[j];
    const uint32_t open = see_behind[j];
    uint32_t above = 0;  // cells of row j - 1 made visible from row j
    // Left to right: a visible transparent cell reveals its right, upper-right and upper cells.
    for (int i = 0; i < kWidth - 1; ++i) {
      if ((mask & open) >> i & 1U) {
        mask |= 1U << (i + 1);
        above |= 3U << i;
      }
    }
    // Right to left, with the mask left by the first pass.
    for (int i = kWidth - 1; i >= 1; --i) {
      if ((mask & open) >> i & 1U) {
        mask |= 1U << (i - 1);
        above |= 3U << (i - 1);
      }
    }
    visible[j] = mask;
    if (j > 0) visible[j - 1] |= above;
  }
}

template <int kWidth>
void ProcessVisDispatch(int width, const uint32_t* see_behind, int height, int agent_x, int agent_y,
                        uint32_t* visible) {
  if constexpr (kWidth > 32) {
    NEUROMOD_CHECK(false, "process_vis width ", width, " > 32");
  } else if (width == kWidth) {
    ProcessVisRows<kWidth>(see_behind, height, agent_x, agent_y, visible);
  } else {
    ProcessVisDispatch<kWidth + 1>(width, see_behind, height, agent_x, agent_y, visible);
  }
}

}  // namespace

void ProcessVis(std::span<const uint32_t> see_behind, int width, int agent_x, int agent_y,
                std::span<uint32_t> visible) {
  const int height = static_cast<int>(see_behind.size());
  NEUROMOD_CHECK(width >= 1 && width <= 32 && visible.size() == see_behind.size() && agent_x >= 0 &&
                     agent_x < width && agent_y >= 0 && agent_y < height,
                 "process_vis: bad arguments");
  ProcessVisDispatch<1>(width, see_behind.data(), height, agent_x, agent_y, visible.data());
}

Grid::Grid(int width, int height) : width_(width), height_(height), stride_(width + 2 * kPad) {
  NEUROMOD_CHECK(width >= 1 && height >= 1, "grid size ", width, "x", height);
  cells_.assign(static_cast<size_t>(stride_) * static_cast<size_t>(height + 2 * kPad),
                Cell::Wall());
  Fill(Cell::Empty());
  for (int dir = 0; dir < 4; ++dir) {
    const auto [fx, fy] = kDirToVec[static_cast<size_t>(dir)];
    const auto [rx, ry] = kDirToVec[static_cast<size_t>((dir + 1) % 4)];
    for (int vx = 0; vx < kViewSize; ++vx) {
      for (int vy = 0; vy < kViewSize; ++vy) {
        // View (vx, vy) is `kViewSize-1-vy` cells ahead of the agent and `vx-3` to its right
        // (Minigrid's get_view_coords, inverted).
        const int ahead = kViewSize - 1 - vy;
        const int right = vx - kViewSize / 2;
        const int dx = fx * ahead + rx * right;
        const int dy = fy * ahead + ry * right;
        view_offsets_[static_cast<size_t>(dir)][static_cast<size_t>(vx * kViewSize + vy)] =
            dy * stride_ + dx;
      }
    }
  }
}

void Grid::Set(int x, int y, Cell cell) {
  NEUROMOD_CHECK(InBounds(x, y), "cell (", x, ", ", y, ") is outside the ", width_, "x", height_,
                 " grid");
  cells_[static_cast<size_t>(Index(x, y))] = cell;
}

Cell Grid::GetOrWall(int x, int y) const { return InBounds(x, y) ? Get(x, y) : Cell::Wall(); }

void Grid::Fill(Cell cell) {
  for (int y = 0; y < height_; ++y) {
    std::fill_n(cells_.begin() + Index(0, y), width_, cell);
  }
}

void Grid::WallRect(int x, int y, int w, int h, Color color) {
  for (int i = 0; i < w; ++i) {
    Set(x + i, y, Cell::Wall(color));
    Set(x + i, y + h - 1, Cell::Wall(color));
  }
  for (int j = 0; j < h; ++j) {
    Set(x, y + j, Cell::Wall(color));
    Set(x + w - 1, y + j, Cell::Wall(color));
  }
}

void Grid::Encode(std::span<uint8_t> out) const {
  NEUROMOD_CHECK(out.size() == static_cast<size_t>(width_ * height_ * 3));
  size_t k = 0;
  for (int x = 0; x < width_; ++x) {
    for (int y = 0; y < height_; ++y) {
      const auto e = Get(x, y).Encode();
      out[k++] = e[0];
      out[k++] = e[1];
      out[k++] = e[2];
    }
  }
}

void Grid::GatherView(int agent_x, int agent_y, int dir, const Cell** cells,
                      std::array<uint32_t, kViewSize>& visible) const {
  const Cell* origin = cells_.data() + Index(agent_x, agent_y);
  const auto& offsets = view_offsets_[static_cast<size_t>(dir & 3)];
  std::array<uint32_t, kViewSize> see_behind{};
  for (int vx = 0; vx < kViewSize; ++vx) {
    for (int vy = 0; vy < kViewSize; ++vy) {
      const Cell* c = origin + offsets[static_cast<size_t>(vx * kViewSize + vy)];
      cells[vx * kViewSize + vy] = c;
      see_behind[static_cast<size_t>(vy)] |= static_cast<uint32_t>(c->SeeBehind()) << vx;
    }
  }
  ProcessVisRows<kViewSize>(see_behind.data(), kViewSize, kViewSize / 2, kViewSize - 1,
                            visible.data());
}

std::array<uint32_t, kViewSize> Grid::AgentViewMask(int agent_x, int agent_y, int dir) const {
  NEUROMOD_CHECK(InBounds(agent_x, agent_y) && dir >= 0 && dir < 4);
  const Cell* cells[kViewCells];
  std::array<uint32_t, kViewSize> visible{};
  GatherView(agent_x, agent_y, dir, cells, visible);
  return visible;
}

void Grid::EncodeAgentView(int agent_x, int agent_y, int dir, std::span<uint8_t> out) const {
  NEUROMOD_CHECK(out.size() == static_cast<size_t>(kViewEncodingSize));
  NEUROMOD_CHECK(InBounds(agent_x, agent_y) && dir >= 0 && dir < 4, "agent (", agent_x, ", ",
                 agent_y, ") dir ", dir);
  const Cell* cells[kViewCells];
  std::array<uint32_t, kViewSize> visible{};
  GatherView(agent_x, agent_y, dir, cells, visible);
  uint8_t* o = out.data();
  for (int vx = 0; vx < kViewSize; ++vx) {
    for (int vy = 0; vy < kViewSize; ++vy, o += 3) {
      if (visible[static_cast<size_t>(vy)] >> vx & 1U) {
        std::memcpy(o, cells[vx * kViewSize + vy], 3);
      } else {
        o[0] = o[1] = o[2] = 0;
      }
    }
  }
  // The agent's own cell shows what it carries (nothing here): empty.
  uint8_t* agent = out.data() + ((kViewSize / 2) * kViewSize + (kViewSize - 1)) * 3;
  agent[0] = static_cast<uint8_t>(ObjectType::kEmpty);
  agent[1] = 0;
  agent[2] = 0;
}

std::vector<std::string> Grid::ToStrings() const {
  std::vector<std::string> rows(static_cast<size_t>(height_), std::string(width_, '?'));
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const Cell& c = Get(x, y);
      char ch = '?';
      if (c.is_empty())
        ch = '.';
      else if (c == Cell::Wall())
        ch = '#';
      else if (c == Cell::Lava())
        ch = 'L';
      else if (c == Cell::Goal())
        ch = 'G';
      rows[static_cast<size_t>(y)][static_cast<size_t>(x)] = ch;
    }
  }
  return rows;
}

Grid Grid::FromStrings(const std::vector<std::string>& rows) {
  if (rows.empty() || rows[0].empty()) throw RuntimeFailure("empty grid layout");
  Grid grid(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()));
  for (int y = 0; y < grid.height(); ++y) {
    const std::string& row = rows[static_cast<size_t>(y)];
    if (row.size() != rows[0].size()) {
      throw RuntimeFailure(internal::Concat("grid layout row ", y, " has ", row.size(),
                                            " cells; expected ", rows[0].size()));
    }
    for (int x = 0; x < grid.width(); ++x) {
      Cell c;
      switch (row[static_cast<size_t>(x)]) {
        case '.':
          c = Cell::Empty();
          break;
        case '#':
          c = Cell::Wall();
          break;
        case 'L':
          c = Cell::Lava();
          break;
        case 'G':
          c = Cell::Goal();
          break;
        default:
          throw RuntimeFailure(internal::Concat("grid layout: unknown cell '",
                                                row[static_cast<size_t>(x)], "' at (", x, ", ", y,
                                                "); expected one of # L G ."));
      }
      grid.Set(x, y, c);
    }
  }
  return grid;
}

bool Grid::operator==(const Grid& other) const {
  return width_ == other.width_ && height_ == other.height_ && cells_ == other.cells_;
}

}  // namespace neuromod::minigrid
