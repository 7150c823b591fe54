#include "world_model/room_segmentation.h"

#include "world_model/room_layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "common/errors.h"
#include "eval/room_eval.h"

namespace trolleybot::world_model {
namespace {

/// A free `w` x `h` m grid at 5 cm, walled all round, with extra occupied
/// rectangles (lower-left, upper-right in metres).
OccupancyGrid2D walledGrid(double w, double h, const std::vector<std::pair<Vec2, Vec2>>& occupied) {
  OccupancyGrid2D g;
  g.resolution = 0.05;
  g.width = static_cast<int>(std::lround(w / g.resolution));
  g.height = static_cast<int>(std::lround(h / g.resolution));
  g.cells.assign(static_cast<size_t>(g.width) * g.height, Cell::kFree);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const Vec2 c = g.center(x, y);
      bool occ = x < 2 || y < 2 || x >= g.width - 2 || y >= g.height - 2;
      for (const auto& [lo, hi] : occupied)
        occ |= c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y();
      if (occ) g.cells[static_cast<size_t>(y) * g.width + x] = Cell::kOccupied;
    }
  return g;
}

int labelAt(const RoomSegmentation& s, const OccupancyGrid2D& g, const Vec2& p) {
  int x, y;
  EXPECT_TRUE(g.cellOf(p, &x, &y));
  return s.label[static_cast<size_t>(y) * g.width + x];
}

TEST(RoomSegmentation, TwoRoomsJoinedByADoorAreTwoRooms) {
  // 12 x 6 m, a wall at x = 6 with a 1 m door.
  const OccupancyGrid2D g = walledGrid(12, 6, {{{5.95, 0}, {6.05, 2.5}}, {{5.95, 3.5}, {6.05, 6}}});
  const RoomSegmentation s = segmentRooms(g);
  EXPECT_EQ(s.rooms, 2);
  const int left = labelAt(s, g, {3, 3}), right = labelAt(s, g, {9, 3});
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  EXPECT_NE(left, right);
  // Every free cell is labelled, every occupied one is not; the boundary is
  // at the door (every cell more than 1 m from it takes its room.s label).
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      EXPECT_EQ(s.label[i] > 0, g.cells[i] == Cell::kFree);
      const double cx = g.center(x, y).x();
      if (g.cells[i] != Cell::kFree) continue;
      if (cx < 5.0) {
        EXPECT_EQ(s.label[i], left);
      }
      if (cx > 7.0) {
        EXPECT_EQ(s.label[i], right);
      }
    }
}

// Segmenting at twice the cell size gives the same rooms; every free cell
// of the fine grid is labelled (those along the walls through their free
// neighbours), each side of the door with its own room.
TEST(RoomSegmentation, ACoarserGridGivesTheSameRoomsOnEveryFreeCell) {
  const OccupancyGrid2D g = walledGrid(12, 6, {{{5.95, 0}, {6.05, 2.5}}, {{5.95, 3.5}, {6.05, 6}}});
  const RoomSegmentation fine = segmentRooms(g), coarse = segmentRoomsCoarse(g, 2);
  ASSERT_EQ(coarse.rooms, 2);
  ASSERT_EQ(coarse.label.size(), g.cells.size());
  const int left = labelAt(coarse, g, {3, 3}), right = labelAt(coarse, g, {9, 3});
  EXPECT_NE(left, right);
  int agree = 0, free_cells = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      EXPECT_EQ(coarse.label[i] > 0, g.cells[i] == Cell::kFree);
      if (g.cells[i] != Cell::kFree) continue;
      ++free_cells;
      const double cx = g.center(x, y).x();
      if (cx < 5.0) {
        EXPECT_EQ(coarse.label[i], left);
      }
      if (cx > 7.0) {
        EXPECT_EQ(coarse.label[i], right);
      }
      agree += (fine.label[i] == labelAt(fine, g, {3, 3})) == (coarse.label[i] == left);
    }
  EXPECT_GT(agree, 0.99 * free_cells);
  // The L-shaped corridor with its three side rooms.
  const std::vector<std::pair<Vec2, Vec2>> occupied{
      {{0, 1.95}, {1.5, 2.05}}, {{2.5, 1.95}, {5.5, 2.05}}, {{6.5, 1.95}, {9.5, 2.05}}, {{10.5, 1.95}, {14, 2.05}},
      {{3.95, 2}, {4.05, 6}},   {{7.95, 2}, {8.05, 6}},     {{11.95, 2}, {14, 6}},      {{0, 5.95}, {14, 10}}};
  const OccupancyGrid2D l = walledGrid(16, 10, occupied);
  EXPECT_EQ(segmentRoomsCoarse(l, 2).rooms, 4);
  EXPECT_EQ(segmentRoomsCoarse(l, 1).label, segmentRooms(l).label);
}

