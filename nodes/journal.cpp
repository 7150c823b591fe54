#include "nodes/journal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include "common/text.h"

namespace trolleybot::nodes {

namespace fs = std::filesystem;

namespace {
constexpr uint32_t kMissionVersion = 1;
constexpr const char* kCurrentMagic = "trolleybot-journal-current 2";
/// Version 1: every file whole (no "delta" lines); still read.
constexpr const char* kCurrentMagicV1 = "trolleybot-journal-current 1";
constexpr const char* kDeltaKind = "journal-delta";
constexpr const char* kDeltaSuffix = ".delta";

std::string snapshotName(int sequence) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "snap-%06d", sequence);
  return buf;
}

/// The sequence number of a "snap-NNNNNN" name; -1 for anything else.
int sequenceOf(const std::string& name) {
  if (name.size() != 11 || name.compare(0, 5, "snap-") != 0) return -1;
  int v = 0;
  for (size_t i = 5; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    v = v * 10 + (name[i] - '0');
  }
  return v;
}

void saveCounts(ArchiveWriter& w, const MissionTally& t) {
  w.f64(t.distance);
  for (int v : {t.scans, t.ticks, t.safety_stops, t.safety_stop_episodes, t.blind_stops, t.frames_repeated, t.holds})
    w.i32(v);
  w.f64(t.held_s);
  w.u64(t.node_counts.size());
  for (const auto& [id, n] : t.node_counts) {
    w.str(id);
    for (int v : {n.started, n.succeeded, n.failed, n.halted}) w.i32(v);
  }
}

MissionTally loadCounts(ArchiveReader& r) {
  MissionTally t;
  t.distance = r.finite("distance");
  for (int* v :
       {&t.scans, &t.ticks, &t.safety_stops, &t.safety_stop_episodes, &t.blind_stops, &t.frames_repeated, &t.holds})
    *v = r.i32("count");
  t.held_s = r.finite("held time");
  const uint64_t n = r.count("node counts", 24);
  for (uint64_t i = 0; i < n; ++i) {
    NodeCounts& c = t.node_counts[r.str("node type")];
    for (int* v : {&c.started, &c.succeeded, &c.failed, &c.halted}) *v = r.i32("node count");
  }
  return t;
}
}  // namespace

void saveMissionState(const MissionContext& ctx, const MissionTally& tally, ArchiveWriter& w) {
  w.section("mission");
  w.f64(ctx.robot.clock().now());  // after the period's step: the robot's time of the snapshot
  w.f64(ctx.start_time);
  w.i32(ctx.held_trolley);
  w.pose(ctx.held_load);
  saveCounts(w, tally);
  ctx.trolleys.save(w);
  ctx.memory.save(w);
  ctx.localizer.save(w);
  w.section("events");
  w.u64(ctx.events.size());
  for (const MissionEvent& e : ctx.events) {
    w.f64(e.t);
    w.str(e.what);
  }
  w.section("search");
  const TrolleySearch& s = ctx.search;
  w.i64(s.planned_for);
  w.f64(s.planned_at);
  w.i64(s.missing);
  w.u64(s.viewpoints.size());
  for (size_t i = 0; i < s.viewpoints.size(); ++i) {
    w.vec2(s.viewpoints[i]);
    w.boolean(i < s.looked.size() && s.looked[i]);
  }
}

