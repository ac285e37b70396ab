// The Minigrid grid engine: encoding tables, view window, rotation and occlusion on hand-built
// grids (expected views derived by hand from Minigrid's process_vis), and the fast view against
// a literal transcription of Minigrid's slice / rotate_left / process_vis / encode pipeline.
#include "neuromod/envs/minigrid/grid.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"

namespace neuromod::minigrid {
namespace {
namespace grid_test {

using View = std::array<uint8_t, kViewEncodingSize>;

std::array<uint8_t, 3> At(const View& v, int x, int y) {
  const size_t k = static_cast<size_t>((x * kViewSize + y) * 3);
  return {v[k], v[k + 1], v[k + 2]};
}

constexpr std::array<uint8_t, 3> kUnseen = {0, 0, 0};
constexpr std::array<uint8_t, 3> kEmptyEnc = {1, 0, 0};
constexpr std::array<uint8_t, 3> kWallEnc = {2, 5, 0};
constexpr std::array<uint8_t, 3> kLavaEnc = {9, 0, 0};
constexpr std::array<uint8_t, 3> kGoalEnc = {8, 1, 0};

Grid Room9() {
  Grid g(9, 9);
  g.WallRect(0, 0, 9, 9);
  g.Set(7, 7, Cell::Goal());
  return g;
}

View ViewOf(const Grid& g, int x, int y, int dir) {
  View v{};
  g.EncodeAgentView(x, y, dir, v);
  return v;
}

TEST(MinigridGrid, EncodingTables) {
  EXPECT_EQ(Cell::Wall().Encode(), kWallEnc);
  EXPECT_EQ(Cell::Lava().Encode(), kLavaEnc);
  EXPECT_EQ(Cell::Goal().Encode(), kGoalEnc);
  EXPECT_EQ(Cell::Empty().Encode(), kEmptyEnc);
  EXPECT_EQ(Cell::Door(Color::kYellow, DoorState::kLocked).Encode(),
            (std::array<uint8_t, 3>{4, 4, 2}));
  EXPECT_EQ(static_cast<int>(ObjectType::kAgent), 10);
  EXPECT_EQ(ObjectName(ObjectType::kLava), "lava");
  EXPECT_EQ(ObjectName(ObjectType::kUnseen), "unseen");
  EXPECT_EQ(ColorName(Color::kGrey), "grey");
  EXPECT_EQ(ColorName(Color::kPurple), "purple");
  EXPECT_EQ(StateName(DoorState::kClosed), "closed");
  // Transparency and passability.
  EXPECT_FALSE(Cell::Wall().SeeBehind());
  EXPECT_TRUE(Cell::Lava().SeeBehind());
  EXPECT_TRUE(Cell::Goal().SeeBehind());
  EXPECT_TRUE(Cell::Door(Color::kRed, DoorState::kOpen).SeeBehind());
  EXPECT_FALSE(Cell::Door(Color::kRed, DoorState::kClosed).SeeBehind());
  EXPECT_FALSE(Cell::Wall().CanEnter());
  EXPECT_TRUE(Cell::Lava().CanEnter());
  EXPECT_TRUE(Cell::Goal().CanEnter());
  EXPECT_TRUE(Cell::Empty().CanEnter());
}

TEST(MinigridGrid, DirToVecAndViewExtents) {
  EXPECT_EQ(kDirToVec[0], (std::array<int, 2>{1, 0}));
  EXPECT_EQ(kDirToVec[1], (std::array<int, 2>{0, 1}));
  EXPECT_EQ(kDirToVec[2], (std::array<int, 2>{-1, 0}));
  EXPECT_EQ(kDirToVec[3], (std::array<int, 2>{0, -1}));
  const ViewExtents e0 = GetViewExtents(4, 5, 0);
  EXPECT_EQ(e0.top_x, 4);
  EXPECT_EQ(e0.top_y, 2);
  const ViewExtents e1 = GetViewExtents(4, 5, 1);
  EXPECT_EQ(e1.top_x, 1);
  EXPECT_EQ(e1.top_y, 5);
  const ViewExtents e2 = GetViewExtents(4, 5, 2);
  EXPECT_EQ(e2.top_x, -2);
  EXPECT_EQ(e2.top_y, 2);
  const ViewExtents e3 = GetViewExtents(4, 5, 3);
  EXPECT_EQ(e3.top_x, 1);
  EXPECT_EQ(e3.top_y, -1);
  EXPECT_THROW(GetViewExtents(0, 0, 4), RuntimeFailure);
}

TEST(MinigridGrid, SetOutsideThrowsAndOutsideReadsAsWall) {
  Grid g(5, 4);
  EXPECT_THROW(g.Set(5, 0, Cell::Goal()), RuntimeFailure);
  EXPECT_THROW(g.Set(0, -1, Cell::Goal()), RuntimeFailure);
  EXPECT_EQ(g.GetOrWall(-1, 2), Cell::Wall());
  EXPECT_EQ(g.GetOrWall(2, 4), Cell::Wall());
  EXPECT_EQ(g.GetOrWall(2, 3), Cell::Empty());
}

// process_vis on 7×7 masks, agent at (3, 6); rows are bit masks (bit i = column i).
std::array<uint32_t, 7> Vis(const std::array<uint32_t, 7>& open) {
  std::array<uint32_t, 7> visible{};
  ProcessVis(open, 7, 3, 6, visible);
  return visible;
}

TEST(MinigridProcessVis, AllTransparentSeesEverything) {
  const auto v = Vis({0x7F, 0x7F, 0x7F, 0x7F, 0x7F, 0x7F, 0x7F});
  for (uint32_t row : v) EXPECT_EQ(row, 0x7FU);
}

TEST(MinigridProcessVis, SingleWallAheadHidesNothing) {
  // Row 5, column 3 opaque: its neighbours' diagonal spreads still reach every cell behind it.
  const auto v = Vis({0x7F, 0x7F, 0x7F, 0x7F, 0x7F, 0x77, 0x7F});
  for (uint32_t row : v) EXPECT_EQ(row, 0x7FU);
}

TEST(MinigridProcessVis, FullWallRowHidesEverythingBehind) {
  const auto v = Vis({0x7F, 0x7F, 0x7F, 0x7F, 0x7F, 0x00, 0x7F});
  EXPECT_EQ(v[6], 0x7FU);
  EXPECT_EQ(v[5], 0x7FU);  // the wall itself is seen
  for (int j = 0; j < 5; ++j) EXPECT_EQ(v[static_cast<size_t>(j)], 0U) << "row " << j;
}

TEST(MinigridProcessVis, GapAtTheFarLeftRevealsTheWholeArea) {
  // Row 5 opaque except column 0: from (0,5) the spread enters row 4 at columns 0-1 and then
  // runs right across every transparent row.
  const auto v = Vis({0x7F, 0x7F, 0x7F, 0x7F, 0x7F, 0x01, 0x7F});
  for (uint32_t row : v) EXPECT_EQ(row, 0x7FU);
}

TEST(MinigridProcessVis, WallColumnHidesItsFarSide) {
  // Column 2 opaque in every row: columns 0 and 1 are never reached.
  const auto v = Vis({0x7B, 0x7B, 0x7B, 0x7B, 0x7B, 0x7B, 0x7B});
  for (uint32_t row : v) EXPECT_EQ(row, 0x7CU);
}

TEST(MinigridProcessVis, ClosedBoxAroundAgent) {
  // Agent row: columns 2 and 4 opaque; row 5: columns 2-4 opaque. Visible: row 6 columns 2-4,
  // row 5 columns 2-4 (from the agent cell), nothing further.
  const auto v = Vis({0x7F, 0x7F, 0x7F, 0x7F, 0x7F, 0x63, 0x6B});
  EXPECT_EQ(v[6], 0x1CU);
  EXPECT_EQ(v[5], 0x1CU);
  for (int j = 0; j < 5; ++j) EXPECT_EQ(v[static_cast<size_t>(j)], 0U) << "row " << j;
}

TEST(MinigridView, EmptyRoomFacingRightFromTheStart) {
  // Agent (1,1) facing +x: view (vx, vy) = world (7 - vy, vx - 2). Columns 0-1 are outside the
  // grid (walls), column 2 is the top wall row y = 0; the wall column hides columns 0-1.
  const View v = ViewOf(Room9(), 1, 1, 0);
  for (int vy = 0; vy < 7; ++vy) {
    EXPECT_EQ(At(v, 0, vy), kUnseen) << vy;
    EXPECT_EQ(At(v, 1, vy), kUnseen) << vy;
    EXPECT_EQ(At(v, 2, vy), kWallEnc) << vy;
    for (int vx = 3; vx < 7; ++vx) EXPECT_EQ(At(v, vx, vy), kEmptyEnc) << vx << "," << vy;
  }
}

TEST(MinigridView, EmptyRoomFacingDownFromTheStart) {
  // Agent (1,1) facing +y: view (vx, vy) = world (4 - vx, 7 - vy). Column 4 is the left wall
  // x = 0; columns 5-6 lie outside and are hidden behind it.
  const View v = ViewOf(Room9(), 1, 1, 1);
  for (int vy = 0; vy < 7; ++vy) {
    for (int vx = 0; vx < 4; ++vx) EXPECT_EQ(At(v, vx, vy), kEmptyEnc) << vx << "," << vy;
    EXPECT_EQ(At(v, 4, vy), kWallEnc) << vy;
    EXPECT_EQ(At(v, 5, vy), kUnseen) << vy;
    EXPECT_EQ(At(v, 6, vy), kUnseen) << vy;
  }
}

TEST(MinigridView, FullWallColumnHidesTheRoomBehind) {
  Grid g = Room9();
  for (int y = 1; y < 8; ++y) g.Set(4, y, Cell::Wall());
  const View v = ViewOf(g, 1, 1, 0);
  for (int vx = 0; vx < 7; ++vx) {
    for (int vy = 0; vy < 7; ++vy) {
      std::array<uint8_t, 3> want = kEmptyEnc;
      if (vx < 2 || vy < 3)
        want = kUnseen;
      else if (vx == 2 || vy == 3)
        want = kWallEnc;  // top wall row; the column x = 4
      EXPECT_EQ(At(v, vx, vy), want) << vx << "," << vy;
    }
  }
  // A gap at (4, 3) (view (5, 3)) lets the view spread into the room behind.
  g.Set(4, 3, Cell::Empty());
  const View w = ViewOf(g, 1, 1, 0);
  for (int vx = 0; vx < 7; ++vx) {
    for (int vy = 0; vy < 7; ++vy) {
      std::array<uint8_t, 3> want = kEmptyEnc;
      if (vx < 2)
        want = kUnseen;
      else if (vx == 2 || (vy == 3 && vx != 5))
        want = kWallEnc;
      EXPECT_EQ(At(w, vx, vy), want) << vx << "," << vy;
    }
  }
}

TEST(MinigridView, LavaIsTransparentAndGoalIsEncoded) {
  Grid g = Room9();
  for (int y = 1; y < 8; ++y) g.Set(4, y, Cell::Lava());
  const View v = ViewOf(g, 1, 1, 0);
  for (int vx = 0; vx < 7; ++vx) {
    for (int vy = 0; vy < 7; ++vy) {
      std::array<uint8_t, 3> want = kEmptyEnc;
      if (vx < 2)
        want = kUnseen;
      else if (vx == 2)
        want = kWallEnc;
      else if (vy == 3)
        want = kLavaEnc;
      EXPECT_EQ(At(v, vx, vy), want) << vx << "," << vy;
    }
  }
  // Agent (7, 6) facing down: the goal (7, 7) is right ahead, view (3, 5).
  const View d = ViewOf(Room9(), 7, 6, 1);
  EXPECT_EQ(At(d, 3, 5), kGoalEnc);
  EXPECT_EQ(At(d, 3, 4), kWallEnc);  // bottom wall y = 8
  EXPECT_EQ(At(d, 3, 6), kEmptyEnc);
}

TEST(MinigridView, AgentCellIsAlwaysEmpty) {
  Grid g = Room9();
  g.Set(3, 3, Cell::Lava());
  const View v = ViewOf(g, 3, 3, 2);
  EXPECT_EQ(At(v, 3, 6), kEmptyEnc);
  EXPECT_EQ(g.Get(3, 3), Cell::Lava());
}

TEST(MinigridView, EncodeWholeGridIsXMajor) {
  Grid g(3, 2);
  g.Set(2, 0, Cell::Goal());
  g.Set(0, 1, Cell::Lava());
  std::vector<uint8_t> out(3 * 2 * 3);
  g.Encode(out);
  // index (x * height + y) * 3 + c
  EXPECT_EQ(out[(2 * 2 + 0) * 3], 8);
  EXPECT_EQ(out[(0 * 2 + 1) * 3], 9);
  EXPECT_EQ(out[(1 * 2 + 1) * 3], 1);
}

TEST(MinigridGrid, StringsRoundTrip) {
  Grid g = Room9();
  g.Set(2, 3, Cell::Lava());
  const auto rows = g.ToStrings();
  EXPECT_EQ(rows[0], "#########");
  EXPECT_EQ(rows[3], "#.L.....#");
  EXPECT_EQ(rows[7], "#......G#");
  EXPECT_TRUE(Grid::FromStrings(rows) == g);
  EXPECT_THROW(Grid::FromStrings({"##", "#"}), RuntimeFailure);
  EXPECT_THROW(Grid::FromStrings({"#x"}), RuntimeFailure);
}

// ---- Literal transcription of Minigrid's pipeline, the reference for the fast path. ----

struct SmallGrid {  // Minigrid's Grid(7, 7): a cell object per position, or None
  static constexpr int w = 7;
  static constexpr int h = 7;
  std::array<Cell, 49> c{};
  std::array<uint8_t, 49> present{};  // 0: None
  Cell& at(int x, int y) { return c[static_cast<size_t>(y * w + x)]; }
  uint8_t& has(int x, int y) { return present[static_cast<size_t>(y * w + x)]; }
};

View LiteralView(const Grid& grid, int ax, int ay, int dir) {
  const ViewExtents e = GetViewExtents(ax, ay, dir);
  SmallGrid s;
  for (int j = 0; j < 7; ++j) {
    for (int i = 0; i < 7; ++i) {
      const int x = e.top_x + i;
      const int y = e.top_y + j;
      if (x >= 0 && x < grid.width() && y >= 0 && y < grid.height()) {
        s.at(i, j) = grid.Get(x, y);
        s.has(i, j) = !grid.Get(x, y).is_empty();
      } else {
        s.at(i, j) = Cell::Wall();
        s.has(i, j) = true;
      }
    }
  }
  for (int r = 0; r < dir + 1; ++r) {  // rotate_left
    SmallGrid n;
    for (int i = 0; i < s.w; ++i) {
      for (int j = 0; j < s.h; ++j) {
        n.at(j, n.h - 1 - i) = s.at(i, j);
        n.has(j, n.h - 1 - i) = s.has(i, j);
      }
    }
    s = n;
  }
  bool mask[7][7] = {};
  mask[3][6] = true;
  auto opaque = [&](int i, int j) { return s.has(i, j) && !s.at(i, j).SeeBehind(); };
  for (int j = 6; j >= 0; --j) {
    for (int i = 0; i < 6; ++i) {
      if (!mask[i][j] || opaque(i, j)) continue;
      mask[i + 1][j] = true;
      if (j > 0) {
        mask[i + 1][j - 1] = true;
        mask[i][j - 1] = true;
      }
    }
    for (int i = 6; i >= 1; --i) {
      if (!mask[i][j] || opaque(i, j)) continue;
      mask[i - 1][j] = true;
      if (j > 0) {
        mask[i - 1][j - 1] = true;
        mask[i][j - 1] = true;
      }
    }
  }
  s.has(3, 6) = false;
  View out{};
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      if (!mask[i][j]) continue;
      const auto enc = s.has(i, j) ? s.at(i, j).Encode() : kEmptyEnc;
      for (int ch = 0; ch < 3; ++ch) out[static_cast<size_t>((i * 7 + j) * 3 + ch)] = enc[ch];
    }
  }
  return out;
}

TEST(MinigridView, FastViewEqualsLiteralPipelineOnRandomGrids) {
  Rng rng(2024);
  const Cell palette[] = {Cell::Empty(),
                          Cell::Empty(),
                          Cell::Empty(),
                          Cell::Wall(),
                          Cell::Lava(),
                          Cell::Goal(),
                          Cell::Door(Color::kBlue, DoorState::kOpen),
                          Cell::Door(Color::kPurple, DoorState::kClosed)};
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 3 + static_cast<int>(rng.Below(10));
    const int h = 3 + static_cast<int>(rng.Below(10));
    Grid g(w, h);
    for (int x = 0; x < w; ++x) {
      for (int y = 0; y < h; ++y) g.Set(x, y, palette[rng.Below(std::size(palette))]);
    }
    for (int x = 0; x < w; ++x) {
      for (int y = 0; y < h; ++y) {
        for (int dir = 0; dir < 4; ++dir) {
          ASSERT_EQ(ViewOf(g, x, y, dir), LiteralView(g, x, y, dir))
              << "trial " << trial << " agent (" << x << "," << y << ") dir " << dir;
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 1000);
}

}  // namespace grid_test
}  // namespace
}  // namespace neuromod::minigrid