TEST(RoomSegmentation, ATableInTheMiddleDoesNotSplitARoom) {
  // One 8 x 5 m room with a 2 x 1.5 m table in the middle.
  const OccupancyGrid2D g = walledGrid(8, 5, {{{3, 1.75}, {5, 3.25}}});
  const RoomSegmentation s = segmentRooms(g);
  EXPECT_EQ(s.rooms, 1);
  EXPECT_EQ(s.furniture_islands, 1);
}

// A side room below a corridor, its 1.8 m door between two jambs: the right
// jamb (2.6 m) is cut off from the side wall by a 0.3 m gap, as a walls
// layer leaves it at a corner. No larger than furniture (≤ 4 m², ≤ 3 m), it
// is a piece of wall all the same; a pillar in the room stays furniture.
TEST(RoomSegmentation, AJambCutOffFromItsWallIsStructureNotFurniture) {
  const OccupancyGrid2D g =
      walledGrid(8.5, 10, {{{0, 5.95}, {3.5, 6.05}}, {{5.3, 5.95}, {7.9, 6.05}}, {{2, 2}, {2.5, 2.5}}});
  const RoomSegmentation s = segmentRooms(g);
  EXPECT_EQ(s.furniture_islands, 1);  // the pillar
  EXPECT_EQ(s.rooms, 2);
  const int room = labelAt(s, g, {4, 3}), corridor = labelAt(s, g, {4, 8});
  EXPECT_GT(room, 0);
  EXPECT_GT(corridor, 0);
  EXPECT_NE(room, corridor);
  EXPECT_EQ(labelAt(s, g, {7, 2}), room);
  EXPECT_EQ(labelAt(s, g, {7, 9}), corridor);
  // Without the rule the jamb is furniture and the 4.7 m opening joins the
  // room to the corridor.
  RoomSegmentationOptions o;
  o.wall_piece_min_length = 0.0;
  const RoomSegmentation without = segmentRooms(g, o);
  EXPECT_EQ(without.furniture_islands, 2);
  EXPECT_EQ(labelAt(without, g, {4, 3}), labelAt(without, g, {4, 8}));
}

TEST(RoomSegmentation, AWallPieceIsLongAndThin) {
  RoomSegmentationOptions o;  // at least 1 m long, at most 0.3 m thick
  const double res = 0.05;
  EXPECT_TRUE(wallPieceShaped(52 * 2, 52, 2, res, o));     // 2.6 x 0.1 m
  EXPECT_TRUE(wallPieceShaped(20 * 4, 20, 4, res, o));     // 1.0 x 0.2 m
  EXPECT_FALSE(wallPieceShaped(10 * 10, 10, 10, res, o));  // a 0.5 m pillar: too short
  EXPECT_FALSE(wallPieceShaped(40 * 10, 40, 10, res, o));  // a 2 x 0.5 m bench: too thick
  EXPECT_FALSE(wallPieceShaped(40 * 30, 40, 30, res, o));  // a 2 x 1.5 m table
  // A thin diagonal piece: its box is square, its length the diagonal.
  EXPECT_TRUE(wallPieceShaped(30 * 3, 30, 30, res, o));
  o.wall_piece_min_length = 0.0;  // off
  EXPECT_FALSE(wallPieceShaped(52 * 2, 52, 2, res, o));
}