ResumedState loadMissionState(MissionContext& ctx, ArchiveReader& r) {
  r.section("mission");
  ResumedState s;
  s.saved_at = r.finite("time");
  s.start_time = r.finite("start time");
  const int held = r.i32("held trolley");
  const Pose2 held_load = r.pose("held load");
  s.tally = loadCounts(r);
  ctx.trolleys.load(r);
  ctx.memory.load(r);
  ctx.localizer.load(r);
  if (held >= 0) {
    const skills::KnownTrolley* k = ctx.trolleys.find(held);
    if (!k || k->state != skills::KnownTrolley::State::kHeld)
      r.fail("the held trolley " + std::to_string(held) + " is not a known trolley in the gripper");
  }
  ctx.held_trolley = held;
  ctx.held_load = held_load;
  r.section("events");
  const uint64_t n = r.count("events", 16);
  ctx.events.clear();
  for (uint64_t i = 0; i < n; ++i) {
    MissionEvent e;
    e.t = r.finite("event time");
    e.what = r.str("event");
    ctx.events.push_back(std::move(e));
  }
  ctx.search = TrolleySearch{};
  if (r.version() >= 2) {
    r.section("search");
    TrolleySearch& search = ctx.search;
    search.planned_for = static_cast<int>(r.range("search's gone count", -1, 1 << 20));
    search.planned_at = r.finite("search's start");
    search.missing = static_cast<int>(r.range("search's missing count", 0, 1 << 20));
    const uint64_t viewpoints = r.count("search viewpoints", 17);
    for (uint64_t i = 0; i < viewpoints; ++i) {
      search.viewpoints.push_back(r.vec2("search viewpoint"));
      search.looked.push_back(r.boolean("search viewpoint looked from") ? 1 : 0);
    }
  }
  r.end();
  return s;
}

SnapshotFiles missionSnapshot(const MissionContext& ctx, const MissionTally& tally) {
  SnapshotFiles files;
  ArchiveWriter w("mission", kMissionStateVersion);
  saveMissionState(ctx, tally, w);
  files.push_back({"mission.bin", w.finish()});
  std::ostringstream text, bin;
  ctx.mapper.write(text, bin);
  files.push_back({"hybrid_map.txt", text.str()});
  files.push_back({"layers.bin", bin.str()});
  return files;
}

ResumedState restoreMission(MissionContext& ctx, const JournalSnapshot& snap,
                            const world_model::WorldModelOptions& world_model) {
  {
    std::istringstream text(snap.file("hybrid_map.txt")), bin(snap.file("layers.bin"));
    ctx.mapper = world_model::HybridMapper::read(text, snap.dir + "/hybrid_map.txt", bin, snap.dir + "/layers.bin",
                                                 world_model, ctx.model);
  }
  ArchiveReader r(snap.file("mission.bin"), snap.dir + "/mission.bin", "mission", kMissionStateVersion);
  return loadMissionState(ctx, r);
}

// ------------------------------------------------------------------ deltas

JournalDelta makeJournalDelta(const std::string& base_name, const std::string& base, uint32_t base_crc,
                              const std::string& next, size_t chunk) {
  JournalDelta d;
  d.base = base_name;
  d.base_size = base.size();
  d.base_crc = base_crc;
  d.size = next.size();
  d.chunk = static_cast<uint32_t>(chunk);
  for (size_t at = 0, i = 0; at < next.size(); at += chunk, ++i) {
    const size_t n = std::min(chunk, next.size() - at);
    if (at + n <= base.size() && std::memcmp(base.data() + at, next.data() + at, n) == 0) continue;
    d.chunks.emplace_back(i, next.substr(at, n));
  }
  return d;
}

std::string writeJournalDelta(const JournalDelta& d) {
  ArchiveWriter w(kDeltaKind, 1);
  w.section("base");
  w.str(d.base);
  w.u64(d.base_size);
  w.u32(d.base_crc);
  w.section("chunks");
  w.u64(d.size);
  w.u32(d.chunk);
  w.u64(d.chunks.size());
  for (const auto& [index, bytes] : d.chunks) {
    w.u64(index);
    w.str(bytes);
  }
  return w.finish();
}

