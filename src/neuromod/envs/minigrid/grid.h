// A small Minigrid-compatible grid-world engine: cells, the (object, colour, state) encoding and
// the agent's egocentric, occluded 7×7 view.
//
// Follows Farama Minigrid (Farama-Foundation/Minigrid 9092872, v3.1.0: core/constants.py,
// core/grid.py, minigrid_env.py), as summarised in docs/reference/minigrid.md §1.3–1.4; the
// thesis uses Minigrid's default 7×7×3 grid encoding as the observation of every MG10 task
// (§5.5.2, §5.9.4).
//   - A cell holds an object type, a colour and a state; an empty cell is Minigrid's `None` and is
//     stored as (empty=1, 0, 0), which is exactly how Minigrid encodes a visible empty cell, so a
//     cell's three bytes are its encoding.
//   - Directions: 0 = +x (right), 1 = +y (down), 2 = -x (left), 3 = -y (up) (DIR_TO_VEC).
//   - The view: Minigrid slices the 7×7 window given by `get_view_exts` (cells outside the grid
//     become grey walls), rotates it left dir+1 times so that the agent sits at view (3, 6) facing
//     row 0, runs `process_vis` (occlusion: opaque cells are seen but hide what lies behind),
//     clears the agent's own cell to empty and encodes the visible cells; hidden cells are
//     (0, 0, 0). The result is an array indexed [x][y][channel], flattened in C order:
//     index = (x * 7 + y) * 3 + c, x = column of the view (left to right), y = row (0 = farthest,
//     6 = the agent's row).
// Implementation: the grid is stored with a border of grey walls as wide as the view, so a
// view never leaves the storage, and the 49 view-to-world offsets of each direction are
// precomputed; the rotation is then a table lookup and the occlusion works on one bit mask per
// row. Nothing is allocated after construction.
#ifndef NEUROMOD_ENVS_MINIGRID_GRID_H_
#define NEUROMOD_ENVS_MINIGRID_GRID_H_

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace neuromod::minigrid {

// OBJECT_TO_IDX.
enum class ObjectType : uint8_t {
  kUnseen = 0,
  kEmpty = 1,
  kWall = 2,
  kFloor = 3,
  kDoor = 4,
  kKey = 5,
  kBall = 6,
  kBox = 7,
  kGoal = 8,
  kLava = 9,
  kAgent = 10,
};
inline constexpr int kNumObjectTypes = 11;

// COLOR_TO_IDX.
enum class Color : uint8_t { kRed = 0, kGreen = 1, kBlue = 2, kPurple = 3, kYellow = 4, kGrey = 5 };
inline constexpr int kNumColors = 6;

// STATE_TO_IDX (only doors use a non-zero state).
enum class DoorState : uint8_t { kOpen = 0, kClosed = 1, kLocked = 2 };

// Minigrid's names ("wall", "grey", "open", ...); "?" for an out-of-range index.
std::string_view ObjectName(ObjectType type);
std::string_view ColorName(Color color);
std::string_view StateName(DoorState state);

// DIR_TO_VEC[d] = (dx, dy).
inline constexpr std::array<std::array<int, 2>, 4> kDirToVec = {{{1, 0}, {0, 1}, {-1, 0}, {0, -1}}};

inline constexpr int kViewSize = 7;
inline constexpr int kViewCells = kViewSize * kViewSize;
inline constexpr int kViewEncodingSize = kViewCells * 3;  // 147

// One grid cell; its bytes are Minigrid's encoding of the cell.
struct Cell {
  ObjectType type = ObjectType::kEmpty;
  Color color = Color::kRed;
  uint8_t state = 0;

  static constexpr Cell Empty() { return {}; }
  static constexpr Cell Wall(Color c = Color::kGrey) { return {ObjectType::kWall, c, 0}; }
  static constexpr Cell Lava() { return {ObjectType::kLava, Color::kRed, 0}; }
  static constexpr Cell Goal() { return {ObjectType::kGoal, Color::kGreen, 0}; }
  static constexpr Cell Door(Color c, DoorState s) {
    return {ObjectType::kDoor, c, static_cast<uint8_t>(s)};
  }

  constexpr bool is_empty() const { return type == ObjectType::kEmpty; }
  // WorldObj.see_behind(): walls and closed/locked doors are opaque.
  constexpr bool SeeBehind() const {
    return type != ObjectType::kWall && !(type == ObjectType::kDoor && state != 0);
  }
  // None or WorldObj.can_overlap(): goal, lava, floor and open doors can be entered.
  constexpr bool CanEnter() const {
    return type == ObjectType::kEmpty || type == ObjectType::kGoal || type == ObjectType::kLava ||
           type == ObjectType::kFloor || (type == ObjectType::kDoor && state == 0);
  }
  constexpr std::array<uint8_t, 3> Encode() const {
    return {static_cast<uint8_t>(type), static_cast<uint8_t>(color), state};
  }
  constexpr bool operator==(const Cell&) const = default;
};
static_assert(sizeof(Cell) == 3);

// Top-left corner of the agent's view window in grid coordinates (get_view_exts).
struct ViewExtents {
  int top_x = 0;
  int top_y = 0;
};
ViewExtents GetViewExtents(int agent_x, int agent_y, int dir);

// process_vis on a width × height view, one bit per cell: bit i of rows[j] is cell (i, j).
// `see_behind[j]` holds the transparent cells of row j; `visible[j]` receives the mask.
// width <= 32.
void ProcessVis(std::span<const uint32_t> see_behind, int width, int agent_x, int agent_y,
                std::span<uint32_t> visible);

class Grid {
 public:
  Grid(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  bool InBounds(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  // (x, y) must be inside the grid, or within kViewSize - 1 of it (where it reads a grey wall).
  const Cell& Get(int x, int y) const { return cells_[Index(x, y)]; }
  // Throws RuntimeFailure outside the grid.
  void Set(int x, int y, Cell cell);
  // Grid.get for any coordinates, with Grid.slice's rule: outside the grid is a grey wall.
  Cell GetOrWall(int x, int y) const;
  void Fill(Cell cell);
  // Grid.wall_rect: the border of the rectangle (x, y, w, h).
  void WallRect(int x, int y, int w, int h, Color color = Color::kGrey);

  // Grid.encode() without a mask: [x][y][c], width * height * 3 bytes.
  void Encode(std::span<uint8_t> out) const;
  // The agent's 7×7×3 observation image (gen_obs()["image"]), into 147 bytes.
  void EncodeAgentView(int agent_x, int agent_y, int dir, std::span<uint8_t> out) const;
  // The agent's visibility mask in view coordinates (bit x of row y), as EncodeAgentView uses.
  std::array<uint32_t, kViewSize> AgentViewMask(int agent_x, int agent_y, int dir) const;

  // One string per row y, one character per column x: '#' grey wall, 'L' lava, 'G' goal,
  // '.' empty; any other cell is written as '?'.
  std::vector<std::string> ToStrings() const;
  // Inverse of ToStrings; throws RuntimeFailure on a ragged layout or an unknown character.
  static Grid FromStrings(const std::vector<std::string>& rows);

  bool operator==(const Grid& other) const;

 private:
  static constexpr int kPad = kViewSize - 1;
  int Index(int x, int y) const { return (y + kPad) * stride_ + (x + kPad); }
  // View cells (view order vx * 7 + vy) for an agent at (x, y) facing dir.
  void GatherView(int agent_x, int agent_y, int dir, const Cell** cells,
                  std::array<uint32_t, kViewSize>& visible) const;

  int width_;
  int height_;
  int stride_;
  std::vector<Cell> cells_;  // (height + 2 pad) rows of (width + 2 pad) cells
  // view_offsets_[dir][vx * 7 + vy]: storage offset of that view cell relative to the agent.
  std::array<std::array<int32_t, kViewCells>, 4> view_offsets_{};
};

}  // namespace neuromod::minigrid

#endif  // NEUROMOD_ENVS_MINIGRID_GRID_H_
