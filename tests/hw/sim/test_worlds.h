#pragma once
// Small hand-built worlds for analytic simulator tests.

#include "hw/sim/world.h"

namespace trolleybot::hw::sim::testing {

/// A closed rectangular room [0, w] x [0, h], walls 0.2 m thick centred on the edges.
inline World boxRoom(double w, double h, double ceiling = 3.0) {
  World world;
  world.name = "box_room";
  world.source = "test";
  world.default_ceiling = ceiling;
  world.solids.push_back(Prism::wall({0, 0}, {w, 0}, 0.2));
  world.solids.push_back(Prism::wall({w, 0}, {w, h}, 0.2));
  world.solids.push_back(Prism::wall({w, h}, {0, h}, 0.2));
  world.solids.push_back(Prism::wall({0, h}, {0, 0}, 0.2));
  world.start = {1.0, h / 2, 0.0};
  world.dock = {{0.8, 0.8, 0.0}, 0.6};
  world.fitBounds(0.5);
  return world;
}

}  // namespace trolleybot::hw::sim::testing
