// Saving and loading the hybrid map (`trolleybot map`, `run`'s map/):
// hybrid_map.txt (the map's text part) and layers.bin (its grids).

#include "world_model/hybrid_mapper_internal.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/errors.h"

namespace trolleybot::world_model {

using namespace mapper_internal;

namespace {

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

template <typename T>
void writeBlob(std::ostream& os, const std::vector<T>& v) {
  const uint64_t n = v.size();
  os.write(reinterpret_cast<const char*>(&n), sizeof n);
  os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

template <typename T>
bool readBlob(std::istream& is, std::vector<T>* v, uint64_t expected) {
  uint64_t n = 0;
  if (!is.read(reinterpret_cast<char*>(&n), sizeof n) || n != expected) return false;
  v->resize(n);
  return static_cast<bool>(is.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(T))));
}

void writePolygon(std::ostream& os, const Polygon2& p) {
  os << p.size();
  for (const Vec2& v : p) os << ' ' << hex(v.x()) << ' ' << hex(v.y());
}

}  // namespace

void HybridMapper::save(const std::string& dir) {
  finishLayout();  // the memory back from the worker, its layout applied
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::ofstream bin(fs::path(dir) / "layers.bin", std::ios::binary);
  if (!bin) throw InputError(dir + "/layers.bin", "cannot write");
  std::ofstream text(fs::path(dir) / "hybrid_map.txt");
  if (!text) throw InputError(dir + "/hybrid_map.txt", "cannot write");
  write(text, bin);
  if (!bin) throw InputError(dir + "/layers.bin", "write failed");
  if (!text) throw InputError(dir + "/hybrid_map.txt", "write failed");
}

void HybridMapper::write(std::ostream& os, std::ostream& bin) const {
  if (impl_->pending.valid())
    throw std::logic_error("HybridMapper::write with a layout update on the worker (finishLayout() first)");
  const Impl& m = *impl_;
  const OccupancyLayers::State s = m.layers.state();
  {
    writeBlob(bin, s.band);
    writeBlob(bin, s.walls);
    writeBlob(bin, s.seen);
    writeBlob(bin, s.near);
    writeBlob(bin, m.mem.labels);
    writeBlob(bin, s.top);         // version 2
    writeBlob(bin, s.moved);       // version 3
    writeBlob(bin, s.free_since);  // version 4
    writeBlob(bin, s.first_hit);   // version 4
    writeBlob(bin, s.near_last);   // version 5
  }
  os << "trolleybot-hybrid-map 5\n";
  os << "grid " << hex(s.origin.x()) << ' ' << hex(s.origin.y()) << ' ' << s.width << ' ' << s.height << ' ' << s.scans
     << '\n';
  os << "labels " << hex(m.mem.label_origin.x()) << ' ' << hex(m.mem.label_origin.y()) << ' ' << m.mem.label_width
     << ' ' << m.mem.label_height << '\n';
  os << "counters " << map_.scans << ' ' << map_.layout_updates << ' ' << hex(map_.stamp) << ' ' << m.mem.next_room_id
     << ' ' << m.since_layout << ' ' << warnings_ << ' ' << m.tracker.nextId() << ' ' << hex(m.last_base.x()) << ' '
     << hex(m.last_base.y()) << ' ' << s.forgotten << ' ' << hex(s.epoch) << '\n';
  os << "frozen " << m.mem.frozen.size();
  for (int id : m.mem.frozen) os << ' ' << id;
  os << '\n';
  os << "previous " << m.mem.previous_cells.size();
  for (const auto& [id, cells] : m.mem.previous_cells) os << ' ' << id << ' ' << cells;
  os << '\n';
  for (const MapRoom& r : map_.rooms) {
    os << "room " << r.id << ' ' << r.corridor << ' ' << r.neighbours << ' ' << r.cells << ' ' << hex(r.centroid.x())
       << ' ' << hex(r.centroid.y()) << ' ' << r.complete << ' ';
    writePolygon(os, r.polygon);
    os << '\n';
  }
  for (const WallSegment& w : m.mem.wall_layout.segments())
    os << "wall " << w.id << ' ' << hex(w.a.x()) << ' ' << hex(w.a.y()) << ' ' << hex(w.b.x()) << ' ' << hex(w.b.y())
       << '\n';
  for (const TrackedProposal& t : m.tracker.tracks()) {
    const ShapeFeatures& f = t.last;
    os << "proposal " << t.id << ' ' << static_cast<int>(t.state) << ' ' << hex(t.centroid.x()) << ' '
       << hex(t.centroid.y()) << ' ' << t.sightings << ' ' << hex(t.first_seen) << ' ' << hex(t.last_seen) << ' '
       << f.points << ' ' << hex(f.area) << ' ' << hex(f.volume) << ' ' << hex(f.i1) << ' ' << hex(f.i2) << ' '
       << hex(f.centroid.x()) << ' ' << hex(f.centroid.y()) << ' ' << hex(f.centroid.z()) << ' ';
    writePolygon(os, f.footprint);
    os << '\n';
  }
  for (const Frontier& f : map_.frontiers) {
    os << "frontier " << f.room << ' ' << hex(f.target.x()) << ' ' << hex(f.target.y()) << ' ';
    writePolygon(os, f.cells);  // the cells as a point list
    os << '\n';
  }
  for (const Polygon2& p : map_.obstacles) {
    os << "obstacle ";
    writePolygon(os, p);
    os << '\n';
  }
  os << "obstacle_layer " << m.obstacle_layer.nextId() << ' ' << m.since_prune << '\n';
  for (const MapObstacle& o : m.obstacle_layer.obstacles()) {
    os << "map_obstacle " << o.id << ' ' << o.sightings << ' ' << hex(o.first_seen) << ' ' << hex(o.last_seen) << ' ';
    writePolygon(os, o.polygon);
    os << '\n';
  }
  os << "end\n";
}

