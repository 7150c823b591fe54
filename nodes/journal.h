#pragma once
/// The mission journal (issue #34, docs/RELIABILITY.md "Restart without
/// loss"): the mission's state written as it goes, so that a mission killed
/// at any moment continues from its newest snapshot (`trolleybot run
/// --resume DIR`).
///
/// A journal is a directory:
///   header.txt         what the mission is (the caller's: world, seed, tree, parameters)
///   snap-NNNNNN/       one snapshot: mission.bin (saveMissionState), the hybrid
///                      map (hybrid_map.txt, layers.bin) and the caller's records
///                      (the simulator's state, the report's bookkeeping)
///   CURRENT            names the newest complete snapshot with each file's size
///                      and CRC-32
/// A snapshot's files are serialised on the mission loop's thread (a copy,
/// nothing changed: a journalled mission decides as one that is not) and
/// written by JournalWriter's own thread: each file written and fsync'ed in
/// snap-N.tmp/, the directory renamed to snap-N/, then CURRENT replaced
/// atomically (writeFileAtomically), then older snapshots removed. A kill
/// at any moment leaves CURRENT naming a snapshot that is whole on the disk.
/// While one snapshot is being written the next waits, and a newer one
/// replaces a waiting one (the writer never holds the loop up).

#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/archive.h"
#include "nodes/executive.h"
#include "nodes/mission_context.h"

namespace trolleybot::nodes {

/// The mission's own state: the confirmed trolleys, the target memory, the
/// events, the trolley held, the search for moved trolleys, when the mission
/// started and its counts so far. (The hybrid map is its own files:
/// HybridMapper::write.) Its record is "mission" in this version; versions 1
/// (no search) and 2 (no trolley's lidar_seen) are still read.
constexpr uint32_t kMissionStateVersion = 3;
void saveMissionState(const MissionContext& ctx, const MissionTally& tally, ArchiveWriter& w);
struct ResumedState {
  double start_time = 0.0;  ///< [s] on the robot's clock, when the mission first started
  double saved_at = 0.0;    ///< [s] the snapshot's time
  MissionTally tally;
};
/// Restores what saveMissionState wrote into `ctx` (a fresh context); the
/// hybrid map is restored by the caller. Throws InputError for a record that does not fit.
ResumedState loadMissionState(MissionContext& ctx, ArchiveReader& r);

/// One snapshot's files, by name.
using SnapshotFiles = std::vector<std::pair<std::string, std::string>>;

class JournalWriter {
 public:
  /// Writes into `dir` (created); snapshots are numbered from the newest one
  /// already there plus one.
  explicit JournalWriter(const std::string& dir);
  ~JournalWriter();  ///< writes the snapshot still waiting, then stops
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  /// Hands a snapshot taken at `stamp` [s] to the writer's thread.
  void submit(SnapshotFiles files, double stamp);
  /// Waits until every snapshot handed over is on the disk. Throws
  /// InputError when the writer failed (a full disk): the mission goes on
  /// without a journal meanwhile, and says so at its end.
  void flush();

  struct Stats {
    int written = 0;               ///< snapshots on the disk
    int replaced = 0;              ///< snapshots that a newer one replaced before they were written
    int64_t bytes = 0;             ///< of the last snapshot
    std::vector<double> write_ms;  ///< wall clock per snapshot written (statistics only)
    std::string error;             ///< the writer's first failure ("" none)
  };
  Stats stats() const;
  const std::string& dir() const { return dir_; }

 private:
  void loop();
  void write(const SnapshotFiles& files, double stamp, int sequence);

  std::string dir_;
  int next_sequence_ = 1;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<std::pair<SnapshotFiles, double>> waiting_;
  bool busy_ = false, stop_ = false;
  Stats stats_;
  std::thread thread_;
};

/// The newest complete snapshot of the journal in `dir`.
struct JournalSnapshot {
  std::string dir;  ///< snap-NNNNNN's path
  int sequence = 0;
  double stamp = 0.0;
  std::map<std::string, std::string> files;  ///< checked against CURRENT's sizes and checksums
  /// The file `name`; throws InputError naming the snapshot when it is missing.
  const std::string& file(const std::string& name) const;
};
/// nullopt when no snapshot was written yet (no CURRENT). Throws InputError
/// naming the file (and the line of CURRENT) for a corrupt or truncated one.
std::optional<JournalSnapshot> readNewestSnapshot(const std::string& dir);

}  // namespace trolleybot::nodes