// Rooms 1 and 2 share a 10-cell border; room 3 touches room 2 through one
// cell (a hole in a wall layer's wall): no shared edge at 0.3 m (3 cells).
TEST(RoomSegmentation, NeighboursShareABorderNotAPoint) {
  const int w = 20, h = 10;
  std::vector<int32_t> label(w * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (x < 8)
        label[y * w + x] = 1;
      else if (x < 14)
        label[y * w + x] = 2;
      else if (x > 14)
        label[y * w + x] = 3;  // a wall at x = 14 ...
    }
  label[5 * w + 14] = 3;  // ... with a hole of one cell
  const std::vector<int> border = roomNeighbourCounts(label.data(), w, 0, 0, w - 1, h - 1, 3, 3.0);
  ASSERT_EQ(border.size(), 4u);
  EXPECT_EQ(border[1], 1);
  EXPECT_EQ(border[2], 1);
  EXPECT_EQ(border[3], 0);
  const std::vector<int> touch = roomNeighbourCounts(label.data(), w, 0, 0, w - 1, h - 1, 3, 0.0);
  EXPECT_EQ(touch[2], 2);
  EXPECT_EQ(touch[3], 1);
  // Only the box is read: without the columns of room 1 it has none.
  EXPECT_EQ(roomNeighbourCounts(label.data(), w, 8, 0, w - 1, h - 1, 3, 3.0)[2], 0);
}

TEST(RoomSegmentation, AnLShapedCorridorWithSideRooms) {
  // A 2 m corridor along the bottom (y < 2) and up the right side
  // (x > 14); three 4 x 4 m rooms above the bottom one, each with a 1 m
  // door; the rest of the block solid.
  const std::vector<std::pair<Vec2, Vec2>> occupied{
      {{0, 1.95}, {1.5, 2.05}}, {{2.5, 1.95}, {5.5, 2.05}}, {{6.5, 1.95}, {9.5, 2.05}}, {{10.5, 1.95}, {14, 2.05}},
      {{3.95, 2}, {4.05, 6}},   {{7.95, 2}, {8.05, 6}},     {{11.95, 2}, {14, 6}},      {{0, 5.95}, {14, 10}}};
  const OccupancyGrid2D g = walledGrid(16, 10, occupied);
  const RoomSegmentation s = segmentRooms(g);
  const std::set<int> rooms{labelAt(s, g, {2, 4}), labelAt(s, g, {6, 4}), labelAt(s, g, {10, 4})};
  EXPECT_EQ(rooms.size(), 3u);
  EXPECT_EQ(rooms.count(0), 0u);
  const int corridor = labelAt(s, g, {7, 1});
  EXPECT_EQ(rooms.count(corridor), 0u);
  EXPECT_EQ(labelAt(s, g, {15, 8}), corridor);  // the L is one corridor
  EXPECT_EQ(s.rooms, 4);
}

// A growing map is mostly unknown margin; the segmentation works on the box
// of the free cells and must give what the whole grid gives. Four free
// specks in the corners make the box the whole grid: same rooms inside (up
// to numbering), and the specks as four rooms of their own.
TEST(RoomSegmentation, TheBoxOfTheFreeCellsGivesTheWholeGridsRooms) {
  const std::vector<std::pair<Vec2, Vec2>> occupied{
      {{0, 1.95}, {1.5, 2.05}},  {{2.5, 1.95}, {5.5, 2.05}}, {{6.5, 1.95}, {9.5, 2.05}}, {{10.5, 1.95}, {14, 2.05}},
      {{3.95, 2}, {4.05, 6}},    {{7.95, 2}, {8.05, 6}},     {{11.95, 2}, {14, 6}},      {{0, 5.95}, {14, 10}},
      {{14.6, 7.0}, {15.2, 7.4}}};  // a cabinet in the corridor's upper end
  const OccupancyGrid2D inner = walledGrid(16, 10, occupied);
  const int pad = 60;  // 3 m of unknown all round
  OccupancyGrid2D padded;
  padded.resolution = inner.resolution;
  padded.width = inner.width + 2 * pad;
  padded.height = inner.height + 2 * pad;
  padded.cells.assign(static_cast<size_t>(padded.width) * padded.height, Cell::kUnknown);
  for (int y = 0; y < inner.height; ++y)
    for (int x = 0; x < inner.width; ++x)
      padded.cells[static_cast<size_t>(y + pad) * padded.width + x + pad] =
          inner.cells[static_cast<size_t>(y) * inner.width + x];
  OccupancyGrid2D specks = padded;
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{padded.width - 1, 0}, std::pair{0, padded.height - 1},
                             std::pair{padded.width - 1, padded.height - 1}})
    specks.cells[static_cast<size_t>(y) * padded.width + x] = Cell::kFree;
  const RoomSegmentation boxed = segmentRooms(padded), whole = segmentRooms(specks);
  EXPECT_EQ(boxed.rooms, 4);
  EXPECT_EQ(whole.rooms, boxed.rooms + 4);
  EXPECT_EQ(whole.furniture_islands, boxed.furniture_islands);
  EXPECT_EQ(boxed.furniture_islands, 1);
  std::map<int, int> to_whole;
  for (int y = pad; y < pad + inner.height; ++y)
    for (int x = pad; x < pad + inner.width; ++x) {
      const size_t i = static_cast<size_t>(y) * padded.width + x;
      ASSERT_EQ(boxed.label[i] > 0, whole.label[i] > 0);
      if (boxed.label[i] == 0) continue;
      const auto [it, fresh] = to_whole.emplace(boxed.label[i], whole.label[i]);
      ASSERT_EQ(it->second, whole.label[i]) << "cell " << x << "," << y;
    }
  EXPECT_EQ(to_whole.size(), 4u);
  for (size_t k = 1; k < boxed.corridor.size(); ++k) EXPECT_EQ(boxed.corridor[k], whole.corridor[to_whole[k]]);
}