namespace {

/// hybrid_map.txt, line by line: every error names the file and the line.
class MapTextReader {
 public:
  MapTextReader(std::istream& is, const std::string& file) : file_(file), is_(is) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_ + ":" + std::to_string(line_no_), what);
  }
  std::istringstream next() {
    if (!std::getline(is_, line_)) fail("unexpected end of file");
    ++line_no_;
    return std::istringstream(line_);
  }
  double real(std::istringstream& ls) const {
    std::string tok;
    ls >> tok;
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0') fail("expected a number, got '" + tok + "'");
    return v;
  }
  long long integer(std::istringstream& ls) const {
    long long v = 0;
    if (!(ls >> v)) fail("expected an integer");
    return v;
  }
  Polygon2 polygon(std::istringstream& ls) const {
    const long long k = integer(ls);
    if (k < 0 || k > 100000) fail("bad vertex count");
    Polygon2 p;
    for (long long i = 0; i < k; ++i) {
      const double x = real(ls), y = real(ls);
      p.emplace_back(x, y);
    }
    return p;
  }
  void expect(std::istringstream& ls, const char* word) const {
    std::string w;
    ls >> w;
    if (w != word) fail(std::string("expected '") + word + "', got '" + w + "'");
  }

 private:
  std::string file_;
  std::istream& is_;
  std::string line_;
  int line_no_ = 0;
};

/// The records after the header, up to "end".
struct MapRecords {
  std::vector<MapRoom> rooms;
  std::vector<TrackedProposal> tracks;
  std::vector<Frontier> frontiers;
  std::vector<Polygon2> obstacles;
  std::vector<MapObstacle> layer;
  std::vector<WallSegment> walls;
  int next_obstacle = 1;
  int since_prune = 0;
};

TrackedProposal readProposal(const MapTextReader& r, std::istringstream& ls) {
  TrackedProposal t;
  t.id = static_cast<int>(r.integer(ls));
  const long long st = r.integer(ls);
  if (st < 0 || st > 3) r.fail("bad proposal state");
  t.state = static_cast<ProposalState>(st);
  t.centroid = {r.real(ls), r.real(ls)};
  t.sightings = static_cast<int>(r.integer(ls));
  t.first_seen = r.real(ls);
  t.last_seen = r.real(ls);
  ShapeFeatures& f = t.last;
  f.points = static_cast<int>(r.integer(ls));
  f.area = r.real(ls);
  f.volume = r.real(ls);
  f.i1 = r.real(ls);
  f.i2 = r.real(ls);
  f.centroid = {r.real(ls), r.real(ls), r.real(ls)};
  f.footprint = r.polygon(ls);
  return t;
}

