// libFuzzer target: the mission journal's records (common/archive.h): the
// simulator's state (Simulator::loadState) and the mission's
// (nodes::loadMissionState), read into a small world, and a snapshot's
// delta record (nodes::readJournalDelta) applied to a fixed base. The first
// byte picks the record (0xF0 and above: a delta; else even: the
// simulator's, odd: the mission's); the rest is the record. A record is
// read or refused with an InputError.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/archive.h"
#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "nodes/journal.h"

namespace {
trolleybot::hw::sim::World room() {
  using trolleybot::hw::sim::Prism;
  trolleybot::hw::sim::World w;
  w.source = "fuzz:room";
  w.default_ceiling = 3.0;
  w.solids.push_back(Prism::wall({0, 0}, {8, 0}, 0.2));
  w.solids.push_back(Prism::wall({8, 0}, {8, 5}, 0.2));
  w.solids.push_back(Prism::wall({8, 5}, {0, 5}, 0.2));
  w.solids.push_back(Prism::wall({0, 5}, {0, 0}, 0.2));
  w.solids.push_back(Prism::wall({4, 0}, {4, 2}, 0.2));
  w.solids.push_back(Prism::wall({4, 3}, {4, 5}, 0.2));
  w.doors.push_back({{4, 2}, {4, 3}, 0.2, 2.1});
  w.trolleys.push_back({{6.0, 2.5, 0.0}});
  w.start = {1.5, 2.5, 0.0};
  w.dock = {{1.5, 4.0, 0.0}, 0.8};
  w.fitBounds(0.5);
  return w;
}
/// The file a fuzzed delta applies to.
std::string deltaBase() {
  std::string s(3000, '\0');
  for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>(i * 7 + 3);
  return s;
}
trolleybot::hw::sim::SimOptions options() {
  trolleybot::hw::sim::SimOptions o;
  o.lidar.rows = 4;
  o.lidar.cols = 32;
  o.faults.people = 1;
  return o;
}
}  // namespace

/// With TROLLEYBOT_FUZZ_SEEDS=DIR: writes a real simulator and mission
/// record of the fuzz world into DIR (the corpus's seeds: a mutation of a
/// whole record reaches past the header checks).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("TROLLEYBOT_FUZZ_SEEDS");
  if (!dir) return 0;
  trolleybot::hw::sim::Simulator sim(room(), options(), 1);
  for (int i = 0; i < 40; ++i) {
    sim.command({0.5, 0.1});
    sim.step();
  }
  trolleybot::ArchiveWriter s("simulator", 1);
  sim.saveState(s);
  std::ofstream(std::string(dir) + "/sim_state", std::ios::binary) << '\0' << s.finish();
  trolleybot::nodes::MissionContext ctx(sim, sim.options().robot, {}, {}, {});
  ctx.log("a seed event");
  ctx.memory.giveUpFrontier({2.0, 2.0}, true);
  trolleybot::ArchiveWriter m("mission", trolleybot::nodes::kMissionStateVersion);
  trolleybot::nodes::saveMissionState(ctx, {}, m);
  std::ofstream(std::string(dir) + "/mission_state", std::ios::binary) << '\1' << m.finish();
  std::string next = deltaBase();
  next[1000] ^= 1;
  next += "grown";
  std::ofstream(std::string(dir) + "/delta", std::ios::binary)
      << '\xF0'
      << trolleybot::nodes::writeJournalDelta(trolleybot::nodes::makeJournalDelta(
             "snap-000001", deltaBase(), trolleybot::crc32(deltaBase().data(), 3000), next, 512));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string record(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] >= 0xF0) {
      const trolleybot::nodes::JournalDelta d = trolleybot::nodes::readJournalDelta(record, "layers.bin.delta");
      trolleybot::nodes::applyJournalDelta(d, deltaBase(), "snap-000001/layers.bin");
      return 0;
    }
    trolleybot::hw::sim::Simulator sim(room(), options(), 1);
    if (data[0] % 2 == 0) {
      trolleybot::ArchiveReader r(record, "sim.bin", "simulator", 1);
      sim.loadState(r);
      r.end();
      sim.step();  // and it runs on
    } else {
      trolleybot::nodes::MissionContext ctx(sim, sim.options().robot, {}, {}, {});
      trolleybot::ArchiveReader r(record, "mission.bin", "mission", trolleybot::nodes::kMissionStateVersion);
      trolleybot::nodes::loadMissionState(ctx, r);
    }
  } catch (const trolleybot::InputError&) {
  }
  return 0;
}