// The layout's geometry on the two rooms: a polygon per room (its area, its
// side of the door), and wall segments on the walls that a second update
// with the same grid leaves as they are, while a wall seen longer later
// stretches its segment instead of adding one.
TEST(RoomLayout, RoomPolygonsAndWallSegmentsOfTwoRooms) {
  const OccupancyGrid2D g = walledGrid(12, 6, {{{5.95, 0}, {6.05, 2.5}}, {{5.95, 3.5}, {6.05, 6}}});
  const RoomSegmentation s = segmentRooms(g);
  ASSERT_EQ(s.rooms, 2);
  const std::vector<Polygon2> polys = roomPolygons(g, s.label, {1, 2}, 0.05);
  ASSERT_EQ(polys.size(), 2u);
  double total = 0.0;
  for (const Polygon2& p : polys) {
    ASSERT_GE(p.size(), 4u);
    EXPECT_GT(signedArea(p), 0.0) << "counter-clockwise";
    total += signedArea(p);
  }
  EXPECT_NEAR(total, 11.8 * 5.8, 2.0);
  const int left = labelAt(s, g, {3, 3});
  EXPECT_TRUE(pointInPolygon(polys[left - 1], {3, 3}));
  EXPECT_FALSE(pointInPolygon(polys[left - 1], {9, 3}));
  EXPECT_TRUE(roomPolygons(g, s.label, {7}, 0.05)[0].empty()) << "an id with no cells has no polygon";

  WallLayout walls;
  EXPECT_GT(walls.update(g), 0);
  const std::vector<WallSegment> first = walls.segments();
  for (const WallSegment& w : first) {
    EXPECT_GE(w.length(), 0.5);
    const Vec2 mid = 0.5 * (w.a + w.b);
    const double to_wall = std::min({std::abs(mid.x()), std::abs(mid.x() - 12.0), std::abs(mid.x() - 6.0),
                                     std::abs(mid.y()), std::abs(mid.y() - 6.0)});
    EXPECT_LT(to_wall, 0.2);
  }
  EXPECT_EQ(walls.update(g), 0) << "the same walls add nothing";
  ASSERT_EQ(walls.segments().size(), first.size());
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(walls.segments()[i].a, first[i].a);
  // Half of the bottom wall first, then all of it: one segment, stretched.
  OccupancyGrid2D half = g;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (g.center(x, y).x() > 5.0 || g.center(x, y).y() > 0.3)
        half.cells[static_cast<size_t>(y) * g.width + x] = Cell::kUnknown;
  WallLayout grown;
  grown.update(half);
  const size_t before = grown.segments().size();
  double longest_before = 0.0;
  for (const WallSegment& w : grown.segments()) longest_before = std::max(longest_before, w.length());
  EXPECT_LT(longest_before, 5.5);
  OccupancyGrid2D bottom = g;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (g.center(x, y).y() > 0.3) bottom.cells[static_cast<size_t>(y) * g.width + x] = Cell::kUnknown;
  grown.update(bottom);
  double longest = 0.0;
  for (const WallSegment& w : grown.segments()) longest = std::max(longest, w.length());
  EXPECT_GT(longest, 11.0) << "the bottom wall's segment covers all of it";
  EXPECT_LE(grown.segments().size(), before + 2) << "stretched, not added (the new ends may add short pieces)";
  WallLayoutOptions bad;
  bad.min_length = 0.0;
  EXPECT_THROW(WallLayout{bad}, InputError);
}