JournalDelta readJournalDelta(std::string record, const std::string& file) {
  ArchiveReader r(std::move(record), file, kDeltaKind, 1);
  JournalDelta d;
  r.section("base");
  d.base = r.str("base snapshot");
  if (sequenceOf(d.base) < 0) r.fail("the base '" + d.base + "' is not a snapshot's name (snap-NNNNNN)");
  d.base_size = r.u64("base size");
  d.base_crc = r.u32("base CRC-32");
  r.section("chunks");
  d.size = r.u64("size");
  d.chunk = r.u32("chunk size");
  if (d.size > (uint64_t{1} << 40)) r.fail("size " + std::to_string(d.size) + " is more than 1 TiB");
  if (d.chunk < 1 || d.chunk > (1u << 24)) r.fail("chunk size " + std::to_string(d.chunk) + " is outside [1, 2^24]");
  const uint64_t chunks = (d.size + d.chunk - 1) / d.chunk;
  // Chunk i must be given when it reaches past the base's end (from some
  // index on, every chunk does): a gap before a given chunk, or after the
  // last, may not hold such a one.
  auto needed = [&](uint64_t i) { return std::min<uint64_t>((i + 1) * d.chunk, d.size) > d.base_size; };
  auto missing = [&](uint64_t i) {
    r.fail("chunk " + std::to_string(i) + " reaches past the base's end and is missing");
  };
  const uint64_t n = r.count("chunks", 16);
  uint64_t next = 0;  // the first chunk index not yet given
  for (uint64_t k = 0; k < n; ++k) {
    const uint64_t index = r.u64("chunk index");
    if (index >= chunks || index < next)
      r.fail("chunk " + std::to_string(index) + " is out of order or past the file's " + std::to_string(chunks) +
             " chunks");
    if (index > next && needed(index - 1)) missing(std::max(next, d.base_size / d.chunk));
    std::string bytes = r.str("chunk bytes");
    const uint64_t want = std::min<uint64_t>(d.chunk, d.size - index * d.chunk);
    if (bytes.size() != want)
      r.fail("chunk " + std::to_string(index) + " has " + std::to_string(bytes.size()) + " bytes, expected " +
             std::to_string(want));
    d.chunks.emplace_back(index, std::move(bytes));
    next = index + 1;
  }
  if (next < chunks && needed(chunks - 1)) missing(std::max(next, d.base_size / d.chunk));
  r.end();
  return d;
}

std::string applyJournalDelta(const JournalDelta& d, const std::string& base, const std::string& base_file) {
  if (base.size() != d.base_size || crc32(base.data(), base.size()) != d.base_crc)
    throw InputError(base_file, "is not the file its delta was made from (" + std::to_string(base.size()) +
                                    " bytes; the delta expects " + std::to_string(d.base_size) +
                                    " bytes and another CRC-32)");
  std::string out = base.substr(0, std::min<uint64_t>(base.size(), d.size));
  out.resize(d.size, '\0');
  for (const auto& [index, bytes] : d.chunks) out.replace(index * d.chunk, bytes.size(), bytes);
  return out;
}

// ------------------------------------------------------------------ writer

JournalWriter::JournalWriter(const std::string& dir, const JournalOptions& options) : dir_(dir), options_(options) {
  if (options_.chunk < 1 || options_.chunk > (size_t{1} << 24))
    throw InputError(dir_, "the journal's delta chunk must be 1 to 2^24 bytes, not " + std::to_string(options_.chunk));
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_, "cannot create the journal directory: " + ec.message());
  for (const auto& e : fs::directory_iterator(dir_)) {
    const int s = sequenceOf(e.path().filename().string());
    if (s >= next_sequence_) next_sequence_ = s + 1;
  }
  thread_ = std::thread([this] { loop(); });
}

JournalWriter::~JournalWriter() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void JournalWriter::submit(SnapshotFiles files, double stamp) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (waiting_) ++stats_.replaced;
    waiting_ = std::make_pair(std::move(files), stamp);
  }
  cv_.notify_all();
}

void JournalWriter::flush() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return !waiting_ && !busy_; });
  if (!stats_.error.empty()) throw InputError(dir_, stats_.error);
}

