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
///                      (the simulator's state, the report's bookkeeping); a large
///                      file as NAME.delta, its changes since the snapshot before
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
///
/// Snapshots are incremental: a file of at least JournalOptions::min_delta_file
/// bytes that the previous snapshot also had is written as NAME.delta, the
/// chunks of JournalOptions::chunk bytes in which it differs from that
/// snapshot's NAME (the map's layers change in a few thousand bytes of their
/// 3.7 MB between two snapshots of the office). A delta builds on the
/// previous snapshot, whose NAME may be a delta in turn; the chain is cut
/// (the whole file written) once it is max_chain deltas long or a delta
/// would be more than max_delta_fraction of the file. A snapshot is removed
/// only when neither CURRENT's snapshot nor its chains need it. CURRENT
/// names each file's rebuilt size and CRC-32; a reader rebuilds and checks
/// every file (readNewestSnapshot), naming the snapshot and the file where
/// a chain is broken.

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
/// (no search), 2 (no trolley's lidar_seen), 3 (no localizer's drift
/// budget nor dock sightings), 4 (no trolley's lidar_looked), 5 (no
/// trolley's arrival), 6 (no localizer's dock jumps), 7 (no trolley's
/// gone_at) and 8 (no localizer's re-alignment under way) are still read.
constexpr uint32_t kMissionStateVersion = 9;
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

/// The mission's part of a snapshot, on any robot: mission.bin and the
/// hybrid map (hybrid_map.txt, layers.bin). The caller adds its own records
/// (the simulator's state) and must not call it while a layout update is on
/// the mapper's worker (HybridMapper::layoutPending()).
SnapshotFiles missionSnapshot(const MissionContext& ctx, const MissionTally& tally);
struct JournalSnapshot;
/// Restores the mission's part of `snap` into `ctx` (a fresh context with
/// the mission's parameters): the hybrid map, then the mission's state.
/// Throws InputError naming the snapshot's file.
ResumedState restoreMission(MissionContext& ctx, const JournalSnapshot& snap,
                            const world_model::WorldModelOptions& world_model);

/// How snapshots are made incremental (above).
struct JournalOptions {
  size_t chunk = 512;                 ///< [bytes] a delta's unit
  size_t min_delta_file = 64 * 1024;  ///< [bytes] smaller files are written whole
  int max_chain = 16;                 ///< deltas in a row before a file is written whole again
  double max_delta_fraction = 0.5;    ///< a delta larger than this part of its file: whole instead
};

/// A delta record (NAME.delta): the file `size` bytes long that is the
/// `base` snapshot's file (`base_size` bytes, CRC-32 `base_crc`) with
/// `chunks` (index, bytes) written over it, chunk i at i·chunk.
struct JournalDelta {
  std::string base;  ///< snap-NNNNNN
  uint64_t base_size = 0;
  uint32_t base_crc = 0;
  uint64_t size = 0;
  uint32_t chunk = 0;
  std::vector<std::pair<uint64_t, std::string>> chunks;
};
/// The delta that turns `base` (the file in snapshot `base_name`, whose
/// CRC-32 is `base_crc`) into `next`: every chunk that differs or reaches
/// past the end of `base`.
JournalDelta makeJournalDelta(const std::string& base_name, const std::string& base, uint32_t base_crc,
                              const std::string& next, size_t chunk);
/// Its record ("journal-delta", version 1).
std::string writeJournalDelta(const JournalDelta& d);
/// Reads a delta record from `file`; InputError for a record that is
/// corrupt or whose chunks do not tile its size (out of order, out of range,
/// of the wrong length, or missing where the base ends).
JournalDelta readJournalDelta(std::string record, const std::string& file);
/// `base` with the delta applied; InputError naming `base_file` when the
/// base is not the file the delta was made from (its size or CRC-32).
std::string applyJournalDelta(const JournalDelta& d, const std::string& base, const std::string& base_file);

class JournalWriter {
 public:
  /// Writes into `dir` (created); snapshots are numbered from the newest one
  /// already there plus one.
  explicit JournalWriter(const std::string& dir, const JournalOptions& options = {});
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
    int written = 0;                     ///< snapshots on the disk
    int replaced = 0;                    ///< snapshots that a newer one replaced before they were written
    int64_t bytes = 0;                   ///< of the last snapshot (its files rebuilt)
    std::vector<int64_t> written_bytes;  ///< per snapshot: what reached the disk (deltas as written)
    int deltas = 0;                      ///< files written as deltas, over all snapshots
    std::vector<double> write_ms;        ///< wall clock per snapshot written (statistics only)
    std::string error;                   ///< the writer's first failure ("" none)
  };
  Stats stats() const;
  const std::string& dir() const { return dir_; }

 private:
  void loop();
  /// Writes the snapshot; returns the bytes that reached the disk.
  int64_t write(const SnapshotFiles& files, double stamp, int sequence);

  std::string dir_;
  JournalOptions options_;
  /// The last snapshot on the disk (the writer thread's alone): each file's
  /// content, and the snapshots its rebuilding reads (empty: written whole).
  struct Written {
    std::string content;
    uint32_t crc = 0;
    std::vector<int> chain;
  };
  int last_sequence_ = -1;
  std::map<std::string, Written> last_;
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
