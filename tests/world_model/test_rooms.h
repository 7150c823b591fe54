#pragma once
// The 12 x 8 m walled room (3 m ceiling) that the world-model tests build
// their scenes in; `add` puts furniture, trolleys or partitions into it.

#include <functional>

#include "hw/sim/world.h"

namespace trolleybot::world_model::testing {

inline hw::sim::World walledRoom(const std::function<void(hw::sim::World&)>& add = {}) {
  hw::sim::World w;
  w.source = "test";
  w.default_ceiling = 3.0;
  w.solids.push_back(hw::sim::Prism::wall({0, 0}, {12, 0}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({12, 0}, {12, 8}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({12, 8}, {0, 8}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({0, 8}, {0, 0}, 0.2));
  w.start = {4.0, 4.0, 0.0};
  w.dock = {{1.0, 1.0, 0.0}, 0.5};
  if (add) add(w);
  w.fitBounds(0.5);
  return w;
}

}  // namespace trolleybot::world_model::testing
