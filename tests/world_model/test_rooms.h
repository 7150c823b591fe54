#pragma once
// The 12 x 8 m walled room (3 m ceiling) that the world-model tests build
// their scenes in (or one of another size); `add` puts furniture, trolleys
// or partitions into it.

#include <functional>

#include "hw/sim/world.h"

namespace trolleybot::world_model::testing {

inline hw::sim::World walledRoom(const std::function<void(hw::sim::World&)>& add = {}, double length = 12.0,
                                 double width = 8.0) {
  hw::sim::World w;
  w.source = "test";
  w.default_ceiling = 3.0;
  w.solids.push_back(hw::sim::Prism::wall({0, 0}, {length, 0}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({length, 0}, {length, width}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({length, width}, {0, width}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({0, width}, {0, 0}, 0.2));
  w.start = {4.0, 4.0, 0.0};
  w.dock = {{1.0, 1.0, 0.0}, 0.5};
  if (add) add(w);
  w.fitBounds(0.5);
  return w;
}

}  // namespace trolleybot::world_model::testing
