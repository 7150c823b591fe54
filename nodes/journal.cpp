#include "nodes/journal.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/text.h"

namespace trolleybot::nodes {

namespace fs = std::filesystem;

namespace {
constexpr uint32_t kMissionVersion = 1;
constexpr const char* kCurrentMagic = "trolleybot-journal-current 1";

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

// ------------------------------------------------------------------ writer

JournalWriter::JournalWriter(const std::string& dir) : dir_(dir) {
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
    const auto t0 = std::chrono::steady_clock::now();
    try {
      write(job.first, job.second, sequence);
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
    } else if (stats_.error.empty()) {
      stats_.error = error;
    }
    cv_.notify_all();
  }
}

void JournalWriter::write(const SnapshotFiles& files, double stamp, int sequence) {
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
  for (const auto& [file, data] : files) {
    // writeFileAtomically's rename is within the temporary directory: the
    // file is whole before the directory is renamed.
    writeFileAtomically((tmp_dir / file).string(), data);
    current << "file " << file << ' ' << data.size() << ' ' << crc32(data.data(), data.size()) << '\n';
  }
  current << "end\n";
  fs::rename(tmp_dir, final_dir, ec);
  if (ec) throw InputError(final_dir.string(), "cannot rename the snapshot into place: " + ec.message());
  syncDirectory(dir_);
  writeFileAtomically((fs::path(dir_) / "CURRENT").string(), current.str());
  // Older snapshots go only once CURRENT names the new one.
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string n = e.path().filename().string();
    const bool tmp =
        n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0 && sequenceOf(n.substr(0, n.size() - 4)) >= 0;
    const int s = sequenceOf(n);
    if ((s >= 0 && s != sequence) || tmp) fs::remove_all(e.path(), ec);
  }
}

// ------------------------------------------------------------------ reader

const std::string& JournalSnapshot::file(const std::string& name) const {
  auto it = files.find(name);
  if (it == files.end()) throw InputError(dir, "the snapshot has no " + name);
  return it->second;
}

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
  if (line != kCurrentMagic) fail("not a journal's CURRENT (expected '" + std::string(kCurrentMagic) + "')");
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
    if (key != "file" || !(ls >> name >> size >> crc) || size < 0 || crc < 0 || crc > 0xFFFFFFFFLL ||
        name.find('/') != std::string::npos || name.empty() || name == "." || name == "..")
      fail("expected 'file NAME SIZE CRC32', got '" + line + "'");
    if (snap.files.count(name)) fail("names " + name + " twice");
    const std::string path = (fs::path(snap.dir) / name).string();
    if (!fs::exists(path)) fail("names " + path + ", which is missing");
    std::string data = readFile(path);
    if (data.size() != static_cast<size_t>(size))
      throw InputError(path, "truncated or replaced: " + std::to_string(data.size()) + " bytes, CURRENT (line " +
                                 std::to_string(line_no) + ") says " + std::to_string(size));
    if (crc32(data.data(), data.size()) != static_cast<uint32_t>(crc))
      throw InputError(path, "corrupt: its CRC-32 does not match CURRENT's (line " + std::to_string(line_no) + ")");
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