JournalWriter::Stats JournalWriter::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

void JournalWriter::loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || waiting_; });
    if (!waiting_) return;  // stopped with nothing left
    auto job = std::move(*waiting_);
    waiting_.reset();
    busy_ = true;
    const int sequence = next_sequence_++;
    lock.unlock();
    std::string error;
    int64_t on_disk = 0;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      on_disk = write(job.first, job.second, sequence);
    } catch (const std::exception& e) {
      error = e.what();
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    lock.lock();
    busy_ = false;
    if (error.empty()) {
      ++stats_.written;
      stats_.write_ms.push_back(ms);
      stats_.bytes = 0;
      for (const auto& f : job.first) stats_.bytes += static_cast<int64_t>(f.second.size());
      stats_.written_bytes.push_back(on_disk);
    } else if (stats_.error.empty()) {
      stats_.error = error;
    }
    cv_.notify_all();
  }
}

int64_t JournalWriter::write(const SnapshotFiles& files, double stamp, int sequence) {
  const std::string name = snapshotName(sequence);
  const fs::path final_dir = fs::path(dir_) / name;
  const fs::path tmp_dir = fs::path(dir_) / (name + ".tmp");
  std::error_code ec;
  fs::remove_all(tmp_dir, ec);
  fs::create_directories(tmp_dir, ec);
  if (ec) throw InputError(tmp_dir.string(), "cannot create: " + ec.message());
  std::ostringstream current;
  current << kCurrentMagic << '\n' << "snapshot " << name << '\n';
  char stamp_text[64];
  std::snprintf(stamp_text, sizeof stamp_text, "%a", stamp);
  current << "stamp " << stamp_text << '\n';
  std::map<std::string, Written> written;
  int64_t on_disk = 0;
  int deltas = 0;
  for (const auto& [file, data] : files) {
    const uint32_t crc = crc32(data.data(), data.size());
    Written& w = written[file];
    // A delta on the previous snapshot's file, when it pays (JournalOptions).
    auto prev = last_.find(file);
    std::string record;
    if (data.size() >= options_.min_delta_file && prev != last_.end() &&
        static_cast<int>(prev->second.chain.size()) < options_.max_chain) {
      const JournalDelta d =
          makeJournalDelta(snapshotName(last_sequence_), prev->second.content, prev->second.crc, data, options_.chunk);
      if (static_cast<double>(d.chunks.size() * options_.chunk) <= options_.max_delta_fraction * data.size()) {
        record = writeJournalDelta(d);
        w.chain = prev->second.chain;
        w.chain.push_back(last_sequence_);
      }
    }
    // writeFileAtomically's rename is within the temporary directory: the
    // file is whole before the directory is renamed.
    if (w.chain.empty()) {
      writeFileAtomically((tmp_dir / file).string(), data);
      current << "file " << file << ' ' << data.size() << ' ' << crc << '\n';
      on_disk += static_cast<int64_t>(data.size());
    } else {
      writeFileAtomically((tmp_dir / (file + kDeltaSuffix)).string(), record);
      current << "delta " << file << ' ' << data.size() << ' ' << crc << ' ' << record.size() << ' '
              << crc32(record.data(), record.size()) << '\n';
      on_disk += static_cast<int64_t>(record.size());
      ++deltas;
    }
    w.content = data;
    w.crc = crc;
  }
  current << "end\n";
  fs::rename(tmp_dir, final_dir, ec);
  if (ec) throw InputError(final_dir.string(), "cannot rename the snapshot into place: " + ec.message());
  syncDirectory(dir_);
  writeFileAtomically((fs::path(dir_) / "CURRENT").string(), current.str());
  // From here CURRENT names the new snapshot: the next delta builds on it.
  last_sequence_ = sequence;
  last_ = std::move(written);
  {
    std::lock_guard<std::mutex> lock(mu_);
    stats_.deltas += deltas;
  }
  // Older snapshots go only once CURRENT names the new one, and only those
  // that no chain of it reads.
  // In an older snapshot that a chain reads, only the files it reads stay.
  std::map<int, std::set<std::string>> needed{{sequence, {}}};
  for (const auto& [file, w] : last_)
    for (int s : w.chain) needed[s].insert(file);
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string n = e.path().filename().string();
    const bool tmp =
        n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0 && sequenceOf(n.substr(0, n.size() - 4)) >= 0;
    const int s = sequenceOf(n);
    auto it = needed.find(s);
    if ((s >= 0 && it == needed.end()) || tmp) {
      fs::remove_all(e.path(), ec);
      continue;
    }
    if (s < 0 || s == sequence) continue;
    std::vector<fs::path> unread;
    for (const auto& f : fs::directory_iterator(e.path(), ec)) {
      std::string file = f.path().filename().string();
      const size_t suffix = std::strlen(kDeltaSuffix);
      if (file.size() > suffix && file.compare(file.size() - suffix, suffix, kDeltaSuffix) == 0)
        file.resize(file.size() - suffix);
      if (!it->second.count(file)) unread.push_back(f.path());
    }
    for (const fs::path& f : unread) fs::remove(f, ec);
  }
  return on_disk;
}