MapRecords readRecords(MapTextReader& r) {
  MapRecords out;
  for (;;) {
    auto ls = r.next();
    std::string kind;
    ls >> kind;
    if (kind == "end") break;
    if (kind == "room") {
      MapRoom room;
      room.id = static_cast<int>(r.integer(ls));
      room.corridor = r.integer(ls) != 0;
      room.neighbours = static_cast<int>(r.integer(ls));
      room.cells = static_cast<int>(r.integer(ls));
      room.centroid = {r.real(ls), r.real(ls)};
      room.complete = r.integer(ls) != 0;
      ls >> std::ws;
      if (!ls.eof()) room.polygon = r.polygon(ls);  // saves before the layout's geometry have none
      out.rooms.push_back(room);
    } else if (kind == "wall") {
      WallSegment w;
      w.id = static_cast<int>(r.integer(ls));
      w.a = {r.real(ls), r.real(ls)};
      w.b = {r.real(ls), r.real(ls)};
      if (w.id <= 0) r.fail("bad wall segment id");
      out.walls.push_back(w);
    } else if (kind == "proposal") {
      out.tracks.push_back(readProposal(r, ls));
    } else if (kind == "frontier") {
      Frontier f;
      f.room = static_cast<int>(r.integer(ls));
      f.target = {r.real(ls), r.real(ls)};
      f.cells = r.polygon(ls);
      out.frontiers.push_back(std::move(f));
    } else if (kind == "obstacle") {
      out.obstacles.push_back(r.polygon(ls));
    } else if (kind == "obstacle_layer") {
      out.next_obstacle = static_cast<int>(r.integer(ls));
      out.since_prune = static_cast<int>(r.integer(ls));
    } else if (kind == "map_obstacle") {
      MapObstacle o;
      o.id = static_cast<int>(r.integer(ls));
      o.sightings = static_cast<int>(r.integer(ls));
      o.first_seen = r.real(ls);
      o.last_seen = r.real(ls);
      o.polygon = r.polygon(ls);
      out.layer.push_back(std::move(o));
    } else {
      r.fail("unknown record '" + kind + "'");
    }
  }
  return out;
}

}  // namespace

HybridMapper HybridMapper::load(const std::string& dir, const WorldModelOptions& options, const RobotModel& robot) {
  namespace fs = std::filesystem;
  const std::string text_file = (fs::path(dir) / "hybrid_map.txt").string();
  std::ifstream text(text_file);
  if (!text) throw InputError(text_file, "cannot open");
  const std::string bin_file = (fs::path(dir) / "layers.bin").string();
  std::ifstream bin(bin_file, std::ios::binary);
  if (!bin) throw InputError(bin_file, "cannot open");
  return read(text, text_file, bin, bin_file, options, robot);
}