// A 3 x 2 m bay off a 2 m corridor, its mouth 1.8 m wide between two 0.6 m
// wall stubs on one line: too wide for the distance rule (a narrowing of
// 0.9 m against the bay's 1 m), a door by the wall-gap rule.
OccupancyGrid2D corridorWithABay() {
  return walledGrid(
      12, 4.1, {{{0, 2.0}, {4.5, 4.1}}, {{7.5, 2.0}, {12, 4.1}}, {{4.5, 2.0}, {5.1, 2.1}}, {{6.9, 2.0}, {7.5, 2.1}}});
}

TEST(RoomSegmentation, AGapAlongAWallsLineIsADoor) {
  const OccupancyGrid2D g = corridorWithABay();
  RoomSegmentationOptions o;
  o.max_wall_gap = 0.0;  // off
  const RoomSegmentation without = segmentRooms(g, o);
  EXPECT_EQ(without.wall_gaps, 0);
  EXPECT_EQ(labelAt(without, g, {6, 3}), labelAt(without, g, {2, 1}));  // the bay is part of the corridor
  o.max_wall_gap = 2.0;
  const RoomSegmentation with = segmentRooms(g, o);
  EXPECT_GT(with.wall_gaps, 0);
  EXPECT_EQ(with.rooms, 2);
  const int bay = labelAt(with, g, {6, 3}), corridor = labelAt(with, g, {2, 1});
  EXPECT_GT(bay, 0);
  EXPECT_GT(corridor, 0);
  EXPECT_NE(bay, corridor);
  EXPECT_EQ(labelAt(with, g, {6, 1}), corridor);  // the corridor below the mouth
  EXPECT_EQ(labelAt(with, g, {6, 2.4}), bay);     // the bay just inside it
  // Every free cell is labelled, the door line's too.
  for (size_t i = 0; i < g.cells.size(); ++i) EXPECT_EQ(with.label[i] > 0, g.cells[i] == Cell::kFree);
  // The far stub runs on along the line: max_corner_gap does not apply.
  o.max_corner_gap = 1.0;
  EXPECT_NE(labelAt(segmentRooms(g, o), g, {6, 3}), labelAt(segmentRooms(g, o), g, {2, 1}));
  // A mouth wider than max_wall_gap stays open.
  o.max_wall_gap = 1.5;
  EXPECT_EQ(labelAt(segmentRooms(g, o), g, {6, 3}), labelAt(segmentRooms(g, o), g, {2, 1}));
}

// Two halls and a 4.5 m passage in the wall between them (wider than a
// wall across the ray may close, max_corner_gap 3.5 m). The far piece's end
// is ragged — a block of stray cells beside it — so no line fits round it;
// it still runs on along the ray, and the passage is closed.
TEST(RoomSegmentation, AWallWithARaggedEndClosesAWidePassage) {
  const OccupancyGrid2D g =
      walledGrid(12, 10, {{{5.95, 0}, {6.05, 3.0}}, {{5.95, 7.5}, {6.05, 10}}, {{6.05, 7.5}, {6.3, 7.75}}});
  const RoomSegmentation s = segmentRooms(g);  // max_wall_gap 5.5 m, refit on: the defaults
  EXPECT_EQ(s.rooms, 2);
  const int left = labelAt(s, g, {3, 5}), right = labelAt(s, g, {9, 5});
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  EXPECT_NE(left, right);
  // A blob met that does not run on along the ray (a block at the end of
  // a wall across it) is a wall across: 4.5 m is too wide for that.
  const OccupancyGrid2D t =
      walledGrid(12, 10, {{{5.95, 0}, {6.05, 3.0}}, {{5.8, 7.5}, {6.2, 7.9}}, {{6.2, 7.8}, {12, 7.9}}});
  EXPECT_EQ(labelAt(segmentRooms(t), t, {3, 5}), labelAt(segmentRooms(t), t, {9, 5}));
}

// On a partial map the bay's far stub is not seen yet: the gap runs into
// unknown space and is no door.
TEST(RoomSegmentation, AGapIntoUnknownSpaceIsNoDoor) {
  OccupancyGrid2D g = corridorWithABay();
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const Vec2 c = g.center(x, y);
      if (c.x() > 6.5 && c.y() > 1.5) g.cells[static_cast<size_t>(y) * g.width + x] = Cell::kUnknown;
    }
  RoomSegmentationOptions o;
  o.max_wall_gap = 2.0;
  const RoomSegmentation s = segmentRooms(g, o);
  EXPECT_EQ(s.wall_gaps, 0);
}