// ------------------------------------------------------------------ reader

const std::string& JournalSnapshot::file(const std::string& name) const {
  auto it = files.find(name);
  if (it == files.end()) throw InputError(dir, "the snapshot has no " + name);
  return it->second;
}

namespace {

std::string rebuiltFile(const std::string& journal, int snap, const std::string& name, const std::string& for_whom,
                        int depth);

/// `name` of the snapshot `snap` from its delta `record` (read from
/// `delta_file`): the record applied to the same file of the snapshot it
/// builds on, rebuilt in turn (and so on down the chain, to ever older
/// snapshots).
std::string applyChain(const std::string& journal, int snap, const std::string& name, std::string record,
                       const std::string& delta_file, int depth) {
  const JournalDelta d = readJournalDelta(std::move(record), delta_file);
  const int base = sequenceOf(d.base);
  if (base >= snap) throw InputError(delta_file, "builds on " + d.base + ", which is not older than its snapshot");
  // The writer cuts its chains far shorter (JournalOptions::max_chain).
  if (depth > 1000) throw InputError(delta_file, "its chain of deltas is more than 1000 long");
  const std::string base_file = (fs::path(journal) / d.base / name).string();
  return applyJournalDelta(d, rebuiltFile(journal, base, name, delta_file, depth + 1), base_file);
}

/// The file `name` of the snapshot `snap` as a delta of a later one builds
/// on it: whole, or rebuilt from its own delta. `for_whom` names what needs
/// it, for errors.
std::string rebuiltFile(const std::string& journal, int snap, const std::string& name, const std::string& for_whom,
                        int depth) {
  const fs::path dir = fs::path(journal) / snapshotName(snap);
  const std::string whole = (dir / name).string();
  if (fs::exists(whole)) return readFile(whole);
  const std::string delta_file = whole + kDeltaSuffix;
  if (!fs::exists(delta_file))
    throw InputError(whole, "missing (" + for_whom + " builds on it): the journal is damaged (--fresh starts anew)");
  return applyChain(journal, snap, name, readFile(delta_file), delta_file, depth);
}

}  // namespace