HybridMapper HybridMapper::read(std::istream& text, const std::string& text_name, std::istream& bs,
                                const std::string& bin, const WorldModelOptions& options, const RobotModel& robot) {
  HybridMapper mapper(options, robot);
  Impl& m = *mapper.impl_;
  MapTextReader r(text, text_name);
  bool has_heights = false;     // version 2 saves each cell's highest band return
  bool has_moved = false;       // version 3 its moved stamp, and the count forgotten
  bool has_free_since = false;  // version 4 when it was first seen free from near, and first hit
  bool has_near_last = false;   // version 5 when it was last seen from near
  {
    auto ls = r.next();
    std::string magic;
    int version = 0;
    ls >> magic >> version;
    if (magic != "trolleybot-hybrid-map" || version < 1 || version > 5)
      r.fail("not a trolleybot hybrid map (version 1 to 5)");
    has_heights = version >= 2;
    has_moved = version >= 3;
    has_free_since = version >= 4;
    has_near_last = version >= 5;
  }
  OccupancyLayers::State s;
  {
    auto ls = r.next();
    r.expect(ls, "grid");
    s.origin = {r.real(ls), r.real(ls)};
    s.width = static_cast<int>(r.integer(ls));
    s.height = static_cast<int>(r.integer(ls));
    s.scans = static_cast<int>(r.integer(ls));
    if (s.width < 0 || s.height < 0 || static_cast<int64_t>(s.width) * s.height > 400000000) r.fail("bad grid size");
  }
  {
    auto ls = r.next();
    r.expect(ls, "labels");
    m.mem.label_origin = {r.real(ls), r.real(ls)};
    m.mem.label_width = static_cast<int>(r.integer(ls));
    m.mem.label_height = static_cast<int>(r.integer(ls));
    if (m.mem.label_width < 0 || m.mem.label_height < 0 ||
        static_cast<int64_t>(m.mem.label_width) * m.mem.label_height > 400000000)
      r.fail("bad label grid size");
  }
  int next_proposal = 0;
  {
    auto ls = r.next();
    r.expect(ls, "counters");
    mapper.map_.scans = static_cast<int>(r.integer(ls));
    mapper.map_.layout_updates = static_cast<int>(r.integer(ls));
    mapper.map_.stamp = r.real(ls);
    m.mem.next_room_id = static_cast<int>(r.integer(ls));
    m.since_layout = static_cast<int>(r.integer(ls));
    mapper.warnings_ = static_cast<int>(r.integer(ls));
    next_proposal = static_cast<int>(r.integer(ls));
    m.last_base = {r.real(ls), r.real(ls)};
    if (has_moved) s.forgotten = static_cast<long>(r.integer(ls));
    if (has_free_since) s.epoch = r.real(ls);
    s.last_stamp = mapper.map_.stamp;
  }
  {
    auto ls = r.next();
    r.expect(ls, "frozen");
    const long long k = r.integer(ls);
    for (long long i = 0; i < k; ++i) m.mem.frozen.insert(static_cast<int>(r.integer(ls)));
  }
  {
    auto ls = r.next();
    r.expect(ls, "previous");
    const long long k = r.integer(ls);
    for (long long i = 0; i < k; ++i) {
      const int id = static_cast<int>(r.integer(ls));
      m.mem.previous_cells[id] = static_cast<int>(r.integer(ls));
    }
  }
  MapRecords rec = readRecords(r);
  mapper.map_.rooms = std::move(rec.rooms);
  mapper.map_.obstacles = std::move(rec.obstacles);
  m.since_prune = rec.since_prune;
  m.tracker.restore(std::move(rec.tracks), next_proposal);
  m.mem.wall_layout.restore(rec.walls);
  mapper.map_.wall_segments = std::move(rec.walls);
  if (!m.obstacle_layer.restore(std::move(rec.layer), rec.next_obstacle))
    r.fail("an obstacle of the layer is degenerate or its id is not below the next id");
  const uint64_t cells = static_cast<uint64_t>(s.width) * s.height;
  if (!readBlob(bs, &s.band, cells) || !readBlob(bs, &s.walls, cells) || !readBlob(bs, &s.seen, cells) ||
      !readBlob(bs, &s.near, cells) ||
      !readBlob(bs, &m.mem.labels, static_cast<uint64_t>(m.mem.label_width) * m.mem.label_height) ||
      (has_heights && !readBlob(bs, &s.top, cells)) || (has_moved && !readBlob(bs, &s.moved, cells)) ||
      (has_free_since && (!readBlob(bs, &s.free_since, cells) || !readBlob(bs, &s.first_hit, cells))) ||
      (has_near_last && !readBlob(bs, &s.near_last, cells)))
    throw InputError(bin, "truncated or does not match hybrid_map.txt's grid");
  if (!m.layers.restore(std::move(s))) throw InputError(bin, "layer sizes do not match");
  std::vector<MapRoom> rooms = mapper.map_.rooms;
  mapper.refreshMap();
  mapper.map_.rooms = rooms;
  mapper.map_.frontiers = std::move(rec.frontiers);  // as of the last layout update, like the saved mapper's
  mapper.map_.obstacle_layer = m.obstacle_layer.obstacles();
  return mapper;
}

}  // namespace trolleybot::world_model