// A wall behind a cabinet is never seen: on the grid, a stretch of the
// wall's line that is unknown between two seen pieces. unseenWallGaps marks
// it; a door (its cells seen free) and a gap into the unknown rest of a
// map (no wall piece beyond) are not marked.
TEST(RoomSegmentation, TheUnseenPartOfAWallIsMarked) {
  OccupancyGrid2D g = walledGrid(12, 6, {});
  auto set = [&](double x0, double y0, double x1, double y1, Cell c) {
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const Vec2 p = g.center(x, y);
        if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) g.cells[static_cast<size_t>(y) * g.width + x] = c;
      }
  };
  set(3.0, 0.0, 4.5, 0.6, Cell::kUnknown);    // behind a cabinet at the bottom wall: wall and floor unseen
  set(8.0, 0.0, 9.0, 0.1, Cell::kFree);       // a door in the bottom wall, seen through
  set(10.5, 5.9, 12.0, 6.0, Cell::kUnknown);  // the top wall's end not seen yet, nothing beyond it seen
  set(11.0, 5.0, 12.0, 6.0, Cell::kUnknown);
  const std::vector<uint8_t> m = unseenWallGaps(g);
  auto marked = [&](double x, double y) {
    int cx, cy;
    EXPECT_TRUE(g.cellOf({x, y}, &cx, &cy));
    return m[static_cast<size_t>(cy) * g.width + cx] != 0;
  };
  EXPECT_TRUE(marked(3.75, 0.05));
  EXPECT_FALSE(marked(3.75, 0.4));  // the shadow's inside is not wall
  EXPECT_FALSE(marked(8.5, 0.05));
  EXPECT_FALSE(marked(11.0, 5.95));
  int n = 0;
  for (uint8_t v : m) n += v;
  EXPECT_LT(n, 3 * 35);  // the one 1.5 m gap, a few cells thick
  RoomSegmentationOptions off;
  off.max_wall_gap = 0.0;
  for (uint8_t v : unseenWallGaps(g, off)) EXPECT_EQ(v, 0);
}

TEST(RoomSegmentation, DegenerateGridsAndBadOptions) {
  OccupancyGrid2D all_occupied = walledGrid(4, 4, {{{0, 0}, {4, 4}}});
  EXPECT_EQ(segmentRooms(all_occupied).rooms, 0);
  EXPECT_EQ(segmentRooms(OccupancyGrid2D{}).rooms, 0);
  OccupancyGrid2D all_free = walledGrid(4, 4, {});
  for (auto& c : all_free.cells) c = Cell::kFree;
  EXPECT_EQ(segmentRooms(all_free).rooms, 1);
  RoomSegmentationOptions bad;
  bad.door_ratio = 0;
  EXPECT_THROW(segmentRooms(all_free, bad), InputError);
  RoomSegmentationOptions negative_gap;
  negative_gap.max_wall_gap = -1;
  EXPECT_THROW(segmentRooms(all_free, negative_gap), InputError);
}

}  // namespace
}  // namespace trolleybot::world_model

namespace trolleybot::world_model {
namespace {

// The room segmentation on the twelve ipa plans of ../shared/data (the
// `eval rooms --dataset` means, plain and furnished): no change to the
// segmentation or the mapper may lose more than 0.01 of the shipped
// scores (plain P 0.963 / R 0.967, furnished 0.961 / 0.963 at stop 28).
TEST(RoomSegmentationIpa, TheDatasetMeansDoNotDropBelowTheShippedScores) {
  const std::string dir = std::string(TROLLEYBOT_SHARED_DATA) + "/floorplans/ipa";
  const eval::RoomDatasetScores d = eval::scoreRoomDataset(dir, 0.05, RoomSegmentationOptions{});
  ASSERT_EQ(d.plain_maps, 12);
  ASSERT_EQ(d.furnished_maps, 12);
  EXPECT_GE(d.plain_precision, 0.963 - 0.01);
  EXPECT_GE(d.plain_recall, 0.967 - 0.01);
  EXPECT_GE(d.furnished_precision, 0.961 - 0.01);
  EXPECT_GE(d.furnished_recall, 0.963 - 0.01);
}

}  // namespace
}  // namespace trolleybot::world_model