std::optional<JournalSnapshot> readNewestSnapshot(const std::string& dir) {
  const fs::path current = fs::path(dir) / "CURRENT";
  if (!fs::exists(current)) {
    // None yet, or CURRENT lost: a whole snapshot without it is not read on a guess.
    if (fs::is_directory(dir))
      for (const auto& e : fs::directory_iterator(dir))
        if (sequenceOf(e.path().filename().string()) >= 0)
          throw InputError(current.string(), "missing, while the snapshot " + e.path().filename().string() +
                                                 " is there: the journal is damaged (--fresh starts anew)");
    return std::nullopt;
  }
  if (!fs::is_regular_file(current)) throw InputError(current.string(), "is not a file");
  std::istringstream is(readFile(current.string()));
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) -> void {
    throw InputError(sourceLocation(current.string(), line_no), what);
  };
  auto next = [&]() {
    if (!std::getline(is, line)) {
      ++line_no;
      fail("truncated: it ends before its 'end' line");
    }
    ++line_no;
    return std::istringstream(line);
  };
  next();
  if (line != kCurrentMagic && line != kCurrentMagicV1)
    fail("not a journal's CURRENT (expected '" + std::string(kCurrentMagic) + "')");
  const bool with_deltas = line == kCurrentMagic;
  JournalSnapshot snap;
  {
    auto ls = next();
    std::string key, name;
    ls >> key >> name;
    if (key != "snapshot" || sequenceOf(name) < 0) fail("expected 'snapshot snap-NNNNNN', got '" + line + "'");
    snap.sequence = sequenceOf(name);
    snap.dir = (fs::path(dir) / name).string();
  }
  {
    auto ls = next();
    std::string key, value;
    ls >> key >> value;
    char* end = nullptr;
    snap.stamp = std::strtod(value.c_str(), &end);
    if (key != "stamp" || value.empty() || *end != '\0' || !std::isfinite(snap.stamp))
      fail("expected 'stamp SECONDS', got '" + line + "'");
  }
  for (;;) {
    auto ls = next();
    std::string key;
    ls >> key;
    if (key == "end") break;
    std::string name;
    long long size = 0;
    long long crc = 0;
    const bool delta = with_deltas && key == "delta";
    long long delta_size = 0, delta_crc = 0;
    if ((key != "file" && !delta) || !(ls >> name >> size >> crc) || size < 0 || crc < 0 || crc > 0xFFFFFFFFLL ||
        name.find('/') != std::string::npos || name.empty() || name == "." || name == ".." ||
        (delta && (!(ls >> delta_size >> delta_crc) || delta_size < 0 || delta_crc < 0 || delta_crc > 0xFFFFFFFFLL)))
      fail(with_deltas
               ? "expected 'file NAME SIZE CRC32' or 'delta NAME SIZE CRC32 DELTA_SIZE DELTA_CRC32', got '" + line + "'"
               : "expected 'file NAME SIZE CRC32', got '" + line + "'");
    if (snap.files.count(name)) fail("names " + name + " twice");
    const std::string path = (fs::path(snap.dir) / (delta ? name + kDeltaSuffix : name)).string();
    if (!fs::exists(path)) fail("names " + path + ", which is missing");
    std::string data = readFile(path);
    const long long want_size = delta ? delta_size : size;
    const long long want_crc = delta ? delta_crc : crc;
    if (data.size() != static_cast<size_t>(want_size))
      throw InputError(path, "truncated or replaced: " + std::to_string(data.size()) + " bytes, CURRENT (line " +
                                 std::to_string(line_no) + ") says " + std::to_string(want_size));
    if (crc32(data.data(), data.size()) != static_cast<uint32_t>(want_crc))
      throw InputError(path, "corrupt: its CRC-32 does not match CURRENT's (line " + std::to_string(line_no) + ")");
    if (delta) {
      data = applyChain(dir, snap.sequence, name, std::move(data), path, 1);
      if (data.size() != static_cast<size_t>(size) || crc32(data.data(), data.size()) != static_cast<uint32_t>(crc))
        throw InputError(path, "rebuilt down its chain, it does not match CURRENT's size and CRC-32 (line " +
                                   std::to_string(line_no) + ")");
    }
    snap.files[name] = std::move(data);
  }
  std::string rest;
  if (std::getline(is, rest)) {
    ++line_no;
    fail("text after the 'end' line");
  }
  return snap;
}

}  // namespace trolleybot::nodes
